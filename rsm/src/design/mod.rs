//! Experimental designs for response-surface calibration, and a checker for run tables.
//!
//! The designs a DEM calibration study builds in Design-Expert, with the same run counts, default
//! centre points and standard order:
//! - [`box_behnken`]: Box & Behnken (1960) three-level designs for 3 to 7 factors. The paper's
//!   Tables 3 and 4 are the 4-factor (29 runs) and 3-factor (17 runs) designs.
//! - [`central_composite`]: Box & Wilson (1951) central composite designs for 2 to 7 factors,
//!   circumscribed, face-centred or inscribed, on a full or half two-level fraction.
//! - [`factorial3`]: the three-level full factorial, 3^k runs.
//! - [`check_design`]: reads a run table back, recovers each factor's levels and coding, names the
//!   design and lists what is wrong with it (a missing run, a value off the levels, a duplicate).
//!
//! Coded units map a factor's `low` to −1 and `high` to +1 ([`Factor`]). Every point stores both its
//! coded and its natural values, so a run table can be written for the simulation and read back for
//! the fit without recomputing the coding.

mod box_behnken;
mod central_composite;
mod check;
mod factorial;

pub use box_behnken::box_behnken;
pub use central_composite::central_composite;
pub use check::{DesignCheck, check_design, guess_factor_columns};
pub use factorial::factorial3;

use crate::factor::Factor;
use crate::rng::SplitMix64;
use serde::{Deserialize, Serialize};

/// Where the axial points of a central composite design sit relative to the factor ranges.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CcdVariant {
    /// Factorial points at the factor limits (±1), axial points outside them at ±α.
    /// Five levels per factor; the classic rotatable design.
    Circumscribed,
    /// Axial points on the faces of the factorial cube (α = 1). Three levels per factor, for
    /// parameters that cannot leave their range (a restitution coefficient above 1, say).
    FaceCentred,
    /// Axial points at the factor limits (±1), factorial points shrunk to ±1/α, so no run leaves
    /// the range. The same points as a circumscribed design scaled by 1/α.
    Inscribed,
}

impl CcdVariant {
    /// The word used in design names: "circumscribed", "face-centred", "inscribed".
    pub fn label(self) -> &'static str {
        match self {
            CcdVariant::Circumscribed => "circumscribed",
            CcdVariant::FaceCentred => "face-centred",
            CcdVariant::Inscribed => "inscribed",
        }
    }
}

/// Which design a set of points is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum DesignKind {
    /// Box–Behnken: edge midpoints of the cube plus centre points, three levels per factor.
    BoxBehnken,
    /// Central composite: two-level factorial, 2k axial points, centre points.
    CentralComposite {
        /// Placement of the axial points.
        variant: CcdVariant,
        /// Axial distance α in coded units of the factorial points (1 for face-centred).
        alpha: f64,
        /// Whether the factorial part is the 2^(k−1) half fraction (last factor = product of the others).
        half_fraction: bool,
    },
    /// Three-level full factorial, 3^k points.
    Factorial3,
}

/// The role of a point in its design (Design-Expert's "Space Type").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PointType {
    /// A corner of the two-level cube (central composite), or any non-centre point of a 3^k factorial.
    Factorial,
    /// The midpoint of an edge of the cube (Box–Behnken).
    Edge,
    /// A point on a factor axis, all other factors at 0 (central composite).
    Axial,
    /// All factors at their centre (coded 0); replicated to estimate pure error.
    Center,
}

impl PointType {
    /// Machine name, as in JSON and CSV output: "factorial", "edge", "axial", "center".
    pub fn as_str(self) -> &'static str {
        match self {
            PointType::Factorial => "factorial",
            PointType::Edge => "edge",
            PointType::Axial => "axial",
            PointType::Center => "center",
        }
    }

    /// Word used in design names and messages ("centre", as Design-Expert's British spelling).
    pub fn label(self) -> &'static str {
        match self {
            PointType::Center => "centre",
            other => other.as_str(),
        }
    }
}

/// One run of a design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignPoint {
    /// Position in the standard order, from 1.
    pub std_order: usize,
    /// Position in the order the runs are to be made, from 1 (equal to `std_order` until randomised).
    pub run_order: usize,
    /// Role of the point in the design.
    pub point_type: PointType,
    /// Factor values in coded units, one per factor.
    pub coded: Vec<f64>,
    /// Factor values in natural units, one per factor (coded ±1 are exactly the factor's low and high).
    pub natural: Vec<f64>,
}

/// A built design: its kind, its factors and its points in standard order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Design {
    /// Which design this is.
    pub kind: DesignKind,
    /// The factors, in column order.
    pub factors: Vec<Factor>,
    /// Points in standard order; `points[i].std_order == i + 1`.
    pub points: Vec<DesignPoint>,
}

