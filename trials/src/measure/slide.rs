//! The sliding friction angle: the plate angle at which a soil sample starts to slide down a
//! tilting Q235 steel plate.
//!
//! The paper tilts the plate at 2°/s and stops the simulation "when the soil particles just
//! started to slide down the inclined plane", then reads the plate angle off a screenshot with a
//! screen protractor (§2.3 (2)); the physical test reads an inclinometer (resolution 0.1°,
//! accuracy ±0.2°; §4.1 (2)). Here the onset is found from the motion of the sample relative to
//! the plate:
//!
//! 1. **Plate frame.** Positions are taken in the plate's own frame ([`TiltingPlate`]): the world
//!    rotated back about the plate's axis through its pivot by the plate angle, so a particle at
//!    rest on the plate keeps its coordinates however far the plate has turned. The frame
//!    coincides with the world at zero tilt. The down-slope direction in that frame is fixed,
//!    axis × normal, the in-plane direction a positive tilt lowers.
//! 2. **Displacement.** The down-slope displacement of the sample is tracked against the first
//!    sample given (the sample at rest, before it could slide). By default it is the **median of
//!    the particles' own displacements** ([`SlideCriterion::MedianParticle`]): it moves only when
//!    more than half the sample moves, so a few particles rolling off the heap early do not set
//!    it off, while for a sample sliding as a block it equals the centre-of-mass displacement.
//!    [`SlideCriterion::CentreOfMass`] (the unweighted mean of the positions) is available when
//!    only the centre of mass is recorded (pass it as the one position of each sample).
//! 3. **Trigger.** Sliding is declared when the displacement reaches
//!    [`SlideParams::trigger_m`] (default one particle diameter: a motion an observer of the
//!    paper's screenshots would call sliding, and far above the elastic creep of a sample at rest,
//!    whose contact deformation is a fraction of a percent of the radius).
//! 4. **Onset.** The angle reported is not the trigger angle, which lags the start of the slide by
//!    the time needed to move one diameter (≈ 0.3 s or 0.6° at 2°/s when the sample starts
//!    from rest with zero acceleration, as it does when static and sliding friction are equal, as
//!    in Hertz–Mindlin). By default ([`OnsetRule::Acceleration`]) it is the start of the
//!    accelerating rise that reached the trigger: a block let go where friction stops holding it
//!    moves as (t − t₀)³, and a least-squares fit of that rise from a quarter of the trigger up
//!    gives t₀, and the plate angle then. A heap of cohesive clumps creeps before it slides (its
//!    base layer slips a tenth of a diameter over several degrees), and that creep stays below
//!    the fitted rise instead of dating the onset. [`OnsetRule::Level`] dates it where the
//!    displacement last rose through the much lower [`SlideParams::onset_m`] (default 1% of a
//!    diameter) before the trigger, by linear interpolation in time between the samples around
//!    that crossing and of the plate angle between them: exact for a sample that is still until
//!    it goes, early for one that creeps. Sampling coarser than the lag limits the resolution to
//!    about one sample interval.
//!
//! [`SlideDetector`] does this sample by sample, so a running simulation can stop as soon as the
//! onset is found; [`detect_slide`] runs it over a recorded series.

use nalgebra::{Unit, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use super::error::{MeasureError, Result};
use super::stats::median;
use super::{check_finite, check_len, check_points, check_positive};

/// The geometry of the tilting plate: the axis it turns about, through a pivot, and its normal at
/// zero tilt. Plate-frame coordinates equal world coordinates at zero tilt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TiltingPlate {
    pivot: Vector3<f64>,
    axis: Unit<Vector3<f64>>,
    normal: Unit<Vector3<f64>>,
}

impl TiltingPlate {
    /// A plate turning about `axis` through `pivot` (m), with upward normal `normal` at zero tilt.
    /// The axis must lie in the plate (perpendicular to the normal, within 1e-6 rad) for the tilt
    /// to make a slope; neither needs unit length.
    pub fn new(pivot: Vector3<f64>, axis: Vector3<f64>, normal: Vector3<f64>) -> Result<Self> {
        check_points("plate.pivot", &[pivot])?;
        let unit = |field: &str, v: Vector3<f64>| {
            check_points(field, &[v])?;
            Unit::try_new(v, 1e-300).ok_or_else(|| MeasureError::invalid(field, "must not be the zero vector"))
        };
        let axis = unit("plate.axis", axis)?;
        let normal = unit("plate.normal", normal)?;
        if axis.dot(&normal).abs() > 1e-6 {
            return Err(MeasureError::invalid(
                "plate.axis",
                format!("must lie in the plate, perpendicular to plate.normal (cosine {:.3e})", axis.dot(&normal)),
            ));
        }
        Ok(Self { pivot, axis, normal })
    }

    /// A horizontal plate (normal +Z) turning about `axis` through `pivot`.
    pub fn horizontal(pivot: Vector3<f64>, axis: Vector3<f64>) -> Result<Self> {
        Self::new(pivot, axis, Vector3::z())
    }

    /// The pivot, in m.
    pub fn pivot(&self) -> Vector3<f64> {
        self.pivot
    }

