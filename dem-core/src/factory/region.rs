//! The volumes a factory fills: an axis-aligned box and a vertical cylinder.

use super::FactoryError;
use super::splitmix::SplitMix64;
use crate::math::Vec3;

/// A volume particles are created in, like an EDEM factory's box or cylinder. Every sphere of a
/// created particle lies wholly inside it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Region {
    /// The axis-aligned box `min ≤ x ≤ max`, metres.
    Box {
        /// Lower corner, m.
        min: Vec3,
        /// Upper corner, m.
        max: Vec3,
    },
    /// The cylinder with vertical (z) axis through (centre_x, centre_y), from z_min to z_max, m.
    Cylinder {
        /// Axis x coordinate, m.
        centre_x: f64,
        /// Axis y coordinate, m.
        centre_y: f64,
        /// Radius, m.
        radius: f64,
        /// Bottom, m.
        z_min: f64,
        /// Top, m.
        z_max: f64,
    },
}

impl Region {
    /// Refuses non-finite numbers and empty or inverted extents.
    pub fn validate(&self) -> Result<(), FactoryError> {
        match *self {
            Self::Box { min, max } => {
                if !min.iter().chain(max.iter()).all(|c| c.is_finite()) {
                    return Err(FactoryError::InvalidRegion(format!("box corners must be finite: {min:?}, {max:?}")));
                }
                if !(0..3).all(|k| max[k] > min[k]) {
                    return Err(FactoryError::InvalidRegion(format!(
                        "box max {:?} must exceed min {:?} on every axis",
                        max.as_slice(),
                        min.as_slice()
                    )));
                }
            }
            Self::Cylinder { centre_x, centre_y, radius, z_min, z_max } => {
                if ![centre_x, centre_y, radius, z_min, z_max].iter().all(|c| c.is_finite()) {
                    return Err(FactoryError::InvalidRegion("cylinder dimensions must be finite".into()));
                }
                if !(radius > 0.0 && z_max > z_min) {
                    return Err(FactoryError::InvalidRegion(format!(
                        "cylinder needs radius > 0 and z_max > z_min: radius {radius}, z {z_min}..{z_max}"
                    )));
                }
            }
        }
        Ok(())
    }

    /// Volume, m³.
    pub fn volume(&self) -> f64 {
        match *self {
            Self::Box { min, max } => (max - min).iter().product(),
            Self::Cylinder { radius, z_min, z_max, .. } => std::f64::consts::PI * radius * radius * (z_max - z_min),
        }
    }

    /// The region with every face moved inwards by `margin` (m): the points at least `margin` from
    /// its surface. `None` when nothing is left; a region of zero thickness (a particle that just
    /// fits) is kept.
    pub fn shrunk(&self, margin: f64) -> Option<Self> {
        match *self {
            Self::Box { min, max } => {
                let (lo, hi) = (min.add_scalar(margin), max.add_scalar(-margin));
                (0..3).all(|k| hi[k] >= lo[k]).then_some(Self::Box { min: lo, max: hi })
            }
            Self::Cylinder { centre_x, centre_y, radius, z_min, z_max } => {
                let (radius, z_min, z_max) = (radius - margin, z_min + margin, z_max - margin);
                (radius >= 0.0 && z_max >= z_min).then_some(Self::Cylinder { centre_x, centre_y, radius, z_min, z_max })
            }
        }
    }

    /// Whether the point lies in the region (surface included).
    pub fn contains_point(&self, p: &Vec3) -> bool {
        self.contains_sphere(p, 0.0)
    }

    /// Whether the whole sphere lies in the region (touching the surface allowed).
    pub fn contains_sphere(&self, centre: &Vec3, radius: f64) -> bool {
        match *self {
            Self::Box { min, max } => (0..3).all(|k| centre[k] - radius >= min[k] && centre[k] + radius <= max[k]),
            Self::Cylinder { centre_x, centre_y, radius: r, z_min, z_max } => {
                let (dx, dy) = (centre.x - centre_x, centre.y - centre_y);
                centre.z - radius >= z_min && centre.z + radius <= z_max && dx.hypot(dy) + radius <= r
            }
        }
    }

