//! Automatic measurement of the three calibration trials, as pure functions on particle data.
//!
//! The paper read its angles off screenshots with a protractor (EDEM's *Protractor with Clipping*
//! for the pile, *Screen Protractor* for the plate) and its soil displacements off exported
//! coordinates. Here each measurement is a deterministic function of the particle state, with its
//! method and every default written down in its module, so that two runs of the same simulation
//! measure the same and a calibration loop can call it thousands of times:
//!
//! - [`repose`]: the angle of repose of a pile left by the lifted cylinder (§2.3 (1), §4.1 (1));
//! - [`slide`]: the plate angle at which a soil sample starts to slide on tilting Q235 steel
//!   (§2.3 (2), §4.1 (2)), streaming so a running simulation can stop at the onset;
//! - [`field`]: per-layer soil displacement and the share of soil thrown by the rotary
//!   soil-throwing knives (§5).
//!
//! Units are SI throughout (m, s, rad on input; degrees only in reported angles, as the paper
//! reports them). Bad input never panics: it returns a [`MeasureError`] naming the field.

pub mod error;
pub mod field;
pub mod repose;
pub mod robust_line;
pub mod slide;
mod stats;

pub use error::{MeasureError, Result};
pub use field::{FieldMeasurement, FieldParams, LayerDisplacement, UNTAGGED, depth_layers, measure_field};
pub use repose::{
    FlankDirection, FlankFit, FlankProfile, ReposeMeasurement, ReposeParams, ReposeProfiles, SurfacePoint,
    measure_repose, surface_profiles,
};
pub use robust_line::{LineFit, fit_line_robust};
pub use slide::{
    OnsetRule, SlideCriterion, SlideDetector, SlideOnset, SlideParams, SlideSample, TiltingPlate, detect_slide,
};

use nalgebra::Vector3;

/// Every point finite, or an error naming the first bad one as `field[i]`.
pub(crate) fn check_points(field: &str, points: &[Vector3<f64>]) -> Result<()> {
    match points.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
        None => Ok(()),
        Some(i) => {
            let p = points[i];
            Err(MeasureError::invalid(format!("{field}[{i}]"), format!("not finite: ({}, {}, {})", p.x, p.y, p.z)))
        }
    }
}

/// Equal lengths of two parallel arrays, or an error naming both.
pub(crate) fn check_len(field: &str, len: usize, other: &str, other_len: usize) -> Result<()> {
    if len == other_len { Ok(()) } else { Err(MeasureError::length(field, len, other, other_len)) }
}

/// A finite number, or an error naming it.
pub(crate) fn check_finite(field: &str, value: f64) -> Result<()> {
    if value.is_finite() { Ok(()) } else { Err(MeasureError::invalid(field, format!("not finite: {value}"))) }
}

/// A finite, strictly positive number, or an error naming it.
pub(crate) fn check_positive(field: &str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(MeasureError::invalid(field, format!("must be a positive number, got {value}")))
    }
}

#[cfg(test)]
pub(crate) mod testutil;
