//! Bounded downhill simplex (Nelder & Mead 1965, *The Computer Journal* 7:308), with the ordering
//! and acceptance rules of Lagarias, Reeds, Wright & Wright (1998).
//!
//! Bounds are handled by **clamping**: every trial point (reflection, expansion, contraction) is
//! projected onto the box before it is evaluated, so the objective is only ever called inside the
//! design region. Clamping lets the simplex settle on a face of the box, where calibration optima
//! often lie (the paper's soil–soil rolling friction sits at its lower level), but it can also
//! flatten the simplex onto that face; [`NelderMead::minimize_polished`] therefore restarts from the
//! result with a fresh simplex until a restart no longer improves it.
//!
//! A coordinate whose bounds coincide is fixed: it is left out of the simplex, so fixing a factor
//! (or scanning one, as the solution set does) is an ordinary bounded search in fewer dimensions.

/// Settings of the simplex search. The defaults suit the smooth, low-order polynomials of a
/// response-surface model in coded units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct NelderMead {
    /// Edge of the initial simplex along each coordinate, as a fraction of that coordinate's bound
    /// width. 0.1 spans a tenth of the design range: large enough to see the curvature of a
    /// quadratic, small enough to stay in the start's basin.
    pub initial_step: f64,
    /// Converged when every vertex lies within this fraction of the bound width of the best vertex
    /// (and the values agree to `f_tol`).
    pub x_tol: f64,
    /// Converged when the worst and best values differ by at most `f_tol · (1 + |f_best|)`. The
    /// default 1e-13 lets a target be hit to ~1e-12 of its ramp, far inside the 1e-6 at which the
    /// ranking calls two desirabilities equal.
    pub f_tol: f64,
    /// Objective evaluations allowed for one simplex run.
    pub max_evals: usize,
    /// Fresh-simplex restarts allowed after the first run in [`NelderMead::minimize_polished`].
    pub max_restarts: usize,
    /// Stop as soon as the best value is at or below this: a feasibility search needs any point
    /// with zero violation, not the best one.
    pub stop_at: f64,
}

impl Default for NelderMead {
    fn default() -> Self {
        NelderMead {
            initial_step: 0.1,
            x_tol: 1e-10,
            f_tol: 1e-13,
            max_evals: 4000,
            max_restarts: 8,
            stop_at: f64::NEG_INFINITY,
        }
    }
}

/// The end of a simplex search.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Minimum {
    /// Best point found, inside the bounds.
    pub x: Vec<f64>,
    /// Objective at `x` (NaN reported as +∞).
    pub f: f64,
    /// Objective evaluations used.
    pub evals: usize,
    /// Whether the tolerances (or `stop_at`) were met before the evaluation budget ran out.
    pub converged: bool,
}

// Standard coefficients: reflection, expansion, contraction, shrink.
const ALPHA: f64 = 1.0;
const GAMMA: f64 = 2.0;
const RHO: f64 = 0.5;
const SIGMA: f64 = 0.5;

/// Evaluates the objective at the free coordinates `z`, writing them into the full point.
struct Counted<'f, F: FnMut(&[f64]) -> f64> {
    f: &'f mut F,
    full: Vec<f64>,
    free: Vec<usize>,
    evals: usize,
}

impl<F: FnMut(&[f64]) -> f64> Counted<'_, F> {
    fn eval(&mut self, z: &[f64]) -> f64 {
        for (&i, &v) in self.free.iter().zip(z) {
            self.full[i] = v;
        }
        self.evals += 1;
        let v = (self.f)(&self.full);
        if v.is_nan() { f64::INFINITY } else { v }
    }

    /// The full point whose free coordinates are `z`.
    fn point(&mut self, z: &[f64]) -> Vec<f64> {
        for (&i, &v) in self.free.iter().zip(z) {
            self.full[i] = v;
        }
        self.full.clone()
    }
}

