//! `demcal fit`: a response-surface fit with the ANOVA, fit statistics, coefficients, equations,
//! diagnostics and fit summary, as Design-Expert prints them; `--json` gives the whole
//! [`rsm::Analysis`].

use crate::table::read_run_table;
use crate::text::{TextTable, opt, opt_p};
use anyhow::{Context, Result, bail};
use clap::Args;
use rsm::data::RunTable;
use rsm::format::{de, p_value};
use rsm::{Analysis, AnalysisOptions, FitData, ModelKind, analyze};
use std::path::PathBuf;

/// Which data and model to fit; shared by `fit` and `optimize`.
#[derive(Debug, Args)]
pub struct ModelArgs {
    /// Factor columns, comma-separated (default: every column but the responses and run numbers).
    #[arg(long, value_delimiter = ',')]
    pub factors: Option<Vec<String>>,
    /// Model: `linear`, `2fi`, `quadratic` (default), `cubic`, or `reduced TERMS` with a
    /// comma-separated hierarchical term list such as `A,B,C,AB,A^2`.
    #[arg(long, num_args = 1..=2, value_names = ["MODEL", "TERMS"], default_values = ["quadratic"])]
    pub model: Vec<String>,
    /// Backward elimination by p-value, keeping the model hierarchical; optional α-out (default 0.1).
    #[arg(long, num_args = 0..=1, default_missing_value = "0.1", value_name = "ALPHA_OUT")]
    pub backward: Option<f64>,
    /// How coded units are set: `auto` (from the recognised design, so a circumscribed CCD codes
    /// its factorial points ±1; otherwise each factor's observed range) or `range` (observed range).
    #[arg(long, default_value = "auto", value_parser = ["auto", "range"])]
    pub coding: String,
}

/// Arguments of `demcal fit`.
#[derive(Debug, Args)]
pub struct FitArgs {
    /// Run table (CSV with a header row): factor columns and the response.
    pub data: PathBuf,
    /// The response column to fit.
    #[arg(long)]
    pub response: String,
    #[command(flatten)]
    pub model: ModelArgs,
    /// Print the complete analysis as JSON (the `rsm::Analysis` schema, documented in the README).
    #[arg(long)]
    pub json: bool,
}

/// Reads and validates the data for one response and fits it.
pub fn load_and_analyze(
    table: &RunTable,
    response: &str,
    other_responses: &[String],
    args: &ModelArgs,
) -> Result<(rsm::Fit, Analysis, Option<String>)> {
    let factor_names: Vec<String> = match &args.factors {
        Some(f) => f.iter().map(|s| s.trim().to_string()).collect(),
        None => table
            .columns
            .iter()
            .filter(|c| c.as_str() != response && !other_responses.contains(c) && !RunTable::is_index_column(c))
            // A run sheet from `demcal design` has `<name>_coded` beside `<name>`: fit the natural one.
            .filter(|c| !c.strip_suffix("_coded").is_some_and(|base| table.columns.iter().any(|o| o == base)))
            .cloned()
            .collect(),
    };
    if factor_names.len() < 2 || factor_names.len() > 7 {
        bail!(
            "a response-surface fit needs 2 to 7 factors, got {} ({}){}",
            factor_names.len(),
            factor_names.join(", "),
            if args.factors.is_none() { "; name the factor columns with --factors" } else { "" }
        );
    }
    let (coding, design_name) = if args.coding == "auto" {
        match rsm::design::check_design(table, &factor_names) {
            Ok(check) if check.kind.is_some() => (Some(check.factors.clone()), Some(check.name.clone())),
            _ => (None, None),
        }
    } else {
        (None, None)
    };
    let data = FitData::from_table(table, response, Some(&factor_names), coding)?;
    let k = data.k();
    let model = match args.model.as_slice() {
        [m] => ModelKind::parse(m, k)?,
        [m, terms] if m.eq_ignore_ascii_case("reduced") => ModelKind::parse(terms, k)?,
        [m, _] => bail!("--model: only `reduced` takes a term list, got `{m}`"),
        _ => bail!("--model: give a model name"),
    };
    if let ModelKind::Reduced(t) = &model
        && t.is_empty()
    {
        bail!("--model reduced: the term list is empty");
    }
    let options = AnalysisOptions { model, backward: args.backward, ..AnalysisOptions::default() };
    let (fit, analysis) = analyze(&data, &options)?;
    Ok((fit, analysis, design_name))
}

