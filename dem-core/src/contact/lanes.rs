//! The contact law without branches, for one lane of a loop that the compiler runs several
//! contacts at a time through (eight in the lanes of an AVX-512 register, four with AVX2, two
//! with SSE2).
//!
//! [`contact_force`] is a chain of about 450 dependent instructions per contact, with the pair
//! geometry around it: more than the core's reorder buffer holds, so one contact hardly overlaps
//! the next, and the pair pass waits on each contact's chain in turn. [`law`] is the same law
//! written so that a loop over contacts laid out field by field vectorises: both sides of each
//! choice are computed and one is kept, and the JKR solve takes a fixed number of masked Newton
//! steps.
//!
//! Each expression is written in the order of its counterpart in [`contact_force`],
//! [`super::jkr`] and nalgebra's products (a dot product is (x·x + y·y) + z·z), with no fused
//! multiply–adds (Rust never forms them on its own), so every lane rounds as [`contact_force`]
//! does and a contact gets the same bits either way, whatever vector width the machine has.
//! [`law`] takes only the common case: a formed contact above its break-off overlap whose JKR solve
//! starts warm from the last step's radius and stops within [`NEWTON_STEPS`] steps. For any other
//! contact (one that forms, breaks or starts cold) it says so, and the caller evaluates that
//! contact with [`contact_force`].

use super::hertz_mindlin::PairConstants;
#[cfg(doc)]
use super::hertz_mindlin::contact_force;
use super::jkr::STEP_TOLERANCE;

/// Newton steps [`law`] takes for the JKR contact radius. Warm-started from the last step's
/// radius, the solve stops after one for 42 % of the contacts, after two for 98.6 % and after
/// three for all but 0.16 % (counted over the 5,000-sphere peer benchmark, 49.3 M contact
/// results); a contact that has not stopped after these is solved again by [`contact_force`].
pub const NEWTON_STEPS: usize = 3;

/// One contact's input: the fields of a [`super::ContactInput`] and of its
/// [`super::ContactState`].
#[derive(Debug, Clone, Copy)]
pub struct LaneInput {
    /// Overlap, m.
    pub overlap: f64,
    /// Unit normal from j towards i.
    pub normal: [f64; 3],
    /// Velocity of i relative to j at the contact point, m/s.
    pub velocity: [f64; 3],
    /// Equivalent radius R*, m.
    pub r_star: f64,
    /// Equivalent mass m*, kg.
    pub m_star: f64,
    /// The state's tangential spring, m.
    pub tangential: [f64; 3],
    /// The state's √a of the last step, m^½.
    pub warm: f64,
    /// The state's break-off overlap, m (positive while the contact has not formed).
    pub breakoff: f64,
}

/// One contact's result: the fields of a [`super::ContactForce`] and the new state.
#[derive(Debug, Clone, Copy)]
pub struct LaneOutput {
    /// The contact is the common case and the result holds; otherwise it is garbage, and the
    /// contact is for [`contact_force`].
    pub ok: bool,
    /// Total force on i, N.
    pub force: [f64; 3],
    /// Normal force, N.
    pub normal_force: f64,
    /// Elastic normal force, N.
    pub elastic_normal_force: f64,
    /// Contact radius, m.
    pub contact_radius: f64,
    /// At the Coulomb limit.
    pub sliding: bool,
    /// The new tangential spring, m.
    pub tangential: [f64; 3],
    /// The new √a, m^½.
    pub root_contact_radius: f64,
}

/// `if m { x } else { y }` of values already computed: a blend, not a branch.
#[inline(always)]
pub fn pick(m: bool, x: f64, y: f64) -> f64 {
    if m { x } else { y }
}

/// `[f(0), f(1), f(2)]`, written out. Not `[0, 1, 2].map(f)`: the array's `map` goes through a
/// generic helper that the compiler may leave out of line, depending on how the crate is split
/// into code-generation units, and a call in the loop stops it from being vectorised (measured:
/// an unrelated change elsewhere in the crate left the batch loop scalar and the whole step 1.5
/// times slower).
#[inline(always)]
pub fn each(f: impl Fn(usize) -> f64) -> [f64; 3] {
    [f(0), f(1), f(2)]
}

