//! `demcal optimize`: factor settings that hit measured targets, by Derringer–Suich desirability
//! over the fitted response surfaces, with the set of settings that meet the targets equally well.

use crate::cmd::fit::{ModelArgs, load_and_analyze};
use crate::table::read_run_table;
use crate::text::TextTable;
use anyhow::{Context, Result, bail};
use clap::Args;
use rsm::format::de;
use rsm::optimize::{OptimizeOptions, Predictor, ResponseGoal, optimize};
use serde::Serialize;
use std::path::PathBuf;

/// Arguments of `demcal optimize`.
#[derive(Debug, Args)]
pub struct OptimizeArgs {
    /// Run table (CSV with a header row) holding the factor columns and every response column.
    pub data: PathBuf,
    /// A response column; repeat for several responses (matched in order with --target etc.).
    #[arg(long = "response", required = true)]
    pub responses: Vec<String>,
    /// The goal of each response: a number (hit this target, e.g. a measured repose angle),
    /// `max`, `min` or `range` (stay within --lower/--upper).
    #[arg(long = "target", required = true, allow_hyphen_values = true)]
    pub targets: Vec<String>,
    /// Lower limit of each response's acceptable range (default: the lowest observed value).
    #[arg(long = "lower", allow_hyphen_values = true)]
    pub lowers: Vec<f64>,
    /// Upper limit of each response's acceptable range (default: the highest observed value).
    #[arg(long = "upper", allow_hyphen_values = true)]
    pub uppers: Vec<f64>,
    /// How close to a target counts as meeting it, in response units, for the solution set
    /// (default: 1% of the target, about a protractor reading's precision on a repose angle).
    #[arg(long = "tolerance")]
    pub tolerances: Vec<f64>,
    /// Importance of each response, 1 to 5 (default 3).
    #[arg(long = "importance")]
    pub importances: Vec<u8>,
    /// Desirability weight (shape exponent) of each response, 0.1 to 10 (default 1).
    #[arg(long = "weight")]
    pub weights: Vec<f64>,
    #[command(flatten)]
    pub model: ModelArgs,
    /// Seed of the optimiser's random start points.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Number of start points of the multi-start search.
    #[arg(long, default_value_t = 40)]
    pub starts: usize,
    /// Most solutions to list.
    #[arg(long, default_value_t = 10)]
    pub solutions: usize,
    /// A point in natural units, `name=value,...` (every factor): among equally good solutions,
    /// prefer those nearest it, e.g. literature values or the previous calibration.
    #[arg(long)]
    pub prefer: Option<String>,
    /// Narrow the search region of a factor, `name=low:high` in natural units; repeatable.
    #[arg(long = "bound")]
    pub bounds: Vec<String>,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Serialize)]
struct Report<'a> {
    goals: &'a [ResponseGoal],
    factors: &'a [rsm::Factor],
    #[serde(flatten)]
    optimum: &'a rsm::optimize::Optimum,
}

fn nth<T: Copy>(values: &[T], i: usize, n: usize, name: &str) -> Result<Option<T>> {
    match values.len() {
        0 => Ok(None),
        len if len == n => Ok(Some(values[i])),
        len => bail!("--{name} is given {len} times for {n} responses: give it once per response, in the same order"),
    }
}

fn parse_assignments(text: &str, factors: &[rsm::Factor], what: &str) -> Result<Vec<(usize, String)>> {
    text.split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|kv| {
            let (k, v) = kv.split_once('=').with_context(|| format!("--{what}: expected name=value, got {kv:?}"))?;
            let i = factors
                .iter()
                .position(|f| f.name == k.trim())
                .with_context(|| format!("--{what}: no factor named {:?}; factors are {}", k.trim(), names(factors)))?;
            Ok((i, v.trim().to_string()))
        })
        .collect()
}

fn names(factors: &[rsm::Factor]) -> String {
    factors.iter().map(|f| f.name.as_str()).collect::<Vec<_>>().join(", ")
}

