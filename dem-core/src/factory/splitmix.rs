//! SplitMix64: the factory's seeded random numbers, the same on every machine.
//!
//! Steele, Lea & Flood, *Fast splittable pseudorandom number generators* (OOPSLA 2014); the
//! 64-bit finaliser is Stafford's "Mix13". Small, fast, and fully specified by its seed, so a
//! factory's output depends only on its inputs, never on the platform or a library version.

use crate::math::Quat;

/// The SplitMix64 generator.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator whose whole stream is fixed by `seed`.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1), from the top 53 bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    /// A standard normal deviate (Box–Muller; one of the pair is used, so the stream position
    /// after a call does not depend on earlier calls).
    pub fn standard_normal(&mut self) -> f64 {
        // 1 − u lies in (0, 1], so the logarithm is finite.
        let u = 1.0 - self.next_f64();
        let v = self.next_f64();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }

    /// A rotation uniform on SO(3) (Haar measure), by Shoemake's method: a unit quaternion uniform
    /// on the 3-sphere from three uniform numbers.
    pub fn rotation(&mut self) -> Quat {
        let (u1, u2, u3) = (self.next_f64(), self.next_f64(), self.next_f64());
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        let (s2, c2) = (std::f64::consts::TAU * u2).sin_cos();
        let (s3, c3) = (std::f64::consts::TAU * u3).sin_cos();
        Quat::new_normalize(nalgebra::Quaternion::new(b * c3, a * s2, a * c2, b * s3))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Mat3, Vec3};

    #[test]
    fn seed_zero_gives_the_published_first_outputs() {
        // Reference values of SplitMix64 from state 0 (as in Vigna's splitmix64.c).
        let mut rng = SplitMix64::new(0);
        assert_eq!(rng.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(rng.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(rng.next_u64(), 0x06C4_5D18_8009_454F);
    }

    #[test]
    fn uniform_numbers_lie_in_the_unit_interval_with_mean_one_half() {
        let mut rng = SplitMix64::new(7);
        let n = 100_000;
        let mut sum = 0.0;
        for _ in 0..n {
            let u = rng.next_f64();
            assert!((0.0..1.0).contains(&u));
            sum += u;
        }
        // Standard error of the mean is 1/√(12 n) ≈ 0.0009; 5 of them.
        assert!((sum / n as f64 - 0.5).abs() < 0.0045);
    }

    #[test]
    fn normal_deviates_have_zero_mean_and_unit_variance() {
        let mut rng = SplitMix64::new(11);
        let n = 100_000;
        let xs: Vec<f64> = (0..n).map(|_| rng.standard_normal()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        // Standard errors: 1/√n ≈ 0.003 for the mean, √(2/n) ≈ 0.0045 for the variance; 5 of them.
        assert!(mean.abs() < 0.016, "{mean}");
        assert!((var - 1.0).abs() < 0.023, "{var}");
    }

    #[test]
    fn rotations_are_uniform_rotated_axes_have_zero_mean_and_isotropic_spread() {
        let mut rng = SplitMix64::new(3);
        let n = 50_000;
        let (mut mean, mut second) = (Vec3::zeros(), Mat3::zeros());
        for _ in 0..n {
            let v = rng.rotation() * Vec3::x();
            mean += v;
            second += v * v.transpose();
        }
        mean /= n as f64;
        second /= n as f64;
        // Each component of a uniform unit vector has variance 1/3: standard error of the mean
        // √(1/(3n)) ≈ 0.0026 and of ⟨vᵢvⱼ⟩ under 0.002; 5 of them.
        assert!(mean.norm() < 0.013 * 3f64.sqrt(), "{mean:?}");
        assert!((second - Mat3::identity() / 3.0).abs().max() < 0.01, "{second:?}");
    }
}
