//! A straight line fitted so that a few wild points do not move it: a Theil–Sen start refined by
//! iteratively reweighted least squares with Tukey's bisquare weights.
//!
//! Theil–Sen (the median of all pairwise slopes; Theil 1950, Sen 1968) tolerates up to ~29% of
//! outliers and needs no scale, so it is a safe start. It is, however, inefficient on clean data
//! (it uses medians), so the fit is refined by an M-estimator: Tukey's bisquare with the usual
//! tuning constant c = 4.685 (95% efficiency for Gaussian residuals; Beaton & Tukey 1974), the
//! residual scale re-estimated each iteration as 1.4826 × the median absolute deviation. Points
//! with a residual beyond c scales get zero weight: they are the outliers, and the goodness of
//! fit (R², RMSE) is reported over the remaining inliers.

use serde::{Deserialize, Serialize};

use super::stats::median;

/// Tukey bisquare tuning constant, in residual scales (95% Gaussian efficiency).
const TUKEY_C: f64 = 4.685;
/// MAD → standard deviation for Gaussian residuals (1 / Φ⁻¹(3/4)).
const MAD_TO_SD: f64 = 1.4826;
/// IRLS iterations at most; it converges in well under 20 on pile profiles.
const MAX_ITERATIONS: usize = 50;

/// A line `y = intercept + slope · x` fitted robustly, with its goodness of fit over the inliers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LineFit {
    /// dy/dx, in the units of y per unit of x.
    pub slope: f64,
    /// y at x = 0, in the units of y.
    pub intercept: f64,
    /// Coefficient of determination over the inliers, 1 − SSres/SStot, dimensionless.
    pub r_squared: f64,
    /// Root-mean-square residual over the inliers, in the units of y.
    pub rmse: f64,
    /// Points given to the fit.
    pub points: usize,
    /// Points with a non-zero final bisquare weight (the others are outliers).
    pub inliers: usize,
}

/// Fits a line robustly through `(x[i], y[i])`. `None` when there are fewer than two points, the
/// lengths differ, a value is not finite, or all `x` are equal (no slope is defined).
pub fn fit_line_robust(x: &[f64], y: &[f64]) -> Option<LineFit> {
    let n = x.len();
    if n < 2 || y.len() != n || x.iter().chain(y).any(|v| !v.is_finite()) {
        return None;
    }
    let (mut slope, mut intercept) = theil_sen(x, y)?;
    let y_range = y.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b)) - y.iter().fold(f64::INFINITY, |a, &b| a.min(b));
    // A scale this small means the points lie on the line to rounding: stop reweighting.
    let tiny_scale = 1e-12 * (y_range + y.iter().map(|v| v.abs()).fold(0.0, f64::max)).max(f64::MIN_POSITIVE);
    let mut weights = vec![1.0; n];
    let mut residuals = vec![0.0; n];
    for _ in 0..MAX_ITERATIONS {
        for i in 0..n {
            residuals[i] = y[i] - (intercept + slope * x[i]);
        }
        let scale = MAD_TO_SD * mad(&residuals);
        if scale <= tiny_scale {
            weights.iter_mut().zip(&residuals).for_each(|(w, r)| *w = if r.abs() <= tiny_scale { 1.0 } else { 0.0 });
            break;
        }
        for (w, r) in weights.iter_mut().zip(&residuals) {
            let u = r / (TUKEY_C * scale);
            *w = if u.abs() < 1.0 { (1.0 - u * u).powi(2) } else { 0.0 };
        }
        let Some((s, c)) = weighted_least_squares(x, y, &weights) else { break };
        let converged = (s - slope).abs() <= 1e-12 * (1.0 + slope.abs())
            && (c - intercept).abs() <= 1e-12 * (1.0 + intercept.abs() + y_range);
        slope = s;
        intercept = c;
        if converged {
            break;
        }
    }
    Some(goodness(x, y, &weights, slope, intercept))
}

/// Above this many points the start uses Theil's own pairing instead of all pairs.
const ALL_PAIRS_MAX: usize = 1000;

/// The Theil–Sen line: the median pairwise slope and the median intercept. Up to
/// [`ALL_PAIRS_MAX`] points all n(n − 1)/2 pairs are used (Sen 1968); beyond, the memory and time
/// of all pairs grow too fast, and the slopes are those of Theil's (1950) original pairing, the
/// points sorted by x and each paired with the one n/2 places later, which keeps the breakdown
/// point at 25% and costs O(n log n).
fn theil_sen(x: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let n = x.len();
    let mut slopes = Vec::new();
    let mut push = |i: usize, j: usize| {
        let dx = x[j] - x[i];
        if dx != 0.0 {
            slopes.push((y[j] - y[i]) / dx);
        }
    };
    if n <= ALL_PAIRS_MAX {
        for i in 0..n {
            for j in i + 1..n {
                push(i, j);
            }
        }
    } else {
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
        let half = n / 2;
        for k in 0..n - half {
            push(order[k], order[k + half]);
        }
    }
    let slope = median(&mut slopes)?;
    let mut offsets: Vec<f64> = x.iter().zip(y).map(|(xi, yi)| yi - slope * xi).collect();
    Some((slope, median(&mut offsets)?))
}