/// Runs `demcal optimize`.
pub fn run(args: OptimizeArgs) -> Result<()> {
    let n = args.responses.len();
    if args.targets.len() != n {
        bail!(
            "--target is given {} times for {n} responses: give one goal per --response, in the same order",
            args.targets.len()
        );
    }
    let table = read_run_table(&args.data)?;
    let mut fits = Vec::with_capacity(n);
    let mut goals = Vec::with_capacity(n);
    for (i, response) in args.responses.iter().enumerate() {
        let others: Vec<String> = args.responses.iter().filter(|r| *r != response).cloned().collect();
        let (fit, _, _) = load_and_analyze(&table, response, &others, &args.model)
            .with_context(|| format!("cannot fit {response} in {}", args.data.display()))?;
        let y = &fit.data.y;
        let (obs_lo, obs_hi) = y.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
        let lower = nth(&args.lowers, i, n, "lower")?.unwrap_or(obs_lo);
        let upper = nth(&args.uppers, i, n, "upper")?.unwrap_or(obs_hi);
        let target_text = args.targets[i].trim().to_ascii_lowercase();
        let mut goal = match target_text.as_str() {
            "max" | "maximize" | "maximise" => ResponseGoal::maximize(response.clone(), lower, upper),
            "min" | "minimize" | "minimise" => ResponseGoal::minimize(response.clone(), lower, upper),
            "range" | "in-range" => ResponseGoal::in_range(response.clone(), lower, upper),
            t => {
                let target: f64 =
                    t.parse().ok().filter(|v: &f64| v.is_finite()).with_context(|| {
                        format!("--target for {response}: {t:?} is not a number, max, min or range")
                    })?;
                // Design-Expert's default limits are the observed range; a target outside it
                // widens them rather than being refused, since measured targets often are.
                let lower = if nth(&args.lowers, i, n, "lower")?.is_none() { lower.min(target) } else { lower };
                let upper = if nth(&args.uppers, i, n, "upper")?.is_none() { upper.max(target) } else { upper };
                ResponseGoal::target(response.clone(), target, lower, upper).with_tolerance(0.01 * target.abs())
            }
        };
        if let Some(t) = nth(&args.tolerances, i, n, "tolerance")? {
            goal = goal.with_tolerance(t);
        }
        if let Some(imp) = nth(&args.importances, i, n, "importance")? {
            goal = goal.with_importance(imp);
        }
        if let Some(w) = nth(&args.weights, i, n, "weight")? {
            goal = goal.with_weights(w, w);
        }
        goal.validate()?;
        if let Some(first) = fits.first() {
            let first: &rsm::Fit = first;
            if first.data.factors.iter().map(|f| &f.name).ne(fit.data.factors.iter().map(|f| &f.name)) {
                bail!("responses {} and {response} have different factors", first.data.response);
            }
        }
        fits.push(fit);
        goals.push(goal);
    }
    let factors = fits[0].data.factors.clone();
    let mut options = OptimizeOptions {
        starts: args.starts,
        seed: args.seed,
        max_solutions: args.solutions,
        ..OptimizeOptions::default()
    };
    if let Some(p) = &args.prefer {
        let given = parse_assignments(p, &factors, "prefer")?;
        let mut point = vec![f64::NAN; factors.len()];
        for (i, v) in given {
            let v: f64 = v.parse().with_context(|| format!("--prefer {}: {v:?} is not a number", factors[i].name))?;
            point[i] = factors[i].to_coded(v);
        }
        if let Some(i) = point.iter().position(|v| v.is_nan()) {
            bail!("--prefer: give a value for every factor; {} is missing", factors[i].name);
        }
        options.prefer = Some(point);
    }
    if !args.bounds.is_empty() {
        let mut b = vec![(-1.0, 1.0); factors.len()];
        for spec in &args.bounds {
            for (i, v) in parse_assignments(spec, &factors, "bound")? {
                let (lo, hi) = v
                    .split_once(':')
                    .with_context(|| format!("--bound {}: expected low:high, got {v:?}", factors[i].name))?;
                let parse = |s: &str| {
                    s.trim()
                        .parse::<f64>()
                        .with_context(|| format!("--bound {}: {s:?} is not a number", factors[i].name))
                };
                let (lo, hi) = (parse(lo)?, parse(hi)?);
                let f = &factors[i];
                if lo < f.low || hi > f.high || lo > hi {
                    bail!(
                        "--bound {}: {lo}:{hi} must be a range inside the design region {}:{} (low before high)",
                        f.name,
                        f.low,
                        f.high
                    );
                }
                b[i] = (f.to_coded(lo), f.to_coded(hi));
            }
        }
        options.bounds = Some(b);
    }
    let pairs: Vec<(&dyn Predictor, ResponseGoal)> =
        fits.iter().zip(&goals).map(|(f, g)| (f as &dyn Predictor, g.clone())).collect();
    let optimum = optimize(&pairs, &factors, &options)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&Report { goals: &goals, factors: &factors, optimum: &optimum })?);
        return Ok(());
    }
    print!("{}", render(&goals, &factors, &optimum, &options));
    Ok(())
}

