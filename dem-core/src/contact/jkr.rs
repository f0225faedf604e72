//! JKR cohesion in EDEM's form (Johnson, Kendall & Roberts 1971; paper eq. 1).
//!
//! With contact radius a, equivalent radius R*, modulus E* and surface energy γ (EDEM's γ, so the
//! work of adhesion is 2γ):
//!
//!   F(a) = 4E*a³/(3R*) − 4√(πγE*)·a^{3/2},    δ(a) = a²/R* − √(4πγa/E*).
//!
//! The force is positive when repulsive. Under displacement control the contact survives past the
//! force minimum (the pull-off force 3πγR*) down to the overlap where δ(a) turns,
//! a_c = (πγR*²/(4E*))^{1/3}, δ_c = −3a_c²/R*: that is the break-off overlap. A contact forms only
//! on touch (δ ≥ 0); once formed it holds until δ < δ_c. With γ = 0 this is Hertz: a = √(R*δ).

/// Contact radius a on the stable branch (a ≥ a_c) for overlap `delta` ≥ δ_c, m.
///
/// Solves s⁴/R − c·s − δ = 0 for s = √a, c = √(4πγ/E*), by Newton's method. The function is
/// convex in s, so Newton started to the right of the root converges monotonically; `warm` (the
/// previous step's a) is used when it lies to the right, which it almost always does for a slowly
/// changing overlap.
pub fn contact_radius(delta: f64, r_star: f64, e_star: f64, gamma: f64, warm: f64) -> f64 {
    if gamma <= 0.0 {
        return (r_star * delta.max(0.0)).sqrt();
    }
    let s = solve_root(delta, 1.0 / r_star, adhesion_constant(e_star, gamma), warm.max(0.0).sqrt(), EXACT_TOLERANCE);
    s * s
}

/// c = √(4πγ/E*), the constant of the JKR overlap law δ = a²/R* − c·√a (m^½).
pub fn adhesion_constant(e_star: f64, gamma: f64) -> f64 {
    (4.0 * std::f64::consts::PI * gamma / e_star).sqrt()
}

/// √a, the square root of the contact radius, for overlap `delta` ≥ δ_c, from `inv_r` = 1/R*
/// (the contact law has it already), c = √(4πγ/E*) and the previous step's √a: the engine's hot
/// path, which carries √a from step to step, so neither the warm start nor the force needs a
/// square root.
///
/// Solves s⁴/R − c·s − δ = 0 by Newton's method. The function is convex in s, so Newton started
/// to the right of the root converges monotonically; the warm start is used when it lies to the
/// right, which it almost always does for a slowly changing overlap. (Halley's cubic iteration
/// was tried: fewer iterations, but each costs more, and the peer benchmark ran no faster.)
#[inline]
pub fn root_contact_radius_inv(delta: f64, inv_r: f64, c: f64, warm_root: f64) -> f64 {
    solve_root(delta, inv_r, c, warm_root, STEP_TOLERANCE)
}

/// The relative error in √a that the contact law's solve stops at: 10⁻⁷, so 2·10⁻⁷ in a and
/// about 10⁻⁶ in the force, far below what any material parameter is known to, and below the
/// change of a per step of a moving contact, which the next step's solve starts from. A contact
/// warm-started from the last step then needs fewer Newton steps than at 10⁻¹² (measured on the
/// peer benchmark, 20,000 spheres on one thread: the pair pass 9 % faster); over the 5,000-sphere
/// run, 42 % of the contacts stop after one step and 98.6 % after two. The error is not carried
/// on: each step solves for its own overlap afresh.
pub const STEP_TOLERANCE: f64 = 1e-7;

/// The tolerance of [`contact_radius`], for analysis and tests: the law to rounding.
const EXACT_TOLERANCE: f64 = 1e-12;

/// Newton's method for s⁴/R − c·s − δ = 0 from `warm_root`, to a relative error `tol` in s.
#[inline]
fn solve_root(delta: f64, inv_r: f64, c: f64, warm_root: f64, tol: f64) -> f64 {
    let f = |s: f64| s * s * s * s * inv_r - c * s - delta;
    let df = |s: f64| 4.0 * s * s * s * inv_r - c;
    // An upper bound of the root: s⁴/R = δ + cs ≤ 2·max(δ, cs).
    let cold = || (2.0 * delta.max(0.0) / inv_r).sqrt().sqrt().max((2.0 * c / inv_r).cbrt());
    // The previous step's radius is an excellent start. Left of the root (the overlap grew), one
    // Newton step of a convex function lands to its right, from where the iterates converge
    // monotonically; only a start at or left of the turning point (f' ≤ 0) needs the cold bound.
    let ws = warm_root.max(0.0);
    let mut s = if ws > 0.0 && df(ws) > 0.0 { ws } else { cold() };
    // To the right of the root Newton's iterates decrease monotonically to it, quadratically: the
    // error left by a step is about f''/(2f')·step² with f'' = 12s²/R. The loop ends when that is
    // below tol·s. Near the break-off point, where f' → 0, the estimate grows and more steps are
    // taken.
    for _ in 0..50 {
        let d = df(s);
        if d <= 0.0 {
            break;
        }
        let step = f(s) / d;
        s -= step;
        if 6.0 * s * inv_r * step * step <= tol * d {
            break;
        }
    }
    s
}