    /// The unit rotation axis; a positive angle turns the plate right-handedly about it.
    pub fn axis(&self) -> Unit<Vector3<f64>> {
        self.axis
    }

    /// The plate's unit normal at zero tilt (in the plate frame, at any tilt).
    pub fn normal(&self) -> Unit<Vector3<f64>> {
        self.normal
    }

    /// The plate's rotation at `angle_rad` (plate frame → world, about the pivot).
    pub fn rotation(&self, angle_rad: f64) -> UnitQuaternion<f64> {
        UnitQuaternion::from_axis_angle(&self.axis, angle_rad)
    }

    /// The down-slope unit vector in the plate frame, axis × normal: the in-plane direction that a
    /// positive tilt lowers (it turns to (axis × normal) cos θ − normal sin θ in the world).
    pub fn downslope(&self) -> Vector3<f64> {
        self.axis.cross(&self.normal)
    }

    /// A world position (m) in the plate frame at plate angle `angle_rad`.
    pub fn to_plate_frame(&self, angle_rad: f64, world: &Vector3<f64>) -> Vector3<f64> {
        self.pivot + self.rotation(angle_rad).inverse_transform_vector(&(world - self.pivot))
    }

    /// A plate-frame position (m) in the world at plate angle `angle_rad`.
    pub fn to_world(&self, angle_rad: f64, plate: &Vector3<f64>) -> Vector3<f64> {
        self.pivot + self.rotation(angle_rad) * (plate - self.pivot)
    }

    /// World positions (m) in the plate frame at plate angle `angle_rad`.
    pub fn positions_to_plate_frame(&self, angle_rad: f64, world: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
        let inv = self.rotation(angle_rad).inverse();
        world.iter().map(|p| self.pivot + inv * (p - self.pivot)).collect()
    }
}

/// Which displacement of the sample is tracked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SlideCriterion {
    /// The median of the particles' own down-slope displacements: insensitive to a minority of
    /// particles rolling away. The default.
    #[default]
    MedianParticle,
    /// The down-slope displacement of the (unweighted) mean position.
    CentreOfMass,
}

/// How to detect the onset of sliding.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlideParams {
    /// The down-slope direction in the plate frame (need not be unit length); usually
    /// [`TiltingPlate::downslope`].
    pub downslope: Vector3<f64>,
    /// Down-slope displacement that declares sliding, in m. [`SlideParams::new`] sets one particle
    /// diameter: an unmistakable motion, far above the creep of a sample at rest.
    pub trigger_m: f64,
    /// Down-slope displacement taken as the start of the slide, in m: the onset is where the
    /// displacement last rose through this level before the trigger. [`SlideParams::new`] sets 1%
    /// of a diameter: above the elastic creep of a resting sample (contact overlaps are ~0.1–1%
    /// of the radius), and low enough that a slide starting from zero acceleration is dated
    /// within ~0.15° at the paper's 2°/s with its 2 mm particles.
    pub onset_m: f64,
    /// Which displacement is tracked. Default: the median particle.
    #[serde(default)]
    pub criterion: SlideCriterion,
    /// How the onset is dated once the trigger is reached. [`SlideParams::new`] sets
    /// [`OnsetRule::Acceleration`]; parameters stored before the rule existed read as
    /// [`OnsetRule::Level`], the rule they were measured with.
    #[serde(default)]
    pub onset_rule: OnsetRule,
}

/// How the onset of a detected slide is dated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OnsetRule {
    /// Where the displacement last rose through [`SlideParams::onset_m`] before the trigger.
    /// Exact for a sample that is still until it slides; a sample that creeps first (the base
    /// layer of a cohesive heap slips a tenth of a diameter over several degrees before the
    /// block goes) is dated into its creep.
    #[default]
    Level,
    /// The start of the accelerating rise that reached the trigger. A block released at the
    /// angle where friction stops holding it accelerates in proportion to the time since
    /// (s'' = g (sin θ − μ cos θ) grows linearly as θ = ω t passes atan μ), so it moves as
    /// k (t − t₀)³; where sliding friction is below static friction it starts with a finite
    /// acceleration, as q (t − t₀)². The rise, the samples from the last one at or below a
    /// quarter of the trigger to the trigger, is fitted by least squares with
    /// c + q u² + k u³, u = max(0, t − t₀), q, k ≥ 0, t₀ searched on a grid of a quarter of the
    /// sampling interval, and the onset is t₀. Creep and early partial slips below the quarter
    /// level do not enter the fit, so they do not date the onset. Falls back to
    /// [`OnsetRule::Level`] with fewer than 5 samples in the rise.
    Acceleration,
}

impl SlideParams {
    /// The defaults for particles of diameter `particle_diameter_m` (m): trigger at one diameter,
    /// onset at 1% of one, median-particle criterion.
    pub fn new(downslope: Vector3<f64>, particle_diameter_m: f64) -> Result<Self> {
        check_positive("particle_diameter_m", particle_diameter_m)?;
        let p = Self {
            downslope,
            trigger_m: particle_diameter_m,
            onset_m: 0.01 * particle_diameter_m,
            criterion: SlideCriterion::MedianParticle,
            onset_rule: OnsetRule::Acceleration,
        };
        p.validate()?;
        Ok(p)
    }

