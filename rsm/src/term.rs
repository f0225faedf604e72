//! Polynomial model terms in coded factors: `A`, `AB`, `A²`, `ABC`, `A²B`, …
//!
//! A term is a monomial, stored as the power of each factor. Names follow Design-Expert: factors
//! are letters, interactions are letters side by side, powers are superscripts (`A²`, `A³`); on
//! input `A^2`, `A2` and `AA` are accepted too.

use crate::error::{Result, RsmError};
use crate::factor::letter;
use serde::{Deserialize, Serialize, Serializer};
use std::cmp::{Ordering, Reverse};

/// A monomial in the coded factors. All powers zero is the intercept.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Deserialize)]
#[serde(try_from = "TermRepr")]
pub struct Term {
    powers: Vec<u8>,
}

#[derive(Deserialize)]
struct TermRepr {
    powers: Vec<u8>,
}

impl TryFrom<TermRepr> for Term {
    type Error = String;
    fn try_from(r: TermRepr) -> std::result::Result<Self, String> {
        Ok(Term { powers: r.powers })
    }
}

/// Serialised as `{"name": "AB", "powers": [1, 1, 0]}` so that JSON readers need not parse names.
impl Serialize for Term {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = s.serialize_struct("Term", 2)?;
        st.serialize_field("name", &self.name())?;
        st.serialize_field("powers", &self.powers)?;
        st.end()
    }
}

impl Term {
    /// A term from the power of each factor.
    pub fn from_powers(powers: Vec<u8>) -> Self {
        Term { powers }
    }

    /// The constant term for `k` factors.
    pub fn intercept(k: usize) -> Self {
        Term { powers: vec![0; k] }
    }

    /// Factor `i` alone.
    pub fn linear(k: usize, i: usize) -> Self {
        let mut powers = vec![0; k];
        powers[i] = 1;
        Term { powers }
    }

    /// Power of each factor.
    pub fn powers(&self) -> &[u8] {
        &self.powers
    }

    /// Number of factors the term is written in.
    pub fn k(&self) -> usize {
        self.powers.len()
    }

    /// Polynomial order (sum of powers): 1 for main effects, 2 for `AB` and `A²`.
    pub fn order(&self) -> u32 {
        self.powers.iter().map(|&p| u32::from(p)).sum()
    }

    /// Whether this is the intercept.
    pub fn is_intercept(&self) -> bool {
        self.order() == 0
    }

    /// Number of distinct factors in the term.
    pub fn distinct(&self) -> usize {
        self.powers.iter().filter(|&&p| p > 0).count()
    }

    /// The value of the term at a coded point.
    pub fn eval(&self, coded: &[f64]) -> f64 {
        self.powers.iter().zip(coded).fold(1.0, |acc, (&p, &x)| acc * x.powi(i32::from(p)))
    }

    /// Whether `self` is a proper factor of `other` (A of AB, A of A², AB of A²B): hierarchy needs
    /// every proper factor of a model term to be in the model too.
    pub fn divides(&self, other: &Term) -> bool {
        self != other && self.powers.iter().zip(&other.powers).all(|(a, b)| a <= b)
    }

    /// All proper non-constant factors of the term.
    pub fn parents(&self) -> Vec<Term> {
        let mut out = vec![Term::intercept(self.k())];
        for (i, &p) in self.powers.iter().enumerate() {
            let mut next = Vec::new();
            for t in &out {
                for q in 0..=p {
                    let mut t = t.clone();
                    t.powers[i] = q;
                    next.push(t);
                }
            }
            out = next;
        }
        out.retain(|t| !t.is_intercept() && t != self);
        out.sort();
        out
    }

    /// Design-Expert style name: `A`, `AB`, `A²`, `A²B`, `ABC`; `Intercept` for the constant.
    pub fn name(&self) -> String {
        if self.is_intercept() {
            return "Intercept".into();
        }
        let mut s = String::new();
        for (i, &p) in self.powers.iter().enumerate() {
            if p > 0 {
                s.push(letter(i));
                s.push_str(superscript(p));
            }
        }
        s
    }

    /// The term written with factor names, for equations in natural units:
    /// `surface_energy * rolling_friction`, `surface_energy²`.
    pub fn name_with(&self, names: &[String]) -> String {
        let parts: Vec<String> = self
            .powers
            .iter()
            .enumerate()
            .filter(|(_, p)| **p > 0)
            .map(|(i, &p)| format!("{}{}", names[i], superscript(p)))
            .collect();
        parts.join(" * ")
    }

