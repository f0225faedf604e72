//! Particle size distributions: the scale factor applied to a template's radii and offsets.

use super::FactoryError;
use super::splitmix::SplitMix64;

/// How big each created particle is, as a scale factor multiplying the template's sphere radii
/// and offsets (EDEM's "scale" size distributions). Volume and mass grow as scale³.
#[derive(Debug, Clone, PartialEq)]
pub enum SizeDistribution {
    /// Every particle at this scale.
    Fixed(f64),
    /// Scale uniform in [min, max].
    Uniform {
        /// Smallest scale.
        min: f64,
        /// Largest scale.
        max: f64,
    },
    /// Scale normal with this mean and standard deviation, truncated at ±3 sd (redrawn beyond);
    /// mean − 3 sd must be > 0.
    Normal {
        /// Mean scale.
        mean: f64,
        /// Standard deviation of the scale.
        sd: f64,
    },
    /// Listed scales drawn with probability proportional to their weight (a number fraction: how
    /// many particles, not how much mass). Weights ≥ 0, at least one > 0.
    Discrete(Vec<(f64, f64)>),
}

/// Normal scales beyond this many standard deviations are redrawn.
const NORMAL_TRUNCATION: f64 = 3.0;

impl SizeDistribution {
    /// Refuses scales that are not finite and > 0, inverted ranges, and bad weights.
    pub fn validate(&self) -> Result<(), FactoryError> {
        let positive = |s: f64| s.is_finite() && s > 0.0;
        let fail = |msg: String| Err(FactoryError::InvalidSize(msg));
        match self {
            Self::Fixed(s) if !positive(*s) => fail(format!("scale {s} must be finite and > 0")),
            Self::Uniform { min, max } if !(positive(*min) && max.is_finite() && max >= min) => {
                fail(format!("uniform scale needs 0 < min ≤ max, got {min}..{max}"))
            }
            Self::Normal { mean, sd } if !(sd.is_finite() && *sd >= 0.0 && positive(mean - NORMAL_TRUNCATION * sd)) => {
                fail(format!("normal scale needs sd ≥ 0 and mean − 3 sd > 0, got mean {mean}, sd {sd}"))
            }
            Self::Discrete(entries) => {
                if let Some((s, w)) = entries.iter().find(|(s, w)| !(positive(*s) && w.is_finite() && *w >= 0.0)) {
                    return fail(format!("discrete entry (scale {s}, weight {w}) needs scale > 0 and weight ≥ 0"));
                }
                if entries.iter().map(|(_, w)| w).sum::<f64>() <= 0.0 {
                    return fail("discrete weights must have a positive sum".into());
                }
                Ok(())
            }
            _ => Ok(()),
        }
    }

    /// The smallest scale the distribution can give.
    pub fn min_scale(&self) -> f64 {
        match self {
            Self::Fixed(s) => *s,
            Self::Uniform { min, .. } => *min,
            Self::Normal { mean, sd } => mean - NORMAL_TRUNCATION * sd,
            Self::Discrete(entries) => {
                entries.iter().filter(|(_, w)| *w > 0.0).map(|(s, _)| *s).fold(f64::INFINITY, f64::min)
            }
        }
    }

    /// The largest scale the distribution can give.
    pub fn max_scale(&self) -> f64 {
        match self {
            Self::Fixed(s) => *s,
            Self::Uniform { max, .. } => *max,
            Self::Normal { mean, sd } => mean + NORMAL_TRUNCATION * sd,
            Self::Discrete(entries) => entries.iter().filter(|(_, w)| *w > 0.0).map(|(s, _)| *s).fold(0.0, f64::max),
        }
    }

    /// One scale. The distribution must have passed [`validate`](Self::validate).
    pub fn sample(&self, rng: &mut SplitMix64) -> f64 {
        match self {
            Self::Fixed(s) => *s,
            Self::Uniform { min, max } => rng.uniform(*min, *max),
            Self::Normal { mean, sd } => loop {
                let z = rng.standard_normal();
                if z.abs() <= NORMAL_TRUNCATION {
                    break mean + sd * z;
                }
            },
            Self::Discrete(entries) => {
                let total: f64 = entries.iter().map(|(_, w)| w).sum();
                let mut pick = rng.next_f64() * total;
                for (s, w) in entries {
                    if pick < *w {
                        return *s;
                    }
                    pick -= w;
                }
                // Rounding can leave `pick` just above the last weight; the last positive entry.
                entries.iter().rev().find(|(_, w)| *w > 0.0).map(|(s, _)| *s).unwrap_or(1.0)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_scales_stay_within_three_sd() {
        let d = SizeDistribution::Normal { mean: 1.0, sd: 0.1 };
        d.validate().unwrap();
        let mut rng = SplitMix64::new(1);
        let xs: Vec<f64> = (0..20_000).map(|_| d.sample(&mut rng)).collect();
        assert!(xs.iter().all(|x| (0.7..=1.3).contains(x)));
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        // Standard error 0.1/√20000 ≈ 0.0007; 5 of them.
        assert!((mean - 1.0).abs() < 0.0035);
        assert_eq!((d.min_scale(), d.max_scale()), (0.7, 1.3));
    }

    #[test]
    fn discrete_draws_only_listed_scales_in_proportion() {
        let d = SizeDistribution::Discrete(vec![(0.8, 1.0), (1.0, 0.0), (1.2, 3.0)]);
        d.validate().unwrap();
        let mut rng = SplitMix64::new(2);
        let n = 40_000;
        let big = (0..n).filter(|_| d.sample(&mut rng) == 1.2).count();
        // P = 3/4; binomial standard error 0.0022, 5 of them. Weight 0 is never drawn.
        assert!((big as f64 / n as f64 - 0.75).abs() < 0.011);
        assert_eq!((d.min_scale(), d.max_scale()), (0.8, 1.2));
    }

    #[test]
    fn uniform_scales_stay_in_range() {
        let d = SizeDistribution::Uniform { min: 0.9, max: 1.1 };
        let mut rng = SplitMix64::new(4);
        assert!((0..1000).map(|_| d.sample(&mut rng)).all(|s| (0.9..=1.1).contains(&s)));
    }

    #[test]
    fn bad_distributions_are_refused() {
        for d in [
            SizeDistribution::Fixed(0.0),
            SizeDistribution::Uniform { min: 1.2, max: 1.0 },
            SizeDistribution::Normal { mean: 1.0, sd: 0.4 },
            SizeDistribution::Discrete(vec![(1.0, 0.0)]),
            SizeDistribution::Discrete(vec![(1.0, 1.0), (-1.0, 1.0)]),
        ] {
            assert!(matches!(d.validate(), Err(FactoryError::InvalidSize(_))), "{d:?}");
        }
    }
}
