//! `demcal design`: build a Box–Behnken, central composite or three-level factorial design as a run
//! sheet (CSV, or the [`rsm::design::Design`] as JSON), or check that a run table is a valid design.
//!
//! The run sheet has the columns `std,run,type`, then `<name>_coded` and `<name>` for every factor,
//! rows in run order: standard order by default, a reproducible random order with `--seed`.

use crate::table::{read_run_table, write_csv};
use crate::text::TextTable;
use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand, ValueEnum};
use rsm::Factor;
use rsm::design::{self, CcdVariant, Design, DesignCheck, fmt_code, fmt_num};
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `demcal design`.
#[derive(Debug, Args)]
pub struct DesignArgs {
    #[command(subcommand)]
    pub command: DesignCommand,
}

/// The designs `demcal design` builds, and the checker.
#[derive(Debug, Subcommand)]
pub enum DesignCommand {
    /// Box–Behnken design for 3 to 7 factors (the paper's Tables 3 and 4 are 4- and 3-factor ones).
    Bbd(BbdArgs),
    /// Central composite design for 2 to 7 factors.
    Ccd(CcdArgs),
    /// Three-level full factorial for 2 to 7 factors (3^k runs).
    Factorial(FactorialArgs),
    /// Check a run table: recover each factor's levels, name the design, list what is wrong.
    Check(CheckArgs),
}

/// The factors of a design to build.
#[derive(Debug, Args)]
pub struct FactorOpts {
    /// Number of factors.
    #[arg(long, value_name = "K")]
    pub factors: usize,
    /// Factor names, comma-separated, one per factor (default A, B, C, …, as Design-Expert labels them).
    #[arg(long, value_delimiter = ',', value_name = "NAMES")]
    pub names: Option<Vec<String>>,
    /// Natural values coded −1, comma-separated, one per factor (default −1: the design stays coded).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_name = "VALUES")]
    pub low: Option<Vec<f64>>,
    /// Natural values coded +1, comma-separated, one per factor (default +1).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_name = "VALUES")]
    pub high: Option<Vec<f64>>,
}

/// Where and how a built design is written.
#[derive(Debug, Args)]
pub struct OutputOpts {
    /// Randomise the run order with this seed (the same seed gives the same order on every
    /// machine); without it the runs are in standard order.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Write to this file instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Write the design as JSON (kind, factors, points with coded and natural values) instead of CSV.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `demcal design bbd`.
#[derive(Debug, Args)]
pub struct BbdArgs {
    #[command(flatten)]
    pub factors: FactorOpts,
    /// Centre points (default 5 for 3–4 factors, 6 for 5–7: Design-Expert's defaults).
    #[arg(long, value_name = "N")]
    pub center: Option<usize>,
    #[command(flatten)]
    pub output: OutputOpts,
}

/// Placement of a central composite design's axial points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Variant {
    /// Factorial at the limits, axial points outside them at ±α.
    Circumscribed,
    /// Axial points on the faces of the cube (α = 1): three levels, nothing outside the limits.
    #[value(alias = "face-centered")]
    FaceCentred,
    /// Axial points at the limits, factorial shrunk to ±1/α: nothing outside the limits.
    Inscribed,
}

impl From<Variant> for CcdVariant {
    fn from(v: Variant) -> Self {
        match v {
            Variant::Circumscribed => CcdVariant::Circumscribed,
            Variant::FaceCentred => CcdVariant::FaceCentred,
            Variant::Inscribed => CcdVariant::Inscribed,
        }
    }
}

/// Arguments of `demcal design ccd`.
#[derive(Debug, Args)]
pub struct CcdArgs {
    #[command(flatten)]
    pub factors: FactorOpts,
    /// Where the axial points go.
    #[arg(long, value_enum, default_value_t = Variant::Circumscribed)]
    pub variant: Variant,
    /// Axial distance α in coded units (default: rotatable, (factorial runs)^¼; face-centred is 1).
    #[arg(long)]
    pub alpha: Option<f64>,
    /// Use the 2^(k−1) half fraction for the factorial part (5 or more factors).
    #[arg(long)]
    pub half_fraction: bool,
    /// Centre points (default 5 for 2 factors, 6 for more: Design-Expert's defaults).
    #[arg(long, value_name = "N")]
    pub center: Option<usize>,
    #[command(flatten)]
    pub output: OutputOpts,
}

/// Arguments of `demcal design factorial`.
#[derive(Debug, Args)]
pub struct FactorialArgs {
    #[command(flatten)]
    pub factors: FactorOpts,
    /// Extra centre replicates beyond the one centre point of the 3^k (default 0).
    #[arg(long, value_name = "N")]
    pub center: Option<usize>,
    #[command(flatten)]
    pub output: OutputOpts,
}

