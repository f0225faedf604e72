//! The angle of repose of a pile, measured on its spheres.
//!
//! The paper lifts a 70 mm cylinder holding 700 g of soil and reads the angle of the pile left on
//! the plate from the X and Y directions with EDEM's *Protractor with Clipping* tool, averaging the
//! readings (§2.3 (1)); the physical pile is photographed from five directions (§4.1 (1)). A
//! protractor on a screenshot depends on where the user clicks. This module measures the same
//! thing without a user:
//!
//! 1. **Axis.** The pile axis is the vertical line through (x₀, y₀): given by the caller (the
//!    cylinder axis is known in a trial) or, by default, the horizontal centroid of all spheres.
//!    The centroid is right for a symmetric pile; for a lopsided one it moves towards the gentle
//!    side, which shifts every horizontal distance on a flank by the same amount and so leaves the
//!    fitted slopes unchanged.
//! 2. **Slabs.** Four vertical slabs through the axis, along +X, −X, +Y and −Y, as EDEM's clipping
//!    planes cut the pile. A sphere belongs to a slab when its centre lies on that side of the axis
//!    and within [`ReposeParams::slab_half_width_d`] of the slab's mid-plane (default 5 mean
//!    diameters d̄: wide enough that every horizontal bin holds about ten surface spheres, narrow
//!    enough that the slab is one flank of a paper-sized pile, whose base radius is ~45 d̄).
//! 3. **Free surface.** The spheres of a slab are binned by horizontal distance ρ from the axis
//!    (bin width [`ReposeParams::bin_width_d`], default 1 d̄, the finest bin that still holds a
//!    whole surface sphere). The surface of a bin is the top (z + r) of its k-th highest sphere,
//!    k = [`ReposeParams::surface_rank`] (default 2), at that sphere's own ρ. A plain quantile of
//!    the bin would sink into the pile, whose interior fills most of each bin; the k-th highest
//!    ignores k − 1 stray spheres sitting on the surface (a bouncing particle, a clump standing on
//!    end) while the surface layer of a bin, about 2 × 5 = 10 spheres wide, still supplies it.
//!    Using the sphere's own ρ instead of the bin centre removes the slope of the surface across
//!    the bin from the scatter.
//! 4. **Band.** The pile height H is the highest surface point above the floor z_floor. Only
//!    surface points between z_floor + 0.2 H and z_floor + 0.8 H are fitted
//!    ([`ReposeParams::band`]): the rounded top, where the flank bends over the apex, and the toe,
//!    where the flank flattens into scattered particles on the plate, are not the repose slope,
//!    and both would bias a straight-line fit low. Of those, only the flank's one descent is
//!    kept: the points outward of the last one above the band and inward of the first one under
//!    it. A flat-topped heap (a column that only partly collapsed) can have dips in its top that
//!    reach into the band, and a clump lying on the plate beyond the toe can rise into it; neither
//!    is on the slope.
//! 5. **Line.** A robust line z = a + b ρ is fitted on each flank ([`super::robust_line`]:
//!    Theil–Sen start, Tukey bisquare IRLS), so a few bins with a stray particle do not tilt it.
//!    The flank angle is atan(−b), in degrees; the pile angle is the mean of the four flanks and
//!    the spread their sample standard deviation.
//! 6. **Base.** The base radius is where the surface meets the floor: the 95th percentile
//!    ([`ReposeParams::base_quantile`]) of ρ over the spheres touching the floor, i.e. with
//!    z − r < z_floor + 0.5 d̄ ([`ReposeParams::floor_contact_d`]). The percentile, not the maximum,
//!    so that the few particles that roll away over the plate do not define the base.
//!
//! The surface points per flank (for a figure of the pile with its fitted flanks) come from
//! [`surface_profiles`]; [`measure_repose`] fits them.

use std::collections::BTreeMap;
use std::fmt;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::error::{MeasureError, Result};
use super::robust_line::fit_line_robust;
use super::stats::{mean_sd, quantile};
use super::{check_finite, check_len, check_points, check_positive};

/// One of the four flanks, named by the horizontal direction from the axis down that flank.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum FlankDirection {
    /// Along +X from the axis.
    #[serde(rename = "+x")]
    PlusX,
    /// Along −X from the axis.
    #[serde(rename = "-x")]
    MinusX,
    /// Along +Y from the axis.
    #[serde(rename = "+y")]
    PlusY,
    /// Along −Y from the axis.
    #[serde(rename = "-y")]
    MinusY,
}

impl FlankDirection {
    /// The four flanks, in the order reported.
    pub const ALL: [FlankDirection; 4] =
        [FlankDirection::PlusX, FlankDirection::MinusX, FlankDirection::PlusY, FlankDirection::MinusY];

    /// The horizontal unit vector (x, y) pointing down this flank.
    pub fn unit(self) -> [f64; 2] {
        match self {
            FlankDirection::PlusX => [1.0, 0.0],
            FlankDirection::MinusX => [-1.0, 0.0],
            FlankDirection::PlusY => [0.0, 1.0],
            FlankDirection::MinusY => [0.0, -1.0],
        }
    }
}

