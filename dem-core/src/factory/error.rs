//! Why a factory refused its settings or could not reach its target.

use std::fmt;

use crate::clump::ClumpError;

/// How far a factory got towards its target when it gave up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Progress {
    /// A particle count was asked for.
    Count {
        /// Particles placed.
        placed: usize,
        /// Particles asked for.
        target: usize,
    },
    /// A total mass was asked for.
    Mass {
        /// Mass placed, kg.
        placed: f64,
        /// Mass asked for, kg.
        target: f64,
        /// Particles placed.
        particles: usize,
    },
}

impl fmt::Display for Progress {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Count { placed, target } => write!(f, "{placed} of {target} particles"),
            Self::Mass { placed, target, particles } => {
                write!(f, "{placed:.4} of {target:.4} kg ({particles} particles)")
            }
        }
    }
}

/// Why a factory refused its settings or could not reach its target.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FactoryError {
    /// The region is empty, inverted or not finite.
    #[error("invalid region: {0}")]
    InvalidRegion(String),
    /// The size distribution cannot be sampled or would give a non-positive scale.
    #[error("invalid size distribution: {0}")]
    InvalidSize(String),
    /// The target is negative or not finite.
    #[error("invalid target: {0}")]
    InvalidTarget(String),
    /// A template, density or obstacle was refused.
    #[error(transparent)]
    Clump(#[from] ClumpError),
    /// An existing obstacle sphere has a non-finite centre or a radius that is not finite and > 0.
    #[error("existing sphere {index} is invalid: centre and radius must be finite, radius > 0")]
    InvalidObstacle {
        /// Index in `existing`.
        index: usize,
    },
    /// A template with a share of the mix cannot fit in the region even at its smallest scale.
    #[error("template `{template}` at scale {scale} does not fit in the region")]
    TemplateDoesNotFit {
        /// The template's name.
        template: String,
        /// The smallest scale the size distribution can give.
        scale: f64,
    },
    /// Attempts ran out before the target was reached.
    #[error("region too small: placed {progress} (packing fraction {packing_fraction:.2}) after {attempts} attempts")]
    RegionTooSmall {
        /// What was placed against what was asked.
        progress: Progress,
        /// Solid volume of this factory's particles over the region's volume (obstacles not
        /// counted).
        packing_fraction: f64,
        /// Placement attempts made, accepted and rejected.
        attempts: u64,
    },
}

impl From<FactoryError> for crate::error::DemError {
    fn from(e: FactoryError) -> Self {
        Self::invalid("factory", e.to_string())
    }
}
