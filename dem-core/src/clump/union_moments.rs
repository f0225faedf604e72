//! Volume, first and second moments of a union of spheres, each point counted once.
//!
//! # Method: power-cell ray integration
//!
//! The union of balls Bᵢ (centre cᵢ, radius rᵢ) splits without overlap into the pieces Bᵢ ∩ Cᵢ,
//! where Cᵢ is the power (Laguerre) cell of sphere i: the points whose power |x − cᵢ|² − rᵢ² is no
//! larger than for any other sphere. A point of the union belongs to the sphere of least power,
//! and that power is ≤ 0, so it lies in that ball; two pieces share only boundary. Each cell is an
//! intersection of half-spaces, so a ray from cᵢ in direction ω meets Bᵢ ∩ Cᵢ in one interval
//! [t₀(ω), t₁(ω)], found exactly from the radical planes. Along the ray the volume element is
//! t² dt dω, so the radial integrals of 1, x and x xᵀ are closed-form polynomials in t₀ and t₁;
//! only the direction ω = (sin θ cos φ, sin θ sin φ, cos θ) is integrated numerically.
//!
//! The direction integrand is smooth except on known curves of the direction sphere, all circles
//! {ω·v = c}: where a radical plane meets the ball's surface, and where two planes' bounds meet.
//! The rule cuts the azimuth φ at every angle where a meridian is tangent to one of those curves or
//! two of them cross, and along each meridian cuts θ where it crosses a curve (all in closed form);
//! each piece gets Gauss–Legendre nodes after the substitution x ↦ (3x − x³)/2, which flattens the
//! square-root behaviour left at the cut points. The rule is therefore deterministic and converges
//! fast, not at the O(h²) of a fixed grid or the O(N^-½) of sampling. Spheres that overlap no other
//! never see a radical plane, so one sphere and non-overlapping clumps use the closed form
//! (parallel-axis theorem) directly, and so does any plane that misses the ball.
//!
//! # Resolution and measured error
//!
//! [`NODES_PER_PIECE`] = 16 nodes per piece, θ ∈ [0, π] first cut into 8 and φ into 16 equal
//! pieces ([`BASE_PIECES`]). Against the analytic union of two overlapping spheres (each a ball
//! with a cap cut off at the radical plane), with equal and unequal radii, one centre on the
//! radical plane, and the axis along z, x and a generic direction, the worst relative error over
//! volume, first moment and every second-moment component is 3 × 10⁻⁸ for centre distances from
//! 0.1 to 1.9 of the smaller radius, and 2 × 10⁻⁵ for nearly concentric spheres (0.001 and 0.01),
//! where a steep 1/cos³θ piece sits beside a cut. The engine asks for 0.5%.
//! `two_overlapping_spheres_match_analytic_caps` pins these bounds. A tetrahedral four-sphere clump
//! takes about 12 ms in an optimised build.

use crate::math::{Mat3, Vec3};

use super::gauss_legendre::gauss_legendre;

/// Gauss–Legendre nodes in each piece of θ and of φ.
pub(crate) const NODES_PER_PIECE: usize = 16;
/// Equal pieces θ and φ are cut into before the kinks cut them further.
pub(crate) const BASE_PIECES: Pieces = Pieces { polar: 8, azimuth: 16 };

/// Geometric moments of a solid, per unit density, in the frame its spheres were given in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct UnionMoments {
    /// ∫ dV, in m³.
    pub volume: f64,
    /// ∫ x dV, in m⁴.
    pub first: Vec3,
    /// ∫ x xᵀ dV, in m⁵.
    pub second: Mat3,
}

impl UnionMoments {
    /// Moments of one whole ball: V = 4/3 π r³, ∫x = V c, ∫x xᵀ = V (c cᵀ + r²/5 𝟙).
    fn ball(centre: &Vec3, radius: f64) -> Self {
        let volume = 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
        Self {
            volume,
            first: centre * volume,
            second: (centre * centre.transpose() + Mat3::identity() * (radius * radius / 5.0)) * volume,
        }
    }

    fn zero() -> Self {
        Self { volume: 0.0, first: Vec3::zeros(), second: Mat3::zeros() }
    }

    fn add(&mut self, other: &Self) {
        self.volume += other.volume;
        self.first += other.first;
        self.second += other.second;
    }
}

