//! The restitution-to-damping mapping of the Hertz–Mindlin damping force, and its check.
//!
//! EDEM (and LIGGGHTS) set β = ln e / √(ln²e + π²), the relation of a linear spring–dashpot, and
//! use it with the Hertzian damping F = −2√(5/6)·β·√(Sₙm*)·vₙ, Sₙ = 2E*√(R*δ). In dimensionless
//! form that impact is ξ'' = −ξ^{3/2} − √5·|β|·ξ^{1/4}·ξ' with ξ(0) = 0, ξ'(0) = 1: its rebound
//! speed depends on β alone (not on speed, size or stiffness), and [`rebound_ratio`] integrates
//! it. The factor 2√(5/6) makes the mapping reproduce e to better than 10⁻⁵ over (0, 1], which the
//! tests below check, so EDEM's parameters mean the same here.

/// The EDEM/linear-spring damping ratio, paper eq. (8).
pub fn edem_beta(restitution: f64) -> f64 {
    crate::material::damping_beta(restitution)
}

/// The rebound ratio of a Hertzian impact with damping ratio `beta` (≤ 0), by RK4 integration of
/// the dimensionless impact to the end of contact.
pub fn rebound_ratio(beta: f64) -> f64 {
    let c = 5f64.sqrt() * beta.abs();
    let acc = |x: f64, v: f64| {
        let x = x.max(0.0);
        -x.powf(1.5) - c * x.powf(0.25) * v
    };
    let h = 2e-4;
    let (mut x, mut v) = (0.0f64, 1.0f64);
    for _ in 0..200_000 {
        let (k1x, k1v) = (v, acc(x, v));
        let (k2x, k2v) = (v + 0.5 * h * k1v, acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v));
        let (k3x, k3v) = (v + 0.5 * h * k2v, acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v));
        let (k4x, k4v) = (v + h * k3v, acc(x + h * k3x, v + h * k3v));
        let nx = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        let nv = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        if nx <= 0.0 && v < 0.0 {
            // Interpolate the exit speed linearly within the last step.
            let f = x / (x - nx);
            return -(v + f * (nv - v));
        }
        x = nx;
        v = nv;
    }
    0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edem_mapping_rebounds_at_the_input_restitution() {
        for e in [0.05, 0.1, 0.207, 0.3, 0.369, 0.5, 0.9, 0.99] {
            let got = rebound_ratio(edem_beta(e));
            assert!((got - e).abs() < 1e-5, "e = {e}: rebound {got}");
        }
        assert!((rebound_ratio(0.0) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn a_different_damping_gives_a_different_rebound() {
        // The check above can fail: scaling β by 10 % moves the rebound well beyond its tolerance.
        let e = 0.3;
        assert!((rebound_ratio(1.1 * edem_beta(e)) - e).abs() > 1e-2);
    }
}
