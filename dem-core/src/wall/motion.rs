//! Kinematic schedules of walls: translation, rotation about an axis, or both, each with start and
//! stop times (a cylinder lifted at 0.1 m/s after settling; a plate tilted at 2°/s; a blade turning
//! at 250 r/min while moving forward).

use crate::math::{Quat, Vec3};
use serde::{Deserialize, Serialize};

/// A constant-rate motion between two times.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Motion {
    /// Translation velocity while active, m/s.
    pub velocity: Vec3,
    /// Angular velocity while active, rad/s (direction = axis, right-handed).
    pub angular_velocity: Vec3,
    /// A point on the rotation axis at time 0, m (it moves with the translation).
    pub pivot: Vec3,
    /// When the motion starts, s.
    pub start: f64,
    /// When it stops, s (`f64::INFINITY` for never).
    pub stop: f64,
}

/// The placement of a wall at a time: x_world = rotation·(x_body − pivot₀) + pivot₀ + displacement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Rotation about the pivot.
    pub rotation: Quat,
    /// Translation, m.
    pub translation: Vec3,
    /// The pivot at time 0, m.
    pub pivot: Vec3,
    /// Current translation velocity, m/s.
    pub velocity: Vec3,
    /// Current angular velocity, rad/s.
    pub angular_velocity: Vec3,
}

impl Pose {
    /// A point of the wall's reference geometry, placed in the world.
    pub fn apply(&self, p: &Vec3) -> Vec3 {
        self.rotation.transform_vector(&(p - self.pivot)) + self.pivot + self.translation
    }

    /// A world point brought back into the wall's reference geometry.
    pub fn unapply(&self, p: &Vec3) -> Vec3 {
        self.rotation.inverse_transform_vector(&(p - self.pivot - self.translation)) + self.pivot
    }

    /// Velocity of the wall material at world point `p`, m/s.
    pub fn velocity_at(&self, p: &Vec3) -> Vec3 {
        self.velocity + self.angular_velocity.cross(&(p - (self.pivot + self.translation)))
    }
}

impl Motion {
    /// No motion.
    pub fn fixed() -> Self {
        Motion { stop: f64::INFINITY, ..Motion::default() }
    }

    /// Time the motion has been active by `t`, s.
    fn active_time(&self, t: f64) -> f64 {
        (t.min(self.stop) - self.start).max(0.0)
    }

    /// The pose at time `t`.
    pub fn pose(&self, t: f64) -> Pose {
        let active = t >= self.start && t < self.stop;
        let tau = self.active_time(t);
        let angle = self.angular_velocity * tau;
        Pose {
            rotation: Quat::from_scaled_axis(angle),
            translation: self.velocity * tau,
            pivot: self.pivot,
            velocity: if active { self.velocity } else { Vec3::zeros() },
            angular_velocity: if active { self.angular_velocity } else { Vec3::zeros() },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lift_starts_and_stops_on_schedule() {
        let m = Motion { velocity: Vec3::new(0.0, 0.0, 0.1), start: 1.0, stop: 3.0, ..Motion::fixed() };
        assert_eq!(m.pose(0.5).translation, Vec3::zeros());
        assert!((m.pose(2.0).translation.z - 0.1).abs() < 1e-15);
        assert!((m.pose(10.0).translation.z - 0.2).abs() < 1e-15);
        assert_eq!(m.pose(10.0).velocity, Vec3::zeros());
    }

    #[test]
    fn rotation_about_a_pivot_moves_points_on_a_circle() {
        let m = Motion {
            angular_velocity: Vec3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2),
            pivot: Vec3::new(1.0, 0.0, 0.0),
            ..Motion::fixed()
        };
        let p = m.pose(1.0).apply(&Vec3::new(2.0, 0.0, 0.0));
        assert!((p - Vec3::new(1.0, 1.0, 0.0)).norm() < 1e-12);
        let back = m.pose(1.0).unapply(&p);
        assert!((back - Vec3::new(2.0, 0.0, 0.0)).norm() < 1e-12);
        let v = m.pose(1.0).velocity_at(&p);
        assert!((v - Vec3::new(-std::f64::consts::FRAC_PI_2, 0.0, 0.0)).norm() < 1e-12);
    }
}
