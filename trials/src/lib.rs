//! The calibration trials of the paper, run on the DEM core and measured automatically: the
//! cylinder-lift angle of repose, the tilting-plate sliding angle and the rotary soil-throwing
//! field test. A trial is a library call (the worker uses it) and a CLI command
//! (`demcal trial repose|slide|field`).
//!
//! ```no_run
//! use trials::{Preset, SoilParams, TrialConfig, run_trial, TrialKind};
//! let mut params = SoilParams::default();
//! params.set("soil_soil.rolling_friction", 0.155).unwrap();
//! let mut cfg = TrialConfig {
//!     preset: Preset::Tiny,
//!     params,
//!     seed: 1,
//!     out_dir: "out/repose".into(),
//!     vtk: false,
//!     progress: &mut |p| { eprintln!("{:.0}%", 100.0 * p.fraction); std::ops::ControlFlow::Continue(()) },
//! };
//! let report = run_trial(TrialKind::Repose, &mut cfg).unwrap();
//! println!("{:?} degrees", report.response);
//! ```

pub mod error;
pub mod measure;
pub mod params;
pub mod picture;
pub mod preset;
pub mod report;
pub mod setup;
pub mod trial;

pub use error::TrialError;
pub use params::SoilParams;
pub use preset::Preset;
pub use report::{Measurement, Progress, RunStats, TrialKind, TrialReport};
pub use trial::TrialConfig;

/// Runs one trial.
pub fn run_trial(kind: TrialKind, cfg: &mut TrialConfig<'_>) -> Result<TrialReport, TrialError> {
    match kind {
        TrialKind::Repose => trial::repose::run(cfg),
        TrialKind::Slide => trial::slide::run(cfg),
        TrialKind::Field => trial::field::run(cfg),
    }
}
