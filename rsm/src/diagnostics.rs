//! Influence diagnostics per run: leverage, studentized residuals, Cook's distance, DFFITS.

use crate::fit::Fit;
use serde::{Deserialize, Serialize};

/// Runs whose externally studentized residual exceeds this are flagged as possible outliers, the
/// limit Design-Expert draws on its "Externally Studentized Residuals" plot.
pub const OUTLIER_T: f64 = 3.5;

/// Diagnostics of one run. Values that divide by 1 − leverage are absent for runs of leverage 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunDiagnostic {
    /// Run label (the table's `run` column, else its row number).
    pub run: usize,
    /// Observed response.
    pub actual: f64,
    /// Fitted response.
    pub predicted: f64,
    /// actual − predicted.
    pub residual: f64,
    /// Hat-matrix diagonal hᵢᵢ.
    pub leverage: f64,
    /// Internally studentized residual eᵢ/(s√(1 − hᵢᵢ)).
    pub studentized: Option<f64>,
    /// Externally studentized residual (s from the fit without run i).
    pub externally_studentized: Option<f64>,
    /// Cook's distance rᵢ²hᵢᵢ/(p(1 − hᵢᵢ)).
    pub cooks_distance: Option<f64>,
    /// DFFITS, tᵢ√(hᵢᵢ/(1 − hᵢᵢ)).
    pub dffits: Option<f64>,
}

/// Diagnostics for every run, in table order.
pub fn diagnostics(fit: &Fit) -> Vec<RunDiagnostic> {
    let s = fit.mse().sqrt();
    let p = fit.p() as f64;
    let dfe = fit.df_resid as f64;
    fit.residuals()
        .iter()
        .enumerate()
        .map(|(i, &e)| {
            let h = fit.leverage[i];
            let ok = h < 1.0 - 1e-10 && s > 0.0;
            let r = ok.then(|| e / (s * (1.0 - h).sqrt()));
            let t = r.and_then(|r| {
                let denom = dfe - r * r;
                (dfe > 1.0 && denom > 0.0).then(|| r * ((dfe - 1.0) / denom).sqrt())
            });
            RunDiagnostic {
                run: fit.data.runs[i],
                actual: fit.data.y[i],
                predicted: fit.fitted[i],
                residual: e,
                leverage: h,
                studentized: r,
                externally_studentized: t,
                cooks_distance: r.map(|r| r * r * h / (p * (1.0 - h))),
                dffits: t.map(|t| t * (h / (1.0 - h)).sqrt()),
            }
        })
        .collect()
}
