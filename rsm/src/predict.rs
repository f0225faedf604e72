//! A fitted model as the optimiser sees it: predictions with confidence and prediction intervals.

use crate::coefficients::t_quantile;
use crate::fit::Fit;
use crate::optimize::{Intervals, Predictor};

impl Predictor for Fit {
    fn n_factors(&self) -> usize {
        self.data.k()
    }

    fn predict(&self, coded: &[f64]) -> f64 {
        Fit::predict(self, coded)
    }

    /// CI for the mean: ŷ ± t·√(MSE·xᵀ(XᵀX)⁻¹x); PI for one new run: ŷ ± t·√(MSE·(1 + xᵀ(XᵀX)⁻¹x)).
    fn intervals(&self, coded: &[f64], level: f64) -> Intervals {
        let y = Fit::predict(self, coded);
        let v = self.variance_factor(coded);
        let t = t_quantile(level, self.df_resid);
        let mse = self.mse();
        let ci = t * (mse * v).sqrt();
        let pi = t * (mse * (1.0 + v)).sqrt();
        Intervals { ci_low: y - ci, ci_high: y + ci, pi_low: y - pi, pi_high: y + pi }
    }
}

#[cfg(test)]
mod tests {
    use crate::Factor;
    use crate::fit::{FitData, fit};
    use crate::model::ModelKind;
    use crate::optimize::Predictor;

    /// For a straight line the textbook intervals are ŷ ± t·s·√(1/n + (x − x̄)²/Sxx) and, for a new
    /// observation, ŷ ± t·s·√(1 + 1/n + (x − x̄)²/Sxx).
    #[test]
    fn intervals_match_the_textbook_formulas_for_a_line_in_two_factors() {
        // Two orthogonal factors at ±1 with a centre run; y = 3 + 2a − b + noise.
        let pts = [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0), (0.0, 0.0), (0.0, 0.0)];
        let noise = [0.1, -0.2, 0.05, 0.15, -0.1, 0.0];
        let natural: Vec<Vec<f64>> = pts.iter().map(|(a, b)| vec![*a, *b]).collect();
        let y: Vec<f64> = pts.iter().zip(noise).map(|((a, b), e)| 3.0 + 2.0 * a - b + e).collect();
        let factors = vec![Factor::new("a", -1.0, 1.0).unwrap(), Factor::new("b", -1.0, 1.0).unwrap()];
        let data = FitData::new("y", factors, &natural, y).unwrap();
        let f = fit(&data, &ModelKind::Linear).unwrap();
        let x = [0.5, 0.25];
        let iv = f.intervals(&x, 0.95);
        let s = f.mse().sqrt();
        // Orthogonal columns: Var factor = 1/n + a²/Σa² + b²/Σb² = 1/6 + 0.25/4 + 0.0625/4.
        let v: f64 = 1.0 / 6.0 + 0.25 / 4.0 + 0.0625 / 4.0;
        let t = 3.182_446_305_284_263; // t(0.975, 3)
        let yhat = f.predict(&x);
        assert!((iv.ci_high - yhat - t * s * v.sqrt()).abs() < 1e-9);
        assert!((iv.pi_high - yhat - t * s * (1.0 + v).sqrt()).abs() < 1e-9);
    }
}
