//! Materials and the per-pair contact parameter table, with EDEM's meaning for every number.

use crate::error::{DemError, Result};
use serde::{Deserialize, Serialize};

/// A bulk material (soil, Q235 steel). Particles and walls each have one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// Name, as used in pair tables and parameter names (`soil`, `steel`).
    pub name: String,
    /// Particle density ρ, kg/m³ (the paper's soil: 1061.4). Ignored for walls.
    pub density: f64,
    /// Shear modulus G, Pa (the paper's soil: 2.73 MPa; Q235: 79.2 GPa).
    pub shear_modulus: f64,
    /// Poisson's ratio ν, dimensionless, in [0, 0.5).
    pub poisson: f64,
}

impl Material {
    /// A checked material.
    pub fn new(name: impl Into<String>, density: f64, shear_modulus: f64, poisson: f64) -> Result<Self> {
        let m = Material { name: name.into(), density, shear_modulus, poisson };
        m.validate()?;
        Ok(m)
    }

    /// Checks ranges; errors name the material and the field.
    pub fn validate(&self) -> Result<()> {
        let name = |f: &str| format!("material {}: {f}", self.name);
        if !(self.density.is_finite() && self.density > 0.0) {
            return Err(DemError::invalid(name("density"), format!("must be positive, got {}", self.density)));
        }
        if !(self.shear_modulus.is_finite() && self.shear_modulus > 0.0) {
            return Err(DemError::invalid(
                name("shear_modulus"),
                format!("must be positive, got {}", self.shear_modulus),
            ));
        }
        if !(self.poisson.is_finite() && (0.0..0.5).contains(&self.poisson)) {
            return Err(DemError::invalid(name("poisson"), format!("must be in [0, 0.5), got {}", self.poisson)));
        }
        Ok(())
    }

    /// Young's modulus E = 2G(1 + ν), Pa.
    pub fn youngs_modulus(&self) -> f64 {
        2.0 * self.shear_modulus * (1.0 + self.poisson)
    }
}

/// Contact parameters for one pair of materials (soil–soil, soil–Q235 steel). Pairs are set
/// explicitly, as in EDEM calibration studies, not derived by a combining rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairParams {
    /// Coefficient of restitution e, dimensionless, in (0, 1]; sets the normal and tangential
    /// damping through β = ln e / √(ln²e + π²).
    pub restitution: f64,
    /// Static friction coefficient μs: the Coulomb limit of the tangential force, μs·|Fn|.
    pub static_friction: f64,
    /// Rolling friction coefficient μr (EDEM type A, constant directional torque μr·|Fn|·Rᵢ).
    pub rolling_friction: f64,
    /// JKR surface energy γ, J/m² (EDEM's γ: the work of adhesion is 2γ). Zero disables cohesion.
    pub surface_energy: f64,
}

impl PairParams {
    /// Checks ranges; `pair` names the pair in errors (`soil–steel`).
    pub fn validate(&self, pair: &str) -> Result<()> {
        let name = |f: &str| format!("{pair}.{f}");
        if !(self.restitution.is_finite() && self.restitution > 0.0 && self.restitution <= 1.0) {
            return Err(DemError::invalid(name("restitution"), format!("must be in (0, 1], got {}", self.restitution)));
        }
        for (f, v) in [
            ("static_friction", self.static_friction),
            ("rolling_friction", self.rolling_friction),
            ("surface_energy", self.surface_energy),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(DemError::invalid(name(f), format!("must be finite and non-negative, got {v}")));
            }
        }
        Ok(())
    }
}

/// All materials and the symmetric table of pair parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MaterialTable {
    materials: Vec<Material>,
    /// Row-major n×n, symmetric; `None` until set.
    pairs: Vec<Option<PairParams>>,
}

impl MaterialTable {
    /// A table of checked materials with no pairs set yet.
    pub fn new(materials: Vec<Material>) -> Result<Self> {
        for (i, m) in materials.iter().enumerate() {
            m.validate()?;
            if materials[..i].iter().any(|o| o.name == m.name) {
                return Err(DemError::invalid(format!("material {}", m.name), "name is used twice"));
            }
        }
        let n = materials.len();
        Ok(MaterialTable { materials, pairs: vec![None; n * n] })
    }

    /// Number of materials.
    pub fn len(&self) -> usize {
        self.materials.len()
    }

    /// Whether there are no materials.
    pub fn is_empty(&self) -> bool {
        self.materials.is_empty()
    }

    /// Material `i`.
    pub fn material(&self, i: usize) -> &Material {
        &self.materials[i]
    }

