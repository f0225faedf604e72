//! The simulation: bodies, spheres, walls, contacts, and the time step that moves them.
//!
//! One step is velocity Verlet: a half kick of velocities and angular momenta with the forces of
//! the last step, a drift of positions and orientations, new contact forces, and a second half
//! kick. Pair forces are summed per sphere in blocks of spheres ([`pair_pass`]) and then gathered
//! per body in a fixed order ([`gather`]), with no atomics or thread-local sums, so 1 and 2
//! threads give bit-identical states.

mod cross_out;
mod gather;
mod isa;
mod kick_rate;
mod opening_pass;
mod pair_batch;
mod pair_pass;
mod phase_times;
mod reorder;
mod tasks;

use crate::contact::{ContactState, PairConstants};
use crate::domain::Domain;
use crate::error::{DemError, Result};
use crate::material::MaterialTable;
use crate::math::{Quat, Vec3, unit};
use crate::neighbor::NeighborList;
use crate::outcome::RunOutcome;
use crate::particle::{Bodies, Spheres};
use crate::timestep::{DEFAULT_FRACTION, rayleigh};
use crate::wall::{FarMarks, Pose, Wall};
use gather::{BodyChunk, Gather};
use kick_rate::KickRate;
use opening_pass::{Chunk, OpeningPass, Placing};
use pair_pass::{PairPass, SphereSum};
pub use phase_times::PhaseTimes;
use rayon::prelude::*;
pub use reorder::DEFAULT_SORT_INTERVAL;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;
use tasks::for_each_task;

/// Verlet skin as a fraction of the smallest sphere radius. A wider skin means fewer list builds
/// and more listed pairs that are not touching; a quarter radius balances the two for packed beds
/// and fast pours alike (LIGGGHTS users typically take 0.1–0.5 R).
pub const SKIN_FRACTION: f64 = 0.25;

/// Bodies per parallel task of the per-body gather: large enough that a task's bookkeeping is
/// noise, small enough that two threads stay balanced on a few thousand bodies.
const BODY_CHUNK: usize = 256;

/// Overlap, as a fraction of the smaller radius, beyond which a run is declared diverged by
/// default: half a radius is far beyond any overlap of a sane gravity flow (a few percent), and
/// reached only when the time step is too long or particles were created inside each other.
pub const DEFAULT_OVERLAP_LIMIT: f64 = 0.5;

/// The contact of one sphere with one wall feature, kept from step to step.
#[derive(Debug, Clone, Copy, PartialEq)]
struct WallContact {
    sphere: u32,
    wall: u16,
    key: u32,
    state: ContactState,
    seen: bool,
}

/// A touching pair's force and overlap this step, kept for every touching pair with
/// [`World::record_contacts`] (for outputs that report contact forces).
#[derive(Debug, Clone, Copy, Default)]
struct PairOut {
    /// Force on the first sphere, N (the second gets its negative).
    force: Vec3,
    /// Overlap, m.
    overlap: f64,
}

/// What the pair pass needs of a sphere's motion this step, in one cache line. Where the sphere
/// is comes apart, in its [`SphereAt`], and a clump sphere's arm in the world's `arm`: a pair of
/// plain spheres that may touch then reads one line of each sphere here, after the screening
/// has read their centres from an array a quarter the size. (In one record of two lines with the
/// centre and the arm, the screening's loads of the second sphere's first line and the pushes'
/// of its second line held a third of the pass's samples at 20,000 spheres on one thread.) Filled
/// when the spheres are placed at their bodies' poses.
#[derive(Debug, Clone, Copy, Default)]
#[repr(C, align(64))]
struct SphereKin {
    /// The body's velocity, m/s.
    velocity: Vec3,
    /// The body's mass, kg.
    mass: f64,
    /// The body's angular velocity, rad/s.
    angular_velocity: Vec3,
    /// Material index.
    material: u32,
    /// The sphere is at its body's centre of mass: its arm is zero, and is not read.
    plain: bool,
}

/// Where a sphere is this step: its centre and radius, in half a cache line, which is all that
/// the pair pass's screening reads of a listed pair.
#[derive(Debug, Clone, Copy, Default)]
#[repr(C, align(32))]
struct SphereAt {
    /// Centre, m.
    position: Vec3,
    /// Radius, m.
    radius: f64,
}

const _: () = assert!(std::mem::size_of::<SphereKin>() == 64 && std::mem::size_of::<SphereAt>() == 32);

/// A sphere at body-frame `offset` from the centre of mass of a body at `centre` with orientation
/// `q`, moving at `velocity` and `angular_velocity`: where it is, its record, and its arm (centre
/// less the body's centre of mass, m; a plain sphere, offset zero, takes no rotation).
#[inline]
#[allow(clippy::too_many_arguments)]
fn placed(
    q: &Quat,
    centre: &Vec3,
    velocity: &Vec3,
    mass: f64,
    angular_velocity: &Vec3,
    offset: &Vec3,
    radius: f64,
    material: u16,
) -> (SphereAt, SphereKin, Vec3) {
    let plain = *offset == Vec3::zeros();
    let arm = if plain { Vec3::zeros() } else { q.transform_vector(offset) };
    let kin = SphereKin {
        velocity: *velocity,
        mass,
        angular_velocity: *angular_velocity,
        material: u32::from(material),
        plain,
    };
    (SphereAt { position: centre + arm, radius }, kin, arm)
}

/// A wall force contribution of one sphere.
#[derive(Debug, Clone, Copy)]
struct WallPush {
    wall: u16,
    force: Vec3,
    point: Vec3,
}

/// A sphere–sphere contact in force, for probes and outputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphereContact {
    /// The two spheres.
    pub spheres: [usize; 2],
    /// Their bodies.
    pub bodies: [usize; 2],
    /// Overlap, m (negative while a JKR neck holds across a gap).
    pub overlap: f64,
    /// Force on the first sphere, N (the second gets its negative).
    pub force: Vec3,
}