/// Arguments of `demcal design check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Run table (CSV with a header row).
    pub runs: PathBuf,
    /// Factor columns, comma-separated (default: every column except run numbers and columns with
    /// more than 5 distinct values, which are responses).
    #[arg(long, value_delimiter = ',', value_name = "COLUMNS")]
    pub factors: Option<Vec<String>>,
    /// Print the check as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `demcal design`.
pub fn run(args: DesignArgs) -> Result<()> {
    match args.command {
        DesignCommand::Bbd(a) => {
            let design = design::box_behnken(factors(&a.factors)?, a.center)?;
            emit(design, &a.output)
        }
        DesignCommand::Ccd(a) => {
            if a.variant == Variant::FaceCentred && a.alpha.is_some_and(|x| x != 1.0) {
                bail!("--alpha: a face-centred design has α = 1; leave --alpha out or choose another --variant");
            }
            let design =
                design::central_composite(factors(&a.factors)?, a.variant.into(), a.alpha, a.half_fraction, a.center)?;
            emit(design, &a.output)
        }
        DesignCommand::Factorial(a) => {
            let design = design::factorial3(factors(&a.factors)?, a.center)?;
            emit(design, &a.output)
        }
        DesignCommand::Check(a) => check(&a),
    }
}

/// The factors from `--factors`, `--names`, `--low` and `--high`.
fn factors(opts: &FactorOpts) -> Result<Vec<Factor>> {
    let k = opts.factors;
    let names: Vec<String> = match &opts.names {
        Some(names) if names.len() != k => {
            bail!("--names gives {} names for {k} factors (--factors {k})", names.len())
        }
        Some(names) => names.iter().map(|n| n.trim().to_string()).collect(),
        None => (0..k).map(|i| rsm::factor::letter(i).to_string()).collect(),
    };
    let (low, high) = match (&opts.low, &opts.high) {
        (None, None) => (vec![-1.0; k], vec![1.0; k]),
        (Some(low), Some(high)) => {
            for (option, values) in [("--low", low), ("--high", high)] {
                if values.len() != k {
                    bail!("{option} gives {} values for {k} factors (--factors {k})", values.len());
                }
            }
            (low.clone(), high.clone())
        }
        _ => bail!("--low and --high go together: give both, one value per factor, or neither"),
    };
    names
        .into_iter()
        .zip(low.into_iter().zip(high))
        .map(|(name, (lo, hi))| Factor::new(name, lo, hi).context("in --names/--low/--high"))
        .collect()
}

/// Writes a design as CSV or JSON, randomised when a seed is given.
fn emit(mut design: Design, opts: &OutputOpts) -> Result<()> {
    if let Some(seed) = opts.seed {
        design.randomize(seed);
    }
    if opts.json {
        let text = serde_json::to_string_pretty(&design)?;
        match &opts.out {
            Some(path) => {
                std::fs::write(path, text + "\n").with_context(|| format!("cannot write {}", path.display()))?
            }
            None => print_stdout(&format!("{text}\n"))?,
        }
    } else {
        let (header, rows) = run_sheet(&design);
        write_csv(opts.out.as_deref(), &header, &rows)?;
    }
    // The summary goes to standard error when standard output carries the design, so that pipes get
    // the CSV or JSON alone.
    match &opts.out {
        Some(path) => println!("{} -> {}", design.name(), path.display()),
        None => eprintln!("{}", design.name()),
    }
    Ok(())
}

/// Header and rows of the CSV run sheet, rows in run order.
fn run_sheet(design: &Design) -> (Vec<String>, Vec<Vec<String>>) {
    let mut header: Vec<String> = ["std", "run", "type"].map(String::from).to_vec();
    header.extend(design.factors.iter().map(|f| format!("{}_coded", f.name)));
    header.extend(design.factors.iter().map(|f| f.name.clone()));
    let rows = design
        .in_run_order()
        .iter()
        .map(|p| {
            let mut row = vec![p.std_order.to_string(), p.run_order.to_string(), p.point_type.as_str().to_string()];
            row.extend(p.coded.iter().map(|&c| fmt_num(c)));
            row.extend(p.natural.iter().map(|&v| fmt_num(v)));
            row
        })
        .collect();
    (header, rows)
}

