//! Physics checks against analytic solutions (Chung & Ooi 2011 style single-contact benchmarks),
//! conservation laws and determinism.

use dem_core::domain::Domain;
use dem_core::material::{Material, MaterialTable, PairParams, equivalent_youngs, paper_soil, q235_steel};
use dem_core::math::Vec3;
use dem_core::wall::{Motion, Wall, WallShape};
use dem_core::{RunOutcome, World};

const R: f64 = 1e-3;

fn table(e: f64, mu: f64, mu_r: f64, gamma: f64) -> MaterialTable {
    let mut t = MaterialTable::new(vec![paper_soil(), q235_steel()]).unwrap();
    let p = PairParams { restitution: e, static_friction: mu, rolling_friction: mu_r, surface_energy: gamma };
    t.set_pair(0, 0, p).unwrap();
    t.set_pair(0, 1, p).unwrap();
    t
}

fn floor() -> Wall {
    Wall {
        name: "floor".into(),
        shape: WallShape::Plane { point: Vec3::zeros(), normal: Vec3::z() },
        material: 1,
        motion: Motion::fixed(),
    }
}

fn mass(r: f64) -> f64 {
    paper_soil().density * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3)
}

/// 2∫₀¹ dx/√(1 − x^{5/2}): Hertz contact duration in units of δ_max/v₀ (≈ 2.9432).
fn hertz_duration_constant() -> f64 {
    // x = 1 − u², dx = −2u du removes the endpoint singularity.
    let n = 200_000;
    let mut s = 0.0;
    for k in 0..n {
        let u = (k as f64 + 0.5) / n as f64;
        let x: f64 = 1.0 - u * u;
        s += 2.0 * u / (1.0 - x.powf(2.5)).sqrt() / n as f64;
    }
    2.0 * s
}

struct Impact {
    max_overlap: f64,
    max_force: f64,
    duration: f64,
    rebound: f64,
}

/// Drops a sphere at `v` onto the floor (or onto a second sphere) without gravity and records
/// the contact.
fn impact(e: f64, v: f64, pair: bool) -> Impact {
    let mut w = World::new(table(e, 0.0, 0.0, 0.0), Vec3::zeros());
    if pair {
        w.add_sphere(Vec3::new(0.0, 0.0, R + 1e-6), Vec3::new(0.0, 0.0, -v / 2.0), R, 0, 0).unwrap();
        w.add_sphere(Vec3::new(0.0, 0.0, -R - 1e-6), Vec3::new(0.0, 0.0, v / 2.0), R, 0, 0).unwrap();
    } else {
        w.add_sphere(Vec3::new(0.0, 0.0, R + 1e-6), Vec3::new(0.0, 0.0, -v), R, 0, 0).unwrap();
        w.add_wall(floor()).unwrap();
    }
    let dt = w.rayleigh_time_step().unwrap() * 0.005;
    w.set_time_step(dt).unwrap();
    let (mut max_overlap, mut max_force, mut t_on, mut t_off) = (0.0f64, 0.0f64, None, None);
    for _ in 0..400_000 {
        w.step().unwrap();
        let z = w.bodies.position[0].z;
        let overlap = if pair { 2.0 * R - (z - w.bodies.position[1].z) } else { R - z };
        if overlap > 0.0 {
            t_on.get_or_insert(w.time);
            max_overlap = max_overlap.max(overlap);
            max_force = max_force.max(w.bodies.force[0].z.abs());
        } else if t_on.is_some() {
            t_off = Some(w.time);
            break;
        }
    }
    let vz = if pair { w.bodies.velocity[0].z - w.bodies.velocity[1].z } else { w.bodies.velocity[0].z };
    Impact { max_overlap, max_force, duration: t_off.unwrap() - t_on.unwrap(), rebound: vz / v }
}

fn within(what: &str, got: f64, want: f64, rel: f64) {
    assert!((got - want).abs() <= rel * want.abs(), "{what}: got {got}, theory {want} (tolerance {}%)", rel * 100.0);
}

#[test]
fn elastic_normal_impact_matches_hertz_theory_for_sphere_wall_and_sphere_sphere() {
    let v = 0.5;
    for pair in [false, true] {
        let imp = impact(1.0, v, pair);
        let s = paper_soil();
        let (e_star, r_star, m_star) = if pair {
            (equivalent_youngs(&s, &s), R / 2.0, mass(R) / 2.0)
        } else {
            (equivalent_youngs(&s, &q235_steel()), R, mass(R))
        };
        let k = 4.0 / 3.0 * e_star * r_star.sqrt();
        let d_max = (5.0 * m_star * v * v / (4.0 * k)).powf(0.4);
        within("max overlap", imp.max_overlap, d_max, 0.01);
        within("max force", imp.max_force, k * d_max.powf(1.5), 0.01);
        within("duration", imp.duration, hertz_duration_constant() * d_max / v, 0.01);
        within("elastic rebound", imp.rebound, 1.0, 0.01);
    }
}

#[test]
fn rebound_ratio_equals_the_restitution_coefficient() {
    for e in [0.1, 0.3, 0.5, 0.9] {
        for pair in [false, true] {
            let imp = impact(e, 0.3, pair);
            within(&format!("e = {e}, pair = {pair}"), imp.rebound, e, 0.01);
        }
    }
}