impl Design {
    /// Builds the points from coded values, in the order given (the standard order).
    pub(crate) fn from_coded(kind: DesignKind, factors: Vec<Factor>, coded: Vec<(PointType, Vec<f64>)>) -> Design {
        let points = coded
            .into_iter()
            .enumerate()
            .map(|(i, (point_type, coded))| {
                let natural = coded.iter().zip(&factors).map(|(&c, f)| natural_value(f, c)).collect();
                DesignPoint { std_order: i + 1, run_order: i + 1, point_type, coded, natural }
            })
            .collect();
        Design { kind, factors, points }
    }

    /// Permutes the run order with SplitMix64 seeded by `seed`: the same seed gives the same order
    /// on every machine. Standard order (and `points`' order) is unchanged.
    pub fn randomize(&mut self, seed: u64) {
        let mut order: Vec<usize> = (0..self.points.len()).collect();
        SplitMix64::new(seed).shuffle(&mut order);
        for (run, &std) in order.iter().enumerate() {
            self.points[std].run_order = run + 1;
        }
    }

    /// Number of runs.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the design has no runs (never true for a design built by this module).
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Number of points of one type.
    pub fn count(&self, point_type: PointType) -> usize {
        self.points.iter().filter(|p| p.point_type == point_type).count()
    }

    /// Number of centre points.
    pub fn center_points(&self) -> usize {
        self.count(PointType::Center)
    }

    /// A one-line description, for example "Box–Behnken, 4 factors, 24 edge + 5 centre = 29 runs".
    pub fn name(&self) -> String {
        let counts: Vec<(PointType, usize)> = ALL_POINT_TYPES.iter().map(|&t| (t, self.count(t))).collect();
        describe(Some(&self.kind), self.factors.len(), &counts, 0, false)
    }

    /// The points in the order the runs are to be made.
    pub fn in_run_order(&self) -> Vec<&DesignPoint> {
        let mut runs: Vec<&DesignPoint> = self.points.iter().collect();
        runs.sort_by_key(|p| p.run_order);
        runs
    }
}

const ALL_POINT_TYPES: [PointType; 4] = [PointType::Factorial, PointType::Edge, PointType::Axial, PointType::Center];

/// Natural value of a coded one; ±1 give the factor's limits exactly, so that printed designs show
/// the values the user typed rather than `0.30000000000000004`.
fn natural_value(f: &Factor, coded: f64) -> f64 {
    if coded == -1.0 {
        f.low
    } else if coded == 1.0 {
        f.high
    } else {
        f.to_natural(coded)
    }
}

/// Point types a design of this kind is made of, in the order its name lists them.
fn parts(kind: &DesignKind) -> &'static [PointType] {
    match kind {
        DesignKind::BoxBehnken => &[PointType::Edge, PointType::Center],
        DesignKind::CentralComposite { .. } => &[PointType::Factorial, PointType::Axial, PointType::Center],
        DesignKind::Factorial3 => &[PointType::Factorial, PointType::Center],
    }
}

/// Rotatable axial distance for `n_factorial` factorial points: α = n_F^(1/4) (Box & Hunter 1957).
pub(crate) fn rotatable_alpha(n_factorial: usize) -> f64 {
    (n_factorial as f64).powf(0.25)
}

/// Design name from its kind and point counts; `other` counts runs that belong to no part, and
/// `ci_ambiguous` says that a circumscribed design could as well be an inscribed one.
pub(crate) fn describe(
    kind: Option<&DesignKind>,
    k: usize,
    counts: &[(PointType, usize)],
    other: usize,
    ci_ambiguous: bool,
) -> String {
    let count = |t: PointType| counts.iter().filter(|(u, _)| *u == t).map(|(_, n)| n).sum::<usize>();
    let factors = if k == 1 { "1 factor".to_string() } else { format!("{k} factors") };
    let Some(kind) = kind else {
        let total: usize = counts.iter().map(|(_, n)| n).sum::<usize>() + other;
        return format!("Unknown design, {factors}, {total} runs");
    };
    let title = match kind {
        DesignKind::BoxBehnken => "Box–Behnken".to_string(),
        DesignKind::Factorial3 => "Three-level factorial".to_string(),
        DesignKind::CentralComposite { variant, alpha, half_fraction } => {
            let n_f = if *half_fraction { 1usize << k.saturating_sub(1) } else { 1usize << k };
            let rotatable = *variant != CcdVariant::FaceCentred && (alpha / rotatable_alpha(n_f) - 1.0).abs() < 1e-3;
            let alpha = if rotatable {
                format!("rotatable α = {}", fmt_code_abs(*alpha))
            } else {
                format!("α = {}", fmt_code_abs(*alpha))
            };
            let variant = if ci_ambiguous && *variant == CcdVariant::Circumscribed {
                "circumscribed or inscribed"
            } else {
                variant.label()
            };
            let fraction = if *half_fraction { ", half fraction" } else { "" };
            format!("Central composite ({variant}{fraction}, {alpha})")
        }
    };
    let mut terms: Vec<String> = parts(kind).iter().map(|&t| format!("{} {}", count(t), t.label())).collect();
    if other > 0 {
        terms.push(format!("{other} other"));
    }
    let total: usize = parts(kind).iter().map(|&t| count(t)).sum::<usize>() + other;
    format!("{title}, {factors}, {} = {total} runs", terms.join(" + "))
}

