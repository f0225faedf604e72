//! A rigid multi-sphere template: sphere centres and radii in the body frame.

use super::ClumpError;
use super::MassProperties;
use crate::math::{Quat, Vec3};

/// A rigid clump of spheres, as EDEM's multi-sphere particle definitions hold them.
///
/// Spheres may overlap: the body is their union, and mass properties count each point of it once
/// (see [`ClumpTemplate::mass_properties`]). Overlaps between spheres of one clump are not contacts.
///
/// The fields are private so that every template in existence has passed [`ClumpTemplate::new`]:
/// at least one sphere, every radius finite and positive, every offset finite.
#[derive(Debug, Clone, PartialEq)]
pub struct ClumpTemplate {
    /// A name for reports and error messages (`"straight_line_three"`).
    name: String,
    /// Sphere centre offsets in the body frame and radii, in metres.
    spheres: Vec<(Vec3, f64)>,
}

impl ClumpTemplate {
    /// A template from sphere centre offsets (body frame) and radii, in metres.
    ///
    /// Refused when there are no spheres, a radius is not finite and > 0, or an offset is not finite.
    pub fn new(name: impl Into<String>, spheres: Vec<(Vec3, f64)>) -> Result<Self, ClumpError> {
        let name = name.into();
        if spheres.is_empty() {
            return Err(ClumpError::NoSpheres { name });
        }
        for (index, (offset, radius)) in spheres.iter().enumerate() {
            if !(radius.is_finite() && *radius > 0.0) {
                return Err(ClumpError::BadRadius { name, index, radius: *radius });
            }
            if !offset.iter().all(|c| c.is_finite()) {
                return Err(ClumpError::BadOffset { name, index });
            }
        }
        Ok(Self { name, spheres })
    }

    /// One sphere of radius `r` (metres) at the body origin: the EDEM single-sphere particle.
    pub fn single_sphere(r: f64) -> Result<Self, ClumpError> {
        Self::new("single_sphere", vec![(Vec3::zeros(), r)])
    }

    /// The template's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Sphere centre offsets in the body frame and radii, in metres.
    pub fn spheres(&self) -> &[(Vec3, f64)] {
        &self.spheres
    }

    /// The same shape with every offset and radius multiplied by `scale` (EDEM's particle scaling):
    /// volume and mass grow as scale³, moments of inertia as scale⁵.
    pub fn scaled(&self, scale: f64) -> Result<Self, ClumpError> {
        if !(scale.is_finite() && scale > 0.0) {
            return Err(ClumpError::BadScale(scale));
        }
        Self::new(self.name.clone(), self.spheres.iter().map(|(o, r)| (o * scale, r * scale)).collect())
    }

    /// The radius of the smallest sphere about the body origin that holds the whole clump, in metres:
    /// max over spheres of |offset| + radius. For a [`normalised`](Self::normalised) template the
    /// origin is the centre of mass.
    pub fn bounding_radius(&self) -> f64 {
        self.spheres.iter().map(|(o, r)| o.norm() + r).fold(0.0, f64::max)
    }

    /// The radius of the sphere with the clump's volume, (3V / 4π)^(1/3), in metres.
    ///
    /// This is the size a sieve or a volume-based size distribution sees; it integrates the union
    /// of the spheres as [`mass_properties`](Self::mass_properties) does.
    pub fn equivalent_volume_radius(&self) -> f64 {
        let volume = super::union_moments::union_moments(&self.spheres).volume;
        (3.0 * volume / (4.0 * std::f64::consts::PI)).cbrt()
    }

    /// The largest distance the body origin keeps from the surface of a region that holds the whole
    /// clump, in metres: max over spheres of (radius − |offset|), or 0 when the origin lies in no
    /// sphere. A factory samples the origin (the centre of mass, once normalised) in the region
    /// shrunk by this margin without losing any position where the clump could fit.
    pub fn inner_margin(&self) -> f64 {
        self.spheres.iter().map(|(o, r)| r - o.norm()).fold(0.0, f64::max)
    }

    /// The same body re-centred at its centre of mass and rotated into its principal axes, so that
    /// its inertia tensor is diagonal in its own frame (smallest moment about x, largest about z).
    ///
    /// Mass-property integration is density-independent in shape, so this needs no density.
    pub fn normalised(&self) -> Self {
        let props = self.mass_properties(1.0).expect("unit density is valid");
        self.in_principal_frame(&props)
    }

    /// The same body expressed in the principal frame described by `props` (which must be this
    /// template's own [`MassProperties`]): offset′ = body_to_principal · (offset − centre_of_mass).
    pub fn in_principal_frame(&self, props: &MassProperties) -> Self {
        let q: Quat = props.body_to_principal;
        let spheres = self.spheres.iter().map(|(o, r)| (q * (o - props.centre_of_mass), *r)).collect();
        Self { name: self.name.clone(), spheres }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn template_without_spheres_is_refused() {
        assert_eq!(ClumpTemplate::new("empty", vec![]), Err(ClumpError::NoSpheres { name: "empty".into() }));
    }

    #[test]
    fn zero_negative_and_nan_radii_are_refused() {
        for r in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
            let err = ClumpTemplate::new("bad", vec![(Vec3::zeros(), 1e-3), (Vec3::x(), r)]).unwrap_err();
            assert!(matches!(err, ClumpError::BadRadius { index: 1, .. }), "{err}");
        }
    }

    #[test]
    fn non_finite_offset_is_refused() {
        let err = ClumpTemplate::new("bad", vec![(Vec3::new(0.0, f64::NAN, 0.0), 1e-3)]).unwrap_err();
        assert_eq!(err, ClumpError::BadOffset { name: "bad".into(), index: 0 });
    }

    #[test]
    fn scaling_multiplies_offsets_and_radii() {
        let t = ClumpTemplate::new("pair", vec![(Vec3::zeros(), 1.0), (Vec3::new(1.5, 0.0, 0.0), 0.5)]).unwrap();
        let s = t.scaled(2.0).unwrap();
        assert_eq!(s.spheres()[1], (Vec3::new(3.0, 0.0, 0.0), 1.0));
        assert_eq!(t.scaled(0.0), Err(ClumpError::BadScale(0.0)));
    }

    #[test]
    fn single_sphere_equivalent_and_bounding_radius_are_its_radius() {
        let t = ClumpTemplate::single_sphere(1e-3).unwrap();
        // One sphere is integrated in closed form; only rounding separates the two.
        approx::assert_relative_eq!(t.equivalent_volume_radius(), 1e-3, max_relative = 1e-14);
        assert_eq!(t.bounding_radius(), 1e-3);
        assert_eq!(t.inner_margin(), 1e-3);
    }
}