/// A sphere hitting the floor obliquely with little friction slides throughout the contact:
/// rigid-body impact theory gives Δvₜ = μ(1 + e)vₙ and spin ω = 5μ(1 + e)vₙ/(2R).
#[test]
fn oblique_impact_in_gross_sliding_matches_rigid_body_theory() {
    // A slow normal speed keeps the overlap below 0.5 % of R, so the lever arm of friction (from the
    // centre to the contact point) is R to that accuracy, as the rigid-body theory assumes.
    let (e, mu, vn, vt) = (0.5, 0.1, 0.05, 0.2);
    let mut w = World::new(table(e, mu, 0.0, 0.0), Vec3::zeros());
    w.add_sphere(Vec3::new(0.0, 0.0, R + 1e-6), Vec3::new(vt, 0.0, -vn), R, 0, 0).unwrap();
    w.add_wall(floor()).unwrap();
    w.set_time_step(w.rayleigh_time_step().unwrap() * 0.01).unwrap();
    let mut touched = false;
    for _ in 0..200_000 {
        w.step().unwrap();
        let in_contact = w.bodies.position[0].z < R;
        touched |= in_contact;
        if touched && !in_contact {
            break;
        }
    }
    let v = w.bodies.velocity[0];
    let spin = w.bodies.angular_velocity[0];
    within("normal rebound", v.z, e * vn, 0.02);
    within("tangential velocity", v.x, vt - mu * (1.0 + e) * vn, 0.02);
    // Friction on the bottom of a sphere moving +x spins it forward, about +y.
    within("spin", spin.y, 5.0 * mu * (1.0 + e) * vn / (2.0 * R), 0.02);
}

/// Two spheres pulled apart slowly: the force follows the JKR law, its largest attraction is
/// 3πγR*, and the contact breaks at δ_c = −3a_c²/R*.
#[test]
fn jkr_approach_and_retract_trace_the_theory() {
    let gamma = 0.2;
    let mut w = World::new(table(1.0, 0.0, 0.0, gamma), Vec3::zeros());
    let d0 = 1e-7;
    // Heavy bodies of the same size: the contact forces barely change their prescribed motion
    // (with e = 1 there is no damping, so the mass does not enter the force law).
    let (m, i) = (1.0, Vec3::repeat(1.0));
    let ball = [(Vec3::zeros(), R)];
    let q = dem_core::math::Quat::identity();
    w.add_body(&ball, m, i, Vec3::new(0.0, 0.0, R - d0 / 2.0), q, Vec3::zeros(), 0, 0).unwrap();
    w.add_body(&ball, m, i, Vec3::new(0.0, 0.0, -R + d0 / 2.0), q, Vec3::zeros(), 0, 0).unwrap();
    let s = paper_soil();
    let e_star = equivalent_youngs(&s, &s);
    let r_star = R / 2.0;
    let a_c = (std::f64::consts::PI * gamma * r_star * r_star / (4.0 * e_star)).powf(1.0 / 3.0);
    let delta_c = -3.0 * a_c * a_c / r_star;
    let v = 1e-4; // slow: 1e-4 m/s separation, so inertia and damping are negligible
    let mut fmin = 0.0f64;
    let mut last_overlap_with_force = 0.0;
    for _ in 0..200_000 {
        w.set_velocity(0, Vec3::new(0.0, 0.0, v / 2.0));
        w.set_velocity(1, Vec3::new(0.0, 0.0, -v / 2.0));
        w.step().unwrap();
        let overlap = 2.0 * R - (w.bodies.position[0].z - w.bodies.position[1].z);
        let f = w.bodies.force[0].z; // positive: repulsion on the upper sphere
        if f != 0.0 {
            fmin = fmin.min(f);
            last_overlap_with_force = overlap;
        } else if overlap < delta_c {
            break;
        }
    }
    within("largest attraction", -fmin, 3.0 * std::f64::consts::PI * gamma * r_star, 0.02);
    within("break-off overlap", last_overlap_with_force, delta_c, 0.02);
}

/// Rolling on a flat with EDEM type-A rolling friction decelerates at (5/7)·μr·g.
#[test]
fn rolling_sphere_decelerates_at_five_sevenths_mu_r_g() {
    let (mu_r, g, v0) = (0.05, 9.81, 0.2);
    let mut w = World::new(table(0.5, 0.8, mu_r, 0.0), Vec3::new(0.0, 0.0, -g));
    w.add_wall(floor()).unwrap();
    let b = w.add_sphere(Vec3::new(0.0, 0.0, R), Vec3::zeros(), R, 0, 0).unwrap();
    // Settle on the floor first.
    w.run_until(0.05, |_| false);
    w.set_velocity(b, Vec3::new(v0, 0.0, 0.0));
    w.set_angular_velocity(b, Vec3::new(0.0, v0 / R, 0.0));
    let t0 = w.time;
    w.run_until(t0 + 0.02, |_| false);
    let x0 = w.bodies.velocity[b].x;
    let ta = w.time;
    w.run_until(ta + 0.05, |_| false);
    let decel = (x0 - w.bodies.velocity[b].x) / (w.time - ta);
    within("deceleration", decel, 5.0 / 7.0 * mu_r * g, 0.03);
}

fn incline(theta_deg: f64, mu_r: f64) -> (f64, f64) {
    let g = 9.81;
    let th = theta_deg.to_radians();
    // Tilt gravity instead of the plane: same physics, and the floor stays the analytic z = 0 plane.
    let mut w = World::new(table(0.3, 1.0, mu_r, 0.0), Vec3::new(g * th.sin(), 0.0, -g * th.cos()));
    w.add_wall(floor()).unwrap();
    let b = w.add_sphere(Vec3::new(0.0, 0.0, R), Vec3::zeros(), R, 0, 0).unwrap();
    w.run_until(0.1, |_| false);
    let x0 = w.bodies.position[b].x;
    let v0 = w.bodies.velocity[b].x;
    w.run_until(0.3, |_| false);
    (w.bodies.position[b].x - x0, (w.bodies.velocity[b].x - v0) / 0.2)
}

#[test]
fn sphere_on_an_incline_rests_below_atan_mu_r_and_rolls_above() {
    let mu_r = 0.1; // atan(0.1) = 5.71°
    let (dx, _) = incline(4.0, mu_r);
    // At rest up to a creep of a few micrometres (below 1% of the radius in 0.2 s), against 10 mm
    // of rolling above the angle.
    assert!(dx.abs() < 1e-5, "rolled {dx} m below the rolling-friction angle");
    let (dx, a) = incline(10.0, mu_r);
    assert!(dx > 1e-3, "did not roll above the rolling-friction angle: {dx}");
    let th = 10f64.to_radians();
    within("rolling acceleration", a, 5.0 / 7.0 * 9.81 * (th.sin() - mu_r * th.cos()), 0.03);
}