/// Moments of the union of `spheres` (centre, radius), each point of space counted once.
///
/// Exact spheres (same centre and radius to the bit) are counted once. Closed form when no two
/// spheres overlap; the power-cell ray rule described in the module doc otherwise.
pub(crate) fn union_moments(spheres: &[(Vec3, f64)]) -> UnionMoments {
    union_moments_with(spheres, NODES_PER_PIECE, BASE_PIECES, false)
}

/// [`union_moments`] at a chosen resolution; `force_quadrature` skips the closed form so tests can
/// check the rule where the answer is known exactly.
pub(crate) fn union_moments_with(
    spheres: &[(Vec3, f64)],
    nodes: usize,
    base: Pieces,
    force_quadrature: bool,
) -> UnionMoments {
    let mut unique: Vec<(Vec3, f64)> = Vec::with_capacity(spheres.len());
    for s in spheres {
        if !unique.contains(s) {
            unique.push(*s);
        }
    }
    let overlapping = |i: usize| {
        let (ci, ri) = unique[i];
        unique.iter().enumerate().any(|(j, (cj, rj))| j != i && (ci - cj).norm() < ri + rj)
    };
    let mut total = UnionMoments::zero();
    let rule = gauss_legendre(nodes);
    for i in 0..unique.len() {
        let (centre, radius) = unique[i];
        if !force_quadrature && !overlapping(i) {
            total.add(&UnionMoments::ball(&centre, radius));
        } else {
            total.add(&power_cell_piece(&unique, i, &rule, base));
        }
    }
    total
}

/// Moments of Bᵢ ∩ Cᵢ by rays from cᵢ (see the module doc).
fn power_cell_piece(spheres: &[(Vec3, f64)], i: usize, rule: &[(f64, f64)], base: Pieces) -> UnionMoments {
    let (ci, ri) = spheres[i];
    // Each neighbour j bounds the ray by  g t ≤ b  with  g = ω·gⱼ, gⱼ = 2 (cⱼ − cᵢ),
    // b = |cⱼ − cᵢ|² − rⱼ² + rᵢ²  (the radical plane of i and j, written along the ray).
    // Only planes that cut the ball bound any ray; a plane with cᵢ on its far side that misses
    // the ball leaves sphere i nothing of its own.
    let mut planes: Vec<(Vec3, f64)> = Vec::new();
    for (j, (cj, rj)) in spheres.iter().enumerate() {
        if j == i {
            continue;
        }
        let d = cj - ci;
        let (g, b) = (2.0 * d, d.norm_squared() - rj * rj + ri * ri);
        let reach = ri * g.norm();
        if b >= reach {
            continue;
        }
        if b <= -reach {
            return UnionMoments::zero();
        }
        planes.push((g, b));
    }
    let kinks = kink_curves(&planes, ri);
    // Moments about cᵢ: volume, ∫(x − cᵢ), ∫(x − cᵢ)(x − cᵢ)ᵀ; shifted to the frame at the end.
    let (mut v, mut m1, mut m2) = (0.0, Vec3::zeros(), Mat3::zeros());
    let mut theta_breaks: Vec<f64> = Vec::new();
    for_each_node(&azimuth_breaks(&kinks, base.azimuth), rule, |phi, w_phi| {
        let (sin_phi, cos_phi) = phi.sin_cos();
        polar_breaks(&kinks, base.polar, sin_phi, cos_phi, &mut theta_breaks);
        for_each_node(&theta_breaks, rule, |theta, w_theta| {
            let (sin_theta, cos_theta) = theta.sin_cos();
            let omega = Vec3::new(sin_theta * cos_phi, sin_theta * sin_phi, cos_theta);
            let (mut t0, mut t1) = (0.0_f64, ri);
            for (g_dir, b) in &planes {
                let g = g_dir.dot(&omega);
                if g > 0.0 {
                    t1 = t1.min(b / g);
                } else if g < 0.0 {
                    t0 = t0.max(b / g);
                } else if *b < 0.0 {
                    t1 = t0;
                }
            }
            if t1 <= t0 {
                return;
            }
            // dω = sin θ dθ dφ.
            let w = w_phi * w_theta * sin_theta;
            let a3 = (t1.powi(3) - t0.powi(3)) / 3.0;
            let a4 = (t1.powi(4) - t0.powi(4)) / 4.0;
            let a5 = (t1.powi(5) - t0.powi(5)) / 5.0;
            v += w * a3;
            m1 += omega * (w * a4);
            m2 += omega * omega.transpose() * (w * a5);
        });
    });
    UnionMoments {
        volume: v,
        first: ci * v + m1,
        second: ci * ci.transpose() * v + ci * m1.transpose() + m1 * ci.transpose() + m2,
    }
}

