//! Particle factories: fill a region with non-overlapping clumps, as an EDEM factory does.
//!
//! # Method: random sequential addition
//!
//! Each attempt picks a template (see below), draws a scale from the size distribution, a
//! rotation uniform on SO(3) and a centre-of-mass position uniform in the region shrunk by the
//! clump's inner margin (no position where the clump could fit is lost, see
//! [`ClumpTemplate::inner_margin`]). The clump is accepted when every sphere lies wholly inside
//! the region and overlaps no sphere already there: earlier particles of this factory and the
//! `existing` obstacles (a cell hash makes each check constant time). Placed particles never move,
//! so the packing reached is that of random sequential addition (jamming near 0.38 for spheres), far
//! below a poured bed; let gravity settle them.
//!
//! # Template choice: deterministic, by mass deficit
//!
//! Each attempt takes the template whose produced mass is furthest below its share, i.e. the
//! smallest (mass produced with it) / (its mass fraction), ties to the first in the mix. The mass
//! of each template then stays within about one particle's mass of its share of the total at every
//! step, where drawing templates at random would leave an error growing as √N particles. A
//! template that does not fit is retried (with a new scale, orientation and position) until it
//! does or attempts run out, so the produced mix is always the mix asked for.
//!
//! # Determinism
//!
//! One [`SplitMix64`] stream seeded by `seed` drives everything, in a fixed order; the output is
//! the same on every machine, and a different seed gives different positions.
//!
//! ```
//! use dem_core::clump::ShapeMix;
//! use dem_core::factory::{Factory, Region, SizeDistribution, Target};
//! use dem_core::math::Vec3;
//!
//! // The paper's soil clumps (1 mm spheres, density 1061.4 kg/m³) in a 2 cm box.
//! let region = Region::Box { min: Vec3::zeros(), max: Vec3::repeat(0.02) };
//! let mix = ShapeMix::paper_soil(1e-3)?;
//! let factory = Factory::new(region, mix, SizeDistribution::Fixed(1.0), Target::Count(100), 1061.4).with_seed(7);
//! let particles = factory.generate()?;
//! assert_eq!(particles.len(), 100);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod cell_hash;
mod error;
mod placed;
mod region;
mod size;
mod splitmix;

pub use error::{FactoryError, Progress};
pub use placed::{Placed, world_spheres};
pub use region::Region;
pub use size::SizeDistribution;
pub use splitmix::SplitMix64;

#[cfg(test)]
mod tests;

use crate::clump::{ClumpError, ClumpTemplate, ShapeMix};
use crate::math::Vec3;
use cell_hash::SphereHash;

/// When a factory stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// After this many particles.
    Count(usize),
    /// As soon as the total mass reaches this many kg (the paper's factory made 0.7 kg): the total
    /// ends in [target, target + the last particle's mass).
    Mass(f64),
}

/// Attempts a factory makes by default before giving up: enough for a million-particle fill at
/// low packing, and a bound on the time spent on an impossible one.
pub const DEFAULT_MAX_ATTEMPTS: u64 = 10_000_000;

/// Settings for one fill of a region.
#[derive(Debug, Clone, PartialEq)]
pub struct Factory {
    /// Where particles are created; every sphere lies wholly inside.
    pub region: Region,
    /// Which clumps, by mass fraction.
    pub mix: ShapeMix,
    /// Scale factor applied to the templates.
    pub size: SizeDistribution,
    /// When to stop.
    pub target: Target,
    /// Particle density, kg/m³ (the paper's soil: 1061.4).
    pub density: f64,
    /// Seed of the random stream; the same seed gives the same particles.
    pub seed: u64,
    /// Copied into every [`Placed::tag`].
    pub tag: u32,
    /// Placement attempts (accepted and rejected together) before giving up with
    /// [`FactoryError::RegionTooSmall`].
    pub max_attempts: u64,
    /// Spheres already in the world (centre, radius; m) that new particles must not overlap, for
    /// instance an earlier factory's output from [`world_spheres`].
    pub existing: Vec<(Vec3, f64)>,
}

/// A mix template prepared for placement.
#[derive(Debug, Clone)]
struct Body {
    /// The template in its principal frame, origin at the centre of mass.
    template: ClumpTemplate,
    /// Mass fraction in the mix.
    fraction: f64,
    /// Volume at scale 1, m³.
    unit_volume: f64,
    /// [`ClumpTemplate::inner_margin`] at scale 1, m.
    margin: f64,
}

impl Factory {
    /// A factory with seed 0, tag 0, [`DEFAULT_MAX_ATTEMPTS`] and no existing obstacles.
    pub fn new(region: Region, mix: ShapeMix, size: SizeDistribution, target: Target, density: f64) -> Self {
        Self {
            region,
            mix,
            size,
            target,
            density,
            seed: 0,
            tag: 0,
            max_attempts: DEFAULT_MAX_ATTEMPTS,
            existing: Vec::new(),
        }
    }

    /// The same factory with another seed.
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// The same factory with another tag.
    pub fn with_tag(mut self, tag: u32) -> Self {
        self.tag = tag;
        self
    }

    /// The same factory with another attempt limit.
    pub fn with_max_attempts(mut self, max_attempts: u64) -> Self {
        self.max_attempts = max_attempts;
        self
    }