impl fmt::Display for FlankDirection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FlankDirection::PlusX => "+X",
            FlankDirection::MinusX => "-X",
            FlankDirection::PlusY => "+Y",
            FlankDirection::MinusY => "-Y",
        })
    }
}

/// How to measure a pile. Lengths with the suffix `_d` are in mean particle diameters d̄ (twice the
/// mean radius of the spheres given), so the defaults hold for any particle size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ReposeParams {
    /// Height of the floor (the accumulation plate) the pile stands on, in m; z is up.
    /// Default 0, where the trials put the plate.
    pub z_floor: f64,
    /// The pile axis (x₀, y₀), in m. `None` (the default) takes the horizontal centroid of the
    /// spheres; give the cylinder axis when it is known.
    pub axis: Option<[f64; 2]>,
    /// Half-width of each vertical slab, in d̄. Default 5: a slab 10 d̄ wide puts about ten surface
    /// spheres in each bin, so the k-th highest is still on the surface, while staying a thin cut
    /// of one flank (the paper's 700 g pile has a base radius of ~45 d̄). On the synthetic cones of
    /// the tests (20° to 45°, 8 seeds each), half-widths of 2, 3 and 5 d̄ gave rms errors of the
    /// mean angle of 0.34°, 0.29° and 0.18° for piles of base radius 30 d̄, and 0.20°, 0.13° and
    /// 0.10° for 40 d̄.
    pub slab_half_width_d: f64,
    /// Width of the radial bins, in d̄. Default 1: one surface point per particle width, the
    /// finest sampling that still gives every bin a whole sphere.
    pub bin_width_d: f64,
    /// The surface of a bin is the top of its k-th highest sphere; k ≥ 1. Default 2: robust to one
    /// stray sphere per bin at the cost of a uniform downward offset that does not change slopes.
    /// Bins with fewer than k spheres give no surface point.
    pub surface_rank: usize,
    /// Heights fitted, as fractions of the pile height above the floor, `[low, high]` with
    /// 0 ≤ low < high ≤ 1. Default [0.2, 0.8]: excludes the rounded top and the spread toe.
    pub band: [f64; 2],
    /// A sphere touches the floor when z − r < z_floor + this, in d̄. Default 0.5: takes the first
    /// layer (resting at z − r ≈ z_floor, less its overlap) and not the second (z − r ≈ z_floor +
    /// 0.8 d̄ or more in a dense packing).
    pub floor_contact_d: f64,
    /// Quantile of the floor spheres' horizontal distance taken as the base radius, in (0, 1].
    /// Default 0.95: the edge of the base without the few particles that rolled away.
    pub base_quantile: f64,
    /// Smallest pile height above the floor, in d̄, for a measurement. Default 5: the 20–80% band
    /// then spans 3 particle layers; a lower heap is a layer, not a pile with a slope.
    pub min_height_d: f64,
    /// Fewest spheres accepted. Default 50: fewer cannot make four flanks of five points each.
    pub min_particles: usize,
    /// Fewest surface points in the band on each flank. Default 5: a line through fewer has no
    /// meaningful robust fit (Theil–Sen's breakdown needs a handful of points to reject any).
    pub min_flank_points: usize,
}

impl Default for ReposeParams {
    fn default() -> Self {
        Self {
            z_floor: 0.0,
            axis: None,
            slab_half_width_d: 5.0,
            bin_width_d: 1.0,
            surface_rank: 2,
            band: [0.2, 0.8],
            floor_contact_d: 0.5,
            base_quantile: 0.95,
            min_height_d: 5.0,
            min_particles: 50,
            min_flank_points: 5,
        }
    }
}

impl ReposeParams {
    /// The defaults, on a floor at height `z_floor` (m).
    pub fn on_floor(z_floor: f64) -> Self {
        Self { z_floor, ..Self::default() }
    }

    /// The same parameters with the pile axis at (x₀, y₀), in m.
    pub fn with_axis(mut self, x0: f64, y0: f64) -> Self {
        self.axis = Some([x0, y0]);
        self
    }

    /// Checks every parameter, naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        check_finite("params.z_floor", self.z_floor)?;
        if let Some([x0, y0]) = self.axis {
            check_finite("params.axis[0]", x0)?;
            check_finite("params.axis[1]", y0)?;
        }
        check_positive("params.slab_half_width_d", self.slab_half_width_d)?;
        check_positive("params.bin_width_d", self.bin_width_d)?;
        if self.surface_rank == 0 {
            return Err(MeasureError::invalid("params.surface_rank", "must be at least 1 (1 = the highest sphere)"));
        }
        let [lo, hi] = self.band;
        if !(lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo < hi && hi <= 1.0) {
            return Err(MeasureError::invalid("params.band", format!("need 0 <= low < high <= 1, got [{lo}, {hi}]")));
        }
        check_positive("params.floor_contact_d", self.floor_contact_d)?;
        if !(self.base_quantile > 0.0 && self.base_quantile <= 1.0) {
            return Err(MeasureError::invalid(
                "params.base_quantile",
                format!("must be in (0, 1], got {}", self.base_quantile),
            ));
        }
        check_positive("params.min_height_d", self.min_height_d)?;
        if self.min_flank_points < 2 {
            return Err(MeasureError::invalid("params.min_flank_points", "must be at least 2 to fit a line"));
        }
        Ok(())
    }
}

