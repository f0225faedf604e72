//! Reading and building scenarios: defaults, frames, factories, walls, and errors that name fields.

use super::*;
use crate::math::{Quat, Vec3};
use crate::wall::WallShape;
use std::path::Path;

const HEAD: &str = r#"
[simulation]
duration = 0.01

[[materials]]
name = "soil"
density = 1061.4
shear_modulus = 2.73e6
poisson = 0.25

[[materials]]
name = "steel"
density = 7850.0
shear_modulus = 7.92e10
poisson = 0.3

[[pairs]]
materials = ["soil", "soil"]
restitution = 0.5
static_friction = 0.5

[[pairs]]
materials = ["steel", "soil"]
restitution = 0.4
static_friction = 0.3
"#;

fn scenario(extra: &str) -> Scenario {
    Scenario::from_toml_str(&format!("{HEAD}{extra}")).unwrap()
}

fn build_err(extra: &str) -> String {
    scenario(extra).build(Path::new(".")).unwrap_err().to_string()
}

#[test]
fn defaults_are_filled_in_and_documented_values_hold() {
    let s = scenario("[[particles]]\nposition = [0, 0, 0.01]\nmaterial = \"soil\"\n");
    assert_eq!(s.simulation.gravity, [0.0, 0.0, -9.81]);
    assert_eq!(s.simulation.dt, None);
    assert_eq!(s.pairs[0].rolling_friction, 0.0);
    assert_eq!(s.pairs[0].surface_energy, 0.0);
    assert_eq!(s.particles[0].template, "sphere");
    assert!(s.output.vtk && s.output.probes.is_empty());
    let w = s.build(Path::new(".")).unwrap();
    // A default sphere has the paper's 1 mm radius; the default step is 20 % of Rayleigh.
    assert_eq!(w.spheres.radius, vec![DEFAULT_RADIUS]);
    let rayleigh = w.rayleigh_time_step().unwrap();
    assert!((w.time_step() - 0.2 * rayleigh).abs() < 1e-18);
}

#[test]
fn json_and_toml_describe_the_same_scenario() {
    let toml = scenario(
        "[[particles]]\nradius = 0.002\nposition = [0, 0, 0.01]\nmaterial = \"soil\"\n\
         [[walls]]\nname = \"floor\"\nmaterial = \"steel\"\n\
         shape = { type = \"plane\", point = [0, 0, 0], normal = [0, 0, 2] }\n",
    );
    let json = Scenario::from_json_str(&serde_json::to_string(&toml).unwrap()).unwrap();
    assert_eq!(json, toml);
    let w = json.build(Path::new(".")).unwrap();
    // Normals are normalised on reading.
    assert_eq!(w.walls[0].shape, WallShape::Plane { point: Vec3::zeros(), normal: Vec3::z() });
}

#[test]
fn unknown_fields_are_refused_with_their_line() {
    let e = Scenario::from_toml_str("[simulation]\nduration = 1\n\n[output]\nvtk_intervall = 0.1\n").unwrap_err();
    let ScenarioError::Parse { line, message, .. } = &e else { panic!("{e}") };
    assert_eq!(*line, Some(5), "{e}");
    assert!(message.contains("unknown field `vtk_intervall`"), "{e}");
    let e = Scenario::from_json_str("{\"simulation\": {\"duration\": 1, \"dtt\": 1}}").unwrap_err();
    assert!(e.to_string().contains("unknown field `dtt`") && e.to_string().contains("line 1"), "{e}");
}

#[test]
fn a_pair_naming_an_unknown_material_lists_the_known_ones() {
    let mut s = scenario("");
    s.pairs[1].materials[0] = "stel".into();
    let e = s.build(Path::new(".")).unwrap_err().to_string();
    assert_eq!(e, "pairs[1].materials: unknown material \"stel\" (known: soil, steel)");
}