#[test]
fn free_fall_is_exact_for_velocity_verlet() {
    let mut w = World::new(table(0.5, 0.5, 0.0, 0.0), Vec3::new(0.0, 0.0, -9.81));
    w.add_sphere(Vec3::new(0.0, 0.0, 1.0), Vec3::zeros(), R, 0, 0).unwrap();
    w.run_until(0.1, |_| false);
    let t = w.time;
    assert!((w.bodies.position[0].z - (1.0 - 0.5 * 9.81 * t * t)).abs() < 1e-9);
    assert!((w.bodies.velocity[0].z + 9.81 * t).abs() < 1e-9);
}

fn gas(seed: u64, e: f64, mu: f64, walls: bool) -> World {
    let mut w = World::new(table(e, mu, 0.02, 0.0), Vec3::zeros());
    let mut s = seed;
    let mut rnd = || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let n = 6;
    for k in 0..n * n * n {
        let (x, y, z) = ((k % n) as f64, ((k / n) % n) as f64, (k / (n * n)) as f64);
        let p = Vec3::new(x, y, z) * 2.6 * R + Vec3::repeat(2.0 * R);
        let r = R * (0.8 + 0.2 * (rnd() + 0.5));
        w.add_sphere(p, Vec3::new(rnd(), rnd(), rnd()) * 0.5, r, 0, 0).unwrap();
    }
    if walls {
        let l = 2.6 * R * n as f64 + 2.0 * R;
        for (point, normal) in [
            (Vec3::zeros(), Vec3::x()),
            (Vec3::zeros(), Vec3::y()),
            (Vec3::zeros(), Vec3::z()),
            (Vec3::repeat(l), -Vec3::x()),
            (Vec3::repeat(l), -Vec3::y()),
            (Vec3::repeat(l), -Vec3::z()),
        ] {
            w.add_wall(Wall {
                name: "box".into(),
                shape: WallShape::Plane { point, normal },
                material: 1,
                motion: Motion::fixed(),
            })
            .unwrap();
        }
    }
    w
}

fn momentum(w: &World) -> Vec3 {
    (0..w.bodies.len()).map(|i| w.bodies.velocity[i] * w.bodies.mass[i]).sum()
}

#[test]
fn momentum_is_conserved_without_walls() {
    let mut w = gas(3, 0.5, 0.5, false);
    let p0 = momentum(&w);
    w.run_until(0.01, |_| false);
    assert!(w.contact_count() > 0 || w.step > 0);
    let scale: f64 = (0..w.bodies.len()).map(|i| w.bodies.mass[i] * 0.5).sum();
    assert!((momentum(&w) - p0).norm() < 1e-12 * scale, "{:?} vs {:?}", momentum(&w), p0);
}

#[test]
fn energy_is_conserved_when_elastic_and_frictionless_and_never_grows_with_damping() {
    let mut w = gas(7, 1.0, 0.0, true);
    w.set_time_step(0.05 * w.rayleigh_time_step().unwrap()).unwrap();
    let total = |w: &World| w.kinetic_energy() + w.elastic_energy();
    w.validate().unwrap();
    let e0 = total(&w);
    let mut collisions = 0;
    for _ in 0..40 {
        w.run_until(w.time + 2e-4, |_| false);
        collisions += w.contact_count();
        assert!((total(&w) - e0).abs() < 0.005 * e0, "energy drifted: {} vs {e0}", total(&w));
    }
    assert!(collisions > 0, "no collisions happened: the test would prove nothing");

    let mut w = gas(7, 0.4, 0.5, true);
    w.validate().unwrap();
    let mut last = total(&w);
    for _ in 0..50 {
        w.run_until(w.time + 2e-4, |_| false);
        let now = total(&w);
        assert!(now <= last * (1.0 + 1e-3), "energy grew from {last} to {now}");
        last = now;
    }
    assert!(last < 0.9 * (gas(7, 0.4, 0.5, true).kinetic_energy()), "damping dissipated nothing");
}

fn poured(threads: usize) -> Vec<Vec3> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let mut w = gas(11, 0.3, 0.6, true);
        w.gravity = Vec3::new(0.0, 0.0, -9.81);
        w.run_until(0.02, |_| false);
        w.bodies.position.clone()
    })
}

#[test]
fn results_are_bit_identical_for_one_and_two_threads() {
    let one = poured(1);
    let two = poured(2);
    assert!(one.iter().zip(&two).all(|(a, b)| a.x.to_bits() == b.x.to_bits()
        && a.y.to_bits() == b.y.to_bits()
        && a.z.to_bits() == b.z.to_bits()));
    assert_eq!(one, poured(1), "the same run twice");
}

#[test]
fn a_time_step_above_the_rayleigh_estimate_is_refused() {
    let mut w = World::new(table(0.5, 0.5, 0.0, 0.0), Vec3::zeros());
    w.add_sphere(Vec3::zeros(), Vec3::zeros(), R, 0, 0).unwrap();
    let r = w.rayleigh_time_step().unwrap();
    let e = w.set_time_step(1.5 * r).unwrap_err().to_string();
    assert!(e.contains("exceeds the Rayleigh time step"), "{e}");
}

#[test]
fn a_blown_up_run_reports_diverged_with_the_step_and_particle() {
    let mut w = World::new(table(0.5, 0.5, 0.0, 0.0), Vec3::zeros());
    w.add_sphere(Vec3::zeros(), Vec3::zeros(), R, 0, 0).unwrap();
    w.add_sphere(Vec3::new(0.3 * R, 0.0, 0.0), Vec3::zeros(), R, 0, 0).unwrap();
    match w.run_until(1.0, |_| false) {
        RunOutcome::Diverged { at_step, particle, reason } => {
            assert_eq!(at_step, 1);
            assert_eq!(particle, 0);
            assert!(reason.contains("overlap"), "{reason}");
        }
        other => panic!("expected divergence, got {other:?}"),
    }
    let _ = Material::new("x", 1.0, 1.0, 0.2);
}