    /// The axis-aligned bounding box (lower, upper corner).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        match *self {
            Self::Box { min, max } => (min, max),
            Self::Cylinder { centre_x, centre_y, radius, z_min, z_max } => (
                Vec3::new(centre_x - radius, centre_y - radius, z_min),
                Vec3::new(centre_x + radius, centre_y + radius, z_max),
            ),
        }
    }

    /// A point uniform in the region's volume.
    pub fn sample(&self, rng: &mut SplitMix64) -> Vec3 {
        match *self {
            Self::Box { min, max } => {
                Vec3::new(rng.uniform(min.x, max.x), rng.uniform(min.y, max.y), rng.uniform(min.z, max.z))
            }
            Self::Cylinder { centre_x, centre_y, radius, z_min, z_max } => {
                // √u makes the radius uniform in area.
                let r = radius * rng.next_f64().sqrt();
                let (s, c) = (std::f64::consts::TAU * rng.next_f64()).sin_cos();
                Vec3::new(centre_x + r * c, centre_y + r * s, rng.uniform(z_min, z_max))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cylinder() -> Region {
        Region::Cylinder { centre_x: 1.0, centre_y: -1.0, radius: 0.5, z_min: 0.0, z_max: 2.0 }
    }

    #[test]
    fn inverted_or_flat_regions_are_refused() {
        let flat = Region::Box { min: Vec3::zeros(), max: Vec3::new(1.0, 0.0, 1.0) };
        assert!(matches!(flat.validate(), Err(FactoryError::InvalidRegion(_))));
        let thin = Region::Cylinder { centre_x: 0.0, centre_y: 0.0, radius: 0.0, z_min: 0.0, z_max: 1.0 };
        assert!(thin.validate().is_err());
        assert!(cylinder().validate().is_ok());
    }

    #[test]
    fn shrinking_moves_every_face_inwards() {
        let b = Region::Box { min: Vec3::zeros(), max: Vec3::new(1.0, 2.0, 3.0) };
        assert_eq!(b.shrunk(0.25), Some(Region::Box { min: Vec3::repeat(0.25), max: Vec3::new(0.75, 1.75, 2.75) }));
        assert_eq!(b.shrunk(0.6), None);
        assert_eq!(
            cylinder().shrunk(0.5),
            Some(Region::Cylinder { centre_x: 1.0, centre_y: -1.0, radius: 0.0, z_min: 0.5, z_max: 1.5 })
        );
    }

    #[test]
    fn contains_sphere_needs_the_whole_sphere_inside() {
        let c = cylinder();
        assert!(c.contains_sphere(&Vec3::new(1.0, -1.0, 1.0), 0.5));
        assert!(!c.contains_sphere(&Vec3::new(1.1, -1.0, 1.0), 0.5));
        assert!(!c.contains_sphere(&Vec3::new(1.0, -1.0, 0.4), 0.5));
        let b = Region::Box { min: Vec3::zeros(), max: Vec3::repeat(1.0) };
        assert!(b.contains_sphere(&Vec3::repeat(0.5), 0.5));
        assert!(!b.contains_sphere(&Vec3::new(0.5, 0.5, 0.51), 0.5));
    }

    #[test]
    fn samples_lie_inside_and_fill_the_cylinder_uniformly() {
        let c = cylinder();
        let mut rng = SplitMix64::new(5);
        let n = 40_000;
        let mut inner = 0;
        for _ in 0..n {
            let p = c.sample(&mut rng);
            assert!(c.contains_point(&p));
            if (p.x - 1.0).hypot(p.y + 1.0) < 0.5 / 2f64.sqrt() {
                inner += 1;
            }
        }
        // Half the area lies within R/√2; binomial standard error 0.0025, 5 of them.
        assert!((inner as f64 / n as f64 - 0.5).abs() < 0.0125);
        assert!((c.volume() - std::f64::consts::PI * 0.5).abs() < 1e-15);
    }
}
