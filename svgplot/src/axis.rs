//! "Nice" axis ticks: multiples of 1, 2 or 5 × 10ᵏ, and their compact labels.

/// Most tick values [`nice_ticks`] returns, whatever the range: a guard against a degenerate step.
const MAX_TICKS: usize = 1000;

/// Tick values on an axis: every multiple of `step` inside a range.
#[derive(Debug, Clone, PartialEq)]
pub struct Ticks {
    /// Distance between ticks: 1, 2 or 5 × 10ᵏ.
    pub step: f64,
    /// The ticks, increasing.
    pub values: Vec<f64>,
}

/// The 1-2-5 step (1, 2 or 5 × 10ᵏ) that cuts `span` into about `target` intervals (the smallest
/// such step at least `span / target`). 1 for a span that is not finite and positive.
pub fn nice_step(span: f64, target: usize) -> f64 {
    let raw = span / target.max(1) as f64;
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let magnitude = 10f64.powf(raw.log10().floor());
    let mantissa = raw / magnitude;
    // A hair of tolerance so that a raw step of exactly 2 × 10ᵏ, computed as 2.0000000000000004,
    // stays 2 rather than becoming 5.
    let nice = [1.0, 2.0, 5.0].into_iter().find(|&m| mantissa <= m * (1.0 + 1e-9)).unwrap_or(10.0);
    let step = nice * magnitude;
    if step.is_finite() && step > 0.0 { step } else { 1.0 }
}

/// The multiples of a 1-2-5 step inside `[lo, hi]` (either order): the step [`nice_step`] chooses
/// for about `target` intervals, or the next smaller 1-2-5 steps until there are at least two
/// ticks. Consecutive ticks are one step apart, and neither end of the range is a step or more
/// from the nearest tick, so the ticks cover the range. Empty when either bound is not finite.
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> Ticks {
    let (lo, hi) = if lo <= hi { (lo, hi) } else { (hi, lo) };
    let mut step = nice_step(hi - lo, target);
    if !(lo.is_finite() && hi.is_finite()) {
        return Ticks { step, values: Vec::new() };
    }
    let mut values = multiples(lo, hi, step);
    // Halving, at most, three times (e.g. 50 → 20 → 10 → 5) is enough to put two multiples in any
    // range at least as long as its step's raw value; a degenerate range keeps what it has.
    for _ in 0..3 {
        if values.len() >= 2 {
            break;
        }
        let smaller = smaller_step(step);
        let more = multiples(lo, hi, smaller);
        if more.len() <= values.len() {
            break;
        }
        (step, values) = (smaller, more);
    }
    Ticks { step, values }
}

/// The multiples of `step` in `[lo, hi]`, by index, not by accumulation, so that rounding does
/// not drift along the axis; zero is exactly zero.
fn multiples(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let first = (lo / step - 1e-9).ceil();
    let last = (hi / step + 1e-9).floor();
    let count = if last >= first { ((last - first) as usize).saturating_add(1).min(MAX_TICKS) } else { 0 };
    (0..count).map(|i| (first + i as f64) * step).map(|v| if v.abs() < 1e-9 * step { 0.0 } else { v }).collect()
}

/// The next smaller 1-2-5 step: 5 → 2, 2 → 1, 1 → 0.5 (× 10ᵏ).
fn smaller_step(step: f64) -> f64 {
    let magnitude = 10f64.powf((step.log10() + 1e-9).floor());
    let mantissa = (step / magnitude).round();
    if mantissa >= 5.0 {
        2.0 * magnitude
    } else if mantissa >= 2.0 {
        magnitude
    } else {
        0.5 * magnitude
    }
}

