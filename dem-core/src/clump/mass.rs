//! Mass, centre of mass and principal inertia of a clump template.

use nalgebra::{Rotation3, SymmetricEigen};

use super::union_moments::union_moments;
use super::{ClumpError, ClumpTemplate};
use crate::math::{Mat3, Quat, Vec3};

/// Principal moments closer than this, relative to the largest, are treated as equal when all
/// three are: the body is isotropic and its own frame is kept (the rotation is the identity)
/// rather than an arbitrary eigenbasis. The regular tetrahedral clump integrates to moments equal
/// within ~10⁻¹⁴, and keeping its frame changes its inertia by at most this fraction.
const ISOTROPY_TOLERANCE: f64 = 1e-10;

/// Mass properties of a rigid clump for one density.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Mass, kg: density × volume of the union of the spheres.
    pub mass: f64,
    /// Volume of the union of the spheres, m³ (overlaps counted once).
    pub volume: f64,
    /// Centre of mass in the template's body frame, m.
    pub centre_of_mass: Vec3,
    /// Inertia tensor about the centre of mass in the body-frame axes, kg·m².
    pub inertia_tensor: Mat3,
    /// Principal moments of inertia about the centre of mass, kg·m², ascending (x ≤ y ≤ z).
    pub inertia_principal: Vec3,
    /// The rotation taking body-frame vectors (relative to the centre of mass) to principal-frame
    /// vectors: v_principal = body_to_principal · v_body, and
    /// R I_body Rᵀ = diag(inertia_principal) for R its matrix. The identity for isotropic bodies.
    pub body_to_principal: Quat,
}

impl ClumpTemplate {
    /// Mass properties of the union of the spheres at `density` (kg/m³).
    ///
    /// Closed form (parallel-axis theorem) when no two spheres overlap; otherwise the power-cell
    /// ray integration of `union_moments`: relative error on volume and inertia measured at
    /// 3 × 10⁻⁸ for two spheres 0.1 to 1.9 radii apart and 2 × 10⁻⁵ for nearly concentric ones.
    /// Deterministic: the same template gives the same bits on every machine.
    pub fn mass_properties(&self, density: f64) -> Result<MassProperties, ClumpError> {
        if !(density.is_finite() && density > 0.0) {
            return Err(ClumpError::BadDensity(density));
        }
        let moments = union_moments(self.spheres());
        let volume = moments.volume;
        let centre_of_mass = moments.first / volume;
        // Central second moment S = ∫(x − x̄)(x − x̄)ᵀ dV; inertia I = ρ (tr S 𝟙 − S).
        let central = moments.second - centre_of_mass * centre_of_mass.transpose() * volume;
        let inertia_tensor = (Mat3::identity() * central.trace() - central) * density;
        let inertia_tensor = (inertia_tensor + inertia_tensor.transpose()) * 0.5;
        let (inertia_principal, body_to_principal) = principal_axes(&inertia_tensor);
        Ok(MassProperties {
            mass: density * volume,
            volume,
            centre_of_mass,
            inertia_tensor,
            inertia_principal,
            body_to_principal,
        })
    }
}

