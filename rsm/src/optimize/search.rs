//! The multi-start search for the most desirable points: start points, the search objective, the
//! projection toward a preferred point, and the ranking of the local optima.
//!
//! The simplex minimises `−D` where the overall desirability D is positive. Where D = 0 (some
//! prediction outside its acceptable limits) it minimises instead the summed shortfall of the
//! predictions outside their limits, in units of each response's acceptable width. The two pieces
//! meet at 0 on the edge of the acceptable region, so the objective is continuous, and a start far
//! from the target still slopes toward it instead of sitting on a plateau of zeros.

use super::Predictor;
use super::desirability::{Overall, ResponseGoal};
use super::nelder_mead::NelderMead;
use crate::rng::SplitMix64;
use std::cmp::Ordering;

/// Two overall desirabilities closer than this are equally good: the ranking then prefers the point
/// nearest `prefer`, or the most precise prediction.
pub(crate) const TIE: f64 = 1e-6;

/// The responses to optimise and the coded box to search.
pub(crate) struct Problem<'a> {
    pub responses: &'a [(&'a dyn Predictor, ResponseGoal)],
    pub bounds: Vec<(f64, f64)>,
    /// Confidence level of the intervals used to break ties.
    pub level: f64,
}

/// One local optimum (or projected point) with its objective value.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Candidate {
    pub x: Vec<f64>,
    pub f: f64,
}

impl Problem<'_> {
    /// The search objective: `−D` where D > 0, else the summed shortfall (≥ 0).
    pub fn objective(&self, x: &[f64]) -> f64 {
        let mut overall = Overall::default();
        let mut shortfall = 0.0;
        for (p, g) in self.responses {
            let y = p.predict(x);
            overall.add(g.desirability(y), g.importance);
            shortfall += g.shortfall(y);
        }
        let d = overall.value();
        if d > 0.0 { -d } else { shortfall }
    }

    /// How imprecise the model is at `x`: the confidence-interval widths of the mean predictions,
    /// each in units of its response's acceptable width, summed over responses.
    pub fn imprecision(&self, x: &[f64]) -> f64 {
        self.responses
            .iter()
            .map(|(p, g)| {
                let iv = p.intervals(x, self.level);
                (iv.ci_high - iv.ci_low) / (g.upper - g.lower)
            })
            .sum()
    }

    fn clamp(&self, x: &[f64]) -> Vec<f64> {
        x.iter().zip(&self.bounds).map(|(&v, &(lo, hi))| v.clamp(lo, hi)).collect()
    }
}

/// Coded Euclidean distance.
pub(crate) fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt()
}

/// `starts` start points: the box centre, then the corners (all 2^k when at most 4 factors are free
/// and there is room, else a seeded subset of at most half the remaining starts), then seeded
/// uniform random points.
pub(crate) fn start_points(bounds: &[(f64, f64)], starts: usize, rng: &mut SplitMix64) -> Vec<Vec<f64>> {
    let centre: Vec<f64> = bounds.iter().map(|&(lo, hi)| 0.5 * (lo + hi)).collect();
    let free: Vec<usize> = (0..bounds.len()).filter(|&i| bounds[i].1 > bounds[i].0).collect();
    let mut points = vec![centre.clone()];
    let room = starts.saturating_sub(1);
    let corner = |high: &[bool]| -> Vec<f64> {
        let mut x = centre.clone();
        for (&i, &h) in free.iter().zip(high) {
            x[i] = if h { bounds[i].1 } else { bounds[i].0 };
        }
        x
    };
    let k = free.len();
    if k > 0 && k <= 4 {
        let mut masks: Vec<u32> = (0..1u32 << k).collect();
        if masks.len() > room {
            rng.shuffle(&mut masks);
            masks.truncate(room);
        }
        for m in masks {
            let high: Vec<bool> = (0..k).map(|d| m >> d & 1 == 1).collect();
            points.push(corner(&high));
        }
    } else if k > 4 {
        let want = room / 2;
        let mut chosen: Vec<Vec<bool>> = Vec::new();
        let mut attempts = 0;
        while chosen.len() < want && attempts < 20 * want {
            attempts += 1;
            let high: Vec<bool> = (0..k).map(|_| rng.next_u64() & 1 == 1).collect();
            if !chosen.contains(&high) {
                chosen.push(high);
            }
        }
        points.extend(chosen.iter().map(|h| corner(h)));
    }
    while points.len() < starts {
        points.push(bounds.iter().map(|&(lo, hi)| lo + (hi - lo) * rng.next_f64()).collect());
    }
    points.truncate(starts.max(1));
    points
}