impl NelderMead {
    /// Minimises `f` inside `bounds` (one `(low, high)` per coordinate) from `x0`, which is clamped
    /// into the box first.
    pub fn minimize<F: FnMut(&[f64]) -> f64>(&self, f: &mut F, x0: &[f64], bounds: &[(f64, f64)]) -> Minimum {
        debug_assert_eq!(x0.len(), bounds.len());
        let full: Vec<f64> = x0.iter().zip(bounds).map(|(&v, &(lo, hi))| v.clamp(lo, hi)).collect();
        let free: Vec<usize> = (0..bounds.len()).filter(|&i| bounds[i].1 > bounds[i].0).collect();
        let lo: Vec<f64> = free.iter().map(|&i| bounds[i].0).collect();
        let hi: Vec<f64> = free.iter().map(|&i| bounds[i].1).collect();
        let n = free.len();
        let z0: Vec<f64> = free.iter().map(|&i| full[i]).collect();
        let mut obj = Counted { f, full, free, evals: 0 };
        let clamp = |z: &mut [f64]| {
            for (d, v) in z.iter_mut().enumerate() {
                *v = v.clamp(lo[d], hi[d]);
            }
        };

        let f0 = obj.eval(&z0);
        if n == 0 || f0 <= self.stop_at {
            let x = obj.full.clone();
            return Minimum { x, f: f0, evals: obj.evals, converged: true };
        }

        // Initial simplex: one step along each free coordinate, inward where the outward step would
        // leave the box.
        let mut simplex: Vec<Vec<f64>> = vec![z0.clone()];
        let mut values = vec![f0];
        for d in 0..n {
            let h = self.initial_step * (hi[d] - lo[d]);
            let mut z = z0.clone();
            z[d] = if z0[d] + h <= hi[d] { z0[d] + h } else { z0[d] - h };
            values.push(obj.eval(&z));
            simplex.push(z);
        }

        let mut order: Vec<usize> = (0..=n).collect();
        let mut converged = false;
        loop {
            // Ties keep the older vertex first (stable sort), so the run is deterministic.
            order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
            let (best, worst, second) = (order[0], order[n], order[n - 1]);
            let f_best = values[best];
            if f_best <= self.stop_at {
                converged = true;
                break;
            }
            let spread = values[worst] - f_best;
            let size = simplex
                .iter()
                .flat_map(|z| {
                    z.iter().zip(&simplex[best]).enumerate().map(|(d, (a, b))| (a - b).abs() / (hi[d] - lo[d]))
                })
                .fold(0.0, f64::max);
            if spread <= self.f_tol * (1.0 + f_best.abs()) && size <= self.x_tol {
                converged = true;
                break;
            }
            if obj.evals >= self.max_evals {
                break;
            }

            let mut centroid = vec![0.0; n];
            for &j in &order[..n] {
                for (c, v) in centroid.iter_mut().zip(&simplex[j]) {
                    *c += v / n as f64;
                }
            }
            let towards = |from: &[f64], coef: f64, to: &[f64]| -> Vec<f64> {
                let mut z: Vec<f64> = from.iter().zip(to).map(|(c, t)| c + coef * (t - c)).collect();
                clamp(&mut z);
                z
            };
            let xr = towards(&centroid, -ALPHA, &simplex[worst]);
            let fr = obj.eval(&xr);
            if fr < f_best {
                let xe = towards(&centroid, GAMMA, &xr);
                let fe = obj.eval(&xe);
                if fe < fr {
                    simplex[worst] = xe;
                    values[worst] = fe;
                } else {
                    simplex[worst] = xr;
                    values[worst] = fr;
                }
                continue;
            }
            if fr < values[second] {
                simplex[worst] = xr;
                values[worst] = fr;
                continue;
            }
            let (xc, fc, accept) = if fr < values[worst] {
                let xc = towards(&centroid, RHO, &xr);
                let fc = obj.eval(&xc);
                (xc, fc, fc <= fr)
            } else {
                let xc = towards(&centroid, RHO, &simplex[worst]);
                let fc = obj.eval(&xc);
                (xc, fc, fc < values[worst])
            };
            if accept {
                simplex[worst] = xc;
                values[worst] = fc;
                continue;
            }
            // Shrink towards the best vertex; convex combinations stay inside the box.
            let anchor = simplex[best].clone();
            for j in 0..=n {
                if j == best {
                    continue;
                }
                for (v, a) in simplex[j].iter_mut().zip(&anchor) {
                    *v = a + SIGMA * (*v - a);
                }
                values[j] = obj.eval(&simplex[j]);
            }
        }
        let best = order[0];
        let x = obj.point(&simplex[best]);
        Minimum { x, f: values[best], evals: obj.evals, converged }
    }