#[test]
fn a_missing_pair_is_named_with_what_needs_it() {
    let mut s = scenario(
        "[[particles]]\nposition = [0, 0, 0.01]\nmaterial = \"soil\"\n\
         [[walls]]\nname = \"floor\"\nmaterial = \"steel\"\n\
         shape = { type = \"plane\", point = [0, 0, 0], normal = [0, 0, 1] }\n",
    );
    s.pairs.pop();
    let e = s.build(Path::new(".")).unwrap_err().to_string();
    assert!(e.starts_with("pairs: no [[pairs]] entry for materials [\"soil\", \"steel\"]"), "{e}");
    assert!(e.contains("walls[0] \"floor\""), "{e}");
}

#[test]
fn bad_values_name_their_field_path() {
    let wall = |shape: &str| format!("[[walls]]\nname = \"w\"\nmaterial = \"steel\"\nshape = {shape}\n");
    let cases = [
        (wall("{ type = \"cylinder\", base = [0, 0, 0], radius = -1, height = 1 }"), "walls[0].shape.radius: must be positive, got -1"),
        (wall("{ type = \"plane\", point = [0, 0, 0], normal = [0, 0, 0] }"), "walls[0].shape.normal: must be a non-zero vector"),
        (
            wall("{ type = \"rectangle\", centre = [0, 0, 0], half_u = [1, 0, 0], half_v = [1, 1, 0] }"),
            "walls[0].shape.half_v: must be perpendicular to half_u",
        ),
        (wall("{ type = \"box\", min = [0, 0, 0], max = [1, 0, 1] }"), "walls[0].shape.max: must exceed min"),
        (
            wall("{ type = \"stl\", path = \"no-such-file.stl\" }"),
            "walls[0].shape.path: reading ./no-such-file.stl: ",
        ),
        (
            format!("{}motion = {{ start = 1, stop = 0.5 }}\n", wall("{ type = \"plane\", point = [0, 0, 0], normal = [0, 0, 1] }")),
            "walls[0].motion.stop: must be after start",
        ),
        ("[[particles]]\nradius = -1\nposition = [0, 0, 0]\nmaterial = \"soil\"\n".into(), "particles[0].radius: must be positive, got -1"),
        (
            "[[particles]]\ntemplate = \"blob\"\nposition = [0, 0, 0]\nmaterial = \"soil\"\n".into(),
            "particles[0].template: unknown template \"blob\" (known: sphere, line3, triangle3, tetra4)",
        ),
        (
            "[[particles]]\ntemplate = \"paper_soil\"\nposition = [0, 0, 0]\nmaterial = \"soil\"\n".into(),
            "particles[0].template: \"paper_soil\" is a mix",
        ),
        (
            "[[templates]]\nname = \"t\"\nspheres = [[0, 0, 0, 0.001]]\n[[particles]]\ntemplate = \"t\"\nradius = 0.002\nposition = [0, 0, 0]\nmaterial = \"soil\"\n".into(),
            "particles[0].radius: applies to built-in templates only",
        ),
        ("[[templates]]\nname = \"t\"\nspheres = [[0, 0, 0, -0.001]]\n".into(), "templates[0].spheres[0]: radius must be positive"),
        ("[[templates]]\nname = \"line3\"\nspheres = [[0, 0, 0, 0.001]]\n".into(), "templates[0].name: \"line3\" is a built-in name"),
        (
            "[[factories]]\nshapes = \"sphere\"\ncount = 1\nmass = 1\nmaterial = \"soil\"\nregion = { type = \"box\", min = [0, 0, 0], max = [1, 1, 1] }\n".into(),
            "factories[0]: give `count` or `mass`, not both",
        ),
        (
            "[[factories]]\nshapes = [{ template = \"line3\", fraction = -1 }]\ncount = 1\nmaterial = \"soil\"\nregion = { type = \"box\", min = [0, 0, 0], max = [1, 1, 1] }\n".into(),
            "factories[0].shapes[0].fraction: must be finite and ≥ 0, got -1",
        ),
        (
            "[[factories]]\nshapes = \"sphere\"\ncount = 1\nmaterial = \"soil\"\nregion = { type = \"cylinder\", centre = [0, 0], radius = 0, z_min = 0, z_max = 1 }\n".into(),
            "factories[0].region.radius: must be positive, got 0",
        ),
        (
            "[[factories]]\nshapes = \"sphere\"\ncount = 1000\nmaterial = \"soil\"\nmax_attempts = 100\nregion = { type = \"box\", min = [0, 0, 0], max = [0.005, 0.005, 0.005] }\n".into(),
            "factories[0]: region too small",
        ),
        (
            "[[particles]]\nposition = [0, 0, 0]\nmaterial = \"soil\"\n[[output.probes]]\nbody = 1\n".into(),
            "output.probes[0].body: body 1 does not exist (the scenario has 1 bodies",
        ),
        (
            "[[particles]]\nposition = [0, 0, 0]\nmaterial = \"soil\"\n[[output.probes]]\nbody = 0\nbodies = [0, 1]\n".into(),
            "output.probes[0]: give `body = N`",
        ),
        ("[output]\nseries_interval = 0\n".into(), "output.series_interval: must be positive, got 0"),
    ];
    for (extra, want) in cases {
        let e = build_err(&extra);
        assert!(e.starts_with(want), "expected {want:?}, got {e:?} for\n{extra}");
    }
    let mut s = scenario("");
    s.simulation.duration = -1.0;
    assert_eq!(s.build(Path::new(".")).unwrap_err().field(), Some("simulation.duration"));
    let mut s = scenario("");
    s.materials[1].poisson = 0.5;
    assert_eq!(s.build(Path::new(".")).unwrap_err().to_string(), "materials[1].poisson: must be in [0, 0.5), got 0.5");
}

