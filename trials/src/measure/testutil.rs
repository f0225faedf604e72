//! Synthetic particle data for the measurement tests, deterministic from a seed.

use dem_core::factory::SplitMix64;
use nalgebra::Vector3;

/// Turn of the test lattice about z, in rad (about 21.3°).
const LATTICE_TURN: f64 = 0.372;

/// Spheres as parallel arrays, as the measurements take them.
#[derive(Debug, Default)]
pub(crate) struct Spheres {
    pub positions: Vec<Vector3<f64>>,
    pub radii: Vec<f64>,
}

/// Fills the volume between the floor and a free surface with spheres of mean diameter `d` on a
/// simple-cubic lattice of spacing `d`, turned about z, its columns above the floor layer lifted
/// by a random fraction of `d`, each site jittered by up to ±0.15 d per axis and each radius by up
/// to ±10%, over the square |x − cx|, |y − cy| ≤ `half_extent`. A sphere is kept when
/// its top lies under the surface. `surface(x, y)` gives the surface height above the floor at a
/// lattice column, in coordinates relative to `centre`; it is called once per column in a fixed
/// order, so a closure may draw per-column noise.
pub(crate) fn fill_under(
    rng: &mut SplitMix64,
    d: f64,
    half_extent: f64,
    centre: [f64; 2],
    z_floor: f64,
    mut surface: impl FnMut(f64, f64) -> f64,
) -> Spheres {
    let mut out = Spheres::default();
    // The lattice is turned by an angle incommensurate with the measuring slabs, so that no slab
    // runs along a lattice row (an aligned row makes the surface a regular staircase).
    let (sa, ca) = LATTICE_TURN.sin_cos();
    let n = (std::f64::consts::SQRT_2 * half_extent / d).ceil() as i64;
    for i in -n..=n {
        for j in -n..=n {
            let (u, v) = (i as f64 * d, j as f64 * d);
            let (x, y) = (ca * u - sa * v, sa * u + ca * v);
            if x.abs() > half_extent || y.abs() > half_extent {
                continue;
            }
            let s = surface(x, y);
            // Above the first layer, which rests on the floor, each column is lifted by its own
            // random fraction of a diameter: otherwise all columns share the same layer heights
            // and the surface tops are quantised in z, a staircase no real pile has.
            let lift = rng.uniform(0.0, 1.0) * d;
            for k in 0.. {
                let r = 0.5 * d * (1.0 + rng.uniform(-0.1, 0.1));
                let jz = if k == 0 { rng.uniform(0.0, 0.15) * d } else { lift + rng.uniform(-0.15, 0.15) * d };
                let z = z_floor + r + k as f64 * d + jz;
                if z + r > z_floor + s {
                    break;
                }
                let jx = rng.uniform(-0.15, 0.15) * d;
                let jy = rng.uniform(-0.15, 0.15) * d;
                out.positions.push(Vector3::new(centre[0] + x + jx, centre[1] + y + jy, z));
                out.radii.push(r);
            }
        }
    }
    out
}

/// A right circular cone of base radius `base` and angle `angle_deg`, filled with spheres.
pub(crate) fn cone(seed: u64, d: f64, base: f64, angle_deg: f64, centre: [f64; 2], z_floor: f64) -> Spheres {
    let mut rng = SplitMix64::new(seed);
    let t = angle_deg.to_radians().tan();
    fill_under(&mut rng, d, base + d, centre, z_floor, |x, y| t * (base - x.hypot(y)))
}