/// How many equal pieces the polar angle θ ∈ [0, π] and the azimuth φ ∈ [0, 2π) are cut into
/// before the kinks split them further.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Pieces {
    /// Pieces of [0, π] in θ.
    pub polar: usize,
    /// Pieces of [0, 2π) in φ.
    pub azimuth: usize,
}

/// Curves on the direction sphere where the ray integrand is not smooth, each the circle
/// {ω : ω·v = c}:
/// - the plane of j cuts the ray exactly at the ball's surface: ω·gⱼ = bⱼ / rᵢ;
/// - a bound changes from upper to lower (and, when bⱼ = 0, the ray switches between all and
///   nothing): ω·gⱼ = 0;
/// - the active bound passes from j to k, or an interval closes: ω·(bₖ gⱼ − bⱼ gₖ) = 0.
fn kink_curves(planes: &[(Vec3, f64)], ri: f64) -> Vec<(Vec3, f64)> {
    let mut kinks: Vec<(Vec3, f64)> = Vec::new();
    for (a, (ga, ba)) in planes.iter().enumerate() {
        kinks.push((*ga, ba / ri));
        // Away from bⱼ = 0 the bound is far beyond the ball on both sides of ω·gⱼ = 0.
        if *ba == 0.0 {
            kinks.push((*ga, 0.0));
        }
        for (gb, bb) in &planes[a + 1..] {
            // The bounds of j and k meet on the line where their planes cross; only a line that
            // passes through the ball puts a kink on the rays.
            let reaches_ball = line_of_planes(ga, *ba, gb, *bb).is_some_and(|(p, _)| p.norm() < ri);
            let v = ga * *bb - gb * *ba;
            if reaches_ball && v.norm_squared() > 0.0 {
                kinks.push((v, 0.0));
            }
        }
    }
    kinks
}

/// The line {x : x·v₁ = c₁, x·v₂ = c₂} as its point nearest the origin and its direction v₁ × v₂;
/// `None` for parallel planes.
fn line_of_planes(v1: &Vec3, c1: f64, v2: &Vec3, c2: f64) -> Option<(Vec3, Vec3)> {
    let n = v1.cross(v2);
    let nn = n.norm_squared();
    if nn == 0.0 {
        return None;
    }
    let (g11, g22, g12) = (v1.norm_squared(), v2.norm_squared(), v1.dot(v2));
    Some(((v1 * (c1 * g22 - c2 * g12) + v2 * (c2 * g11 - c1 * g12)) / nn, n))
}

/// Breakpoints in φ: the base pieces, every azimuth where a meridian is tangent to a kink curve
/// (there the θ breakpoints are born or merge, and the meridian integral has a square-root
/// singularity) and every azimuth of a point where two kink curves cross.
fn azimuth_breaks(kinks: &[(Vec3, f64)], base: usize) -> Vec<f64> {
    use std::f64::consts::TAU;
    let mut breaks: Vec<f64> = (0..=base).map(|k| TAU * k as f64 / base as f64).collect();
    let mut push = |phi: f64| {
        let phi = phi.rem_euclid(TAU);
        if phi.is_finite() {
            breaks.push(phi);
        }
    };
    for (v, c) in kinks {
        // Along the meridian at φ, ω·v = R(φ) cos(θ − θ₀) with R² = (v·e(φ))² + v_z², so the
        // meridian is tangent where (v·e)² = c² − v_z², and v·e = ρ cos(φ − φ₀).
        let rho = v.x.hypot(v.y);
        let reach = c * c - v.z * v.z;
        if rho == 0.0 || reach < 0.0 {
            continue;
        }
        let phi0 = v.y.atan2(v.x);
        for s in [reach.sqrt(), -reach.sqrt()] {
            if s.abs() <= rho {
                let spread = (s / rho).acos();
                push(phi0 + spread);
                push(phi0 - spread);
            }
        }
    }
    for (a, (v1, c1)) in kinks.iter().enumerate() {
        for (v2, c2) in &kinks[a + 1..] {
            // ω = p + γ n on the line where the two planes meet, |ω| = 1.
            let Some((p, n)) = line_of_planes(v1, *c1, v2, *c2) else { continue };
            let left = 1.0 - p.norm_squared();
            if left < 0.0 {
                continue;
            }
            let gamma = (left / n.norm_squared()).sqrt();
            for w in [p + n * gamma, p - n * gamma] {
                push(w.y.atan2(w.x));
            }
        }
    }
    breaks.sort_by(f64::total_cmp);
    breaks
}

