//! The calibration's report: the tables printed as the run goes, and a self-contained HTML file
//! (plots inline as SVG, no script, nothing fetched), Markdown and JSON.

use super::plots;
use super::spec::Calibration;
use anyhow::{Context, Result};
use rsm::optimize::Optimum;
use serde::Serialize;
use serde_json::Value;
use std::fmt::Write as _;
use std::path::Path;
use wire::{CampaignView, FactorSpec, RunView};

pub use server::analysis::VerificationRow;

/// One stage's results.
#[derive(Debug, Clone, Serialize)]
pub struct StageReport {
    /// From 1.
    pub index: usize,
    /// Its name.
    pub name: String,
    /// The trial.
    pub trial: String,
    /// The measured target.
    pub target: f64,
    /// The campaign as stored.
    pub campaign: CampaignView,
    /// Its runs.
    pub runs: Vec<RunView>,
    /// The fit (absent when the runs could not support one).
    pub analysis: Option<rsm::Analysis>,
    /// Why there is no fit.
    pub analysis_error: Option<String>,
    /// The optimum.
    pub optimum: Optimum,
    /// The solution chosen.
    pub chosen_rank: usize,
    /// The verification at it.
    pub verification: VerificationRow,
    /// The verification runs.
    pub verification_runs: Vec<RunView>,
    /// A verification run's picture (pile or plate), SVG.
    #[serde(skip)]
    pub picture: Option<String>,
}

/// The field check's results.
#[derive(Debug, Clone, Serialize)]
pub struct FieldReport {
    /// Its campaign.
    pub campaign: CampaignView,
    /// Its runs.
    pub runs: Vec<RunView>,
    /// The trial reports (`result.json`).
    pub reports: Vec<Value>,
    /// The layer picture, SVG.
    #[serde(skip)]
    pub picture: Option<String>,
}

/// Everything.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// demcal's version.
    pub demcal_version: String,
    /// The calibration as run.
    pub calibration: Calibration,
    /// The stages.
    pub stages: Vec<StageReport>,
    /// The field check.
    pub field: Option<FieldReport>,
    /// Wall time of this invocation, s.
    pub wall_time_s: f64,
}

fn response_label(trial: &str) -> &'static str {
    trials::TrialKind::parse(trial).map(|k| k.response_label()).unwrap_or("response")
}

/// The ranked solutions and the solution set.
pub fn render_optimum(o: &Optimum, factors: &[FactorSpec], target: f64, chosen: usize) -> String {
    let mut s = format!("\nOptimum: settings whose predicted response is {target}\n");
    let mut header = format!("  {:>4}", "#");
    for f in factors {
        let _ = write!(header, " {:>28}", f.name);
    }
    let _ = writeln!(s, "{header} {:>10} {:>17} {:>6}", "predicted", "95% PI", "D");
    for sol in &o.solutions {
        let mark = if sol.rank == chosen { "*" } else { " " };
        let mut line = format!(" {mark}{:>4}", sol.rank);
        for v in &sol.natural {
            let _ = write!(line, " {v:>28.4}");
        }
        let r = &sol.responses[0];
        let _ = writeln!(
            s,
            "{line} {:>10.3} {:>17} {:>6.3}",
            r.predicted,
            format!("{:.2}–{:.2}", r.intervals.pi_low, r.intervals.pi_high),
            sol.desirability
        );
    }
    if !o.solution_set.is_empty() {
        s.push_str("  Solution set (ranges that still hit the target):\n");
        for r in &o.solution_set {
            let _ = writeln!(
                s,
                "    {:<28} {:.4} – {:.4}  ({:.0} % of its range{})",
                r.factor,
                r.min,
                r.max,
                100.0 * r.fraction_of_range,
                if r.determined { "" } else { ": not determined by this target" }
            );
        }
    }
    for w in &o.warnings {
        let _ = writeln!(s, "  warning: {w}");
    }
    s
}

fn mean_sd(r: &VerificationRow) -> String {
    match (r.simulated.mean, r.simulated.sd) {
        (Some(m), Some(sd)) => format!("{m:.2} ± {sd:.2}"),
        (Some(m), None) => format!("{m:.2}"),
        _ => "—".into(),
    }
}