/// `demcal design check`: prints the report, then fails when the design is not valid.
fn check(args: &CheckArgs) -> Result<()> {
    let table = read_run_table(&args.runs)?;
    let factors: Vec<String> = match &args.factors {
        Some(f) => f.iter().map(|s| s.trim().to_string()).collect(),
        None => design::guess_factor_columns(&table),
    };
    if factors.is_empty() {
        bail!(
            "{}: no factor columns found (every column is a run number or has more than 5 distinct values); \
             name them with --factors",
            args.runs.display()
        );
    }
    let result = design::check_design(&table, &factors).with_context(|| format!("in {}", args.runs.display()))?;
    if args.json {
        print_stdout(&format!("{}\n", serde_json::to_string_pretty(&result)?))?;
    } else {
        print_stdout(&report(&result))?;
    }
    if !result.valid {
        bail!("{} is not a valid design ({})", args.runs.display(), plural(result.problems.len(), "problem"));
    }
    Ok(())
}

/// Writes to standard output; a reader that closed the pipe early (`| head`) is not an error.
fn print_stdout(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e).context("cannot write to standard output"),
        _ => Ok(()),
    }
}

fn plural(n: usize, word: &str) -> String {
    if n == 1 { format!("1 {word}") } else { format!("{n} {word}s") }
}

/// The human-readable check: design name, levels of each factor, centre points, problems.
fn report(check: &DesignCheck) -> String {
    let mut out = format!("{}\n\n", check.name);
    let codes: Vec<Vec<String>> = check.factors.iter().zip(&check.levels).map(|(f, l)| level_codes(f, l)).collect();
    out.push_str("Factor levels (coded → natural):\n");
    if codes.windows(2).all(|w| w[0] == w[1]) {
        // Every factor on the same coded levels: one table, as Tables 1 and 2 of the paper.
        let mut header = vec!["factor".to_string()];
        header.extend(codes[0].iter().cloned());
        let mut table = TextTable::new(&header);
        for (f, levels) in check.factors.iter().zip(&check.levels) {
            let mut row = vec![f.name.clone()];
            row.extend(levels.iter().map(|&v| fmt_num(v)));
            table.row(row);
        }
        out.push_str(&table.render(2));
    } else {
        for ((f, levels), codes) in check.factors.iter().zip(&check.levels).zip(&codes) {
            let pairs: Vec<String> = codes.iter().zip(levels).map(|(c, &v)| format!("{c} = {}", fmt_num(v))).collect();
            out.push_str(&format!("  {}: {}\n", f.name, pairs.join(", ")));
        }
    }
    out.push_str(&format!("\nCentre points: {}\n\n", check.center_points));
    if check.problems.is_empty() {
        out.push_str(if check.valid { "No problems: a valid design.\n" } else { "Not a recognised design.\n" });
    } else {
        out.push_str(&format!("{}:\n", plural(check.problems.len(), "problem")));
        for p in &check.problems {
            out.push_str(&format!("  - {p}\n"));
        }
    }
    out
}

