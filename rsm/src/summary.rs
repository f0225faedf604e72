//! The fit summary: which polynomial order the data support, as Design-Expert's "Fit Summary".
//!
//! Three tables: sequential (Type I) sums of squares adding each order to the one below, lack of
//! fit of each order against pure error, and summary statistics per order. Orders the design
//! cannot estimate in full are marked aliased (a Box–Behnken or central composite design cannot
//! estimate the full cubic); their sums of squares are those of the estimable part.

use crate::anova::{ALPHA, f_test, press};
use crate::error::Result;
use crate::fit::{Fit, FitData, fit_terms};
use crate::model::ModelKind;
use crate::term::Term;
use serde::{Deserialize, Serialize};

/// One row of the sequential or lack-of-fit table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SummaryRow {
    /// `Linear vs Mean`, `Quadratic`, `Pure Error`, …
    pub source: String,
    /// Sum of squares.
    pub sum_of_squares: f64,
    /// Degrees of freedom.
    pub df: usize,
    /// Mean square.
    pub mean_square: Option<f64>,
    /// F value.
    pub f_value: Option<f64>,
    /// p value.
    pub p_value: Option<f64>,
    /// The order cannot be fully estimated by this design.
    pub aliased: bool,
    /// This order is the suggested model.
    pub suggested: bool,
}

/// Summary statistics of one polynomial order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelSummary {
    /// `Linear`, `2FI`, `Quadratic`, `Cubic`.
    pub model: String,
    /// √MSE.
    pub std_dev: Option<f64>,
    /// R².
    pub r_squared: f64,
    /// Adjusted R².
    pub adj_r_squared: Option<f64>,
    /// Predicted R² (absent when PRESS is undefined).
    pub pred_r_squared: Option<f64>,
    /// PRESS.
    pub press: Option<f64>,
    /// Aliased for this design.
    pub aliased: bool,
    /// The suggested model.
    pub suggested: bool,
}

/// The three fit-summary tables and the suggestion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitSummary {
    /// Sequential model sums of squares (Type I), from `Mean vs Total` to `Residual` and `Total`.
    pub sequential: Vec<SummaryRow>,
    /// Lack-of-fit tests per order, then `Pure Error`; empty without replicates.
    pub lack_of_fit: Vec<SummaryRow>,
    /// Summary statistics per order.
    pub models: Vec<ModelSummary>,
    /// The suggested order: the highest whose added terms are significant (p < 0.05) and that the
    /// design does not alias; `Mean` when no order adds significantly.
    pub suggested: String,
}

/// Builds the fit summary for `data`, for the orders up to cubic that the runs can carry.
pub fn fit_summary(data: &FitData) -> Result<FitSummary> {
    let k = data.k();
    let n = data.n();
    let sst = data.sst();
    let orders = [ModelKind::Linear, ModelKind::TwoFi, ModelKind::Quadratic, ModelKind::Cubic];
    let mut fits: Vec<(ModelKind, Fit, bool)> = Vec::new();
    for m in orders {
        let mut terms = vec![Term::intercept(k)];
        terms.extend(m.terms(k));
        let f = fit_terms(data, m.clone(), terms, false)?;
        let aliased = !f.aliased.is_empty();
        fits.push((m, f, aliased));
    }
    let (ss_pe, df_pe) = data.pure_error();
    let mut sequential = vec![SummaryRow {
        source: "Mean vs Total".into(),
        sum_of_squares: n as f64 * data.mean().powi(2),
        df: 1,
        mean_square: Some(n as f64 * data.mean().powi(2)),
        f_value: None,
        p_value: None,
        aliased: false,
        suggested: false,
    }];
    let mut prev_sse = sst;
    let mut prev_p = 1;
    let mut prev_label = "Mean";
    let mut suggested = "Mean".to_string();
    for (m, f, aliased) in &fits {
        let df = f.p() - prev_p;
        let ss = (prev_sse - f.sse).max(0.0);
        let ms = (df > 0).then(|| ss / df as f64);
        let (fv, p) = match ms {
            Some(ms) if f.df_resid > 0 => f_test(ms, f.mse(), df, f.df_resid),
            _ => (None, None),
        };
        if !aliased && df > 0 && p.is_some_and(|p| p < ALPHA) {
            suggested = m.label().to_string();
        }
        sequential.push(SummaryRow {
            source: format!("{} vs {prev_label}", m.label()),
            sum_of_squares: ss,
            df,
            mean_square: ms,
            f_value: fv,
            p_value: p,
            aliased: *aliased,
            suggested: false,
        });
        prev_sse = f.sse;
        prev_p = f.p();
        prev_label = m.label();
    }
    if let Some((_, last, _)) = fits.last() {
        sequential.push(SummaryRow {
            source: "Residual".into(),
            sum_of_squares: last.sse,
            df: last.df_resid,
            mean_square: (last.df_resid > 0).then(|| last.mse()),
            f_value: None,
            p_value: None,
            aliased: false,
            suggested: false,
        });
    }
    let total: f64 = data.y.iter().map(|v| v * v).sum();
    sequential.push(SummaryRow {
        source: "Total".into(),
        sum_of_squares: total,
        df: n,
        mean_square: Some(total / n as f64),
        f_value: None,
        p_value: None,
        aliased: false,
        suggested: false,
    });
    for r in sequential.iter_mut() {
        r.suggested = r.source.split(" vs ").next() == Some(suggested.as_str());
    }

    let mut lack_of_fit = Vec::new();
    if df_pe > 0 {
        let ms_pe = ss_pe / df_pe as f64;
        for (m, f, aliased) in &fits {
            if f.df_resid < df_pe {
                continue;
            }
            let df = f.df_resid - df_pe;
            let ss = (f.sse - ss_pe).max(0.0);
            let ms = (df > 0).then(|| ss / df as f64);
            let (fv, p) = ms.map(|ms| f_test(ms, ms_pe, df, df_pe)).unwrap_or((None, None));
            lack_of_fit.push(SummaryRow {
                source: m.label().into(),
                sum_of_squares: ss,
                df,
                mean_square: ms,
                f_value: fv,
                p_value: p,
                aliased: *aliased,
                suggested: m.label() == suggested,
            });
        }
        lack_of_fit.push(SummaryRow {
            source: "Pure Error".into(),
            sum_of_squares: ss_pe,
            df: df_pe,
            mean_square: Some(ms_pe),
            f_value: None,
            p_value: None,
            aliased: false,
            suggested: false,
        });
    }

    let models = fits
        .iter()
        .map(|(m, f, aliased)| {
            let has_resid = f.df_resid > 0;
            let pr = if has_resid { press(f) } else { None };
            ModelSummary {
                model: m.label().into(),
                std_dev: has_resid.then(|| f.mse().sqrt()),
                r_squared: 1.0 - f.sse / sst,
                adj_r_squared: has_resid.then(|| 1.0 - f.mse() / (sst / (n as f64 - 1.0))),
                pred_r_squared: pr.map(|p| 1.0 - p / sst),
                press: pr,
                aliased: *aliased,
                suggested: m.label() == suggested,
            }
        })
        .collect();
    Ok(FitSummary { sequential, lack_of_fit, models, suggested })
}
