//! Tests of the factory as a whole: overlaps, containment, targets, mix, determinism, errors.

use super::*;
use crate::clump::ClumpTemplate;
use crate::math::Vec3;

const R: f64 = 1e-3; // the paper's sphere radius, m
const RHO: f64 = 1061.4; // the paper's soil density, kg/m³

fn cube(edge: f64) -> Region {
    Region::Box { min: Vec3::zeros(), max: Vec3::repeat(edge) }
}

fn paper_factory(region: Region, target: Target) -> Factory {
    Factory::new(region, ShapeMix::paper_soil(R).unwrap(), SizeDistribution::Fixed(1.0), target, RHO)
}

/// Every pair of spheres of different particles, by brute force: the smallest gap, m.
fn smallest_gap(spheres: &[(usize, Vec3, f64)]) -> f64 {
    let mut gap = f64::INFINITY;
    for (a, (pa, ca, ra)) in spheres.iter().enumerate() {
        for (pb, cb, rb) in &spheres[a + 1..] {
            if pa != pb {
                gap = gap.min((ca - cb).norm() - ra - rb);
            }
        }
    }
    gap
}

fn labelled_spheres(placed: &[Placed], bodies: &[ClumpTemplate], first_label: usize) -> Vec<(usize, Vec3, f64)> {
    placed
        .iter()
        .enumerate()
        .flat_map(|(i, p)| p.spheres(&bodies[p.template]).map(move |(c, r)| (first_label + i, c, r)))
        .collect()
}

#[test]
fn no_two_placed_clumps_overlap_brute_force() {
    let f = paper_factory(cube(24.0 * R), Target::Count(300)).with_seed(1);
    let placed = f.generate().unwrap();
    assert_eq!(placed.len(), 300);
    let gap = smallest_gap(&labelled_spheres(&placed, &f.body_templates(), 0));
    // Touching is allowed; rounding in the rotated offsets is ~1e-19 m.
    assert!(gap >= -1e-15, "spheres of two particles overlap by {:e} m", -gap);
}

#[test]
fn every_sphere_lies_inside_box_and_cylinder_regions() {
    let cylinder = Region::Cylinder { centre_x: 0.01, centre_y: -0.02, radius: 12.0 * R, z_min: 0.0, z_max: 20.0 * R };
    for region in [cube(20.0 * R), cylinder] {
        let f = paper_factory(region, Target::Count(150)).with_seed(2);
        let bodies = f.body_templates();
        for p in f.generate().unwrap() {
            for (c, r) in p.spheres(&bodies[p.template]) {
                // The factory tests containment on these same numbers; allow only rounding.
                let inside = region.shrunk(-1e-15).unwrap().contains_sphere(&c, r);
                assert!(inside, "sphere at {c:?} r {r} leaves {region:?}");
            }
        }
    }
}

#[test]
fn mass_target_is_reached_within_one_particle_mass() {
    let region = Region::Cylinder { centre_x: 0.0, centre_y: 0.0, radius: 30.0 * R, z_min: 0.0, z_max: 60.0 * R };
    let target = 0.020; // kg; the paper's factory made 0.7 kg of the same particles
    let placed = paper_factory(region, Target::Mass(target)).with_seed(3).generate().unwrap();
    let total: f64 = placed.iter().map(|p| p.mass).sum();
    let last = placed.last().unwrap().mass;
    assert!(total >= target, "{total} < {target}");
    assert!(total - target < last, "overshoot {} ≥ last particle {last}", total - target);
    assert!(total - last < target, "stopped one particle late");
}

#[test]
fn produced_mass_fractions_match_the_paper_mix_for_2000_particles() {
    let f = paper_factory(cube(60.0 * R), Target::Count(2000)).with_seed(4);
    let placed = f.generate().unwrap();
    let total: f64 = placed.iter().map(|p| p.mass).sum();
    for (k, (template, fraction)) in f.mix.entries().iter().enumerate() {
        let share = placed.iter().filter(|p| p.template == k).map(|p| p.mass).sum::<f64>() / total;
        // Choice by mass deficit keeps each share within one particle's mass (~1/2000 of the
        // total) of the mix; "a few %" would be the allowance for drawing templates at random.
        assert!((share - fraction).abs() < 1e-3, "{}: share {share}, mix {fraction}", template.name());
    }
}

#[test]
fn same_seed_gives_identical_particles() {
    let f = paper_factory(cube(20.0 * R), Target::Count(200)).with_seed(42);
    assert_eq!(f.generate().unwrap(), f.generate().unwrap());
}

#[test]
fn different_seeds_give_different_positions() {
    let a = paper_factory(cube(20.0 * R), Target::Count(200)).with_seed(1).generate().unwrap();
    let b = paper_factory(cube(20.0 * R), Target::Count(200)).with_seed(2).generate().unwrap();
    let same = a.iter().zip(&b).filter(|(p, q)| p.position == q.position).count();
    assert_eq!(same, 0);
}

#[test]
fn impossible_count_target_reports_how_far_it_got() {
    let f = paper_factory(cube(10.0 * R), Target::Count(1000)).with_max_attempts(200_000);
    let err = f.generate().unwrap_err();
    let FactoryError::RegionTooSmall { progress: Progress::Count { placed, target }, packing_fraction, attempts } = err
    else {
        panic!("unexpected error {err}");
    };
    assert_eq!((target, attempts), (1000, 200_000));
    assert!(placed > 0 && placed < 1000);
    // Random sequential addition of these clumps jams well below the close-packed 0.74.
    assert!(packing_fraction > 0.1 && packing_fraction < 0.6, "{packing_fraction}");
    let message = err.to_string();
    let expected = format!(
        "region too small: placed {placed} of 1000 particles (packing fraction {packing_fraction:.2}) after 200000 attempts"
    );
    assert_eq!(message, expected);
}