#[test]
fn wall_names_are_unique_and_probes_do_not_reuse_them() {
    let wall = "[[walls]]\nname = \"floor\"\nmaterial = \"steel\"\nshape = { type = \"plane\", point = [0, 0, 0], normal = [0, 0, 1] }\n";
    let e = build_err(&format!("{wall}{wall}"));
    assert_eq!(e, "walls[1].name: \"floor\" is used by an earlier wall");
    let e = build_err(&format!(
        "{wall}[[particles]]\nposition = [0, 0, 0.01]\nmaterial = \"soil\"\n[[output.probes]]\nname = \"floor\"\nbody = 0\n"
    ));
    assert_eq!(e, "output.probes[0].name: \"floor\" is already a wall or probe name");
}

#[test]
fn a_time_step_above_rayleigh_is_refused_on_the_dt_field() {
    let mut s = scenario("[[particles]]\nposition = [0, 0, 0.01]\nmaterial = \"soil\"\n");
    s.simulation.dt = Some(1e-3);
    let e = s.build(Path::new(".")).unwrap_err().to_string();
    assert!(e.starts_with("simulation.dt: time step 1e-3 s exceeds the Rayleigh time step"), "{e}");
}

/// The template frame is what `position` and `orientation` place: each sphere lands at
/// position + R·offset whatever the template's centre of mass and principal axes.
#[test]
fn user_template_spheres_land_where_the_file_puts_them() {
    let s = scenario(
        "[[templates]]\nname = \"lopsided\"\nspheres = [[0, 0, 0, 0.002], [0.003, 0.001, 0, 0.001]]\n\
         [[particles]]\ntemplate = \"lopsided\"\nscale = 2\nposition = [0.1, 0.2, 0.3]\n\
         orientation = [0, 0, 1.5707963267948966]\nmaterial = \"soil\"\n",
    );
    let w = s.build(Path::new(".")).unwrap();
    let r = Quat::from_scaled_axis(Vec3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2));
    let p = Vec3::new(0.1, 0.2, 0.3);
    let want = [(Vec3::zeros(), 0.004), (Vec3::new(0.006, 0.002, 0.0), 0.002)];
    for (k, (o, rad)) in want.iter().enumerate() {
        let got = w.spheres.position[k];
        // Rotations of a few-mm offset: rounding of order 1e-18 m.
        assert!((got - (p + r * o)).norm() < 1e-15, "sphere {k}: {got:?}");
        assert_eq!(w.spheres.radius[k], *rad);
    }
    // The body sits at the centre of mass, between the two spheres.
    let c = w.bodies.position[0];
    assert!((c - p).norm() > 0.0 && (c - p).norm() < 0.006);
}