    /// The same parameters dating the onset by `rule`.
    pub fn with_onset_rule(mut self, rule: OnsetRule) -> Self {
        self.onset_rule = rule;
        self
    }

    /// The same parameters tracking `criterion`.
    pub fn with_criterion(mut self, criterion: SlideCriterion) -> Self {
        self.criterion = criterion;
        self
    }

    /// Checks every parameter, naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        check_points("params.downslope", &[self.downslope])?;
        if self.downslope.norm() == 0.0 {
            return Err(MeasureError::invalid("params.downslope", "must not be the zero vector"));
        }
        check_positive("params.trigger_m", self.trigger_m)?;
        check_finite("params.onset_m", self.onset_m)?;
        if !(0.0 <= self.onset_m && self.onset_m < self.trigger_m) {
            return Err(MeasureError::invalid(
                "params.onset_m",
                format!("must be in [0, params.trigger_m = {}), got {}", self.trigger_m, self.onset_m),
            ));
        }
        Ok(())
    }
}

/// One sample of the tilting-plate trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlideSample<'a> {
    /// Simulation time, in s; strictly increasing from sample to sample.
    pub time_s: f64,
    /// Plate angle, in rad.
    pub plate_angle_rad: f64,
    /// The sample's particle positions in the plate frame, in m, in the same order every sample
    /// (or a single position: the sample's centre of mass).
    pub positions: &'a [Vector3<f64>],
}

/// The onset of sliding.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SlideOnset {
    /// Plate angle at the onset, in degrees: the sliding friction angle.
    pub angle_deg: f64,
    /// Time of the onset, in s.
    pub time_s: f64,
    /// Plate angle when the displacement reached the trigger, in degrees.
    pub trigger_angle_deg: f64,
    /// Time the displacement reached the trigger, in s.
    pub trigger_time_s: f64,
    /// Down-slope displacement at the sample that triggered, in m (at least the trigger).
    pub displacement_m: f64,
}

/// A sample reduced to what the detector keeps.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Observation {
    time_s: f64,
    angle_rad: f64,
    displacement_m: f64,
}

/// The time and angle at which the displacement crosses `level` between `a` (below) and `b`.
fn crossing(a: &Observation, b: &Observation, level: f64) -> (f64, f64) {
    let span = b.displacement_m - a.displacement_m;
    let f = if span > 0.0 { ((level - a.displacement_m) / span).clamp(0.0, 1.0) } else { 1.0 };
    (a.time_s + f * (b.time_s - a.time_s), a.angle_rad + f * (b.angle_rad - a.angle_rad))
}

/// Solves the `n`×`n` system whose augmented matrix is `m` (column 4 the right-hand side) by
/// Gaussian elimination with partial pivoting; `None` when it is singular.
fn solve(m: &mut [[f64; 5]; 4], n: usize) -> Option<[f64; 4]> {
    for c in 0..n {
        let p = (c..n).max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs()))?;
        if m[p][c].abs() <= 1e-300 {
            return None;
        }
        m.swap(c, p);
        let pivot = m[c];
        for row in m.iter_mut().take(n).skip(c + 1) {
            let f = row[c] / pivot[c];
            for (v, p) in row.iter_mut().zip(&pivot).skip(c) {
                *v -= f * p;
            }
        }
    }
    let mut x = [0.0; 4];
    for r in (0..n).rev() {
        let tail: f64 = (r + 1..n).map(|k| m[r][k] * x[k]).sum();
        x[r] = (m[r][4] - tail) / m[r][r];
    }
    x[..n].iter().all(|v| v.is_finite()).then_some(x)
}

