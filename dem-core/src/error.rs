//! The one error type of `dem-core`.

use thiserror::Error;

/// What can go wrong when setting up a simulation. Running one never fails: a run that blows up
/// ends as [`crate::outcome::RunOutcome::Diverged`].
#[derive(Debug, Error, Clone, PartialEq)]
pub enum DemError {
    /// A parameter is outside its physical range; names the parameter and the reason.
    #[error("{name}: {reason}")]
    Invalid { name: String, reason: String },
    /// The time step is too large for the stiffest particle.
    #[error(
        "time step {dt:e} s exceeds the Rayleigh time step {rayleigh:e} s of the softest, smallest particle; use at most {suggested:e} s (20% of it)"
    )]
    TimeStep { dt: f64, rayleigh: f64, suggested: f64 },
    /// An index (material, body, wall) does not exist.
    #[error("{kind} {index} does not exist (there are {count})")]
    Missing { kind: &'static str, index: usize, count: usize },
}

impl DemError {
    /// An invalid parameter, named.
    pub fn invalid(name: impl Into<String>, reason: impl Into<String>) -> Self {
        DemError::Invalid { name: name.into(), reason: reason.into() }
    }
}

/// Shorthand for results in this crate.
pub type Result<T> = std::result::Result<T, DemError>;