/// One line of the paper's Table 7.
pub fn render_verification(stage: &str, r: &VerificationRow) -> String {
    let mut s = String::from("\nVerification (the paper's Table 7)\n");
    let _ = writeln!(
        s,
        "  {:<28} {:>16} {:>9} {:>9} {:>10} {:>17} {:>10}",
        "test", "simulated", "n", "measured", "rel. error", "95% PI", "inside PI"
    );
    let _ = writeln!(
        s,
        "  {:<28} {:>16} {:>9} {:>9} {:>10} {:>17} {:>10}",
        stage,
        mean_sd(r),
        r.simulated.n,
        r.measured.map(|m| format!("{m:.2}")).unwrap_or_else(|| "—".into()),
        r.relative_error_pct.map(|e| format!("{e:.1} %")).unwrap_or_else(|| "—".into()),
        format!("{:.2}–{:.2}", r.pi_low, r.pi_high),
        match r.inside_pi {
            Some(true) => "yes",
            Some(false) => "no",
            None => "—",
        }
    );
    s
}

/// Per-layer displacements of the field check (the paper's Fig. 8).
pub fn render_field(f: &FieldReport) -> String {
    let mut s = String::from("\nField soil throwing at the calibrated set (the paper's Fig. 8)\n");
    let _ = writeln!(
        s,
        "  {:<8} {:>6} {:>7} {:>22} {:>22} {:>8}",
        "layer", "depth", "clumps", "machine direction (mm)", "lateral (mm)", "thrown"
    );
    for rep in &f.reports {
        let Some(layers) = rep.pointer("/measurement/layers").and_then(Value::as_array) else {
            let _ = writeln!(s, "  no measurement: {}", rep["error"].as_str().unwrap_or("?"));
            continue;
        };
        for (l, name) in layers.iter().zip(["shallow", "middle", "deep"]) {
            let mm = |k: &str| l[k].as_f64().map(|v| v * 1e3).unwrap_or(f64::NAN);
            let _ = writeln!(
                s,
                "  {:<8} {:>4.0}mm {:>7} {:>22} {:>22} {:>7.0}%",
                name,
                mm("mean_initial_depth_m"),
                l["count"],
                format!("{:.0} ± {:.0}", mm("mean_abs_forward_m"), mm("sd_forward_m")),
                format!("{:.0} ± {:.0}", mm("mean_abs_lateral_m"), mm("sd_lateral_m")),
                100.0 * l["share_thrown"].as_f64().unwrap_or(f64::NAN)
            );
        }
    }
    s
}

fn escape(s: &str) -> String {
    svgplot::escape(s)
}

/// The stage's fit, refitted here from its runs (for the contour plots).
fn refit(st: &StageReport) -> Option<rsm::Fit> {
    let a = st.analysis.as_ref()?;
    let mut natural = Vec::new();
    let mut y = Vec::new();
    for r in &st.runs {
        if let Some(v) = r.response {
            natural.push(a.factors.iter().map(|f| r.factors[&f.name]).collect::<Vec<f64>>());
            y.push(v);
        }
    }
    let data = rsm::FitData::new("response", a.factors.clone(), &natural, y).ok()?;
    rsm::fit(&data, &rsm::ModelKind::Quadratic).ok()
}

/// The pairs of factors with the strongest effects: the two largest linear terms, then the
/// largest interaction.
fn strongest_pairs(a: &rsm::Analysis) -> Vec<(usize, usize)> {
    let k = a.factors.len();
    let name = |i: usize| rsm::factor::letter(i).to_string();
    let coef = |t: &str| a.coefficients.iter().find(|c| c.term.name() == t).map(|c| c.estimate.abs()).unwrap_or(0.0);
    let mut linear: Vec<usize> = (0..k).collect();
    linear.sort_by(|&x, &y| coef(&name(y)).total_cmp(&coef(&name(x))));
    let mut pairs = vec![(linear[0].min(linear[1]), linear[0].max(linear[1]))];
    let mut best = None;
    for i in 0..k {
        for j in i + 1..k {
            let c = coef(&format!("{}{}", name(i), name(j)));
            if best.is_none_or(|(_, _, b)| c > b) {
                best = Some((i, j, c));
            }
        }
    }
    if let Some((i, j, _)) = best
        && !pairs.contains(&(i, j))
    {
        pairs.push((i, j));
    }
    pairs
}

impl Report {
    /// Collects the results.
    pub fn new(cal: &Calibration, stages: Vec<StageReport>, field: Option<FieldReport>, wall_time_s: f64) -> Report {
        Report {
            demcal_version: env!("CARGO_PKG_VERSION").into(),
            calibration: cal.clone(),
            stages,
            field,
            wall_time_s,
        }
    }

