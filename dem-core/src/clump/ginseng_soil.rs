//! The soil particles of the ginseng-land calibration paper (§2.2): straight-line three-sphere,
//! triangular three-sphere and tetrahedral four-sphere clumps of 1 mm spheres, mixed
//! 21.49% : 38% : 45.51%.
//!
//! *Parameter Calibration for Discrete Element Simulation of the Interaction between Loose Soil and
//! Thrown Components after Ginseng Land Tillage.* The paper gives the sphere radius (1 mm, §2.3)
//! and the shares but not the centre spacing; the spacing chosen here is documented on
//! [`CENTRE_SPACING_PER_RADIUS`].

use super::{ClumpError, ClumpTemplate, ShapeMix};
use crate::math::Vec3;

/// Centre-to-centre distance of neighbouring spheres, in sphere radii: 1, so each sphere's centre
/// lies on its neighbours' surfaces and neighbouring diameters overlap by half.
///
/// The paper does not state a spacing. At this one each clump is a single compact grain: the neck
/// between two spheres has radius (√3/2) r, so the grain has shallow grooves rather than the point
/// necks of touching spheres (spacing 2r), whose geometric interlocking would stand in for the
/// rolling friction μr being calibrated; and it stays clearly non-spherical (the straight-line
/// grain is 4r long and 2r wide), which a spacing near 0 would lose.
pub const CENTRE_SPACING_PER_RADIUS: f64 = 1.0;

/// The paper's shares, as printed: straight-line, triangular, tetrahedral.
///
/// They come from a sieve analysis (grain sizes 0–2 mm, 2–4 mm, > 4 mm) and are used here as mass
/// fractions, the way sieve fractions are measured. As printed they sum to 1.05, not 1: the paper's
/// error. [`ShapeMix::paper_soil`] normalises them to 0.2047 : 0.3619 : 0.4334, and its
/// [`given_total`](ShapeMix::given_total) reports the 1.05.
pub const PAPER_FRACTIONS: [f64; 3] = [0.2149, 0.38, 0.4551];

impl ClumpTemplate {
    /// Three spheres of radius `r` on the body x axis, neighbours `r` apart
    /// ([`CENTRE_SPACING_PER_RADIUS`]), centred on the middle sphere. Length 4r, width 2r.
    pub fn straight_line_three(r: f64) -> Result<Self, ClumpError> {
        let d = CENTRE_SPACING_PER_RADIUS * r;
        Self::new(
            "straight_line_three",
            vec![(Vec3::new(-d, 0.0, 0.0), r), (Vec3::zeros(), r), (Vec3::new(d, 0.0, 0.0), r)],
        )
    }

    /// Three spheres of radius `r` at the corners of an equilateral triangle of side `r`
    /// ([`CENTRE_SPACING_PER_RADIUS`]) in the body xy plane, centroid at the origin, one corner on +x.
    pub fn triangular_three(r: f64) -> Result<Self, ClumpError> {
        let d = CENTRE_SPACING_PER_RADIUS * r;
        let circumradius = d / 3f64.sqrt();
        let corners = (0..3).map(|k| {
            let angle = 2.0 * std::f64::consts::PI * k as f64 / 3.0;
            (Vec3::new(circumradius * angle.cos(), circumradius * angle.sin(), 0.0), r)
        });
        Self::new("triangular_three", corners.collect())
    }

    /// Four spheres of radius `r` at the corners of a regular tetrahedron of edge `r`
    /// ([`CENTRE_SPACING_PER_RADIUS`]), centroid at the origin: corners a(±1, ±1, ±1) with an even
    /// number of minus signs, a = edge / (2√2). (The paper's "frontal body four-sphere" particle is
    /// read as 正四面体, a regular tetrahedron.)
    pub fn tetrahedral_four(r: f64) -> Result<Self, ClumpError> {
        let a = CENTRE_SPACING_PER_RADIUS * r / (2.0 * 2f64.sqrt());
        let corners = [(1.0, 1.0, 1.0), (1.0, -1.0, -1.0), (-1.0, 1.0, -1.0), (-1.0, -1.0, 1.0)];
        Self::new("tetrahedral_four", corners.iter().map(|&(x, y, z)| (Vec3::new(x, y, z) * a, r)).collect())
    }
}