/// Coded value of each natural level, for the report's header ("-1", "0", "+1", "+1.682").
fn level_codes(f: &Factor, levels: &[f64]) -> Vec<String> {
    levels.iter().map(|&v| if f.high > f.low { fmt_code(f.to_coded(v)) } else { "0".to_string() }).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    /// A file of the shared test data folder (`tests/data/`).
    fn data(name: &str) -> PathBuf {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/data").join(name)
    }

    #[derive(Debug, Parser)]
    struct TestCli {
        #[command(subcommand)]
        command: DesignCommand,
    }

    fn parse(args: &[&str]) -> DesignCommand {
        TestCli::try_parse_from(std::iter::once("design").chain(args.iter().copied())).unwrap().command
    }

    fn factor_opts(args: &[&str]) -> FactorOpts {
        match parse(args) {
            DesignCommand::Bbd(a) => a.factors,
            other => panic!("not bbd: {other:?}"),
        }
    }

    #[test]
    fn paper_factors_are_read_from_names_low_and_high() {
        let opts = factor_opts(&[
            "bbd",
            "--factors",
            "4",
            "--names",
            "surface_energy,static_friction,rolling_friction,restitution",
            "--low",
            "0.1,0.32,0.01,0.1",
            "--high",
            "0.3,1,0.3,0.5",
        ]);
        let f = factors(&opts).unwrap();
        assert_eq!(f[1], Factor::new("static_friction", 0.32, 1.0).unwrap());
        assert_eq!(f.len(), 4);
    }

    #[test]
    fn factors_default_to_letters_coded_minus_one_to_one() {
        let f = factors(&factor_opts(&["bbd", "--factors", "3"])).unwrap();
        let names: Vec<&str> = f.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["A", "B", "C"]);
        assert!(f.iter().all(|f| f.low == -1.0 && f.high == 1.0));
    }

    #[test]
    fn negative_limits_parse() {
        let f = factors(&factor_opts(&["bbd", "--factors", "3", "--low", "-2,-1,0", "--high", "2,1,5"])).unwrap();
        assert_eq!((f[0].low, f[0].high), (-2.0, 2.0));
    }

    #[test]
    fn counts_that_differ_from_factors_are_refused_naming_the_option() {
        let e = factors(&factor_opts(&["bbd", "--factors", "4", "--names", "a,b,c"])).unwrap_err();
        assert_eq!(e.to_string(), "--names gives 3 names for 4 factors (--factors 4)");
        let e = factors(&factor_opts(&["bbd", "--factors", "3", "--low", "0,0,0", "--high", "1,1"])).unwrap_err();
        assert_eq!(e.to_string(), "--high gives 2 values for 3 factors (--factors 3)");
        let e = factors(&factor_opts(&["bbd", "--factors", "3", "--low", "0,0,0"])).unwrap_err();
        assert!(e.to_string().starts_with("--low and --high go together"), "{e}");
        let e = factors(&factor_opts(&["bbd", "--factors", "3", "--low", "0,0,2", "--high", "1,1,1"])).unwrap_err();
        assert!(format!("{e:#}").contains("factor C: low (2) must be below high (1)"), "{e:#}");
    }

    #[test]
    fn ccd_variant_names_parse_in_both_spellings() {
        for (word, want) in [
            ("face-centred", Variant::FaceCentred),
            ("face-centered", Variant::FaceCentred),
            ("inscribed", Variant::Inscribed),
        ] {
            match parse(&["ccd", "--factors", "3", "--variant", word]) {
                DesignCommand::Ccd(a) => assert_eq!(a.variant, want),
                other => panic!("not ccd: {other:?}"),
            }
        }
    }

    #[test]
    fn run_sheet_has_std_run_type_coded_then_natural_columns_in_run_order() {
        let f = vec![
            Factor::new("mu_s", 0.32, 1.0).unwrap(),
            Factor::new("mu_r", 0.01, 0.3).unwrap(),
            Factor::new("e", 0.1, 0.5).unwrap(),
        ];
        let mut d = design::box_behnken(f, None).unwrap();
        d.randomize(1);
        let (header, rows) = run_sheet(&d);
        assert_eq!(header, ["std", "run", "type", "mu_s_coded", "mu_r_coded", "e_coded", "mu_s", "mu_r", "e"]);
        assert_eq!(rows.len(), 17);
        let runs: Vec<usize> = rows.iter().map(|r| r[1].parse().unwrap()).collect();
        assert_eq!(runs, (1..=17).collect::<Vec<_>>());
        let std1 = rows.iter().find(|r| r[0] == "1").unwrap();
        assert_eq!(std1[2..], ["edge", "-1", "-1", "0", "0.32", "0.01", "0.3"]);
    }

    #[test]
    fn report_of_paper_table3_lists_the_table1_levels() {
        let table = read_run_table(&data("table3_repose_bbd.csv")).unwrap();
        let c = design::check_design(&table, &design::guess_factor_columns(&table)).unwrap();
        let text = report(&c);
        assert!(text.starts_with("Box–Behnken, 4 factors, 24 edge + 5 centre = 29 runs\n"), "{text}");
        let row = |name: &str| {
            text.lines().map(|l| l.split_whitespace().collect::<Vec<_>>()).find(|w| w.first() == Some(&name))
        };
        assert_eq!(row("factor").unwrap(), ["factor", "-1", "0", "+1"]);
        assert_eq!(row("soil_soil_static_friction").unwrap(), ["soil_soil_static_friction", "0.32", "0.66", "1"]);
        assert!(text.ends_with("No problems: a valid design.\n"), "{text}");
    }

    #[test]
    fn check_of_a_broken_table_fails_after_the_report() {
        let dir = std::env::temp_dir().join(format!("demcal-design-check-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("broken.csv");
        let text = std::fs::read_to_string(data("table4_slide_bbd.csv")).unwrap();
        let kept: Vec<&str> = text.lines().enumerate().filter(|(i, _)| *i != 3).map(|(_, l)| l).collect();
        std::fs::write(&path, kept.join("\n")).unwrap();
        let e = check(&CheckArgs { runs: path.clone(), factors: None, json: false }).unwrap_err();
        assert!(e.to_string().ends_with("is not a valid design (1 problem)"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