/// A polished simplex search of the objective from every start.
pub(crate) fn local_optima(problem: &Problem, starts: &[Vec<f64>], nm: &NelderMead) -> Vec<Candidate> {
    let mut objective = |x: &[f64]| problem.objective(x);
    starts
        .iter()
        .map(|x0| {
            let m = nm.minimize_polished(&mut objective, x0, &problem.bounds);
            Candidate { x: m.x, f: m.f }
        })
        .collect()
}

/// The point nearest `prefer` (coded distance) that is as desirable as the best found, within a
/// tenth of [`TIE`], so that the ranking counts it as equally good.
///
/// An exact-penalty search, `‖x − prefer‖ + μ · max(0, objective(x) − goal)` with μ raised from 1
/// to 1e5, run from `prefer` and from the three nearest equally good optima; a result still short of
/// the goal is pulled back along the segment to the nearest equally good optimum, by bisection, to
/// the first point that reaches it.
pub(crate) fn project_toward(
    problem: &Problem,
    prefer: &[f64],
    best_f: f64,
    found: &[Candidate],
    nm: &NelderMead,
) -> Option<Candidate> {
    let goal = best_f + 0.1 * TIE;
    let p = problem.clamp(prefer);
    let mut good: Vec<&Candidate> = found.iter().filter(|c| c.f <= goal).collect();
    if good.is_empty() {
        return None;
    }
    good.sort_by(|a, b| distance(&a.x, &p).total_cmp(&distance(&b.x, &p)));
    let mut starts = vec![p.clone()];
    starts.extend(good.iter().take(3).map(|c| c.x.clone()));

    let mut best: Option<Candidate> = None;
    for start in starts {
        let mut x = start;
        for mu in [1.0, 10.0, 100.0, 1e3, 1e4, 1e5] {
            let mut penalised = |z: &[f64]| distance(z, &p) + mu * (problem.objective(z) - goal).max(0.0);
            x = nm.minimize_polished(&mut penalised, &x, &problem.bounds).x;
        }
        let mut f = problem.objective(&x);
        if f > goal {
            // Pull back toward the nearest equally good optimum: `a` misses the goal, `b` meets it.
            let anchor = good.iter().min_by(|a, b| distance(&a.x, &x).total_cmp(&distance(&b.x, &x)))?;
            let (mut a, mut b) = (x.clone(), anchor.x.clone());
            for _ in 0..60 {
                let m: Vec<f64> = a.iter().zip(&b).map(|(u, v)| 0.5 * (u + v)).collect();
                if problem.objective(&m) <= goal {
                    b = m;
                } else {
                    a = m;
                }
            }
            x = b;
            f = problem.objective(&x);
        }
        let better = match &best {
            None => true,
            Some(c) => distance(&x, &p) < distance(&c.x, &p),
        };
        if better {
            best = Some(Candidate { x, f });
        }
    }
    best
}

fn lexicographic(a: &[f64], b: &[f64]) -> Ordering {
    a.iter().zip(b).map(|(x, y)| x.total_cmp(y)).find(|o| o.is_ne()).unwrap_or(Ordering::Equal)
}

