//! The material and contact parameters of a trial, each settable by its name.
//!
//! Names are `<pair>.<parameter>` for the contact parameters of Tables 1 and 2 of the paper
//! (`soil_soil.rolling_friction`, `soil_steel.static_friction`) and `<material>.<property>` for the
//! bulk properties of §2.2 (`soil.shear_modulus`). A campaign varies its factors through these
//! names, and `demcal trial --set name=value` takes the same. Defaults are the paper's calibrated
//! set (Table 6) on its soil and Q235 steel, so a trial run without `--set` is the paper's
//! verification run.

use crate::error::TrialError;
use dem_core::{Material, MaterialTable, PairParams};
use serde::{Deserialize, Serialize};

/// Contact parameters of one pair of materials, as EDEM names them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PairSet {
    /// Coefficient of restitution e, in (0, 1].
    pub restitution: f64,
    /// Static friction coefficient μs, ≥ 0.
    pub static_friction: f64,
    /// Rolling friction coefficient μr (EDEM type A), ≥ 0.
    pub rolling_friction: f64,
    /// JKR surface energy γ, J/m², ≥ 0 (at the paper's 1 mm particle scale; presets that coarsen
    /// the particles scale it, see [`crate::preset`]).
    pub surface_energy: f64,
}

/// Bulk properties of a material.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSet {
    /// Particle density, kg/m³.
    pub density: f64,
    /// Shear modulus, Pa.
    pub shear_modulus: f64,
    /// Poisson's ratio.
    pub poisson: f64,
}

/// Everything a trial needs to know about its soil and steel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SoilParams {
    /// The soil (§2.2: 1061.4 kg/m³, 2.73 MPa, 0.25).
    pub soil: MaterialSet,
    /// Q235 steel (§2.2: 79.2 GPa, 0.3; density 7850 kg/m³, unused for walls).
    pub steel: MaterialSet,
    /// Soil–soil contacts (Table 1's factors; Table 6: γ 0.2, μs 0.596, μr 0.01, e 0.207).
    pub soil_soil: PairSet,
    /// Soil–steel contacts (Table 2's factors; Table 6: μs 0.589, μr 0.146, e 0.369; no cohesion,
    /// as in the paper).
    pub soil_steel: PairSet,
}

impl Default for SoilParams {
    /// The paper's soil and steel with its calibrated contact parameters (Table 6).
    fn default() -> Self {
        SoilParams {
            soil: MaterialSet { density: 1061.4, shear_modulus: 2.73e6, poisson: 0.25 },
            steel: MaterialSet { density: 7850.0, shear_modulus: 7.92e10, poisson: 0.3 },
            soil_soil: PairSet {
                restitution: 0.207,
                static_friction: 0.596,
                rolling_friction: 0.01,
                surface_energy: 0.2,
            },
            soil_steel: PairSet {
                restitution: 0.369,
                static_friction: 0.589,
                rolling_friction: 0.146,
                surface_energy: 0.0,
            },
        }
    }
}

/// The parameter names, in the order `--help` lists them.
pub const NAMES: [&str; 14] = [
    "soil_soil.surface_energy",
    "soil_soil.static_friction",
    "soil_soil.rolling_friction",
    "soil_soil.restitution",
    "soil_steel.surface_energy",
    "soil_steel.static_friction",
    "soil_steel.rolling_friction",
    "soil_steel.restitution",
    "soil.density",
    "soil.shear_modulus",
    "soil.poisson",
    "steel.density",
    "steel.shear_modulus",
    "steel.poisson",
];

impl SoilParams {
    fn slot(&mut self, name: &str) -> Option<&mut f64> {
        let (group, field) = name.split_once('.')?;
        match group {
            "soil_soil" | "soil_steel" => {
                let p = if group == "soil_soil" { &mut self.soil_soil } else { &mut self.soil_steel };
                match field {
                    "restitution" => Some(&mut p.restitution),
                    "static_friction" => Some(&mut p.static_friction),
                    "rolling_friction" => Some(&mut p.rolling_friction),
                    "surface_energy" => Some(&mut p.surface_energy),
                    _ => None,
                }
            }
            "soil" | "steel" => {
                let m = if group == "soil" { &mut self.soil } else { &mut self.steel };
                match field {
                    "density" => Some(&mut m.density),
                    "shear_modulus" => Some(&mut m.shear_modulus),
                    "poisson" => Some(&mut m.poisson),
                    _ => None,
                }
            }
            _ => None,
        }
    }

    /// The value of a named parameter.
    pub fn get(&self, name: &str) -> Result<f64, TrialError> {
        let mut copy = *self;
        copy.slot(name).map(|v| *v).ok_or_else(|| unknown(name))
    }