    /// The same factory avoiding these spheres (centre, radius; m).
    pub fn with_existing(mut self, existing: Vec<(Vec3, f64)>) -> Self {
        self.existing = existing;
        self
    }

    /// The mix templates in their principal frames (centre of mass at the origin, inertia
    /// diagonal), in mix order: the body frames [`Placed::orientation`] refers to. Each is the
    /// template's [`ClumpTemplate::normalised`].
    pub fn body_templates(&self) -> Vec<ClumpTemplate> {
        self.mix.entries().iter().map(|(t, _)| t.normalised()).collect()
    }

    fn bodies(&self) -> Result<Vec<Body>, FactoryError> {
        self.mix
            .entries()
            .iter()
            .map(|(t, fraction)| {
                // Unit density, exactly as `normalised` does, so the frame is bit-identical to
                // `body_templates` (a degenerate eigenbasis could otherwise turn with ρ's rounding).
                let props = t.mass_properties(1.0)?;
                let template = t.in_principal_frame(&props);
                let margin = template.inner_margin();
                Ok(Body { template, fraction: *fraction, unit_volume: props.volume, margin })
            })
            .collect()
    }

    fn validate(&self) -> Result<(), FactoryError> {
        self.region.validate()?;
        self.size.validate()?;
        if !(self.density.is_finite() && self.density > 0.0) {
            return Err(ClumpError::BadDensity(self.density).into());
        }
        if let Target::Mass(m) = self.target
            && !(m.is_finite() && m >= 0.0)
        {
            return Err(FactoryError::InvalidTarget(format!("target mass {m} kg must be finite and ≥ 0")));
        }
        if let Some(index) =
            self.existing.iter().position(|(c, r)| !(c.iter().all(|x| x.is_finite()) && r.is_finite() && *r > 0.0))
        {
            return Err(FactoryError::InvalidObstacle { index });
        }
        Ok(())
    }

    /// Fills the region (see the module doc). Fails when the settings are invalid, when a
    /// template cannot fit the region at all, or when `max_attempts` run out before the target,
    /// saying how far it got.
    pub fn generate(&self) -> Result<Vec<Placed>, FactoryError> {
        self.validate()?;
        let bodies = self.bodies()?;
        let (min_scale, max_scale) = (self.size.min_scale(), self.size.max_scale());
        let active: Vec<usize> = (0..bodies.len()).filter(|&k| bodies[k].fraction > 0.0).collect();
        for &k in &active {
            if self.region.shrunk(bodies[k].margin * min_scale).is_none() {
                return Err(FactoryError::TemplateDoesNotFit {
                    template: bodies[k].template.name().to_owned(),
                    scale: min_scale,
                });
            }
        }
        let largest_radius = active
            .iter()
            .flat_map(|&k| bodies[k].template.spheres().iter().map(|(_, r)| r * max_scale))
            .fold(0.0, f64::max);
        let mut hash = SphereHash::new(2.0 * largest_radius);
        let (lo, hi) = self.region.bounds();
        for (c, r) in &self.existing {
            // Only obstacles whose bounding box meets the region's can touch a new particle.
            if (0..3).all(|k| c[k] + r > lo[k] && c[k] - r < hi[k]) {
                hash.insert(*c, *r);
            }
        }

        let mut rng = SplitMix64::new(self.seed);
        let mut placed: Vec<Placed> = Vec::new();
        let mut produced = vec![0.0; bodies.len()];
        let (mut total_mass, mut total_volume) = (0.0, 0.0);
        let mut attempts: u64 = 0;
        let mut world: Vec<(Vec3, f64)> = Vec::new();
        loop {
            let reached = match self.target {
                Target::Count(n) => placed.len() >= n,
                Target::Mass(m) => total_mass >= m,
            };
            if reached {
                return Ok(placed);
            }
            if attempts >= self.max_attempts {
                let progress = match self.target {
                    Target::Count(n) => Progress::Count { placed: placed.len(), target: n },
                    Target::Mass(m) => Progress::Mass { placed: total_mass, target: m, particles: placed.len() },
                };
                return Err(FactoryError::RegionTooSmall {
                    progress,
                    packing_fraction: total_volume / self.region.volume(),
                    attempts,
                });
            }
            attempts += 1;
            // Largest relative shortfall first; `active` is in mix order, so ties go to the first.
            let k = active
                .iter()
                .copied()
                .min_by(|&a, &b| (produced[a] / bodies[a].fraction).total_cmp(&(produced[b] / bodies[b].fraction)))
                .expect("a normalised mix has a positive fraction");
            let body = &bodies[k];
            let scale = self.size.sample(&mut rng);
            let orientation = rng.rotation();
            let Some(inner) = self.region.shrunk(body.margin * scale) else { continue };
            let position = inner.sample(&mut rng);
            world.clear();
            world
                .extend(body.template.spheres().iter().map(|(o, r)| (position + orientation * (o * scale), r * scale)));
            let fits = world.iter().all(|(c, r)| self.region.contains_sphere(c, *r) && !hash.overlaps(c, *r));
            if !fits {
                continue;
            }
            for (c, r) in &world {
                hash.insert(*c, *r);
            }
            let volume = body.unit_volume * scale.powi(3);
            let mass = self.density * volume;
            produced[k] += mass;
            total_mass += mass;
            total_volume += volume;
            placed.push(Placed { template: k, scale, position, orientation, tag: self.tag, mass });
        }
    }
}
