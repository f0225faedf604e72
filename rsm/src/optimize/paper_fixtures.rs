//! Test fixtures: the seed paper's fitted equations (Eq. 13, repose angle; Eq. 14, sliding angle on
//! Q235 steel) as predictors in coded units, with the factors of its Tables 1 and 2.
//!
//! The intervals have a constant width: the optimiser tests need predictions, not leverage. The
//! half-widths are those at the design centre, t · s · √(1/5) for the mean and t · s · √(1 + 1/5) for
//! one run (five centre points), with s² = (Cor Total − Model SS) / residual df from Table 5.

use super::{Intervals, Predictor};
use crate::factor::Factor;

/// A full quadratic in coded units with constant-width intervals.
#[derive(Debug, Clone)]
pub(crate) struct Quadratic {
    intercept: f64,
    linear: Vec<f64>,
    /// (i, j, coefficient of x_i x_j), i < j.
    interactions: Vec<(usize, usize, f64)>,
    squares: Vec<f64>,
    ci_half: f64,
    pi_half: f64,
}

impl Quadratic {
    pub(crate) fn new(
        intercept: f64,
        linear: Vec<f64>,
        interactions: Vec<(usize, usize, f64)>,
        squares: Vec<f64>,
        ci_half: f64,
        pi_half: f64,
    ) -> Self {
        Quadratic { intercept, linear, interactions, squares, ci_half, pi_half }
    }
}

impl Predictor for Quadratic {
    fn n_factors(&self) -> usize {
        self.linear.len()
    }

    fn predict(&self, x: &[f64]) -> f64 {
        let mut y = self.intercept;
        for (i, (&b, &bb)) in self.linear.iter().zip(&self.squares).enumerate() {
            y += b * x[i] + bb * x[i] * x[i];
        }
        for &(i, j, b) in &self.interactions {
            y += b * x[i] * x[j];
        }
        y
    }

    fn intervals(&self, x: &[f64], _level: f64) -> Intervals {
        let y = self.predict(x);
        Intervals {
            ci_low: y - self.ci_half,
            ci_high: y + self.ci_half,
            pi_low: y - self.pi_half,
            pi_high: y + self.pi_half,
        }
    }
}

/// Eq. 13: repose angle Y1 (°) in the coded X1..X4. Residual MS (1005.82 − 832.42)/14 = 12.39,
/// t(0.975, 14) = 2.145.
pub(crate) fn eq13() -> Quadratic {
    let s = ((1005.82 - 832.42) / 14.0f64).sqrt();
    Quadratic::new(
        45.48,
        vec![0.7508, -0.8075, 4.72, -1.25],
        vec![(0, 1, 1.65), (0, 2, -0.06), (0, 3, 2.29), (1, 2, 1.13), (1, 3, 0.7725), (2, 3, -2.69)],
        vec![5.34, 1.92, -5.12, -0.0767],
        2.145 * s * 0.2f64.sqrt(),
        2.145 * s * 1.2f64.sqrt(),
    )
}

/// Table 1: the soil–soil factors X1..X4.
pub(crate) fn eq13_factors() -> Vec<Factor> {
    vec![
        Factor::new("soil_soil.surface_energy", 0.1, 0.3).unwrap(),
        Factor::new("soil_soil.static_friction", 0.32, 1.0).unwrap(),
        Factor::new("soil_soil.rolling_friction", 0.01, 0.3).unwrap(),
        Factor::new("soil_soil.restitution", 0.1, 0.5).unwrap(),
    ]
}

/// Eq. 14: sliding angle Y2 (°) on Q235 steel in the coded r1..r3. Residual MS
/// (1164.26 − 1163.83)/7 = 0.0614, t(0.975, 7) = 2.365.
pub(crate) fn eq14() -> Quadratic {
    let s = ((1164.26 - 1163.83) / 7.0f64).sqrt();
    Quadratic::new(
        20.76,
        vec![12.04, -0.1375, -0.05],
        vec![(0, 1, 0.15), (0, 2, 0.275), (1, 2, -0.025)],
        vec![-0.955, -0.005, 0.27],
        2.365 * s * 0.2f64.sqrt(),
        2.365 * s * 1.2f64.sqrt(),
    )
}

/// Table 2: the soil–Q235 steel factors r1..r3.
pub(crate) fn eq14_factors() -> Vec<Factor> {
    vec![
        Factor::new("soil_steel.static_friction", 0.1, 0.6).unwrap(),
        Factor::new("soil_steel.rolling_friction", 0.02, 0.4).unwrap(),
        Factor::new("soil_steel.restitution", 0.1, 0.5).unwrap(),
    ]
}

#[test]
fn paper_equations_reproduce_the_centre_runs_and_table6_predictions() {
    // Centre runs of Tables 3 and 4 average 45.48 and 20.76, the intercepts.
    assert_eq!(eq13().predict(&[0.0; 4]), 45.48);
    assert_eq!(eq14().predict(&[0.0; 3]), 20.76);
    // Table 6 in coded units predicts 35.45° and 31.50°: close to the measured 35.5° and 31.5°.
    let soil: Vec<f64> = eq13_factors().iter().zip([0.2, 0.596, 0.01, 0.207]).map(|(f, v)| f.to_coded(v)).collect();
    let steel: Vec<f64> = eq14_factors().iter().zip([0.589, 0.146, 0.369]).map(|(f, v)| f.to_coded(v)).collect();
    assert!((eq13().predict(&soil) - 35.45).abs() < 0.01, "{}", eq13().predict(&soil));
    assert!((eq14().predict(&steel) - 31.50).abs() < 0.01, "{}", eq14().predict(&steel));
}
