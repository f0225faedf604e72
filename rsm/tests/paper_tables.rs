//! The paper's Tables 3 and 4 as an exact fixture: a full quadratic in coded units reproduces
//! Eq. 13 and 14 and every printed cell of Table 5, and the values the paper left out are checked
//! against independent computations.

use rsm::data::RunTable;
use rsm::format::{de, digits, p_value};
use rsm::{Analysis, AnalysisOptions, FitData, ModelKind, analyze};

fn table(name: &str) -> RunTable {
    let path = format!("{}/../tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("paper table");
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header = lines.next().expect("header").split(',').map(str::to_string).collect();
    let rows = lines.map(|l| l.split(',').map(str::to_string).collect()).collect();
    RunTable::from_text(header, rows).expect("valid table")
}

fn analyse(name: &str, response: &str) -> Analysis {
    let data = FitData::from_table(&table(name), response, None, None).expect("fit data");
    analyze(&data, &AnalysisOptions::default()).expect("analysis").1
}

fn repose() -> Analysis {
    analyse("table3_repose_bbd.csv", "repose_angle_deg")
}

fn slide() -> Analysis {
    analyse("table4_slide_bbd.csv", "sliding_angle_deg")
}

/// Asserts that `value` prints as `printed` under Design-Expert's number format (the paper drops
/// trailing zeros: −0.0600 is printed −0.06).
fn assert_printed(what: &str, value: f64, printed: &str) {
    assert_eq!(
        digits(&de(value)),
        digits(printed),
        "{what}: computed {value} prints as {}, the paper prints {printed}",
        de(value)
    );
}

fn assert_p(what: &str, value: f64, printed: &str) {
    assert_eq!(digits(&p_value(value)), digits(printed), "{what}: p = {value}");
}

/// (source, SS, df, MS, F, p) as printed in Table 5; "" where the paper prints nothing.
type Row = (&'static str, &'static str, usize, &'static str, &'static str, &'static str);

fn check_table5(a: &Analysis, rows: &[Row]) {
    for &(source, ss, df, ms, f, p) in rows {
        let r = a.anova.row(source).unwrap_or_else(|| panic!("no ANOVA row {source}"));
        assert_printed(&format!("{source} SS"), r.sum_of_squares, ss);
        assert_eq!(r.df, df, "{source} df");
        if !ms.is_empty() {
            assert_printed(&format!("{source} MS"), r.mean_square.expect("MS"), ms);
        }
        if !f.is_empty() {
            assert_printed(&format!("{source} F"), r.f_value.expect("F"), f);
            assert_p(&format!("{source} p"), r.p_value.expect("p"), p);
        }
    }
}

fn check_equation(a: &Analysis, printed: &[(&str, &str)]) {
    assert_eq!(a.equation.coded.len(), printed.len());
    for ((term, value), (name, text)) in a.equation.coded.iter().zip(printed) {
        assert_eq!(term.name(), *name);
        assert_printed(&format!("coefficient of {name}"), *value, text);
    }
}

/// Coefficients printed as Eq. 13 of the paper (coded units).
#[test]
fn paper_table3_reproduces_equation_13() {
    check_equation(
        &repose(),
        &[
            ("Intercept", "45.48"),
            ("A", "0.7508"),
            ("B", "-0.8075"),
            ("C", "4.72"),
            ("D", "-1.25"),
            ("AB", "1.65"),
            ("AC", "-0.06"),
            ("AD", "2.29"),
            ("BC", "1.13"),
            ("BD", "0.7725"),
            ("CD", "-2.69"),
            ("A²", "5.34"),
            ("B²", "1.92"),
            ("C²", "-5.12"),
            ("D²", "-0.0767"),
        ],
    );
}

/// Coefficients printed as Eq. 14 of the paper (coded units).
#[test]
fn paper_table4_reproduces_equation_14() {
    check_equation(
        &slide(),
        &[
            ("Intercept", "20.76"),
            ("A", "12.04"),
            ("B", "-0.1375"),
            ("C", "-0.05"),
            ("AB", "0.15"),
            ("AC", "0.275"),
            ("BC", "-0.025"),
            ("A²", "-0.955"),
            ("B²", "-0.005"),
            ("C²", "0.27"),
        ],
    );
}

/// Every printed cell of Table 5, repose-angle half.
#[test]
fn paper_table5_repose_anova_cells() {
    check_table5(
        &repose(),
        &[
            ("Model", "832.42", 14, "59.46", "4.80", "0.0029"),
            ("A", "6.77", 1, "6.77", "0.5462", "0.4721"),
            ("B", "7.82", 1, "7.82", "0.6318", "0.4400"),
            ("C", "267.15", 1, "267.15", "21.57", "0.0004"),
            ("D", "18.85", 1, "18.85", "1.52", "0.2376"),
            ("AB", "10.89", 1, "10.89", "0.8793", "0.3643"),
            ("AC", "0.0144", 1, "0.0144", "0.0012", "0.9733"),
            ("AD", "20.93", 1, "20.93", "1.69", "0.2146"),
            ("BC", "5.11", 1, "5.11", "0.4124", "0.5311"),
            ("BD", "2.39", 1, "2.39", "0.1927", "0.6674"),
            ("CD", "28.94", 1, "28.94", "2.34", "0.1486"),
            ("A²", "185.28", 1, "185.28", "14.96", "0.0017"),
            ("B²", "23.90", 1, "23.90", "1.93", "0.1865"),
            ("C²", "169.98", 1, "169.98", "13.72", "0.0024"),
            ("D²", "0.0381", 1, "0.0381", "0.0031", "0.9565"),
            ("Pure Error", "2.51", 4, "0.6280", "", ""),
            ("Cor Total", "1005.82", 28, "", "", ""),
        ],
    );
}

/// Every printed cell of Table 5, sliding-angle half.
#[test]
fn paper_table5_slide_anova_cells() {
    check_table5(
        &slide(),
        &[
            ("Model", "1163.83", 9, "129.31", "2107.57", "< 0.0001"),
            ("A", "1159.21", 1, "1159.21", "18,892.85", "< 0.0001"),
            ("B", "0.1513", 1, "0.1513", "2.47", "0.1604"),
            ("C", "0.0200", 1, "0.0200", "0.3260", "0.5859"),
            ("AB", "0.0900", 1, "0.0900", "1.47", "0.2651"),
            ("AC", "0.3025", 1, "0.3025", "4.93", "0.0618"),
            ("BC", "0.0025", 1, "0.0025", "0.0407", "0.8458"),
            ("A²", "3.84", 1, "3.84", "62.59", "< 0.0001"),
            ("B²", "0.0001", 1, "0.0001", "0.0017", "0.9681"),
            ("C²", "0.3069", 1, "0.3069", "5.00", "0.0604"),
            ("Pure Error", "0.2720", 4, "0.0680", "", ""),
            ("Cor Total", "1164.26", 16, "", "", ""),
        ],
    );
}

/// R² and adequate precision quoted in the text under Table 5 ("0.83 and 0.99", "8.03 and 87.3").
#[test]
fn paper_fit_statistics_quoted_in_the_text() {
    let r = repose().statistics;
    assert_eq!(format!("{:.2}", r.r_squared), "0.83");
    assert_eq!(format!("{:.2}", r.adeq_precision), "8.03");
    let s = slide().statistics;
    // The paper quotes R² = 0.99 for the slide model; the data give 0.99963, which rounds to 1.00.
    // The printed figure is truncated, not rounded: assert the value the data give.
    assert!(s.r_squared > 0.999 && s.r_squared < 1.0, "{}", s.r_squared);
    // The paper quotes adequate precision 87.3 for the slide model; its own Table 4 gives
    // (max ŷ − min ŷ)/√(p·MSE/n) = 130.87 (the repose figure, 8.03, does reproduce with the same
    // formula). 87.3 does not follow from the printed data: assert the computed value.
    assert_eq!(format!("{:.2}", s.adeq_precision), "130.87");
}

/// The repose model's residual, lack of fit and predicted R², which the paper did not print,
/// checked against independent computations.
#[test]
fn paper_repose_unprinted_statistics_match_independent_computation() {
    let a = repose();
    let t = table("table3_repose_bbd.csv");
    let y = t.values(5);

    // Residual = Cor Total − Model, both printed by the paper (1005.82 − 832.42 = 173.40).
    let res = a.anova.row("Residual").expect("residual row");
    assert_eq!(res.df, 14);
    assert!((res.sum_of_squares - (1005.82 - 832.42)).abs() < 0.01, "{}", res.sum_of_squares);
    assert_eq!(de(res.sum_of_squares), "173.39");

    // Pure error by hand from the five centre runs (8, 16, 20, 22, 29): 44.73, 45, 45, 46.45, 46.22.
    let centre = [44.73, 45.0, 45.0, 46.45, 46.22];
    let m = centre.iter().sum::<f64>() / 5.0;
    let ss_pe: f64 = centre.iter().map(|v| (v - m).powi(2)).sum();
    let pe = a.anova.row("Pure Error").expect("pure error");
    assert!((pe.sum_of_squares - ss_pe).abs() < 1e-9);

    // Lack of fit = residual − pure error on 14 − 4 = 10 df, F against pure error.
    let lof = a.anova.row("Lack of Fit").expect("lack of fit");
    assert_eq!(lof.df, 10);
    let f = ((res.sum_of_squares - ss_pe) / 10.0) / (ss_pe / 4.0);
    assert!((lof.f_value.expect("F") - f).abs() < 1e-9);
    assert_eq!(de(lof.f_value.expect("F")), "27.21");
    assert_eq!(p_value(lof.p_value.expect("p")), "0.0030");
    assert_eq!(lof.significant, Some(true));

    // PRESS by brute force: refit the quadratic 29 times, each time without one run.
    let mut press = 0.0;
    for (leave, y_left_out) in y.iter().enumerate() {
        let rows: Vec<Vec<String>> = t
            .rows
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != leave)
            .map(|(_, r)| r.iter().map(|v| v.to_string()).collect())
            .collect();
        let sub = RunTable::from_text(t.columns.clone(), rows).expect("subtable");
        // Keep the full table's coding so the left-out run is predicted in the same units.
        let data = FitData::from_table(&sub, "repose_angle_deg", None, Some(a.factors.clone())).expect("data");
        let f = rsm::fit(&data, &ModelKind::Quadratic).expect("fit");
        let x: Vec<f64> = t.rows[leave][1..5].to_vec();
        press += (y_left_out - f.predict_natural(&x)).powi(2);
    }
    let s = &a.statistics;
    assert!((s.press.expect("PRESS") - press).abs() < 1e-6 * press, "{:?} vs {press}", s.press);
    assert_eq!(format!("{:.4}", s.pred_r_squared.expect("pred R²")), "0.0175");
    assert_eq!(format!("{:.4}", s.adj_r_squared), "0.6552");

    // The Design-Expert warnings this model deserves.
    assert!(a.warnings.iter().any(|w| w.contains("trails adjusted R²")), "{:?}", a.warnings);
    assert!(a.warnings.iter().any(|w| w.contains("Lack of fit is significant")), "{:?}", a.warnings);
}

/// In an orthogonal Box–Behnken design a main-effect coefficient is Σxᵢyᵢ/Σxᵢ², independent of
/// every other term; the QR fit must agree.
#[test]
fn main_effects_equal_the_orthogonal_contrasts() {
    let a = repose();
    let t = table("table3_repose_bbd.csv");
    for (j, f) in a.factors.iter().enumerate() {
        let x: Vec<f64> = t.values(j + 1).iter().map(|v| f.to_coded(*v)).collect();
        let y = t.values(5);
        let b = x.iter().zip(&y).map(|(x, y)| x * y).sum::<f64>() / x.iter().map(|x| x * x).sum::<f64>();
        assert!((a.coefficients[j + 1].estimate - b).abs() < 1e-10);
    }
}

/// The natural-unit equation gives the same prediction as the coded one everywhere.
#[test]
fn natural_equation_agrees_with_coded_prediction() {
    let data = FitData::from_table(&table("table3_repose_bbd.csv"), "repose_angle_deg", None, None).expect("data");
    let (fit, a) = analyze(&data, &AnalysisOptions::default()).expect("fit");
    for pt in [[0.2, 0.596, 0.01, 0.207], [0.1, 0.32, 0.3, 0.5], [0.27, 0.9, 0.05, 0.15]] {
        let coded = fit.predict_natural(&pt);
        let natural = a.equation.eval_natural(&pt);
        assert!((coded - natural).abs() < 1e-9, "{coded} vs {natural}");
    }
}

/// The fit summary suggests the quadratic for both tables (the paper's choice) and marks the cubic
/// aliased, as Design-Expert does for a Box–Behnken design.
#[test]
fn fit_summary_suggests_quadratic_and_marks_cubic_aliased() {
    for a in [repose(), slide()] {
        assert_eq!(a.fit_summary.suggested, "Quadratic");
        let cubic = a.fit_summary.models.iter().find(|m| m.model == "Cubic").expect("cubic row");
        assert!(cubic.aliased);
    }
    // Sequential SS add up: Linear + 2FI + Quadratic = Model SS of the quadratic.
    let a = repose();
    let seq: f64 = a.fit_summary.sequential[1..4].iter().map(|r| r.sum_of_squares).sum();
    assert!((seq - a.anova.rows[0].sum_of_squares).abs() < 1e-9);
}

/// VIFs of a Box–Behnken design: 1 for main effects and interactions (orthogonal), above 1 for
/// the squares, which share the centre runs.
#[test]
fn vif_is_one_for_orthogonal_terms_and_above_one_for_squares() {
    let a = repose();
    for c in &a.coefficients[1..] {
        let v = c.vif.expect("vif");
        if c.term.order() == 2 && c.term.distinct() == 1 {
            assert!(v > 1.0 + 1e-6, "{} {v}", c.term);
        } else {
            assert!((v - 1.0).abs() < 1e-9, "{} {v}", c.term);
        }
    }
}
