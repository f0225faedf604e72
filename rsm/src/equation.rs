//! The regression equation in coded and in natural (actual) units.
//!
//! The natural form substitutes xᵢ = (Xᵢ − centreᵢ)/half-rangeᵢ into the coded polynomial and
//! expands it, so it is exact for any hierarchical model (cubic terms included), not only for the
//! quadratic. Coded coefficients compare effects; natural ones are for computing a prediction, and
//! their size says nothing about importance because they depend on units.

use crate::fit::Fit;
use crate::term::Term;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Both forms of the fitted equation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Equation {
    /// The response on the left-hand side.
    pub response: String,
    /// Coefficients of coded terms, intercept first, in Design-Expert order.
    pub coded: Vec<(Term, f64)>,
    /// Coefficients of natural-unit monomials, intercept first.
    pub natural: Vec<(Term, f64)>,
    /// Factor names, to write natural terms.
    pub factor_names: Vec<String>,
}

fn binomial(n: u8, k: u8) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * f64::from(n - i) / f64::from(i + 1))
}

/// Expands the coded model into natural-unit monomials.
pub fn natural_coefficients(fit: &Fit) -> Vec<(Term, f64)> {
    let k = fit.data.k();
    // xᵢ = aᵢXᵢ + bᵢ with aᵢ = 1/half-rangeᵢ and bᵢ = −centreᵢ/half-rangeᵢ.
    let a: Vec<f64> = fit.data.factors.iter().map(|f| 1.0 / f.half_range()).collect();
    let b: Vec<f64> = fit.data.factors.iter().map(|f| -f.center() / f.half_range()).collect();
    let mut poly: BTreeMap<Term, f64> = BTreeMap::new();
    for (term, beta) in fit.terms.iter().zip(&fit.beta) {
        // Product over factors of Σ_q C(p,q) a^q b^(p−q) X^q, expanded term by term.
        let mut partial: Vec<(Vec<u8>, f64)> = vec![(vec![0; k], *beta)];
        for (i, &p) in term.powers().iter().enumerate() {
            if p == 0 {
                continue;
            }
            let mut next = Vec::with_capacity(partial.len() * (p as usize + 1));
            for (powers, c) in &partial {
                for q in 0..=p {
                    let mut pw = powers.clone();
                    pw[i] = q;
                    next.push((pw, c * binomial(p, q) * a[i].powi(i32::from(q)) * b[i].powi(i32::from(p - q))));
                }
            }
            partial = next;
        }
        for (powers, c) in partial {
            *poly.entry(Term::from_powers(powers)).or_insert(0.0) += c;
        }
    }
    poly.into_iter().collect()
}

/// `x` to 7 significant digits, in plain notation between 10⁻⁴ and 10⁷ and in exponent notation
/// outside.
pub fn significant(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let mag = x.abs().log10().floor() as i32;
    if (-4..7).contains(&mag) {
        let decimals = (6 - mag).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.6e}")
    }
}

/// Both forms of the equation of a fit.
pub fn equation(fit: &Fit) -> Equation {
    Equation {
        response: fit.data.response.clone(),
        coded: fit.terms.iter().cloned().zip(fit.beta.iter().copied()).collect(),
        natural: natural_coefficients(fit),
        factor_names: fit.data.factors.iter().map(|f| f.name.clone()).collect(),
    }
}

fn write(lhs: &str, terms: &[(Term, f64)], name: impl Fn(&Term) -> String, number: impl Fn(f64) -> String) -> String {
    let mut s = format!("{lhs} =");
    for (t, c) in terms {
        let sign = if *c < 0.0 { '-' } else { '+' };
        if t.is_intercept() {
            s.push_str(&format!("\n  {sign}{}", number(c.abs())));
        } else {
            s.push_str(&format!("\n  {sign}{} * {}", number(c.abs()), name(t)));
        }
    }
    s
}

impl Equation {
    /// The coded equation, one term a line, numbers as Design-Expert prints them.
    pub fn coded_text(&self) -> String {
        write(&self.response, &self.coded, Term::name, crate::format::de)
    }

    /// The natural-unit equation with factor names; coefficients to 7 significant digits, since
    /// natural coefficients can be tiny or huge depending on units (and rounding them to a fixed
    /// number of decimals, as for coded ones, would change predictions).
    pub fn natural_text(&self) -> String {
        write(&self.response, &self.natural, |t| t.name_with(&self.factor_names), significant)
    }

    /// Evaluates the natural-unit equation at a natural point.
    pub fn eval_natural(&self, natural: &[f64]) -> f64 {
        self.natural.iter().map(|(t, c)| c * t.eval(natural)).sum()
    }
}