/// Runs `demcal fit`.
pub fn run(args: FitArgs) -> Result<()> {
    let table = read_run_table(&args.data)?;
    let (_, analysis, design) = load_and_analyze(&table, &args.response, &[], &args.model)
        .with_context(|| format!("cannot fit {} in {}", args.response, args.data.display()))?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&analysis)?);
    } else {
        print!("{}", render(&analysis, design.as_deref()));
    }
    Ok(())
}

/// The Design-Expert-like report of an analysis.
pub fn render(a: &Analysis, design: Option<&str>) -> String {
    let mut s = String::new();
    s.push_str(&format!("Response: {}   ({} runs, {} model)\n", a.response, a.runs, a.model));
    if let Some(d) = design {
        s.push_str(&format!("Design:   {d}\n"));
    }
    s.push_str("\nFactors (coded −1 … +1)\n");
    let mut t = TextTable::new(&["", "Name", "Low (−1)", "High (+1)"]);
    for (i, f) in a.factors.iter().enumerate() {
        t.row(vec![rsm::factor::letter(i).to_string(), f.name.clone(), format!("{}", f.low), format!("{}", f.high)]);
    }
    s.push_str(&t.render(2));

    let fs = &a.fit_summary;
    s.push_str("\nFit summary: sequential model sum of squares [Type I]\n");
    s.push_str(&summary_table(&fs.sequential));
    if !fs.lack_of_fit.is_empty() {
        s.push_str("\nFit summary: lack of fit tests\n");
        s.push_str(&summary_table(&fs.lack_of_fit));
    }
    s.push_str("\nFit summary: model summary statistics\n");
    let mut t = TextTable::new(&["Source", "Std. Dev.", "R²", "Adjusted R²", "Predicted R²", "PRESS", ""]);
    for m in &fs.models {
        let note = mark(m.aliased, m.suggested);
        t.row(vec![
            m.model.clone(),
            opt(m.std_dev),
            format!("{:.4}", m.r_squared),
            m.adj_r_squared.map(|v| format!("{v:.4}")).unwrap_or_default(),
            m.pred_r_squared.map(|v| format!("{v:.4}")).unwrap_or_default(),
            opt(m.press),
            note.into(),
        ]);
    }
    s.push_str(&t.render(2));
    s.push_str(&format!("  Suggested model: {}\n", fs.suggested));

    if !a.elimination.is_empty() {
        s.push_str("\nBackward elimination (hierarchical)\n");
        for e in &a.elimination {
            s.push_str(&format!("  removed {:<6} p = {}\n", e.term.name(), p_value(e.p_value)));
        }
    }

    s.push_str(&format!("\nANOVA for {} model (partial sum of squares, Type III)\n", a.model));
    let mut t = TextTable::new(&["Source", "Sum of Squares", "df", "Mean Square", "F-value", "p-value", ""]);
    for r in &a.anova.rows {
        let note = match (r.source.as_str(), r.significant) {
            ("Model" | "Lack of Fit", Some(true)) => "significant",
            ("Model" | "Lack of Fit", Some(false)) => "not significant",
            _ => "",
        };
        t.row(ss_row(&r.source, r.sum_of_squares, r.df, r.mean_square, r.f_value, r.p_value, note));
    }
    s.push_str(&t.render(2));

    let st = &a.statistics;
    s.push_str("\nFit statistics\n");
    let mut t = TextTable::new(&["Statistic", "Value", "Statistic", "Value"]);
    t.row(vec!["Std. Dev.".into(), de(st.std_dev), "R²".into(), format!("{:.4}", st.r_squared)]);
    t.row(vec!["Mean".into(), de(st.mean), "Adjusted R²".into(), format!("{:.4}", st.adj_r_squared)]);
    t.row(vec![
        "C.V. %".into(),
        de(st.cv_percent),
        "Predicted R²".into(),
        st.pred_r_squared.map(|v| format!("{v:.4}")).unwrap_or_else(|| "N/A".into()),
    ]);
    t.row(vec![
        "PRESS".into(),
        st.press.map(de).unwrap_or_else(|| "N/A".into()),
        "Adeq Precision".into(),
        format!("{:.4}", st.adeq_precision),
    ]);
    s.push_str(&t.render(2));

    s.push_str("\nCoefficients in terms of coded factors\n");
    let mut t = TextTable::new(&["Factor", "Estimate", "df", "Std. Error", "95% CI Low", "95% CI High", "VIF"]);
    for c in &a.coefficients {
        t.row(vec![
            c.term.name(),
            de(c.estimate),
            c.df.to_string(),
            de(c.std_error),
            de(c.ci_low),
            de(c.ci_high),
            c.vif.map(|v| format!("{v:.2}")).unwrap_or_default(),
        ]);
    }
    s.push_str(&t.render(2));
    s.push_str("\nFinal equation in terms of coded factors:\n");
    s.push_str(&indent(&a.equation.coded_text()));
    s.push_str("\n\nFinal equation in terms of actual factors:\n");
    s.push_str(&indent(&a.equation.natural_text()));
    s.push('\n');

    s.push_str("\nDiagnostics\n");
    let mut t = TextTable::new(&[
        "Run",
        "Actual",
        "Predicted",
        "Residual",
        "Leverage",
        "Int. Stud.",
        "Ext. Stud.",
        "Cook's D",
        "DFFITS",
    ]);
    for d in &a.diagnostics {
        t.row(vec![
            d.run.to_string(),
            de(d.actual),
            de(d.predicted),
            de(d.residual),
            format!("{:.3}", d.leverage),
            opt(d.studentized),
            opt(d.externally_studentized),
            opt(d.cooks_distance),
            opt(d.dffits),
        ]);
    }
    s.push_str(&t.render(2));

    if !a.warnings.is_empty() {
        s.push_str("\nWarnings\n");
        for w in &a.warnings {
            s.push_str(&format!("  ! {w}\n"));
        }
    }
    s
}

