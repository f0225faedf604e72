//! The complete analysis of one response: what `demcal fit` prints and the server stores.

use crate::anova::{ALPHA, Anova, FitStatistics, anova, statistics};
use crate::coefficients::{Coefficient, coefficients};
use crate::diagnostics::{OUTLIER_T, RunDiagnostic, diagnostics};
use crate::equation::{Equation, equation};
use crate::error::Result;
use crate::factor::Factor;
use crate::fit::{AliasedTerm, Fit, FitData, fit};
use crate::format::{de, p_value};
use crate::model::ModelKind;
use crate::reduce::{EliminationStep, backward_elimination};
use crate::summary::{FitSummary, fit_summary};
use crate::term::Term;
use serde::{Deserialize, Serialize};

/// How to analyse.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnalysisOptions {
    /// The model to fit (before any elimination).
    pub model: ModelKind,
    /// Backward elimination with this α-out, if set.
    pub backward: Option<f64>,
    /// Confidence level of intervals, 0.95 as in Design-Expert.
    pub level: f64,
}

impl Default for AnalysisOptions {
    fn default() -> Self {
        AnalysisOptions { model: ModelKind::Quadratic, backward: None, level: 0.95 }
    }
}

/// Everything known about one fitted response. This is the `--json` schema of `demcal fit`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Analysis {
    /// Response column.
    pub response: String,
    /// `Linear`, `2FI`, `Quadratic`, `Cubic` or `Reduced`.
    pub model: String,
    /// Factors with the coding used (low ↦ −1, high ↦ +1).
    pub factors: Vec<Factor>,
    /// Number of runs.
    pub runs: usize,
    /// Estimated terms, intercept first.
    pub terms: Vec<Term>,
    /// Terms of the requested model the design cannot estimate.
    pub aliased: Vec<AliasedTerm>,
    /// The ANOVA table.
    pub anova: Anova,
    /// Fit statistics.
    pub statistics: FitStatistics,
    /// Coefficients in coded units.
    pub coefficients: Vec<Coefficient>,
    /// The equation, coded and natural.
    pub equation: Equation,
    /// Per-run diagnostics.
    pub diagnostics: Vec<RunDiagnostic>,
    /// The sequential fit summary over polynomial orders.
    pub fit_summary: FitSummary,
    /// Terms removed by backward elimination, in order.
    pub elimination: Vec<EliminationStep>,
    /// Plain-language warnings about the fit.
    pub warnings: Vec<String>,
}

/// A linear combination of terms written as a person would: `A − 1.00·B + 2.00·AB`.
fn combination(terms: &[(Term, f64)]) -> String {
    let mut s = String::new();
    for (i, (t, c)) in terms.iter().enumerate() {
        let sign = match (i, *c < 0.0) {
            (0, true) => "−",
            (0, false) => "",
            (_, true) => " − ",
            (_, false) => " + ",
        };
        s.push_str(&format!("{sign}{}·{}", de(c.abs()), t.name()));
    }
    s
}

/// Fits and analyses one response.
pub fn analyze(data: &FitData, options: &AnalysisOptions) -> Result<(Fit, Analysis)> {
    if !(options.level > 0.0 && options.level < 1.0) {
        return Err(crate::RsmError::invalid(
            "level",
            format!("must be strictly between 0 and 1, got {}", options.level),
        ));
    }
    let (fit, elimination) = match options.backward {
        Some(alpha) => {
            if !(alpha > 0.0 && alpha < 1.0) {
                return Err(crate::RsmError::invalid(
                    "alpha-out",
                    format!("must be strictly between 0 and 1, got {alpha}"),
                ));
            }
            backward_elimination(data, &options.model, alpha)?
        }
        None => (fit(data, &options.model)?, Vec::new()),
    };
    let anova = anova(&fit);
    let statistics = statistics(&fit);
    let diagnostics = diagnostics(&fit);
    let fit_summary = fit_summary(data)?;
    let mut warnings = Vec::new();
    for a in &fit.aliased {
        let with = combination(&a.aliased_with);
        warnings.push(format!(
            "The design is aliased for the {} model: {} cannot be estimated (it equals {} at these runs) and was left out.",
            options.model.label(),
            a.term.name(),
            if with.is_empty() { "a combination of other terms".into() } else { with }
        ));
    }
    if let Some(pred) = statistics.pred_r_squared {
        if statistics.adj_r_squared - pred > 0.2 {
            warnings.push(format!(
                "Predicted R² {} trails adjusted R² {} by more than 0.2: the model predicts new runs much worse than it fits these ones. Consider model reduction, a response transformation, or checking for outliers.",
                de(pred),
                de(statistics.adj_r_squared)
            ));
        }
        if pred < 0.0 {
            warnings
                .push("Predicted R² is negative: the overall mean predicts new runs better than this model.".into());
        }
    } else {
        warnings.push("PRESS and predicted R² are undefined: some run has leverage 1.".into());
    }
    if let Some(lof) = anova.row("Lack of Fit") {
        if lof.significant == Some(true) {
            warnings.push(format!(
                "Lack of fit is significant (F = {}, p = {}): the model misses systematic variation that the replicates show is not noise.",
                de(lof.f_value.unwrap_or(f64::NAN)),
                p_value(lof.p_value.unwrap_or(f64::NAN))
            ));
        }
    } else {
        warnings.push(
            "No lack-of-fit test: the design has no replicated runs, or no degrees of freedom beyond pure error."
                .into(),
        );
    }
    if let Some(model) = anova.row("Model")
        && model.p_value.is_some_and(|p| p >= ALPHA)
    {
        warnings.push(format!("The model is not significant (p = {}).", p_value(model.p_value.unwrap_or(1.0))));
    }
    if statistics.adeq_precision < 4.0 {
        warnings.push(format!(
            "Adequate precision {} is below 4: the signal is too weak for this model to navigate the design space.",
            de(statistics.adeq_precision)
        ));
    }
    for d in &diagnostics {
        if let Some(t) = d.externally_studentized
            && t.abs() > OUTLIER_T
        {
            warnings.push(format!(
                "Run {}: externally studentized residual {} is beyond ±{OUTLIER_T} (possible outlier).",
                d.run,
                de(t)
            ));
        }
    }
    let analysis = Analysis {
        response: data.response.clone(),
        model: fit.model.label().into(),
        factors: data.factors.clone(),
        runs: data.n(),
        terms: fit.terms.clone(),
        aliased: fit.aliased.clone(),
        coefficients: coefficients(&fit, options.level),
        equation: equation(&fit),
        anova,
        statistics,
        diagnostics,
        fit_summary,
        elimination,
        warnings,
    };
    Ok((fit, analysis))
}