/// A tick value written compactly for an axis whose ticks are `step` apart: as many decimals as
/// the step needs (`0.3`, not `0.30000000000000004`; `150`, not `150.0`), and in exponent notation
/// (`2.5e-5`, `1.5e6`) when the step is below 10⁻⁴ or the value at least 10⁶. Zero, or a value
/// within rounding of it, is `0`. Empty for a value that is not finite.
pub fn format_tick(value: f64, step: f64) -> String {
    if !value.is_finite() {
        return String::new();
    }
    let step = if step.is_finite() && step > 0.0 { step } else { value.abs().max(1.0) };
    if value.abs() < 1e-9 * step {
        return "0".into();
    }
    // The decade of the step's leading digit; the tolerance absorbs a step like 0.001 computed as
    // 0.0009999999999999998.
    let step_decade = (step.log10() + 1e-9).floor() as i32;
    if step_decade >= -4 && value.abs() < 1e6 {
        let decimals = (-step_decade).max(0) as usize;
        return format!("{value:.decimals$}");
    }
    let value_decade = (value.abs().log10() + 1e-9).floor() as i32;
    let digits = (value_decade - step_decade).max(0) as usize;
    let s = format!("{value:.digits$e}");
    match s.split_once('e') {
        Some((mantissa, exponent)) if mantissa.contains('.') => {
            format!("{}e{exponent}", mantissa.trim_end_matches('0').trim_end_matches('.'))
        }
        _ => s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whether `step` is 1, 2 or 5 × 10ᵏ for an integer k.
    fn is_1_2_5(step: f64) -> bool {
        let magnitude = 10f64.powf(step.log10().floor());
        let mantissa = step / magnitude;
        [1.0, 2.0, 5.0, 10.0].iter().any(|m| (mantissa - m).abs() < 1e-9)
    }

    #[test]
    fn nice_ticks_cover_the_range_with_1_2_5_steps() {
        let ranges = [
            (0.0, 1.0),
            (0.0, 0.7),
            (-3.2, 47.9),
            (-120.0, -3.0),
            (12.5, 13.1),
            (0.0013, 0.0091),
            (1e-7, 3.3e-7),
            (2.0e6, 9.5e6),
            (-0.5, 2.5),
            (31.0, 31.0 + 1e-3),
        ];
        for (lo, hi) in ranges {
            for target in [2, 5, 8] {
                let t = nice_ticks(lo, hi, target);
                assert!(is_1_2_5(t.step), "[{lo}, {hi}] / {target}: step {}", t.step);
                assert!(t.values.len() >= 2 && t.values.len() <= 2 * target + 2, "[{lo}, {hi}] / {target}: {t:?}");
                let (first, last) = (t.values[0], t.values[t.values.len() - 1]);
                let eps = 1e-9 * t.step;
                assert!(first >= lo - eps && first - lo < t.step, "[{lo}, {hi}]: first {first}, {t:?}");
                assert!(last <= hi + eps && hi - last < t.step, "[{lo}, {hi}]: last {last}, {t:?}");
                for w in t.values.windows(2) {
                    assert!((w[1] - w[0] - t.step).abs() < 1e-6 * t.step, "[{lo}, {hi}]: {t:?}");
                }
                for v in &t.values {
                    assert!((v / t.step - (v / t.step).round()).abs() < 1e-6, "{v} is not a multiple of {}", t.step);
                }
            }
        }
    }

    #[test]
    fn reversed_range_gives_the_same_ticks_and_non_finite_none() {
        assert_eq!(nice_ticks(10.0, 0.0, 5), nice_ticks(0.0, 10.0, 5));
        assert_eq!(nice_ticks(0.0, 10.0, 5).values, vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        assert!(nice_ticks(0.0, f64::INFINITY, 5).values.is_empty());
        assert!(nice_ticks(f64::NAN, 1.0, 5).values.is_empty());
        assert_eq!(nice_step(0.0, 5), 1.0);
    }

    #[test]
    fn step_is_the_smallest_1_2_5_step_at_least_span_over_target() {
        assert_eq!(nice_step(10.0, 5), 2.0);
        assert_eq!(nice_step(10.0, 4), 5.0);
        assert_eq!(nice_step(10.0, 10), 1.0);
        assert_eq!(nice_step(0.7, 5), 0.2);
        assert_eq!(nice_step(700.0, 2), 500.0);
    }

    #[test]
    fn a_range_that_one_step_would_leave_with_one_tick_gets_a_smaller_step() {
        // 51.1 / 2 asks for a step of 50, which puts only 0 in the range.
        let t = nice_ticks(-3.2, 47.9, 2);
        assert_eq!((t.step, t.values), (20.0, vec![0.0, 20.0, 40.0]));
        assert_eq!(smaller_step(1.0), 0.5);
        assert_eq!(smaller_step(0.02), 0.01);
    }

    #[test]
    fn tick_labels_are_compact() {
        assert_eq!(format_tick(0.1 + 0.2, 0.1), "0.3");
        assert_eq!(format_tick(150.0, 50.0), "150");
        assert_eq!(format_tick(-2.5, 0.5), "-2.5");
        assert_eq!(format_tick(-1e-17, 0.1), "0");
        assert_eq!(format_tick(0.004, 0.002), "0.004");
        assert_eq!(format_tick(2.5e-5, 5e-6), "2.5e-5");
        assert_eq!(format_tick(2e6, 1e6), "2e6");
        assert_eq!(format_tick(1.5e6, 5e5), "1.5e6");
        assert_eq!(format_tick(f64::NAN, 1.0), "");
    }
}
