//! Soil throwing by the rotary ridger: per-layer displacement statistics and the share of soil
//! thrown out of the worked strip.
//!
//! The paper's field test (§5) buries tracers in three layers (0–50, 50–100 and 100–150 mm
//! deep), runs the ginseng seedbed ridger over them (knife shaft 250 r/min, 1 km/h, 160 mm deep)
//! and reports, per layer, the displacement along the machine direction (the paper's "vertical",
//! the X axis) and across it (its "horizontal", the Y axis). The simulation reports the difference
//! of the layer's mean coordinates before and after; the field test the mean of the tracers'
//! absolute displacements (§5.2, §5.3). Both are given here, with the spread, the vertical
//! displacement, and the share of each layer moved at all:
//!
//! - **Axes.** `forward` is the machine direction and `lateral` the horizontal direction across
//!   it (both horizontal, perpendicular, any length); vertical is world +z. A particle's forward,
//!   lateral and vertical displacements are (final − initial)·f̂, ·l̂ and ·ẑ.
//! - **Layers.** Particles are grouped by a tag per particle, the layer id. [`depth_layers`] tags
//!   them by initial depth below the surface as the paper does; [`UNTAGGED`] particles belong to
//!   no layer.
//! - **Displaced.** A particle is displaced when it moved farther than
//!   [`FieldParams::displaced_threshold_m`] (default 10 mm, a fifth of the paper's 50 mm layer
//!   thickness and five of its 2 mm particles: smaller moves are settling and jostling, not
//!   throwing).
//! - **Thrown.** The strip is the band of lateral coordinates (p·l̂, measured from the world
//!   origin) worked by the knives, [`FieldParams::strip_lateral_m`]. The soil of the strip is
//!   every particle that starts in that band at or below the surface height
//!   [`FieldParams::surface_z`]. A particle of the strip is **thrown** when it ends either
//!   outside the band laterally (it left the furrow, towards the negative or the positive lateral
//!   side: onto the bed or over to the far side of the ditch) or inside it but above the original
//!   surface by more than [`FieldParams::lift_margin_m`] (heaped onto the strip). The shares are
//!   fractions of the soil of the strip. The margin defaults to zero, the literal reading of
//!   "above the original surface"; loosened soil bulks, so a margin of the expected bulking rise
//!   keeps merely loosened surface soil from counting as thrown.

use std::collections::BTreeMap;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::error::{MeasureError, Result};
use super::stats::mean_sd;
use super::{check_finite, check_len, check_points, check_positive};

/// The tag of a particle that belongs to no layer.
pub const UNTAGGED: u32 = u32::MAX;

/// Largest cosine accepted between directions that must be perpendicular (or between a direction
/// that must be horizontal and the vertical): 1e-6, i.e. within 0.2 arc seconds of the right
/// angle, tight enough to catch a swapped or tilted axis, loose enough for axes computed with
/// sines and cosines.
const RIGHT_ANGLE_TOLERANCE: f64 = 1e-6;

/// The machine and the soil bin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FieldParams {
    /// The machine's forward direction, horizontal (need not be unit length).
    pub forward: Vector3<f64>,
    /// The lateral direction, horizontal and perpendicular to `forward` (need not be unit length).
    pub lateral: Vector3<f64>,
    /// Height of the original soil surface, in m.
    pub surface_z: f64,
    /// The worked strip, `[low, high]` in lateral coordinate p·l̂ (m, from the world origin along
    /// the unit lateral direction).
    pub strip_lateral_m: [f64; 2],
    /// A particle moved farther than this is displaced, in m. Default 0.01 (10 mm): a fifth of the
    /// paper's 50 mm layer and five 2 mm particles.
    #[serde(default = "default_displaced_threshold")]
    pub displaced_threshold_m: f64,
    /// A particle of the strip ending inside it laterally is thrown when it ends higher than
    /// `surface_z` + this, in m, ≥ 0. Default 0: "above the original surface".
    #[serde(default)]
    pub lift_margin_m: f64,
}

