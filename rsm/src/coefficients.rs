//! Coefficient estimates in coded units with standard errors, confidence intervals and VIF.

use crate::fit::Fit;
use crate::term::Term;
use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, StudentsT};

/// One coefficient of the coded model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Coefficient {
    /// The term.
    pub term: Term,
    /// Estimate in coded units (the change in response per coded unit, or per coded unit squared).
    pub estimate: f64,
    /// Degrees of freedom (always 1).
    pub df: usize,
    /// Standard error √(MSE·c_jj).
    pub std_error: f64,
    /// Lower end of the confidence interval at `level`.
    pub ci_low: f64,
    /// Upper end of the confidence interval at `level`.
    pub ci_high: f64,
    /// Variance inflation factor 1/(1 − R²ⱼ) of the term on the other terms; absent for the intercept.
    pub vif: Option<f64>,
}

/// Two-sided Student t quantile for confidence `level` with `df` degrees of freedom.
pub fn t_quantile(level: f64, df: usize) -> f64 {
    StudentsT::new(0.0, 1.0, df as f64).map(|t| t.inverse_cdf(0.5 + level / 2.0)).unwrap_or(f64::NAN)
}

/// The coefficient table at confidence `level` (Design-Expert uses 0.95).
pub fn coefficients(fit: &Fit, level: f64) -> Vec<Coefficient> {
    let mse = fit.mse();
    let t = t_quantile(level, fit.df_resid);
    let x = fit.data.model_matrix(&fit.terms);
    let n = fit.data.n() as f64;
    fit.terms
        .iter()
        .enumerate()
        .map(|(j, term)| {
            let se = (mse * fit.xtx_inv[(j, j)]).sqrt();
            let est = fit.beta[j];
            // With an intercept in the model, the (j, j) element of (XᵀX)⁻¹ for a non-constant
            // column equals that of the centred cross-product inverse, so VIF = c_jj·Σ(xᵢⱼ − x̄ⱼ)².
            let vif = (!term.is_intercept()).then(|| {
                let col = x.column(j);
                let mean = col.sum() / n;
                fit.xtx_inv[(j, j)] * col.iter().map(|v| (v - mean).powi(2)).sum::<f64>()
            });
            Coefficient {
                term: term.clone(),
                estimate: est,
                df: 1,
                std_error: se,
                ci_low: est - t * se,
                ci_high: est + t * se,
                vif,
            }
        })
        .collect()
}
