//! Which terms a model has: the standard polynomial orders and user-given reduced models.

use crate::error::{Result, RsmError};
use crate::term::Term;
use serde::{Deserialize, Serialize};

/// A polynomial model in the coded factors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelKind {
    /// The mean alone.
    Mean,
    /// Main effects.
    Linear,
    /// Main effects and two-factor interactions.
    TwoFi,
    /// Full quadratic: main effects, two-factor interactions and squares (the paper's Eq. 13, 14).
    Quadratic,
    /// Full cubic; Box–Behnken and central composite designs cannot estimate all of it (aliased).
    Cubic,
    /// A hierarchical model given by its terms, for example after backward elimination.
    Reduced(Vec<Term>),
}

impl ModelKind {
    /// Design-Expert's name for the model.
    pub fn label(&self) -> &'static str {
        match self {
            ModelKind::Mean => "Mean",
            ModelKind::Linear => "Linear",
            ModelKind::TwoFi => "2FI",
            ModelKind::Quadratic => "Quadratic",
            ModelKind::Cubic => "Cubic",
            ModelKind::Reduced(_) => "Reduced",
        }
    }

    /// The model's terms for `k` factors, without the intercept, in Design-Expert order.
    pub fn terms(&self, k: usize) -> Vec<Term> {
        let max_order = match self {
            ModelKind::Reduced(terms) => {
                let mut t = terms.clone();
                t.sort();
                t.dedup();
                return t;
            }
            ModelKind::Mean => 0,
            ModelKind::Linear => 1,
            ModelKind::TwoFi => 2,
            ModelKind::Quadratic => 2,
            ModelKind::Cubic => 3,
        };
        let mut out = Vec::new();
        let mut powers = vec![0u8; k];
        all_monomials(&mut powers, 0, max_order as u8, &mut out);
        if *self == ModelKind::TwoFi {
            out.retain(|t| t.powers().iter().all(|&p| p <= 1));
        }
        out.retain(|t| !t.is_intercept());
        out.sort();
        out
    }

    /// Parses `linear`, `2fi`, `quadratic`, `cubic`, or a comma-separated term list for a reduced model.
    pub fn parse(text: &str, k: usize) -> Result<Self> {
        Ok(match text.trim().to_ascii_lowercase().as_str() {
            "mean" => ModelKind::Mean,
            "linear" => ModelKind::Linear,
            "2fi" => ModelKind::TwoFi,
            "quadratic" => ModelKind::Quadratic,
            "cubic" => ModelKind::Cubic,
            _ => {
                let terms = text
                    .split([',', ' ', '+'])
                    .filter(|s| !s.trim().is_empty())
                    .map(|s| Term::parse(s, k))
                    .collect::<Result<Vec<_>>>()?;
                let model = ModelKind::Reduced(terms);
                check_hierarchy(&model.terms(k))?;
                model
            }
        })
    }
}

fn all_monomials(powers: &mut Vec<u8>, i: usize, budget: u8, out: &mut Vec<Term>) {
    if i == powers.len() {
        out.push(Term::from_powers(powers.clone()));
        return;
    }
    for p in 0..=budget {
        powers[i] = p;
        all_monomials(powers, i + 1, budget - p, out);
    }
    powers[i] = 0;
}

/// Every proper factor of every term must be in the model (A and B with AB, A with A²).
pub fn check_hierarchy(terms: &[Term]) -> Result<()> {
    for t in terms {
        if let Some(missing) = t.parents().into_iter().find(|p| !terms.contains(p)) {
            return Err(RsmError::Term {
                term: t.name(),
                reason: format!("needs {} in the model too (models must be hierarchical)", missing.name()),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(m: &ModelKind, k: usize) -> Vec<String> {
        m.terms(k).iter().map(Term::name).collect()
    }

    #[test]
    fn quadratic_in_four_factors_has_the_terms_of_equation_13_in_order() {
        assert_eq!(
            names(&ModelKind::Quadratic, 4),
            ["A", "B", "C", "D", "AB", "AC", "AD", "BC", "BD", "CD", "A²", "B²", "C²", "D²"]
        );
    }

    #[test]
    fn term_counts_of_the_standard_models() {
        assert_eq!(ModelKind::Linear.terms(3).len(), 3);
        assert_eq!(ModelKind::TwoFi.terms(3).len(), 6);
        assert_eq!(ModelKind::Quadratic.terms(3).len(), 9);
        assert_eq!(ModelKind::Cubic.terms(3).len(), 19);
        assert_eq!(ModelKind::Mean.terms(3).len(), 0);
    }

    #[test]
    fn reduced_model_must_be_hierarchical() {
        assert!(ModelKind::parse("A,B,AB,A^2", 3).is_ok());
        let e = ModelKind::parse("A,AB", 3).unwrap_err().to_string();
        assert_eq!(e, "term AB: needs B in the model too (models must be hierarchical)");
    }
}
