//! The ANOVA table and fit statistics, as Design-Expert prints them.
//!
//! Term sums of squares are partial (Type III): each term's SS is the rise in residual SS when that
//! term alone is dropped from the model, b²/c_jj with c = (XᵀX)⁻¹. The Model row is the full
//! regression SS (corrected total − residual), so with correlated terms (squares in a Box–Behnken
//! design) the term rows need not add up to it. This is what reproduces Table 5 of the paper.

use crate::fit::Fit;
use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, FisherSnedecor};

/// Significance level for the "significant" flags, as in Design-Expert.
pub const ALPHA: f64 = 0.05;

/// One line of the ANOVA table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnovaRow {
    /// `Model`, a term (`A-surface_energy`, `AB`, `A²`), `Residual`, `Lack of Fit`, `Pure Error`, `Cor Total`.
    pub source: String,
    /// Sum of squares.
    pub sum_of_squares: f64,
    /// Degrees of freedom.
    pub df: usize,
    /// Mean square, SS/df (absent for Cor Total).
    pub mean_square: Option<f64>,
    /// F value (Model and terms against Residual; Lack of Fit against Pure Error).
    pub f_value: Option<f64>,
    /// Upper-tail probability of F.
    pub p_value: Option<f64>,
    /// p below [`ALPHA`].
    pub significant: Option<bool>,
}

/// The ANOVA table of a fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Anova {
    /// Rows in Design-Expert order.
    pub rows: Vec<AnovaRow>,
}

impl Anova {
    /// The row with the given source, if present.
    pub fn row(&self, source: &str) -> Option<&AnovaRow> {
        self.rows.iter().find(|r| r.source == source || r.source.split('-').next() == Some(source))
    }
}

/// Fit statistics printed under the ANOVA.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitStatistics {
    /// √MSE, in response units.
    pub std_dev: f64,
    /// Mean response.
    pub mean: f64,
    /// Coefficient of variation, 100·Std.Dev./Mean, in %.
    pub cv_percent: f64,
    /// R² = 1 − SSE/SST.
    pub r_squared: f64,
    /// Adjusted R² = 1 − (SSE/df_E)/(SST/(n − 1)).
    pub adj_r_squared: f64,
    /// Predicted R² = 1 − PRESS/SST; absent when a run has leverage 1 (PRESS undefined).
    pub pred_r_squared: Option<f64>,
    /// Prediction error sum of squares, Σ(eᵢ/(1 − hᵢᵢ))².
    pub press: Option<f64>,
    /// Adequate precision: range of predictions at the design points over the average standard
    /// error of prediction, (max ŷ − min ŷ)/√(p·MSE/n). Above 4 is an adequate signal.
    pub adeq_precision: f64,
}

pub(crate) fn f_test(ms: f64, ms_err: f64, df1: usize, df2: usize) -> (Option<f64>, Option<f64>) {
    if df1 == 0 || df2 == 0 || ms_err.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return (None, None);
    }
    let f = ms / ms_err;
    let p = FisherSnedecor::new(df1 as f64, df2 as f64).map(|d| d.sf(f)).ok();
    (Some(f), p)
}

fn row(source: String, ss: f64, df: usize, err: Option<(f64, usize)>) -> AnovaRow {
    let ms = (df > 0).then(|| ss / df as f64);
    let (f, p) = match (ms, err) {
        (Some(ms), Some((ms_err, df_err))) => f_test(ms, ms_err, df, df_err),
        _ => (None, None),
    };
    AnovaRow {
        source,
        sum_of_squares: ss,
        df,
        mean_square: ms,
        f_value: f,
        p_value: p,
        significant: p.map(|p| p < ALPHA),
    }
}

/// Label of a term in the ANOVA: main effects carry the factor name (`A-surface_energy`).
pub fn source_label(fit: &Fit, term: &crate::term::Term) -> String {
    if term.order() == 1 {
        let i = term.powers().iter().position(|&p| p == 1).unwrap_or(0);
        format!("{}-{}", term.name(), fit.data.factors[i].name)
    } else {
        term.name()
    }
}

/// The ANOVA table: Model, each term (Type III), Residual, Lack of Fit and Pure Error when the
/// design has replicates, Cor Total.
pub fn anova(fit: &Fit) -> Anova {
    let sst = fit.data.sst();
    let n = fit.data.n();
    let df_e = fit.df_resid;
    let mse = fit.mse();
    let err = Some((mse, df_e));
    let mut rows = vec![row("Model".into(), sst - fit.sse, fit.p() - 1, err)];
    for (j, t) in fit.terms.iter().enumerate().skip(1) {
        let ss = fit.beta[j].powi(2) / fit.xtx_inv[(j, j)];
        rows.push(row(source_label(fit, t), ss, 1, err));
    }
    rows.push(row("Residual".into(), fit.sse, df_e, None));
    let (ss_pe, df_pe) = fit.data.pure_error();
    if df_pe > 0 && df_e > df_pe {
        let ms_pe = ss_pe / df_pe as f64;
        rows.push(row("Lack of Fit".into(), (fit.sse - ss_pe).max(0.0), df_e - df_pe, Some((ms_pe, df_pe))));
        rows.push(row("Pure Error".into(), ss_pe, df_pe, None));
    }
    let mut total = row("Cor Total".into(), sst, n - 1, None);
    total.mean_square = None;
    rows.push(total);
    Anova { rows }
}

/// PRESS from the leverages; `None` when some run has leverage 1 (it is fitted exactly whatever
/// its value, so leaving it out is undefined).
pub fn press(fit: &Fit) -> Option<f64> {
    let e = fit.residuals();
    let mut s = 0.0;
    for (ei, hi) in e.iter().zip(&fit.leverage) {
        if *hi > 1.0 - 1e-10 {
            return None;
        }
        s += (ei / (1.0 - hi)).powi(2);
    }
    Some(s)
}

/// The fit statistics of a fit.
pub fn statistics(fit: &Fit) -> FitStatistics {
    let n = fit.data.n() as f64;
    let sst = fit.data.sst();
    let mse = fit.mse();
    let std_dev = mse.sqrt();
    let mean = fit.data.mean();
    let press = press(fit);
    let (lo, hi) = fit.fitted.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    FitStatistics {
        std_dev,
        mean,
        cv_percent: 100.0 * std_dev / mean.abs(),
        r_squared: 1.0 - fit.sse / sst,
        adj_r_squared: 1.0 - mse / (sst / (n - 1.0)),
        pred_r_squared: press.map(|p| 1.0 - p / sst),
        press,
        adeq_precision: (hi - lo) / (fit.p() as f64 * mse / n).sqrt(),
    }
}
