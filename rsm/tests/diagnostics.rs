//! Influence diagnostics checked against their definitions by refitting without each run.

use rsm::data::RunTable;
use rsm::diagnostics::diagnostics;
use rsm::{AnalysisOptions, FitData, ModelKind, analyze, fit};

fn slide_table() -> RunTable {
    let path = format!("{}/../tests/data/table4_slide_bbd.csv", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).expect("table 4");
    let mut lines = text.lines();
    let header = lines.next().expect("header").split(',').map(str::to_string).collect();
    RunTable::from_text(header, lines.map(|l| l.split(',').map(str::to_string).collect()).collect()).expect("table")
}

fn without(t: &RunTable, leave: usize) -> RunTable {
    let rows = t
        .rows
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != leave)
        .map(|(_, r)| r.iter().map(f64::to_string).collect())
        .collect();
    RunTable::from_text(t.columns.clone(), rows).expect("subtable")
}

/// Externally studentized residual tᵢ = eᵢ/(s₍ᵢ₎√(1 − hᵢᵢ)) with s₍ᵢ₎ from the fit without run i, and
/// Cook's distance Σⱼ(ŷⱼ − ŷⱼ₍ᵢ₎)²/(p·s²): the closed forms must equal the refits.
#[test]
fn closed_form_diagnostics_equal_leave_one_out_refits() {
    let t = slide_table();
    let data = FitData::from_table(&t, "sliding_angle_deg", None, None).expect("data");
    let full = fit(&data, &ModelKind::Quadratic).expect("fit");
    let diag = diagnostics(&full);
    let p = full.p() as f64;
    let s2 = full.mse();
    for i in [0usize, 4, 9, 16] {
        let sub =
            FitData::from_table(&without(&t, i), "sliding_angle_deg", None, Some(data.factors.clone())).expect("sub");
        let f = fit(&sub, &ModelKind::Quadratic).expect("refit");
        let e = full.residuals()[i];
        let t_i = e / (f.mse().sqrt() * (1.0 - full.leverage[i]).sqrt());
        let d = &diag[i];
        assert!((d.externally_studentized.expect("t") - t_i).abs() < 1e-8, "run {i}");
        let cook: f64 =
            (0..data.n()).map(|j| (full.fitted[j] - f.predict(&data.coded[j])).powi(2)).sum::<f64>() / (p * s2);
        assert!(
            (d.cooks_distance.expect("D") - cook).abs() < 1e-8,
            "run {i}: {} vs {cook}",
            d.cooks_distance.unwrap_or(0.0)
        );
    }
    // Leverages sum to the number of coefficients (trace of the hat matrix).
    assert!((full.leverage.iter().sum::<f64>() - p).abs() < 1e-9);
}

/// A Box–Behnken design cannot estimate the full cubic: A³ equals A at levels −1, 0, 1, and the
/// analysis names the aliased terms instead of failing.
#[test]
fn cubic_model_on_a_box_behnken_design_reports_aliased_terms() {
    let data = FitData::from_table(&slide_table(), "sliding_angle_deg", None, None).expect("data");
    let options = AnalysisOptions { model: ModelKind::Cubic, ..AnalysisOptions::default() };
    let (f, a) = analyze(&data, &options).expect("cubic analysis");
    let a3 = a.aliased.iter().find(|x| x.term.name() == "A³").expect("A³ aliased");
    assert_eq!(a3.aliased_with.len(), 1);
    assert_eq!(a3.aliased_with[0].0.name(), "A");
    assert!((a3.aliased_with[0].1 - 1.0).abs() < 1e-9);
    assert!(a.warnings.iter().any(|w| w.contains("aliased for the Cubic model")), "{:?}", a.warnings);
    // Residual left after the estimable cubic terms is pure error only (4 df from the centre runs).
    assert_eq!(f.df_resid, 4);
}
