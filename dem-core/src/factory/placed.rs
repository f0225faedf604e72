//! A particle a factory created.

use crate::clump::ClumpTemplate;
use crate::math::{Quat, Vec3};

/// One created clump.
///
/// Its body frame is the principal frame of its template, as returned by
/// [`Factory::body_templates`](super::Factory::body_templates) (the mix template
/// [`normalised`](ClumpTemplate::normalised)): origin at the centre of mass, inertia diagonal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placed {
    /// Index of the template in the factory's [`ShapeMix`](crate::clump::ShapeMix).
    pub template: usize,
    /// Scale factor applied to the template's radii and offsets.
    pub scale: f64,
    /// Centre of mass in the world frame, m.
    pub position: Vec3,
    /// Rotation from the body (principal) frame to the world frame.
    pub orientation: Quat,
    /// The factory's tag, to tell particles of different factories apart.
    pub tag: u32,
    /// Mass, kg.
    pub mass: f64,
}

impl Placed {
    /// World-frame sphere centres and radii of this particle, given its body template (the
    /// normalised template, see [`Placed`]).
    pub fn spheres<'a>(&'a self, body: &'a ClumpTemplate) -> impl Iterator<Item = (Vec3, f64)> + 'a {
        body.spheres().iter().map(move |(o, r)| (self.position + self.orientation * (o * self.scale), r * self.scale))
    }
}

/// All spheres of `placed`, in order, with `bodies` the factory's body templates: the form a
/// later factory's `existing` obstacles take.
pub fn world_spheres(placed: &[Placed], bodies: &[ClumpTemplate]) -> Vec<(Vec3, f64)> {
    placed.iter().flat_map(|p| p.spheres(&bodies[p.template])).collect()
}