/// A complete DEM system.
#[derive(Debug)]
pub struct World {
    materials: MaterialTable,
    /// Pair constants, n×n by material index (`None` where the pair is not set).
    constants: Vec<Option<PairConstants>>,
    /// Rigid bodies.
    pub bodies: Bodies,
    /// Spheres; those of one body are contiguous.
    pub spheres: Spheres,
    /// First sphere of each body, length bodies + 1.
    body_spheres: Vec<u32>,
    /// Whether each chunk of [`BODY_CHUNK`] bodies is all plain spheres (one sphere each, at the
    /// centre of mass), made whenever bodies are added, removed or reordered: the passes then
    /// read neither the spheres' offsets nor the bodies' sphere ranges.
    plain_chunks: Vec<bool>,
    /// Each body's half-kick factors, made again when the bodies or the time step change.
    kick_rates: kick_rate::KickRates,
    /// Turn plain spheres' orientations ([`World::track_sphere_orientations`]).
    turn_spheres: bool,
    /// Walls.
    pub walls: Vec<Wall>,
    /// Wall contacts of each body's spheres.
    wall_contacts: Vec<Vec<WallContact>>,
    /// Wall forces of each chunk of [`BODY_CHUNK`] bodies this step, in body order, reduced
    /// into `wall_force` in chunk order. Per chunk, not per body: most bodies touch no wall, and
    /// a list per body cost a pass over 24 bytes of every body to clear and to reduce.
    wall_push: Vec<Vec<WallPush>>,
    /// Force on each wall this step, N.
    pub wall_force: Vec<Vec3>,
    /// Torque on each wall about its current pivot this step, N·m.
    pub wall_torque: Vec<Vec3>,
    neighbors: NeighborList,
    /// Largest JKR break-off gap of any sphere with each wall, m: the wall's detection range.
    wall_range: Vec<f64>,
    /// Spheres too far from a wall to be tested against it this step.
    wall_far: FarMarks,
    /// Every touching pair's record, with [`World::record_contacts`] (empty otherwise).
    pair_out: Vec<PairOut>,
    /// The straddling pairs' records for their second spheres' gathers.
    cross_out: cross_out::CrossOuts,
    /// Each sphere's sums of its pair forces this step.
    sphere_sum: Vec<SphereSum>,
    /// Wall-clock time per phase of the steps so far.
    times: PhaseTimes,
    /// Keep every touching pair's force for [`World::sphere_contacts`].
    record_contacts: bool,
    /// Whether the last pair pass kept them.
    contacts_recorded: bool,
    kin: Vec<SphereKin>,
    /// Each sphere's centre and radius, beside `kin`.
    at: Vec<SphereAt>,
    /// Each sphere's arm this step (centre less its body's centre of mass, m), beside `kin`:
    /// written and read only for the spheres that are not plain.
    arm: Vec<Vec3>,
    /// Gravity, m/s².
    pub gravity: Vec3,
    dt: Option<f64>,
    /// Simulated time, s.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    prepared: bool,
    alarm: AtomicBool,
    /// Overlap, as a fraction of the smaller radius, beyond which a run is declared diverged.
    overlap_limit: f64,
    /// Bodies outside it are deleted at neighbour-list builds; none by default (a world without
    /// walls around it, a test of one impact, needs none).
    domain: Option<Domain>,
    /// Bodies deleted for leaving the domain so far.
    lost: u64,
    /// The id the next body gets.
    next_id: u64,
    /// Steps between sorts of a running world, 0 for never ([`reorder`]).
    sort_interval: u64,
    /// The step of the last sort.
    sorted_at: u64,
}

/// Half a kick of one body: velocity and angular momentum by `h` times its force and torque, with
/// rolling friction (magnitude `roll` along −ω̂) that may stop a spin but never reverse it. False
/// when the new velocities are not finite. `rate`: the body's factors for `h`. `INLINE_SPIN`: the
/// general spin kick of a clump is compiled into the caller instead of called. The gather's
/// closing kick always inlines it (measured: the quick repose trial took 3 % less time, the
/// bench's gather no more); the opening pass inlines it only for chunks with clumps
/// ([`opening_pass`]).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn half_kick<const INLINE_SPIN: bool>(
    h: f64,
    v: &mut Vec3,
    l: &mut Vec3,
    w: &mut Vec3,
    q: &Quat,
    f: &Vec3,
    t: &Vec3,
    roll: f64,
    rate: KickRate,
    inertia: &Vec3,
) -> bool {
    *v += f * rate.linear;
    let l_new = *l + t * h;
    if rate.isotropic() {
        half_kick_spin_isotropic(h, l_new, l, w, roll, rate.spin);
    } else if INLINE_SPIN {
        half_kick_spin(h, l_new, l, w, q, roll, inertia);
    } else {
        half_kick_spin_call(h, l_new, l, w, q, roll, inertia);
    }
    (v.sum() + w.sum()).is_finite()
}

/// [`half_kick_spin`] behind a call.
#[inline(never)]
fn half_kick_spin_call(h: f64, l_new: Vec3, l: &mut Vec3, w: &mut Vec3, q: &Quat, roll: f64, inertia: &Vec3) {
    half_kick_spin(h, l_new, l, w, q, roll, inertia);
}

/// The spin half of [`half_kick`] for an isotropic body (every sphere): ω ∥ L, so the brake is a
/// cap on L along ω̂ itself. Kept apart from the general case, and inlined, so that a sphere's kick
/// compiles to straight-line code without the general case's spills.
#[inline(always)]
fn half_kick_spin_isotropic(h: f64, l_new: Vec3, l: &mut Vec3, w: &mut Vec3, roll: f64, inverse_inertia: f64) {
    // The brake is chosen as a direction and a length, and L is then written once: a brake
    // applied to `l_new` in place, in the branch, had it spilled to the stack in halves and read
    // back whole, which the store buffer cannot forward (measured: a sixth of each kick's pass
    // waited there).
    let (mut w_hat, mut cut) = (Vec3::zeros(), 0.0);
    if roll > 0.0
        && let Some(u) = unit(w)
    {
        let along = l_new.dot(&u).max(0.0);
        (w_hat, cut) = (u, (roll * h).min(along));
    }
    let l_new = l_new - w_hat * cut;
    *l = l_new;
    *w = l_new * inverse_inertia;
}

