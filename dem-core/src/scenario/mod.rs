//! Scenario files: a complete DEM run described in TOML (or JSON), read into serde types and
//! built into a [`World`](crate::World).
//!
//! A scenario has the tables `[simulation]` (duration, time step, gravity, seed), `[[materials]]`,
//! `[[pairs]]` (contact parameters of each pair of materials that can touch), `[[templates]]`
//! (user clumps), `[[particles]]` (explicit bodies), `[[factories]]` (regions filled with
//! particles), `[[walls]]` (planes, plates, cylinders, boxes, STL and generated meshes, each with a
//! motion) and `[output]` (VTK and time-series intervals, probes). The format is documented in
//! `docs/scenario.md`; every field is in [`spec`] with its unit and default.
//!
//! Unknown fields are refused, parse errors keep the parser's line and column, and building
//! checks every value, naming its field path (`walls[0].shape.radius: must be positive, got -1`).
//!
//! Bodies are numbered in file order (explicit particles, then each factory's output in creation
//! order) and are never re-sorted, so probe body numbers and VTK `id`s mean what the file says.
//!
//! ```
//! use dem_core::scenario::Scenario;
//!
//! let s = Scenario::from_toml_str(r#"
//!     [simulation]
//!     duration = 0.01
//!     [[materials]]
//!     name = "soil"
//!     density = 1061.4
//!     shear_modulus = 2.73e6
//!     poisson = 0.25
//!     [[pairs]]
//!     materials = ["soil", "soil"]
//!     restitution = 0.5
//!     static_friction = 0.5
//!     [[particles]]
//!     radius = 0.002
//!     position = [0, 0, 0.01]
//!     material = "soil"
//! "#)?;
//! let world = s.build(std::path::Path::new("."))?;
//! assert_eq!(world.bodies.len(), 1);
//! # Ok::<(), dem_core::scenario::ScenarioError>(())
//! ```

mod build;
mod error;
pub mod spec;
#[cfg(test)]
mod tests;

pub(crate) use build::probe_name;
pub use error::ScenarioError;
pub use spec::*;

use serde::{Deserialize, Serialize};
use std::path::Path;

/// A complete run: what to simulate and what to write.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Duration, time step, gravity, seed.
    pub simulation: Simulation,
    /// Materials of particles and walls.
    #[serde(default)]
    pub materials: Vec<MaterialSpec>,
    /// Contact parameters per pair of materials.
    #[serde(default)]
    pub pairs: Vec<PairSpec>,
    /// User clump templates.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub templates: Vec<TemplateSpec>,
    /// Explicit bodies, numbered from 0 in this order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub particles: Vec<ParticleSpec>,
    /// Regions filled with particles, numbered after the explicit ones.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub factories: Vec<FactorySpec>,
    /// Walls.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub walls: Vec<WallSpec>,
    /// The box bodies are deleted outside of; none by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub domain: Option<DomainSpec>,
    /// What a run writes.
    #[serde(default)]
    pub output: OutputSpec,
}

impl Scenario {
    /// Reads a scenario file: JSON when the extension is `.json`, TOML otherwise. Build it with
    /// the file's folder as `base_dir` (see [`Scenario::base_dir`]).
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)
            .map_err(|e| ScenarioError::Io { path: path.display().to_string(), reason: e.to_string() })?;
        let name = path.display().to_string();
        if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("json")) {
            serde_json::from_str(&text).map_err(|e| ScenarioError::from_json(&name, e))
        } else {
            toml::from_str(&text).map_err(|e| ScenarioError::from_toml(&name, &text, e))
        }
    }

    /// A scenario from TOML text.
    pub fn from_toml_str(text: &str) -> Result<Self, ScenarioError> {
        toml::from_str(text).map_err(|e| ScenarioError::from_toml("<string>", text, e))
    }

    /// A scenario from JSON text.
    pub fn from_json_str(text: &str) -> Result<Self, ScenarioError> {
        serde_json::from_str(text).map_err(|e| ScenarioError::from_json("<string>", e))
    }

    /// The folder relative paths in a scenario file are taken from: the file's own folder.
    pub fn base_dir(path: &Path) -> &Path {
        path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."))
    }
}
