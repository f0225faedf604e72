//! What a trial reports: progress while it runs, and its result.

use crate::measure::{FieldMeasurement, ReposeMeasurement, SlideOnset};
use crate::params::SoilParams;
use crate::preset::Preset;
use dem_core::RunOutcome;
use serde::{Deserialize, Serialize};

/// A progress report, sent every few hundredths of a simulated second (the worker streams these
/// to the server).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Progress {
    /// Fraction of the trial's time cap simulated, 0 to 1 (trials usually end earlier, when their
    /// goal is reached).
    pub fraction: f64,
    /// Simulated time, s.
    pub time_s: f64,
    /// Kinetic energy of the particles, J.
    pub kinetic_energy_j: f64,
    /// The current estimate of the trial's angle, degrees, when it has one (the plate angle of a
    /// slide trial; the pile's angle once a repose pile stands).
    pub angle_deg: Option<f64>,
    /// Wall-clock time since the run began, s.
    pub elapsed_s: f64,
}

/// Size and cost of one DEM run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunStats {
    /// Bodies (clumps) at the end.
    pub particles: usize,
    /// Bodies deleted for leaving the trial's domain (clumps that fell off the slide plate).
    #[serde(default)]
    pub lost_particles: u64,
    /// Spheres.
    pub spheres: usize,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time at the end, s.
    pub simulated_time_s: f64,
    /// Time step, s.
    pub time_step_s: f64,
    /// Wall-clock time of the stepping, s.
    pub wall_time_s: f64,
    /// How the run ended.
    pub outcome: RunOutcome,
}

/// Which trial.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrialKind {
    /// Cylinder-lift angle of repose.
    Repose,
    /// Tilting-plate sliding angle.
    Slide,
    /// Rotary soil throwing.
    Field,
}

impl TrialKind {
    /// The name the CLI and the API use.
    pub fn name(self) -> &'static str {
        match self {
            TrialKind::Repose => "repose",
            TrialKind::Slide => "slide",
            TrialKind::Field => "field",
        }
    }

    /// The trial of a name (`repose`, `slide`, `field`).
    pub fn parse(name: &str) -> Option<TrialKind> {
        [TrialKind::Repose, TrialKind::Slide, TrialKind::Field].into_iter().find(|k| k.name() == name)
    }

    /// What the response is, for tables and reports.
    pub fn response_label(self) -> &'static str {
        match self {
            TrialKind::Repose => "repose angle (°)",
            TrialKind::Slide => "sliding angle (°)",
            TrialKind::Field => "deep-layer forward displacement (mm)",
        }
    }
}

/// A trial's measurement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Measurement {
    /// The pile's angles, height and base.
    Repose(Box<ReposeMeasurement>),
    /// The onset of sliding (`None`: the sample never slid up to the largest tilt).
    Slide {
        /// The detected onset.
        onset: Option<SlideOnset>,
        /// The largest plate angle reached, degrees.
        max_angle_deg: f64,
    },
    /// Per-layer displacements.
    Field(FieldMeasurement),
}

/// The result of one trial run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialReport {
    /// Which trial.
    pub trial: TrialKind,
    /// At which scale.
    pub preset: Preset,
    /// Seed of the particle factory.
    pub seed: u64,
    /// The parameters it ran with (surface energies at the paper's scale, before the preset's
    /// cohesion scaling).
    pub params: SoilParams,
    /// The factor the preset applied to surface energies.
    pub cohesion_scale: f64,
    /// The measured response, degrees for the angle trials: the pile's mean angle, the onset
    /// angle; for the field trial the deep layer's mean forward displacement in mm. `None` when
    /// the run gave none (diverged, never slid).
    pub response: Option<f64>,
    /// The measurement in full.
    pub measurement: Option<Measurement>,
    /// Why there is no measurement, when there is none.
    pub error: Option<String>,
    /// Size and cost of the run.
    pub run: RunStats,
    /// Files written, relative to the output folder.
    pub files: Vec<String>,
}