/// The JKR normal force at contact radius `a`, N, positive when repulsive.
#[inline]
pub fn force(a: f64, r_star: f64, e_star: f64, gamma: f64) -> f64 {
    force_from_root(a.sqrt(), r_star, e_star, 4.0 * (std::f64::consts::PI * gamma * e_star).sqrt())
}

/// The JKR normal force from √a, N: 4E*a³/(3R*) − k·a^{3/2} with `k` = 4√(πγE*) precomputed.
#[inline]
pub fn force_from_root(root_a: f64, r_star: f64, e_star: f64, k: f64) -> f64 {
    force_from_root_inv(root_a, 1.0 / r_star, e_star, k)
}

/// [`force_from_root`] from `inv_r` = 1/R*.
#[inline]
pub fn force_from_root_inv(root_a: f64, inv_r: f64, e_star: f64, k: f64) -> f64 {
    let a32 = root_a * root_a * root_a;
    a32 * (4.0 / 3.0 * e_star * inv_r * a32 - k)
}

/// Overlap below which a formed contact breaks, m (≤ 0; 0 without cohesion).
pub fn breakoff_overlap(r_star: f64, e_star: f64, gamma: f64) -> f64 {
    if gamma <= 0.0 {
        return 0.0;
    }
    let a_c = (std::f64::consts::PI * gamma * r_star * r_star / (4.0 * e_star)).cbrt();
    -3.0 * a_c * a_c / r_star
}

/// The largest attraction of the law (its force minimum), 3πγR*, N.
pub fn pull_off_force(r_star: f64, gamma: f64) -> f64 {
    3.0 * std::f64::consts::PI * gamma * r_star
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: f64 = 0.5e-3;
    const E: f64 = 3.64e6;
    const G: f64 = 0.2;

    #[test]
    fn contact_radius_inverts_the_overlap_law() {
        let dc = breakoff_overlap(R, E, G);
        for frac in [-0.999, -0.5, 0.0, 0.3, 1.0, 10.0, 100.0] {
            let delta = if frac < 0.0 { -frac * dc } else { frac * dc.abs() };
            let a = contact_radius(delta, R, E, G, 0.0);
            let back = a * a / R - (4.0 * std::f64::consts::PI * G * a / E).sqrt();
            assert!((back - delta).abs() < 1e-9 * dc.abs().max(delta.abs()), "δ = {delta}: got {back}");
            // Warm start from a nearby radius gives the same answer.
            let warm = contact_radius(delta, R, E, G, a * 1.01);
            assert!((warm - a).abs() < 1e-9 * a);
        }
    }

    #[test]
    fn the_contact_laws_solve_is_within_its_tolerance_of_the_exact_radius_from_any_warm_start() {
        let dc = breakoff_overlap(R, E, G);
        let c = adhesion_constant(E, G);
        let mut worst: f64 = 0.0;
        for frac in [-0.999, -0.9, -0.5, 0.0, 0.01, 0.3, 1.0, 10.0, 100.0, 1000.0] {
            let delta = if frac < 0.0 { -frac * dc } else { frac * dc.abs() };
            let exact = contact_radius(delta, R, E, G, 0.0).sqrt();
            // Warm starts as the engine has them: the last step's √a, in single precision, a
            // little to either side, and none at all.
            for warm in [0.0, 0.9, 0.99, 0.999, 1.0, 1.001, 1.01, 1.1, 2.0] {
                let s = root_contact_radius_inv(delta, 1.0 / R, c, f64::from((exact * warm) as f32));
                worst = worst.max((s - exact).abs() / exact);
            }
        }
        assert!(worst <= STEP_TOLERANCE, "relative error in √a {worst:e}");
        assert!(worst > 1e-12, "the test does exercise the looser tolerance ({worst:e})");
    }

    #[test]
    fn largest_attraction_is_three_pi_gamma_r_and_break_off_below_it() {
        let dc = breakoff_overlap(R, E, G);
        let n = 20_000;
        let mut fmin = f64::INFINITY;
        for i in 0..=n {
            let delta = dc + (-2.0 * dc) * i as f64 / n as f64;
            let a = contact_radius(delta, R, E, G, 0.0);
            fmin = fmin.min(force(a, R, E, G));
        }
        assert!((fmin + pull_off_force(R, G)).abs() < 1e-6 * pull_off_force(R, G), "{fmin}");
        // At break-off the force is 5/9 of the pull-off force (displacement control).
        let a_c = contact_radius(dc, R, E, G, 0.0);
        assert!((force(a_c, R, E, G) + 5.0 / 9.0 * pull_off_force(R, G)).abs() < 1e-6 * pull_off_force(R, G));
    }

    #[test]
    fn without_cohesion_the_law_is_hertz() {
        let a = contact_radius(1e-6, R, E, 0.0, 0.0);
        assert!((force(a, R, E, 0.0) - 4.0 / 3.0 * E * R.sqrt() * 1e-9).abs() < 1e-12);
        assert_eq!(breakoff_overlap(R, E, 0.0), 0.0);
    }
}
