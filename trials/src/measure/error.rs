//! The one error type of the measurements.

use thiserror::Error;

use super::repose::FlankDirection;

/// Why a measurement could not be made. Every variant names the offending input, so that a
/// failed trial says what to fix rather than producing a number that means nothing.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum MeasureError {
    /// Two inputs that must be parallel arrays have different lengths.
    #[error("{field}: length {len} differs from {other} length {other_len}")]
    LengthMismatch { field: String, len: usize, other: String, other_len: usize },
    /// An input value (a coordinate, a radius, a parameter) is outside its valid range or not a
    /// finite number; names the field, with an index where it is an array element.
    #[error("{field}: {reason}")]
    Invalid { field: String, reason: String },
    /// Fewer particles than the measurement needs.
    #[error("too few particles: {got}, the measurement needs at least {needed}")]
    TooFewParticles { got: usize, needed: usize },
    /// The particles do not form a pile: the surface is too low above the floor for a slope to
    /// be fitted.
    #[error(
        "no pile: the surface rises {height_m:.4} m above the floor, less than the {min_height_m:.4} m a repose \
         angle needs (params.min_height_d mean particle diameters); is params.z_floor right?"
    )]
    NoPile { height_m: f64, min_height_m: f64 },
    /// One flank of a pile has too few surface points in the fitting band.
    #[error(
        "flank {flank}: {got} surface points in the fitting band, at least {needed} needed (too few particles on \
         that side, or a wrong pile axis?)"
    )]
    FlankTooFewPoints { flank: FlankDirection, got: usize, needed: usize },
    /// A sample of a time series is not later than the one before it.
    #[error("{field}: {time_s} s is not after the previous sample's {previous_s} s")]
    TimeNotIncreasing { field: String, time_s: f64, previous_s: f64 },
}

impl MeasureError {
    /// An invalid input, named.
    pub fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        MeasureError::Invalid { field: field.into(), reason: reason.into() }
    }

    /// Two parallel arrays of different lengths, named.
    pub fn length(field: impl Into<String>, len: usize, other: impl Into<String>, other_len: usize) -> Self {
        MeasureError::LengthMismatch { field: field.into(), len, other: other.into(), other_len }
    }
}

/// Shorthand for results of the measurements.
pub type Result<T> = std::result::Result<T, MeasureError>;
