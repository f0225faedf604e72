//! The solution set: for each factor, the range of values over which the targets are still met
//! with the other factors free inside the design region.
//!
//! A calibration to one measured angle has a whole level set of equally good parameter
//! combinations; the ranked solutions are only points of it. This module asks, factor by factor,
//! how far the level set reaches: it is what tells the engineer that the sliding angle pins the
//! soil–steel static friction but says nothing about rolling friction or restitution.
//!
//! A point *meets the targets* when every target response lies within ±tolerance of its target
//! (and inside its limits), every in-range response lies inside its limits, and — when any response
//! is maximised or minimised — the overall desirability is within 1% of the best found. Its
//! *violation* is the summed distance of the predictions from those intervals, each in units of the
//! response's acceptable width, plus the shortfall of D below 99% of the best; a point meets the
//! targets when its violation is at most [`SLACK`].
//!
//! For factor i the range is found by a constrained search: factor i is scanned over a grid of
//! [`GRID`] values across its bounds, at each value the violation is minimised over the other
//! factors by a multi-start simplex search, and the lowest and highest values that meet the targets
//! are refined by bisection against their infeasible grid neighbours. The reported range is the hull
//! of the values that meet the targets; if the set is not connected along factor i, the gaps are
//! inside the hull.

use super::desirability::{Goal, Overall};
use super::nelder_mead::NelderMead;
use super::search::Problem;
use crate::factor::Factor;
use crate::rng::SplitMix64;
use serde::{Deserialize, Serialize};

/// How far one factor can move while the targets are still met.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FactorRange {
    /// Factor name.
    pub factor: String,
    /// Lowest value that meets the targets, in coded units.
    pub min_coded: f64,
    /// Highest value that meets the targets, in coded units.
    pub max_coded: f64,
    /// `min_coded` in natural units.
    pub min: f64,
    /// `max_coded` in natural units.
    pub max: f64,
    /// (max − min) / (width of the factor's search bounds); 0 for a factor fixed by the bounds.
    pub fraction_of_range: f64,
    /// False when the range covers more than [`UNDETERMINED_FRACTION`] of the bounds: the
    /// responses do not pin this factor down.
    pub determined: bool,
    /// The finding in words, for reports.
    pub note: String,
}

/// A factor whose solution-set range covers more than this fraction of its bounds is not determined
/// by the responses.
pub const UNDETERMINED_FRACTION: f64 = 0.9;

/// Violation (in units of the acceptable widths) up to which a point meets the targets: numerical
/// slack so that a zero tolerance still has points that meet it.
pub(crate) const SLACK: f64 = 1e-6;

/// Values of the scanned factor per grid. 41 puts a grid value every 5% of the range, so a band of
/// feasible values wider than 5% cannot fall between two grid values; the ends are then bisected.
pub(crate) const GRID: usize = 41;

const BISECTIONS: usize = 24;
const RANDOM_STARTS: usize = 3;
const MAX_SEEDS: usize = 6;

/// The solution set and the messages about it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SetOutcome {
    /// One range per factor; empty when no point meets the targets.
    pub ranges: Vec<FactorRange>,
    /// Undetermined factors, or why the set is empty.
    pub warnings: Vec<String>,
}

/// What "meets the targets" means for these responses.
struct Criteria<'p, 'a> {
    problem: &'p Problem<'a>,
    intervals: Vec<Option<(f64, f64)>>,
    /// 99% of the best D, when any response is maximised or minimised.
    d_floor: Option<f64>,
}

impl Criteria<'_, '_> {
    fn violation(&self, x: &[f64]) -> f64 {
        let mut v = 0.0;
        let mut overall = Overall::default();
        let mut shortfall = 0.0;
        for ((p, g), interval) in self.problem.responses.iter().zip(&self.intervals) {
            let y = p.predict(x);
            if !y.is_finite() {
                return f64::INFINITY;
            }
            if let Some((a, b)) = *interval {
                v += ((a - y).max(0.0) + (y - b).max(0.0)) / (g.upper - g.lower);
            }
            if self.d_floor.is_some() {
                overall.add(g.desirability(y), g.importance);
                shortfall += g.shortfall(y);
            }
        }
        if let Some(floor) = self.d_floor {
            let d = overall.value();
            v += (floor - d).max(0.0);
            if d == 0.0 {
                // D is flat at zero: the shortfall says which way the acceptable region lies.
                v += shortfall;
            }
        }
        v
    }
}