fn default_displaced_threshold() -> f64 {
    0.01
}

impl FieldParams {
    /// The defaults for a machine running along `forward` over a strip `strip_lateral_m` of a bin
    /// whose surface is at `surface_z` (m).
    pub fn new(forward: Vector3<f64>, lateral: Vector3<f64>, surface_z: f64, strip_lateral_m: [f64; 2]) -> Self {
        Self {
            forward,
            lateral,
            surface_z,
            strip_lateral_m,
            displaced_threshold_m: default_displaced_threshold(),
            lift_margin_m: 0.0,
        }
    }

    /// Checks every parameter, naming the first bad one; returns the unit forward and lateral
    /// directions.
    pub fn validate(&self) -> Result<(Vector3<f64>, Vector3<f64>)> {
        let unit = |field: &str, v: &Vector3<f64>| {
            check_points(field, std::slice::from_ref(v))?;
            let n = v.norm();
            if n == 0.0 {
                return Err(MeasureError::invalid(field, "must not be the zero vector"));
            }
            let u = v / n;
            if u.z.abs() > RIGHT_ANGLE_TOLERANCE {
                return Err(MeasureError::invalid(
                    field,
                    format!("must be horizontal (z component {:.3e} of unit)", u.z),
                ));
            }
            Ok(u)
        };
        let f = unit("params.forward", &self.forward)?;
        let l = unit("params.lateral", &self.lateral)?;
        if f.dot(&l).abs() > RIGHT_ANGLE_TOLERANCE {
            return Err(MeasureError::invalid(
                "params.lateral",
                format!("must be perpendicular to params.forward (cosine {:.3e})", f.dot(&l)),
            ));
        }
        check_finite("params.surface_z", self.surface_z)?;
        let [lo, hi] = self.strip_lateral_m;
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(MeasureError::invalid(
                "params.strip_lateral_m",
                format!("need finite low < high, got [{lo}, {hi}]"),
            ));
        }
        check_positive("params.displaced_threshold_m", self.displaced_threshold_m)?;
        check_finite("params.lift_margin_m", self.lift_margin_m)?;
        if self.lift_margin_m < 0.0 {
            return Err(MeasureError::invalid(
                "params.lift_margin_m",
                format!("must not be negative, got {}", self.lift_margin_m),
            ));
        }
        Ok((f, l))
    }
}

/// Displacement statistics of one layer. Standard deviations are sample ones (n − 1; zero for a
/// single particle).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LayerDisplacement {
    /// The layer's tag.
    pub tag: u32,
    /// Particles in the layer.
    pub count: usize,
    /// Mean initial depth below the original surface, in m.
    pub mean_initial_depth_m: f64,
    /// Mean forward displacement (along the machine direction), in m: the simulation's measure
    /// in the paper, the difference of the mean coordinates.
    pub mean_forward_m: f64,
    /// Standard deviation of the forward displacement, in m.
    pub sd_forward_m: f64,
    /// Mean absolute forward displacement, in m: the field test's measure in the paper.
    pub mean_abs_forward_m: f64,
    /// Mean lateral displacement, in m.
    pub mean_lateral_m: f64,
    /// Standard deviation of the lateral displacement, in m.
    pub sd_lateral_m: f64,
    /// Mean absolute lateral displacement, in m.
    pub mean_abs_lateral_m: f64,
    /// Mean vertical displacement (up positive), in m.
    pub mean_vertical_m: f64,
    /// Standard deviation of the vertical displacement, in m.
    pub sd_vertical_m: f64,
    /// Fraction of the layer moved farther than `params.displaced_threshold_m`, in [0, 1].
    pub share_displaced: f64,
    /// Particles of the layer that start in the soil of the strip.
    pub strip_count: usize,
    /// Fraction of those thrown (see the module documentation); `None` when there are none.
    pub share_thrown: Option<f64>,
}

