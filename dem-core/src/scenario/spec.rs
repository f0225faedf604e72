//! The tables of a scenario file, as serde reads them. Every field gives its unit and, where it
//! may be left out, its default and the reason for it. Vectors are `[x, y, z]` arrays in SI units;
//! z is up. `docs/scenario.md` is the user's version of this file.

use serde::de::{self, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize};

/// Name of the built-in one-sphere template.
pub const SPHERE: &str = "sphere";
/// Built-in templates: a plain sphere and the three clumps of the ginseng-soil paper (see
/// [`crate::clump::ClumpTemplate::straight_line_three`] and its siblings), each made of spheres of
/// the particle's `radius`.
pub const BUILTIN_TEMPLATES: [&str; 4] = [SPHERE, "line3", "triangle3", "tetra4"];
/// Name of the built-in shape mix: the paper's three clumps by its mass fractions
/// ([`crate::clump::ShapeMix::paper_soil`]). Only a factory's `shapes` can name it.
pub const PAPER_SOIL: &str = "paper_soil";
/// The sphere radius of built-in templates when none is given, m: the paper's 1 mm soil spheres.
pub const DEFAULT_RADIUS: f64 = 1e-3;

fn default_gravity() -> [f64; 3] {
    [0.0, 0.0, -9.81]
}

fn one() -> f64 {
    1.0
}

fn yes() -> bool {
    true
}

fn z_axis() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}

fn sphere_name() -> String {
    SPHERE.to_owned()
}

fn is_zero3(v: &[f64; 3]) -> bool {
    *v == [0.0; 3]
}

/// `[simulation]`: how long, how fine, which way is down.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Simulation {
    /// Simulated time to run, s.
    pub duration: f64,
    /// Time step, s. Default: 20 % of the Rayleigh time step of the softest, smallest sphere
    /// ([`crate::timestep::DEFAULT_FRACTION`], the conservative end of EDEM's 20–40 %). A step
    /// above the Rayleigh time step is refused.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt: Option<f64>,
    /// Gravity, m/s². Default `[0, 0, -9.81]`: z is up, as in the paper's trials.
    #[serde(default = "default_gravity")]
    pub gravity: [f64; 3],
    /// Base seed of the factories: factory `i` uses `seed + i` unless it sets its own, so two
    /// factories never share a stream. Default 0.
    #[serde(default)]
    pub seed: u64,
    /// Steps between re-sorts of the bodies in memory along a space-filling curve (0: sorted only
    /// before the first step). Default [`crate::DEFAULT_SORT_INTERVAL`], LAMMPS' `atom_modify
    /// sort` default: often enough that a flowing bed's neighbours stay close in memory, rarely
    /// enough that the sort costs nothing measurable.
    #[serde(default = "default_sort_interval")]
    pub sort_interval: u64,
}

fn default_sort_interval() -> u64 {
    crate::DEFAULT_SORT_INTERVAL
}

/// `[[materials]]`: a bulk material of particles or walls.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Name, used by pairs, particles, factories and walls (`soil`, `steel`).
    pub name: String,
    /// Density, kg/m³ (the paper's soil: 1061.4). Walls have infinite mass; theirs is ignored.
    pub density: f64,
    /// Shear modulus G, Pa (the paper's soil: 2.73e6; Q235 steel: 7.92e10).
    pub shear_modulus: f64,
    /// Poisson's ratio ν, dimensionless, in [0, 0.5).
    pub poisson: f64,
}

/// `[[pairs]]`: contact parameters of two materials, the fields of [`crate::PairParams`]. Every
/// pair of materials that can touch (particle–particle and particle–wall) needs one; pairs are
/// set explicitly, as in EDEM calibration studies, never derived by a combining rule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PairSpec {
    /// The two material names (order does not matter; the same name twice for like-on-like).
    pub materials: [String; 2],
    /// Coefficient of restitution e, in (0, 1].
    pub restitution: f64,
    /// Static friction coefficient μs, ≥ 0.
    pub static_friction: f64,
    /// Rolling friction coefficient μr (EDEM type A), ≥ 0. Default 0: no rolling resistance.
    #[serde(default)]
    pub rolling_friction: f64,
    /// JKR surface energy γ, J/m², ≥ 0. Default 0: no cohesion (plain Hertz–Mindlin).
    #[serde(default)]
    pub surface_energy: f64,
}