/// One point of a flank's free surface.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SurfacePoint {
    /// Horizontal distance from the pile axis, in m.
    pub radius_m: f64,
    /// Height of the surface (top of the bin's k-th highest sphere), in m, absolute like z.
    pub z_m: f64,
    /// Whether the point lies in the fitted height band.
    pub in_band: bool,
}

/// The free-surface points of one flank, ordered by increasing distance from the axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlankProfile {
    /// Which flank.
    pub direction: FlankDirection,
    /// One point per populated radial bin.
    pub points: Vec<SurfacePoint>,
}

/// The surface profiles of a pile, for plotting and for the fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReposeProfiles {
    /// The pile axis (x₀, y₀) used, in m.
    pub axis: [f64; 2],
    /// Floor height, in m.
    pub z_floor: f64,
    /// Mean particle diameter d̄ (twice the mean radius), in m.
    pub mean_diameter_m: f64,
    /// Pile height: the highest surface point above the floor, in m.
    pub height_m: f64,
    /// The fitted height band `[low, high]`, in m, absolute like z.
    pub band_z_m: [f64; 2],
    /// The four flanks, in the order of [`FlankDirection::ALL`].
    pub flanks: [FlankProfile; 4],
}

/// The line fitted to one flank.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlankFit {
    /// Which flank.
    pub direction: FlankDirection,
    /// Angle of the flank above the horizontal, atan(−slope), in degrees.
    pub angle_deg: f64,
    /// Fitted dz/dρ, dimensionless (negative on a pile).
    pub slope: f64,
    /// Fitted surface height at the axis (ρ = 0), in m: with `slope`, the line to draw.
    pub intercept_m: f64,
    /// R² of the fit over its inliers, dimensionless.
    pub r_squared: f64,
    /// Root-mean-square height residual over the inliers, in m.
    pub rmse_m: f64,
    /// Surface points in the band, given to the fit.
    pub points: usize,
    /// Points the robust fit kept (non-zero bisquare weight).
    pub inliers: usize,
    /// Horizontal distances spanned by the fitted points, `[min, max]`, in m.
    pub radius_range_m: [f64; 2],
}

/// The measured angle of repose of a pile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReposeMeasurement {
    /// Mean of the four flank angles, in degrees: the angle of repose.
    pub mean_deg: f64,
    /// The four flank fits, in the order of [`FlankDirection::ALL`].
    pub flanks: [FlankFit; 4],
    /// Sample standard deviation (n − 1) of the four flank angles, in degrees.
    pub spread_deg: f64,
    /// Pile height above the floor, in m.
    pub height_m: f64,
    /// Radius of the base, where the surface meets the floor, in m: the `params.base_quantile`
    /// quantile of the horizontal distance of the spheres touching the floor.
    pub base_radius_m: f64,
    /// Where the fitted flank lines meet the floor, mean over the four flanks, in m. Larger than
    /// `base_radius_m` by about d̄ / tan(angle), since the last sphere on the floor sits one
    /// diameter under the flank; a much larger gap means a long toe of scattered particles.
    pub toe_radius_m: f64,
    /// The pile axis (x₀, y₀) used, in m.
    pub axis: [f64; 2],
    /// Mean particle diameter d̄, in m.
    pub mean_diameter_m: f64,
    /// Spheres given.
    pub particle_count: usize,
}

/// The k highest sphere tops of a bin, each with its horizontal distance, highest first.
#[derive(Debug, Default)]
struct TopK(Vec<(f64, f64)>);

impl TopK {
    fn offer(&mut self, k: usize, top: f64, rho: f64) {
        if self.0.len() == k && self.0[k - 1].0 >= top {
            return;
        }
        let at = self.0.partition_point(|&(t, _)| t >= top);
        self.0.insert(at, (top, rho));
        self.0.truncate(k);
    }
}

/// Checks the spheres, returning the mean diameter.
fn validate_spheres(positions: &[Vector3<f64>], radii: &[f64], params: &ReposeParams) -> Result<f64> {
    params.validate()?;
    check_len("radii", radii.len(), "positions", positions.len())?;
    check_points("positions", positions)?;
    if let Some(i) = radii.iter().position(|r| !(r.is_finite() && *r > 0.0)) {
        return Err(MeasureError::invalid(
            format!("radii[{i}]"),
            format!("must be a positive number, got {}", radii[i]),
        ));
    }
    let needed = params.min_particles.max(1);
    if positions.len() < needed {
        return Err(MeasureError::TooFewParticles { got: positions.len(), needed });
    }
    Ok(2.0 * radii.iter().sum::<f64>() / radii.len() as f64)
}