/// A flat rigid clump (3×3 spheres) on a plate tilting slowly about a horizontal axis starts to
/// slide at atan(μs): the slide is detected from the clump's displacement relative to the plate.
#[test]
fn flat_clump_on_a_tilting_plate_slides_at_atan_mu_s() {
    use dem_core::clump::ClumpTemplate;
    let mu = 0.4;
    let r = 2e-3;
    let mut t = MaterialTable::new(vec![paper_soil(), q235_steel()]).unwrap();
    t.set_pair(0, 0, PairParams { restitution: 0.3, static_friction: 0.6, rolling_friction: 0.1, surface_energy: 0.0 })
        .unwrap();
    t.set_pair(0, 1, PairParams { restitution: 0.3, static_friction: mu, rolling_friction: 0.1, surface_energy: 0.0 })
        .unwrap();
    let mut w = World::new(t, Vec3::new(0.0, 0.0, -9.81));
    let spheres: Vec<(Vec3, f64)> =
        (0..9).map(|k| (Vec3::new((k % 3) as f64 - 1.0, (k / 3) as f64 - 1.0, 0.0) * 1.8 * r, r)).collect();
    let tile = ClumpTemplate::new("tile", spheres).unwrap();
    let b = w.add_clump(&tile, Vec3::new(0.0, 0.0, r), dem_core::math::Quat::identity(), Vec3::zeros(), 0, 0).unwrap();
    // 5°/s after 0.2 s of settling. Once slip starts the clump accelerates from rest as the tilt
    // grows, so a displacement threshold x is crossed after Δθ ≈ ω·(6x/(gω(cos θ + μ sin θ)))^⅓:
    // 0.34° for x = 0.05 mm (far above the micrometre creep of the tangential springs).
    let (settle, rate) = (0.2, 5f64.to_radians());
    let motion = Motion { angular_velocity: Vec3::new(0.0, rate, 0.0), start: settle, ..Motion::fixed() };
    let plate = WallShape::Rectangle { centre: Vec3::zeros(), half_u: Vec3::x() * 0.05, half_v: Vec3::y() * 0.05 };
    w.add_wall(Wall { name: "plate".into(), shape: plate, material: 1, motion }).unwrap();
    w.run_until(settle, |_| false);
    let local0 = motion.pose(w.time).unapply(&w.bodies.position[b]);
    let mut angle = None;
    w.run_until(settle + 6.0, |w| {
        let local = motion.pose(w.time).unapply(&w.bodies.position[b]);
        if (local - local0).norm() > 0.05e-3 {
            angle = Some((w.time - settle) * rate);
            true
        } else {
            false
        }
    });
    let got = angle.expect("never slid").to_degrees();
    let want = mu.atan().to_degrees();
    assert!((got - want).abs() < 0.5, "slid at {got:.2}°, atan(μs) = {want:.2}°");
}

/// Sorting bodies for memory locality is only a relabelling: the same run gives the same
/// positions for every body, found through the returned index map.
#[test]
fn spatial_sorting_relabels_bodies_without_changing_the_physics() {
    // This test found a stale force: a pair whose contact broke kept last step's force for one
    // more step, which made results depend on the order of the pairs.
    let mut plain = gas(5, 0.5, 0.5, true);
    let mut sorted = gas(5, 0.5, 0.5, true);
    let map = sorted.sort_spatially();
    assert_ne!(map, (0..map.len()).collect::<Vec<_>>(), "the lattice order is not Morton order");
    let v0 = plain.bodies.velocity.clone();
    plain.run_until(3e-3, |_| false);
    sorted.run_until(3e-3, |_| false);
    let collided = v0.iter().zip(&plain.bodies.velocity).filter(|(a, b)| (*a - *b).norm() > 1e-6).count();
    assert!(collided > 10, "only {collided} bodies collided: the comparison would prove little");
    let worst = map
        .iter()
        .enumerate()
        .map(|(old, &new)| (plain.bodies.position[old] - sorted.bodies.position[new]).norm())
        .fold(0.0, f64::max);
    // Summation order differs, so states agree to rounding, not to the bit.
    assert!(worst < 1e-12, "largest difference {worst:e} m");
}

/// A cohesive, frictional pile settling in a box under gravity: every sphere in lasting contacts
/// with spheres and walls, their tangential springs loaded. Sorted once, before it starts, so
/// that a later sort moves bodies and flips pairs; never re-sorted by itself.
fn settling_pile() -> World {
    let mut w = World::new(table(0.3, 0.6, 0.02, 0.3), Vec3::new(0.0, 0.0, -9.81));
    let g = gas(11, 0.3, 0.6, true);
    for i in 0..g.bodies.len() {
        w.add_sphere(g.bodies.position[i], g.bodies.velocity[i], g.spheres.radius[i], 0, 0).unwrap();
    }
    for wall in &g.walls {
        w.add_wall(wall.clone()).unwrap();
    }
    w.set_sort_interval(0);
    w.sort_spatially();
    w.run_until(0.015, |_| false);
    assert!(w.contact_count() > 150, "only {} contacts: the comparison would prove little", w.contact_count());
    w
}

/// The largest distance between each body of `a` and the body of the same id in `b`, m.
fn worst_by_id(a: &World, b: &World) -> f64 {
    (0..a.bodies.len())
        .map(|i| {
            let j = b.body_index(a.bodies.id[i]).expect("the same bodies");
            (a.bodies.position[i] - b.bodies.position[j]).norm()
        })
        .fold(0.0, f64::max)
}

#[test]
fn sorting_a_running_world_keeps_every_contact_state() {
    // A tangential spring lost, or kept with the wrong sign when the pair's order flips, changes
    // the tangential forces at once (a sustained contact's spring is some 10⁻⁶ m).
    let mut plain = settling_pile();
    let mut sorted = plain.clone();
    // The pile has fallen and spread since its first sort, so this one moves bodies and flips
    // the order of some of their pairs.
    let map = sorted.sort_spatially();
    let moved = map.iter().enumerate().filter(|(old, new)| old != *new).count();
    assert!(moved > 20, "the sort moved only {moved} bodies: the comparison would prove little");
    plain.run_until(0.02, |_| false);
    sorted.run_until(0.02, |_| false);
    let worst = worst_by_id(&plain, &sorted);
    assert!(worst < 1e-12, "largest difference {worst:e} m");
}

