//! Particles as a structure of arrays: rigid bodies, and the spheres they are made of.
//!
//! A body is a single sphere or a rigid multi-sphere clump. Bodies carry the dynamics (position of
//! the centre of mass, velocity, orientation, angular momentum, principal inertia); spheres carry
//! the contact geometry (body, offset in the body frame, radius, material). A plain sphere is a
//! body with one sphere at offset zero.

use crate::math::{Quat, Vec3};

/// All bodies, one entry per index in every array.
#[derive(Debug, Clone, Default)]
pub struct Bodies {
    /// Centre of mass, m.
    pub position: Vec<Vec3>,
    /// Velocity of the centre of mass, m/s.
    pub velocity: Vec<Vec3>,
    /// Orientation, body frame → world. A plain sphere's (one sphere at the centre of mass, equal
    /// principal moments) stays as created unless the world tracks it
    /// ([`crate::World::track_sphere_orientations`]): nothing of such a sphere depends on it.
    pub orientation: Vec<Quat>,
    /// Angular velocity in the world frame, rad/s (kept consistent with `angular_momentum`).
    pub angular_velocity: Vec<Vec3>,
    /// Angular momentum in the world frame, kg·m²/s.
    pub angular_momentum: Vec<Vec3>,
    /// Mass, kg.
    pub mass: Vec<f64>,
    /// Principal moments of inertia in the body frame, kg·m².
    pub inertia: Vec<Vec3>,
    /// Distance from the centre of mass to the farthest sphere surface, m (neighbour search).
    pub bounding_radius: Vec<f64>,
    /// A label that outputs keep (layer, colour), for example the field trial's soil layers.
    pub tag: Vec<u32>,
    /// The body's number, given in creation order (0, 1, 2, …) and kept when other bodies are
    /// deleted or the bodies are sorted: outputs and trials follow a body by it, not by index.
    pub id: Vec<u64>,
    /// Force on the body this step, N.
    pub force: Vec<Vec3>,
    /// Torque about the centre of mass this step, excluding rolling friction, N·m.
    pub torque: Vec<Vec3>,
    /// Sum of the rolling-friction torque magnitudes this step, N·m; applied along −ω̂.
    pub rolling_torque: Vec<f64>,
}

impl Bodies {
    /// Puts body `order[k]` at index k, every per-body array alike (`order` is a permutation).
    pub(crate) fn permute(&mut self, order: &[usize]) {
        fn permute<T: Clone>(v: &mut Vec<T>, order: &[usize]) {
            *v = order.iter().map(|&i| v[i].clone()).collect();
        }
        permute(&mut self.position, order);
        permute(&mut self.velocity, order);
        permute(&mut self.orientation, order);
        permute(&mut self.angular_velocity, order);
        permute(&mut self.angular_momentum, order);
        permute(&mut self.mass, order);
        permute(&mut self.inertia, order);
        permute(&mut self.bounding_radius, order);
        permute(&mut self.tag, order);
        permute(&mut self.id, order);
        permute(&mut self.force, order);
        permute(&mut self.torque, order);
        permute(&mut self.rolling_torque, order);
    }

    /// Number of bodies.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Whether principal moments `inertia` are all equal (every sphere): then I is a multiple of
    /// the identity in any frame, and ω ∥ L whatever the orientation.
    #[inline(always)]
    pub fn isotropic(inertia: &Vec3) -> bool {
        inertia.x == inertia.y && inertia.y == inertia.z
    }

    /// Angular velocity from angular momentum: ω = R·I⁻¹·Rᵀ·L.
    #[inline(always)]
    pub fn omega_from_momentum(q: &Quat, inertia: &Vec3, l: &Vec3) -> Vec3 {
        // Spheres (and other isotropic bodies) need no rotation to the body frame.
        if Self::isotropic(inertia) {
            return l * (1.0 / inertia.x);
        }
        let lb = q.inverse_transform_vector(l);
        q.transform_vector(&Vec3::new(lb.x / inertia.x, lb.y / inertia.y, lb.z / inertia.z))
    }

    /// Angular momentum from angular velocity: L = R·I·Rᵀ·ω.
    pub fn momentum_from_omega(q: &Quat, inertia: &Vec3, w: &Vec3) -> Vec3 {
        if Self::isotropic(inertia) {
            return w * inertia.x;
        }
        let wb = q.inverse_transform_vector(w);
        q.transform_vector(&Vec3::new(wb.x * inertia.x, wb.y * inertia.y, wb.z * inertia.z))
    }

    /// Kinetic energy, translational plus rotational, J.
    pub fn kinetic_energy(&self) -> f64 {
        (0..self.len())
            .map(|i| {
                0.5 * self.mass[i] * self.velocity[i].norm_squared()
                    + 0.5 * self.angular_velocity[i].dot(&self.angular_momentum[i])
            })
            .sum()
    }
}

/// Where each body id sat at one moment: bodies move in memory (spatial sorts, deletions), so a
/// caller that follows bodies through a run looks them up by id ([`Bodies::id`]).
#[derive(Debug, Clone, Default)]
pub struct IdIndex {
    /// (id, index), sorted by id.
    entries: Vec<(u64, usize)>,
}

impl IdIndex {
    /// The index of each of `ids` (unique, in any order): `ids[k]` maps to k.
    pub fn new(ids: &[u64]) -> Self {
        let mut entries: Vec<(u64, usize)> = ids.iter().copied().zip(0..).collect();
        entries.sort_unstable();
        IdIndex { entries }
    }

    /// The index that `id` had, if it was there.
    pub fn get(&self, id: u64) -> Option<usize> {
        self.entries.binary_search_by_key(&id, |&(id, _)| id).ok().map(|k| self.entries[k].1)
    }
}

/// All spheres (contact elements).
#[derive(Debug, Clone, Default)]
pub struct Spheres {
    /// The body each sphere belongs to.
    pub body: Vec<u32>,
    /// Centre offset in the body frame, m.
    pub offset: Vec<Vec3>,
    /// Radius, m.
    pub radius: Vec<f64>,
    /// Material index.
    pub material: Vec<u16>,
    /// World position of the centre this step, m (derived from the body pose).
    pub position: Vec<Vec3>,
}

impl Spheres {
    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.body.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.body.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn id_index_finds_each_id_where_it_was_and_no_other() {
        let ix = IdIndex::new(&[7, 3, 11, 0]);
        assert_eq!([7, 3, 11, 0].map(|id| ix.get(id)), [Some(0), Some(1), Some(2), Some(3)]);
        assert_eq!(ix.get(4), None);
    }
}