    /// Index of a material by name.
    pub fn index(&self, name: &str) -> Result<usize> {
        self.materials.iter().position(|m| m.name == name).ok_or_else(|| {
            DemError::invalid(
                format!("material {name}"),
                format!(
                    "not defined; materials are {}",
                    self.materials.iter().map(|m| m.name.as_str()).collect::<Vec<_>>().join(", ")
                ),
            )
        })
    }

    /// Sets the parameters of the pair (i, j), both ways.
    pub fn set_pair(&mut self, i: usize, j: usize, p: PairParams) -> Result<()> {
        let n = self.len();
        for k in [i, j] {
            if k >= n {
                return Err(DemError::Missing { kind: "material", index: k, count: n });
            }
        }
        p.validate(&format!("{}_{}", self.materials[i].name, self.materials[j].name))?;
        self.pairs[i * n + j] = Some(p);
        self.pairs[j * n + i] = Some(p);
        Ok(())
    }

    /// Parameters of the pair (i, j); an error names the pair when it was never set.
    pub fn pair(&self, i: usize, j: usize) -> Result<PairParams> {
        self.pairs[i * self.len() + j].ok_or_else(|| {
            DemError::invalid(
                format!("{}_{}", self.materials[i].name, self.materials[j].name),
                "pair parameters are not set (restitution, static_friction, rolling_friction, surface_energy)",
            )
        })
    }
}

/// Equivalent Young's modulus, paper eq. (4): 1/E* = (1 − νᵢ²)/Eᵢ + (1 − νⱼ²)/Eⱼ.
pub fn equivalent_youngs(a: &Material, b: &Material) -> f64 {
    1.0 / ((1.0 - a.poisson.powi(2)) / a.youngs_modulus() + (1.0 - b.poisson.powi(2)) / b.youngs_modulus())
}

/// Equivalent shear modulus of the Mindlin tangential spring: 1/G* = (2 − νᵢ)/Gᵢ + (2 − νⱼ)/Gⱼ.
///
/// The paper's eq. (10) prints G* = (2 − νᵢ²)/Gᵢ + (2 − νⱼ²)/Gⱼ, which is misprinted twice: the
/// left side is 1/G*, and Mindlin's compliance has (2 − ν), not (2 − ν²). This is the form EDEM
/// and LIGGGHTS use.
pub fn equivalent_shear(a: &Material, b: &Material) -> f64 {
    1.0 / ((2.0 - a.poisson) / a.shear_modulus + (2.0 - b.poisson) / b.shear_modulus)
}

/// Damping ratio from restitution, paper eq. (8): β = ln e / √(ln²e + π²), in (−1, 0].
pub fn damping_beta(restitution: f64) -> f64 {
    if restitution >= 1.0 {
        return 0.0;
    }
    let l = restitution.ln();
    l / (l * l + std::f64::consts::PI.powi(2)).sqrt()
}

/// The paper's soil (§2.2): density 1061.4 kg/m³, G = 2.73 MPa, ν = 0.25.
pub fn paper_soil() -> Material {
    Material { name: "soil".into(), density: 1061.4, shear_modulus: 2.73e6, poisson: 0.25 }
}

/// Q235 steel (§2.2): G = 79.2 GPa, ν = 0.3; density 7850 kg/m³ (not used for walls).
pub fn q235_steel() -> Material {
    Material { name: "steel".into(), density: 7850.0, shear_modulus: 7.92e10, poisson: 0.3 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equivalent_moduli_of_identical_materials() {
        let s = paper_soil();
        let e = s.youngs_modulus();
        assert!((equivalent_youngs(&s, &s) - e / (2.0 * (1.0 - 0.0625))).abs() < 1e-6 * e);
        assert!((equivalent_shear(&s, &s) - s.shear_modulus / (2.0 * 1.75)).abs() < 1e-9 * s.shear_modulus);
    }

    #[test]
    fn beta_is_zero_for_elastic_and_tends_to_minus_one_for_plastic() {
        assert_eq!(damping_beta(1.0), 0.0);
        assert!(damping_beta(1e-12) < -0.99);
        assert!((damping_beta(0.5) + 0.2155).abs() < 1e-4);
    }

    #[test]
    fn bad_parameters_are_refused_with_the_pair_and_field_named() {
        let mut t = MaterialTable::new(vec![paper_soil(), q235_steel()]).unwrap();
        let p = PairParams { restitution: 1.2, static_friction: 0.5, rolling_friction: 0.1, surface_energy: 0.0 };
        let e = t.set_pair(0, 1, p).unwrap_err().to_string();
        assert!(e.starts_with("soil_steel.restitution: must be in (0, 1]"), "{e}");
        assert!(t.pair(0, 0).unwrap_err().to_string().contains("soil_soil"));
        assert!(Material::new("x", 1.0, 1.0, 0.5).is_err());
    }
}
