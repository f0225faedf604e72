//! The pose of a rigid wall: where its body frame sits in the world.

use crate::math::{Quat, Vec3};

/// A rigid placement `x_world = rotation · x_body + translation`. A mesh is kept in its body frame
/// and a moving wall only updates its pose, so contact queries transform the sphere centre into the
/// body frame instead of moving every vertex each step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Orientation of the body frame in the world.
    pub rotation: Quat,
    /// Position of the body-frame origin in the world, in metres.
    pub translation: Vec3,
}

impl Default for Pose {
    fn default() -> Self {
        Pose::identity()
    }
}

impl Pose {
    /// The body frame coincides with the world frame.
    pub fn identity() -> Self {
        Pose { rotation: Quat::identity(), translation: Vec3::zeros() }
    }

    /// A pose from its rotation and translation.
    pub fn new(rotation: Quat, translation: Vec3) -> Self {
        Pose { rotation, translation }
    }

    /// A pure translation.
    pub fn from_translation(translation: Vec3) -> Self {
        Pose { rotation: Quat::identity(), translation }
    }

    /// A body-frame point in world coordinates.
    pub fn point_to_world(&self, p: &Vec3) -> Vec3 {
        self.rotation * p + self.translation
    }

    /// A world point in body-frame coordinates.
    pub fn point_to_body(&self, p: &Vec3) -> Vec3 {
        self.rotation.inverse_transform_vector(&(p - self.translation))
    }

    /// A body-frame direction in world coordinates.
    pub fn vector_to_world(&self, v: &Vec3) -> Vec3 {
        self.rotation * v
    }

    /// A world direction in body-frame coordinates.
    pub fn vector_to_body(&self, v: &Vec3) -> Vec3 {
        self.rotation.inverse_transform_vector(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn body_and_world_transforms_are_inverse() {
        let pose = Pose::new(Quat::from_euler_angles(0.3, -1.1, 2.0), Vec3::new(1.0, -2.0, 0.5));
        let p = Vec3::new(0.2, 0.7, -3.0);
        // Rounding of one rotation and its inverse: a few ulps of O(1) coordinates.
        assert_relative_eq!(pose.point_to_body(&pose.point_to_world(&p)), p, epsilon = 1e-14);
        assert_relative_eq!(pose.vector_to_world(&pose.vector_to_body(&p)), p, epsilon = 1e-14);
        assert_eq!(Pose::default(), Pose::identity());
    }
}