#[test]
fn a_world_re_sorted_as_it_runs_follows_the_same_trajectories() {
    let mut plain = settling_pile();
    let mut sorting = plain.clone();
    sorting.set_sort_interval(40);
    let before = sorting.bodies.id.clone();
    plain.run_until(0.025, |_| false);
    sorting.run_until(0.025, |_| false);
    assert_ne!(sorting.bodies.id, before, "the running world was never re-sorted");
    let worst = worst_by_id(&plain, &sorting);
    assert!(worst < 1e-12, "largest difference {worst:e} m");
}

/// A sphere rolling with rolling friction across a coarsely triangulated plate, over edges and
/// vertices, follows the same trajectory as on the analytic plane.
#[test]
fn sphere_rolling_over_a_triangulated_plate_matches_the_analytic_plane() {
    let run = |mesh: bool| {
        let mut w = World::new(table(0.5, 0.8, 0.05, 0.0), Vec3::new(0.0, 0.0, -9.81));
        let shape = if mesh {
            WallShape::Mesh(std::sync::Arc::new(dem_core::mesh::plate(0.2, 0.2, 7, 5).unwrap()))
        } else {
            WallShape::Plane { point: Vec3::zeros(), normal: Vec3::z() }
        };
        w.add_wall(Wall { name: "floor".into(), shape, material: 1, motion: Motion::fixed() }).unwrap();
        let b = w.add_sphere(Vec3::new(-0.05, -0.03, R), Vec3::zeros(), R, 0, 0).unwrap();
        w.run_until(0.02, |_| false);
        // Roll diagonally so the path crosses cell edges, diagonals and vertices of the 7×5 plate.
        let v = Vec3::new(0.3, 0.2, 0.0);
        w.set_velocity(b, v);
        w.set_angular_velocity(b, Vec3::z().cross(&v) / R); // rolling without slip
        w.run_until(0.3, |_| false);
        (w.bodies.position[b], w.bodies.velocity[b])
    };
    let (p_plane, v_plane) = run(false);
    let (p_mesh, v_mesh) = run(true);
    assert!((p_plane - Vec3::new(-0.05, -0.03, R)).norm() > 0.05, "it did not roll far: {p_plane:?}");
    assert!((p_mesh - p_plane).norm() < 1e-9, "mesh {p_mesh:?} vs plane {p_plane:?}");
    assert!((v_mesh - v_plane).norm() < 1e-9, "mesh {v_mesh:?} vs plane {v_plane:?}");
}

/// A sphere dropped onto the tip of a tetrahedral mesh gets one finite contact and bounces up.
#[test]
fn sphere_dropped_on_a_mesh_vertex_gets_one_finite_contact() {
    let tip = Vec3::new(0.0, 0.0, 0.01);
    let base = [Vec3::new(0.01, 0.0, 0.0), Vec3::new(-0.005, 0.00866, 0.0), Vec3::new(-0.005, -0.00866, 0.0)];
    let verts = vec![tip, base[0], base[1], base[2]];
    let tris = vec![[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]];
    let mesh = dem_core::mesh::TriMesh::new(verts, tris).unwrap();
    let mut w = World::new(table(0.5, 0.3, 0.0, 0.0), Vec3::new(0.0, 0.0, -9.81));
    w.add_wall(Wall {
        name: "tip".into(),
        shape: WallShape::Mesh(std::sync::Arc::new(mesh)),
        material: 1,
        motion: Motion::fixed(),
    })
    .unwrap();
    let b = w.add_sphere(tip + Vec3::new(0.0, 0.0, R + 1e-4), Vec3::zeros(), R, 0, 0).unwrap();
    let mut max_contacts = 0;
    let mut bounced = false;
    w.run_until(0.05, |w| {
        max_contacts = max_contacts.max(w.contact_count());
        bounced |= w.bodies.velocity[0].z > 0.0;
        false
    });
    assert_eq!(max_contacts, 1);
    assert!(bounced, "no rebound from the vertex");
    assert!(w.bodies.position[b].iter().all(|v| v.is_finite()));
}

/// A cohesive sphere pulled slowly off a triangulated plate holds on past first touch and lets go
/// at the same largest attraction (3πγR) and break-off gap as on the analytic plane: the JKR neck
/// with a mesh wall is followed across the gap.
#[test]
fn jkr_neck_with_a_mesh_wall_breaks_as_on_the_analytic_plane() {
    let gamma = 0.2;
    let pull = |mesh: bool| {
        let mut w = World::new(table(1.0, 0.0, 0.0, gamma), Vec3::zeros());
        let shape = if mesh {
            WallShape::Mesh(std::sync::Arc::new(dem_core::mesh::plate(0.02, 0.02, 3, 3).unwrap()))
        } else {
            WallShape::Plane { point: Vec3::zeros(), normal: Vec3::z() }
        };
        w.add_wall(Wall { name: "floor".into(), shape, material: 1, motion: Motion::fixed() }).unwrap();
        let q = dem_core::math::Quat::identity();
        // Off the plate's centre, above the inside of a triangle.
        let b = w
            .add_body(
                &[(Vec3::zeros(), R)],
                1.0,
                Vec3::repeat(1.0),
                Vec3::new(1e-3, 2e-3, R - 1e-7),
                q,
                Vec3::zeros(),
                0,
                0,
            )
            .unwrap();
        let (mut fmin, mut last_gap) = (0.0f64, 0.0);
        for _ in 0..200_000 {
            w.set_velocity(b, Vec3::new(0.0, 0.0, 1e-4));
            w.step().unwrap();
            let f = w.bodies.force[b].z;
            if f != 0.0 {
                fmin = fmin.min(f);
                last_gap = w.bodies.position[b].z - R;
            } else if w.bodies.position[b].z - R > 1e-5 {
                break;
            }
        }
        (fmin, last_gap)
    };
    let (f_plane, gap_plane) = pull(false);
    let (f_mesh, gap_mesh) = pull(true);
    let pull_off = 3.0 * std::f64::consts::PI * gamma * R;
    within("plane: largest attraction", -f_plane, pull_off, 0.02);
    assert!(gap_plane > 0.0, "the neck holds across a gap");
    within("mesh: largest attraction", f_mesh, f_plane, 1e-6);
    within("mesh: break-off gap", gap_mesh, gap_plane, 1e-6);
}