/// The start t₀ of the accelerating rise that ends at the last observation (the trigger) and the
/// plate angle then, by [`OnsetRule::Acceleration`]; `None` when the rise holds too few samples
/// to fit.
fn accelerating_start(history: &[Observation], trigger_m: f64) -> Option<(f64, f64)> {
    let last = history.last()?;
    // The rise: from the last sample at or below a quarter of the trigger to the trigger.
    let first = history.iter().rposition(|o| o.displacement_m <= 0.25 * trigger_m)?;
    let window = &history[first..];
    if window.len() < 5 {
        return None;
    }
    // Times relative to the trigger keep the normal equations well scaled.
    let t: Vec<f64> = window.iter().map(|o| o.time_s - last.time_s).collect();
    let s: Vec<f64> = window.iter().map(|o| o.displacement_m).collect();
    // Least squares of s ≈ c + q u² + k u³, u = max(0, t − t₀), for one t₀, with q, k ≥ 0: the
    // full model, else the better of its two one-term models. The residual, or `None` when no
    // model fits with a rise.
    let sse = |t0: f64| -> Option<f64> {
        let u = |ti: f64| (ti - t0).max(0.0);
        let models: [&[i32]; 3] = [&[2, 3], &[3], &[2]];
        let mut best: Option<f64> = None;
        for powers in models {
            let n = 1 + powers.len();
            let row = |ti: f64| {
                let mut f = [1.0, 0.0, 0.0, 0.0];
                for (k, &p) in powers.iter().enumerate() {
                    f[1 + k] = u(ti).powi(p);
                }
                f
            };
            let mut m = [[0.0f64; 5]; 4];
            for (&ti, &si) in t.iter().zip(&s) {
                let f = row(ti);
                for a in 0..n {
                    for b in 0..n {
                        m[a][b] += f[a] * f[b];
                    }
                    m[a][4] += f[a] * si;
                }
            }
            let Some(x) = solve(&mut m, n) else { continue };
            // A rise needs non-negative terms (NaN fails too) and one of them above zero.
            if x[1..n].iter().any(|&v| v.is_nan() || v < 0.0) || x[1..n].iter().all(|&v| v == 0.0) {
                continue;
            }
            let e: f64 = t
                .iter()
                .zip(&s)
                .map(|(&ti, &si)| {
                    let f = row(ti);
                    ((0..n).map(|k| f[k] * x[k]).sum::<f64>() - si).powi(2)
                })
                .sum();
            if best.is_none_or(|b| e < b) {
                best = Some(e);
            }
            if powers.len() == 2 {
                // The full model fitted with both rises non-negative: it is the best of the three.
                break;
            }
        }
        best
    };
    // t₀ on a grid of a quarter sample, from three rises' length before the window (a cubic from
    // rest passes the quarter level at 0.63 of its rise to the trigger) to three samples before
    // the trigger (a rise needs some samples to be told from a step).
    let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    let (t_start, t_end) = (4.0 * t[0], t[t.len() - 3]);
    let steps = (((t_end - t_start) / (0.25 * dt)).ceil() as usize).clamp(1, 20_000);
    let mut best: Option<(f64, f64)> = None;
    for i in 0..=steps {
        let t0 = t_start + (t_end - t_start) * i as f64 / steps as f64;
        if let Some(e) = sse(t0)
            && best.is_none_or(|(_, b)| e < b)
        {
            best = Some((t0, e));
        }
    }
    let t0 = best?.0 + last.time_s;
    // The plate angle at t₀, between the samples around it.
    let k = history.partition_point(|o| o.time_s <= t0).clamp(1, history.len() - 1);
    let (a, b) = (&history[k - 1], &history[k]);
    let f = ((t0 - a.time_s) / (b.time_s - a.time_s)).clamp(0.0, 1.0);
    Some((t0, a.angle_rad + f * (b.angle_rad - a.angle_rad)))
}

/// Finds the onset of sliding sample by sample; see the [module documentation](self).
#[derive(Debug, Clone)]
pub struct SlideDetector {
    params: SlideParams,
    downslope: Vector3<f64>,
    /// Down-slope coordinate of each particle in the first sample, in m.
    reference: Vec<f64>,
    reference_mean: f64,
    samples: usize,
    last: Option<Observation>,
    /// The last sample at or below the onset level, and the one after it.
    low: Option<Observation>,
    after_low: Option<Observation>,
    onset: Option<SlideOnset>,
    scratch: Vec<f64>,
    /// Every observation so far (one per sample: a few thousand in a run).
    history: Vec<Observation>,
}

impl SlideDetector {
    /// A detector with `params`; fails if they are invalid.
    pub fn new(params: SlideParams) -> Result<Self> {
        params.validate()?;
        let downslope = params.downslope.normalize();
        Ok(Self {
            params,
            downslope,
            reference: Vec::new(),
            reference_mean: 0.0,
            samples: 0,
            last: None,
            low: None,
            after_low: None,
            onset: None,
            scratch: Vec::new(),
            history: Vec::new(),
        })
    }