/// The soil-throwing measurement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FieldMeasurement {
    /// One entry per tag present (other than [`UNTAGGED`]), by increasing tag.
    pub layers: Vec<LayerDisplacement>,
    /// Particles given.
    pub particle_count: usize,
    /// Particles starting in the soil of the strip: the denominator of the shares below.
    pub strip_count: usize,
    /// Share of the strip's soil thrown: the sum of the three shares below.
    pub thrown_share: f64,
    /// Share ending beyond the strip's low lateral edge.
    pub share_out_negative_side: f64,
    /// Share ending beyond the strip's high lateral edge.
    pub share_out_positive_side: f64,
    /// Share ending inside the strip laterally but above the original surface (+ margin).
    pub share_above_surface: f64,
}

/// Where a particle of the strip ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Fate {
    NotInStrip,
    Stayed,
    OutNegative,
    OutPositive,
    AboveSurface,
}

fn fate(initial: &Vector3<f64>, fin: &Vector3<f64>, lateral: &Vector3<f64>, params: &FieldParams) -> Fate {
    let [lo, hi] = params.strip_lateral_m;
    let s0 = initial.dot(lateral);
    if !(lo <= s0 && s0 <= hi && initial.z <= params.surface_z) {
        return Fate::NotInStrip;
    }
    let s1 = fin.dot(lateral);
    if s1 < lo {
        Fate::OutNegative
    } else if s1 > hi {
        Fate::OutPositive
    } else if fin.z > params.surface_z + params.lift_margin_m {
        Fate::AboveSurface
    } else {
        Fate::Stayed
    }
}

/// Measures the soil displacement of a throwing run; see the [module documentation](self).
///
/// `initial` and `final_positions` are the particle centres before and after, in m, and `tags`
/// their layer ids, all in the same order. Fails on mismatched lengths, non-finite values, invalid
/// parameters, no particles, or no particle starting in the strip.
pub fn measure_field(
    initial: &[Vector3<f64>],
    final_positions: &[Vector3<f64>],
    tags: &[u32],
    params: &FieldParams,
) -> Result<FieldMeasurement> {
    let (forward, lateral) = params.validate()?;
    check_len("final_positions", final_positions.len(), "initial_positions", initial.len())?;
    check_len("tags", tags.len(), "initial_positions", initial.len())?;
    check_points("initial_positions", initial)?;
    check_points("final_positions", final_positions)?;
    if initial.is_empty() {
        return Err(MeasureError::TooFewParticles { got: 0, needed: 1 });
    }

    let fates: Vec<Fate> = initial.iter().zip(final_positions).map(|(a, b)| fate(a, b, &lateral, params)).collect();
    let strip_count = fates.iter().filter(|f| **f != Fate::NotInStrip).count();
    if strip_count == 0 {
        let [lo, hi] = params.strip_lateral_m;
        return Err(MeasureError::invalid(
            "params.strip_lateral_m",
            format!(
                "no particle starts in the strip (lateral {lo} to {hi} m, at or below the surface z = {} m)",
                params.surface_z
            ),
        ));
    }
    let share = |fate: Fate| fates.iter().filter(|f| **f == fate).count() as f64 / strip_count as f64;
    let (neg, pos, above) = (share(Fate::OutNegative), share(Fate::OutPositive), share(Fate::AboveSurface));

    let mut by_tag: BTreeMap<u32, Vec<usize>> = BTreeMap::new();
    for (i, &t) in tags.iter().enumerate() {
        if t != UNTAGGED {
            by_tag.entry(t).or_default().push(i);
        }
    }
    let layers = by_tag
        .into_iter()
        .map(|(tag, idx)| {
            let delta = |i: usize| final_positions[i] - initial[i];
            let fwd = idx.iter().map(|&i| delta(i).dot(&forward));
            let lat = idx.iter().map(|&i| delta(i).dot(&lateral));
            let up = idx.iter().map(|&i| delta(i).z);
            let n = idx.len() as f64;
            let ((mean_forward_m, sd_forward_m), (mean_lateral_m, sd_lateral_m), (mean_vertical_m, sd_vertical_m)) = (
                mean_sd(fwd.clone()).unwrap_or_default(),
                mean_sd(lat.clone()).unwrap_or_default(),
                mean_sd(up).unwrap_or_default(),
            );
            let displaced = idx.iter().filter(|&&i| delta(i).norm() > params.displaced_threshold_m).count();
            let in_strip: Vec<Fate> = idx.iter().map(|&i| fates[i]).filter(|f| *f != Fate::NotInStrip).collect();
            let thrown = in_strip.iter().filter(|f| **f != Fate::Stayed).count();
            LayerDisplacement {
                tag,
                count: idx.len(),
                mean_initial_depth_m: idx.iter().map(|&i| params.surface_z - initial[i].z).sum::<f64>() / n,
                mean_forward_m,
                sd_forward_m,
                mean_abs_forward_m: fwd.map(f64::abs).sum::<f64>() / n,
                mean_lateral_m,
                sd_lateral_m,
                mean_abs_lateral_m: lat.map(f64::abs).sum::<f64>() / n,
                mean_vertical_m,
                sd_vertical_m,
                share_displaced: displaced as f64 / n,
                strip_count: in_strip.len(),
                share_thrown: (!in_strip.is_empty()).then(|| thrown as f64 / in_strip.len() as f64),
            }
        })
        .collect();

    Ok(FieldMeasurement {
        layers,
        particle_count: initial.len(),
        strip_count,
        thrown_share: neg + pos + above,
        share_out_negative_side: neg,
        share_out_positive_side: pos,
        share_above_surface: above,
    })
}

