//! A design factor and the coded ↔ natural transform.

use crate::error::{Result, RsmError};
use serde::{Deserialize, Serialize};

/// One factor of a design, in natural units (for example `soil_soil.rolling_friction`, 0.01–0.3).
///
/// Coded units map `low` to −1 and `high` to +1, as in Design-Expert and the paper's Tables 1 and 2.
/// For a circumscribed central composite design the axial points lie outside ±1 in coded units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Factor {
    /// Name as it appears in run tables and equations.
    pub name: String,
    /// Natural value coded as −1.
    pub low: f64,
    /// Natural value coded as +1.
    pub high: f64,
}

impl Factor {
    /// A factor with a checked range: finite limits, `low < high`, a non-empty name.
    pub fn new(name: impl Into<String>, low: f64, high: f64) -> Result<Self> {
        let name = name.into();
        if name.trim().is_empty() {
            return Err(RsmError::Factor { factor: "(unnamed)".into(), reason: "name is empty".into() });
        }
        if !low.is_finite() || !high.is_finite() {
            return Err(RsmError::Factor {
                factor: name,
                reason: format!("limits must be finite, got {low} and {high}"),
            });
        }
        if low >= high {
            return Err(RsmError::Factor { factor: name, reason: format!("low ({low}) must be below high ({high})") });
        }
        Ok(Factor { name, low, high })
    }

    /// Centre of the range, in natural units (coded 0).
    pub fn center(&self) -> f64 {
        0.5 * (self.low + self.high)
    }

    /// Half the range, in natural units per coded unit.
    pub fn half_range(&self) -> f64 {
        0.5 * (self.high - self.low)
    }

    /// Natural → coded. Written as ((x − low) − (high − x))/(high − low) so that `low` and `high`
    /// code to exactly −1 and +1 (the centre-and-half-range form leaves rounding noise at the ends).
    pub fn to_coded(&self, natural: f64) -> f64 {
        ((natural - self.low) - (self.high - natural)) / (self.high - self.low)
    }

    /// Coded → natural, as the interpolation ((1 − c)·low + (1 + c)·high)/2, which gives exactly
    /// `low` at −1, `high` at +1 and the centre at 0.
    pub fn to_natural(&self, coded: f64) -> f64 {
        0.5 * ((1.0 - coded) * self.low + (1.0 + coded) * self.high)
    }
}

/// Checks that factor names are unique and the count is within `min..=max`.
pub fn check_factors(design: &'static str, factors: &[Factor], min: usize, max: usize) -> Result<()> {
    if factors.len() < min || factors.len() > max {
        return Err(RsmError::FactorCount { design, min, max, got: factors.len() });
    }
    for (i, f) in factors.iter().enumerate() {
        if factors[..i].iter().any(|g| g.name == f.name) {
            return Err(RsmError::Factor { factor: f.name.clone(), reason: "name is used twice".into() });
        }
    }
    Ok(())
}

/// The letter of factor `i` in term names (A, B, C, …), as Design-Expert labels factors.
pub fn letter(i: usize) -> char {
    (b'A' + (i as u8 % 26)) as char
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn paper_table1_levels_code_to_minus_one_zero_one() {
        let f = Factor::new("soil_soil.rolling_friction", 0.01, 0.3).unwrap();
        assert!((f.to_coded(0.01) + 1.0).abs() < 1e-12);
        assert!(f.to_coded(0.155).abs() < 1e-12);
        assert!((f.to_coded(0.3) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn design_limits_map_exactly_both_ways() {
        for (lo, hi) in [(0.01, 0.3), (0.1, 0.6), (0.32, 1.0), (-3.7, 12.9)] {
            let f = Factor::new("x", lo, hi).unwrap();
            assert_eq!(f.to_natural(-1.0), lo);
            assert_eq!(f.to_natural(1.0), hi);
            assert_eq!(f.to_coded(lo), -1.0);
            assert_eq!(f.to_coded(hi), 1.0);
        }
    }

    #[test]
    fn reversed_or_infinite_limits_are_refused_with_the_factor_named() {
        let e = Factor::new("mu", 1.0, 0.5).unwrap_err();
        assert!(e.to_string().contains("mu") && e.to_string().contains("below"), "{e}");
        assert!(Factor::new("mu", f64::NAN, 0.5).is_err());
        assert!(Factor::new(" ", 0.0, 0.5).is_err());
    }

    proptest! {
        #[test]
        fn coded_natural_round_trip(low in -1e3f64..1e3, span in 1e-3f64..1e3, c in -2.0f64..2.0) {
            let f = Factor::new("x", low, low + span).unwrap();
            let back = f.to_coded(f.to_natural(c));
            prop_assert!((back - c).abs() < 1e-9);
        }
    }
}
