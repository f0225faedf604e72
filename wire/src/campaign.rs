//! A campaign request: which trial, which factors over which ranges, which design.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use utoipa::ToSchema;
use uuid::Uuid;

/// What `POST /api/v1/campaigns` takes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct CampaignSpec {
    /// A name for people, 1–200 characters.
    pub name: String,
    /// `repose`, `slide` or `field`.
    pub trial: String,
    /// `paper`, `quick` or `tiny` (default `quick`).
    #[serde(default = "default_preset")]
    pub preset: String,
    /// Parameters held at a value in every run, by name (`soil_soil.surface_energy`); the others
    /// keep the paper's calibrated set.
    #[serde(default)]
    pub fixed: BTreeMap<String, f64>,
    /// Take these fixed parameters from another campaign's chosen optimum (a staged calibration:
    /// the paper fixes the soil–soil set before the soil–steel campaign). Values in `fixed` win.
    #[serde(default)]
    pub fixed_from: Option<FixedFrom>,
    /// The factors varied, with their natural ranges.
    #[serde(default)]
    pub factors: Vec<FactorSpec>,
    /// The design.
    pub design: DesignSpec,
    /// Runs per design point, each with its own seed (default 1).
    #[serde(default = "one")]
    pub replicates: u32,
    /// Seed of the first run; run k (from 0, in run order) uses `seed + k` (default 1).
    #[serde(default = "one_u64")]
    pub seed: u64,
    /// Measured values the calibration aims at (at most one per trial: its response).
    #[serde(default)]
    pub targets: Vec<Target>,
}

fn default_preset() -> String {
    "quick".into()
}

fn one() -> u32 {
    1
}

fn one_u64() -> u64 {
    1
}

/// A factor: a parameter by name and its range in natural units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct FactorSpec {
    /// Parameter name, as `demcal trial --set` takes it.
    pub name: String,
    /// Natural value at coded −1.
    pub low: f64,
    /// Natural value at coded +1.
    pub high: f64,
}

/// The design of a campaign.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum DesignSpec {
    /// Box–Behnken (3–7 factors).
    BoxBehnken {
        /// Centre points (default as Design-Expert: 5 for 3–5 factors, 6 for 6–7).
        #[serde(default)]
        center_points: Option<usize>,
    },
    /// Central composite (2–8 factors).
    CentralComposite {
        /// `face_centred` (default, never leaves the ranges), `circumscribed` or `inscribed`.
        #[serde(default)]
        variant: Option<String>,
        /// Centre points (default as Design-Expert).
        #[serde(default)]
        center_points: Option<usize>,
        /// Half-fraction factorial part.
        #[serde(default)]
        half_fraction: bool,
    },
    /// Three-level full factorial (1–5 factors).
    Factorial {
        /// Extra centre points (default 0).
        #[serde(default)]
        center_points: Option<usize>,
    },
    /// Explicit points, natural units, one value per factor.
    Points {
        /// The points.
        points: Vec<Vec<f64>>,
    },
    /// A verification: the fixed parameter set run with `seeds` replicate seeds (no factors).
    Verification {
        /// Number of replicate seeds, 1–100.
        seeds: u32,
    },
}

/// Where a staged campaign's fixed parameters come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct FixedFrom {
    /// The earlier campaign.
    pub campaign: Uuid,
    /// Which of its solutions, by rank (default: the one chosen, else 1).
    #[serde(default)]
    pub rank: Option<usize>,
}

/// A measured value to hit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Target {
    /// The measured value, in the trial's unit (degrees for repose and slide).
    pub value: f64,
    /// Its measured standard deviation, if known.
    #[serde(default)]
    pub spread: Option<f64>,
}
