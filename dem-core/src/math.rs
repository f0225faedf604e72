//! Vector types and small helpers shared by the engine.

/// A 3-vector in metres, metres per second, newtons… (SI throughout).
pub type Vec3 = nalgebra::Vector3<f64>;
/// A rotation as a unit quaternion.
pub type Quat = nalgebra::UnitQuaternion<f64>;
/// A 3×3 matrix (inertia tensors, rotations).
pub type Mat3 = nalgebra::Matrix3<f64>;

/// The vector with unit length in the direction of `v`, or `None` when `v` is (numerically) zero.
pub fn unit(v: &Vec3) -> Option<Vec3> {
    let n = v.norm();
    (n > 1e-300 && n.is_finite()).then(|| v * (1.0 / n))
}