fn render(
    goals: &[ResponseGoal],
    factors: &[rsm::Factor],
    o: &rsm::optimize::Optimum,
    options: &OptimizeOptions,
) -> String {
    let mut s = format!(
        "Optimisation: {} response(s), {} factors, {} starts, seed {}\n\nGoals\n",
        goals.len(),
        factors.len(),
        options.starts,
        options.seed
    );
    let mut t = TextTable::new(&["Response", "Goal", "Lower", "Upper", "Weights", "Importance"]);
    for g in goals {
        t.row(vec![
            g.name.clone(),
            g.describe(),
            format!("{}", g.lower),
            format!("{}", g.upper),
            format!("{}/{}", g.weight_lower, g.weight_upper),
            g.importance.to_string(),
        ]);
    }
    s.push_str(&t.render(2));
    s.push_str("\nSolutions (natural units)\n");
    let mut header: Vec<String> = vec!["#".into()];
    header.extend(factors.iter().map(|f| f.name.clone()));
    for g in goals {
        header.push(g.name.clone());
        header.push("95% CI".into());
        header.push("95% PI".into());
    }
    header.push("Desirability".into());
    let mut t = TextTable::new(&header);
    for sol in &o.solutions {
        let mut row = vec![sol.rank.to_string()];
        row.extend(sol.natural.iter().map(|v| format!("{v:.4}")));
        for r in &sol.responses {
            row.push(de(r.predicted));
            row.push(format!("{}–{}", de(r.intervals.ci_low), de(r.intervals.ci_high)));
            row.push(format!("{}–{}", de(r.intervals.pi_low), de(r.intervals.pi_high)));
        }
        row.push(format!("{:.3}", sol.desirability));
        t.row(row);
    }
    s.push_str(&t.render(2));
    if !o.solution_set.is_empty() {
        s.push_str("\nSolution set: where every target is still met within its tolerance\n");
        let mut t = TextTable::new(&["Factor", "Min", "Max", "% of range", "Determined"]);
        for r in &o.solution_set {
            t.row(vec![
                r.factor.clone(),
                format!("{:.4}", r.min),
                format!("{:.4}", r.max),
                format!("{:.0}", 100.0 * r.fraction_of_range),
                if r.determined { "yes" } else { "no" }.into(),
            ]);
        }
        s.push_str(&t.render(2));
        for r in o.solution_set.iter().filter(|r| r.determined) {
            s.push_str(&format!("  {}\n", r.note));
        }
    }
    if !o.warnings.is_empty() {
        s.push_str("\nWarnings\n");
        for w in &o.warnings {
            s.push_str(&format!("  ! {w}\n"));
        }
    }
    s
}