/// Principal moments (ascending) and the body → principal rotation of a symmetric tensor.
fn principal_axes(inertia: &Mat3) -> (Vec3, Quat) {
    let eigen = SymmetricEigen::new(*inertia);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eigen.eigenvalues[a].total_cmp(&eigen.eigenvalues[b]));
    let moments = Vec3::new(eigen.eigenvalues[order[0]], eigen.eigenvalues[order[1]], eigen.eigenvalues[order[2]]);
    if moments.z - moments.x <= ISOTROPY_TOLERANCE * moments.z.abs() {
        return (moments, Quat::identity());
    }
    // Columns: principal axes in body coordinates; a right-handed frame, so a proper rotation.
    let mut axes = Mat3::from_columns(&[
        eigen.eigenvectors.column(order[0]).into_owned(),
        eigen.eigenvectors.column(order[1]).into_owned(),
        eigen.eigenvectors.column(order[2]).into_owned(),
    ]);
    if axes.determinant() < 0.0 {
        axes.set_column(2, &-axes.column(2));
    }
    let rotation = Rotation3::from_matrix_unchecked(axes.transpose());
    (moments, Quat::from_rotation_matrix(&rotation))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use std::f64::consts::PI;

    const RHO: f64 = 1061.4; // the paper's soil density, kg/m³

    #[test]
    fn one_sphere_has_inertia_two_fifths_m_r_squared() {
        let r = 1e-3;
        let p = ClumpTemplate::single_sphere(r).unwrap().mass_properties(RHO).unwrap();
        let mass = RHO * 4.0 / 3.0 * PI * r.powi(3);
        // Closed form: only rounding separates it from the formula.
        assert_relative_eq!(p.mass, mass, max_relative = 1e-14);
        assert_relative_eq!(p.inertia_principal, Vec3::repeat(0.4 * mass * r * r), max_relative = 1e-14);
        assert_eq!(p.centre_of_mass, Vec3::zeros());
        assert_eq!(p.body_to_principal, Quat::identity());
    }

    #[test]
    fn two_touching_spheres_match_parallel_axis_theorem() {
        let r = 1e-3;
        let t = ClumpTemplate::new("pair", vec![(Vec3::new(-r, 0.0, 0.0), r), (Vec3::new(r, 0.0, 0.0), r)]).unwrap();
        let p = t.mass_properties(RHO).unwrap();
        let m1 = RHO * 4.0 / 3.0 * PI * r.powi(3);
        let axial = 2.0 * 0.4 * m1 * r * r;
        let transverse = 2.0 * (0.4 * m1 * r * r + m1 * r * r);
        // Touching spheres do not overlap: closed form, rounding only.
        assert_relative_eq!(p.mass, 2.0 * m1, max_relative = 1e-14);
        assert_relative_eq!(p.inertia_principal, Vec3::new(axial, transverse, transverse), max_relative = 1e-13);
        assert!(p.centre_of_mass.norm() < 1e-18);
        // The ray rule agrees: the radical plane is tangent to both balls and clips nothing.
        let quad = super::super::union_moments::union_moments_with(
            t.spheres(),
            8,
            super::super::union_moments::BASE_PIECES,
            true,
        );
        assert_relative_eq!(quad.volume * RHO, 2.0 * m1, max_relative = 1e-13);
    }

    #[test]
    fn overlapping_pair_volume_matches_lens_formula() {
        // Union = 2 balls − lens; lens of equal spheres at distance d: π (4r + d)(2r − d)² / 12.
        let r = 1e-3;
        for d in [0.25 * r, r, 1.75 * r] {
            let t = ClumpTemplate::new("pair", vec![(Vec3::zeros(), r), (Vec3::new(d, 0.0, 0.0), r)]).unwrap();
            let lens = PI * (4.0 * r + d) * (2.0 * r - d).powi(2) / 12.0;
            let union = 2.0 * 4.0 / 3.0 * PI * r.powi(3) - lens;
            let p = t.mass_properties(RHO).unwrap();
            // Rule error measured below 3e-8 at these distances (see union_moments).
            assert_relative_eq!(p.volume, union, max_relative = 1e-7);
            assert_relative_eq!(p.centre_of_mass, Vec3::new(d / 2.0, 0.0, 0.0), epsilon = 1e-12 * r);
        }
    }

    #[test]
    fn principal_rotation_diagonalises_the_body_tensor() {
        let t = ClumpTemplate::new(
            "lumpy",
            vec![
                (Vec3::new(0.0, 0.0, 0.0), 1.0e-3),
                (Vec3::new(0.9e-3, 0.4e-3, 0.0), 0.8e-3),
                (Vec3::new(0.2e-3, -0.7e-3, 0.6e-3), 0.6e-3),
            ],
        )
        .unwrap();
        let p = t.mass_properties(RHO).unwrap();
        let r = p.body_to_principal.to_rotation_matrix().into_inner();
        let diag = r * p.inertia_tensor * r.transpose();
        let scale = p.inertia_principal.z;
        for i in 0..3 {
            for j in 0..3 {
                let expected = if i == j { p.inertia_principal[i] } else { 0.0 };
                // Eigen-decomposition residual: rounding relative to the largest moment.
                assert!((diag[(i, j)] - expected).abs() < 1e-12 * scale, "({i},{j}) = {}", diag[(i, j)]);
            }
        }
        assert!(p.inertia_principal.x <= p.inertia_principal.y && p.inertia_principal.y <= p.inertia_principal.z);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(12))]
        /// Volume and principal moments do not depend on where the clump sits or how it is turned.
        #[test]
        fn mass_properties_are_invariant_under_rigid_motion(
            spheres in proptest::collection::vec(((-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64), 0.5..1.0f64), 2..5),
            axis in (-1.0..1.0f64, -1.0..1.0f64, 0.1..1.0f64),
            angle in 0.0..6.0f64,
            shift in (-5.0..5.0f64, -5.0..5.0f64, -5.0..5.0f64),
        ) {
            let spheres: Vec<(Vec3, f64)> = spheres.iter().map(|&((x, y, z), r)| (Vec3::new(x, y, z), r)).collect();
            let q = Quat::from_axis_angle(&nalgebra::Unit::new_normalize(Vec3::new(axis.0, axis.1, axis.2)), angle);
            let shift = Vec3::new(shift.0, shift.1, shift.2);
            let moved: Vec<(Vec3, f64)> = spheres.iter().map(|(c, r)| (q * c + shift, *r)).collect();
            let a = ClumpTemplate::new("a", spheres).unwrap().mass_properties(1.0).unwrap();
            let b = ClumpTemplate::new("b", moved).unwrap().mass_properties(1.0).unwrap();
            // Each is within the rule's error of the truth (≤ 2e-5 even for nearly concentric
            // spheres), so they are within twice that of each other.
            assert_relative_eq!(a.volume, b.volume, max_relative = 4e-5);
            assert_relative_eq!(a.inertia_principal, b.inertia_principal, max_relative = 4e-5);
            assert_relative_eq!(q * a.centre_of_mass + shift, b.centre_of_mass, epsilon = 4e-5);
        }
    }

    #[test]
    fn bad_density_is_refused() {
        let t = ClumpTemplate::single_sphere(1e-3).unwrap();
        assert_eq!(t.mass_properties(0.0), Err(ClumpError::BadDensity(0.0)));
        assert!(t.mass_properties(f64::NAN).is_err());
    }
}
