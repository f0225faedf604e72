//! Scales a trial runs at: the paper's, a coarse-grained one for calibration loops, and a tiny one
//! for tests of plumbing.
//!
//! Coarse-graining keeps the bulk behaviour by keeping the dimensionless groups that govern it:
//!
//! - **Friction, rolling friction, restitution** are dimensionless and kept as they are. Rolling
//!   friction type A uses each particle's own radius as its arm, so its torque scales with the
//!   particle as the other torques do.
//! - **Cohesion** is scaled to keep the macroscopic cohesion number: the bulk cohesive strength
//!   over the gravitational stress at the scale of the trial. A contact holds with the JKR pull-off
//!   force 1.5·π·γ·R*, and a cross-section carries ∝ 1/R² contacts, so the cohesive strength goes
//!   as γ/R; the gravitational stress goes as ρ·g·L with L the trial's size (the cylinder's
//!   diameter). Keeping γ/(R·L) gives γ × (R / 1 mm)·(L / L_paper), with 1 mm the paper's sphere
//!   radius its surface energies were calibrated at. (Keeping the particle-level granular Bond
//!   number, γ ∝ R², would make a coarse bed R/1 mm times too strong in bulk: a column of 2 mm
//!   clumps in a 50 mm cylinder then stands when the cylinder is lifted, where the paper's slumps.)
//! - **Geometry** (cylinder, plate, bin) stays at least ten particle diameters across, so that
//!   the wall does not set the angle, and sample masses shrink with the geometry.
//! - **Time step** follows from the particle (20 % of its Rayleigh time), so coarser particles
//!   take longer steps: that, and fewer particles, is where the time goes.
//!
//! Each trial states its geometry per preset in its own module.

use serde::{Deserialize, Serialize};

/// The paper's sphere radius, m: the scale its surface energies belong to.
pub const PAPER_RADIUS: f64 = 1e-3;

/// How large and how long a trial is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Preset {
    /// The paper's scale: 1 mm spheres, its masses and geometry. Hours per run on 2 cores; for a
    /// cluster.
    Paper,
    /// Coarse-grained: about a minute per repose run and under one per slide run on one thread,
    /// with the scaling rules of this module. What the default calibration uses.
    #[default]
    Quick,
    /// Seconds per run: for tests of plumbing, not of physics.
    Tiny,
}

impl Preset {
    /// The preset's name, as the CLI takes it.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Paper => "paper",
            Preset::Quick => "quick",
            Preset::Tiny => "tiny",
        }
    }

    /// The time step of the repose and slide trials, as a fraction of the Rayleigh time step.
    /// The paper and tiny presets keep the engine's default, 20 % (the conservative end of EDEM's
    /// 20–40 %); the quick preset, which the default calibration runs 46 times, takes 30 %, well
    /// inside that range for gravity flows of soft soil, and a third fewer steps (the
    /// calibration's 29 repose runs took 22 minutes of its 36 at 20 %).
    pub fn time_step_fraction(self) -> f64 {
        match self {
            Preset::Paper | Preset::Tiny => dem_core::timestep::DEFAULT_FRACTION,
            Preset::Quick => 0.3,
        }
    }

    /// Parses a name (`paper`, `quick`, `tiny`).
    pub fn parse(name: &str) -> Option<Preset> {
        [Preset::Paper, Preset::Quick, Preset::Tiny].into_iter().find(|p| p.name() == name)
    }
}

/// The factor on surface energies for spheres of radius `radius` (m) in a trial of size `size`
/// where the paper's is `paper_size` (any unit): (R / 1 mm)·(size / paper size), keeping the
/// macroscopic cohesion number of the paper's trial.
pub fn cohesion_scale(radius: f64, size: f64, paper_size: f64) -> f64 {
    radius / PAPER_RADIUS * (size / paper_size)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cohesion_number_is_kept_when_particles_are_coarsened_and_the_trial_shrinks() {
        // Strength ∝ pull-off (∝ γR) per contact area (∝ R²), over stress ρgL.
        let number = |gamma: f64, r: f64, l: f64| gamma * r / (r * r) / l;
        let g = 0.2;
        let paper = number(g, 1e-3, 0.07);
        let quick = number(g * cohesion_scale(2e-3, 0.05, 0.07), 2e-3, 0.05);
        assert!((paper - quick).abs() < 1e-9 * paper);
        assert_eq!(cohesion_scale(1e-3, 0.07, 0.07), 1.0);
        assert_eq!(Preset::parse("quick"), Some(Preset::Quick));
        assert_eq!(Preset::parse("huge"), None);
    }
}
