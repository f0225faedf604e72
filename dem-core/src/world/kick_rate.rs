//! Each body's half-kick factors, divided out once instead of at every kick.
//!
//! A half kick adds `f·(h/m)` to a body's velocity and, for an isotropic body, sets its spin to
//! `L·(1/I)`. Both quotients are the same from step to step while the time step and the bodies
//! stay as they are, and each was a division on the chain from a body's force to its new pose:
//! the opening pass and the gather each waited on two per body. Kept here, each kick reads them
//! instead, with the very same bits (the quotients are computed as the kicks computed them).

use crate::math::Vec3;
use crate::particle::Bodies;

/// One body's factors for the half-kick time `h`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct KickRate {
    /// h/m, s/kg.
    pub linear: f64,
    /// 1/I for an isotropic body (every principal moment I), 1/(kg·m²); zero for a body with
    /// distinct moments, whose spin comes from its orientation.
    pub spin: f64,
}

impl KickRate {
    /// The factors of a body of mass `m` (kg) and principal moments `inertia` (kg·m²).
    pub fn new(h: f64, m: f64, inertia: &Vec3) -> Self {
        let spin = if Bodies::isotropic(inertia) { 1.0 / inertia.x } else { 0.0 };
        KickRate { linear: h / m, spin }
    }

    /// Whether the body is isotropic ([`Bodies::isotropic`]): its spin is `L·spin`.
    #[inline(always)]
    pub fn isotropic(&self) -> bool {
        self.spin != 0.0
    }
}

/// The factors of every body, for the half-kick time they were made for.
#[derive(Clone, Debug, Default)]
pub(super) struct KickRates {
    /// The half-kick time, s; NaN when the factors must be made again.
    h: f64,
    rates: Vec<KickRate>,
    /// Whether each chunk of bodies is all isotropic: the opening pass picks its loop by it,
    /// and asking its bodies' rates in a loop of their own before its kicks took 8 % of the
    /// pass's samples (80,000 spheres, one thread), the wait on the first touch of each line.
    isotropic_chunks: Vec<bool>,
}

impl KickRates {
    /// Marks the factors stale: the bodies were added, removed or reordered.
    pub fn invalidate(&mut self) {
        self.h = f64::NAN;
    }

    /// The factors for half-kick time `h`, and whether each chunk of `chunk` bodies is all
    /// isotropic; made again if `h` or the number of bodies changed or they were marked stale.
    pub fn get(&mut self, h: f64, bodies: &Bodies, chunk: usize) -> (&[KickRate], &[bool]) {
        if self.h != h
            || self.rates.len() != bodies.len()
            || self.isotropic_chunks.len() != bodies.len().div_ceil(chunk)
        {
            self.rates.clear();
            self.rates.extend(bodies.mass.iter().zip(&bodies.inertia).map(|(&m, i)| KickRate::new(h, m, i)));
            self.isotropic_chunks = self.rates.chunks(chunk).map(|c| c.iter().all(KickRate::isotropic)).collect();
            self.h = h;
        }
        (&self.rates, &self.isotropic_chunks)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rate_holds_the_quotients_the_kick_divided_out() {
        let (h, m) = (0.5e-5, 3.3e-4);
        let r = KickRate::new(h, m, &Vec3::repeat(2.7e-10));
        assert_eq!(r.linear.to_bits(), (h / m).to_bits());
        assert_eq!(r.spin.to_bits(), (1.0 / 2.7e-10f64).to_bits());
        assert!(r.isotropic());
        let clump = KickRate::new(h, m, &Vec3::new(1e-10, 2e-10, 2e-10));
        assert!(!clump.isotropic());
    }
}
