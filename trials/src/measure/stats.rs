//! Small order statistics shared by the measurements. Inputs are finite (callers validate).

/// The `q`-quantile of `values` (`q` in [0, 1]) by linear interpolation between order statistics
/// (Hyndman & Fan type 7, the default of R and NumPy). Reorders `values`; `None` when empty.
pub(crate) fn quantile(values: &mut [f64], q: f64) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let n = values.len();
    let h = q.clamp(0.0, 1.0) * (n - 1) as f64;
    let lo = h.floor() as usize;
    let (_, &mut a, upper) = values.select_nth_unstable_by(lo, f64::total_cmp);
    if lo + 1 == n || h == lo as f64 {
        return Some(a);
    }
    // The next order statistic is the smallest of the upper part.
    let b = upper.iter().copied().fold(f64::INFINITY, f64::min);
    Some(a + (h - lo as f64) * (b - a))
}

/// The median of `values` (the mean of the two middle ones for an even count). Reorders `values`.
pub(crate) fn median(values: &mut [f64]) -> Option<f64> {
    quantile(values, 0.5)
}

/// Mean and sample standard deviation (divisor n − 1; zero for a single value). `None` when empty.
pub(crate) fn mean_sd(values: impl Iterator<Item = f64> + Clone) -> Option<(f64, f64)> {
    let (n, sum) = values.clone().fold((0usize, 0.0), |(n, s), v| (n + 1, s + v));
    if n == 0 {
        return None;
    }
    let mean = sum / n as f64;
    if n == 1 {
        return Some((mean, 0.0));
    }
    let ss: f64 = values.map(|v| (v - mean).powi(2)).sum();
    Some((mean, (ss / (n - 1) as f64).sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantile_interpolates_between_order_statistics_like_numpy() {
        let mut v = vec![4.0, 1.0, 3.0, 2.0, 5.0];
        assert_eq!(quantile(&mut v, 0.0), Some(1.0));
        assert_eq!(quantile(&mut v, 1.0), Some(5.0));
        assert_eq!(quantile(&mut v, 0.5), Some(3.0));
        // numpy.quantile([1,2,3,4,5], 0.95) = 4.8
        assert!((quantile(&mut v, 0.95).unwrap() - 4.8).abs() < 1e-12);
        assert_eq!(median(&mut [2.0, 1.0, 4.0, 3.0]), Some(2.5));
        assert_eq!(quantile(&mut [], 0.5), None);
    }

    #[test]
    fn mean_sd_uses_the_sample_divisor() {
        let (m, s) = mean_sd([2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0].into_iter()).unwrap();
        assert_eq!(m, 5.0);
        // Sum of squares 32 over n − 1 = 7.
        assert!((s - (32.0f64 / 7.0).sqrt()).abs() < 1e-12);
        assert_eq!(mean_sd([3.0].into_iter()), Some((3.0, 0.0)));
        assert_eq!(mean_sd(std::iter::empty()), None);
    }
}
