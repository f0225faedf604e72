//! The demcal DEM engine.
//!
//! Hertz–Mindlin contact with JKR cohesion and EDEM type-A rolling friction, multi-sphere clumps,
//! analytic and mesh walls with kinematic schedules, run in parallel with rayon and reproducible
//! bit for bit. This crate has no async runtime and no HTTP: the worker drives it on its own
//! thread pool.

pub mod awake;
pub mod bench;
pub mod clump;
pub mod contact;
pub mod domain;
pub mod error;
pub mod factory;
pub mod material;
pub mod math;
pub mod mesh;
pub mod neighbor;
pub mod outcome;
pub mod output;
pub mod particle;
mod prefetch;
pub mod scenario;
pub mod timestep;
pub mod wall;
pub mod world;

pub use awake::keep_awake;
pub use error::{DemError, Result};
pub use material::{Material, MaterialTable, PairParams};
pub use outcome::RunOutcome;
pub use world::{DEFAULT_SORT_INTERVAL, PhaseTimes, SphereContact, World};