/// The spin half of [`half_kick`] for a body with distinct principal moments.
#[inline(always)]
fn half_kick_spin(h: f64, mut l_new: Vec3, l: &mut Vec3, w: &mut Vec3, q: &Quat, roll: f64, inertia: &Vec3) {
    if roll > 0.0
        && let Some(w_hat) = unit(w)
    {
        let w_free = Bodies::omega_from_momentum(q, inertia, &l_new);
        let dl = -w_hat * (roll * h);
        let dw = Bodies::omega_from_momentum(q, inertia, &dl);
        let along = w_free.dot(&w_hat).max(0.0);
        let brake = -dw.dot(&w_hat);
        let s = if brake > along { along / brake } else { 1.0 };
        l_new += dl * s;
    }
    *l = l_new;
    *w = Bodies::omega_from_momentum(q, inertia, l);
}

/// 1/√s for the squared norm `s` of a quaternion one drift away from unit length.
///
/// The drift adds ½dt·(0, ω)⊗q, which is orthogonal to q, so s = 1 + (½dt·|ω|)² and is within
/// 10⁻⁶ of 1 for any spin a DEM step resolves. There one Newton step for 1/√s from 1, (3 − s)/2,
/// is off by ⅜(s − 1)² ≤ 4·10⁻¹³, and since each step's error is squared by the next, the norm
/// stays at 1 to rounding: a multiply and a subtraction per body and step in place of a square
/// root and a division (measured: the opening pass is bound by such long-latency operations).
#[inline]
fn inverse_norm(s: f64) -> f64 {
    if (s - 1.0).abs() < 1e-6 { 1.5 - 0.5 * s } else { 1.0 / s.sqrt() }
}

impl Clone for World {
    fn clone(&self) -> Self {
        World {
            materials: self.materials.clone(),
            constants: self.constants.clone(),
            bodies: self.bodies.clone(),
            spheres: self.spheres.clone(),
            body_spheres: self.body_spheres.clone(),
            plain_chunks: self.plain_chunks.clone(),
            kick_rates: self.kick_rates.clone(),
            turn_spheres: self.turn_spheres,
            walls: self.walls.clone(),
            wall_contacts: self.wall_contacts.clone(),
            wall_push: self.wall_push.clone(),
            wall_force: self.wall_force.clone(),
            wall_torque: self.wall_torque.clone(),
            neighbors: self.neighbors.clone(),
            wall_range: self.wall_range.clone(),
            wall_far: self.wall_far.clone(),
            pair_out: self.pair_out.clone(),
            // Zeroed and set by the next pair pass before the gather reads it.
            cross_out: cross_out::CrossOuts::default(),
            sphere_sum: self.sphere_sum.clone(),
            times: self.times,
            record_contacts: self.record_contacts,
            contacts_recorded: self.contacts_recorded,
            kin: self.kin.clone(),
            at: self.at.clone(),
            arm: self.arm.clone(),
            gravity: self.gravity,
            dt: self.dt,
            time: self.time,
            step: self.step,
            prepared: self.prepared,
            alarm: AtomicBool::new(self.alarm.load(Ordering::Relaxed)),
            overlap_limit: self.overlap_limit,
            domain: self.domain,
            lost: self.lost,
            next_id: self.next_id,
            sort_interval: self.sort_interval,
            sorted_at: self.sorted_at,
        }
    }
}

impl World {
    /// An empty world with these materials and gravity.
    pub fn new(materials: MaterialTable, gravity: Vec3) -> Self {
        World {
            materials,
            constants: Vec::new(),
            bodies: Bodies::default(),
            spheres: Spheres::default(),
            body_spheres: vec![0],
            plain_chunks: Vec::new(),
            kick_rates: kick_rate::KickRates::default(),
            turn_spheres: false,
            walls: Vec::new(),
            wall_contacts: Vec::new(),
            wall_push: Vec::new(),
            wall_force: Vec::new(),
            wall_torque: Vec::new(),
            neighbors: NeighborList::new(0.0),
            wall_range: Vec::new(),
            wall_far: FarMarks::default(),
            pair_out: Vec::new(),
            cross_out: cross_out::CrossOuts::default(),
            sphere_sum: Vec::new(),
            times: PhaseTimes::default(),
            record_contacts: false,
            contacts_recorded: false,
            kin: Vec::new(),
            at: Vec::new(),
            arm: Vec::new(),
            gravity,
            dt: None,
            time: 0.0,
            step: 0,
            prepared: false,
            alarm: AtomicBool::new(false),
            overlap_limit: DEFAULT_OVERLAP_LIMIT,
            domain: None,
            lost: 0,
            next_id: 0,
            sort_interval: reorder::DEFAULT_SORT_INTERVAL,
            sorted_at: 0,
        }
    }

    /// The material table.
    pub fn materials(&self) -> &MaterialTable {
        &self.materials
    }

    fn check_material(&self, material: usize) -> Result<()> {
        if material >= self.materials.len() {
            return Err(DemError::Missing { kind: "material", index: material, count: self.materials.len() });
        }
        Ok(())
    }

    /// Adds a solid sphere of the material's density; returns its body index.
    pub fn add_sphere(
        &mut self,
        position: Vec3,
        velocity: Vec3,
        radius: f64,
        material: usize,
        tag: u32,
    ) -> Result<usize> {
        self.check_material(material)?;
        if !(radius.is_finite() && radius > 0.0) {
            return Err(DemError::invalid("radius", format!("must be positive, got {radius}")));
        }
        let mass = self.materials.material(material).density * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
        let i = 0.4 * mass * radius * radius;
        self.add_body(
            &[(Vec3::zeros(), radius)],
            mass,
            Vec3::new(i, i, i),
            position,
            Quat::identity(),
            velocity,
            material,
            tag,
        )
    }