#[test]
fn factories_number_their_bodies_after_the_explicit_particles_without_overlaps() {
    let s = scenario(
        "[[particles]]\nradius = 0.003\nposition = [0.01, 0.01, 0.01]\nmaterial = \"soil\"\n\
         [[factories]]\nshapes = \"paper_soil\"\ncount = 60\nmaterial = \"soil\"\ntag = 4\n\
         region = { type = \"box\", min = [0, 0, 0], max = [0.02, 0.02, 0.02] }\n",
    );
    let w = s.build(Path::new(".")).unwrap();
    assert_eq!(w.bodies.len(), 61);
    // Bodies are sorted in memory; ids keep the file's order.
    let first = w.body_index(0).unwrap();
    assert_eq!(w.spheres.radius[w.body_sphere_range(first).start], 0.003);
    assert_eq!(w.bodies.tag[first], 0);
    assert!((1..61).all(|id| w.bodies.tag[w.body_index(id).unwrap()] == 4));
    let sp = &w.spheres;
    for i in 0..sp.len() {
        for j in i + 1..sp.len() {
            if sp.body[i] != sp.body[j] {
                let gap = (sp.position[i] - sp.position[j]).norm() - sp.radius[i] - sp.radius[j];
                // Touching is allowed; only rounding of the rotated offsets may show.
                assert!(gap > -1e-12, "spheres {i} and {j} overlap by {}", -gap);
            }
        }
    }
    // The same file gives the same particles.
    let again = s.build(Path::new(".")).unwrap();
    assert_eq!(again.spheres.position, w.spheres.position);
}

#[test]
fn box_and_stl_walls_become_meshes_and_stl_paths_are_relative_to_the_file() {
    let dir = std::env::temp_dir().join(format!("demcal-scenario-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let plate = crate::mesh::plate(0.1, 0.1, 2, 2).unwrap();
    std::fs::write(dir.join("plate.stl"), crate::mesh::stl::write_ascii(&plate, "plate")).unwrap();
    let s = scenario(
        "[[walls]]\nname = \"bin\"\nmaterial = \"steel\"\nshape = { type = \"box\", min = [0, 0, 0], max = [0.1, 0.2, 0.3] }\n\
         [[walls]]\nname = \"tray\"\nmaterial = \"steel\"\nshape = { type = \"stl\", path = \"plate.stl\", scale = 2, translate = [0, 0, 1] }\n",
    );
    let w = s.build(&dir).unwrap();
    let WallShape::Mesh(bin) = &w.walls[0].shape else { panic!("box is not a mesh") };
    assert_eq!(bin.triangle_count(), 12);
    assert!(
        (bin.bounds().min - Vec3::zeros()).norm() < 1e-15
            && (bin.bounds().max - Vec3::new(0.1, 0.2, 0.3)).norm() < 1e-15
    );
    let WallShape::Mesh(tray) = &w.walls[1].shape else { panic!("stl is not a mesh") };
    assert_eq!(tray.triangle_count(), 8);
    assert!((tray.bounds().extent().x - 0.2).abs() < 1e-6 && (tray.bounds().min.z - 1.0).abs() < 1e-6);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_domain_is_refused_when_inverted_or_when_a_body_starts_outside_it() {
    let particle = "[[particles]]\nposition = [0, 0, 0.01]\nmaterial = \"soil\"\n";
    let e = build_err(&format!("{particle}[domain]\nmin = [-1, -1, 0.02]\nmax = [1, 1, 1]\n"));
    assert!(e.contains("domain") && e.contains("body 0 starts outside it, at (0, 0, 0.01) m"), "{e}");
    let e = build_err(&format!("{particle}[domain]\nmin = [-1, -1, 0]\nmax = [1, -2, 1]\n"));
    assert!(e.contains("domain") && e.contains("min.y (-1) must be below max.y (-2)"), "{e}");
    let w =
        scenario(&format!("{particle}[domain]\nmin = [-1, -1, 0]\nmax = [1, 1, 1]\n")).build(Path::new(".")).unwrap();
    assert_eq!(w.domain().map(|d| d.max()), Some(Vec3::new(1.0, 1.0, 1.0)));
}
