//! Backward elimination by p-value that keeps the model hierarchical.
//!
//! At each step the least significant term whose removal leaves a hierarchical model (no remaining
//! term contains it, as AB contains A) is dropped if its p-value exceeds `alpha_out`; the model is
//! refitted and the search repeats. Design-Expert's default α-out is 0.1.

use crate::anova::f_test;
use crate::error::Result;
use crate::fit::{Fit, FitData, fit};
use crate::model::ModelKind;
use crate::term::Term;
use serde::{Deserialize, Serialize};

/// Design-Expert's default p-value for removing a term.
pub const DEFAULT_ALPHA_OUT: f64 = 0.1;

/// One removal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EliminationStep {
    /// The term removed.
    pub term: Term,
    /// Its p-value in the model it was removed from.
    pub p_value: f64,
}

/// Eliminates terms from `start` and returns the final fit with the steps taken.
pub fn backward_elimination(data: &FitData, start: &ModelKind, alpha_out: f64) -> Result<(Fit, Vec<EliminationStep>)> {
    let mut current = fit(data, start)?;
    let mut steps = Vec::new();
    loop {
        let terms: Vec<Term> = current.terms[1..].to_vec();
        let mse = current.mse();
        let mut worst: Option<(usize, f64)> = None;
        for (j, t) in current.terms.iter().enumerate().skip(1) {
            if terms.iter().any(|o| t.divides(o)) {
                continue; // removing it would break hierarchy
            }
            let ss = current.beta[j].powi(2) / current.xtx_inv[(j, j)];
            let p = f_test(ss, mse, 1, current.df_resid).1.unwrap_or(0.0);
            if p > alpha_out && worst.is_none_or(|(_, wp)| p > wp) {
                worst = Some((j, p));
            }
        }
        let Some((j, p)) = worst else { break };
        let term = current.terms[j].clone();
        let remaining: Vec<Term> = terms.into_iter().filter(|t| *t != term).collect();
        steps.push(EliminationStep { term, p_value: p });
        current = fit(data, &ModelKind::Reduced(remaining))?;
    }
    Ok((current, steps))
}