fn same_bits(a: &[Vec3], b: &[Vec3]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(p, q)| p.iter().zip(q.iter()).all(|(x, y)| x.to_bits() == y.to_bits()))
}

/// A frictional, cohesive gas in free space that has been colliding long enough for its clusters
/// to carry tangential springs; with `idle`, a far sphere at rest comes first, shifting every index.
fn colliding_gas(idle: bool) -> World {
    let mut w = World::new(table(0.5, 0.6, 0.02, 0.3), Vec3::zeros());
    if idle {
        w.add_sphere(Vec3::repeat(1.0), Vec3::zeros(), R, 0, 7).unwrap();
    }
    let g = gas(7, 0.5, 0.6, false);
    for i in 0..g.bodies.len() {
        w.add_sphere(g.bodies.position[i], g.bodies.velocity[i], g.spheres.radius[i], 0, 0).unwrap();
    }
    w.run_until(4e-3, |_| false);
    assert!(w.contact_count() > 20, "only {} contacts: the comparison would prove little", w.contact_count());
    w
}

#[test]
fn removing_bodies_keeps_the_others_and_their_contact_springs_exactly() {
    let mut plain = colliding_gas(false);
    let mut with = colliding_gas(true);
    assert!(same_bits(&with.bodies.position[1..], &plain.bodies.position), "the idle sphere changed nothing");
    let mut remove = vec![false; with.bodies.len()];
    remove[0] = true;
    let map = with.remove_bodies(&remove).unwrap();
    assert_eq!(map[0], None);
    assert_eq!(map[1], Some(0));
    assert_eq!(with.bodies.len(), plain.bodies.len());
    assert!(with.bodies.tag.iter().all(|&t| t == 0), "the tag went with its body");
    plain.run_until(8e-3, |_| false);
    with.run_until(8e-3, |_| false);
    // A reset tangential spring changes the trajectories at the first step after the removal.
    assert!(same_bits(&with.bodies.position, &plain.bodies.position), "the removal disturbed the others");
    assert!(with.remove_bodies(&[true]).is_err(), "one flag per body");
}

/// The colliding gas from time zero, with a sphere first (shifting every index) that flies away
/// from it along +x at two millimetres a step, which needs a neighbour-list build every step
/// while it exists; with `domain`, a box around the gas that the flyer leaves within 15 steps.
fn gas_with_a_flyer(domain: bool) -> World {
    let mut w = World::new(table(0.5, 0.6, 0.02, 0.3), Vec3::zeros());
    let flyer = w.add_sphere(Vec3::new(0.02, 8e-3, 8e-3), Vec3::zeros(), R, 0, 0).unwrap();
    let g = gas(7, 0.5, 0.6, false);
    for i in 0..g.bodies.len() {
        w.add_sphere(g.bodies.position[i], g.bodies.velocity[i], g.spheres.radius[i], 0, 0).unwrap();
    }
    w.validate().unwrap();
    let v = 2e-3 / w.time_step();
    w.set_velocity(flyer, Vec3::new(v, 0.0, 0.0));
    if domain {
        w.set_domain(Some(Domain::new(Vec3::repeat(-0.01), Vec3::repeat(0.05)).unwrap()));
    }
    w
}

#[test]
fn a_body_leaving_the_domain_is_deleted_without_disturbing_the_others_or_forcing_list_builds() {
    let mut plain = World::new(table(0.5, 0.6, 0.02, 0.3), Vec3::zeros());
    let g = gas(7, 0.5, 0.6, false);
    for i in 0..g.bodies.len() {
        plain.add_sphere(g.bodies.position[i], g.bodies.velocity[i], g.spheres.radius[i], 0, 0).unwrap();
    }
    let mut bounded = gas_with_a_flyer(true);
    let mut unbounded = gas_with_a_flyer(false);
    let n = plain.bodies.len();
    for w in [&mut plain, &mut bounded, &mut unbounded] {
        w.run_until(8e-3, |_| false);
    }
    assert!(plain.contact_count() > 20, "only {} contacts: the comparison would prove little", plain.contact_count());
    assert_eq!(bounded.lost_bodies(), 1);
    assert_eq!(bounded.bodies.len(), n);
    assert_eq!(bounded.bodies.id, (1..=n as u64).collect::<Vec<_>>(), "the others keep their ids");
    assert_eq!(bounded.body_index(0), None);
    assert_eq!(bounded.body_index(5), Some(4));
    assert!(same_bits(&bounded.bodies.position, &plain.bodies.position), "the deletion disturbed the others");
    assert_eq!(unbounded.lost_bodies(), 0);
    assert_eq!(unbounded.bodies.len(), n + 1);
    let steps = unbounded.step;
    assert!(unbounded.neighbor_builds() > steps / 2, "without a domain the flyer forces a build every step");
    assert!(
        bounded.neighbor_builds() <= plain.neighbor_builds() + 20,
        "{} builds with the flyer deleted against {} without it ({steps} steps)",
        bounded.neighbor_builds(),
        plain.neighbor_builds()
    );
}

#[test]
fn adding_bodies_to_a_running_world_keeps_its_contact_springs() {
    let mut plain = colliding_gas(false);
    let mut grown = colliding_gas(false);
    grown.add_sphere(Vec3::repeat(1.0), Vec3::zeros(), R, 0, 0).unwrap();
    plain.run_until(8e-3, |_| false);
    grown.run_until(8e-3, |_| false);
    let n = plain.bodies.len();
    assert!(same_bits(&grown.bodies.position[..n], &plain.bodies.position), "the new body disturbed the others");
}