    /// Adds a rigid body made of spheres `(offset in the body frame, radius)`, with its mass and
    /// principal inertia (the body frame must be the principal frame, centred at the centre of mass).
    #[allow(clippy::too_many_arguments)]
    pub fn add_body(
        &mut self,
        spheres: &[(Vec3, f64)],
        mass: f64,
        inertia: Vec3,
        position: Vec3,
        orientation: Quat,
        velocity: Vec3,
        material: usize,
        tag: u32,
    ) -> Result<usize> {
        self.check_material(material)?;
        if spheres.is_empty() {
            return Err(DemError::invalid("body", "needs at least one sphere"));
        }
        if !(mass.is_finite() && mass > 0.0) || inertia.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(DemError::invalid("body", "mass and principal moments of inertia must be positive"));
        }
        if !position.iter().chain(velocity.iter()).all(|v| v.is_finite()) {
            return Err(DemError::invalid("body", "position and velocity must be finite"));
        }
        let b = &mut self.bodies;
        let id = b.len();
        b.position.push(position);
        b.velocity.push(velocity);
        b.orientation.push(orientation);
        b.angular_velocity.push(Vec3::zeros());
        b.angular_momentum.push(Vec3::zeros());
        b.mass.push(mass);
        b.inertia.push(inertia);
        b.bounding_radius.push(spheres.iter().map(|(o, r)| o.norm() + r).fold(0.0, f64::max));
        b.tag.push(tag);
        b.id.push(self.next_id);
        self.next_id += 1;
        b.force.push(self.gravity * mass);
        b.torque.push(Vec3::zeros());
        b.rolling_torque.push(0.0);
        for (offset, radius) in spheres {
            if !(radius.is_finite() && *radius > 0.0) {
                return Err(DemError::invalid("radius", format!("must be positive, got {radius}")));
            }
            let s = &mut self.spheres;
            s.body.push(id as u32);
            s.offset.push(*offset);
            s.radius.push(*radius);
            s.material.push(material as u16);
            s.position.push(position + orientation.transform_vector(offset));
        }
        self.wall_contacts.push(Vec::new());
        self.body_spheres.push(self.spheres.len() as u32);
        self.prepared = false;
        Ok(id)
    }

    /// Adds a rigid clump of the material's density: the template is moved to its centre of mass
    /// and principal axes, and `position` and `orientation` place that frame in the world.
    pub fn add_clump(
        &mut self,
        template: &crate::clump::ClumpTemplate,
        position: Vec3,
        orientation: Quat,
        velocity: Vec3,
        material: usize,
        tag: u32,
    ) -> Result<usize> {
        self.check_material(material)?;
        let t = template.normalised();
        let props = t.mass_properties(self.materials.material(material).density)?;
        self.add_body(t.spheres(), props.mass, props.inertia_principal, position, orientation, velocity, material, tag)
    }

    /// Removes the bodies marked in `remove` (one flag per body) and their spheres, as EDEM's bulk
    /// deletion or LIGGGHTS' `delete_atoms` do: the field trial clears the trench its rotor starts
    /// in. The others keep their order, state and contacts (tangential springs included); it
    /// returns, for each old body index, its new index or `None`.
    pub fn remove_bodies(&mut self, remove: &[bool]) -> Result<Vec<Option<usize>>> {
        let n = self.bodies.len();
        if remove.len() != n {
            return Err(DemError::invalid(
                "remove_bodies",
                format!("needs one flag per body: {} flags for {n} bodies", remove.len()),
            ));
        }
        let mut new_body = vec![None; n];
        let mut kept = 0;
        for (i, slot) in new_body.iter_mut().enumerate() {
            if !remove[i] {
                *slot = Some(kept);
                kept += 1;
            }
        }
        fn retain<T>(v: &mut Vec<T>, keep: impl Fn(usize) -> bool) {
            let mut k = 0;
            v.retain(|_| {
                k += 1;
                keep(k - 1)
            });
        }
        let keep = |i: usize| !remove[i];
        let b = &mut self.bodies;
        retain(&mut b.position, keep);
        retain(&mut b.velocity, keep);
        retain(&mut b.orientation, keep);
        retain(&mut b.angular_velocity, keep);
        retain(&mut b.angular_momentum, keep);
        retain(&mut b.mass, keep);
        retain(&mut b.inertia, keep);
        retain(&mut b.bounding_radius, keep);
        retain(&mut b.tag, keep);
        retain(&mut b.id, keep);
        retain(&mut b.force, keep);
        retain(&mut b.torque, keep);
        retain(&mut b.rolling_torque, keep);
        retain(&mut self.wall_contacts, keep);
        let mut new_sphere = vec![None; self.spheres.len()];
        let mut kept_spheres = 0u32;
        let mut starts = vec![0u32];
        for i in (0..n).filter(|&i| !remove[i]) {
            for slot in &mut new_sphere[self.body_spheres[i] as usize..self.body_spheres[i + 1] as usize] {
                *slot = Some(kept_spheres);
                kept_spheres += 1;
            }
            starts.push(kept_spheres);
        }
        let sphere_kept = |k: usize| new_sphere[k].is_some();
        let s = &mut self.spheres;
        retain(&mut s.body, sphere_kept);
        retain(&mut s.offset, sphere_kept);
        retain(&mut s.radius, sphere_kept);
        retain(&mut s.material, sphere_kept);
        retain(&mut s.position, sphere_kept);
        for body in &mut s.body {
            *body = new_body[*body as usize].expect("a kept sphere belongs to a kept body") as u32;
        }
        self.body_spheres = starts;
        self.mark_plain_chunks();
        self.renumber_sphere_contacts(&new_sphere);
        Ok(new_body)
    }

    /// Makes [`World::plain_chunks`] for the bodies as they are now.
    fn mark_plain_chunks(&mut self) {
        self.kick_rates.invalidate();
        let (bs, offset) = (&self.body_spheres, &self.spheres.offset);
        let n = bs.len() - 1;
        self.plain_chunks = (0..n.div_ceil(BODY_CHUNK))
            .map(|c| {
                let (lo, hi) = (c * BODY_CHUNK, ((c + 1) * BODY_CHUNK).min(n));
                let spheres = bs[lo] as usize..bs[hi] as usize;
                spheres.len() == hi - lo && offset[spheres].iter().all(|o| *o == Vec3::zeros())
            })
            .collect();
    }

    /// Moves every contact of a sphere, with a wall or in the list, to its new index after the
    /// spheres were compacted or reordered (`new_sphere`: old index → new, `None` if removed; a
    /// body's wall contacts must already sit with their body's new index).
    fn renumber_sphere_contacts(&mut self, new_sphere: &[Option<u32>]) {
        for contacts in &mut self.wall_contacts {
            for c in contacts.iter_mut() {
                c.sphere = new_sphere[c.sphere as usize].expect("a kept body's sphere is kept");
            }
        }
        self.neighbors.renumber(new_sphere);
        self.pair_out.clear();
    }

    /// Wall-clock time per phase of the steps so far (with the force evaluation that prepares the
    /// first step); [`PhaseTimes::since`] gives that of a stretch of steps.
    pub fn phase_times(&self) -> PhaseTimes {
        self.times
    }

    /// Sets a body's angular velocity (world frame), rad/s.
    pub fn set_angular_velocity(&mut self, body: usize, w: Vec3) {
        let b = &mut self.bodies;
        b.angular_velocity[body] = w;
        b.angular_momentum[body] = Bodies::momentum_from_omega(&b.orientation[body], &b.inertia[body], &w);
    }

    /// Sets the domain (`None`: unbounded, the default). Bodies whose centre of mass lies
    /// outside it are deleted at the next neighbour-list build (see [`crate::domain`]); the
    /// others keep their state and contacts, as with [`World::remove_bodies`], and their ids.
    pub fn set_domain(&mut self, domain: Option<Domain>) {
        self.domain = domain;
        self.neighbors.invalidate();
    }

    /// The domain, if one is set.
    pub fn domain(&self) -> Option<&Domain> {
        self.domain.as_ref()
    }

    /// How many bodies have been deleted for leaving the domain.
    pub fn lost_bodies(&self) -> u64 {
        self.lost
    }

    /// The index of the body with this id, if it still exists.
    pub fn body_index(&self, id: u64) -> Option<usize> {
        let ids = &self.bodies.id;
        // Ids ascend unless the bodies were sorted spatially.
        ids.binary_search(&id).ok().or_else(|| ids.iter().position(|&x| x == id))
    }

    /// Deletes the bodies outside the domain; true when there were any.
    fn delete_lost(&mut self) -> bool {
        let Some(domain) = self.domain else {
            return false;
        };
        let out: Vec<bool> = self.bodies.position.iter().map(|p| !domain.contains(p)).collect();
        let count = out.iter().filter(|&&o| o).count();
        if count == 0 {
            return false;
        }
        self.remove_bodies(&out).expect("one flag per body");
        self.lost += count as u64;
        true
    }

    /// Sets a body's velocity, m/s.
    pub fn set_velocity(&mut self, body: usize, v: Vec3) {
        self.bodies.velocity[body] = v;
    }

    /// Adds a wall; returns its index.
    pub fn add_wall(&mut self, wall: Wall) -> Result<usize> {
        self.check_material(wall.material as usize)?;
        self.walls.push(wall);
        self.wall_force.push(Vec3::zeros());
        self.wall_torque.push(Vec3::zeros());
        self.prepared = false;
        Ok(self.walls.len() - 1)
    }

    /// The Rayleigh time step of the softest, smallest sphere, s.
    pub fn rayleigh_time_step(&self) -> Option<f64> {
        (0..self.spheres.len())
            .map(|s| {
                let m = self.materials.material(self.spheres.material[s] as usize);
                rayleigh(self.spheres.radius[s], m.density, m.shear_modulus, m.poisson)
            })
            .reduce(f64::min)
    }

    /// Sets the overlap, as a fraction of the smaller radius (0, 1], beyond which the run is
    /// declared diverged (default [`DEFAULT_OVERLAP_LIMIT`]). Fast impacts on soft particles
    /// (a soil-throwing knife at 6 m/s on a 2.7 MPa soil) overlap by a third of a radius in a
    /// single Hertz impact, whatever the particle size, and need a higher limit.
    pub fn set_overlap_limit(&mut self, fraction: f64) -> Result<()> {
        if !(fraction.is_finite() && fraction > 0.0 && fraction <= 1.0) {
            return Err(DemError::invalid("overlap_limit", format!("must lie in (0, 1], got {fraction}")));
        }
        self.overlap_limit = fraction;
        Ok(())
    }

    /// Sets the time step; a step above the Rayleigh estimate is refused.
    pub fn set_time_step(&mut self, dt: f64) -> Result<()> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(DemError::invalid("dt", format!("must be positive, got {dt}")));
        }
        if let Some(r) = self.rayleigh_time_step()
            && dt > r
        {
            return Err(DemError::TimeStep { dt, rayleigh: r, suggested: DEFAULT_FRACTION * r });
        }
        self.dt = Some(dt);
        Ok(())
    }

    /// The time step in use: the one set, or [`DEFAULT_FRACTION`] of the Rayleigh time step.
    pub fn time_step(&self) -> f64 {
        self.dt.or_else(|| self.rayleigh_time_step().map(|r| DEFAULT_FRACTION * r)).unwrap_or(1e-5)
    }

    /// How many times the neighbour list has been built.
    pub fn neighbor_builds(&self) -> u64 {
        self.neighbors.builds
    }

    /// Number of sphere pairs in the neighbour list (touching or within the skin).
    pub fn listed_pairs(&self) -> usize {
        self.neighbors.pairs.len()
    }

    /// Number of active contacts (pairs and walls).
    pub fn contact_count(&self) -> usize {
        self.neighbors.state.iter().filter(|s| s.formed()).count()
            + self.wall_contacts.iter().map(|w| w.iter().filter(|c| c.state.formed()).count()).sum::<usize>()
    }

    /// Turns, from the next step on, the orientation of every plain sphere (a body of one sphere
    /// at its centre of mass, with equal principal moments) by its spin, as that of every other
    /// body. Off by default: nothing of such a sphere depends on its orientation (its spin is its
    /// angular velocity, and the outputs do not carry it), so it stays as it was created, as in
    /// LIGGGHTS' `nve/sphere`. Turning it took a fifth of the opening pass's time (80,000
    /// free-falling spheres on one thread). Nothing else of a run changes, to the bit.
    pub fn track_sphere_orientations(&mut self, on: bool) {
        self.turn_spheres = on;
    }

    /// Keeps, from the next step on, the force of every touching sphere pair for
    /// [`World::sphere_contacts`]. Off by default: a step then writes the force records only of
    /// the pairs that straddle two blocks of spheres, and is faster for it (see `pair_pass`).
    pub fn record_contacts(&mut self, on: bool) {
        self.record_contacts = on;
    }

    /// The sphere–sphere contacts in force this step, in neighbour-list order; `None` unless
    /// [`World::record_contacts`] was on for the step.
    pub fn sphere_contacts(&self) -> Option<Vec<SphereContact>> {
        if !self.contacts_recorded {
            return None;
        }
        let contacts = self
            .neighbors
            .pairs
            .iter()
            .zip(&self.neighbors.state)
            .zip(&self.pair_out)
            .filter(|((_, st), _)| st.formed())
            .map(|((p, _), o)| SphereContact {
                spheres: [p[0] as usize, p[1] as usize],
                bodies: [self.spheres.body[p[0] as usize] as usize, self.spheres.body[p[1] as usize] as usize],
                overlap: o.overlap,
                force: o.force,
            })
            .collect();
        Some(contacts)
    }

    /// The spheres of body `b`, as a range of sphere indices.
    pub fn body_sphere_range(&self, b: usize) -> std::ops::Range<usize> {
        self.body_spheres[b] as usize..self.body_spheres[b + 1] as usize
    }

    /// Pair constants by material, checking that every pair that can meet is set.
    fn prepare(&mut self) -> Result<()> {
        let n = self.materials.len();
        self.constants = vec![None; n * n];
        let mut used: Vec<bool> = vec![false; n];
        for &m in &self.spheres.material {
            used[m as usize] = true;
        }
        let wall_mats: Vec<usize> = self.walls.iter().map(|w| w.material as usize).collect();
        for i in 0..n {
            for j in 0..n {
                let needed = used[i] && (used[j] || wall_mats.contains(&j));
                match self.materials.pair(i, j) {
                    Ok(p) => {
                        self.constants[i * n + j] =
                            Some(PairConstants::new(self.materials.material(i), self.materials.material(j), &p))
                    }
                    Err(e) if needed => return Err(e),
                    Err(_) => {}
                }
            }
        }
        if let Some(dt) = self.dt {
            self.set_time_step(dt)?;
        }
        // The skin must cover the largest JKR break-off gap, or a stretched cohesive contact could
        // leave the list while still formed; `SKIN_FRACTION` of the smallest radius otherwise.
        // Bodies added to a running world (a factory's second fill) keep the contacts already
        // made: the list is rebuilt, not reset, so their tangential springs survive.
        let r_min = self.spheres.radius.iter().copied().fold(f64::INFINITY, f64::min);
        let r_max = self.spheres.radius.iter().copied().fold(0.0, f64::max);
        let gap = self.constants.iter().flatten().map(|c| -c.breakoff_overlap(r_max)).fold(0.0, f64::max);
        let skin = (SKIN_FRACTION * r_min).max(2.5 * gap);
        if self.neighbors.skin != skin {
            self.neighbors.skin = skin;
            self.neighbors.invalidate();
        }
        // The break-off gap grows with R*^⅓: the largest sphere bounds it for every sphere.
        self.wall_range = self
            .walls
            .iter()
            .map(|w| {
                (0..n)
                    .filter(|&m| used[m])
                    .filter_map(|m| self.constants[m * n + w.material as usize])
                    .map(|c| -c.breakoff_overlap(r_max))
                    .fold(0.0, f64::max)
            })
            .collect();
        self.mark_plain_chunks();
        self.prepared = true;
        // The first step's half kick needs forces. A running world already has them from its last
        // step (a body added since carries its weight), and evaluating the contacts again would
        // advance every tangential spring a second time.
        if self.step == 0 {
            self.pair_out.clear();
            self.compute_forces(None, None);
        }
        Ok(())
    }

    /// Places the spheres at their bodies' poses; true when one has moved far enough that the
    /// neighbour list must be rebuilt (one pass for both).
    fn update_sphere_positions(&mut self) -> bool {
        let b = &self.bodies;
        let s = &mut self.spheres;
        let nl = &self.neighbors;
        let n = s.position.len();
        self.kin.resize(n, SphereKin::default());
        self.at.resize(n, SphereAt::default());
        self.arm.resize(n, Vec3::zeros());
        let (body, offset, radius, material) = (&s.body, &s.offset, &s.radius, &s.material);
        let moved = s
            .position
            .par_iter_mut()
            .zip(self.kin.par_iter_mut())
            .zip(self.at.par_iter_mut())
            .zip(self.arm.par_iter_mut())
            .enumerate()
            .map(|(k, (((x, kin), at), arm))| {
                let bi = body[k] as usize;
                let (q, c) = (&b.orientation[bi], &b.position[bi]);
                (*at, *kin, *arm) = placed(
                    q,
                    c,
                    &b.velocity[bi],
                    b.mass[bi],
                    &b.angular_velocity[bi],
                    &offset[k],
                    radius[k],
                    material[k],
                );
                *x = at.position;
                nl.moved_too_far(k, x)
            })
            .reduce(|| false, |a, c| a || c);
        self.needs_build(moved)
    }

    /// Whether the neighbour list must be built now, given whether some sphere has moved more than
    /// half the skin since the last build.
    fn needs_build(&self, moved: bool) -> bool {
        let nl = &self.neighbors;
        moved || nl.builds == 0 || self.spheres.position.len() != nl.cross_start.len().saturating_sub(1)
    }

    /// Contact forces of the current configuration into body force, torque and rolling torque;
    /// with `kick = Some(h)`, each body then gets the closing half kick of the step by `h` in the
    /// same pass (its forces are final once its gather is done).
    /// `placed` is `Some(moved)` when the spheres were already placed at their bodies' poses this
    /// step ([`World::kick_drift_place`]); `None` places them first.
    fn compute_forces(&mut self, kick: Option<f64>, placed: Option<bool>) {
        let mut t0 = Instant::now();
        let rebuilt = match placed {
            Some(moved) => self.needs_build(moved),
            None => self.update_sphere_positions(),
        };
        if rebuilt {
            let lost = self.delete_lost();
            let sorted = self.sort_due();
            if sorted {
                self.sort_spatially();
            }
            if lost || sorted {
                self.update_sphere_positions();
            }
            self.neighbors.rebuild(&self.spheres.position, &self.spheres.radius, &self.spheres.body);
            t0 = PhaseTimes::lap(&mut self.times.neighbor, t0);
        }
        let poses: Vec<Pose> = self.walls.iter().map(|w| w.motion.pose(self.time)).collect();
        let placed: Vec<crate::wall::Placed> = self.walls.iter().zip(&poses).map(|(w, p)| w.shape.placed(p)).collect();
        self.wall_far.refresh(
            rebuilt,
            self.neighbors.reference(),
            &self.spheres.radius,
            self.neighbors.skin,
            &poses,
            &placed,
            &self.wall_range,
        );
        t0 = PhaseTimes::lap(&mut self.times.other, t0);
        let dt = self.time_step();
        let nmat = self.materials.len();
        PairPass {
            kin: &self.kin,
            at: &self.at,
            arm: &self.arm,
            constants: &self.constants,
            nmat,
            dt,
            limit: self.overlap_limit,
            alarm: &self.alarm,
            record_all: self.record_contacts,
        }
        .run(&mut self.neighbors, &mut self.pair_out, &mut self.cross_out, &mut self.sphere_sum);
        self.contacts_recorded = self.record_contacts;
        t0 = PhaseTimes::lap(&mut self.times.pairs, t0);
        // Asked again, not passed on from the opening pass: a sort since then reordered the bodies
        // and made their factors stale.
        let rates = match kick {
            Some(h) => self.kick_rates.get(h, &self.bodies, BODY_CHUNK).0,
            None => &[],
        };
        let bd = &mut self.bodies;
        let plain_chunks = &self.plain_chunks;
        let gather = Gather {
            gravity: self.gravity,
            kick,
            dt,
            spheres: &self.spheres,
            arm: &self.arm,
            sums: &self.sphere_sum,
            cross_out: self.cross_out.records(),
            neighbors: &self.neighbors,
            constants: &self.constants,
            nmat,
            walls: &self.walls,
            poses: &poses,
            placed: &placed,
            wall_far: &self.wall_far,
            wall_range: &self.wall_range,
            body_spheres: &self.body_spheres,
            alarm: &self.alarm,
            position: &bd.position,
            orientation: &bd.orientation,
            mass: &bd.mass,
            inertia: &bd.inertia,
            rates,
        };
        self.wall_push.resize(bd.force.len().div_ceil(BODY_CHUNK), Vec::new());
        // In chunks of bodies with a plain loop inside: zipping a dozen per-body iterators costs
        // more than the bookkeeping of a body without contacts.
        let chunks: Vec<_> = bd
            .force
            .chunks_mut(BODY_CHUNK)
            .zip(bd.torque.chunks_mut(BODY_CHUNK))
            .zip(bd.rolling_torque.chunks_mut(BODY_CHUNK))
            .zip(self.wall_contacts.chunks_mut(BODY_CHUNK))
            .zip(self.wall_push.iter_mut())
            .zip(bd.velocity.chunks_mut(BODY_CHUNK))
            .zip(bd.angular_momentum.chunks_mut(BODY_CHUNK))
            .zip(bd.angular_velocity.chunks_mut(BODY_CHUNK))
            .enumerate()
            .collect();
        for_each_task(
            chunks,
            || (),
            |_, (chunk, (((((((forces, torques), rolls), contacts), push), vels), moms), omegas))| {
                gather.chunk(BodyChunk {
                    base: chunk * BODY_CHUNK,
                    plain: plain_chunks.get(chunk).copied().unwrap_or(false),
                    forces,
                    torques,
                    rolls,
                    contacts,
                    push,
                    vels,
                    moms,
                    omegas,
                })
            },
        );

        t0 = PhaseTimes::lap(&mut self.times.bodies, t0);
        self.wall_force.iter_mut().for_each(|f| *f = Vec3::zeros());
        self.wall_torque.iter_mut().for_each(|t| *t = Vec3::zeros());
        for push in &self.wall_push {
            for p in push {
                let w = p.wall as usize;
                let pivot = poses[w].pivot + poses[w].translation;
                self.wall_force[w] -= p.force;
                self.wall_torque[w] -= (p.point - pivot).cross(&p.force);
            }
        }
        PhaseTimes::lap(&mut self.times.other, t0);
    }

    /// The opening half kick of a step (velocities and angular momenta by `h` times the current
    /// forces, see [`half_kick`]), the drift of positions and orientations by `dt` at the new
    /// velocities, and the placing of each body's spheres at its new pose, in one pass over the
    /// bodies: their state is read once a step here instead of twice (the pair pass's packed
    /// records are filled while it is in registers). True when some sphere has moved more than
    /// half the skin since the last list build.
    fn kick_drift_place(&mut self, h: f64, dt: f64) -> bool {
        let (rates, isotropic_chunks) = self.kick_rates.get(h, &self.bodies, BODY_CHUNK);
        let alarm = &self.alarm;
        let nl = &self.neighbors;
        let bs = &self.body_spheres;
        let plain_chunks = &self.plain_chunks;
        let sp = &mut self.spheres;
        let (sbody, offset, radius, material) = (&sp.body, &sp.offset, &sp.radius, &sp.material);
        debug_assert!(sbody.len() == sp.position.len());
        self.kin.resize(sp.position.len(), SphereKin::default());
        self.at.resize(sp.position.len(), SphereAt::default());
        self.arm.resize(sp.position.len(), Vec3::zeros());
        let b = &mut self.bodies;
        let n = b.len();
        // Each chunk of bodies with its spheres (contiguous, as the bodies are).
        let mut spheres = Vec::with_capacity(n.div_ceil(BODY_CHUNK));
        let (mut xs, mut ks, mut ats, mut arms) =
            (&mut sp.position[..], &mut self.kin[..], &mut self.at[..], &mut self.arm[..]);
        for c in 0..n.div_ceil(BODY_CHUNK) {
            let (lo, hi) = (bs[c * BODY_CHUNK] as usize, bs[((c + 1) * BODY_CHUNK).min(n)] as usize);
            let (x_c, x_r) = std::mem::take(&mut xs).split_at_mut(hi - lo);
            let (k_c, k_r) = std::mem::take(&mut ks).split_at_mut(hi - lo);
            let (a_c, a_r) = std::mem::take(&mut ats).split_at_mut(hi - lo);
            let (arm_c, arm_r) = std::mem::take(&mut arms).split_at_mut(hi - lo);
            (xs, ks, ats, arms) = (x_r, k_r, a_r, arm_r);
            spheres.push(Placing { lo, position: x_c, kin: k_c, at: a_c, arm: arm_c });
        }
        let pass = OpeningPass {
            h,
            dt,
            force: &b.force,
            torque: &b.torque,
            roll: &b.rolling_torque,
            mass: &b.mass,
            inertia: &b.inertia,
            rates,
            body_spheres: bs,
            sphere_body: sbody,
            offset,
            radius,
            material,
            neighbors: nl,
            turn_spheres: self.turn_spheres,
            alarm,
        };
        let chunks: Vec<_> = b
            .velocity
            .chunks_mut(BODY_CHUNK)
            .zip(b.angular_momentum.chunks_mut(BODY_CHUNK))
            .zip(b.angular_velocity.chunks_mut(BODY_CHUNK))
            .zip(b.orientation.chunks_mut(BODY_CHUNK))
            .zip(b.position.chunks_mut(BODY_CHUNK))
            .zip(spheres)
            .enumerate()
            .collect();
        let moved = AtomicBool::new(false);
        for_each_task(
            chunks,
            || (),
            |_, (c, (((((velocity, momentum), omega), orientation), position), spheres))| {
                let far = pass.chunk(Chunk {
                    base: c * BODY_CHUNK,
                    plain: plain_chunks.get(c).copied().unwrap_or(false),
                    isotropic: isotropic_chunks[c],
                    velocity,
                    momentum,
                    omega,
                    orientation,
                    position,
                    spheres,
                });
                if far {
                    moved.store(true, Ordering::Relaxed);
                }
            },
        );
        moved.into_inner()
    }

    /// The first body whose state is not finite, or whose spheres overlap by more than half the
    /// smaller radius.
    fn divergence(&self) -> Option<(usize, String)> {
        // The kicks and the pair pass raise the alarm; only then is the state scanned, in order.
        if !self.alarm.load(Ordering::Relaxed) {
            return None;
        }
        let b = &self.bodies;
        if let Some(i) = (0..b.len()).into_par_iter().find_first(|&i| {
            !(b.position[i].iter().all(|v| v.is_finite())
                && b.velocity[i].iter().all(|v| v.is_finite())
                && b.angular_velocity[i].iter().all(|v| v.is_finite()))
        }) {
            return Some((i, "non-finite position or velocity".into()));
        }
        let s = &self.spheres;
        let pairs = &self.neighbors.pairs;
        if let Some(k) = (0..pairs.len()).into_par_iter().find_first(|&k| {
            let [i, j] = pairs[k];
            self.neighbors.state[k].formed()
                && self.pair_overlap(k) > self.overlap_limit * s.radius[i as usize].min(s.radius[j as usize])
        }) {
            let [i, j] = pairs[k];
            return Some((
                s.body[i as usize] as usize,
                format!(
                    "overlap {:.3e} m with body {} exceeds {} of the smaller radius (time step too large or particles created overlapping)",
                    self.pair_overlap(k),
                    s.body[j as usize],
                    self.overlap_limit
                ),
            ));
        }
        None
    }

    /// The overlap of listed pair `k` at the spheres' current positions, m: after a step, the
    /// overlap its force was computed at (the same expression as the pair pass's).
    fn pair_overlap(&self, k: usize) -> f64 {
        let [i, j] = self.neighbors.pairs[k].map(|v| v as usize);
        let s = &self.spheres;
        s.radius[i] + s.radius[j] - (s.position[i] - s.position[j]).norm_squared().sqrt()
    }

    /// Advances one step. `Err` carries the outcome when the step diverged.
    pub fn step(&mut self) -> std::result::Result<(), RunOutcome> {
        if !self.prepared {
            self.prepare().map_err(|e| RunOutcome::Diverged {
                at_step: self.step,
                particle: 0,
                reason: e.to_string(),
            })?;
        }
        let dt = self.time_step();
        let t0 = Instant::now();
        let moved = self.kick_drift_place(0.5 * dt, dt);
        PhaseTimes::lap(&mut self.times.integrate, t0);
        self.time += dt;
        self.step += 1;
        self.compute_forces(Some(0.5 * dt), Some(moved));
        let t0 = Instant::now();
        let diverged = self.divergence();
        PhaseTimes::lap(&mut self.times.other, t0);
        match diverged {
            Some((particle, reason)) => Err(RunOutcome::Diverged { at_step: self.step, particle, reason }),
            None => Ok(()),
        }
    }

    /// Checks the set-up (pair tables, time step) before running, so errors surface as errors.
    pub fn validate(&mut self) -> Result<()> {
        self.prepare()
    }

    /// Runs until simulated time `until`, or until `stop` returns true (checked every step).
    /// The pool's other threads poll for the steps' work meanwhile ([`crate::keep_awake`]).
    pub fn run_until(&mut self, until: f64, mut stop: impl FnMut(&World) -> bool) -> RunOutcome {
        let start = self.step;
        crate::keep_awake(|| {
            while self.time + 0.5 * self.time_step() < until {
                if let Err(out) = self.step() {
                    return out;
                }
                if stop(self) {
                    break;
                }
            }
            RunOutcome::Finished { steps: self.step - start }
        })
    }

    /// Kinetic energy of all bodies, J.
    pub fn kinetic_energy(&self) -> f64 {
        self.bodies.kinetic_energy()
    }

    /// Gravitational potential energy relative to the origin, J.
    pub fn potential_energy(&self) -> f64 {
        (0..self.bodies.len()).map(|i| -self.bodies.mass[i] * self.gravity.dot(&self.bodies.position[i])).sum()
    }

    /// Elastic energy stored in Hertzian normal overlaps, (8/15)E*√R*·δ^{5/2} per contact, J
    /// (cohesive and tangential energies are not included).
    pub fn elastic_energy(&self) -> f64 {
        let nmat = self.materials.len();
        let s = &self.spheres;
        let mut e = 0.0;
        for (k, p) in self.neighbors.pairs.iter().enumerate() {
            let (i, j) = (p[0] as usize, p[1] as usize);
            let d = if self.neighbors.state[k].formed() { self.pair_overlap(k) } else { 0.0 };
            if d > 0.0
                && let Some(c) = self.constants[s.material[i] as usize * nmat + s.material[j] as usize]
            {
                let r = s.radius[i] * s.radius[j] / (s.radius[i] + s.radius[j]);
                e += 8.0 / 15.0 * c.e_star * r.sqrt() * d.powf(2.5);
            }
        }
        for wall in &self.walls {
            let pose = wall.motion.pose(self.time);
            for i in 0..s.len() {
                if let Some(h) = wall.shape.hit(&pose, &s.position[i], s.radius[i], 0.0)
                    && let Some(c) = self.constants[s.material[i] as usize * nmat + wall.material as usize]
                {
                    e += 8.0 / 15.0 * c.e_star * s.radius[i].sqrt() * h.overlap.max(0.0).powf(2.5);
                }
            }
        }
        e
    }
}
