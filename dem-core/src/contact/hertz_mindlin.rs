//! Hertz–Mindlin (no-slip) contact with JKR cohesion, in EDEM's form (paper §2.1).
//!
//! Normal: the JKR force of the contact radius a (Hertz when γ = 0), plus damping
//! Fₙᵈ = −2√(5/6)·β·√(Sₙm*)·vₙ with Sₙ = 2E*a (= 2E*√(R*δ) for Hertz).
//! Tangential: an incremental Mindlin spring Sₜ = 8G*a carrying its displacement across steps,
//! rotated into the current tangent plane each step, plus damping −2√(5/6)·β·√(Sₜm*)·vₜ;
//! the total is capped at μs·|Fₙ|, and when it slides the spring is rewound to the cap
//! (so that releasing the load does not release stored slip).

use super::jkr;
use super::restitution::edem_beta;
use crate::material::{Material, PairParams, equivalent_shear, equivalent_youngs};
use crate::math::Vec3;

/// Constants of one material pair, computed once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairConstants {
    /// Equivalent Young's modulus E*, Pa.
    pub e_star: f64,
    /// Equivalent shear modulus G*, Pa.
    pub g_star: f64,
    /// −2√(5/6)·β ≥ 0, the damping coefficient factor.
    pub damping: f64,
    /// Static friction coefficient μs.
    pub static_friction: f64,
    /// Rolling friction coefficient μr.
    pub rolling_friction: f64,
    /// JKR surface energy γ, J/m².
    pub surface_energy: f64,
    /// √(4πγ/E*), the constant of the JKR overlap law; 0 without cohesion.
    pub adhesion: f64,
    /// √(Sₜ/Sₙ) = √(4G*/E*).
    pub shear_ratio: f64,
    /// 4√(πγE*), the constant of the JKR attraction term, N/m^{3/2}.
    pub jkr_attraction: f64,
}

impl PairConstants {
    /// Constants for materials `a`, `b` with pair parameters `p`.
    pub fn new(a: &Material, b: &Material, p: &PairParams) -> Self {
        PairConstants {
            e_star: equivalent_youngs(a, b),
            g_star: equivalent_shear(a, b),
            damping: -2.0 * (5.0f64 / 6.0).sqrt() * edem_beta(p.restitution),
            static_friction: p.static_friction,
            rolling_friction: p.rolling_friction,
            surface_energy: p.surface_energy,
            adhesion: jkr::adhesion_constant(equivalent_youngs(a, b), p.surface_energy),
            shear_ratio: (4.0 * equivalent_shear(a, b) / equivalent_youngs(a, b)).sqrt(),
            jkr_attraction: 4.0 * (std::f64::consts::PI * p.surface_energy * equivalent_youngs(a, b)).sqrt(),
        }
    }

    /// The overlap below which a formed contact of equivalent radius `r_star` breaks (≤ 0).
    pub fn breakoff_overlap(&self, r_star: f64) -> f64 {
        jkr::breakoff_overlap(r_star, self.e_star, self.surface_energy)
    }
}

/// Geometry and kinematics of one contact at this step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactInput {
    /// Overlap δ = Rᵢ + Rⱼ − distance, m (negative: a gap, only for formed cohesive contacts).
    pub overlap: f64,
    /// Unit normal from j (or the wall) towards i.
    pub normal: Vec3,
    /// Velocity of i relative to j at the contact point, m/s.
    pub relative_velocity: Vec3,
    /// Equivalent radius R*, m (Rᵢ for a wall).
    pub r_star: f64,
    /// Equivalent mass m*, kg (mᵢ for a wall).
    pub m_star: f64,
    /// Time step, s.
    pub dt: f64,
}