/// Breakpoints in θ along the meridian at φ: the base pieces and the crossings of every kink
/// curve, θ = θ₀ ± arccos(c / R).
fn polar_breaks(kinks: &[(Vec3, f64)], base: usize, sin_phi: f64, cos_phi: f64, breaks: &mut Vec<f64>) {
    use std::f64::consts::{PI, TAU};
    breaks.clear();
    breaks.extend((0..=base).map(|k| PI * k as f64 / base as f64));
    for (v, c) in kinks {
        let along = v.x * cos_phi + v.y * sin_phi;
        let amplitude = along.hypot(v.z);
        if amplitude == 0.0 || c.abs() >= amplitude {
            continue;
        }
        let theta0 = along.atan2(v.z);
        let spread = (c / amplitude).acos();
        for theta in [theta0 - spread, theta0 + spread, theta0 - spread + TAU, theta0 + spread - TAU] {
            if theta > 0.0 && theta < PI {
                breaks.push(theta);
            }
        }
    }
    breaks.sort_by(f64::total_cmp);
}

/// Calls `f(x, weight)` at the Gauss–Legendre nodes of every piece between consecutive breaks
/// (sorted); pieces of zero width are skipped.
fn for_each_node(breaks: &[f64], rule: &[(f64, f64)], mut f: impl FnMut(f64, f64)) {
    for piece in breaks.windows(2) {
        let (lo, hi) = (piece[0], piece[1]);
        if hi - lo <= 1e-14 {
            continue;
        }
        let (mid, half) = ((lo + hi) / 2.0, (hi - lo) / 2.0);
        for &(x, w) in rule {
            let y = (3.0 * x - x * x * x) / 2.0;
            f(mid + half * y, half * w * 1.5 * (1.0 - x * x));
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Moments of the slab z ∈ [z0, z1] of a ball of radius R at the origin, about the origin,
    /// with the axis along z: (V, ∫z, ∫z², ∫x²), by integrating discs of area π(R² − z²).
    pub(crate) fn ball_slab(radius: f64, z0: f64, z1: f64) -> (f64, f64, f64, f64) {
        let r2 = radius * radius;
        let v = |z: f64| PI * (r2 * z - z.powi(3) / 3.0);
        let mz = |z: f64| PI * (r2 * z * z / 2.0 - z.powi(4) / 4.0);
        let mzz = |z: f64| PI * (r2 * z.powi(3) / 3.0 - z.powi(5) / 5.0);
        // ∫ x² over a disc of radius ρ is π ρ⁴ / 4, and ρ² = R² − z².
        let mxx = |z: f64| PI / 4.0 * (r2 * r2 * z - 2.0 * r2 * z.powi(3) / 3.0 + z.powi(5) / 5.0);
        (v(z1) - v(z0), mz(z1) - mz(z0), mzz(z1) - mzz(z0), mxx(z1) - mxx(z0))
    }

    /// The union of ball (0, r1) and ball (d ẑ, r2), d < r1 + r2, from the two truncated balls
    /// on either side of the radical plane z = a: (volume, ∫z, ∫z², ∫x²).
    fn analytic_pair(r1: f64, r2: f64, d: f64) -> (f64, f64, f64, f64) {
        let a = (d * d + r1 * r1 - r2 * r2) / (2.0 * d);
        let (v1, z1, zz1, xx1) = ball_slab(r1, -r1, a.clamp(-r1, r1));
        // Second ball in its own coordinates, z′ = z − d, kept for z′ ≥ a − d.
        let (v2, z2, zz2, xx2) = ball_slab(r2, (a - d).clamp(-r2, r2), r2);
        let first2 = z2 + d * v2;
        let second2 = zz2 + 2.0 * d * z2 + d * d * v2;
        (v1 + v2, z1 + first2, zz1 + second2, xx1 + xx2)
    }

    #[test]
    fn one_ball_closed_form_is_exact_and_quadrature_agrees() {
        let c = Vec3::new(0.3, -0.2, 0.1);
        let exact = UnionMoments::ball(&c, 0.7);
        let quad = union_moments_with(&[(c, 0.7)], NODES_PER_PIECE, BASE_PIECES, true);
        // With no neighbour the integrand is a trigonometric polynomial of degree 2 in θ and φ;
        // after the end-flattening substitution the rule is no longer exact for it, but close.
        approx::assert_relative_eq!(quad.volume, exact.volume, max_relative = 1e-12);
        approx::assert_relative_eq!(quad.first, exact.first, max_relative = 1e-12);
        approx::assert_relative_eq!(quad.second, exact.second, max_relative = 1e-12);
    }

    #[test]
    fn duplicate_spheres_count_once() {
        let s = (Vec3::new(1.0, 2.0, 3.0), 0.5);
        assert_eq!(union_moments(&[s, s, s]), union_moments(&[s]));
    }

    /// Worst relative error of the rule over two-sphere unions: equal and unequal radii, the
    /// case bⱼ = 0 (one centre on the radical plane), centre distances from 10⁻³ to 1.9 of the
    /// smaller radius, and the axis along z (kinks on latitude lines), x and a generic direction.
    fn worst_pair_error(distances: &[f64]) -> f64 {
        let axes = [Vec3::z(), Vec3::x(), Vec3::new(0.3, 0.5, 0.81).normalize()];
        let mut worst: f64 = 0.0;
        for (r1, r2) in [(1.0_f64, 1.0_f64), (1.0, 0.7), (0.6, 1.0), (1.0, 1.25)] {
            for &d in distances {
                let d = d * r1.min(r2);
                let (v, mz, mzz, mxx) = analytic_pair(r1, r2, d);
                for axis in &axes {
                    let c1 = Vec3::new(0.2, -0.1, 0.3);
                    let got = union_moments(&[(c1, r1), (c1 + axis * d, r2)]);
                    let first = c1 * v + axis * mz;
                    let about_c1 = Mat3::identity() * mxx + axis * axis.transpose() * (mzz - mxx);
                    let second =
                        about_c1 + c1 * (axis * mz).transpose() + axis * mz * c1.transpose() + c1 * c1.transpose() * v;
                    let scale = second.abs().max();
                    worst = worst.max((got.volume - v).abs() / v);
                    worst = worst.max((got.first - first).abs().max() / first.abs().max());
                    worst = worst.max((got.second - second).abs().max() / scale);
                }
            }
        }
        worst
    }

    #[test]
    fn two_overlapping_spheres_match_analytic_caps() {
        // Bounds a little above the measured errors quoted in the module doc.
        let far = worst_pair_error(&[0.1, 0.25, 0.5, 1.0, 1.3, 1.5, 1.9]);
        assert!(far < 1e-7, "worst relative error {far:e}");
        let near = worst_pair_error(&[1e-3, 1e-2]);
        assert!(near < 5e-5, "worst relative error {near:e}");
        let paper = worst_pair_error(&[1.0]);
        assert!(paper < 1e-7, "worst relative error {paper:e}");
        eprintln!(
            "two-sphere worst relative error: d ≥ 0.1: {far:e}; d ≤ 0.01: {near:e}; d = smaller radius: {paper:e}"
        );
    }

    #[test]
    fn sphere_inside_a_larger_one_adds_nothing() {
        let big = (Vec3::zeros(), 1.0);
        let small = (Vec3::new(0.2, 0.1, 0.0), 0.5);
        let got = union_moments(&[big, small]);
        let exact = UnionMoments::ball(&big.0, big.1);
        // The radical plane of a nested pair lies outside the big ball, so its rays are never
        // clipped and the small ball owns nothing: the rule is exact up to rounding.
        approx::assert_relative_eq!(got.volume, exact.volume, max_relative = 1e-13);
        approx::assert_relative_eq!(got.second, exact.second, max_relative = 1e-13, epsilon = 1e-15);
    }
}