/// Seeded searches for the least violation, with one factor held at a value or all factors free.
struct Searcher<'c, 'p, 'a> {
    criteria: &'c Criteria<'p, 'a>,
    nm: NelderMead,
    rng: SplitMix64,
    seeds: Vec<Vec<f64>>,
}

impl Searcher<'_, '_, '_> {
    /// The least violation with factor `fixed.0` held at `fixed.1` (or none held), from `first`,
    /// the seeds and a few random points; stops at the first point that meets the targets.
    fn least_violation(&mut self, fixed: Option<(usize, f64)>, first: &[f64]) -> (f64, Vec<f64>) {
        let mut bounds = self.criteria.problem.bounds.clone();
        if let Some((i, t)) = fixed {
            bounds[i] = (t, t);
        }
        let mut starts = vec![first.to_vec()];
        starts.extend(self.seeds.iter().cloned());
        for _ in 0..RANDOM_STARTS {
            starts.push(bounds.iter().map(|&(lo, hi)| lo + (hi - lo) * self.rng.next_f64()).collect());
        }
        let mut violation = |x: &[f64]| self.criteria.violation(x);
        let mut best: Option<(f64, Vec<f64>)> = None;
        for x0 in &starts {
            let m = self.nm.minimize(&mut violation, x0, &bounds);
            if best.as_ref().is_none_or(|(f, _)| m.f < *f) {
                best = Some((m.f, m.x));
            }
            if best.as_ref().is_some_and(|(f, _)| *f <= SLACK) {
                break;
            }
        }
        let (f, x) = best.unwrap_or((f64::INFINITY, first.to_vec()));
        if f <= SLACK {
            return (f, x);
        }
        // Nothing met the targets: polish the best with fresh simplices before concluding.
        let m = self.nm.minimize_polished(&mut violation, &x, &bounds);
        if m.f < f { (m.f, m.x) } else { (f, x) }
    }
}