/// What persists in a contact from step to step: 32 bytes, because every listed pair's state is
/// streamed through memory every step. The warm start and the break-off overlap are kept in single
/// precision (a warm start needs no more, and 1e-7 of the break-off gap is far below physics).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactState {
    /// Tangential spring displacement, m, in the tangent plane.
    pub tangential: Vec3,
    /// √a of the last step, m^½ (warm start of the JKR solve).
    pub root_contact_radius: f32,
    /// The overlap below which this contact breaks, m (≤ 0), fixed when it forms; positive while
    /// the contact has not formed.
    breakoff: f32,
}

impl Default for ContactState {
    /// A contact that has not formed.
    fn default() -> Self {
        ContactState { tangential: Vec3::zeros(), root_contact_radius: 0.0, breakoff: 1.0 }
    }
}

impl ContactState {
    /// The contact has formed (touched) and not yet broken.
    #[inline]
    pub fn formed(&self) -> bool {
        self.breakoff <= 0.0
    }

    /// The overlap below which this formed contact breaks, m (≤ 0).
    pub fn breakoff(&self) -> f64 {
        f64::from(self.breakoff)
    }
}

/// The force of a contact on body i.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactForce {
    /// Total force on i, N (j gets the opposite).
    pub force: Vec3,
    /// Normal force, N, positive when repulsive (elastic + damping).
    pub normal_force: f64,
    /// The elastic (Hertz/JKR) part of the normal force, N: what friction and rolling friction
    /// scale with.
    pub elastic_normal_force: f64,
    /// Contact radius a, m.
    pub contact_radius: f64,
    /// The tangential force is at the Coulomb limit.
    pub sliding: bool,
}