/// `[[templates]]`: a user clump template.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TemplateSpec {
    /// Name, used by particles and factories; must differ from the built-in names.
    pub name: String,
    /// Spheres as `[x, y, z, r]`: centre in the template frame and radius, m. Spheres may
    /// overlap; the body is their union (mass and inertia count each point once).
    pub spheres: Vec<[f64; 4]>,
}

/// `[[particles]]`: one explicitly placed body. Bodies are numbered in file order, explicit
/// particles first and then each factory's output, and never re-sorted, so probes can name them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleSpec {
    /// Template name: a built-in (`sphere`, `line3`, `triangle3`, `tetra4`) or a `[[templates]]`
    /// name. Default `sphere`.
    #[serde(default = "sphere_name")]
    pub template: String,
    /// Sphere radius of a built-in template, m. Default 1 mm (the paper's soil spheres). Not
    /// allowed with a user template, whose radii are in its table; use `scale`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Factor on the template's offsets and radii, > 0. Default 1.
    #[serde(default = "one")]
    pub scale: f64,
    /// Where the template's origin goes, m. For the built-ins the origin is the centre of mass.
    pub position: [f64; 3],
    /// Velocity of the centre of mass, m/s. Default 0.
    #[serde(default, skip_serializing_if = "is_zero3")]
    pub velocity: [f64; 3],
    /// Angular velocity, rad/s, world frame. Default 0.
    #[serde(default, skip_serializing_if = "is_zero3")]
    pub angular_velocity: [f64; 3],
    /// Rotation of the template frame as a rotation vector (axis × angle), rad: `[0, 0, 1.5708]`
    /// turns it 90° about z. Default 0 (template axes along the world axes).
    #[serde(default, skip_serializing_if = "is_zero3")]
    pub orientation: [f64; 3],
    /// Material name.
    pub material: String,
    /// A label carried into the outputs. Default 0.
    #[serde(default)]
    pub tag: u32,
}

/// `[[factories]]`: fill a region with non-overlapping particles (random sequential addition, see
/// [`crate::factory`]). Particles are created at time 0, avoiding the explicit particles and the
/// earlier factories' output; walls are not obstacles, so keep the region inside its container.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FactorySpec {
    /// Where particles are created; every sphere lies wholly inside.
    pub region: RegionSpec,
    /// Which shapes: `"paper_soil"` (the paper's mix), one template name, or a list of
    /// `{ template, fraction }` with mass fractions (normalised to sum to 1).
    pub shapes: ShapesSpec,
    /// Sphere radius of built-in templates, m. Default 1 mm (the paper's soil spheres).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Scale factor distribution. Default `{ type = "fixed", scale = 1 }`.
    #[serde(default)]
    pub size: SizeSpec,
    /// Stop after this many particles (give `count` or `mass`, not both).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub count: Option<usize>,
    /// Stop once this total mass is reached, kg (the paper's factory made 0.7 kg).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
    /// Seed of this factory's random stream. Default `simulation.seed` + the factory's index.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Label of every particle created. Default 0.
    #[serde(default)]
    pub tag: u32,
    /// Material name.
    pub material: String,
    /// Initial velocity of every particle, m/s. Default 0 (created at rest).
    #[serde(default, skip_serializing_if = "is_zero3")]
    pub velocity: [f64; 3],
    /// Placement attempts before giving up. Default [`crate::factory::DEFAULT_MAX_ATTEMPTS`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_attempts: Option<u64>,
}

/// A factory region.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum RegionSpec {
    /// The axis-aligned box `min ≤ x ≤ max`, m.
    Box {
        /// Lower corner, m.
        min: [f64; 3],
        /// Upper corner, m.
        max: [f64; 3],
    },
    /// A vertical (z-axis) cylinder.
    Cylinder {
        /// Axis position `[x, y]`, m.
        centre: [f64; 2],
        /// Radius, m.
        radius: f64,
        /// Bottom, m.
        z_min: f64,
        /// Top, m.
        z_max: f64,
    },
}