/// The free-surface points of the four flanks of a pile, with the pile height and the fitting
/// band; see the [module documentation](self) for the method.
///
/// `positions` are sphere centres and `radii` their radii, in m, z up. Fails on mismatched or
/// non-finite input, too few particles, or a pile lower than `params.min_height_d`.
pub fn surface_profiles(positions: &[Vector3<f64>], radii: &[f64], params: &ReposeParams) -> Result<ReposeProfiles> {
    let d = validate_spheres(positions, radii, params)?;
    let axis = params.axis.unwrap_or_else(|| {
        let n = positions.len() as f64;
        let s = positions.iter().fold([0.0, 0.0], |a, p| [a[0] + p.x, a[1] + p.y]);
        [s[0] / n, s[1] / n]
    });
    let half_width = params.slab_half_width_d * d;
    let bin_width = params.bin_width_d * d;
    let k = params.surface_rank;

    let mut raw: Vec<Vec<(f64, f64)>> = Vec::with_capacity(4);
    for dir in FlankDirection::ALL {
        let [ux, uy] = dir.unit();
        // Bins keyed by index: a sparse map, so a particle far away costs one entry, not a vector
        // reaching out to it.
        let mut bins: BTreeMap<u64, TopK> = BTreeMap::new();
        for (p, &r) in positions.iter().zip(radii) {
            let (dx, dy) = (p.x - axis[0], p.y - axis[1]);
            let along = dx * ux + dy * uy;
            let across = -dx * uy + dy * ux;
            if along <= 0.0 || across.abs() > half_width {
                continue;
            }
            let rho = dx.hypot(dy);
            // `as` saturates, so even an absurd distance gives a valid key.
            bins.entry((rho / bin_width) as u64).or_default().offer(k, p.z + r, rho);
        }
        let points: Vec<(f64, f64)> =
            bins.values().filter(|b| b.0.len() == k).map(|b| (b.0[k - 1].1, b.0[k - 1].0)).collect();
        raw.push(points);
    }

    let top = raw.iter().flatten().map(|&(_, z)| z).fold(f64::NEG_INFINITY, f64::max);
    let height = if top.is_finite() { top - params.z_floor } else { 0.0 };
    let min_height = params.min_height_d * d;
    if height < min_height {
        return Err(MeasureError::NoPile { height_m: height.max(0.0), min_height_m: min_height });
    }
    let band_z_m = [params.z_floor + params.band[0] * height, params.z_floor + params.band[1] * height];
    let mut raw = raw.into_iter();
    let flanks = FlankDirection::ALL.map(|direction| {
        let mut points: Vec<SurfacePoint> = raw
            .next()
            .unwrap_or_default()
            .into_iter()
            .map(|(radius_m, z_m)| SurfacePoint { radius_m, z_m, in_band: band_z_m[0] <= z_m && z_m <= band_z_m[1] })
            .collect();
        points.sort_by(|a, b| a.radius_m.total_cmp(&b.radius_m));
        keep_one_flank(&mut points, band_z_m);
        FlankProfile { direction, points }
    });
    Ok(ReposeProfiles { axis, z_floor: params.z_floor, mean_diameter_m: d, height_m: height, band_z_m, flanks })
}

/// Keeps in the band only the one descent of a flank, from where the surface last leaves the top
/// of the band to where it first falls under its bottom (`points` sorted outward): a dip in the
/// pile's top (a plateau left by a column that did not wholly collapse, a hole between clumps at
/// the axis) and a clump lying on the plate beyond the toe fall inside the band's heights without
/// being on the flank.
fn keep_one_flank(points: &mut [SurfacePoint], band_z_m: [f64; 2]) {
    let start = points.iter().rposition(|p| p.z_m > band_z_m[1]).map_or(0, |i| i + 1);
    let end = points[start..].iter().position(|p| p.z_m < band_z_m[0]).map_or(points.len(), |i| start + i);
    for (i, p) in points.iter_mut().enumerate() {
        p.in_band &= (start..end).contains(&i);
    }
}