/// A gas of 648 dumbbell clumps (1,296 spheres: six blocks of the pair pass, so pairs inside a
/// block and pairs straddling two both occur), with random velocities, spins and orientations,
/// friction and cohesion but no rolling friction and no walls or gravity.
fn dumbbell_gas(seed: u64) -> World {
    use dem_core::clump::ClumpTemplate;
    use dem_core::math::Quat;
    let mut w = World::new(table(0.5, 0.5, 0.0, 0.1), Vec3::zeros());
    let mut s = seed;
    let mut rnd = || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let bell =
        ClumpTemplate::new("dumbbell", vec![(Vec3::new(-0.6 * R, 0.0, 0.0), R), (Vec3::new(0.6 * R, 0.0, 0.0), R)])
            .unwrap();
    let (nx, ny, nz) = (9, 9, 8);
    for k in 0..nx * ny * nz {
        let (x, y, z) = ((k % nx) as f64, ((k / nx) % ny) as f64, (k / (nx * ny)) as f64);
        let p = Vec3::new(x, y, z) * 3.3 * R;
        let axis = Vec3::new(rnd(), rnd(), rnd());
        let q = Quat::from_scaled_axis(axis * 6.0);
        let b = w.add_clump(&bell, p, q, Vec3::new(rnd(), rnd(), rnd()) * 0.6, 0, 0).unwrap();
        w.set_angular_velocity(b, Vec3::new(rnd(), rnd(), rnd()) * 400.0);
    }
    w.sort_spatially();
    w
}

/// Total linear momentum, kg·m/s, and angular momentum about the origin, kg·m²/s.
fn momenta(w: &World) -> (Vec3, Vec3) {
    let b = &w.bodies;
    (0..b.len()).fold((Vec3::zeros(), Vec3::zeros()), |(p, l), i| {
        let mv = b.velocity[i] * b.mass[i];
        (p + mv, l + b.position[i].cross(&mv) + b.angular_momentum[i])
    })
}

#[test]
fn clumps_colliding_across_blocks_conserve_momentum_and_angular_momentum() {
    // Each contact's force acts at one point on both bodies (the sphere centres less their
    // levers meet there), equal and opposite, so no sum of contacts, in-block or straddling, may
    // create momentum or angular momentum. A wrong sign or arm on either path breaks one of them.
    let mut w = dumbbell_gas(17);
    let (p0, l0) = momenta(&w);
    let b = &w.bodies;
    let p_scale: f64 = (0..b.len()).map(|i| b.mass[i] * b.velocity[i].norm()).sum();
    let l_scale: f64 = (0..b.len())
        .map(|i| b.mass[i] * b.position[i].norm() * b.velocity[i].norm() + b.angular_momentum[i].norm())
        .sum();
    let mut touching = 0;
    for _ in 0..12 {
        w.run_until(w.time + 4e-4, |_| false);
        touching += w.contact_count();
    }
    let (p, l) = momenta(&w);
    assert!((p - p0).norm() < 1e-12 * p_scale, "momentum {p:?} vs {p0:?}");
    assert!((l - l0).norm() < 1e-12 * l_scale, "angular momentum {l:?} vs {l0:?} (scale {l_scale:e})");
    // And the collisions did something: spin was traded for orbital angular momentum.
    let spin = |w: &World| w.bodies.angular_momentum.iter().sum::<Vec3>();
    let moved = (spin(&w) - spin(&dumbbell_gas(17))).norm();
    assert!(touching > 300 && moved > 1e-4 * l_scale, "{touching} contacts seen, {moved:e} of spin exchanged");
}

#[test]
fn clumps_in_many_blocks_give_the_same_bits_on_one_and_two_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut w = dumbbell_gas(23);
            w.run_until(3e-3, |_| false);
            (w.bodies.position.clone(), w.bodies.angular_momentum.clone())
        })
    };
    let (x1, l1) = run(1);
    let (x2, l2) = run(2);
    assert!(same_bits(&x1, &x2) && same_bits(&l1, &l2), "1 and 2 threads differ");
}

#[test]
fn phase_times_cover_every_phase_and_add_up_to_no_more_than_the_stepping_time() {
    // A gas in a closed box: list builds, touching pairs and wall contacts, all in 3000 steps.
    let mut w = gas(11, 0.5, 0.5, true);
    w.validate().unwrap();
    let before = w.phase_times();
    let clock = std::time::Instant::now();
    for _ in 0..3000 {
        w.step().unwrap();
    }
    let elapsed = clock.elapsed().as_secs_f64();
    let t = w.phase_times().since(&before);
    assert!(w.neighbor_builds() > 1, "the gas must rebuild its list at least once");
    for (name, s) in t.phases() {
        assert!(s > 0.0, "phase {name} took no time: {t:?}");
    }
    assert!(t.total() <= elapsed, "phases {} s > stepping {elapsed} s", t.total());
    // The clock reads between phases are all of what is left out.
    assert!(t.total() > 0.5 * elapsed, "phases {} s of stepping {elapsed} s", t.total());
}