    /// Takes the next sample. Returns the onset on the sample at which sliding is detected, and
    /// `None` before; once found, later samples are not examined and return `None`, and the onset
    /// stays available from [`SlideDetector::onset`]. The first sample is the reference at rest.
    /// Fails, without changing the detector, on a sample whose time does not increase, whose
    /// particle count differs from the first sample's, or with a non-finite value.
    pub fn push(&mut self, sample: &SlideSample<'_>) -> Result<Option<SlideOnset>> {
        if self.onset.is_some() {
            return Ok(None);
        }
        let i = self.samples;
        check_finite(&format!("samples[{i}].time_s"), sample.time_s)?;
        check_finite(&format!("samples[{i}].plate_angle_rad"), sample.plate_angle_rad)?;
        if let Some(last) = &self.last
            && sample.time_s <= last.time_s
        {
            return Err(MeasureError::TimeNotIncreasing {
                field: format!("samples[{i}].time_s"),
                time_s: sample.time_s,
                previous_s: last.time_s,
            });
        }
        if sample.positions.is_empty() {
            return Err(MeasureError::invalid(format!("samples[{i}].positions"), "no particles"));
        }
        if i > 0 {
            check_len(
                &format!("samples[{i}].positions"),
                sample.positions.len(),
                "samples[0].positions",
                self.reference.len(),
            )?;
        }
        check_points(&format!("samples[{i}].positions"), sample.positions)?;

        let dir = self.downslope;
        let along = sample.positions.iter().map(move |p| p.dot(&dir));
        if i == 0 {
            self.reference = along.clone().collect();
            self.reference_mean = self.reference.iter().sum::<f64>() / self.reference.len() as f64;
        }
        let displacement_m = match self.params.criterion {
            SlideCriterion::MedianParticle => {
                self.scratch.clear();
                self.scratch.extend(along.zip(&self.reference).map(|(a, r)| a - r));
                median(&mut self.scratch).unwrap_or(0.0)
            }
            SlideCriterion::CentreOfMass => along.sum::<f64>() / self.reference.len() as f64 - self.reference_mean,
        };
        let obs = Observation { time_s: sample.time_s, angle_rad: sample.plate_angle_rad, displacement_m };
        self.samples += 1;
        self.history.push(obs);

        if displacement_m <= self.params.onset_m {
            self.low = Some(obs);
            self.after_low = None;
        } else if self.after_low.is_none() {
            self.after_low = Some(obs);
        }
        let previous = self.last.replace(obs);
        if displacement_m < self.params.trigger_m {
            return Ok(None);
        }
        // The first sample has zero displacement, so a trigger always has a sample before it and
        // a low sample (at or below the onset level) before that.
        let (Some(prev), Some(low), Some(after)) = (previous, self.low, self.after_low) else {
            return Ok(None);
        };
        let (trigger_time_s, trigger_angle) = crossing(&prev, &obs, self.params.trigger_m);
        let (time_s, angle) = match self.params.onset_rule {
            OnsetRule::Level => crossing(&low, &after, self.params.onset_m),
            OnsetRule::Acceleration => accelerating_start(&self.history, self.params.trigger_m)
                .unwrap_or_else(|| crossing(&low, &after, self.params.onset_m)),
        };
        let onset = SlideOnset {
            angle_deg: angle.to_degrees(),
            time_s,
            trigger_angle_deg: trigger_angle.to_degrees(),
            trigger_time_s,
            displacement_m,
        };
        self.onset = Some(onset);
        Ok(Some(onset))
    }

    /// The onset, once found.
    pub fn onset(&self) -> Option<&SlideOnset> {
        self.onset.as_ref()
    }

    /// The down-slope displacement at the latest sample examined, in m (for plotting a run).
    pub fn displacement_m(&self) -> Option<f64> {
        self.last.map(|o| o.displacement_m)
    }

    /// Samples examined so far.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// The parameters.
    pub fn params(&self) -> &SlideParams {
        &self.params
    }
}