/// The shapes a factory makes.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ShapesSpec {
    /// `"paper_soil"` or a single template name.
    Named(String),
    /// Templates by mass fraction.
    Mix(Vec<ShapeEntry>),
}

/// One template of a factory's mix.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShapeEntry {
    /// Template name (built-in or user).
    pub template: String,
    /// Mass fraction, ≥ 0 (any unit: fractions are divided by their sum).
    pub fraction: f64,
}

// A string or a list: written by hand rather than `untagged`, so that an error inside a list
// entry keeps its own message and position instead of "did not match any variant".
impl<'de> Deserialize<'de> for ShapesSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = ShapesSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a template or mix name, or a list of { template, fraction }")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<ShapesSpec, E> {
                Ok(ShapesSpec::Named(s.to_owned()))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<ShapesSpec, A::Error> {
                let mut v = Vec::new();
                while let Some(e) = seq.next_element()? {
                    v.push(e);
                }
                Ok(ShapesSpec::Mix(v))
            }
        }
        d.deserialize_any(V)
    }
}

/// A factory's distribution of the scale factor applied to the templates (volume and mass grow
/// as scale³), as [`crate::factory::SizeDistribution`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum SizeSpec {
    /// Every particle at this scale.
    Fixed {
        /// The scale, > 0.
        scale: f64,
    },
    /// Uniform in [min, max].
    Uniform {
        /// Smallest scale, > 0.
        min: f64,
        /// Largest scale, ≥ min.
        max: f64,
    },
    /// Normal, truncated at ±3 sd; mean − 3 sd must be > 0.
    Normal {
        /// Mean scale.
        mean: f64,
        /// Standard deviation.
        sd: f64,
    },
    /// Listed `[scale, weight]` pairs, drawn in proportion to weight (a number fraction).
    Discrete {
        /// `[scale, weight]` pairs.
        scales: Vec<[f64; 2]>,
    },
}

impl Default for SizeSpec {
    fn default() -> Self {
        SizeSpec::Fixed { scale: 1.0 }
    }
}

/// `[[walls]]`: a wall of infinite mass with a kinematic schedule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    /// Name, unique: the series columns `<name>.fx` … `<name>.tz`.
    pub name: String,
    /// Material name.
    pub material: String,
    /// Geometry at time 0.
    pub shape: WallShapeSpec,
    /// Motion. Default: fixed.
    #[serde(default)]
    pub motion: MotionSpec,
}

