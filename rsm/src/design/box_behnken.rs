//! Box–Behnken designs (Box, G.E.P. & Behnken, D.W. 1960, "Some new three level designs for the
//! study of quantitative variables", Technometrics 2(4), 455–475).
//!
//! Each design is a set of blocks of factors; every block is a two-level factorial at ±1 on its
//! factors with all other factors at 0, and centre points are added at the end. No run sits at a
//! corner of the cube, which suits DEM parameters whose extreme combinations (high friction with high
//! cohesion, say) make slow or unstable simulations.
//!
//! | factors | blocks | edge runs | default centre points | total |
//! |---|---|---|---|---|
//! | 3 | all 3 pairs | 12 | 5 | 17 (the paper's Table 4) |
//! | 4 | all 6 pairs | 24 | 5 | 29 (the paper's Table 3) |
//! | 5 | all 10 pairs | 40 | 6 | 46 |
//! | 6 | six triples, partially balanced | 48 | 6 | 54 |
//! | 7 | seven triples, balanced incomplete blocks | 56 | 6 | 62 |

use super::{Design, DesignKind, PointType};
use crate::error::Result;
use crate::factor::{Factor, check_factors};

/// Box & Behnken's 6-factor design: six blocks of three factors (0-based), each pair of factors
/// together in at least one block and the pairs (1,4), (2,5), (3,6) in two.
const BLOCKS_6: [[usize; 3]; 6] = [[0, 1, 3], [1, 2, 4], [2, 3, 5], [0, 3, 4], [1, 4, 5], [0, 2, 5]];

/// Box & Behnken's 7-factor design: the balanced incomplete block design of seven blocks of three
/// (the Fano plane), each pair of factors together in exactly one block.
const BLOCKS_7: [[usize; 3]; 7] = [[3, 4, 5], [0, 5, 6], [1, 4, 6], [0, 1, 3], [2, 3, 6], [0, 2, 4], [1, 2, 5]];

/// Fewest and most factors a Box–Behnken design is built for.
const MIN_FACTORS: usize = 3;
const MAX_FACTORS: usize = 7;

/// Blocks of factors (0-based) for `k` factors: all pairs AB, AC, AD, BC, … for 3 to 5 factors, the
/// published triples for 6 and 7; empty outside 3..=7.
pub(crate) fn blocks(k: usize) -> Vec<Vec<usize>> {
    match k {
        3..=5 => (0..k).flat_map(|i| (i + 1..k).map(move |j| vec![i, j])).collect(),
        6 => BLOCKS_6.iter().map(|b| b.to_vec()).collect(),
        7 => BLOCKS_7.iter().map(|b| b.to_vec()).collect(),
        _ => Vec::new(),
    }
}

/// Edge runs in standard order, coded −1/0/+1: block by block, each block's factorial with its first
/// factor changing fastest ((−,−), (+,−), (−,+), (+,+) for a pair), as Design-Expert lists them.
pub(crate) fn edge_pattern(k: usize) -> Vec<Vec<i8>> {
    let mut runs = Vec::new();
    for block in blocks(k) {
        for combo in 0..1usize << block.len() {
            let mut run = vec![0i8; k];
            for (bit, &f) in block.iter().enumerate() {
                run[f] = if combo >> bit & 1 == 1 { 1 } else { -1 };
            }
            runs.push(run);
        }
    }
    runs
}

/// Default number of centre points, Design-Expert's defaults: 5 for 3 and 4 factors (17 and 29
/// runs, as in the paper), 6 for 5 to 7 factors.
pub(crate) fn default_center_points(k: usize) -> usize {
    if k <= 4 { 5 } else { 6 }
}

