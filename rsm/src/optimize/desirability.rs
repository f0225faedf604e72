//! Derringer–Suich desirability functions (Derringer & Suich 1980, *Journal of Quality Technology*
//! 12:214–219), in the form Design-Expert's numerical optimisation uses.
//!
//! Each response gets an individual desirability `d ∈ [0, 1]` from its goal, its acceptable limits
//! `[L, U]` and its weights; the overall desirability is the importance-weighted geometric mean
//! `D = (Π d_i^{r_i})^{1/Σ r_i}`, so one unacceptable response (d = 0) makes the whole point
//! unacceptable.

use crate::error::{Result, RsmError};
use serde::{Deserialize, Serialize};

/// What a response should do inside its acceptable limits `[lower, upper]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "goal", rename_all = "snake_case")]
pub enum Goal {
    /// Hit `target` (for a calibration, the measured value): d rises from 0 at `lower` to 1 at the
    /// target and falls back to 0 at `upper`.
    Target { target: f64 },
    /// As small as possible: d = 1 at or below `lower`, falling to 0 at `upper`.
    Minimize,
    /// As large as possible: d = 0 at or below `lower`, rising to 1 at `upper`.
    Maximize,
    /// Anywhere inside the limits: d = 1 inside, 0 outside.
    InRange,
}

/// The goal for one response, as entered on Design-Expert's optimisation criteria page.
///
/// In JSON the goal's fields sit beside the limits:
/// `{"name": "repose_angle", "goal": "target", "target": 35.5, "lower": 34.46, "upper": 55, …}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResponseGoal {
    /// Response name, used in messages and in the solutions.
    pub name: String,
    /// What the response should do.
    #[serde(flatten)]
    pub goal: Goal,
    /// Lower acceptable limit L, in response units.
    pub lower: f64,
    /// Upper acceptable limit U, in response units.
    pub upper: f64,
    /// Exponent of the ramp below the goal (L to T for a target, L to U for maximise), in
    /// [0.1, 10]. 1 (the default) is a straight ramp; above 1 d stays low until close to the goal.
    #[serde(default = "default_weight")]
    pub weight_lower: f64,
    /// Exponent of the ramp above the goal (T to U for a target, L to U for minimise), in [0.1, 10].
    #[serde(default = "default_weight")]
    pub weight_upper: f64,
    /// Importance r in 1..=5 (Design-Expert's "+" to "+++++"); 3, the default, weighs all responses
    /// equally, whatever the common value.
    #[serde(default = "default_importance")]
    pub importance: u8,
    /// In response units: a target counts as met within ±tolerance. Used only by the solution set.
    /// The default 0 asks for the target itself (to numerical precision); a calibration usually sets
    /// the measurement's own uncertainty here, for example 0.5° for a repose angle.
    #[serde(default)]
    pub tolerance: f64,
}

fn default_weight() -> f64 {
    1.0
}

fn default_importance() -> u8 {
    3
}

impl ResponseGoal {
    fn with_goal(name: impl Into<String>, goal: Goal, lower: f64, upper: f64) -> Self {
        ResponseGoal {
            name: name.into(),
            goal,
            lower,
            upper,
            weight_lower: default_weight(),
            weight_upper: default_weight(),
            importance: default_importance(),
            tolerance: 0.0,
        }
    }

    /// Hit `target` within the acceptable limits `[lower, upper]`; default weights, importance and
    /// tolerance.
    pub fn target(name: impl Into<String>, target: f64, lower: f64, upper: f64) -> Self {
        Self::with_goal(name, Goal::Target { target }, lower, upper)
    }

    /// Maximise between `lower` (d = 0) and `upper` (d = 1).
    pub fn maximize(name: impl Into<String>, lower: f64, upper: f64) -> Self {
        Self::with_goal(name, Goal::Maximize, lower, upper)
    }

    /// Minimise between `lower` (d = 1) and `upper` (d = 0).
    pub fn minimize(name: impl Into<String>, lower: f64, upper: f64) -> Self {
        Self::with_goal(name, Goal::Minimize, lower, upper)
    }

    /// Keep the response inside `[lower, upper]`.
    pub fn in_range(name: impl Into<String>, lower: f64, upper: f64) -> Self {
        Self::with_goal(name, Goal::InRange, lower, upper)
    }

    /// The same goal with a tolerance (response units) for the solution set.
    pub fn with_tolerance(mut self, tolerance: f64) -> Self {
        self.tolerance = tolerance;
        self
    }

    /// The same goal with another importance (1..=5).
    pub fn with_importance(mut self, importance: u8) -> Self {
        self.importance = importance;
        self
    }

    /// The same goal with other ramp exponents.
    pub fn with_weights(mut self, weight_lower: f64, weight_upper: f64) -> Self {
        self.weight_lower = weight_lower;
        self.weight_upper = weight_upper;
        self
    }