/// Runs a [`SlideDetector`] over recorded samples, stopping at the onset. `Ok(None)` when the
/// sample never slides.
pub fn detect_slide<'a>(
    samples: impl IntoIterator<Item = SlideSample<'a>>,
    params: &SlideParams,
) -> Result<Option<SlideOnset>> {
    let mut detector = SlideDetector::new(params.clone())?;
    for sample in samples {
        if let Some(onset) = detector.push(&sample)? {
            return Ok(Some(onset));
        }
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use dem_core::factory::SplitMix64;

    /// The paper's particles: radius 1 mm.
    const D: f64 = 0.002;
    const G: f64 = 9.81;
    /// The paper's tilt rate, 2°/s, in rad/s.
    const OMEGA: f64 = 2.0 * std::f64::consts::PI / 180.0;
    /// The paper's measured sliding friction angle on Q235 steel, in degrees.
    const SLIDE_DEG: f64 = 31.5;
    /// EDEM's save interval in the paper's runs, in s.
    const DT: f64 = 0.01;

    /// Down-slope travel of a block that sticks until `slide_deg` and then slides with friction
    /// coefficient `mu` on a plate tilted at θ = ω t: s'' = g (sin θ − μ cos θ), integrated in
    /// closed form. With μ = tan(slide angle) the slide starts with zero acceleration.
    fn travel(t: f64, slide_deg: f64, mu: f64) -> f64 {
        let ts = slide_deg.to_radians() / OMEGA;
        if t <= ts {
            return 0.0;
        }
        let (ws, w) = (OMEGA * ts, OMEGA * t);
        G / OMEGA
            * (-(w.sin() - ws.sin()) / OMEGA
                + ws.cos() * (t - ts)
                + mu * (w.cos() - ws.cos()) / OMEGA
                + mu * ws.sin() * (t - ts))
    }

    /// A heap of `n` particles at rest on the plate, in the plate frame.
    fn heap(rng: &mut SplitMix64, n: usize) -> Vec<Vector3<f64>> {
        (0..n)
            .map(|_| Vector3::new(rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01), rng.uniform(0.5, 4.0) * D))
            .collect()
    }

    fn plate() -> TiltingPlate {
        // An axis off the world axes and a pivot off the origin, so the frame change is exercised.
        TiltingPlate::horizontal(Vector3::new(0.1, -0.2, 0.05), Vector3::new(1.0, 1.0, 0.0)).unwrap()
    }

    /// Runs the paper's trial on synthetic positions: at each save the plate-frame positions are
    /// `heap` moved by `shift(i, t)` down the slope, put in the world at the plate angle and
    /// converted back, as a simulation would.
    fn run(
        params: &SlideParams,
        heap: &[Vector3<f64>],
        t_end: f64,
        mut shift: impl FnMut(usize, f64) -> f64,
    ) -> Option<SlideOnset> {
        let plate = plate();
        let mut detector = SlideDetector::new(params.clone()).unwrap();
        let mut found = None;
        for k in 0..=(t_end / DT).round() as usize {
            let t = k as f64 * DT;
            let angle = OMEGA * t;
            let world: Vec<Vector3<f64>> = heap
                .iter()
                .enumerate()
                .map(|(i, p)| plate.to_world(angle, &(p + shift(i, t) * plate.downslope())))
                .collect();
            let positions = plate.positions_to_plate_frame(angle, &world);
            let sample = SlideSample { time_s: t, plate_angle_rad: angle, positions: &positions };
            if let Some(onset) = detector.push(&sample).unwrap() {
                assert!(found.is_none(), "the onset is reported once");
                found = Some(onset);
            }
        }
        assert_eq!(found.as_ref(), detector.onset());
        found
    }

    fn params() -> SlideParams {
        SlideParams::new(plate().downslope(), D).unwrap()
    }

    #[test]
    fn plate_frame_round_trips_and_downslope_points_down_the_tilted_plate() {
        let plate = plate();
        let angle = 25f64.to_radians();
        let p = Vector3::new(0.3, 0.1, -0.02);
        let back = plate.to_world(angle, &plate.to_plate_frame(angle, &p));
        assert_relative_eq!(back, p, epsilon = 1e-15);
        assert_relative_eq!(plate.to_plate_frame(0.0, &p), p, epsilon = 1e-15);
        assert_relative_eq!(plate.to_plate_frame(angle, &plate.pivot()), plate.pivot(), epsilon = 1e-15);
        // In the world, the down-slope direction descends at the plate angle and is the in-plane
        // part of gravity.
        let world_down = plate.rotation(angle) * plate.downslope();
        assert_relative_eq!(world_down.z, -angle.sin(), epsilon = 1e-15);
        let n = plate.rotation(angle) * plate.normal().into_inner();
        let g = -Vector3::z();
        let in_plane = (g - g.dot(&n) * n).normalize();
        assert_relative_eq!(in_plane, world_down, epsilon = 1e-15);
        // A particle at rest on the plate keeps its plate-frame coordinates as the plate turns.
        let on_plate = Vector3::new(0.12, -0.18, 0.051);
        for deg in [5.0, 20.0, 40.0] {
            let a = f64::to_radians(deg);
            assert_relative_eq!(plate.to_plate_frame(a, &plate.to_world(a, &on_plate)), on_plate, epsilon = 1e-15);
        }
    }

    #[test]
    fn slide_starting_from_zero_acceleration_is_dated_within_0_2_degrees() {
        let mut rng = SplitMix64::new(1);
        let heap = heap(&mut rng, 200);
        let mu = SLIDE_DEG.to_radians().tan();
        let onset = run(&params(), &heap, 25.0, |_, t| travel(t, SLIDE_DEG, mu)).unwrap();
        // The inclinometer of the physical test is accurate to ±0.2°.
        assert!((onset.angle_deg - SLIDE_DEG).abs() < 0.2, "{onset:?}");
        assert!(onset.angle_deg >= SLIDE_DEG, "the onset cannot precede the slide: {onset:?}");
        // One diameter of travel takes ~0.3 s (0.6°) from a zero-acceleration start: the trigger
        // alone would miss the 0.2° mark, which is why the onset is dated back.
        assert!(onset.trigger_angle_deg - SLIDE_DEG > 0.4, "{onset:?}");
        assert!(onset.displacement_m >= D && onset.displacement_m < 1.5 * D, "{onset:?}");
        assert_relative_eq!(onset.time_s, onset.angle_deg.to_radians() / OMEGA, max_relative = 1e-9);
    }

    #[test]
    fn creep_before_the_slide_dates_the_level_early_but_not_the_acceleration() {
        // The base layer creeps a tenth of a diameter over the 7° before the block goes (as a
        // cohesive heap does on the quick slide preset), with jitter of 0.5 % of a diameter.
        let mut rng = SplitMix64::new(9);
        let heap = heap(&mut rng, 100);
        let mu = SLIDE_DEG.to_radians().tan();
        let creep_from = (SLIDE_DEG - 7.0).to_radians() / OMEGA;
        let shift = |i: usize, t: f64| {
            let creep = 0.1 * D * ((t - creep_from).max(0.0) / (7f64.to_radians() / OMEGA)).min(1.5);
            let jitter = 0.005 * D * ((i as f64 * 1.3 + t * 37.0).sin());
            creep + jitter + travel(t, SLIDE_DEG, mu)
        };
        let level = SlideParams { onset_m: 0.05 * D, ..params() }.with_onset_rule(OnsetRule::Level);
        let early = run(&level, &heap, 40.0, shift).unwrap();
        assert!(early.angle_deg < SLIDE_DEG - 2.0, "the level dates the creep: {early:?}");
        let onset = run(&params(), &heap, 40.0, shift).unwrap();
        assert!((onset.angle_deg - SLIDE_DEG).abs() < 0.2, "{onset:?}");
        assert_eq!(onset.trigger_time_s, early.trigger_time_s, "the same trigger");
    }

    #[test]
    fn slide_with_lower_kinetic_friction_is_dated_within_0_05_degrees() {
        let mut rng = SplitMix64::new(2);
        let heap = heap(&mut rng, 200);
        let mu = 0.85 * SLIDE_DEG.to_radians().tan();
        let onset = run(&params(), &heap, 25.0, |_, t| travel(t, SLIDE_DEG, mu)).unwrap();
        // Starting at 1.5 m/s², 1% of a diameter takes 5 ms (0.01°), under one save interval.
        assert!((onset.angle_deg - SLIDE_DEG).abs() < 0.05, "{onset:?}");
    }

    #[test]
    fn batch_detection_equals_streaming() {
        let mut rng = SplitMix64::new(3);
        let heap = heap(&mut rng, 50);
        let mu = SLIDE_DEG.to_radians().tan();
        let series: Vec<(f64, Vec<Vector3<f64>>)> = (0..2000)
            .map(|k| {
                let t = k as f64 * DT;
                (t, heap.iter().map(|p| p + travel(t, SLIDE_DEG, mu) * plate().downslope()).collect())
            })
            .collect();
        let samples = series.iter().map(|(t, p)| SlideSample { time_s: *t, plate_angle_rad: OMEGA * t, positions: p });
        let batch = detect_slide(samples, &params()).unwrap().unwrap();
        let streamed = run(&params(), &heap, 20.0, |_, t| travel(t, SLIDE_DEG, mu)).unwrap();
        // The streamed run goes through the world frame and back: equal to rounding.
        assert_relative_eq!(batch.angle_deg, streamed.angle_deg, epsilon = 1e-9);
        assert_relative_eq!(batch.trigger_time_s, streamed.trigger_time_s, epsilon = 1e-9);
    }

    #[test]
    fn coarse_sampling_dates_the_onset_within_one_interval() {
        // Saving every 0.1 s (0.2°) instead of 0.01 s.
        let mu = SLIDE_DEG.to_radians().tan();
        let heap = heap(&mut SplitMix64::new(4), 20);
        let plate = plate();
        let samples: Vec<(f64, Vec<Vector3<f64>>)> = (0..250)
            .map(|k| {
                let t = k as f64 * 0.1;
                (t, heap.iter().map(|p| p + travel(t, SLIDE_DEG, mu) * plate.downslope()).collect())
            })
            .collect();
        let onset = detect_slide(
            samples.iter().map(|(t, p)| SlideSample { time_s: *t, plate_angle_rad: OMEGA * t, positions: p }),
            &params(),
        )
        .unwrap()
        .unwrap();
        assert!((onset.angle_deg - SLIDE_DEG).abs() < 0.2 + 0.01, "{onset:?}");
    }

    #[test]
    fn a_few_particles_rolling_away_early_do_not_trigger_the_median() {
        let mut rng = SplitMix64::new(5);
        let heap = heap(&mut rng, 200);
        let mu = SLIDE_DEG.to_radians().tan();
        // Six particles (3%) start rolling down at 12°, the bulk slides at 31.5°.
        let shift =
            |i: usize, t: f64| if i.is_multiple_of(33) { travel(t, 12.0, 0.0) } else { travel(t, SLIDE_DEG, mu) };
        let onset = run(&params(), &heap, 25.0, shift).unwrap();
        assert!((onset.angle_deg - SLIDE_DEG).abs() < 0.2, "{onset:?}");
        // The centre of mass moves with them and fires some 19° early.
        let com = run(&params().with_criterion(SlideCriterion::CentreOfMass), &heap, 25.0, shift).unwrap();
        assert!(com.angle_deg < 15.0, "{com:?}");
    }

    #[test]
    fn jitter_below_the_trigger_does_not_trigger() {
        let mut rng = SplitMix64::new(6);
        let heap = heap(&mut rng, 200);
        for criterion in [SlideCriterion::MedianParticle, SlideCriterion::CentreOfMass] {
            let mut noise = SplitMix64::new(7);
            // Every particle jitters by up to ±0.4 d at every save, over a tilt to 50°.
            let onset = run(&params().with_criterion(criterion), &heap, 25.0, |_, _| noise.uniform(-0.4, 0.4) * D);
            assert_eq!(onset, None, "{criterion:?}");
        }
    }

    #[test]
    fn jittery_slide_is_dated_within_0_4_degrees() {
        let mut rng = SplitMix64::new(8);
        let heap = heap(&mut rng, 200);
        let mu = SLIDE_DEG.to_radians().tan();
        let mut noise = SplitMix64::new(9);
        // Jitter of ±0.2 d per particle leaves the median of 200 with ~0.015 d of noise, above the
        // 0.01 d onset level: the last dip below it comes later, but not later than the trigger.
        let onset =
            run(&params(), &heap, 25.0, |_, t| travel(t, SLIDE_DEG, mu) + noise.uniform(-0.2, 0.2) * D).unwrap();
        assert!(onset.angle_deg >= SLIDE_DEG - 0.05 && onset.angle_deg - SLIDE_DEG < 0.4, "{onset:?}");
        assert!(onset.angle_deg <= onset.trigger_angle_deg, "{onset:?}");
    }

    #[test]
    fn never_sliding_returns_none() {
        let heap = heap(&mut SplitMix64::new(10), 30);
        assert_eq!(run(&params(), &heap, 25.0, |_, _| 0.0), None);
        // A slow creep that stays under a diameter over the whole run.
        assert_eq!(run(&params(), &heap, 25.0, |_, t| 0.9 * D * t / 25.0), None);
        assert_eq!(detect_slide(std::iter::empty(), &params()).unwrap(), None);
    }

    #[test]
    fn centre_of_mass_alone_is_a_valid_sample() {
        let mu = SLIDE_DEG.to_radians().tan();
        let plate = plate();
        let com = |t: f64| [Vector3::new(0.1, -0.2, 0.052) + travel(t, SLIDE_DEG, mu) * plate.downslope()];
        let coms: Vec<_> = (0..2000).map(|k| (k as f64 * DT, com(k as f64 * DT))).collect();
        let samples =
            coms.iter().map(|(t, p)| SlideSample { time_s: *t, plate_angle_rad: OMEGA * t, positions: &p[..] });
        let onset = detect_slide(samples, &params().with_criterion(SlideCriterion::CentreOfMass)).unwrap().unwrap();
        assert!((onset.angle_deg - SLIDE_DEG).abs() < 0.2, "{onset:?}");
    }

    #[test]
    fn bad_samples_and_params_are_named_and_leave_the_detector_unchanged() {
        let heap = heap(&mut SplitMix64::new(11), 4);
        let mut d = SlideDetector::new(params()).unwrap();
        fn s(t: f64, p: &[Vector3<f64>]) -> SlideSample<'_> {
            SlideSample { time_s: t, plate_angle_rad: 0.0, positions: p }
        }
        d.push(&s(0.0, &heap)).unwrap();
        d.push(&s(0.01, &heap)).unwrap();
        let e = d.push(&s(0.01, &heap)).unwrap_err();
        assert_eq!(e.to_string(), "samples[2].time_s: 0.01 s is not after the previous sample's 0.01 s");
        let e = d.push(&s(0.02, &heap[..3])).unwrap_err();
        assert_eq!(e.to_string(), "samples[2].positions: length 3 differs from samples[0].positions length 4");
        let mut bad = heap.clone();
        bad[1].z = f64::INFINITY;
        let e = d.push(&s(0.02, &bad)).unwrap_err();
        assert!(e.to_string().starts_with("samples[2].positions[1]: not finite"), "{e}");
        let e = d.push(&SlideSample { time_s: f64::NAN, plate_angle_rad: 0.0, positions: &heap }).unwrap_err();
        assert_eq!(e.to_string(), "samples[2].time_s: not finite: NaN");
        assert_eq!(d.samples(), 2);
        assert!(d.push(&s(0.02, &heap)).unwrap().is_none());

        let e = SlideParams::new(Vector3::zeros(), D).unwrap_err();
        assert_eq!(e.to_string(), "params.downslope: must not be the zero vector");
        let e = SlideParams::new(Vector3::x(), 0.0).unwrap_err();
        assert_eq!(e.to_string(), "particle_diameter_m: must be a positive number, got 0");
        let p = SlideParams { onset_m: 2.0 * D, ..params() };
        assert_eq!(
            SlideDetector::new(p).unwrap_err().to_string(),
            "params.onset_m: must be in [0, params.trigger_m = 0.002), got 0.004"
        );
        let e = TiltingPlate::new(Vector3::zeros(), Vector3::z(), Vector3::z()).unwrap_err();
        assert!(e.to_string().starts_with("plate.axis: must lie in the plate"), "{e}");
        let e = TiltingPlate::horizontal(Vector3::zeros(), Vector3::zeros()).unwrap_err();
        assert_eq!(e.to_string(), "plate.axis: must not be the zero vector");
    }

    #[test]
    fn onset_and_params_round_trip_through_json() {
        let onset = SlideOnset {
            angle_deg: 31.6,
            time_s: 15.8,
            trigger_angle_deg: 32.1,
            trigger_time_s: 16.05,
            displacement_m: 0.0021,
        };
        let back: SlideOnset = serde_json::from_str(&serde_json::to_string(&onset).unwrap()).unwrap();
        assert_eq!(back, onset);
        let p: SlideParams =
            serde_json::from_str(r#"{"downslope": [0, -1, 0], "trigger_m": 0.002, "onset_m": 0.00002}"#).unwrap();
        assert_eq!(p.criterion, SlideCriterion::MedianParticle);
        assert_eq!(p.downslope, -Vector3::y());
        let json = serde_json::to_string(&p.with_criterion(SlideCriterion::CentreOfMass)).unwrap();
        assert!(json.contains(r#""criterion":"centre_of_mass""#), "{json}");
    }
}