impl ShapeMix {
    /// The paper's soil: [`straight_line_three`](ClumpTemplate::straight_line_three),
    /// [`triangular_three`](ClumpTemplate::triangular_three) and
    /// [`tetrahedral_four`](ClumpTemplate::tetrahedral_four) of sphere radius `r` (the paper: 1 mm)
    /// by mass fractions [`PAPER_FRACTIONS`] = 21.49% : 38% : 45.51%.
    ///
    /// Those percentages sum to 105%; they are normalised to 0.2047 : 0.3619 : 0.4334 of the mass,
    /// and [`given_total`](Self::given_total) returns the printed 1.05.
    pub fn paper_soil(r: f64) -> Result<Self, ClumpError> {
        Self::new(vec![
            (ClumpTemplate::straight_line_three(r)?, PAPER_FRACTIONS[0]),
            (ClumpTemplate::triangular_three(r)?, PAPER_FRACTIONS[1]),
            (ClumpTemplate::tetrahedral_four(r)?, PAPER_FRACTIONS[2]),
        ])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const R: f64 = 1e-3; // the paper's sphere radius, m
    const RHO: f64 = 1061.4; // the paper's soil density, kg/m³
    /// Relative spread allowed between quantities that symmetry makes equal: the direction rule is
    /// not rotation invariant; measured spreads for these clumps are ~1e-14.
    const SYMMETRY: f64 = 1e-12;

    #[test]
    fn paper_mix_normalises_and_reports_printed_sum_1_05() {
        let mix = ShapeMix::paper_soil(R).unwrap();
        // 21.49 + 38 + 45.51 = 105.00 exactly.
        assert_relative_eq!(mix.given_total(), 1.05, max_relative = 1e-15);
        let fractions: Vec<f64> = mix.entries().iter().map(|(_, f)| *f).collect();
        for (got, printed) in fractions.iter().zip([0.2047, 0.3619, 0.4334]) {
            // The brief prints four decimals.
            assert!((got - printed).abs() < 5e-5, "{got} vs {printed}");
        }
        assert_relative_eq!(fractions.iter().sum::<f64>(), 1.0, max_relative = 1e-15);
        let names: Vec<&str> = mix.entries().iter().map(|(t, _)| t.name()).collect();
        assert_eq!(names, ["straight_line_three", "triangular_three", "tetrahedral_four"]);
    }

    #[test]
    fn neighbouring_centres_are_one_radius_apart() {
        for t in [ClumpTemplate::straight_line_three(R), ClumpTemplate::triangular_three(R)] {
            let s = t.unwrap();
            let centres: Vec<Vec3> = s.spheres().iter().map(|(c, _)| *c).collect();
            assert_relative_eq!((centres[1] - centres[0]).norm(), R, max_relative = 1e-14);
        }
        let tet = ClumpTemplate::tetrahedral_four(R).unwrap();
        for i in 0..4 {
            for j in i + 1..4 {
                assert_relative_eq!((tet.spheres()[i].0 - tet.spheres()[j].0).norm(), R, max_relative = 1e-14);
            }
        }
    }

    #[test]
    fn bounding_radii_follow_from_the_geometry() {
        let line = ClumpTemplate::straight_line_three(R).unwrap();
        let tri = ClumpTemplate::triangular_three(R).unwrap();
        let tet = ClumpTemplate::tetrahedral_four(R).unwrap();
        assert_relative_eq!(line.bounding_radius(), 2.0 * R, max_relative = 1e-15);
        assert_relative_eq!(tri.bounding_radius(), R * (1.0 + 1.0 / 3f64.sqrt()), max_relative = 1e-15);
        // Circumradius of a regular tetrahedron of edge e is e √6 / 4.
        assert_relative_eq!(tet.bounding_radius(), R * (1.0 + 6f64.sqrt() / 4.0), max_relative = 1e-15);
        for t in [&line, &tri, &tet] {
            let req = t.equivalent_volume_radius();
            assert!(req > R && req < t.bounding_radius(), "{}: {req}", t.name());
        }
    }

    #[test]
    fn tetrahedral_clump_has_isotropic_inertia_and_com_at_centroid() {
        let p = ClumpTemplate::tetrahedral_four(R).unwrap().mass_properties(RHO).unwrap();
        let m = p.inertia_principal;
        assert!((m.z - m.x) / m.z < SYMMETRY, "principal moments {m:?}");
        // Centroid is the origin; the rule is symmetric under each coordinate reflection pair.
        assert!(p.centre_of_mass.norm() < 1e-12 * R, "{:?}", p.centre_of_mass);
    }

    #[test]
    fn straight_line_clump_has_two_equal_moments_and_a_smaller_axial_one() {
        let p = ClumpTemplate::straight_line_three(R).unwrap().mass_properties(RHO).unwrap();
        let m = p.inertia_principal;
        assert!((m.z - m.y) / m.z < SYMMETRY, "transverse moments {m:?}");
        assert!(m.x < 0.5 * m.y, "axial moment {m:?}");
        // The smallest-moment axis is the body x axis, the line of centres.
        let axis = p.body_to_principal.inverse() * Vec3::x();
        assert!(axis.x.abs() > 1.0 - 1e-9, "{axis:?}");
        assert!(p.centre_of_mass.norm() < 1e-12 * R);
    }

    #[test]
    fn triangular_clump_is_an_oblate_top_with_axis_normal_to_its_plane() {
        let p = ClumpTemplate::triangular_three(R).unwrap().mass_properties(RHO).unwrap();
        let m = p.inertia_principal;
        assert!((m.y - m.x) / m.y < SYMMETRY, "in-plane moments {m:?}");
        assert!(m.z > m.y * 1.1);
        let axis = p.body_to_principal.inverse() * Vec3::z();
        assert!(axis.z.abs() > 1.0 - 1e-9, "{axis:?}");
    }

    #[test]
    fn normalised_templates_have_diagonal_inertia_and_com_at_origin() {
        let lumpy = ClumpTemplate::new(
            "lumpy",
            vec![(Vec3::new(0.3e-3, 0.1e-3, 0.0), R), (Vec3::new(1.2e-3, 0.5e-3, 0.2e-3), 0.7 * R)],
        )
        .unwrap();
        for t in [
            ClumpTemplate::straight_line_three(R).unwrap(),
            ClumpTemplate::triangular_three(R).unwrap(),
            ClumpTemplate::tetrahedral_four(R).unwrap(),
            lumpy,
        ] {
            let before = t.mass_properties(RHO).unwrap();
            let n = t.normalised();
            let p = n.mass_properties(RHO).unwrap();
            let i = p.inertia_tensor;
            let scale = i.diagonal().max();
            for (a, b) in [(0, 1), (0, 2), (1, 2)] {
                // Off-diagonals of the re-integrated body: rule error, measured ~1e-14.
                assert!(i[(a, b)].abs() < SYMMETRY * scale, "{}: I[{a}{b}] = {:e}", t.name(), i[(a, b)]);
            }
            assert!(p.centre_of_mass.norm() < SYMMETRY * R, "{}: {:?}", t.name(), p.centre_of_mass);
            assert_relative_eq!(p.inertia_principal, before.inertia_principal, max_relative = SYMMETRY);
            assert_relative_eq!(p.volume, before.volume, max_relative = SYMMETRY);
            assert_relative_eq!(i.diagonal(), before.inertia_principal, max_relative = SYMMETRY);
        }
    }

    /// An independent check of the ray rule: the midpoint rule on a 200³ grid over the bounding
    /// box, whose own error (boundary cells) is ~10⁻⁴ for these shapes.
    #[test]
    fn ray_rule_agrees_with_a_fine_grid_for_every_paper_clump() {
        const N: usize = 200;
        for t in [
            ClumpTemplate::straight_line_three(R).unwrap(),
            ClumpTemplate::triangular_three(R).unwrap(),
            ClumpTemplate::tetrahedral_four(R).unwrap(),
        ] {
            let p = t.mass_properties(1.0).unwrap();
            let b = t.bounding_radius();
            let h = 2.0 * b / N as f64;
            let (mut v, mut m1, mut m2) = (0.0, Vec3::zeros(), crate::math::Mat3::zeros());
            for i in 0..N {
                for j in 0..N {
                    for k in 0..N {
                        let x = Vec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * h - Vec3::repeat(b);
                        if t.spheres().iter().any(|(c, r)| (x - c).norm_squared() <= r * r) {
                            v += 1.0;
                            m1 += x;
                            m2 += x * x.transpose();
                        }
                    }
                }
            }
            let dv = h.powi(3);
            let volume = v * dv;
            let com = m1 / v;
            let central = m2 * dv - com * com.transpose() * volume;
            let inertia = crate::math::Mat3::identity() * central.trace() - central;
            assert_relative_eq!(p.volume, volume, max_relative = 1e-3);
            let grid_moments = inertia.symmetric_eigenvalues();
            let mut grid_moments: Vec<f64> = grid_moments.iter().copied().collect();
            grid_moments.sort_by(f64::total_cmp);
            for (got, grid) in p.inertia_principal.iter().zip(&grid_moments) {
                assert_relative_eq!(*got, *grid, max_relative = 1e-3);
            }
        }
    }

    /// The straight-line clump has an exact answer: its end spheres only touch, so it is the
    /// middle ball cut to |x| ≤ r/2 plus two end balls each cut at r/2 from their centre, and
    /// V = 4πr³ − 2 · lens(d = r) = 19πr³/6.
    #[test]
    fn straight_line_clump_matches_exact_cut_balls() {
        use crate::clump::union_moments::tests::ball_slab;
        let p = ClumpTemplate::straight_line_three(R).unwrap().mass_properties(RHO).unwrap();
        let (vm, _, mzz_m, mxx_m) = ball_slab(R, -R / 2.0, R / 2.0);
        // End ball centred at +r, kept for local z′ ≥ −r/2; the other end mirrors it.
        let (ve, mz_e, mzz_e, mxx_e) = ball_slab(R, -R / 2.0, R);
        let volume = vm + 2.0 * ve;
        let axial_second = mzz_m + 2.0 * (mzz_e + 2.0 * R * mz_e + R * R * ve);
        let transverse_second = mxx_m + 2.0 * mxx_e;
        assert_relative_eq!(volume, 19.0 * std::f64::consts::PI * R.powi(3) / 6.0, max_relative = 1e-14);
        // Rule error measured ~1e-14 here.
        assert_relative_eq!(p.volume, volume, max_relative = 1e-12);
        assert_relative_eq!(p.inertia_principal.x, RHO * 2.0 * transverse_second, max_relative = 1e-12);
        assert_relative_eq!(p.inertia_principal.y, RHO * (axial_second + transverse_second), max_relative = 1e-12);
    }

    #[test]
    fn mass_properties_scale_as_cube_and_fifth_power() {
        let t = ClumpTemplate::tetrahedral_four(R).unwrap();
        let p1 = t.mass_properties(RHO).unwrap();
        let p2 = t.scaled(2.0).unwrap().mass_properties(RHO).unwrap();
        // Scaling by 2 is exact in binary, and the rule is scale-free: only rounding differs.
        assert_relative_eq!(p2.mass, 8.0 * p1.mass, max_relative = 1e-13);
        assert_relative_eq!(p2.inertia_principal, 32.0 * p1.inertia_principal, max_relative = 1e-12);
    }
}
