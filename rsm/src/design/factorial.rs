//! The three-level full factorial design, 3^k runs.
//!
//! Every combination of the levels −1, 0, +1: the simplest design that estimates a full quadratic,
//! and the most expensive (27 runs for 3 factors against 17 for a Box–Behnken design, 2187 for 7).

use super::{Design, DesignKind, PointType};
use crate::error::Result;
use crate::factor::{Factor, check_factors};

/// Fewest and most factors a three-level factorial is built for (3^7 = 2187 runs is already more DEM
/// simulations than a calibration study affords).
const MIN_FACTORS: usize = 2;
const MAX_FACTORS: usize = 7;

/// All 3^k points in standard order, the first factor changing fastest through −1, 0, +1.
pub(crate) fn full_pattern(k: usize) -> Vec<Vec<i8>> {
    let n = 3usize.pow(k as u32);
    (0..n)
        .map(|i| {
            let mut rest = i;
            (0..k)
                .map(|_| {
                    let level = (rest % 3) as i8 - 1;
                    rest /= 3;
                    level
                })
                .collect()
        })
        .collect()
}

/// A three-level full factorial for 2 to 7 factors in standard order, then `center_points` extra
/// replicates of the centre (`None` = 0: the 3^k already contain one centre point; add replicates to
/// estimate pure error).
///
/// The all-zero point of the 3^k is typed [`PointType::Center`], every other point
/// [`PointType::Factorial`].
///
/// Errors: [`RsmError::FactorCount`](crate::RsmError::FactorCount) outside 2..=7 factors,
/// [`RsmError::Factor`](crate::RsmError::Factor) for a duplicated name.
pub fn factorial3(factors: Vec<Factor>, center_points: Option<usize>) -> Result<Design> {
    check_factors("Three-level factorial", &factors, MIN_FACTORS, MAX_FACTORS)?;
    let k = factors.len();
    let mut coded: Vec<(PointType, Vec<f64>)> = full_pattern(k)
        .into_iter()
        .map(|run| {
            let t = if run.iter().all(|&s| s == 0) { PointType::Center } else { PointType::Factorial };
            (t, run.into_iter().map(f64::from).collect())
        })
        .collect();
    coded.extend((0..center_points.unwrap_or(0)).map(|_| (PointType::Center, vec![0.0; k])));
    Ok(Design::from_coded(DesignKind::Factorial3, factors, coded))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    fn abstract_factors(k: usize) -> Vec<Factor> {
        (0..k).map(|i| Factor::new(crate::factor::letter(i).to_string(), -1.0, 1.0).unwrap()).collect()
    }

    #[test]
    fn run_counts_are_three_to_the_k_plus_extra_centres() {
        for k in 2..=7 {
            let d = factorial3(abstract_factors(k), None).unwrap();
            assert_eq!(d.len(), 3usize.pow(k as u32));
            assert_eq!(d.center_points(), 1);
        }
        let d = factorial3(abstract_factors(3), Some(4)).unwrap();
        assert_eq!((d.len(), d.center_points()), (31, 5));
        assert_eq!(d.name(), "Three-level factorial, 3 factors, 26 factorial + 5 centre = 31 runs");
    }

    #[test]
    fn every_point_is_distinct_and_every_column_balanced() {
        for k in 2..=7 {
            let d = factorial3(abstract_factors(k), None).unwrap();
            let distinct: HashSet<Vec<i64>> =
                d.points.iter().map(|p| p.coded.iter().map(|&c| c as i64).collect()).collect();
            assert_eq!(distinct.len(), d.len());
            for j in 0..k {
                assert_eq!(d.points.iter().map(|p| p.coded[j]).sum::<f64>(), 0.0, "{k} factors, column {j}");
            }
        }
    }

    #[test]
    fn standard_order_changes_the_first_factor_fastest() {
        let d = factorial3(abstract_factors(2), None).unwrap();
        let first: Vec<Vec<f64>> = d.points[..4].iter().map(|p| p.coded.clone()).collect();
        assert_eq!(first, vec![vec![-1.0, -1.0], vec![0.0, -1.0], vec![1.0, -1.0], vec![-1.0, 0.0]]);
        assert_eq!(d.points[4].point_type, PointType::Center);
    }

    #[test]
    fn one_or_eight_factors_are_refused() {
        for k in [1, 8] {
            let e = factorial3(abstract_factors(k), None).unwrap_err();
            assert_eq!(e.to_string(), format!("Three-level factorial needs 2 to 7 factors, got {k}"));
        }
    }
}