/// Design-Expert's marks in the fit summary.
fn mark(aliased: bool, suggested: bool) -> &'static str {
    if aliased {
        "Aliased"
    } else if suggested {
        "Suggested"
    } else {
        ""
    }
}

/// One sum-of-squares row: source, SS, df, MS, F, p and a note, in Design-Expert's format.
fn ss_row(
    source: &str,
    ss: f64,
    df: usize,
    ms: Option<f64>,
    f: Option<f64>,
    p: Option<f64>,
    note: &str,
) -> Vec<String> {
    vec![source.to_string(), de(ss), df.to_string(), opt(ms), opt(f), opt_p(p), note.to_string()]
}

/// A sequential or lack-of-fit table of the fit summary.
fn summary_table(rows: &[rsm::summary::SummaryRow]) -> String {
    let mut t = TextTable::new(&["Source", "Sum of Squares", "df", "Mean Square", "F-value", "p-value", ""]);
    for r in rows {
        t.row(ss_row(
            &r.source,
            r.sum_of_squares,
            r.df,
            r.mean_square,
            r.f_value,
            r.p_value,
            mark(r.aliased, r.suggested),
        ));
    }
    t.render(2)
}

fn indent(text: &str) -> String {
    text.lines().map(|l| format!("  {l}")).collect::<Vec<_>>().join("\n")
}
