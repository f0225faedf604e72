//! A calibration file: stages of Box–Behnken campaigns, each fixing the previous stage's optimum,
//! then a field check at the calibrated set.

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use wire::FactorSpec;

/// The paper's calibration, the default.
pub const PAPER: &str = include_str!("../../../../examples/calibrations/paper.toml");

/// A whole calibration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Calibration {
    /// A name; campaigns are named after it, which is how a second invocation finds them.
    pub name: String,
    /// `paper`, `quick` or `tiny`.
    #[serde(default = "quick")]
    pub preset: String,
    /// Seed of the first run of each stage.
    #[serde(default = "one")]
    pub seed: u64,
    /// Parameters held in every stage.
    #[serde(default)]
    pub fixed: BTreeMap<String, f64>,
    /// The stages, in order.
    pub stages: Vec<Stage>,
    /// The field check at the calibrated set (none when absent).
    #[serde(default)]
    pub field: Option<FieldCheck>,
}

/// One stage: a Box–Behnken campaign on one trial with its measured target.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stage {
    /// For people.
    pub name: String,
    /// `repose` or `slide` (or `field`).
    pub trial: String,
    /// The factors and their ranges.
    pub factors: Vec<FactorSpec>,
    /// The measured value to hit.
    pub target: f64,
    /// Its measured standard deviation, if known.
    #[serde(default)]
    pub spread: Option<f64>,
    /// Centre points (default as Design-Expert).
    #[serde(default)]
    pub center_points: Option<usize>,
    /// Replicate seeds of the verification at the optimum.
    #[serde(default = "three")]
    pub verify_seeds: u32,
    /// Parameters held in this stage only.
    #[serde(default)]
    pub fixed: BTreeMap<String, f64>,
}

/// The field soil-throwing check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FieldCheck {
    /// Replicate seeds.
    #[serde(default = "one_u32")]
    pub seeds: u32,
}

fn quick() -> String {
    "quick".into()
}
fn one() -> u64 {
    1
}
fn one_u32() -> u32 {
    1
}
fn three() -> u32 {
    3
}

impl Calibration {
    /// Reads a calibration file (TOML), or the paper's when `None`.
    pub fn load(path: Option<&std::path::Path>) -> Result<Calibration> {
        let (text, what) = match path {
            Some(p) => {
                (std::fs::read_to_string(p).with_context(|| format!("read {}", p.display()))?, p.display().to_string())
            }
            None => (PAPER.to_string(), "the built-in paper calibration".to_string()),
        };
        let c: Calibration = toml::from_str(&text).with_context(|| format!("{what}: not a calibration file"))?;
        anyhow::ensure!(!c.stages.is_empty(), "{what}: stages: at least one stage is needed");
        Ok(c)
    }

    /// The name of stage `i`'s campaign (unique per calibration and preset).
    pub fn stage_campaign(&self, i: usize) -> String {
        format!("{} [{}] stage {}: {}", self.name, self.preset, i + 1, self.stages[i].name)
    }

    /// The name of the field check's campaign.
    pub fn field_campaign(&self) -> String {
        format!("{} [{}] field check", self.name, self.preset)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_calibration_has_table_1_and_table_2() {
        let c = Calibration::load(None).unwrap();
        assert_eq!(c.stages.len(), 2);
        assert_eq!(c.stages[0].factors.len(), 4);
        assert_eq!(c.stages[1].factors.len(), 3);
        assert_eq!((c.stages[0].target, c.stages[1].target), (35.5, 31.5));
        assert_eq!(c.stages[0].factors[1].low, 0.32);
        assert!(c.field.is_some());
    }
}