    /// Checks the goal; each error names the response and the field.
    pub fn validate(&self) -> Result<()> {
        if self.name.trim().is_empty() {
            return Err(RsmError::invalid("response name", "is empty"));
        }
        let field = |f: &str| format!("response {}: {f}", self.name);
        for (f, v) in [
            ("lower", self.lower),
            ("upper", self.upper),
            ("weight_lower", self.weight_lower),
            ("weight_upper", self.weight_upper),
            ("tolerance", self.tolerance),
        ] {
            if !v.is_finite() {
                return Err(RsmError::invalid(field(f), format!("must be finite, got {v}")));
            }
        }
        if self.lower >= self.upper {
            return Err(RsmError::invalid(
                field("lower"),
                format!("must be below upper ({}), got {}", self.upper, self.lower),
            ));
        }
        if let Goal::Target { target } = self.goal {
            if !target.is_finite() {
                return Err(RsmError::invalid(field("target"), format!("must be finite, got {target}")));
            }
            if target < self.lower || target > self.upper {
                return Err(RsmError::invalid(
                    field("target"),
                    format!("must lie inside [lower, upper] = [{}, {}], got {target}", self.lower, self.upper),
                ));
            }
        }
        for (f, w) in [("weight_lower", self.weight_lower), ("weight_upper", self.weight_upper)] {
            if !(0.1..=10.0).contains(&w) {
                return Err(RsmError::invalid(field(f), format!("must be within 0.1–10, got {w}")));
            }
        }
        if !(1..=5).contains(&self.importance) {
            return Err(RsmError::invalid(field("importance"), format!("must be 1 to 5, got {}", self.importance)));
        }
        if self.tolerance < 0.0 {
            return Err(RsmError::invalid(field("tolerance"), format!("must not be negative, got {}", self.tolerance)));
        }
        Ok(())
    }

    /// Individual desirability of a predicted value `y`, as Design-Expert defines it.
    ///
    /// Maximise uses `weight_lower` (its ramp lies below the goal), minimise uses `weight_upper`.
    /// A non-finite prediction is undesirable (0).
    pub fn desirability(&self, y: f64) -> f64 {
        if !y.is_finite() {
            return 0.0;
        }
        let (l, u) = (self.lower, self.upper);
        match self.goal {
            Goal::Maximize => {
                if y <= l {
                    0.0
                } else if y >= u {
                    1.0
                } else {
                    ((y - l) / (u - l)).powf(self.weight_lower)
                }
            }
            Goal::Minimize => {
                if y >= u {
                    0.0
                } else if y <= l {
                    1.0
                } else {
                    ((u - y) / (u - l)).powf(self.weight_upper)
                }
            }
            Goal::Target { target: t } => {
                if y < l || y > u {
                    0.0
                } else if y <= t {
                    // A target on the lower limit has no lower ramp: y = L = T is the goal itself.
                    if t > l { ((y - l) / (t - l)).powf(self.weight_lower) } else { 1.0 }
                } else if u > t {
                    ((u - y) / (u - t)).powf(self.weight_upper)
                } else {
                    1.0
                }
            }
            Goal::InRange => {
                if (l..=u).contains(&y) {
                    1.0
                } else {
                    0.0
                }
            }
        }
    }

    /// How far `y` lies outside the values where d can be positive, in units of the acceptable width
    /// `U − L`; 0 wherever d > 0.
    ///
    /// This is what makes the search objective slope where D is flat at zero: a start far from the
    /// target still sees which way the target lies.
    pub fn shortfall(&self, y: f64) -> f64 {
        if !y.is_finite() {
            return f64::INFINITY;
        }
        let (l, u) = (self.lower, self.upper);
        let distance = match self.goal {
            Goal::Maximize => (l - y).max(0.0),
            Goal::Minimize => (y - u).max(0.0),
            Goal::Target { .. } | Goal::InRange => (l - y).max(0.0) + (y - u).max(0.0),
        };
        distance / (u - l)
    }

    /// The values at which this response meets its goal for the solution set: within ±tolerance of
    /// a target (and inside the limits), inside the limits for in-range; `None` for maximise and
    /// minimise, which are judged through the overall desirability instead.
    pub fn met_interval(&self) -> Option<(f64, f64)> {
        match self.goal {
            Goal::Target { target } => {
                Some(((target - self.tolerance).max(self.lower), (target + self.tolerance).min(self.upper)))
            }
            Goal::InRange => Some((self.lower, self.upper)),
            Goal::Maximize | Goal::Minimize => None,
        }
    }

