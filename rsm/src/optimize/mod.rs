//! Desirability optimisation to measured targets, as Design-Expert's numerical optimisation does
//! it, and the set of equally good solutions.
//!
//! The optimiser sees a fitted model only through [`Predictor`], in **coded** units (each factor's
//! design range is [−1, 1]). [`optimize`]:
//!
//! 1. turns each response's goal into a Derringer–Suich desirability ([`ResponseGoal`], `desirability.rs`) and
//!    maximises the overall desirability D inside the design region (the coded box, or
//!    [`OptimizeOptions::bounds`]) by a multi-start bounded Nelder–Mead search that clamps trial
//!    points to the box (`nelder_mead.rs`); where D is flat at zero the objective slopes toward the
//!    acceptable limits, so every start moves toward the target (`search.rs`);
//! 2. when [`OptimizeOptions::prefer`] is given, adds the point nearest it that is as desirable as
//!    the best found;
//! 3. ranks the local optima by D, dropping duplicates; equally desirable ones (D within 1e-6) go
//!    nearest-to-`prefer` first, or, without `prefer`, where the model is most precise (narrowest
//!    confidence interval of the mean);
//! 4. computes the solution set: for each factor, how far it can move while the targets are still
//!    met with the other factors free ([`FactorRange`], `solution_set.rs`), and warns about the factors the responses
//!    do not determine.
//!
//! Everything random is drawn from [`SplitMix64`] seeded by [`OptimizeOptions::seed`], so the same
//! inputs and seed give the same output on every machine.

mod desirability;
mod nelder_mead;
#[cfg(test)]
mod paper_fixtures;
mod search;
mod solution_set;

pub use desirability::{Goal, ResponseGoal, overall_desirability};
pub use solution_set::{FactorRange, UNDETERMINED_FRACTION};

use crate::error::{Result, RsmError};
use crate::factor::Factor;
use crate::rng::SplitMix64;
use nelder_mead::NelderMead;
use search::Problem;
use serde::{Deserialize, Serialize};

/// A fitted response-surface model, as the optimiser sees it: predictions in coded units.
pub trait Predictor {
    /// Number of factors (length of `coded`).
    fn n_factors(&self) -> usize;
    /// Predicted mean response at a point in coded units.
    fn predict(&self, coded: &[f64]) -> f64;
    /// Two-sided intervals at confidence `level` (e.g. 0.95) at a point: for the mean (CI) and for
    /// one new run (PI).
    fn intervals(&self, coded: &[f64], level: f64) -> Intervals;
}

/// Confidence interval of the mean response and prediction interval of one new run at a point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Intervals {
    /// Lower end of the confidence interval for the mean.
    pub ci_low: f64,
    /// Upper end of the confidence interval for the mean.
    pub ci_high: f64,
    /// Lower end of the prediction interval for one new run.
    pub pi_low: f64,
    /// Upper end of the prediction interval for one new run.
    pub pi_high: f64,
}

/// How to search. `OptimizeOptions::default()` is what Design-Expert users get without touching the
/// options page.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct OptimizeOptions {
    /// Number of simplex starts: the box centre, corners, then seeded random points. 40 covers the
    /// 1 + 16 centre and corners of a four-factor box and leaves 23 random starts.
    pub starts: usize,
    /// Seed of the start points and of the solution-set searches (default 1).
    pub seed: u64,
    /// Most solutions returned. 10, as many as a user reads through.
    pub max_solutions: usize,
    /// Coded Euclidean distance below which two solutions are the same. 0.05 is 2.5% of a coded
    /// range: closer than the rounding of a reported parameter.
    pub distinct: f64,
    /// Coded bounds per factor, inside [−1, 1]; `None` searches the whole design region. Equal
    /// bounds fix a factor (one taken from another test or from the literature).
    pub bounds: Option<Vec<(f64, f64)>>,
    /// A coded point (for example a published calibration): among equally desirable solutions,
    /// prefer those nearest it, and add the nearest equally desirable point to it.
    pub prefer: Option<Vec<f64>>,
    /// Confidence level of the reported intervals, in (0, 1).
    pub level: f64,
}

impl Default for OptimizeOptions {
    fn default() -> Self {
        OptimizeOptions {
            starts: 40,
            seed: 1,
            max_solutions: 10,
            distinct: 0.05,
            bounds: None,
            prefer: None,
            level: 0.95,
        }
    }
}