/// The solution set for `factors` (coded bounds in `problem`), given the best overall desirability
/// found and the best solutions as seeds for the searches.
pub(crate) fn solution_set(
    problem: &Problem,
    factors: &[Factor],
    best_d: f64,
    solutions: &[Vec<f64>],
    seed: u64,
) -> SetOutcome {
    let has_max_min = problem.responses.iter().any(|(_, g)| matches!(g.goal, Goal::Maximize | Goal::Minimize));
    let criteria = Criteria {
        problem,
        intervals: problem.responses.iter().map(|(_, g)| g.met_interval()).collect(),
        d_floor: has_max_min.then_some(0.99 * best_d),
    };
    let nm = NelderMead { stop_at: SLACK, ..NelderMead::default() };
    let mut seeds: Vec<Vec<f64>> =
        solutions.iter().filter(|x| criteria.violation(x) <= SLACK).take(MAX_SEEDS).cloned().collect();
    let mut searcher =
        Searcher { criteria: &criteria, nm, rng: SplitMix64::new(seed ^ 0x5EED_0F5E_7000_0001), seeds: Vec::new() };

    // First: is any point of the design region good enough?
    let centre: Vec<f64> = problem.bounds.iter().map(|&(lo, hi)| 0.5 * (lo + hi)).collect();
    let first = seeds.first().cloned().or_else(|| solutions.first().cloned()).unwrap_or(centre);
    searcher.seeds = solutions.iter().take(MAX_SEEDS).cloned().collect();
    let (v, closest) = searcher.least_violation(None, &first);
    if v > SLACK {
        return SetOutcome { ranges: Vec::new(), warnings: vec![unreachable(problem, &closest)] };
    }
    if seeds.is_empty() {
        seeds.push(closest.clone());
    }
    searcher.seeds = seeds.clone();

    let several = problem.responses.len() > 1;
    let mut ranges = Vec::with_capacity(factors.len());
    let mut warnings = Vec::new();
    for (i, factor) in factors.iter().enumerate() {
        let (lo, hi) = problem.bounds[i];
        searcher.rng = SplitMix64::new(seed ^ 0x5EED_0F5E_7000_0001 ^ ((i as u64 + 1) << 40));
        let range = if hi > lo {
            let (min_c, max_c) = factor_range(&mut searcher, i, lo, hi, &closest, &seeds);
            let fraction = (max_c - min_c) / (hi - lo);
            let (min, max) = (factor.to_natural(min_c), factor.to_natural(max_c));
            let determined = fraction <= UNDETERMINED_FRACTION;
            let note = if determined {
                // "Pinned" only when the band is narrow; a wide band merely constrains.
                let verb = if fraction <= 0.25 { "pinned to" } else { "constrained to" };
                format!("{}: {verb} {}–{} ({} of its range)", factor.name, sig(min), sig(max), percent(fraction))
            } else {
                let who = if several { "the responses do not" } else { "the response does not" };
                format!(
                    "{}: the targets are met anywhere in {}–{}; {who} determine this factor — fix it from another test or from the literature",
                    factor.name,
                    sig(min),
                    sig(max)
                )
            };
            if !determined {
                warnings.push(note.clone());
            }
            FactorRange {
                factor: factor.name.clone(),
                min_coded: min_c,
                max_coded: max_c,
                min,
                max,
                fraction_of_range: fraction,
                determined,
                note,
            }
        } else {
            let v = factor.to_natural(lo);
            FactorRange {
                factor: factor.name.clone(),
                min_coded: lo,
                max_coded: lo,
                min: v,
                max: v,
                fraction_of_range: 0.0,
                determined: true,
                note: format!("{}: fixed at {} by the bounds", factor.name, sig(v)),
            }
        };
        ranges.push(range);
    }
    SetOutcome { ranges, warnings }
}

/// Lowest and highest coded values of factor `i` that meet the targets; `anchor` meets them.
fn factor_range(searcher: &mut Searcher, i: usize, lo: f64, hi: f64, anchor: &[f64], seeds: &[Vec<f64>]) -> (f64, f64) {
    let grid: Vec<f64> = (0..GRID).map(|g| lo + (hi - lo) * g as f64 / (GRID - 1) as f64).collect();
    // Known feasible values: the seeds' own coordinates, with the points that show it.
    let mut feasible: Vec<(f64, Vec<f64>)> = seeds.iter().map(|s| (s[i], s.clone())).collect();
    let mut continuation = anchor.to_vec();
    for &t in &grid {
        let (v, x) = searcher.least_violation(Some((i, t)), &continuation);
        if v <= SLACK {
            feasible.push((t, x.clone()));
        }
        continuation = x;
    }
    let mut lowest = (anchor[i], anchor.to_vec());
    let mut highest = lowest.clone();
    for (t, x) in feasible {
        if t < lowest.0 {
            lowest = (t, x.clone());
        }
        if t > highest.0 {
            highest = (t, x);
        }
    }
    // The grid value beyond each end did not meet the targets (or the end is a bound).
    let below = grid.iter().rev().find(|&&t| t < lowest.0).copied();
    let above = grid.iter().find(|&&t| t > highest.0).copied();
    let min = match below {
        Some(out) => bisect(searcher, i, out, lowest),
        None => lowest.0,
    };
    let max = match above {
        Some(out) => bisect(searcher, i, out, highest),
        None => highest.0,
    };
    (min, max)
}

/// Bisects between `out` (misses the targets) and `inside` (meets them, with its point) to the
/// edge of the feasible values; returns the last value that meets them.
fn bisect(searcher: &mut Searcher, i: usize, mut out: f64, inside: (f64, Vec<f64>)) -> f64 {
    let (mut t_in, mut x_in) = inside;
    for _ in 0..BISECTIONS {
        let mid = 0.5 * (out + t_in);
        let (v, x) = searcher.least_violation(Some((i, mid)), &x_in);
        if v <= SLACK {
            t_in = mid;
            x_in = x;
        } else {
            out = mid;
        }
    }
    t_in
}

