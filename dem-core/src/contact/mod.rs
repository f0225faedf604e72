//! Contact laws: Hertz–Mindlin with JKR cohesion, damping from restitution, Coulomb friction and
//! EDEM type-A rolling friction, for particle–particle and particle–wall pairs alike.

pub mod hertz_mindlin;
pub mod jkr;
pub mod lanes;
pub mod restitution;
pub mod rolling;

pub use hertz_mindlin::{ContactForce, ContactInput, ContactState, PairConstants, contact_force};