/// The result of [`optimize`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Optimum {
    /// Ranked solutions, best first (rank 1).
    pub solutions: Vec<Solution>,
    /// Per factor, the range over which the targets are still met; empty when no point meets them.
    pub solution_set: Vec<FactorRange>,
    /// What the user should know: factors the responses do not determine, unreachable targets.
    pub warnings: Vec<String>,
}

/// One optimum.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Solution {
    /// 1 for the best.
    pub rank: usize,
    /// Factor values in coded units.
    pub coded: Vec<f64>,
    /// Factor values in natural units.
    pub natural: Vec<f64>,
    /// Overall desirability D.
    pub desirability: f64,
    /// Each response at this point, in the order of the goals.
    pub responses: Vec<PredictedResponse>,
}

/// One response at a solution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PredictedResponse {
    /// Response name.
    pub name: String,
    /// Predicted mean.
    pub predicted: f64,
    /// Individual desirability d.
    pub desirability: f64,
    /// Intervals at [`OptimizeOptions::level`].
    pub intervals: Intervals,
}

/// Finds the settings of `factors` that best meet the response goals, ranks them and reports the
/// solution set. Each response pairs a model (coded units, one coordinate per factor) with its goal.
pub fn optimize(
    responses: &[(&dyn Predictor, ResponseGoal)],
    factors: &[Factor],
    options: &OptimizeOptions,
) -> Result<Optimum> {
    let bounds = validate(responses, factors, options)?;
    let problem = Problem { responses, bounds, level: options.level };
    let nm = NelderMead::default();

    let mut rng = SplitMix64::new(options.seed);
    let starts = search::start_points(&problem.bounds, options.starts, &mut rng);
    let mut candidates = search::local_optima(&problem, &starts, &nm);
    let best_f = candidates.iter().map(|c| c.f).fold(f64::INFINITY, f64::min);
    if let Some(prefer) = &options.prefer
        && let Some(c) = search::project_toward(&problem, prefer, best_f, &candidates, &nm)
    {
        candidates.push(c);
    }
    let ranked = search::rank(&problem, candidates, options.prefer.as_deref(), options.distinct, options.max_solutions);

    let solutions: Vec<Solution> =
        ranked.iter().enumerate().map(|(r, c)| solution(&problem, factors, r + 1, &c.x)).collect();
    if let Some(bad) = solutions.first().and_then(|s| s.responses.iter().find(|r| !r.predicted.is_finite())) {
        return Err(RsmError::Model(format!(
            "response {} predicts {} at the best point found, coded {:?}",
            bad.name, bad.predicted, solutions[0].coded
        )));
    }
    let best_d = solutions.iter().map(|s| s.desirability).fold(0.0, f64::max);

    let mut warnings = Vec::new();
    if best_d == 0.0 {
        warnings.push(
            "the overall desirability is 0 everywhere in the design region: the solutions are the points that come closest to the acceptable limits"
                .to_string(),
        );
    }
    let points: Vec<Vec<f64>> = ranked.into_iter().map(|c| c.x).collect();
    let set = solution_set::solution_set(&problem, factors, best_d, &points, options.seed);
    warnings.extend(set.warnings);
    Ok(Optimum { solutions, solution_set: set.ranges, warnings })
}

fn solution(problem: &Problem, factors: &[Factor], rank: usize, x: &[f64]) -> Solution {
    let responses: Vec<PredictedResponse> = problem
        .responses
        .iter()
        .map(|(p, g)| {
            let y = p.predict(x);
            PredictedResponse {
                name: g.name.clone(),
                predicted: y,
                desirability: g.desirability(y),
                intervals: p.intervals(x, problem.level),
            }
        })
        .collect();
    let terms: Vec<(f64, u8)> =
        responses.iter().zip(problem.responses).map(|(r, (_, g))| (r.desirability, g.importance)).collect();
    Solution {
        rank,
        coded: x.to_vec(),
        natural: factors.iter().zip(x).map(|(f, &c)| f.to_natural(c)).collect(),
        desirability: overall_desirability(&terms),
        responses,
    }
}