/// The warning for an empty solution set, with the predictions at the point that comes closest.
fn unreachable(problem: &Problem, closest: &[f64]) -> String {
    let predictions: Vec<String> = problem
        .responses
        .iter()
        .map(|(p, g)| format!("{} = {} (wanted: {})", g.name, sig(p.predict(closest)), g.describe()))
        .collect();
    format!(
        "the targets are not reachable inside the design region: no point meets them; the closest predicted values are {}",
        predictions.join(", ")
    )
}

/// `x` to three significant figures, without trailing zeros: 0.0200 → "0.02", 0.57412 → "0.574".
pub(crate) fn sig(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let magnitude = x.abs().log10().floor() as i32;
    let decimals = (2 - magnitude).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
}

/// A fraction as a percentage: "9%", "0.4%".
fn percent(fraction: f64) -> String {
    let p = 100.0 * fraction;
    if p >= 1.0 { format!("{p:.0}%") } else { format!("{}%", sig(p)) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optimize::desirability::ResponseGoal;
    use crate::optimize::{Intervals, Predictor};

    /// y = 2·x0 + x1², a target pins x0 to a band whose width x1 sets.
    struct Bowl;
    impl Predictor for Bowl {
        fn n_factors(&self) -> usize {
            2
        }
        fn predict(&self, x: &[f64]) -> f64 {
            2.0 * x[0] + x[1] * x[1]
        }
        fn intervals(&self, x: &[f64], _level: f64) -> Intervals {
            let y = self.predict(x);
            Intervals { ci_low: y - 0.1, ci_high: y + 0.1, pi_low: y - 0.3, pi_high: y + 0.3 }
        }
    }

    fn factors() -> Vec<Factor> {
        vec![Factor::new("a", 0.0, 10.0).unwrap(), Factor::new("b", 100.0, 200.0).unwrap()]
    }

    #[test]
    fn scan_and_bisection_find_the_exact_band_of_a_pinned_factor() {
        let bowl = Bowl;
        // 2·x0 + x1² = 0.5 ± 0.1, x1² ∈ [0, 1]: x0 ∈ [(0.4 − 1)/2, 0.6/2] = [−0.3, 0.3].
        let responses: Vec<(&dyn Predictor, ResponseGoal)> =
            vec![(&bowl, ResponseGoal::target("y", 0.5, -3.0, 3.0).with_tolerance(0.1))];
        let problem = Problem { responses: &responses, bounds: vec![(-1.0, 1.0); 2], level: 0.95 };
        let out = solution_set(&problem, &factors(), 1.0, &[vec![0.25, 0.0]], 7);
        let a = &out.ranges[0];
        // Bisection locates the edge to ~3e-9 coded; the slack (1e-6 of the width 6, so 6e-6 in y)
        // moves it outward by 3e-6.
        assert!((a.min_coded + 0.3).abs() < 1e-5 && (a.max_coded - 0.3).abs() < 1e-5, "{a:?}");
        assert!((a.min - 3.5).abs() < 1e-4 && (a.max - 6.5).abs() < 1e-4);
        assert!((a.fraction_of_range - 0.3).abs() < 1e-5);
        assert!(a.determined);
        assert_eq!(a.note, "a: constrained to 3.5–6.5 (30% of its range)");
        let b = &out.ranges[1];
        assert!(!b.determined && b.fraction_of_range > 0.999, "{b:?}");
        assert!(b.note.starts_with("b: the targets are met anywhere in 100–200; the response does not determine"));
        assert_eq!(out.warnings, vec![b.note.clone()]);
    }

    #[test]
    fn zero_tolerance_still_finds_the_level_set() {
        let bowl = Bowl;
        let responses: Vec<(&dyn Predictor, ResponseGoal)> = vec![(&bowl, ResponseGoal::target("y", 0.5, -3.0, 3.0))];
        let problem = Problem { responses: &responses, bounds: vec![(-1.0, 1.0); 2], level: 0.95 };
        let out = solution_set(&problem, &factors(), 1.0, &[vec![0.25, 0.0]], 7);
        // 2·x0 + x1² = 0.5 exactly: x0 ∈ [−0.25, 0.25]. The slack (1e-6 of the width 6) moves the
        // edges by 3e-6.
        let a = &out.ranges[0];
        assert!((a.min_coded + 0.25).abs() < 1e-5 && (a.max_coded - 0.25).abs() < 1e-5, "{a:?}");
    }

    #[test]
    fn a_fixed_factor_is_reported_as_fixed() {
        let bowl = Bowl;
        let responses: Vec<(&dyn Predictor, ResponseGoal)> =
            vec![(&bowl, ResponseGoal::target("y", 0.5, -3.0, 3.0).with_tolerance(0.1))];
        let problem = Problem { responses: &responses, bounds: vec![(-1.0, 1.0), (0.0, 0.0)], level: 0.95 };
        let out = solution_set(&problem, &factors(), 1.0, &[vec![0.25, 0.0]], 7);
        assert_eq!(out.ranges[1].note, "b: fixed at 150 by the bounds");
        // With x1 fixed at 0: 2·x0 ∈ [0.4, 0.6].
        let a = &out.ranges[0];
        assert!((a.min_coded - 0.2).abs() < 1e-5 && (a.max_coded - 0.3).abs() < 1e-5, "{a:?}");
    }

    #[test]
    fn maximize_goals_count_as_met_within_one_percent_of_the_best_desirability() {
        let bowl = Bowl;
        // Maximise y over [0, 3]: the best is y = 3 at x0 = 1, |x1| = 1 (D = 1); D ≥ 0.99 needs
        // y ≥ 2.97, so x0 ≥ 0.985 and |x1| ≥ √0.97.
        let responses: Vec<(&dyn Predictor, ResponseGoal)> = vec![(&bowl, ResponseGoal::maximize("y", 0.0, 3.0))];
        let problem = Problem { responses: &responses, bounds: vec![(-1.0, 1.0); 2], level: 0.95 };
        let out = solution_set(&problem, &factors(), 1.0, &[vec![1.0, 1.0]], 7);
        let a = &out.ranges[0];
        // The slack lets D fall 1e-6 further, x0 by 1.5e-6.
        assert!((a.min_coded - 0.985).abs() < 1e-5 && a.max_coded == 1.0, "{a:?}");
        let b = &out.ranges[1];
        assert!(b.min_coded < -0.98 && b.max_coded == 1.0, "the hull spans both arms: {b:?}");
    }

    #[test]
    fn unreachable_target_gives_an_empty_set_and_the_closest_predictions() {
        let bowl = Bowl;
        let responses: Vec<(&dyn Predictor, ResponseGoal)> =
            vec![(&bowl, ResponseGoal::target("y", 5.0, 4.0, 6.0).with_tolerance(0.1))];
        let problem = Problem { responses: &responses, bounds: vec![(-1.0, 1.0); 2], level: 0.95 };
        let out = solution_set(&problem, &factors(), 0.0, &[vec![1.0, 1.0]], 7);
        assert!(out.ranges.is_empty());
        assert_eq!(out.warnings.len(), 1);
        assert!(
            out.warnings[0].contains("not reachable") && out.warnings[0].contains("y = 3 (wanted: target 5 ± 0.1)"),
            "{}",
            out.warnings[0]
        );
    }

    #[test]
    fn significant_figures_drop_trailing_zeros() {
        assert_eq!(sig(0.02), "0.02");
        assert_eq!(sig(0.4), "0.4");
        assert_eq!(sig(0.57412), "0.574");
        assert_eq!(sig(35.5), "35.5");
        assert_eq!(sig(150.0), "150");
        assert_eq!(sig(1234.6), "1235");
        assert_eq!(sig(-0.0125), "-0.0125");
        assert_eq!(percent(0.09), "9%");
        assert_eq!(percent(0.004), "0.4%");
    }
}