/// Evaluates one contact and updates its state. `None` (and a reset state) when there is no
/// contact: not yet touched, or pulled apart beyond the JKR break-off overlap.
#[inline(always)]
pub fn contact_force(c: &PairConstants, inp: &ContactInput, state: &mut ContactState) -> Option<ContactForce> {
    let delta = inp.overlap;
    if !state.formed() {
        if delta < 0.0 {
            return None;
        }
        // Without cohesion the break-off overlap is 0, which still reads as formed.
        let breakoff = (c.breakoff_overlap(inp.r_star) as f32).min(0.0);
        *state = ContactState { breakoff, ..ContactState::default() };
    } else if delta < state.breakoff() {
        *state = ContactState::default();
        return None;
    }
    // One division for the contact's 1/R*, shared by the overlap law and the force.
    let inv_r = 1.0 / inp.r_star;
    let root_a = if c.adhesion > 0.0 {
        jkr::root_contact_radius_inv(delta, inv_r, c.adhesion, f64::from(state.root_contact_radius))
    } else {
        (inp.r_star * delta.max(0.0)).sqrt().sqrt()
    };
    state.root_contact_radius = root_a as f32;
    let a = root_a * root_a;
    let n = inp.normal;
    let f_el = jkr::force_from_root_inv(root_a, inv_r, c.e_star, c.jkr_attraction);
    let s_n = 2.0 * c.e_star * a;
    let s_t = 8.0 * c.g_star * a;
    let v_n = inp.relative_velocity.dot(&n);
    let v_t = inp.relative_velocity - n * v_n;
    // √(Sₜm*) = √(Sₙm*)·√(4G*/E*): one square root for both damping coefficients.
    let root_n = (s_n * inp.m_star).sqrt();
    let f_n = f_el - c.damping * root_n * v_n;

    // Rotate the stored spring into the current tangent plane, keeping its length (one square
    // root of the ratio of the squared lengths, not two).
    let mut t = state.tangential;
    let old2 = t.norm_squared();
    if old2 > 0.0 {
        t -= n * t.dot(&n);
        let now2 = t.norm_squared();
        t = if now2 > 0.0 { t * (old2 / now2).sqrt() } else { Vec3::zeros() };
    }
    t += v_t * inp.dt;
    let spring = -t * s_t;
    // The Coulomb limit uses the elastic (Hertz/JKR) normal force, not the damped total: the
    // damping impulse of a contact integrates to zero over loading and unloading (its coefficient
    // depends on the overlap alone), so the friction impulse of a sliding impact is then exactly μs
    // times the normal impulse, as rigid-body impact theory has it, and an attractive damping force
    // near separation adds no friction.
    // Lengths are compared squared: a sticking contact (most of a pile's) takes no square root.
    let limit = c.static_friction * f_el.abs();
    let limit2 = limit * limit;
    let spring2 = spring.norm_squared();
    let (f_t, sliding) = if spring2 > limit2 {
        // Gross sliding: the force is the Coulomb force along the spring, and the spring is rewound.
        let scale = limit / spring2.sqrt();
        t *= scale;
        (spring * scale, true)
    } else {
        let total = spring - v_t * (c.damping * root_n * c.shear_ratio);
        let norm2 = total.norm_squared();
        // Damping may not push the total past the Coulomb limit either; the spring keeps its state.
        if norm2 > limit2 { (total * (limit / norm2.sqrt()), true) } else { (total, false) }
    };
    state.tangential = t;
    Some(ContactForce {
        force: n * f_n + f_t,
        normal_force: f_n,
        elastic_normal_force: f_el,
        contact_radius: a,
        sliding,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::paper_soil;

    fn constants(e: f64, mu: f64, gamma: f64) -> PairConstants {
        let s = paper_soil();
        let p = PairParams { restitution: e, static_friction: mu, rolling_friction: 0.0, surface_energy: gamma };
        PairConstants::new(&s, &s, &p)
    }

    fn input(overlap: f64, v: Vec3) -> ContactInput {
        ContactInput { overlap, normal: Vec3::z(), relative_velocity: v, r_star: 0.5e-3, m_star: 2e-6, dt: 1e-6 }
    }

    #[test]
    fn contact_state_fits_half_a_cache_line() {
        assert_eq!(std::mem::size_of::<ContactState>(), 32);
        assert!(!ContactState::default().formed());
    }

    #[test]
    fn static_hertz_force_is_four_thirds_e_star_root_r_delta_three_halves() {
        let c = constants(0.5, 0.5, 0.0);
        let mut s = ContactState::default();
        let f = contact_force(&c, &input(1e-6, Vec3::zeros()), &mut s).unwrap();
        let want = 4.0 / 3.0 * c.e_star * (0.5e-3f64).sqrt() * (1e-6f64).powf(1.5);
        assert!((f.normal_force - want).abs() < 1e-12 * want);
    }

    #[test]
    fn tangential_force_never_exceeds_the_coulomb_limit_and_the_spring_is_rewound() {
        let c = constants(0.5, 0.3, 0.0);
        let mut s = ContactState::default();
        let mut last = None;
        for _ in 0..2000 {
            last = contact_force(&c, &input(1e-6, Vec3::new(0.1, 0.0, 0.0)), &mut s);
            let f = last.unwrap();
            let ft = (f.force - Vec3::z() * f.normal_force).norm();
            assert!(ft <= 0.3 * f.elastic_normal_force.abs() * (1.0 + 1e-12));
        }
        assert!(last.unwrap().sliding);
        let f = last.unwrap();
        assert!((s.tangential.norm() * 8.0 * c.g_star * f.contact_radius - 0.3 * f.elastic_normal_force).abs() < 1e-12);
    }

    #[test]
    fn cohesive_contact_forms_only_on_touch_and_breaks_below_the_break_off_overlap() {
        let c = constants(0.5, 0.3, 0.2);
        let dc = c.breakoff_overlap(0.5e-3);
        let mut s = ContactState::default();
        assert!(contact_force(&c, &input(0.5 * dc, Vec3::zeros()), &mut s).is_none(), "no contact before touch");
        assert!(contact_force(&c, &input(0.0, Vec3::zeros()), &mut s).is_some());
        let f = contact_force(&c, &input(0.5 * dc, Vec3::zeros()), &mut s).unwrap();
        assert!(f.normal_force < 0.0, "attraction past first touch");
        assert!(contact_force(&c, &input(1.001 * dc, Vec3::zeros()), &mut s).is_none());
        assert!(!s.formed());
    }
}