/// Wall geometry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum WallShapeSpec {
    /// An infinite one-sided plane; particles on the side `normal` points to are pushed out.
    Plane {
        /// A point of the plane, m.
        point: [f64; 3],
        /// Normal towards the particles (normalised on reading).
        normal: [f64; 3],
    },
    /// A thin two-sided rectangular plate with edges.
    Rectangle {
        /// Centre, m.
        centre: [f64; 3],
        /// First half-axis (direction × half-length), m.
        half_u: [f64; 3],
        /// Second half-axis, perpendicular to the first, m.
        half_v: [f64; 3],
    },
    /// An open cylindrical shell (no lids), two-sided, with rim edges.
    Cylinder {
        /// Centre of the lower rim, m.
        base: [f64; 3],
        /// Axis from the lower to the upper rim (normalised on reading). Default `[0, 0, 1]`.
        #[serde(default = "z_axis")]
        axis: [f64; 3],
        /// Radius, m.
        radius: f64,
        /// Height, m.
        height: f64,
    },
    /// A closed axis-aligned box, meshed as 12 triangles ([`crate::mesh::cuboid`]). Mesh contacts
    /// are two-sided, so it holds particles inside as well as deflecting them outside.
    Box {
        /// Lower corner, m.
        min: [f64; 3],
        /// Upper corner, m.
        max: [f64; 3],
    },
    /// A triangle mesh from an STL file (ASCII or binary).
    Stl {
        /// File path, relative to the scenario file's folder.
        path: String,
        /// Factor on the file's coordinates (0.001 for a file in mm). Default 1.
        #[serde(default = "one")]
        scale: f64,
        /// Added to every vertex after scaling, m. Default 0.
        #[serde(default)]
        translate: [f64; 3],
    },
    /// A flat plate mesh in a horizontal plane ([`crate::mesh::plate`]), normal +z.
    Plate {
        /// Centre, m. Default 0.
        #[serde(default)]
        centre: [f64; 3],
        /// Side lengths `[x, y]`, m.
        size: [f64; 2],
        /// Cells `[nx, ny]`, two triangles each. Default `[1, 1]`.
        #[serde(default = "one_cell")]
        cells: [usize; 2],
    },
    /// A rotary blade mesh about the vertical axis through `centre` ([`crate::mesh::blade`]).
    Blade {
        /// Centre of the hub, m. Default 0.
        #[serde(default)]
        centre: [f64; 3],
        /// Radius where the blade leaves the hub, m, ≥ 0.
        hub_radius: f64,
        /// Tip radius, m.
        radius: f64,
        /// Width along the axis, m.
        width: f64,
        /// Sweep of the tip around the axis, rad. Default 0 (a flat paddle).
        #[serde(default)]
        bend_angle: f64,
        /// Cells from root to tip. Default 16.
        #[serde(default = "sixteen")]
        radial_segments: usize,
        /// Cells across the width. Default 2.
        #[serde(default = "two")]
        width_segments: usize,
    },
}

fn one_cell() -> [usize; 2] {
    [1, 1]
}

fn sixteen() -> usize {
    16
}

fn two() -> usize {
    2
}

/// A wall's motion, as [`crate::wall::Motion`]: constant velocity and angular velocity between
/// `start` and `stop`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct MotionSpec {
    /// Translation velocity while active, m/s. Default 0.
    #[serde(default)]
    pub velocity: [f64; 3],
    /// Angular velocity while active, rad/s (direction = axis, right-handed). Default 0.
    #[serde(default)]
    pub angular_velocity: [f64; 3],
    /// A point on the rotation axis at time 0, m (it moves with the translation). Default 0.
    #[serde(default)]
    pub pivot: [f64; 3],
    /// When the motion starts, s. Default 0.
    #[serde(default)]
    pub start: f64,
    /// When it stops, s. Default: never.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop: Option<f64>,
}

/// `[domain]`: the box bodies must stay in; one whose centre of mass leaves it is deleted at the
/// next neighbour-list build, as EDEM deletes particles that leave its domain (see
/// [`crate::domain`]). Default: none, the world is unbounded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DomainSpec {
    /// Lower corner, m.
    pub min: [f64; 3],
    /// Upper corner, m.
    pub max: [f64; 3],
}

/// `[output]`: what a run writes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Whether to write VTK snapshots. Default true.
    #[serde(default = "yes")]
    pub vtk: bool,
    /// Time between VTK snapshots, s. Default: a twentieth of the duration (21 frames), enough to
    /// watch a run without filling a disk.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vtk_interval: Option<f64>,
    /// Time between rows of `series.csv`, s. Default: a hundredth of the duration (101 rows).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub series_interval: Option<f64>,
    /// Probes recorded in the series.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub probes: Vec<ProbeSpec>,
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec { vtk: true, vtk_interval: None, series_interval: None, probes: Vec::new() }
    }
}

/// `[[output.probes]]`: give `body` for a particle probe (position, velocity, angular velocity)
/// or `bodies` for a contact probe (summed overlap and force between two bodies).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeSpec {
    /// Column prefix. Default `body<N>` or `contact<A>_<B>`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The body of a particle probe (file order, from 0: the body's id). Once a body is deleted
    /// for leaving the `domain`, its cells are empty.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body: Option<usize>,
    /// The two bodies of a contact probe; the force is the one on the first.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bodies: Option<[usize; 2]>,
}
