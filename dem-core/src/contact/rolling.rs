//! Rolling friction, EDEM type A: a constant directional torque (Ai et al. 2011, model A).
//!
//! τᵢ = −μr·|Fn|·Rᵢ·ω̂ᵢ, with Rᵢ the distance from body i's centre of mass to the contact point and
//! ω̂ᵢ the unit vector of body i's own angular velocity. Every rolling torque on a body therefore
//! points along −ω̂ of that body, so the engine accumulates only the magnitude Σ μr|Fn|Rᵢ per body
//! and applies it when integrating, limited so that it can stop the spin but never reverse it
//! within a step (see `integrate`).

/// Magnitude of the rolling torque of one contact on one body, N·m, from the elastic normal force
/// (as the Coulomb limit, see `hertz_mindlin`).
#[inline]
pub fn torque_magnitude(rolling_friction: f64, normal_force: f64, arm: f64) -> f64 {
    rolling_friction * normal_force.abs() * arm
}