#[test]
fn a_clump_spinning_freely_about_a_principal_axis_turns_at_its_spin_and_stays_unit() {
    // A dumbbell spun about its axis of largest inertia (perpendicular to its length) turns at
    // exactly ω; the orientation stays a unit quaternion over many steps of the cheap
    // renormalisation (a drift in its length would stretch the clump) and the angular momentum
    // is untouched.
    use dem_core::clump::ClumpTemplate;
    use dem_core::math::Quat;
    let mut w = World::new(table(0.5, 0.5, 0.0, 0.0), Vec3::zeros());
    let bell =
        ClumpTemplate::new("dumbbell", vec![(Vec3::new(-0.6 * R, 0.0, 0.0), R), (Vec3::new(0.6 * R, 0.0, 0.0), R)])
            .unwrap();
    let b = w.add_clump(&bell, Vec3::zeros(), Quat::identity(), Vec3::zeros(), 0, 0).unwrap();
    let spin = 300.0; // rad/s: 3·10⁻⁴ rad a step at the time step below
    w.set_angular_velocity(b, Vec3::new(0.0, 0.0, spin));
    let l0 = w.bodies.angular_momentum[b];
    w.set_time_step(1e-6).unwrap();
    let steps = 20_000;
    for _ in 0..steps {
        w.step().unwrap();
    }
    let q = w.bodies.orientation[b];
    let t = steps as f64 * 1e-6;
    // First-order drift with renormalisation turns by 2·atan(ω·dt/2) a step: ω·dt to 10⁻⁸.
    let x = q.transform_vector(&Vec3::x());
    let want = Vec3::new((spin * t).cos(), (spin * t).sin(), 0.0);
    assert!((x - want).norm() < 1e-6, "the clump's axis is at {x:?}, want {want:?} ({} rad)", spin * t);
    assert!((q.into_inner().norm() - 1.0).abs() < 1e-14, "|q| = {}", q.into_inner().norm());
    assert!((w.bodies.angular_momentum[b] - l0).norm() < 1e-14 * l0.norm());
    // Its spheres sit at 0.6 R from the centre along the turned axis.
    let r = w.body_sphere_range(b);
    let x = w.spheres.position[r.start];
    assert!((x.norm() - 0.6 * R).abs() < 1e-15, "{x:?}");
}

#[test]
fn a_plain_spheres_orientation_turns_only_when_tracked_and_nothing_else_of_the_run_changes() {
    // A colliding gas in a box, with one more sphere far outside it spinning freely, run twice:
    // turning the spheres' orientations and not.
    use dem_core::math::Quat;
    let spin = 300.0; // rad/s
    let run = |track: bool| {
        let mut w = gas(3, 0.5, 0.6, true);
        let lone = w.add_sphere(Vec3::repeat(1.0), Vec3::zeros(), R, 0, 0).unwrap();
        w.set_angular_velocity(lone, Vec3::new(0.0, 0.0, spin));
        w.track_sphere_orientations(track);
        w.run_until(3e-3, |_| false);
        (w, lone)
    };
    let ((on, lone), (off, _)) = (run(true), run(false));
    assert!(same_bits(&on.bodies.position, &off.bodies.position));
    assert!(same_bits(&on.bodies.velocity, &off.bodies.velocity));
    assert!(same_bits(&on.bodies.angular_momentum, &off.bodies.angular_momentum));
    assert!(off.bodies.orientation.iter().all(|q| *q == Quat::identity()), "untracked orientations turned");
    // Tracked, the lone sphere turns at its spin (as a clump does), and the colliding ones turn:
    // their collisions made them spin.
    let x = on.bodies.orientation[lone].transform_vector(&Vec3::x());
    let angle = spin * on.time;
    let want = Vec3::new(angle.cos(), angle.sin(), 0.0);
    assert!((x - want).norm() < 1e-6, "the sphere's x axis is at {x:?}, want {want:?} ({angle} rad)");
    let turned = on.bodies.orientation.iter().filter(|q| q.angle() > 1e-6).count();
    assert!(turned > 20, "only {turned} of {} tracked spheres turned", on.bodies.len());
}

#[test]
fn spheres_and_clumps_mixed_by_a_sort_or_a_removal_move_as_when_left_in_place() {
    // Ten idle spheres far away and 246 spheres, the first chunk of 256 bodies that the passes
    // take, then 256 dumbbells, the spheres and dumbbells on alternate sites of a lattice,
    // colliding and sticking (JKR). A sort puts both kinds into every chunk, and removing the
    // idle spheres moves ten dumbbells into the first chunk, so which chunks hold only plain
    // spheres must be made again; otherwise a dumbbell is placed, summed and kicked as a sphere.
    // The order of the sums changes, so the runs agree to rounding.
    use dem_core::clump::ClumpTemplate;
    use dem_core::math::Quat;
    let bell =
        ClumpTemplate::new("dumbbell", vec![(Vec3::new(-0.6 * R, 0.0, 0.0), R), (Vec3::new(0.6 * R, 0.0, 0.0), R)])
            .unwrap();
    // Velocities of up to 0.5 m/s, each component from a hash of the body and axis.
    let v = |k: usize| Vec3::from_fn(|c, _| ((k * 3 + c).wrapping_mul(2654435761) % 1000) as f64 / 1000.0 - 0.5);
    let site = |k: usize| Vec3::new((k % 8) as f64, ((k / 8) % 8) as f64, (k / 64) as f64) * 2.8 * R;
    let build = || {
        let mut w = World::new(table(0.5, 0.5, 0.02, 0.3), Vec3::zeros());
        for k in 0..10 {
            w.add_sphere(Vec3::new(1.0, 1.0, k as f64 * 0.01), Vec3::zeros(), R, 0, 0).unwrap();
        }
        for k in 0..246 {
            w.add_sphere(site(2 * k), v(k), R, 0, 0).unwrap();
        }
        for k in 0..256 {
            w.add_clump(&bell, site(2 * k + 1), Quat::identity(), v(k + 256), 0, 0).unwrap();
        }
        w.step().unwrap();
        w
    };
    let mut left = build();
    let mut sorted = build();
    sorted.sort_spatially();
    let mut removed = build();
    let mut gone = vec![false; removed.bodies.len()];
    gone[..10].iter_mut().for_each(|g| *g = true);
    removed.remove_bodies(&gone).unwrap();
    for w in [&mut left, &mut sorted, &mut removed] {
        w.run_until(4e-3, |_| false);
    }
    assert!(left.contact_count() > 50, "only {} contacts: the comparison would prove little", left.contact_count());
    for other in [&sorted, &removed] {
        let mut worst: f64 = 0.0;
        for (i, id) in left.bodies.id.iter().enumerate().skip(10) {
            let j = other.body_index(*id).expect("a kept body");
            worst = worst.max((left.bodies.position[i] - other.bodies.position[j]).norm());
            for (a, b) in left.body_sphere_range(i).zip(other.body_sphere_range(j)) {
                worst = worst.max((left.spheres.position[a] - other.spheres.position[b]).norm());
            }
        }
        assert!(worst < 1e-12, "largest difference {worst:e} m");
    }
}