/// Checks the inputs and returns the coded search bounds.
fn validate(
    responses: &[(&dyn Predictor, ResponseGoal)],
    factors: &[Factor],
    options: &OptimizeOptions,
) -> Result<Vec<(f64, f64)>> {
    if responses.is_empty() {
        return Err(RsmError::invalid("responses", "at least one response goal is needed"));
    }
    if factors.is_empty() {
        return Err(RsmError::invalid("factors", "at least one factor is needed"));
    }
    for f in factors {
        if !(f.low.is_finite() && f.high.is_finite() && f.low < f.high) {
            return Err(RsmError::Factor {
                factor: f.name.clone(),
                reason: format!("low ({}) must be finite and below high ({})", f.low, f.high),
            });
        }
    }
    for (p, g) in responses {
        g.validate()?;
        if p.n_factors() != factors.len() {
            return Err(RsmError::invalid(
                format!("response {}", g.name),
                format!("its model has {} factors but {} factors were given", p.n_factors(), factors.len()),
            ));
        }
    }
    if options.starts == 0 {
        return Err(RsmError::invalid("starts", "must be at least 1"));
    }
    if options.max_solutions == 0 {
        return Err(RsmError::invalid("max_solutions", "must be at least 1"));
    }
    if !(options.distinct.is_finite() && options.distinct >= 0.0) {
        return Err(RsmError::invalid("distinct", format!("must be a finite distance ≥ 0, got {}", options.distinct)));
    }
    if !(options.level > 0.0 && options.level < 1.0) {
        return Err(RsmError::invalid("level", format!("must lie strictly between 0 and 1, got {}", options.level)));
    }
    let bounds = match &options.bounds {
        None => vec![(-1.0, 1.0); factors.len()],
        Some(b) => {
            if b.len() != factors.len() {
                return Err(RsmError::invalid(
                    "bounds",
                    format!("{} pairs given for {} factors", b.len(), factors.len()),
                ));
            }
            // Round-off slack for bounds converted from natural units at the ends of the range.
            const EDGE: f64 = 1e-12;
            for (f, &(lo, hi)) in factors.iter().zip(b) {
                let reason = if !(lo.is_finite() && hi.is_finite()) {
                    Some(format!("coded bounds must be finite, got ({lo}, {hi})"))
                } else if lo > hi {
                    Some(format!("coded bounds are reversed: low {lo} is above high {hi}"))
                } else if lo < -1.0 - EDGE || hi > 1.0 + EDGE {
                    Some(format!("coded bounds ({lo}, {hi}) lie outside the design region [−1, 1]"))
                } else {
                    None
                };
                if let Some(reason) = reason {
                    return Err(RsmError::Factor { factor: f.name.clone(), reason });
                }
            }
            b.iter().map(|&(lo, hi)| (lo.max(-1.0), hi.min(1.0))).collect()
        }
    };
    if let Some(p) = &options.prefer {
        if p.len() != factors.len() {
            return Err(RsmError::invalid(
                "prefer",
                format!("{} coordinates given for {} factors", p.len(), factors.len()),
            ));
        }
        if let Some(v) = p.iter().find(|v| !v.is_finite()) {
            return Err(RsmError::invalid("prefer", format!("coordinates must be finite, got {v}")));
        }
    }
    Ok(bounds)
}

#[cfg(test)]
mod tests {
    use super::paper_fixtures::{Quadratic, eq13, eq13_factors, eq14, eq14_factors};
    use super::*;