/// Tags particles by initial depth below the surface, as the paper colours its layers: a
/// particle of the strip (see the module documentation) whose centre lies at a depth
/// `surface_z − z` in `[boundaries_m[i], boundaries_m[i + 1])` gets tag `i`; every other particle
/// gets [`UNTAGGED`]. The paper's scheme is `[0.0, 0.05, 0.10, 0.15]`. `boundaries_m` must be
/// finite, increasing, at least two.
pub fn depth_layers(initial: &[Vector3<f64>], params: &FieldParams, boundaries_m: &[f64]) -> Result<Vec<u32>> {
    let (_, lateral) = params.validate()?;
    check_points("initial_positions", initial)?;
    if boundaries_m.len() < 2 {
        return Err(MeasureError::invalid(
            "boundaries_m",
            format!("need at least 2 depths, got {}", boundaries_m.len()),
        ));
    }
    if boundaries_m.len() > UNTAGGED as usize {
        return Err(MeasureError::invalid("boundaries_m", "more layers than there are tags"));
    }
    if let Some(i) = boundaries_m.iter().position(|b| !b.is_finite()) {
        return Err(MeasureError::invalid(format!("boundaries_m[{i}]"), format!("not finite: {}", boundaries_m[i])));
    }
    if let Some(i) = boundaries_m.windows(2).position(|w| w[0] >= w[1]) {
        return Err(MeasureError::invalid(
            format!("boundaries_m[{}]", i + 1),
            format!("depths must increase, got {} after {}", boundaries_m[i + 1], boundaries_m[i]),
        ));
    }
    let [lo, hi] = params.strip_lateral_m;
    Ok(initial
        .iter()
        .map(|p| {
            let s = p.dot(&lateral);
            let depth = params.surface_z - p.z;
            if !(lo <= s && s <= hi) {
                return UNTAGGED;
            }
            // The last boundary at or above the depth opens the layer.
            match boundaries_m.partition_point(|b| *b <= depth) {
                0 => UNTAGGED,
                k if k == boundaries_m.len() => UNTAGGED,
                k => (k - 1) as u32,
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use dem_core::factory::SplitMix64;

    /// The paper's layer boundaries, depths in m.
    const LAYERS: [f64; 4] = [0.0, 0.05, 0.10, 0.15];
    /// The soil bin: surface at z = 0.2 m; the strip is 0.3 m wide around y = 0.
    const SURFACE: f64 = 0.2;
    const STRIP: [f64; 2] = [-0.15, 0.15];

    /// A soil bin 1 m long, 0.5 m wide and 0.2 m deep on a 10 mm lattice, jittered.
    fn bin(rng: &mut SplitMix64) -> Vec<Vector3<f64>> {
        let mut out = Vec::new();
        for i in 0..100 {
            for j in -25..25 {
                for k in 0..20 {
                    let jitter = |rng: &mut SplitMix64| rng.uniform(-0.002, 0.002);
                    out.push(Vector3::new(
                        0.005 + i as f64 * 0.01 + jitter(rng),
                        0.005 + j as f64 * 0.01 + jitter(rng),
                        0.005 + k as f64 * 0.01 + jitter(rng),
                    ));
                }
            }
        }
        out
    }

    fn params(forward: Vector3<f64>, lateral: Vector3<f64>) -> FieldParams {
        FieldParams::new(forward, lateral, SURFACE, STRIP)
    }

    /// Deeper soil is thrown farther (§5.4): forward 0.10 m + 2 × depth, lateral 0.03 m + 0.5 ×
    /// depth, up 0.05 m − depth, each with Gaussian scatter of 10 mm, in the machine's axes.
    fn throw(depth: f64, rng: &mut SplitMix64) -> [f64; 3] {
        [
            0.10 + 2.0 * depth + 0.01 * rng.standard_normal(),
            0.03 + 0.5 * depth + 0.01 * rng.standard_normal(),
            0.05 - depth + 0.01 * rng.standard_normal(),
        ]
    }

    /// The bin thrown by `throw`, inside the strip only, with the machine along `forward`; the
    /// bin is laid out in machine coordinates and turned into the world by `to_world`.
    fn thrown_bin(seed: u64, heading_rad: f64) -> (Vec<Vector3<f64>>, Vec<Vector3<f64>>, FieldParams) {
        let mut rng = SplitMix64::new(seed);
        let (s, c) = heading_rad.sin_cos();
        let to_world = |v: [f64; 3]| Vector3::new(c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]);
        let machine = bin(&mut rng);
        let initial: Vec<Vector3<f64>> = machine.iter().map(|p| to_world([p.x, p.y, p.z])).collect();
        let fin = machine
            .iter()
            .zip(&initial)
            .map(|(p, w)| {
                let in_strip = STRIP[0] <= p.y && p.y <= STRIP[1];
                let depth = SURFACE - p.z;
                if in_strip && depth < 0.16 { w + to_world(throw(depth, &mut rng)) } else { *w }
            })
            .collect();
        (initial, fin, params(to_world([1.0, 0.0, 0.0]), to_world([0.0, 1.0, 0.0])))
    }

    #[test]
    fn per_layer_throw_is_recovered() {
        let (initial, fin, p) = thrown_bin(1, 0.0);
        let tags = depth_layers(&initial, &p, &LAYERS).unwrap();
        let m = measure_field(&initial, &fin, &tags, &p).unwrap();
        assert_eq!(m.layers.iter().map(|l| l.tag).collect::<Vec<_>>(), [0, 1, 2]);
        for l in &m.layers {
            // 100 × 30 columns of the strip, 5 layers of the lattice each (lattice rows whose
            // jittered centres straddle a boundary may change layer, hence the slack).
            assert!(l.count.abs_diff(15_000) < 200, "{l:?}");
            let depth = l.mean_initial_depth_m;
            assert!((depth - (0.025 + 0.05 * l.tag as f64)).abs() < 0.001, "{l:?}");
            // Within a layer the mean depth varies the mean throw; its depth spread (50 mm
            // uniform, sd 14 mm) adds 2 × 14 = 29 mm of forward spread to the 10 mm scatter.
            let [f, s, u] = [0.10 + 2.0 * depth, 0.03 + 0.5 * depth, 0.05 - depth];
            // Standard errors of these means are ~0.3 mm; 1 mm is over three of them.
            assert!((l.mean_forward_m - f).abs() < 1e-3, "{l:?}");
            assert!((l.mean_lateral_m - s).abs() < 1e-3, "{l:?}");
            assert!((l.mean_vertical_m - u).abs() < 1e-3, "{l:?}");
            let sd_depth = 0.05 / 12f64.sqrt();
            let expect_sd = |k: f64| (0.01f64.powi(2) + (k * sd_depth).powi(2)).sqrt();
            assert_relative_eq!(l.sd_forward_m, expect_sd(2.0), max_relative = 0.05);
            assert_relative_eq!(l.sd_lateral_m, expect_sd(0.5), max_relative = 0.05);
            assert_relative_eq!(l.sd_vertical_m, expect_sd(1.0), max_relative = 0.05);
            // All displacements are positive forward, so the absolute mean equals the mean.
            assert_relative_eq!(l.mean_abs_forward_m, l.mean_forward_m, max_relative = 1e-9);
            assert!(l.mean_abs_lateral_m >= l.mean_lateral_m);
            assert_eq!(l.share_displaced, 1.0, "every particle moved at least 0.1 m: {l:?}");
            assert_eq!(l.strip_count, l.count);
        }
        // As in the field (§5.4): the deeper the layer, the farther it is thrown forward, and the
        // forward displacement exceeds the lateral one.
        assert!(m.layers.windows(2).all(|w| w[1].mean_forward_m > w[0].mean_forward_m));
        assert!(m.layers.iter().all(|l| l.mean_forward_m > l.mean_lateral_m));
    }

    #[test]
    fn results_do_not_depend_on_the_machine_heading() {
        let (i0, f0, p0) = thrown_bin(2, 0.0);
        let (i1, f1, p1) = thrown_bin(2, 0.7);
        // The same layers, in the strip of the machine's own lateral coordinate.
        let m0 = measure_field(&i0, &f0, &depth_layers(&i0, &p0, &LAYERS).unwrap(), &p0).unwrap();
        let m1 = measure_field(&i1, &f1, &depth_layers(&i1, &p1, &LAYERS).unwrap(), &p1).unwrap();
        assert_eq!(m0.strip_count, m1.strip_count);
        assert_relative_eq!(m0.thrown_share, m1.thrown_share);
        for (a, b) in m0.layers.iter().zip(&m1.layers) {
            assert_eq!(a.count, b.count);
            // Rotating by 0.7 rad changes the rounding only.
            assert_relative_eq!(a.mean_forward_m, b.mean_forward_m, epsilon = 1e-12);
            assert_relative_eq!(a.sd_lateral_m, b.sd_lateral_m, epsilon = 1e-12);
            assert_relative_eq!(a.mean_vertical_m, b.mean_vertical_m, epsilon = 1e-12);
        }
    }

    #[test]
    fn thrown_share_counts_each_side_and_heaped_soil() {
        let p = params(Vector3::x(), Vector3::y());
        let at = |y: f64, z: f64| Vector3::new(0.5, y, z);
        let mut initial = Vec::new();
        let mut fin = Vec::new();
        let mut push = |a: Vector3<f64>, b: Vector3<f64>, n: usize| {
            for _ in 0..n {
                initial.push(a);
                fin.push(b);
            }
        };
        push(at(0.0, 0.1), at(-0.3, 0.25), 10); // over the low edge
        push(at(0.1, 0.1), at(0.4, 0.22), 20); // over the high edge
        push(at(0.0, 0.15), at(0.05, 0.21), 15); // heaped onto the strip
        push(at(0.0, 0.15), at(0.0, 0.18), 55); // loosened in place
        push(at(0.3, 0.1), at(0.5, 0.3), 40); // starts outside the strip: not the strip's soil
        push(at(0.0, 0.25), at(0.5, 0.3), 5); // starts above the surface: not soil of the strip
        let tags = vec![0; initial.len()];
        let m = measure_field(&initial, &fin, &tags, &p).unwrap();
        assert_eq!((m.particle_count, m.strip_count), (145, 100));
        assert_relative_eq!(m.share_out_negative_side, 0.10);
        assert_relative_eq!(m.share_out_positive_side, 0.20);
        assert_relative_eq!(m.share_above_surface, 0.15);
        assert_relative_eq!(m.thrown_share, 0.45);
        assert_eq!(m.layers[0].share_thrown, Some(0.45));
        // A margin of 20 mm for bulking: the heaped soil at 10 mm over the surface stays.
        let bulking = FieldParams { lift_margin_m: 0.02, ..p.clone() };
        let m = measure_field(&initial, &fin, &tags, &bulking).unwrap();
        assert_relative_eq!(m.share_above_surface, 0.0);
        assert_relative_eq!(m.thrown_share, 0.30);
    }

    #[test]
    fn share_displaced_follows_the_threshold() {
        let p = params(Vector3::x(), Vector3::y());
        let initial = vec![Vector3::new(0.0, 0.0, 0.1); 4];
        let fin = vec![
            Vector3::new(0.005, 0.0, 0.1),
            Vector3::new(0.0, 0.009, 0.1),
            Vector3::new(0.0, 0.0, 0.115),
            Vector3::new(0.02, 0.02, 0.1),
        ];
        let m = measure_field(&initial, &fin, &[7; 4], &p).unwrap();
        assert_eq!(m.layers[0].tag, 7);
        assert_eq!(m.layers[0].share_displaced, 0.5);
        let m = measure_field(&initial, &fin, &[7; 4], &FieldParams { displaced_threshold_m: 0.001, ..p }).unwrap();
        assert_eq!(m.layers[0].share_displaced, 1.0);
        // Mean-versus-absolute: two opposite lateral moves cancel in the mean only.
        let fin = vec![Vector3::new(0.0, 0.02, 0.1), Vector3::new(0.0, -0.02, 0.1)];
        let m = measure_field(&initial[..2], &fin, &[0, 0], &params(Vector3::x(), Vector3::y())).unwrap();
        assert_relative_eq!(m.layers[0].mean_lateral_m, 0.0);
        assert_relative_eq!(m.layers[0].mean_abs_lateral_m, 0.02);
        assert_relative_eq!(m.layers[0].sd_lateral_m, 0.02 * 2f64.sqrt());
    }

    #[test]
    fn depth_layers_follow_the_papers_scheme() {
        let p = params(Vector3::x(), Vector3::y());
        let at = |y: f64, depth: f64| Vector3::new(0.0, y, SURFACE - depth);
        let initial = [
            at(0.0, 0.0),
            at(0.0, 0.049),
            at(0.1, 0.0501),
            at(-0.1, 0.149),
            at(0.0, 0.1501),
            at(0.0, -0.01),
            at(0.2, 0.02),
        ];
        let tags = depth_layers(&initial, &p, &LAYERS).unwrap();
        assert_eq!(tags, [0, 0, 1, 2, UNTAGGED, UNTAGGED, UNTAGGED]);
        // Untagged particles belong to no layer but are still soil of the strip if they start in it.
        let m = measure_field(&initial, &initial, &tags, &p).unwrap();
        assert_eq!(m.layers.iter().map(|l| (l.tag, l.count)).collect::<Vec<_>>(), [(0, 2), (1, 1), (2, 1)]);
        assert_eq!(m.strip_count, 5);
        assert_eq!(m.thrown_share, 0.0);
        assert!(m.layers.iter().all(|l| l.mean_forward_m == 0.0 && l.sd_forward_m == 0.0 && l.share_displaced == 0.0));

        let e = depth_layers(&initial, &p, &[0.0, 0.1, 0.05]).unwrap_err();
        assert_eq!(e.to_string(), "boundaries_m[2]: depths must increase, got 0.05 after 0.1");
        assert!(depth_layers(&initial, &p, &[0.0]).is_err());
    }

    #[test]
    fn bad_inputs_are_named() {
        let p = params(Vector3::x(), Vector3::y());
        let a = vec![Vector3::new(0.0, 0.0, 0.1); 4];
        let e = measure_field(&a, &a[..3], &[0; 4], &p).unwrap_err();
        assert_eq!(e.to_string(), "final_positions: length 3 differs from initial_positions length 4");
        let e = measure_field(&a, &a, &[0; 5], &p).unwrap_err();
        assert_eq!(e.to_string(), "tags: length 5 differs from initial_positions length 4");
        let mut b = a.clone();
        b[3].x = f64::NAN;
        let e = measure_field(&a, &b, &[0; 4], &p).unwrap_err();
        assert!(e.to_string().starts_with("final_positions[3]: not finite"), "{e}");
        assert_eq!(measure_field(&[], &[], &[], &p).unwrap_err(), MeasureError::TooFewParticles { got: 0, needed: 1 });
        let e = measure_field(&a, &a, &[0; 4], &params(Vector3::x(), Vector3::new(1.0, 1.0, 0.0))).unwrap_err();
        assert!(e.to_string().starts_with("params.lateral: must be perpendicular to params.forward"), "{e}");
        let e = measure_field(&a, &a, &[0; 4], &params(Vector3::new(1.0, 0.0, 0.1), Vector3::y())).unwrap_err();
        assert!(e.to_string().starts_with("params.forward: must be horizontal"), "{e}");
        let e = measure_field(&a, &a, &[0; 4], &params(Vector3::x(), Vector3::zeros())).unwrap_err();
        assert_eq!(e.to_string(), "params.lateral: must not be the zero vector");
        let e = measure_field(&a, &a, &[0; 4], &FieldParams { strip_lateral_m: [0.2, 0.1], ..p.clone() }).unwrap_err();
        assert_eq!(e.to_string(), "params.strip_lateral_m: need finite low < high, got [0.2, 0.1]");
        let e = measure_field(&a, &a, &[0; 4], &FieldParams { strip_lateral_m: [0.2, 0.3], ..p.clone() }).unwrap_err();
        assert!(e.to_string().starts_with("params.strip_lateral_m: no particle starts in the strip"), "{e}");
        let e = measure_field(&a, &a, &[0; 4], &FieldParams { lift_margin_m: -0.01, ..p }).unwrap_err();
        assert_eq!(e.to_string(), "params.lift_margin_m: must not be negative, got -0.01");
    }

    #[test]
    fn measurement_and_params_round_trip_through_json() {
        let (initial, fin, p) = thrown_bin(3, 0.0);
        let tags = depth_layers(&initial, &p, &LAYERS).unwrap();
        let m = measure_field(&initial, &fin, &tags, &p).unwrap();
        let back: FieldMeasurement = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
        assert_eq!(back.layers.len(), 3);
        assert_relative_eq!(back.layers[2].mean_forward_m, m.layers[2].mean_forward_m, max_relative = 1e-15);
        assert_eq!(back.strip_count, m.strip_count);
        let p: FieldParams = serde_json::from_str(
            r#"{"forward": [1, 0, 0], "lateral": [0, 1, 0], "surface_z": 0.2, "strip_lateral_m": [-0.15, 0.15]}"#,
        )
        .unwrap();
        assert_eq!(p, params(Vector3::x(), Vector3::y()));
    }
}