    /// [`NelderMead::minimize`], then restarts with a fresh simplex at the result until a restart no
    /// longer improves the value by more than `f_tol` (at most `max_restarts` times).
    pub fn minimize_polished<F: FnMut(&[f64]) -> f64>(&self, f: &mut F, x0: &[f64], bounds: &[(f64, f64)]) -> Minimum {
        let mut best = self.minimize(f, x0, bounds);
        for _ in 0..self.max_restarts {
            if best.f <= self.stop_at {
                break;
            }
            let next = self.minimize(f, &best.x, bounds);
            let evals = best.evals + next.evals;
            let gain = best.f - next.f;
            if next.f < best.f {
                best = Minimum { evals, ..next };
            } else {
                best.evals = evals;
            }
            if gain.is_nan() || gain <= self.f_tol * (1.0 + best.f.abs()) {
                break;
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn finds_the_interior_minimum_of_a_tilted_quadratic() {
        let mut f = |x: &[f64]| (x[0] - 0.3).powi(2) + 3.0 * (x[1] + 0.2).powi(2) + (x[0] - 0.3) * (x[1] + 0.2);
        let m = NelderMead::default().minimize_polished(&mut f, &[0.0, 0.0], &[(-1.0, 1.0); 2]);
        // The default tolerances resolve a quadratic's minimiser far below 1e-6.
        assert_relative_eq!(m.x[0], 0.3, epsilon = 1e-6);
        assert_relative_eq!(m.x[1], -0.2, epsilon = 1e-6);
        assert!(m.converged);
    }

    #[test]
    fn rosenbrock_valley_is_followed_to_its_end() {
        let mut f = |x: &[f64]| 100.0 * (x[1] - x[0] * x[0]).powi(2) + (1.0 - x[0]).powi(2);
        let nm = NelderMead { max_evals: 20_000, ..NelderMead::default() };
        let m = nm.minimize_polished(&mut f, &[-1.2, 1.0], &[(-2.0, 2.0); 2]);
        // Rosenbrock's curved valley is the classic hard case; 1e-5 is what the simplex reaches.
        assert_relative_eq!(m.x[0], 1.0, epsilon = 1e-5);
        assert_relative_eq!(m.x[1], 1.0, epsilon = 1e-5);
    }

    #[test]
    fn clamping_stops_on_the_face_when_the_minimum_lies_outside() {
        let mut calls_outside = 0;
        let mut f = |x: &[f64]| {
            if x.iter().any(|v| v.abs() > 1.0) {
                calls_outside += 1;
            }
            (x[0] - 3.0).powi(2) + (x[1] - 0.5).powi(2)
        };
        let m = NelderMead::default().minimize_polished(&mut f, &[0.0, 0.0], &[(-1.0, 1.0); 2]);
        assert_eq!(calls_outside, 0, "the objective is only called inside the box");
        assert_eq!(m.x[0], 1.0);
        assert_relative_eq!(m.x[1], 0.5, epsilon = 1e-6);
    }

    #[test]
    fn coordinates_with_equal_bounds_stay_fixed() {
        let mut f = |x: &[f64]| (x[0] - 0.2).powi(2) + (x[1] - 0.9).powi(2) + (x[2] + 0.4).powi(2);
        let m =
            NelderMead::default().minimize_polished(&mut f, &[0.0, 0.0, 0.0], &[(-1.0, 1.0), (0.5, 0.5), (-1.0, 1.0)]);
        assert_eq!(m.x[1], 0.5);
        assert_relative_eq!(m.x[0], 0.2, epsilon = 1e-6);
        assert_relative_eq!(m.x[2], -0.4, epsilon = 1e-6);
        let mut g = |x: &[f64]| x[0];
        let all_fixed = NelderMead::default().minimize(&mut g, &[3.0], &[(0.25, 0.25)]);
        assert_eq!((all_fixed.x[0], all_fixed.evals), (0.25, 1));
    }

    #[test]
    fn stop_at_ends_the_search_at_the_first_good_enough_point() {
        let mut f = |x: &[f64]| (x[0] - 0.5).abs().max(0.0) - 0.1;
        let nm = NelderMead { stop_at: 0.0, ..NelderMead::default() };
        let m = nm.minimize_polished(&mut f, &[-1.0], &[(-1.0, 1.0)]);
        assert!(m.f <= 0.0 && m.converged);
        assert!(m.evals < 40, "stopped early after {} evaluations", m.evals);
    }

    #[test]
    fn nan_values_are_treated_as_worst() {
        let mut f = |x: &[f64]| {
            if x[0] > 0.5 { f64::NAN } else { (x[0] - 0.4).powi(2) }
        };
        let m = NelderMead::default().minimize_polished(&mut f, &[0.0], &[(-1.0, 1.0)]);
        assert_relative_eq!(m.x[0], 0.4, epsilon = 1e-6);
    }
}