    fn range<'a>(opt: &'a Optimum, name: &str) -> &'a FactorRange {
        opt.solution_set.iter().find(|r| r.factor == name).unwrap()
    }

    /// The paper's Table 6, soil–soil part, in natural units (X1..X4).
    const TABLE6_SOIL: [f64; 4] = [0.2, 0.596, 0.01, 0.207];
    /// The paper's Table 6, soil–Q235 steel part (r1..r3).
    const TABLE6_STEEL: [f64; 3] = [0.589, 0.146, 0.369];

    fn coded(factors: &[Factor], natural: &[f64]) -> Vec<f64> {
        factors.iter().zip(natural).map(|(f, &v)| f.to_coded(v)).collect()
    }

    #[test]
    fn paper_eq14_sliding_angle_pins_static_friction_and_not_rolling_friction_or_restitution() {
        let model = eq14();
        let factors = eq14_factors();
        // Limits from the data range of Table 4; ±0.5° is half a degree of the measured 31.5°.
        let goal = ResponseGoal::target("sliding_angle", 31.5, 7.4, 32.3).with_tolerance(0.5);
        let opt = optimize(&[(&model, goal)], &factors, &OptimizeOptions::default()).unwrap();
        println!("Eq. 14 best: {:?}\n{:#?}\n{:#?}", opt.solutions[0], opt.solution_set, opt.warnings);

        let best = &opt.solutions[0];
        assert!(best.desirability > 1.0 - 1e-6, "D = {}", best.desirability);
        // Y2 = 31.5 needs r1 coded ≈ 0.95 (0.59 natural) wherever r2 and r3 are.
        assert!((best.coded[0] - 0.95).abs() < 0.05, "{:?}", best.coded);
        assert!(opt.solutions.len() > 1 && opt.solutions.iter().all(|s| s.desirability > 1.0 - 1e-6));

        let r1 = range(&opt, "soil_steel.static_friction");
        assert!(r1.determined && r1.fraction_of_range < 0.15, "{r1:?}");
        assert!(r1.min > 0.56 && r1.min < 0.58 && r1.max > 0.595 && r1.max <= 0.6, "{r1:?}");
        for name in ["soil_steel.rolling_friction", "soil_steel.restitution"] {
            let r = range(&opt, name);
            assert!(!r.determined && r.fraction_of_range > 0.9, "{r:?}");
            assert!(opt.warnings.contains(&r.note), "{name} is warned about");
        }
        assert!(
            range(&opt, "soil_steel.rolling_friction").note.starts_with(
                "soil_steel.rolling_friction: the targets are met anywhere in 0.02–0.4; the response does not determine this factor"
            ),
            "{}",
            range(&opt, "soil_steel.rolling_friction").note
        );
        for (r, v) in opt.solution_set.iter().zip(TABLE6_STEEL) {
            assert!(r.min <= v && v <= r.max, "Table 6 value {v} lies inside {r:?}");
        }
    }

    #[test]
    fn paper_eq13_repose_angle_pins_rolling_friction_near_its_lower_level() {
        let model = eq13();
        let factors = eq13_factors();
        let goal = ResponseGoal::target("repose_angle", 35.5, 34.46, 55.0).with_tolerance(0.5);
        let opt = optimize(&[(&model, goal)], &factors, &OptimizeOptions::default()).unwrap();
        println!("Eq. 13 best: {:?}\n{:#?}\n{:#?}", opt.solutions[0], opt.solution_set, opt.warnings);
        assert!(opt.solutions[0].desirability > 1.0 - 1e-6);
        let x3 = range(&opt, "soil_soil.rolling_friction");
        assert!(x3.determined && x3.min_coded == -1.0 && x3.fraction_of_range < 0.2, "{x3:?}");
        for (r, v) in opt.solution_set.iter().zip(TABLE6_SOIL) {
            // 1e-12 absorbs the round-off of coded → natural at the lower bound (0.01 + 9e-18).
            assert!(r.min - 1e-12 <= v && v <= r.max + 1e-12, "Table 6 value {v} lies inside {r:?}");
        }
    }

    #[test]
    fn paper_eq13_with_table6_preferred_ranks_a_point_within_rounding_of_table6_first() {
        let model = eq13();
        let factors = eq13_factors();
        let goal = ResponseGoal::target("repose_angle", 35.5, 34.46, 55.0).with_tolerance(0.5);
        let options = OptimizeOptions { prefer: Some(coded(&factors, &TABLE6_SOIL)), ..OptimizeOptions::default() };
        let opt = optimize(&[(&model, goal)], &factors, &options).unwrap();
        let top = &opt.solutions[0];
        println!("Eq. 13 preferred: {top:?}");
        assert!(top.desirability > 1.0 - 1e-6, "D = {}", top.desirability);
        // Table 6 prints three decimals; its own point predicts 35.45°, 0.05° short of the target,
        // and the nearest on-target point moves X3 by about 0.0004.
        for ((got, want), f) in top.natural.iter().zip(TABLE6_SOIL).zip(&factors) {
            assert!((got - want).abs() < 0.0015, "{}: {got} vs {want}", f.name);
        }
        assert!((top.responses[0].predicted - 35.5).abs() < 1e-5);
        assert_eq!(top.rank, 1);
        // It is the nearest on-target point: the linearised projection of Table 6's point onto
        // Y1 = 35.5 is 0.047° / |∇Y1| ≈ 0.0029 coded away.
        let prefer = options.prefer.as_deref().unwrap();
        assert!(search::distance(&top.coded, prefer) < 0.0032, "{:?}", top.coded);
    }

    /// y = 10 − (x0 − 0.3)² − 2(x1 + 0.2)², peak 10 inside the box.
    fn cap() -> Quadratic {
        Quadratic::new(10.0 - 0.09 - 0.08, vec![0.6, -0.8], vec![], vec![-1.0, -2.0], 0.2, 0.5)
    }

    fn two_factors() -> Vec<Factor> {
        vec![Factor::new("a", 0.0, 1.0).unwrap(), Factor::new("b", -5.0, 5.0).unwrap()]
    }

    #[test]
    fn maximize_and_minimize_of_a_concave_quadratic_find_the_interior_optimum() {
        let up = cap();
        // Upper limit above the peak, so D < 1 everywhere and the optimum is a single point.
        let opt =
            optimize(&[(&up, ResponseGoal::maximize("y", 0.0, 12.0))], &two_factors(), &OptimizeOptions::default())
                .unwrap();
        let best = &opt.solutions[0];
        assert!((best.coded[0] - 0.3).abs() < 1e-4 && (best.coded[1] + 0.2).abs() < 1e-4, "{best:?}");
        assert!((best.desirability - 10.0 / 12.0).abs() < 1e-9);
        assert!((best.natural[0] - 0.65).abs() < 1e-4 && (best.natural[1] + 1.0).abs() < 1e-3);

        let down = Quadratic::new(-(10.0 - 0.09 - 0.08), vec![-0.6, 0.8], vec![], vec![1.0, 2.0], 0.2, 0.5);
        let opt =
            optimize(&[(&down, ResponseGoal::minimize("y", -12.0, 0.0))], &two_factors(), &OptimizeOptions::default())
                .unwrap();
        let best = &opt.solutions[0];
        assert!((best.coded[0] - 0.3).abs() < 1e-4 && (best.coded[1] + 0.2).abs() < 1e-4, "{best:?}");
        assert!((best.responses[0].predicted + 10.0).abs() < 1e-8);
    }

    #[test]
    fn unreachable_target_warns_with_the_closest_prediction_and_gives_an_empty_set() {
        // y = 10 + x0 + x1 reaches 12 at most; the target 20 is not in the design region.
        let plane = Quadratic::new(10.0, vec![1.0, 1.0], vec![], vec![0.0, 0.0], 0.2, 0.5);
        let goal = ResponseGoal::target("y", 20.0, 15.0, 25.0).with_tolerance(0.5);
        let opt = optimize(&[(&plane, goal)], &two_factors(), &OptimizeOptions::default()).unwrap();
        assert!(opt.solution_set.is_empty());
        assert_eq!(opt.solutions[0].desirability, 0.0);
        assert_eq!(opt.solutions[0].coded, vec![1.0, 1.0], "the closest point is the corner");
        assert!(
            opt.warnings.iter().any(|w| w.contains("not reachable inside the design region") && w.contains("y = 12")),
            "{:?}",
            opt.warnings
        );
    }

    #[test]
    fn same_seed_gives_identical_output_and_another_seed_the_same_optimum() {
        let model = eq13();
        let factors = eq13_factors();
        let goal = ResponseGoal::target("repose_angle", 35.5, 34.46, 55.0).with_tolerance(0.5);
        let options = OptimizeOptions { starts: 12, ..OptimizeOptions::default() };
        let a = optimize(&[(&model, goal.clone())], &factors, &options).unwrap();
        let b = optimize(&[(&model, goal.clone())], &factors, &options).unwrap();
        assert_eq!(a, b);
        let c = optimize(&[(&model, goal)], &factors, &OptimizeOptions { seed: 99, ..options }).unwrap();
        assert!(c.solutions[0].desirability > 1.0 - 1e-6);
    }

    #[test]
    fn solutions_are_ranked_distinct_and_at_most_max_solutions() {
        let model = eq14();
        let goal = ResponseGoal::target("sliding_angle", 31.5, 7.4, 32.3);
        let options = OptimizeOptions { max_solutions: 4, distinct: 0.2, ..OptimizeOptions::default() };
        let opt = optimize(&[(&model, goal)], &eq14_factors(), &options).unwrap();
        assert_eq!(opt.solutions.len(), 4);
        for (i, s) in opt.solutions.iter().enumerate() {
            assert_eq!(s.rank, i + 1);
            for t in &opt.solutions[..i] {
                assert!(search::distance(&s.coded, &t.coded) >= 0.2);
            }
        }
    }

    #[test]
    fn bounds_restrict_the_search_and_can_fix_a_factor() {
        let model = eq14();
        let factors = eq14_factors();
        let goal = ResponseGoal::target("sliding_angle", 31.5, 7.4, 32.3).with_tolerance(0.5);
        let r2 = factors[1].to_coded(0.146);
        let options =
            OptimizeOptions { bounds: Some(vec![(-1.0, 1.0), (r2, r2), (0.0, 0.5)]), ..OptimizeOptions::default() };
        let opt = optimize(&[(&model, goal)], &factors, &options).unwrap();
        for s in &opt.solutions {
            assert!((s.natural[1] - 0.146).abs() < 1e-12 && (0.0..=0.5).contains(&s.coded[2]), "{s:?}");
        }
        assert_eq!(opt.solution_set[1].note, "soil_steel.rolling_friction: fixed at 0.146 by the bounds");
        assert!(opt.solution_set[2].min_coded >= 0.0 && opt.solution_set[2].max_coded <= 0.5);
    }

    #[test]
    fn validation_errors_name_the_field() {
        let model = eq14();
        let factors = eq14_factors();
        let goal = ResponseGoal::target("sliding_angle", 31.5, 7.4, 32.3);
        let ok = OptimizeOptions::default();
        let err = |responses: &[(&dyn Predictor, ResponseGoal)], factors: &[Factor], o: &OptimizeOptions| {
            optimize(responses, factors, o).unwrap_err().to_string()
        };
        let one: Vec<(&dyn Predictor, ResponseGoal)> = vec![(&model, goal.clone())];

        assert!(err(&[], &factors, &ok).contains("responses"));
        let e = err(&one, &factors[..2], &ok);
        assert!(e.contains("response sliding_angle") && e.contains("3 factors but 2"), "{e}");
        let e = err(&[(&model, goal.clone().with_importance(9))], &factors, &ok);
        assert!(e.contains("response sliding_angle: importance"), "{e}");
        let e = err(&one, &factors, &OptimizeOptions { starts: 0, ..ok.clone() });
        assert!(e.contains("starts"), "{e}");
        let e = err(
            &one,
            &factors,
            &OptimizeOptions { bounds: Some(vec![(-1.0, 1.0), (0.5, -0.5), (-1.0, 1.0)]), ..ok.clone() },
        );
        assert!(e.contains("soil_steel.rolling_friction") && e.contains("reversed"), "{e}");
        let e = err(
            &one,
            &factors,
            &OptimizeOptions { bounds: Some(vec![(-1.0, 1.0), (-1.0, 1.0), (-1.5, 1.0)]), ..ok.clone() },
        );
        assert!(e.contains("soil_steel.restitution") && e.contains("outside"), "{e}");
        let e = err(&one, &factors, &OptimizeOptions { bounds: Some(vec![(-1.0, 1.0)]), ..ok.clone() });
        assert!(e.contains("bounds"), "{e}");
        let e = err(&one, &factors, &OptimizeOptions { prefer: Some(vec![0.0; 4]), ..ok.clone() });
        assert!(e.contains("prefer") && e.contains("4 coordinates given for 3 factors"), "{e}");
        let e = err(&one, &factors, &OptimizeOptions { level: 1.0, ..ok.clone() });
        assert!(e.contains("level"), "{e}");
        let e = err(&one, &factors, &OptimizeOptions { max_solutions: 0, ..ok.clone() });
        assert!(e.contains("max_solutions"), "{e}");
        let e = err(&one, &factors, &OptimizeOptions { distinct: f64::NAN, ..ok });
        assert!(e.contains("distinct"), "{e}");
    }

    /// A model that predicts NaN everywhere must be an error, not a panic or a NaN solution.
    #[test]
    fn non_finite_predictions_are_an_error() {
        let nan = Quadratic::new(f64::NAN, vec![0.0], vec![], vec![0.0], 0.1, 0.2);
        let f = vec![Factor::new("a", 0.0, 1.0).unwrap()];
        let e =
            optimize(&[(&nan, ResponseGoal::maximize("y", 0.0, 1.0))], &f, &OptimizeOptions::default()).unwrap_err();
        assert!(e.to_string().contains("response y predicts NaN"), "{e}");
    }
}