/// (x·x + y·y) + z·z, as nalgebra's dot product.
#[inline(always)]
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// a × b, as nalgebra's.
#[inline(always)]
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// The law of [`contact_force`] for one contact, without branches. `ADHESIVE` is
/// `c.adhesion > 0`, which the caller knows for the whole loop.
#[inline(always)]
pub fn law<const ADHESIVE: bool>(c: &PairConstants, dt: f64, inp: &LaneInput) -> LaneOutput {
    let delta = inp.overlap;
    let common = (inp.breakoff <= 0.0) & (delta >= inp.breakoff);
    let inv_r = 1.0 / inp.r_star;
    let (root_a, solved) = if ADHESIVE {
        // jkr::solve_root from the warm start, at most NEWTON_STEPS steps.
        let adh = c.adhesion;
        let f = |s: f64| s * s * s * s * inv_r - adh * s - delta;
        let df = |s: f64| 4.0 * s * s * s * inv_r - adh;
        let mut s = inp.warm;
        let valid = (s > 0.0) & (df(s) > 0.0);
        let mut done = false;
        for _ in 0..NEWTON_STEPS {
            let d = df(s);
            let flat = d <= 0.0;
            let step = f(s) / d;
            let next = s - step;
            let converged = 6.0 * next * inv_r * step * step <= STEP_TOLERANCE * d;
            s = pick(done | flat, s, next);
            done = done | flat | converged;
        }
        (s, valid & done)
    } else {
        ((inp.r_star * delta.max(0.0)).sqrt().sqrt(), true)
    };
    let a = root_a * root_a;
    let n = inp.normal;
    let v = inp.velocity;
    let a32 = root_a * root_a * root_a;
    let f_el = a32 * (4.0 / 3.0 * c.e_star * inv_r * a32 - c.jkr_attraction);
    let s_n = 2.0 * c.e_star * a;
    let s_t = 8.0 * c.g_star * a;
    let v_n = dot(v, n);
    let v_t = [v[0] - n[0] * v_n, v[1] - n[1] * v_n, v[2] - n[2] * v_n];
    let root_n = (s_n * inp.m_star).sqrt();
    let f_n = f_el - c.damping * root_n * v_n;

    // The stored spring turned into the tangent plane, its length kept.
    let t = inp.tangential;
    let old2 = dot(t, t);
    let tn = dot(t, n);
    let p = [t[0] - n[0] * tn, t[1] - n[1] * tn, t[2] - n[2] * tn];
    let now2 = dot(p, p);
    let stretch = (old2 / now2).sqrt();
    let (turn, keep) = (old2 > 0.0, now2 > 0.0);
    let t = each(|i| pick(turn, pick(keep, p[i] * stretch, 0.0), t[i]) + v_t[i] * dt);
    let spring = each(|i| -t[i] * s_t);
    let limit = c.static_friction * f_el.abs();
    let limit2 = limit * limit;
    let spring2 = dot(spring, spring);
    // Gross sliding: the Coulomb force along the spring, and the spring rewound.
    let slide = spring2 > limit2;
    // Otherwise spring and damping, capped too.
    let coef = c.damping * root_n * c.shear_ratio;
    let total = each(|i| spring[i] - v_t[i] * coef);
    let norm2 = dot(total, total);
    let cap = norm2 > limit2;
    // The factor to the Coulomb limit of the spring when sliding, else of spring and damping:
    // only one of the two is ever used, so the square root and division are taken once, of the
    // length that is. The batch loop is bound by its divisions and square roots (seventeen per
    // cohesive contact, two of them here for the unused factor).
    let scale = limit / pick(slide, spring2, norm2).sqrt();
    let f_t = each(|i| pick(slide, spring[i] * scale, pick(cap, total[i] * scale, total[i])));
    LaneOutput {
        ok: common & solved,
        force: each(|i| n[i] * f_n + f_t[i]),
        normal_force: f_n,
        elastic_normal_force: f_el,
        contact_radius: a,
        sliding: slide | cap,
        tangential: each(|i| pick(slide, t[i] * scale, t[i])),
        root_contact_radius: root_a,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{ContactInput, ContactState, contact_force};
    use crate::factory::SplitMix64;
    use crate::material::{PairParams, paper_soil};
    use crate::math::Vec3;

    fn arr(v: Vec3) -> [f64; 3] {
        [v.x, v.y, v.z]
    }

    #[test]
    fn the_branch_free_law_gives_the_contact_laws_bits_and_flags_the_rest() {
        let s = paper_soil();
        let mut rng = SplitMix64::new(7);
        for gamma in [0.0, 0.02, 0.3] {
            let p =
                PairParams { restitution: 0.3, static_friction: 0.5, rolling_friction: 0.01, surface_energy: gamma };
            let c = PairConstants::new(&s, &s, &p);
            let (mut common, mut flagged) = (0, 0);
            for _ in 0..2000 {
                let inp = ContactInput {
                    overlap: 4e-6 * rng.next_f64() - 0.4e-6,
                    normal: Vec3::new(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0))
                        .normalize(),
                    relative_velocity: Vec3::new(
                        rng.uniform(-1.0, 1.0),
                        rng.uniform(-1.0, 1.0),
                        rng.uniform(-1.0, 1.0),
                    ) * 0.01,
                    r_star: 1e-3 * (0.5 + rng.next_f64()),
                    m_star: 1e-5 * (0.5 + rng.next_f64()),
                    dt: 1e-6,
                };
                // A contact formed earlier, last evaluated a little apart from this step (as in a
                // run), with some tangential history; or, now and then, a fresh or a cold one.
                let mut st = ContactState::default();
                let _ = contact_force(&c, &ContactInput { overlap: 1e-6, ..inp }, &mut st);
                let _ = contact_force(
                    &c,
                    &ContactInput { overlap: inp.overlap + 2e-9 * rng.uniform(-1.0, 1.0), ..inp },
                    &mut st,
                );
                st.tangential = Vec3::new(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0))
                    * 1e-7
                    * rng.next_f64();
                match rng.next_f64() {
                    x if x < 0.05 => st = ContactState::default(),
                    x if x < 0.1 => st.root_contact_radius = 0.0,
                    _ => {}
                }
                let lane = LaneInput {
                    overlap: inp.overlap,
                    normal: arr(inp.normal),
                    velocity: arr(inp.relative_velocity),
                    r_star: inp.r_star,
                    m_star: inp.m_star,
                    tangential: arr(st.tangential),
                    warm: f64::from(st.root_contact_radius),
                    breakoff: st.breakoff(),
                };
                let got = if gamma > 0.0 { law::<true>(&c, inp.dt, &lane) } else { law::<false>(&c, inp.dt, &lane) };
                let want = contact_force(&c, &inp, &mut st);
                if !got.ok {
                    flagged += 1;
                    continue;
                }
                common += 1;
                let want = want.expect("a common contact has a force");
                assert_eq!(got.force, arr(want.force));
                assert_eq!(got.normal_force.to_bits(), want.normal_force.to_bits());
                assert_eq!(got.elastic_normal_force.to_bits(), want.elastic_normal_force.to_bits());
                assert_eq!(got.contact_radius.to_bits(), want.contact_radius.to_bits());
                assert_eq!(got.sliding, want.sliding);
                assert_eq!(got.tangential, arr(st.tangential));
                assert_eq!(got.root_contact_radius as f32, st.root_contact_radius);
            }
            assert!(common > 1500, "γ = {gamma}: most contacts are the common case ({common})");
            assert!(flagged > 100, "γ = {gamma}: the fresh, cold and broken ones are flagged ({flagged})");
        }
    }
}