/// Ranks the candidates and drops duplicates.
///
/// Candidates are ordered by objective (D descending). A run of candidates whose objective lies
/// within [`TIE`] of the run's best is equally desirable; inside it they are ordered by distance to
/// `prefer` when given, else by [`Problem::imprecision`] (narrowest confidence interval of the mean
/// first: where the model is most precise), then by coordinates so that the order is total. Then,
/// in that order, a candidate closer than `distinct` (coded) to one already kept is dropped, and at
/// most `max` are returned.
pub(crate) fn rank(
    problem: &Problem,
    mut candidates: Vec<Candidate>,
    prefer: Option<&[f64]>,
    distinct: f64,
    max: usize,
) -> Vec<Candidate> {
    candidates.sort_by(|a, b| a.f.total_cmp(&b.f).then_with(|| lexicographic(&a.x, &b.x)));
    let key = |c: &Candidate| match prefer {
        Some(p) => distance(&c.x, p),
        None => problem.imprecision(&c.x),
    };
    let mut keyed: Vec<(f64, Candidate)> = candidates.into_iter().map(|c| (key(&c), c)).collect();
    let mut start = 0;
    while start < keyed.len() {
        let top = keyed[start].1.f;
        // The run always holds its first candidate, even when `top + TIE` does not exceed `top`
        // (an objective of +∞ where every prediction was non-finite).
        let end = start + 1 + keyed[start + 1..].iter().take_while(|(_, c)| c.f < top + TIE).count();
        keyed[start..end].sort_by(|(ka, a), (kb, b)| {
            ka.total_cmp(kb).then_with(|| a.f.total_cmp(&b.f)).then_with(|| lexicographic(&a.x, &b.x))
        });
        start = end;
    }
    let mut kept: Vec<Candidate> = Vec::new();
    for (_, c) in keyed {
        if kept.len() == max {
            break;
        }
        if kept.iter().all(|k| distance(&k.x, &c.x) >= distinct) {
            kept.push(c);
        }
    }
    kept
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optimize::Intervals;

    /// y = x0 + x1 with intervals whose width grows away from x1 = 0.5.
    struct Plane;
    impl Predictor for Plane {
        fn n_factors(&self) -> usize {
            2
        }
        fn predict(&self, x: &[f64]) -> f64 {
            x[0] + x[1]
        }
        fn intervals(&self, x: &[f64], _level: f64) -> Intervals {
            let h = 0.1 + (x[1] - 0.5).powi(2);
            let y = self.predict(x);
            Intervals { ci_low: y - h, ci_high: y + h, pi_low: y - 2.0 * h, pi_high: y + 2.0 * h }
        }
    }

    fn plane_problem<'a>(responses: &'a [(&'a dyn Predictor, ResponseGoal)]) -> Problem<'a> {
        Problem { responses, bounds: vec![(-1.0, 1.0); 2], level: 0.95 }
    }

    #[test]
    fn starts_are_centre_then_all_corners_then_random_points() {
        let mut rng = SplitMix64::new(1);
        let pts = start_points(&[(-1.0, 1.0); 3], 12, &mut rng);
        assert_eq!(pts.len(), 12);
        assert_eq!(pts[0], vec![0.0; 3]);
        for p in &pts[1..9] {
            assert!(p.iter().all(|v| v.abs() == 1.0), "{p:?}");
        }
        let mut corners = pts[1..9].to_vec();
        corners.sort_by(|a, b| lexicographic(a, b));
        corners.dedup();
        assert_eq!(corners.len(), 8);
        for p in &pts[9..] {
            assert!(p.iter().all(|v| v.abs() < 1.0));
        }
    }

    #[test]
    fn few_starts_take_a_seeded_subset_of_corners() {
        let a = start_points(&[(-1.0, 1.0); 4], 5, &mut SplitMix64::new(9));
        let b = start_points(&[(-1.0, 1.0); 4], 5, &mut SplitMix64::new(9));
        assert_eq!(a, b);
        assert_eq!(a.len(), 5);
        assert!(a[1..].iter().all(|p| p.iter().all(|v| v.abs() == 1.0)));
        let many = start_points(&[(-1.0, 1.0); 6], 20, &mut SplitMix64::new(9));
        assert_eq!(many.len(), 20);
        let corners = many.iter().filter(|p| p.iter().all(|v| v.abs() == 1.0)).count();
        assert_eq!(corners, 9, "half the remaining 19 starts, rounded down");
    }

    #[test]
    fn starts_respect_narrowed_and_fixed_bounds() {
        let bounds = [(-0.5, 0.2), (0.3, 0.3)];
        for p in start_points(&bounds, 10, &mut SplitMix64::new(4)) {
            assert!((-0.5..=0.2).contains(&p[0]) && p[1] == 0.3, "{p:?}");
        }
    }

    #[test]
    fn objective_slopes_toward_the_target_where_desirability_is_zero() {
        let plane = Plane;
        let responses: Vec<(&dyn Predictor, ResponseGoal)> = vec![(&plane, ResponseGoal::target("y", 1.5, 1.0, 2.0))];
        let problem = plane_problem(&responses);
        let far = problem.objective(&[-1.0, -1.0]);
        let nearer = problem.objective(&[0.0, 0.0]);
        assert!(far > nearer && nearer > 0.0, "{far} {nearer}");
        assert_eq!(problem.objective(&[0.5, 0.5]), 0.0, "on the lower limit D = 0 and the shortfall is 0");
        assert_eq!(problem.objective(&[0.75, 0.75]), -1.0);
    }

    #[test]
    fn equally_desirable_solutions_rank_by_narrowest_confidence_interval() {
        let plane = Plane;
        let responses: Vec<(&dyn Predictor, ResponseGoal)> = vec![(&plane, ResponseGoal::target("y", 1.0, 0.0, 2.0))];
        let problem = plane_problem(&responses);
        let on_target = |x1: f64| Candidate { x: vec![1.0 - x1, x1], f: -1.0 };
        let cands = vec![on_target(0.0), on_target(0.9), on_target(0.45), Candidate { x: vec![0.0, 0.0], f: -0.5 }];
        let ranked = rank(&problem, cands, None, 0.05, 10);
        let x1: Vec<f64> = ranked.iter().map(|c| c.x[1]).collect();
        assert_eq!(x1, vec![0.45, 0.9, 0.0, 0.0]);
    }

    #[test]
    fn prefer_orders_ties_by_distance_and_duplicates_are_dropped() {
        let plane = Plane;
        let responses: Vec<(&dyn Predictor, ResponseGoal)> = vec![(&plane, ResponseGoal::target("y", 1.0, 0.0, 2.0))];
        let problem = plane_problem(&responses);
        let c = |x0: f64, x1: f64, f: f64| Candidate { x: vec![x0, x1], f };
        let cands = vec![c(1.0, 0.0, -1.0), c(0.0, 1.0, -1.0 + 0.5e-6), c(0.01, 0.99, -1.0), c(0.5, 0.5, -0.9)];
        let ranked = rank(&problem, cands, Some(&[0.0, 1.0]), 0.05, 10);
        assert_eq!(ranked.len(), 3, "(0.01, 0.99) is a duplicate of (0, 1)");
        assert_eq!(ranked[0].x, vec![0.0, 1.0], "within the tie, nearest to prefer wins");
        assert_eq!(ranked[1].x, vec![1.0, 0.0]);
        assert_eq!(ranked[2].x, vec![0.5, 0.5]);
        assert_eq!(rank(&problem, ranked, None, 0.05, 2).len(), 2);
    }

    #[test]
    fn projection_finds_the_nearest_equally_desirable_point() {
        let plane = Plane;
        let responses: Vec<(&dyn Predictor, ResponseGoal)> = vec![(&plane, ResponseGoal::target("y", 1.0, 0.0, 2.0))];
        let problem = plane_problem(&responses);
        let nm = NelderMead::default();
        let found = local_optima(&problem, &start_points(&problem.bounds, 6, &mut SplitMix64::new(2)), &nm);
        let best_f = found.iter().map(|c| c.f).fold(f64::INFINITY, f64::min);
        let p = project_toward(&problem, &[0.0, 0.0], best_f, &found, &nm).unwrap();
        // The nearest point of the line x0 + x1 = 1 to the origin is (0.5, 0.5).
        assert!((p.x[0] - 0.5).abs() < 1e-4 && (p.x[1] - 0.5).abs() < 1e-4, "{:?}", p.x);
        assert!(p.f <= best_f + TIE);
    }
}