    /// The goal in words, for messages: "target 35.5 ± 0.5", "maximise (20–30)".
    pub fn describe(&self) -> String {
        match self.goal {
            Goal::Target { target } if self.tolerance > 0.0 => {
                format!("target {target} ± {}", self.tolerance)
            }
            Goal::Target { target } => format!("target {target}"),
            Goal::Maximize => format!("maximise ({}–{})", self.lower, self.upper),
            Goal::Minimize => format!("minimise ({}–{})", self.lower, self.upper),
            Goal::InRange => format!("in range {}–{}", self.lower, self.upper),
        }
    }
}

/// The overall desirability D = (Π d_i^{r_i})^{1/Σ r_i} of individual desirabilities `d_i` with
/// importances `r_i`.
///
/// Computed through logarithms so that five responses of importance 5 with small d do not
/// underflow; any d = 0 gives D = 0. An empty list gives 1, the empty product.
pub fn overall_desirability(terms: &[(f64, u8)]) -> f64 {
    let mut overall = Overall::default();
    for &(d, r) in terms {
        overall.add(d, r);
    }
    overall.value()
}

/// Accumulates the overall desirability one response at a time, so the search evaluates D without
/// allocating.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Overall {
    log_sum: f64,
    importance_sum: f64,
    any_zero: bool,
}

impl Overall {
    pub(crate) fn add(&mut self, d: f64, importance: u8) {
        let r = f64::from(importance);
        self.importance_sum += r;
        if d > 0.0 {
            self.log_sum += r * d.min(1.0).ln();
        } else {
            self.any_zero = true;
        }
    }

