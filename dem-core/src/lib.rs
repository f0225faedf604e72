//! The demcal DEM engine.
//!
//! Hertz–Mindlin contact with JKR cohesion and EDEM type-A rolling friction, multi-sphere clumps,
//! analytic and mesh walls with kinematic schedules, run in parallel with rayon and reproducible
//! bit for bit. This crate has no async runtime and no HTTP: the worker drives it on its own
//! thread pool. It is built under its own issue; the workspace reserves its place and its
//! optimised dev profile now so that every crate depends on it the same way.