    /// Sets a named parameter, checking its range; nothing changes on error.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), TrialError> {
        let mut next = *self;
        *next.slot(name).ok_or_else(|| unknown(name))? = value;
        next.validate_one(name)?;
        *self = next;
        Ok(())
    }

    /// Applies `name=value` assignments in order (the CLI's `--set`).
    pub fn apply(&mut self, assignments: &[String]) -> Result<(), TrialError> {
        for a in assignments {
            let (name, value) = a.split_once('=').ok_or_else(|| TrialError::Parameter {
                name: a.clone(),
                reason: "expected name=value, for example soil_soil.rolling_friction=0.05".into(),
            })?;
            let v: f64 = value.trim().parse().map_err(|_| TrialError::Parameter {
                name: name.trim().into(),
                reason: format!("{value:?} is not a number"),
            })?;
            self.set(name.trim(), v)?;
        }
        Ok(())
    }

    fn validate_one(&self, name: &str) -> Result<(), TrialError> {
        let v = self.get(name)?;
        let bad = |reason: &str| Err(TrialError::Parameter { name: name.into(), reason: format!("{v}: {reason}") });
        if !v.is_finite() {
            return bad("must be finite");
        }
        match name.split_once('.').map(|(_, f)| f) {
            Some("restitution") if !(v > 0.0 && v <= 1.0) => bad("restitution must lie in (0, 1]"),
            Some("static_friction" | "rolling_friction" | "surface_energy") if v < 0.0 => bad("must be ≥ 0"),
            Some("density" | "shear_modulus") if v <= 0.0 => bad("must be positive"),
            Some("poisson") if !(0.0..0.5).contains(&v) => bad("Poisson's ratio must lie in [0, 0.5)"),
            _ => Ok(()),
        }
    }

    /// Every parameter in range, or the first one that is not.
    pub fn validate(&self) -> Result<(), TrialError> {
        NAMES.iter().try_for_each(|n| self.validate_one(n))
    }

    /// All parameters by name.
    pub fn to_named(&self) -> Vec<(&'static str, f64)> {
        NAMES.iter().map(|n| (*n, self.get(n).expect("every listed name is known"))).collect()
    }

    /// The dem-core material table: soil (index 0) and steel (index 1), with the soil–soil pair
    /// and the soil–steel pair, whose surface energy is multiplied by `cohesion_scale` (the
    /// preset's cohesion scaling; 1 at the paper's scale).
    pub fn material_table(&self, cohesion_scale: f64) -> Result<MaterialTable, TrialError> {
        self.validate()?;
        let m = |name: &str, s: &MaterialSet| Material {
            name: name.into(),
            density: s.density,
            shear_modulus: s.shear_modulus,
            poisson: s.poisson,
        };
        let mut t = MaterialTable::new(vec![m("soil", &self.soil), m("steel", &self.steel)])?;
        let p = |s: &PairSet| PairParams {
            restitution: s.restitution,
            static_friction: s.static_friction,
            rolling_friction: s.rolling_friction,
            surface_energy: s.surface_energy * cohesion_scale,
        };
        t.set_pair(0, 0, p(&self.soil_soil))?;
        t.set_pair(0, 1, p(&self.soil_steel))?;
        Ok(t)
    }
}

fn unknown(name: &str) -> TrialError {
    TrialError::Parameter { name: name.into(), reason: format!("unknown parameter (known: {})", NAMES.join(", ")) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_papers_calibrated_set_and_every_name_reads_back() {
        let p = SoilParams::default();
        assert_eq!(p.get("soil_soil.surface_energy").unwrap(), 0.2);
        assert_eq!(p.get("soil_steel.rolling_friction").unwrap(), 0.146);
        assert_eq!(p.to_named().len(), NAMES.len());
        p.validate().unwrap();
    }

    #[test]
    fn set_changes_one_parameter_and_refuses_bad_values_without_changing_anything() {
        let mut p = SoilParams::default();
        p.apply(&["soil_soil.rolling_friction=0.3".into(), "soil_steel.static_friction = 0.1".into()]).unwrap();
        assert_eq!(p.soil_soil.rolling_friction, 0.3);
        assert_eq!(p.soil_steel.static_friction, 0.1);
        let before = p;
        let e = p.set("soil_soil.restitution", 1.5).unwrap_err().to_string();
        assert!(e.contains("soil_soil.restitution") && e.contains("(0, 1]"), "{e}");
        let e = p.apply(&["soil_soil.rolling=0.1".into()]).unwrap_err().to_string();
        assert!(e.contains("soil_soil.rolling") && e.contains("unknown"), "{e}");
        let e = p.apply(&["soil.poisson=abc".into()]).unwrap_err().to_string();
        assert!(e.contains("soil.poisson") && e.contains("not a number"), "{e}");
        assert_eq!(p, before);
    }

    #[test]
    fn material_table_scales_only_the_surface_energy() {
        let t = SoilParams::default().material_table(4.0).unwrap();
        let pair = t.pair(0, 0).unwrap();
        assert!((pair.surface_energy - 0.8).abs() < 1e-15);
        assert_eq!(pair.static_friction, 0.596);
        assert_eq!(t.pair(1, 0).unwrap().surface_energy, 0.0);
    }
}