    pub(crate) fn value(&self) -> f64 {
        if self.any_zero {
            0.0
        } else if self.importance_sum == 0.0 {
            1.0
        } else {
            (self.log_sum / self.importance_sum).exp()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    // Hand values are exact in decimal, so 1e-12 only absorbs the powf round-off.
    const EPS: f64 = 1e-12;

    #[test]
    fn maximize_ramps_from_lower_to_upper_with_its_weight() {
        let g = ResponseGoal::maximize("y", 10.0, 20.0);
        assert_eq!(g.desirability(5.0), 0.0);
        assert_eq!(g.desirability(10.0), 0.0);
        assert_relative_eq!(g.desirability(12.5), 0.25, epsilon = EPS);
        assert_eq!(g.desirability(20.0), 1.0);
        assert_eq!(g.desirability(30.0), 1.0);
        let g = g.with_weights(2.0, 1.0);
        assert_relative_eq!(g.desirability(15.0), 0.25, epsilon = EPS);
    }

    #[test]
    fn minimize_ramps_from_upper_to_lower_with_its_weight() {
        let g = ResponseGoal::minimize("y", 10.0, 20.0);
        assert_eq!(g.desirability(5.0), 1.0);
        assert_relative_eq!(g.desirability(12.5), 0.75, epsilon = EPS);
        assert_eq!(g.desirability(20.0), 0.0);
        assert_eq!(g.desirability(25.0), 0.0);
        let g = g.with_weights(1.0, 0.5);
        assert_relative_eq!(g.desirability(19.0), 0.1f64.sqrt(), epsilon = EPS);
    }

    #[test]
    fn target_has_two_ramps_with_their_own_weights_and_zero_outside_limits() {
        // Eq. 13's repose angle: target 35.5 inside the data range 34.46–55.
        let g = ResponseGoal::target("repose", 35.5, 34.46, 55.0);
        assert_eq!(g.desirability(34.0), 0.0);
        assert_relative_eq!(g.desirability(34.98), 0.5, epsilon = EPS);
        assert_eq!(g.desirability(35.5), 1.0);
        assert_relative_eq!(g.desirability(45.25), 0.5, epsilon = EPS);
        assert_eq!(g.desirability(56.0), 0.0);
        let g = ResponseGoal::target("y", 10.0, 0.0, 20.0).with_weights(2.0, 0.5);
        assert_relative_eq!(g.desirability(5.0), 0.25, epsilon = EPS);
        assert_relative_eq!(g.desirability(15.0), 0.5f64.sqrt(), epsilon = EPS);
    }

    #[test]
    fn target_on_a_limit_has_no_ramp_on_that_side() {
        let g = ResponseGoal::target("y", 0.0, 0.0, 10.0);
        assert_eq!(g.desirability(0.0), 1.0);
        assert_relative_eq!(g.desirability(5.0), 0.5, epsilon = EPS);
        let g = ResponseGoal::target("y", 10.0, 0.0, 10.0);
        assert_eq!(g.desirability(10.0), 1.0);
        assert_relative_eq!(g.desirability(2.5), 0.25, epsilon = EPS);
    }

    #[test]
    fn in_range_is_one_inside_and_zero_outside() {
        let g = ResponseGoal::in_range("y", 1.0, 2.0);
        assert_eq!(g.desirability(0.99), 0.0);
        assert_eq!(g.desirability(1.0), 1.0);
        assert_eq!(g.desirability(1.5), 1.0);
        assert_eq!(g.desirability(2.0), 1.0);
        assert_eq!(g.desirability(2.01), 0.0);
        assert_eq!(g.desirability(f64::NAN), 0.0);
    }

    #[test]
    fn overall_is_the_importance_weighted_geometric_mean() {
        // (0.5^1 · 0.8^3)^(1/4) = (0.256)^(1/4).
        assert_relative_eq!(overall_desirability(&[(0.5, 1), (0.8, 3)]), 0.256f64.powf(0.25), epsilon = EPS);
        // Equal importances: the plain geometric mean, whatever the common value.
        assert_relative_eq!(overall_desirability(&[(0.25, 3), (1.0, 3)]), 0.5, epsilon = EPS);
        assert_relative_eq!(overall_desirability(&[(0.25, 5), (1.0, 5)]), 0.5, epsilon = EPS);
        assert_eq!(overall_desirability(&[(0.9, 3), (0.0, 1)]), 0.0);
        assert_eq!(overall_desirability(&[]), 1.0);
    }

    #[test]
    fn shortfall_is_zero_where_d_can_be_positive_and_grows_outside() {
        let g = ResponseGoal::target("y", 15.0, 10.0, 20.0);
        assert_eq!(g.shortfall(12.0), 0.0);
        assert_relative_eq!(g.shortfall(5.0), 0.5, epsilon = EPS);
        assert_relative_eq!(g.shortfall(30.0), 1.0, epsilon = EPS);
        assert_relative_eq!(ResponseGoal::maximize("y", 10.0, 20.0).shortfall(8.0), 0.2, epsilon = EPS);
        assert_eq!(ResponseGoal::maximize("y", 10.0, 20.0).shortfall(30.0), 0.0);
        assert_relative_eq!(ResponseGoal::minimize("y", 10.0, 20.0).shortfall(22.0), 0.2, epsilon = EPS);
    }

    #[test]
    fn met_interval_clips_the_tolerance_to_the_limits() {
        let g = ResponseGoal::target("y", 35.5, 34.46, 55.0).with_tolerance(2.0);
        assert_eq!(g.met_interval(), Some((34.46, 37.5)));
        assert_eq!(ResponseGoal::in_range("y", 1.0, 2.0).met_interval(), Some((1.0, 2.0)));
        assert_eq!(ResponseGoal::maximize("y", 1.0, 2.0).met_interval(), None);
    }

    #[test]
    fn validation_names_the_response_and_the_field() {
        let cases = [
            (ResponseGoal::target("slide", 31.5, 32.3, 7.4), "lower"),
            (ResponseGoal::target("slide", 40.0, 7.4, 32.3), "target"),
            (ResponseGoal::target("slide", 31.5, 7.4, 32.3).with_weights(20.0, 1.0), "weight_lower"),
            (ResponseGoal::target("slide", 31.5, 7.4, 32.3).with_weights(1.0, 0.05), "weight_upper"),
            (ResponseGoal::target("slide", 31.5, 7.4, 32.3).with_importance(0), "importance"),
            (ResponseGoal::target("slide", 31.5, 7.4, 32.3).with_importance(6), "importance"),
            (ResponseGoal::target("slide", 31.5, 7.4, 32.3).with_tolerance(-1.0), "tolerance"),
            (ResponseGoal::target("slide", 31.5, 7.4, f64::INFINITY), "upper"),
            (ResponseGoal::target("slide", f64::NAN, 7.4, 32.3), "target"),
        ];
        for (goal, field) in cases {
            let e = goal.validate().unwrap_err().to_string();
            assert!(e.contains("response slide") && e.contains(field), "{field}: {e}");
        }
        assert!(ResponseGoal::target(" ", 1.0, 0.0, 2.0).validate().is_err());
        assert!(ResponseGoal::target("slide", 31.5, 7.4, 32.3).validate().is_ok());
    }

    proptest! {
        #[test]
        fn every_goal_gives_desirability_in_unit_interval(
            y in -100.0f64..100.0, l in -50.0f64..50.0, w in 1e-3f64..50.0, t in 0.0f64..1.0,
            wl in 0.1f64..10.0, wu in 0.1f64..10.0,
        ) {
            let u = l + w;
            for g in [
                ResponseGoal::target("y", l + t * w, l, u),
                ResponseGoal::maximize("y", l, u),
                ResponseGoal::minimize("y", l, u),
                ResponseGoal::in_range("y", l, u),
            ] {
                let d = g.with_weights(wl, wu).desirability(y);
                prop_assert!((0.0..=1.0).contains(&d));
            }
        }
    }
}