/// Measures the angle of repose of a pile of spheres; see the [module documentation](self).
///
/// `positions` are sphere centres and `radii` their radii, in m, z up. Fails on mismatched or
/// non-finite input, too few particles, no pile, a flank with fewer than
/// `params.min_flank_points` surface points in the band, or no sphere touching the floor.
pub fn measure_repose(positions: &[Vector3<f64>], radii: &[f64], params: &ReposeParams) -> Result<ReposeMeasurement> {
    let profiles = surface_profiles(positions, radii, params)?;
    let mut fits = Vec::with_capacity(4);
    for flank in &profiles.flanks {
        let (rho, z): (Vec<f64>, Vec<f64>) =
            flank.points.iter().filter(|p| p.in_band).map(|p| (p.radius_m, p.z_m)).unzip();
        let too_few =
            MeasureError::FlankTooFewPoints { flank: flank.direction, got: rho.len(), needed: params.min_flank_points };
        if rho.len() < params.min_flank_points {
            return Err(too_few);
        }
        let fit = fit_line_robust(&rho, &z).ok_or(too_few)?;
        fits.push(FlankFit {
            direction: flank.direction,
            angle_deg: (-fit.slope).atan().to_degrees(),
            slope: fit.slope,
            intercept_m: fit.intercept,
            r_squared: fit.r_squared,
            rmse_m: fit.rmse,
            points: fit.points,
            inliers: fit.inliers,
            radius_range_m: [rho[0], rho[rho.len() - 1]],
        });
    }
    let flanks: [FlankFit; 4] = [fits[0], fits[1], fits[2], fits[3]];
    let (mean_deg, spread_deg) = mean_sd(flanks.iter().map(|f| f.angle_deg)).unwrap_or((f64::NAN, f64::NAN));
    let toe_radius_m = flanks.iter().map(|f| (params.z_floor - f.intercept_m) / f.slope).sum::<f64>() / 4.0;

    let d = profiles.mean_diameter_m;
    let contact = params.z_floor + params.floor_contact_d * d;
    let [x0, y0] = profiles.axis;
    let mut floor_rho: Vec<f64> = positions
        .iter()
        .zip(radii)
        .filter(|(p, r)| p.z - **r < contact && p.z + **r > params.z_floor)
        .map(|(p, _)| (p.x - x0).hypot(p.y - y0))
        .collect();
    let base_radius_m = quantile(&mut floor_rho, params.base_quantile).ok_or_else(|| {
        MeasureError::invalid(
            "params.z_floor",
            format!("no sphere touches the floor at z = {} m (none has its bottom below {contact} m)", params.z_floor),
        )
    })?;

    Ok(ReposeMeasurement {
        mean_deg,
        flanks,
        spread_deg,
        height_m: profiles.height_m,
        base_radius_m,
        toe_radius_m,
        axis: profiles.axis,
        mean_diameter_m: d,
        particle_count: positions.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::testutil::{Spheres, cone, fill_under};
    use approx::assert_relative_eq;
    use dem_core::factory::SplitMix64;

    /// The paper's particles: radius 1 mm.
    const D: f64 = 0.002;
    /// Base radius of the test cones, 40 d: the paper's 700 g pile at 35.5° has ~45 d.
    const BASE: f64 = 40.0 * D;

    fn measure(s: &Spheres, params: &ReposeParams) -> ReposeMeasurement {
        measure_repose(&s.positions, &s.radii, params).unwrap()
    }

    #[test]
    fn cones_of_known_angle_are_measured_within_0_3_degrees() {
        for (seed, angle) in [(1, 20.0), (2, 30.0), (3, 35.5), (4, 45.0)] {
            let s = cone(seed, D, BASE, angle, [0.0, 0.0], 0.0);
            let m = measure(&s, &ReposeParams::default());
            // The surface of a random packing is rough on the scale of a diameter; over a 40 d
            // pile the four-flank mean scatters by ~0.1° rms (the slab-width sweep above), 0.3° is
            // three of those.
            assert!((m.mean_deg - angle).abs() < 0.3, "{angle}°: {m:#?}");
            for f in &m.flanks {
                // One flank alone scatters ~0.2° rms.
                assert!((f.angle_deg - angle).abs() < 0.8, "{angle}° flank {}: {f:?}", f.direction);
                assert!(f.r_squared > 0.98, "{f:?}");
                assert!(f.rmse_m < 0.5 * D, "{f:?}");
                assert!(f.points >= 20 && f.inliers + 3 >= f.points, "{f:?}");
            }
            assert!(m.spread_deg < 0.8, "{m:?}");
            let t = angle.to_radians().tan();
            // The apex sphere's top is under the cone's tip by up to ~1.5 d (spheres are kept
            // when their top is under the surface).
            assert!(m.height_m < t * BASE && m.height_m > t * BASE - 2.0 * D, "{m:?}");
            // The last floor sphere is where the surface is one diameter high, and the 95th
            // percentile of a uniform disc of radius R is √0.95 R.
            let base = 0.95f64.sqrt() * (BASE - D / t);
            assert!((m.base_radius_m - base).abs() < D, "{} vs {base}", m.base_radius_m);
            // The fitted line runs ~0.35 d under the true surface, reaching the floor early by
            // 0.35 d / tan(angle).
            assert!((m.toe_radius_m - BASE).abs() < 0.35 * D / t + 0.5 * D, "{} vs {BASE}", m.toe_radius_m);
            assert_eq!(m.particle_count, s.radii.len());
            assert_relative_eq!(m.mean_diameter_m, D, max_relative = 0.01); // radii ±10% uniform
        }
    }

    #[test]
    fn small_cones_are_measured_within_a_degree_with_half_diameter_bins() {
        // The quick preset's piles: 2 mm spheres, a base of ~13 d. At the default 1 d bins a
        // flank holds 5-7 points in the band; half-diameter bins give twice as many.
        let d = 0.004;
        let params = ReposeParams { bin_width_d: 0.5, ..ReposeParams::default() };
        let mut errors = Vec::new();
        for (seed, angle) in [(11, 30.0), (12, 35.5), (13, 40.0), (14, 45.0), (15, 50.0), (16, 55.0)] {
            let s = cone(seed, d, 13.0 * d, angle, [0.0, 0.0], 0.0);
            let m = measure(&s, &params);
            for f in &m.flanks {
                assert!(f.points >= 8, "{angle}° flank {}: {f:?}", f.direction);
            }
            errors.push(m.mean_deg - angle);
        }
        let worst = errors.iter().fold(0.0f64, |a, e| a.max(e.abs()));
        assert!(worst < 1.0, "{errors:?}");
    }

    #[test]
    fn a_dip_in_a_flat_top_is_not_taken_for_the_flank() {
        // A heap that only partly collapsed: a flat top 12 d wide on a 40° skirt, with a pit at
        // the axis that reaches down into the fitting band.
        let mut rng = SplitMix64::new(21);
        let t = 40f64.to_radians().tan();
        let (top, skirt) = (12.0 * D, 14.0 * D);
        let s = fill_under(&mut rng, D, top + skirt + D, [0.0, 0.0], 0.0, |x, y| {
            let rho = x.hypot(y);
            let h = t * skirt;
            if rho < 2.0 * D {
                0.5 * h
            } else if rho < top {
                h
            } else {
                t * (top + skirt - rho)
            }
        });
        let params = ReposeParams::default();
        let profiles = surface_profiles(&s.positions, &s.radii, &params).unwrap();
        for f in &profiles.flanks {
            // The pit's points lie inside the band's heights but are left out of it.
            assert!(
                f.points.iter().filter(|p| p.radius_m < 3.0 * D).all(|p| !p.in_band),
                "{}: {:?}",
                f.direction,
                f.points
            );
        }
        let m = measure(&s, &params);
        assert!((m.mean_deg - 40.0).abs() < 1.5, "{m:#?}");
    }

    #[test]
    fn noisy_surface_of_one_diameter_is_measured_within_one_degree() {
        for (seed, angle) in [(11, 20.0), (12, 30.0), (13, 35.5), (14, 45.0)] {
            let mut rng = SplitMix64::new(seed);
            let mut noise = SplitMix64::new(seed + 100);
            let t = f64::to_radians(angle).tan();
            // Every column of the packing is raised or lowered by up to one diameter.
            let s = fill_under(&mut rng, D, BASE + 2.0 * D, [0.0, 0.0], 0.0, |x, y| {
                t * (BASE - x.hypot(y)) + D * noise.uniform(-1.0, 1.0)
            });
            let m = measure(&s, &ReposeParams::default());
            // Over 40 seeds the worst error was 0.7° (at 20° and 30°, where a flank is longest
            // and flattest, so height noise tilts it most).
            assert!((m.mean_deg - angle).abs() < 1.0, "{angle}°: {m:#?}");
        }
    }

    #[test]
    fn stray_particles_on_the_surface_and_floor_do_not_move_the_angle() {
        let angle = 35.5;
        let t = f64::to_radians(angle).tan();
        let mut s = cone(21, D, BASE, angle, [0.0, 0.0], 0.0);
        let clean = measure(&s, &ReposeParams::default());
        let mut rng = SplitMix64::new(22);
        // 24 particles resting or bouncing 1 to 4 diameters above the flanks, within the slabs
        // (six per flank over its ~22 bins in the band).
        for i in 0..24 {
            let rho = rng.uniform(0.25, 0.8) * BASE;
            let (ux, uy) = FlankDirection::ALL[i % 4].unit().into();
            let lateral = rng.uniform(-4.0, 4.0) * D;
            let (x, y) = (rho * ux - lateral * uy, rho * uy + lateral * ux);
            let z = t * (BASE - x.hypot(y)) + rng.uniform(1.0, 4.0) * D;
            s.positions.push(Vector3::new(x, y, z));
            s.radii.push(0.5 * D);
        }
        // 200 particles that rolled away over the plate, out to twice the base radius.
        for _ in 0..200 {
            let (rho, phi) = (rng.uniform(1.0, 2.0) * BASE, rng.uniform(0.0, std::f64::consts::TAU));
            s.positions.push(Vector3::new(rho * phi.cos(), rho * phi.sin(), 0.5 * D));
            s.radii.push(0.5 * D);
        }
        let m = measure(&s, &ReposeParams::default());
        assert!((m.mean_deg - angle).abs() < 0.3, "{m:#?}");
        // A bin rarely holds two strays, so its second highest sphere (the default surface) is
        // still on the pile, and the robust fit drops the few bins that do.
        assert!((m.mean_deg - clean.mean_deg).abs() < 0.15, "{} vs clean {}", m.mean_deg, clean.mean_deg);
        // 200 strays among ~3,900 floor particles is 5%: the 95th percentile moves by little.
        assert!(
            (m.base_radius_m - clean.base_radius_m).abs() < 2.0 * D,
            "{} vs {}",
            m.base_radius_m,
            clean.base_radius_m
        );
        // With the plain highest sphere as the surface (rank 1) the strays become surface points
        // and only the robust fit keeps them out: it has to reject many more bins.
        let top = measure(&s, &ReposeParams { surface_rank: 1, ..Default::default() });
        let kept = |m: &ReposeMeasurement| m.flanks.iter().map(|f| f.inliers).sum::<usize>();
        assert!(kept(&top) + 8 < kept(&m), "rank 1 keeps {} bins, rank 2 {}", kept(&top), kept(&m));
        assert!((top.mean_deg - angle).abs() < 0.3, "{}", top.mean_deg);
    }

    /// A pile steeper on −X than on +X: an elliptic cone z = H − √((x·tₓ)² + (y·t_y)²) with tₓ
    /// taken from the side of x, so the surface is continuous through x = 0.
    fn lopsided(seed: u64, plus_x: f64, minus_x: f64, y_angle: f64) -> Spheres {
        let mut rng = SplitMix64::new(seed);
        let (tp, tm, ty) = (plus_x, minus_x, y_angle).map_tan();
        // The steep side reaches out BASE, the others further.
        let h = tm * BASE;
        fill_under(&mut rng, D, h / tp.min(ty) + D, [0.0, 0.0], 0.0, |x, y| {
            let tx = if x >= 0.0 { tp } else { tm };
            h - (x * tx).hypot(y * ty)
        })
    }

    trait MapTan {
        fn map_tan(self) -> (f64, f64, f64);
    }
    impl MapTan for (f64, f64, f64) {
        fn map_tan(self) -> (f64, f64, f64) {
            (self.0.to_radians().tan(), self.1.to_radians().tan(), self.2.to_radians().tan())
        }
    }

    #[test]
    fn asymmetric_pile_reports_each_flank_angle() {
        let s = lopsided(31, 30.0, 40.0, 35.0);
        // The default axis is the centroid, which the gentle +X side pulls off the apex; the
        // flank slopes do not depend on it.
        let m = measure(&s, &ReposeParams::default());
        assert!(m.axis[0] > 1.0 * D, "centroid should lie towards +X: {:?}", m.axis);
        let [px, mx, py, my] = m.flanks.map(|f| f.angle_deg);
        // Single flanks scatter ~0.2° rms on a cone; this pile is not a cone within a slab (its
        // height varies across the slab unlike a cone's), and the ±Y slabs straddle the kink at
        // x = 0. Over 40 seeds the worst errors were 0.75° on ±X and 0.9° on ±Y.
        assert!((px - 30.0).abs() < 1.0, "+X {px}");
        assert!((mx - 40.0).abs() < 1.0, "-X {mx}");
        assert!((py - 35.0).abs() < 1.2 && (my - 35.0).abs() < 1.2, "±Y {py} {my}");
        // The spread of the four flank angles 30, 40, 35, 35 is √(50/3) = 4.08°.
        assert!((m.spread_deg - (50.0f64 / 3.0).sqrt()).abs() < 0.5, "{}", m.spread_deg);
        // With the axis on the apex, the same.
        let at_apex = measure(&s, &ReposeParams::default().with_axis(0.0, 0.0));
        assert!((at_apex.flanks[0].angle_deg - 30.0).abs() < 1.0, "{:?}", at_apex.flanks[0]);
        assert!((at_apex.flanks[1].angle_deg - 40.0).abs() < 1.0, "{:?}", at_apex.flanks[1]);
    }

    #[test]
    fn off_centre_pile_is_measured_about_the_axis_given() {
        let (centre, floor) = ([0.31, -0.12], 0.05);
        let s = cone(41, D, BASE, 35.5, centre, floor);
        let params = ReposeParams::on_floor(floor).with_axis(centre[0], centre[1]);
        let m = measure(&s, &params);
        assert!((m.mean_deg - 35.5).abs() < 0.3, "{m:#?}");
        assert_eq!(m.axis, centre);
        let t = 35.5f64.to_radians().tan();
        assert!(m.height_m < t * BASE && m.height_m > t * BASE - 2.0 * D, "{m:?}");
        // The centroid of a cone is on its axis, to within the jitter of the packing.
        let found = measure(&s, &ReposeParams::on_floor(floor));
        assert!((found.axis[0] - centre[0]).abs() < 0.2 * D && (found.axis[1] - centre[1]).abs() < 0.2 * D);
        assert!((found.mean_deg - 35.5).abs() < 0.3, "{found:#?}");
        // About the world origin instead, none of the four slabs crosses the pile (it lies 0.12 m
        // off the X axis and 0.31 m off the Y axis, with a base radius of 0.08 m): no surface.
        let wrong = measure_repose(&s.positions, &s.radii, &ReposeParams::on_floor(floor).with_axis(0.0, 0.0));
        assert!(matches!(wrong, Err(MeasureError::NoPile { height_m: 0.0, .. })), "{wrong:?}");
    }

    #[test]
    fn profiles_are_sorted_and_flag_the_band_the_fit_uses() {
        let s = cone(51, D, BASE, 30.0, [0.0, 0.0], 0.0);
        let params = ReposeParams::default();
        let p = surface_profiles(&s.positions, &s.radii, &params).unwrap();
        let m = measure(&s, &params);
        assert_eq!(p.height_m, m.height_m);
        assert_relative_eq!(p.band_z_m[0], 0.2 * p.height_m, epsilon = 1e-15);
        assert_relative_eq!(p.band_z_m[1], 0.8 * p.height_m, epsilon = 1e-15);
        for (profile, fit) in p.flanks.iter().zip(&m.flanks) {
            assert_eq!(profile.direction, fit.direction);
            assert!(profile.points.windows(2).all(|w| w[0].radius_m <= w[1].radius_m));
            let band: Vec<_> = profile.points.iter().filter(|q| q.in_band).collect();
            assert!(band.iter().all(|q| p.band_z_m[0] <= q.z_m && q.z_m <= p.band_z_m[1]));
            assert_eq!(band.len(), fit.points);
            assert_eq!(fit.radius_range_m, [band[0].radius_m, band[band.len() - 1].radius_m]);
            // The profile reaches out to the base and in to the apex beyond the band.
            assert!(profile.points.len() > band.len() + 10);
        }
    }

    #[test]
    fn empty_input_is_too_few_particles() {
        let e = measure_repose(&[], &[], &ReposeParams::default()).unwrap_err();
        assert_eq!(e, MeasureError::TooFewParticles { got: 0, needed: 50 });
        assert_eq!(e.to_string(), "too few particles: 0, the measurement needs at least 50");
    }

    #[test]
    fn flat_layer_is_no_pile() {
        let mut rng = SplitMix64::new(61);
        let s = fill_under(&mut rng, D, BASE, [0.0, 0.0], 0.0, |_, _| 3.0 * D);
        let e = measure_repose(&s.positions, &s.radii, &ReposeParams::default()).unwrap_err();
        let MeasureError::NoPile { height_m, min_height_m } = e else { panic!("{e:?}") };
        assert!(height_m <= 3.0 * D && height_m > 2.0 * D, "{height_m}");
        assert_relative_eq!(min_height_m, 5.0 * D, max_relative = 0.01);
        assert!(e.to_string().starts_with("no pile: the surface rises 0.00"), "{e}");
    }

    #[test]
    fn mismatched_and_bad_inputs_are_named() {
        let p = vec![Vector3::zeros(); 4];
        let e = measure_repose(&p, &[0.001; 3], &ReposeParams::default()).unwrap_err();
        assert_eq!(e.to_string(), "radii: length 3 differs from positions length 4");

        let s = cone(71, D, 10.0 * D, 35.5, [0.0, 0.0], 0.0);
        let mut bad = s.positions.clone();
        bad[2].y = f64::NAN;
        let e = measure_repose(&bad, &s.radii, &ReposeParams::default()).unwrap_err();
        assert!(e.to_string().starts_with("positions[2]: not finite"), "{e}");
        let mut radii = s.radii.clone();
        radii[5] = -0.001;
        let e = measure_repose(&s.positions, &radii, &ReposeParams::default()).unwrap_err();
        assert_eq!(e.to_string(), "radii[5]: must be a positive number, got -0.001");

        let params = ReposeParams { band: [0.8, 0.2], ..Default::default() };
        let e = measure_repose(&s.positions, &s.radii, &params).unwrap_err();
        assert_eq!(e.to_string(), "params.band: need 0 <= low < high <= 1, got [0.8, 0.2]");
        let params = ReposeParams { surface_rank: 0, ..Default::default() };
        assert!(
            measure_repose(&s.positions, &s.radii, &params).unwrap_err().to_string().starts_with("params.surface_rank")
        );
        let params = ReposeParams { slab_half_width_d: f64::NAN, ..Default::default() };
        let e = measure_repose(&s.positions, &s.radii, &params).unwrap_err();
        assert_eq!(e.to_string(), "params.slab_half_width_d: must be a positive number, got NaN");
    }

    #[test]
    fn half_pile_reports_the_missing_flank() {
        let mut s = cone(81, D, BASE, 35.5, [0.0, 0.0], 0.0);
        let keep: Vec<bool> = s.positions.iter().map(|p| p.x > -2.0 * D).collect();
        let mut k = keep.iter();
        s.positions.retain(|_| *k.next().unwrap());
        let mut k = keep.iter();
        s.radii.retain(|_| *k.next().unwrap());
        let e = measure_repose(&s.positions, &s.radii, &ReposeParams::default().with_axis(0.0, 0.0)).unwrap_err();
        let MeasureError::FlankTooFewPoints { flank, got, needed } = e else { panic!("{e:?}") };
        assert_eq!((flank, needed), (FlankDirection::MinusX, 5));
        assert!(got < 5);
        assert!(e.to_string().starts_with("flank -X: "), "{e}");
    }

    #[test]
    fn floor_far_below_the_pile_is_reported() {
        let s = cone(91, D, 20.0 * D, 35.5, [0.0, 0.0], 0.0);
        // With the floor 5 cm too low the "pile" is tall, but nothing touches the floor.
        let e = measure_repose(&s.positions, &s.radii, &ReposeParams::on_floor(-0.05)).unwrap_err();
        assert!(e.to_string().starts_with("params.z_floor: no sphere touches the floor"), "{e}");
    }

    #[test]
    fn measurement_round_trips_through_json() {
        let s = cone(101, D, 20.0 * D, 35.5, [0.0, 0.0], 0.0);
        let m = measure(&s, &ReposeParams::default());
        let json = serde_json::to_string(&m).unwrap();
        assert!(json.contains("\"direction\":\"+x\""), "{json}");
        let back: ReposeMeasurement = serde_json::from_str(&json).unwrap();
        // serde_json's default float parser may differ from the written value in the last bit.
        assert_relative_eq!(back.mean_deg, m.mean_deg, max_relative = 1e-15);
        assert_relative_eq!(back.flanks[3].intercept_m, m.flanks[3].intercept_m, max_relative = 1e-15);
        assert_eq!(back.flanks.map(|f| (f.direction, f.points)), m.flanks.map(|f| (f.direction, f.points)));
        assert_eq!(back.particle_count, m.particle_count);
        // Parameters read from a partial document take the defaults for the rest.
        let p: ReposeParams = serde_json::from_str(r#"{"z_floor": 0.01, "axis": [0.1, 0.2]}"#).unwrap();
        assert_eq!(p, ReposeParams::on_floor(0.01).with_axis(0.1, 0.2));
    }
}