/// A Box–Behnken design for 3 to 7 factors, in standard order (edge runs, then centre points).
///
/// `center_points`: `None` takes Design-Expert's default (5 for 3–4 factors, 6 for 5–7). Zero is
/// allowed but leaves the quadratic terms aliased with the intercept, so the design cannot fit a
/// full quadratic; [`check_design`](super::check_design) reports it.
///
/// Errors: [`RsmError::FactorCount`](crate::RsmError::FactorCount) outside 3..=7 factors,
/// [`RsmError::Factor`](crate::RsmError::Factor) for a name used twice.
pub fn box_behnken(factors: Vec<Factor>, center_points: Option<usize>) -> Result<Design> {
    check_factors("Box–Behnken", &factors, MIN_FACTORS, MAX_FACTORS)?;
    let k = factors.len();
    let n_center = center_points.unwrap_or_else(|| default_center_points(k));
    let mut coded: Vec<(PointType, Vec<f64>)> =
        edge_pattern(k).into_iter().map(|run| (PointType::Edge, run.into_iter().map(f64::from).collect())).collect();
    coded.extend((0..n_center).map(|_| (PointType::Center, vec![0.0; k])));
    Ok(Design::from_coded(DesignKind::BoxBehnken, factors, coded))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::RsmError;

    fn abstract_factors(k: usize) -> Vec<Factor> {
        (0..k).map(|i| Factor::new(crate::factor::letter(i).to_string(), -1.0, 1.0).unwrap()).collect()
    }

    #[test]
    fn run_counts_match_box_and_behnken_for_3_to_7_factors() {
        for (k, edges, total) in [(3, 12, 17), (4, 24, 29), (5, 40, 46), (6, 48, 54), (7, 56, 62)] {
            let d = box_behnken(abstract_factors(k), None).unwrap();
            assert_eq!(d.count(PointType::Edge), edges, "{k} factors");
            assert_eq!(d.len(), total, "{k} factors");
        }
    }

    #[test]
    fn paper_designs_are_named_as_design_expert_counts_them() {
        assert_eq!(
            box_behnken(abstract_factors(4), None).unwrap().name(),
            "Box–Behnken, 4 factors, 24 edge + 5 centre = 29 runs"
        );
        assert_eq!(
            box_behnken(abstract_factors(3), None).unwrap().name(),
            "Box–Behnken, 3 factors, 12 edge + 5 centre = 17 runs"
        );
        assert_eq!(box_behnken(abstract_factors(3), Some(3)).unwrap().len(), 15);
    }

    #[test]
    fn every_column_is_balanced_and_has_three_levels() {
        for k in 3..=7 {
            let d = box_behnken(abstract_factors(k), None).unwrap();
            for j in 0..k {
                let col: Vec<f64> = d.points.iter().map(|p| p.coded[j]).collect();
                assert_eq!(col.iter().sum::<f64>(), 0.0, "{k} factors, column {j}");
                let plus = col.iter().filter(|&&c| c == 1.0).count();
                let minus = col.iter().filter(|&&c| c == -1.0).count();
                assert_eq!(plus, minus, "{k} factors, column {j}");
                assert!(col.iter().all(|&c| c == -1.0 || c == 0.0 || c == 1.0));
            }
        }
    }

    #[test]
    fn each_edge_run_has_two_factors_at_plus_minus_one_up_to_5_factors_and_three_for_6_and_7() {
        for k in 3..=7 {
            let d = box_behnken(abstract_factors(k), None).unwrap();
            let want = if k <= 5 { 2 } else { 3 };
            for p in d.points.iter().filter(|p| p.point_type == PointType::Edge) {
                assert_eq!(p.coded.iter().filter(|&&c| c != 0.0).count(), want, "{k} factors: {:?}", p.coded);
            }
        }
    }

    /// Number of edge runs in which factors i and j are both at ±1.
    fn pair_runs(d: &Design, i: usize, j: usize) -> usize {
        d.points.iter().filter(|p| p.coded[i] != 0.0 && p.coded[j] != 0.0).count()
    }

    #[test]
    fn six_factor_design_covers_every_pair_and_doubles_three() {
        let d = box_behnken(abstract_factors(6), None).unwrap();
        for i in 0..6 {
            for j in i + 1..6 {
                let doubled = [(0, 3), (1, 4), (2, 5)].contains(&(i, j));
                assert_eq!(pair_runs(&d, i, j), if doubled { 16 } else { 8 }, "pair {i},{j}");
            }
        }
    }

    #[test]
    fn seven_factor_design_covers_every_pair_exactly_once() {
        let d = box_behnken(abstract_factors(7), None).unwrap();
        for i in 0..7 {
            for j in i + 1..7 {
                assert_eq!(pair_runs(&d, i, j), 8, "pair {i},{j}: one block of 2³ runs");
            }
        }
    }

    #[test]
    fn standard_order_goes_pair_by_pair_with_the_first_factor_fastest() {
        let d = box_behnken(abstract_factors(4), None).unwrap();
        let first: Vec<Vec<f64>> = d.points[..8].iter().map(|p| p.coded.clone()).collect();
        let want = [
            [-1.0, -1.0, 0.0, 0.0],
            [1.0, -1.0, 0.0, 0.0],
            [-1.0, 1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0, 0.0],
            [-1.0, 0.0, -1.0, 0.0],
            [1.0, 0.0, -1.0, 0.0],
            [-1.0, 0.0, 1.0, 0.0],
            [1.0, 0.0, 1.0, 0.0],
        ];
        assert_eq!(first, want.map(|r| r.to_vec()).to_vec());
        assert!(d.points[24..].iter().all(|p| p.point_type == PointType::Center && p.coded == vec![0.0; 4]));
        assert!(d.points.iter().enumerate().all(|(i, p)| p.std_order == i + 1 && p.run_order == i + 1));
    }

    #[test]
    fn paper_table1_factors_give_the_paper_levels() {
        let factors = vec![
            Factor::new("surface_energy", 0.1, 0.3).unwrap(),
            Factor::new("static_friction", 0.32, 1.0).unwrap(),
            Factor::new("rolling_friction", 0.01, 0.3).unwrap(),
            Factor::new("restitution", 0.1, 0.5).unwrap(),
        ];
        let levels = [[0.1, 0.2, 0.3], [0.32, 0.66, 1.0], [0.01, 0.155, 0.3], [0.1, 0.3, 0.5]];
        let d = box_behnken(factors, None).unwrap();
        for p in &d.points {
            for (j, &v) in p.natural.iter().enumerate() {
                // 1e-15: the centre is (low + high) / 2, exact to one rounding.
                assert!(levels[j].iter().any(|&l| (l - v).abs() < 1e-15), "{v} is not a level of factor {j}");
            }
        }
    }

    #[test]
    fn fewer_than_3_or_more_than_7_factors_are_refused() {
        let e = box_behnken(abstract_factors(8), None).unwrap_err();
        assert_eq!(e.to_string(), "Box–Behnken needs 3 to 7 factors, got 8");
        assert!(matches!(box_behnken(abstract_factors(2), None), Err(RsmError::FactorCount { got: 2, .. })));
    }

    #[test]
    fn a_factor_name_used_twice_is_refused() {
        let mut f = abstract_factors(3);
        f[2].name = "A".into();
        let e = box_behnken(f, None).unwrap_err();
        assert!(e.to_string().contains("factor A") && e.to_string().contains("twice"), "{e}");
    }
}