    /// Parses a term name for `k` factors (`AB`, `A^2`, `A2`, `A²`, `AAB`, `A^2B`).
    pub fn parse(text: &str, k: usize) -> Result<Self> {
        let err = |reason: String| RsmError::Term { term: text.to_string(), reason };
        let chars: Vec<char> = text.trim().chars().filter(|c| !c.is_whitespace() && *c != '*').collect();
        if chars.is_empty() {
            return Err(err("is empty".into()));
        }
        let mut powers = vec![0u8; k];
        let mut i = 0;
        while i < chars.len() {
            let c = chars[i].to_ascii_uppercase();
            if !c.is_ascii_uppercase() {
                return Err(err(format!("expected a factor letter at {:?}", chars[i])));
            }
            let f = (c as u8 - b'A') as usize;
            if f >= k {
                return Err(err(format!("factor {c} does not exist: the model has {k} factors (A–{})", letter(k - 1))));
            }
            i += 1;
            let mut power = 1u8;
            if i < chars.len() && chars[i] == '^' {
                i += 1;
            }
            if i < chars.len()
                && let Some(d) = chars[i].to_digit(10).or_else(|| from_superscript(chars[i]))
            {
                power = d as u8;
                i += 1;
            }
            if power == 0 {
                return Err(err("a power of 0 is not a term".into()));
            }
            powers[f] = powers[f].saturating_add(power);
        }
        let t = Term { powers };
        if t.order() > 3 {
            return Err(err(format!("order {} is above cubic, which no response-surface design supports", t.order())));
        }
        Ok(t)
    }
}

fn superscript(p: u8) -> &'static str {
    match p {
        1 => "",
        2 => "²",
        3 => "³",
        4 => "⁴",
        _ => "ⁿ",
    }
}

fn from_superscript(c: char) -> Option<u32> {
    match c {
        '²' => Some(2),
        '³' => Some(3),
        _ => None,
    }
}

/// Design-Expert's order: by polynomial order; within an order, terms in more distinct factors first
/// (`AB` before `A²`, `ABC` before `A²B` before `A³`); then alphabetically by expanded letters.
impl Ord for Term {
    fn cmp(&self, other: &Self) -> Ordering {
        let key = |t: &Term| {
            let expanded: Vec<usize> =
                t.powers.iter().enumerate().flat_map(|(i, &p)| std::iter::repeat_n(i, p as usize)).collect();
            (t.order(), Reverse(t.distinct()), expanded)
        };
        key(self).cmp(&key(other))
    }
}

impl PartialOrd for Term {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl std::fmt::Display for Term {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back_to_the_same_term() {
        for name in ["A", "AB", "A²", "ABC", "A²B", "C³", "BD"] {
            assert_eq!(Term::parse(name, 4).unwrap().name(), name);
        }
        assert_eq!(Term::parse("a^2", 3).unwrap().name(), "A²");
        assert_eq!(Term::parse("A2", 3).unwrap().name(), "A²");
        assert_eq!(Term::parse("AA", 3).unwrap().name(), "A²");
        assert_eq!(Term::parse("A*B", 3).unwrap().name(), "AB");
    }

    #[test]
    fn unknown_factor_and_bad_syntax_are_refused_with_the_term_named() {
        let e = Term::parse("AE", 4).unwrap_err().to_string();
        assert!(e.starts_with("term AE: factor E does not exist"), "{e}");
        assert!(Term::parse("A-B", 3).is_err());
        assert!(Term::parse("A^4", 3).is_err());
        assert!(Term::parse("", 3).is_err());
    }

    #[test]
    fn design_expert_term_order() {
        let mut terms: Vec<Term> = ["A²", "B", "AB", "A", "ABC", "A³", "A²B", "BC", "AC²"]
            .iter()
            .map(|s| Term::parse(s, 3).unwrap())
            .collect();
        terms.sort();
        let names: Vec<String> = terms.iter().map(Term::name).collect();
        assert_eq!(names, ["A", "B", "AB", "BC", "A²", "ABC", "A²B", "AC²", "A³"]);
    }

    #[test]
    fn parents_of_a_cubic_term_are_all_its_lower_factors() {
        let t = Term::parse("A²B", 2).unwrap();
        let names: Vec<String> = t.parents().iter().map(Term::name).collect();
        assert_eq!(names, ["A", "B", "AB", "A²"]);
        assert!(Term::parse("A", 2).unwrap().divides(&t));
        assert!(!t.divides(&t));
    }
}