/// The median absolute deviation from the median.
fn mad(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    let m = median(&mut v).unwrap_or(0.0);
    v.iter_mut().for_each(|r| *r = (*r - m).abs());
    median(&mut v).unwrap_or(0.0)
}

/// Weighted least-squares line; `None` when the weighted x has no spread.
fn weighted_least_squares(x: &[f64], y: &[f64], w: &[f64]) -> Option<(f64, f64)> {
    let sw: f64 = w.iter().sum();
    if sw <= 0.0 {
        return None;
    }
    let mx = x.iter().zip(w).map(|(a, b)| a * b).sum::<f64>() / sw;
    let my = y.iter().zip(w).map(|(a, b)| a * b).sum::<f64>() / sw;
    let (mut sxx, mut sxy) = (0.0, 0.0);
    for i in 0..x.len() {
        sxx += w[i] * (x[i] - mx).powi(2);
        sxy += w[i] * (x[i] - mx) * (y[i] - my);
    }
    // Relative test: x spread vanishing against the x magnitude means no slope is defined.
    if sxx <= 1e-24 * sw * (mx * mx).max(f64::MIN_POSITIVE) || sxx == 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    Some((slope, my - slope * mx))
}

fn goodness(x: &[f64], y: &[f64], w: &[f64], slope: f64, intercept: f64) -> LineFit {
    let inl: Vec<usize> = (0..x.len()).filter(|&i| w[i] > 0.0).collect();
    let k = inl.len().max(1) as f64;
    let my = inl.iter().map(|&i| y[i]).sum::<f64>() / k;
    let ss_res: f64 = inl.iter().map(|&i| (y[i] - intercept - slope * x[i]).powi(2)).sum();
    let ss_tot: f64 = inl.iter().map(|&i| (y[i] - my).powi(2)).sum();
    LineFit {
        slope,
        intercept,
        r_squared: if ss_tot > 0.0 { 1.0 - ss_res / ss_tot } else { 1.0 },
        rmse: (ss_res / k).sqrt(),
        points: x.len(),
        inliers: inl.len(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use dem_core::factory::SplitMix64;

    #[test]
    fn exact_line_is_recovered_with_unit_r_squared() {
        let x: Vec<f64> = (0..20).map(|i| i as f64 * 0.5).collect();
        let y: Vec<f64> = x.iter().map(|x| 3.0 - 0.7 * x).collect();
        let fit = fit_line_robust(&x, &y).unwrap();
        // Exact data: only rounding separates the fit from the truth.
        assert_relative_eq!(fit.slope, -0.7, epsilon = 1e-12);
        assert_relative_eq!(fit.intercept, 3.0, epsilon = 1e-12);
        assert_relative_eq!(fit.r_squared, 1.0, epsilon = 1e-12);
        assert_eq!((fit.points, fit.inliers), (20, 20));
    }

    #[test]
    fn a_quarter_of_wild_points_do_not_move_the_line() {
        let mut rng = SplitMix64::new(17);
        let x: Vec<f64> = (0..60).map(|i| i as f64).collect();
        let mut y: Vec<f64> = x.iter().map(|x| 1.0 + 0.5 * x + 0.05 * rng.standard_normal()).collect();
        for i in (0..60).step_by(4) {
            y[i] += 20.0 + 10.0 * rng.next_f64();
        }
        let fit = fit_line_robust(&x, &y).unwrap();
        // Noise sd 0.05 over a span of 60: slope standard error ≈ 0.05/(60·√(45/12)) ≈ 4e-4.
        assert!((fit.slope - 0.5).abs() < 2e-3, "{fit:?}");
        assert_eq!(fit.inliers, 45, "the 15 wild points are rejected: {fit:?}");
        // Ordinary least squares is pulled far off by the same points.
        let ols = weighted_least_squares(&x, &y, &[1.0; 60]).unwrap();
        assert!((ols.1 - 1.0).abs() > 3.0, "{ols:?}");
    }

    #[test]
    fn many_points_use_theils_pairing_and_still_reject_outliers() {
        let mut rng = SplitMix64::new(19);
        let n = 20_000;
        let x: Vec<f64> = (0..n).map(|_| rng.uniform(0.0, 10.0)).collect();
        let mut y: Vec<f64> = x.iter().map(|x| -2.0 + 0.3 * x + 0.01 * rng.standard_normal()).collect();
        y.iter_mut().step_by(5).for_each(|v| *v += 5.0);
        let fit = fit_line_robust(&x, &y).unwrap();
        // Slope standard error ≈ 0.01 / (2.9 · √16000) ≈ 3e-5.
        assert!((fit.slope - 0.3).abs() < 2e-4 && (fit.intercept + 2.0).abs() < 1e-3, "{fit:?}");
        assert_eq!(fit.inliers, 16_000, "{fit:?}");
    }

    #[test]
    fn degenerate_inputs_give_none() {
        assert!(fit_line_robust(&[], &[]).is_none());
        assert!(fit_line_robust(&[1.0], &[1.0]).is_none());
        assert!(fit_line_robust(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]).is_none());
        assert!(fit_line_robust(&[1.0, 2.0], &[1.0]).is_none());
        assert!(fit_line_robust(&[1.0, f64::NAN], &[1.0, 2.0]).is_none());
    }
}