/// A natural value as run sheets and messages print it: twelve significant digits in the shortest
/// form ("0.155", not "0.15500000000000003"), enough to read back the same design.
pub fn fmt_num(v: f64) -> String {
    let rounded: f64 = format!("{v:.11e}").parse().unwrap_or(v);
    if rounded == 0.0 { "0".to_string() } else { format!("{rounded}") }
}

/// A coded value as messages print it, signed, three decimals at most: "-1", "0", "+1.682".
pub fn fmt_code(c: f64) -> String {
    let s = fmt_code_abs(c.abs());
    if s == "0" {
        s
    } else if c < 0.0 {
        format!("-{s}")
    } else {
        format!("+{s}")
    }
}

/// |c| with three decimals at most, trailing zeros dropped.
pub(crate) fn fmt_code_abs(c: f64) -> String {
    let s = format!("{:.3}", c.abs());
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// A coded point for messages: "(-1, 0, +1, 0)".
pub(crate) fn fmt_point(coded: &[f64]) -> String {
    let parts: Vec<String> = coded.iter().map(|&c| fmt_code(c)).collect();
    format!("({})", parts.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn abstract_factors(k: usize) -> Vec<Factor> {
        (0..k).map(|i| Factor::new(crate::factor::letter(i).to_string(), -1.0, 1.0).unwrap()).collect()
    }

    #[test]
    fn same_seed_gives_same_run_order_and_different_seeds_differ() {
        let mut a = box_behnken(abstract_factors(4), None).unwrap();
        let mut b = a.clone();
        let mut c = a.clone();
        a.randomize(2024);
        b.randomize(2024);
        c.randomize(2025);
        let order = |d: &Design| d.points.iter().map(|p| p.run_order).collect::<Vec<_>>();
        assert_eq!(order(&a), order(&b));
        assert_ne!(order(&a), order(&c));
        assert_ne!(order(&a), (1..=29).collect::<Vec<_>>(), "randomised order equals the standard order");
    }

    /// The run order for a seed is part of the file format of a campaign: pin it so that a change of
    /// generator or shuffle shows up here rather than as a silently different run sheet.
    #[test]
    fn run_order_for_seed_42_is_pinned() {
        let mut d = box_behnken(abstract_factors(3), None).unwrap();
        d.randomize(42);
        let order: Vec<usize> = d.in_run_order().iter().map(|p| p.std_order).collect();
        assert_eq!(order, PINNED_ORDER_SEED_42);
    }
    const PINNED_ORDER_SEED_42: [usize; 17] = [10, 1, 17, 11, 15, 5, 6, 12, 2, 9, 13, 7, 8, 3, 16, 4, 14];

    #[test]
    fn randomised_run_order_is_a_permutation_and_std_order_is_kept() {
        let mut d = central_composite(abstract_factors(3), CcdVariant::Circumscribed, None, false, None).unwrap();
        let before = d.clone();
        d.randomize(7);
        let mut runs: Vec<usize> = d.points.iter().map(|p| p.run_order).collect();
        runs.sort();
        assert_eq!(runs, (1..=d.len()).collect::<Vec<_>>());
        for (i, (p, q)) in d.points.iter().zip(&before.points).enumerate() {
            assert_eq!(p.std_order, i + 1);
            assert_eq!((&p.coded, &p.natural, p.point_type), (&q.coded, &q.natural, q.point_type));
        }
        let in_run = d.in_run_order();
        assert!(in_run.windows(2).all(|w| w[0].run_order < w[1].run_order));
    }

    #[test]
    fn natural_values_at_plus_minus_one_are_the_typed_limits() {
        // 0.66 + 0.34 is 1.0000000000000002 in floating point; the design must say 1.
        let f = Factor::new("soil_soil.static_friction", 0.32, 1.0).unwrap();
        assert_eq!(natural_value(&f, 1.0), 1.0);
        assert_eq!(natural_value(&f, -1.0), 0.32);
    }

    #[test]
    fn numbers_in_messages_are_short() {
        assert_eq!(fmt_num(0.1 + 0.2), "0.3");
        assert_eq!(fmt_num(-0.0), "0");
        assert_eq!(fmt_code(-1.0), "-1");
        assert_eq!(fmt_code(1.681_792_830_507_429), "+1.682");
        assert_eq!(fmt_point(&[-1.0, 0.0, 1.0]), "(-1, 0, +1)");
    }
}