#[test]
fn impossible_mass_target_reports_kilograms() {
    let f = paper_factory(cube(8.0 * R), Target::Mass(0.7)).with_max_attempts(20_000);
    let message = f.generate().unwrap_err().to_string();
    assert!(message.starts_with("region too small: placed 0.00"), "{message}");
    assert!(message.contains(" of 0.7000 kg (") && message.ends_with("after 20000 attempts"), "{message}");
}

#[test]
fn rotated_x_axis_of_placed_clumps_averages_to_zero() {
    let placed = paper_factory(cube(60.0 * R), Target::Count(2000)).with_seed(5).generate().unwrap();
    let mean = placed.iter().map(|p| p.orientation * Vec3::x()).sum::<Vec3>() / placed.len() as f64;
    // Each component has standard error √(1/(3·2000)) ≈ 0.013; 5 of them.
    assert!(mean.abs().max() < 0.065, "{mean:?}");
}

#[test]
fn two_factories_fill_one_region_with_different_tags_without_overlap() {
    let region = cube(24.0 * R);
    let first = paper_factory(region, Target::Count(150)).with_seed(6).with_tag(1);
    let bodies = first.body_templates();
    let a = first.generate().unwrap();
    let second = Factory::new(
        region,
        ShapeMix::single(ClumpTemplate::single_sphere(R).unwrap()),
        SizeDistribution::Uniform { min: 0.8, max: 1.2 },
        Target::Count(300),
        RHO,
    )
    .with_seed(7)
    .with_tag(2)
    .with_existing(world_spheres(&a, &bodies));
    let b = second.generate().unwrap();
    assert!(a.iter().all(|p| p.tag == 1) && b.iter().all(|p| p.tag == 2));
    let mut all = labelled_spheres(&a, &bodies, 0);
    all.extend(labelled_spheres(&b, &second.body_templates(), a.len()));
    assert!(smallest_gap(&all) >= -1e-15);
}

#[test]
fn placed_position_is_the_centre_of_mass_of_its_spheres() {
    let f = paper_factory(cube(20.0 * R), Target::Count(12)).with_seed(8);
    let bodies = f.body_templates();
    for p in f.generate().unwrap() {
        let spheres: Vec<(Vec3, f64)> = p.spheres(&bodies[p.template]).collect();
        let props = ClumpTemplate::new("world", spheres).unwrap().mass_properties(RHO).unwrap();
        // The world clump is the body moved rigidly: same integral up to the rule's rotation
        // dependence (~1e-14 here) plus rounding.
        assert!(
            (props.centre_of_mass - p.position).norm() < 1e-12 * R * 1e3,
            "{:?}",
            props.centre_of_mass - p.position
        );
        approx::assert_relative_eq!(props.mass, p.mass, max_relative = 1e-10);
    }
}

#[test]
fn scaled_particles_carry_their_scale_and_cubed_mass() {
    let f = paper_factory(cube(30.0 * R), Target::Count(200)).with_seed(9).with_max_attempts(1_000_000);
    let f = Factory { size: SizeDistribution::Normal { mean: 1.0, sd: 0.1 }, ..f };
    let unit: Vec<f64> = f.mix.entries().iter().map(|(t, _)| t.mass_properties(RHO).unwrap().mass).collect();
    for p in f.generate().unwrap() {
        assert!((0.7..=1.3).contains(&p.scale));
        approx::assert_relative_eq!(p.mass, unit[p.template] * p.scale.powi(3), max_relative = 1e-12);
    }
}

#[test]
fn zero_targets_give_no_particles() {
    assert!(paper_factory(cube(10.0 * R), Target::Count(0)).generate().unwrap().is_empty());
    assert!(paper_factory(cube(10.0 * R), Target::Mass(0.0)).generate().unwrap().is_empty());
}

#[test]
fn template_larger_than_the_region_is_refused_up_front() {
    let err = paper_factory(cube(1.5 * R), Target::Count(1)).generate().unwrap_err();
    assert!(
        matches!(err, FactoryError::TemplateDoesNotFit { ref template, .. } if template == "straight_line_three"),
        "{err}"
    );
}

#[test]
fn invalid_settings_are_refused() {
    let f = paper_factory(cube(10.0 * R), Target::Mass(-1.0));
    assert!(matches!(f.generate(), Err(FactoryError::InvalidTarget(_))));
    let f = Factory { density: 0.0, ..paper_factory(cube(10.0 * R), Target::Count(1)) };
    assert!(matches!(f.generate(), Err(FactoryError::Clump(crate::clump::ClumpError::BadDensity(_)))));
    let f = paper_factory(cube(10.0 * R), Target::Count(1)).with_existing(vec![(Vec3::zeros(), -1.0)]);
    assert_eq!(f.generate(), Err(FactoryError::InvalidObstacle { index: 0 }));
}

#[test]
fn a_template_with_zero_share_is_never_placed() {
    let mix = ShapeMix::new(vec![
        (ClumpTemplate::straight_line_three(R).unwrap(), 0.0),
        (ClumpTemplate::tetrahedral_four(R).unwrap(), 1.0),
    ])
    .unwrap();
    let f = Factory::new(cube(20.0 * R), mix, SizeDistribution::Fixed(1.0), Target::Count(50), RHO);
    assert!(f.generate().unwrap().iter().all(|p| p.template == 1));
}