    /// Writes report.html, report.md, report.json and the plots into `dir`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir).with_context(|| format!("create {}", dir.display()))?;
        let mut md = String::new();
        let mut html = String::new();
        let title = format!("demcal calibration: {}", self.calibration.name);
        let _ = writeln!(md, "# {title}\n");
        let _ = writeln!(
            md,
            "demcal {} · preset `{}` · seed {} · {:.0} s\n",
            self.demcal_version, self.calibration.preset, self.calibration.seed, self.wall_time_s
        );
        let _ = write!(
            html,
            "<!doctype html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title><style>\
             body{{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}}\
             table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #ccc;padding:3px 8px;text-align:right}}\
             th{{background:#f3f3f3}}pre{{background:#f7f7f7;padding:1em;overflow-x:auto;font-size:12px}}\
             .plots{{display:flex;flex-wrap:wrap;gap:12px}}</style></head><body><h1>{}</h1>\
             <p>demcal {} · preset <code>{}</code> · seed {} · {:.0} s</p>",
            escape(&title),
            escape(&title),
            self.demcal_version,
            escape(&self.calibration.preset),
            self.calibration.seed,
            self.wall_time_s
        );
        let mut summary = String::from(
            "| test | simulated | n | measured | relative error | 95% PI | inside PI |\n|---|---|---|---|---|---|---|\n",
        );
        let mut summary_html = String::from(
            "<h2>Verification (Table 7)</h2><table><tr><th>test</th><th>simulated</th><th>n</th><th>measured</th>\
             <th>relative error</th><th>95% PI</th><th>inside PI</th></tr>",
        );
        for st in &self.stages {
            let r = &st.verification;
            let cells = [
                st.name.clone(),
                mean_sd(r),
                r.simulated.n.to_string(),
                r.measured.map(|m| format!("{m:.2}")).unwrap_or_default(),
                r.relative_error_pct.map(|e| format!("{e:.1} %")).unwrap_or_default(),
                format!("{:.2}–{:.2}", r.pi_low, r.pi_high),
                r.inside_pi.map(|b| if b { "yes" } else { "no" }.to_string()).unwrap_or_default(),
            ];
            let _ = writeln!(summary, "| {} |", cells.join(" | "));
            let _ = write!(
                summary_html,
                "<tr>{}</tr>",
                cells.iter().map(|c| format!("<td>{}</td>", escape(c))).collect::<String>()
            );
        }
        summary_html.push_str("</table>");
        let _ = writeln!(md, "## Verification (Table 7)\n\n{summary}");
        html.push_str(&summary_html);
        for st in &self.stages {
            let label = response_label(&st.trial);
            let _ = writeln!(md, "## Stage {}: {} ({} trial, target {})\n", st.index, st.name, st.trial, st.target);
            let _ = write!(
                html,
                "<h2>Stage {}: {} ({} trial, target {})</h2>",
                st.index,
                escape(&st.name),
                escape(&st.trial),
                st.target
            );
            let _ = writeln!(md, "Campaign `{}`, {} runs.\n", st.campaign.id, st.runs.len());
            // The runs.
            let mut t = String::from("| run | std | type | ");
            let names: Vec<String> = st.campaign.spec.factors.iter().map(|f| f.name.clone()).collect();
            t.push_str(&names.join(" | "));
            t.push_str(" | seed | response | wall s | worker |\n|");
            t.push_str(&"---|".repeat(names.len() + 7));
            t.push('\n');
            let mut th = String::from("<table><tr><th>run</th><th>std</th><th>type</th>");
            for n in &names {
                let _ = write!(th, "<th>{}</th>", escape(n));
            }
            th.push_str("<th>seed</th><th>response</th><th>wall s</th><th>worker</th></tr>");
            for r in &st.runs {
                let mut cells = vec![r.run_order.to_string(), r.std_order.to_string(), r.point_type.clone()];
                cells.extend(names.iter().map(|n| format!("{}", r.factors.get(n).copied().unwrap_or(f64::NAN))));
                cells.push(r.seed.to_string());
                cells.push(
                    r.response
                        .map(|v| format!("{v:.3}"))
                        .unwrap_or_else(|| format!("— {}", r.error.clone().unwrap_or_default())),
                );
                cells.push(r.wall_time_s.map(|w| format!("{w:.1}")).unwrap_or_default());
                cells.push(r.worker.clone().unwrap_or_default());
                let _ = writeln!(t, "| {} |", cells.join(" | "));
                let _ = write!(
                    th,
                    "<tr>{}</tr>",
                    cells.iter().map(|c| format!("<td>{}</td>", escape(c))).collect::<String>()
                );
            }
            th.push_str("</table>");
            md.push_str(&t);
            md.push('\n');
            let _ = write!(html, "<h3>Runs</h3>{th}");
            // The fit as Design-Expert prints it.
            match &st.analysis {
                Some(a) => {
                    let text = crate::cmd::fit::render(a, Some("Box–Behnken"));
                    let _ = writeln!(md, "### Fit\n\n```text\n{text}```\n");
                    let _ = write!(html, "<h3>Fit (ANOVA, fit statistics, equation)</h3><pre>{}</pre>", escape(&text));
                }
                None => {
                    let e = st.analysis_error.clone().unwrap_or_default();
                    let _ = writeln!(md, "### Fit\n\nNo fit: {e}\n");
                    let _ = write!(html, "<h3>Fit</h3><p>No fit: {}</p>", escape(&e));
                }
            }
            let factors = st.campaign.spec.factors.clone();
            let opt = render_optimum(&st.optimum, &factors, st.target, st.chosen_rank);
            let _ = writeln!(md, "### Optimum\n\n```text\n{opt}```\n");
            let _ = write!(html, "<h3>Optimum</h3><pre>{}</pre>", escape(&opt));
            // Plots.
            let mut svgs: Vec<(String, String)> = Vec::new();
            if let (Some(a), Some(fit)) = (&st.analysis, refit(st)) {
                let held = st.optimum.solutions.iter().find(|s| s.rank == st.chosen_rank).map(|s| s.coded.clone());
                let held = held.unwrap_or_else(|| vec![0.0; a.factors.len()]);
                for (i, j) in strongest_pairs(a) {
                    svgs.push((
                        format!("stage{}-contour-{}-{}.svg", st.index, i + 1, j + 1),
                        plots::contour(&fit, i, j, &held, st.target, label),
                    ));
                }
                svgs.push((
                    format!("stage{}-predicted-vs-actual.svg", st.index),
                    plots::predicted_vs_actual(&a.diagnostics, label),
                ));
                svgs.push((format!("stage{}-residuals.svg", st.index), plots::residuals(&a.diagnostics, label)));
            }
            svgs.push((format!("stage{}-verification.svg", st.index), plots::verification(&st.verification, label)));
            if let Some(p) = &st.picture {
                svgs.push((format!("stage{}-verification-picture.svg", st.index), p.clone()));
            }
            let _ = writeln!(md, "### Plots\n");
            html.push_str("<h3>Plots</h3><div class=\"plots\">");
            for (name, svg) in &svgs {
                std::fs::write(dir.join(name), svg).with_context(|| format!("write {name}"))?;
                let _ = writeln!(md, "![{name}]({name})");
                html.push_str(svg_body(svg));
            }
            html.push_str("</div>");
            md.push('\n');
            let v = render_verification(&st.name, &st.verification);
            let _ = writeln!(md, "### Verification\n\n```text\n{v}```\n");
        }
        if let Some(f) = &self.field {
            let text = render_field(f);
            let _ = writeln!(md, "## Field check\n\nCampaign `{}`.\n\n```text\n{text}```\n", f.campaign.id);
            let _ = write!(html, "<h2>Field check</h2><pre>{}</pre>", escape(&text));
            if let Some(p) = &f.picture {
                std::fs::write(dir.join("field-layers.svg"), p)?;
                let _ = writeln!(md, "![field layers](field-layers.svg)\n");
                let _ = write!(html, "<div class=\"plots\">{}</div>", svg_body(p));
            }
        }
        let prov = format!(
            "demcal {}; calibration {:?}, preset {}, seed {}; campaigns: {}",
            self.demcal_version,
            self.calibration.name,
            self.calibration.preset,
            self.calibration.seed,
            self.stages.iter().map(|s| s.campaign.id.to_string()).collect::<Vec<_>>().join(", ")
        );
        let _ = writeln!(
            md,
            "## Provenance\n\n{prov}. Every run's seed, wall time and worker are in the run tables; the specs are in report.json."
        );
        let _ = write!(
            html,
            "<h2>Provenance</h2><p>{}</p><p>Every run's seed, wall time and worker are in the run tables; the campaign specs are in report.json.</p></body></html>",
            escape(&prov)
        );
        std::fs::write(dir.join("report.md"), md)?;
        std::fs::write(dir.join("report.html"), html)?;
        std::fs::write(dir.join("report.json"), serde_json::to_string_pretty(self)?)?;
        Ok(())
    }
}

/// An SVG document without its XML declaration, for inlining in HTML.
fn svg_body(svg: &str) -> &str {
    match svg.find("<svg") {
        Some(i) => &svg[i..],
        None => svg,
    }
}
