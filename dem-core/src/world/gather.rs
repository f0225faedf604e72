//! The gather: each body's contact forces summed and its closing half kick, in one pass over the
//! bodies.
//!
//! Per body, sphere by sphere: the sphere's pair sums (its in-block pairs, then its straddling
//! pairs, each in list order), then walls in wall order. Wall contacts are kept per body, so each
//! body's gather owns its state, and the order of every sum depends on the sphere count alone.
//!
//! A straddling pair's record ([`CrossOut`]) holds the torque and rolling torque its second sphere
//! gets, which the contact batch computes for both ends anyway, so the gather only adds them up.
//! It used to derive them from the record's normal and overlap: a cross product per pair, and a
//! square root for a clump's arm. Measured on the peer benchmark at 5,000 spheres on one thread,
//! four runs in alternation: 1.1–7.6 % faster in all, with the gather's time 6 % less against
//! the opening pass's. The same bits: the batch's test checks both ends' torques against the
//! one-pair code.

use super::cross_out::CrossOut;
use super::isa::v3_twin;
use super::kick_rate::KickRate;
use super::opening_pass::WRITE_AHEAD;
use super::pair_pass::SphereSum;
use super::{WallContact, WallPush, half_kick};
use crate::contact::{ContactInput, ContactState, PairConstants, contact_force, rolling};
use crate::math::{Quat, Vec3};
use crate::neighbor::NeighborList;
use crate::particle::Spheres;
use crate::prefetch::prefetch;
use crate::wall::{FarMarks, Placed, Pose, Wall, WallHit};
use std::sync::atomic::{AtomicBool, Ordering};

/// What the gather reads.
pub(super) struct Gather<'a> {
    /// Gravity, m/s².
    pub gravity: Vec3,
    /// The closing half kick's time, s, if the bodies get it.
    pub kick: Option<f64>,
    /// Time step, s.
    pub dt: f64,
    pub spheres: &'a Spheres,
    /// Each sphere's arm (centre less its body's centre of mass, m), for the spheres that are
    /// not plain.
    pub arm: &'a [Vec3],
    /// Each sphere's in-block pair sums.
    pub sums: &'a [SphereSum],
    /// The straddling pairs' records, in the order of the neighbour list's `cross` (zero for the
    /// pairs whose contact has not formed).
    pub cross_out: &'a [CrossOut],
    pub neighbors: &'a NeighborList,
    /// Pair constants, n×n by material.
    pub constants: &'a [Option<PairConstants>],
    /// Number of materials.
    pub nmat: usize,
    pub walls: &'a [Wall],
    /// Each wall's pose and placed shape this step.
    pub poses: &'a [Pose],
    pub placed: &'a [Placed],
    /// Spheres too far from a wall to be tested against it this step.
    pub wall_far: &'a FarMarks,
    /// Each wall's detection range, m.
    pub wall_range: &'a [f64],
    /// First sphere of each body, length bodies + 1.
    pub body_spheres: &'a [u32],
    /// Raised when a body's new velocities are not finite.
    pub alarm: &'a AtomicBool,
    /// The bodies' positions (m), orientations, masses (kg) and principal moments (kg·m²).
    pub position: &'a [Vec3],
    pub orientation: &'a [Quat],
    pub mass: &'a [f64],
    pub inertia: &'a [Vec3],
    /// The bodies' half-kick factors for `kick` (empty without it).
    pub rates: &'a [KickRate],
}

/// One chunk of bodies, from body `base`: what the gather writes.
pub(super) struct BodyChunk<'a> {
    pub base: usize,
    /// Every body of the chunk is one sphere at its centre of mass.
    pub plain: bool,
    /// Force (N), torque (N·m) and rolling-torque magnitude (N·m) of each body.
    pub forces: &'a mut [Vec3],
    pub torques: &'a mut [Vec3],
    pub rolls: &'a mut [f64],
    /// Each body's wall contacts, and the chunk's wall forces this step.
    pub contacts: &'a mut [Vec<WallContact>],
    pub push: &'a mut Vec<WallPush>,
    /// Velocity (m/s), angular momentum (kg·m²/s) and angular velocity (rad/s) of each body.
    pub vels: &'a mut [Vec3],
    pub moms: &'a mut [Vec3],
    pub omegas: &'a mut [Vec3],
}

impl Gather<'_> {
    v3_twin!(
        /// Gathers and kicks one chunk of bodies.
        pub chunk,
        chunk_v3,
        chunk_any,
        (c: BodyChunk<'_>)
    );

    /// [`Gather::chunk`], for either build.
    #[inline(always)]
    fn chunk_any(&self, c: BodyChunk<'_>) {
        let BodyChunk {
            base,
            plain: plain_chunk,
            forces,
            torques,
            rolls,
            contacts: contacts_,
            push,
            vels,
            moms,
            omegas,
        } = c;
        let Gather {
            gravity: g,
            kick,
            dt,
            spheres,
            arm,
            sums,
            cross_out,
            neighbors: nl,
            constants,
            nmat,
            walls,
            poses,
            placed,
            wall_far,
            wall_range,
            body_spheres: bs,
            alarm,
            position: bpos,
            orientation: bq,
            mass: bmass,
            inertia: binertia,
            rates,
        } = *self;
        let all_far = FarMarks::all_far_mask(walls.len());
        push.clear();
        let lo = bs[base] as usize;
        for k in 0..forces.len() {
            let b = base + k;
            // A plain chunk's body k has sphere lo + k.
            let range = if plain_chunk { lo + k..lo + k + 1 } else { bs[b] as usize..bs[b + 1] as usize };
            // Only written here: asked for ahead, as in the opening pass.
            if k + WRITE_AHEAD < forces.len() {
                prefetch(&forces[k + WRITE_AHEAD]);
                prefetch(&torques[k + WRITE_AHEAD]);
                prefetch(&rolls[k + WRITE_AHEAD]);
            }
            let (force, torque, roll) = (&mut forces[k], &mut torques[k], &mut rolls[k]);
            let contacts = &mut contacts_[k];
            let (vel, mom, omega) = (&mut vels[k], &mut moms[k], &mut omegas[k]);
            let (pos, q, mass, inertia) = (&bpos[b], &bq[b], &bmass[b], &binertia[b]);
            let (mut f, mut t, mut r) = (g * *mass, Vec3::zeros(), 0.0);
            for c in contacts.iter_mut() {
                c.seen = false;
            }
            for s in range {
                // This sphere's in-block sums, then its straddling pairs in list order. It
                // is their second sphere: its force is −F, and the records hold its torques.
                let sum = &sums[s];
                let (mut fs, mut ts, mut rs) = (sum.force, sum.torque, sum.roll);
                // A plain sphere's arm is zero, and is not read.
                let plain = plain_chunk || spheres.offset[s] == Vec3::zeros();
                let offset = if plain { Vec3::zeros() } else { arm[s] };
                let slots = nl.cross_start[s] as usize..nl.cross_start[s + 1] as usize;
                // A pair that does not touch has a zero record ([`super::cross_out::CrossOuts`]).
                for o in &cross_out[slots] {
                    let (force, torque, roll) = o.get();
                    fs -= force;
                    ts -= torque;
                    rs += roll;
                }
                f += fs;
                t += if plain { ts } else { offset.cross(&fs) + ts };
                r += rs;
                // Far from every wall, the sphere's position, radius and material are not read:
                // most spheres of a pile touch no wall, and the gather then reads fewer
                // streams of memory.
                let far = wall_far.far(s);
                if all_far.is_some_and(|m| far & m == m) {
                    continue;
                }
                // Read in place: copied to a local, the position went to the stack in one
                // split of its three numbers and came back in another, which the store
                // buffer cannot forward (measured at 80,000 spheres on 2 threads: 38 % of
                // the gather's samples sat on that reload).
                let x = &spheres.position[s];
                let (rad, mat) = (spheres.radius[s], spheres.material[s] as usize);
                for (w, wall) in walls.iter().enumerate() {
                    if FarMarks::skips(far, w) {
                        continue; // cannot reach it before the marks are next made
                    }
                    let Some(c) = &constants[mat * nmat + wall.material as usize] else { continue };
                    let mut mesh_hits = Vec::new();
                    let single;
                    let hits: &[WallHit] = if let Placed::Mesh(..) = placed[w] {
                        placed[w].hits(x, rad, wall_range[w], &mut mesh_hits);
                        &mesh_hits
                    } else {
                        single = placed[w].hit(x, rad, wall_range[w]);
                        if single.is_none() && contacts.is_empty() {
                            continue; // nothing to keep and nothing touching
                        }
                        single.as_slice()
                    };
                    for hit in hits {
                        let found = contacts
                            .iter()
                            .position(|k| k.sphere == s as u32 && k.wall == w as u16 && k.key == hit.key);
                        let idx = match found {
                            Some(i) => i,
                            // A sphere rolling from one triangle of a mesh onto the next keeps
                            // its contact: an unclaimed contact of this sphere with this wall
                            // from the last step is handed over, tangential history and all, so
                            // a triangulated plane behaves as the analytic one.
                            None if let Some(i) = contacts.iter().position(|k| {
                                k.sphere == s as u32 && k.wall == w as u16 && !k.seen && k.state.formed()
                            }) =>
                            {
                                contacts[i].key = hit.key;
                                i
                            }
                            None => {
                                if hit.overlap < 0.0 {
                                    continue; // not touching and no contact to keep
                                }
                                contacts.push(WallContact {
                                    sphere: s as u32,
                                    wall: w as u16,
                                    key: hit.key,
                                    state: ContactState::default(),
                                    seen: false,
                                });
                                contacts.len() - 1
                            }
                        };
                        let arm = hit.point - pos;
                        let v = *vel + omega.cross(&arm) - poses[w].velocity_at(&hit.point);
                        let inp = ContactInput {
                            overlap: hit.overlap,
                            normal: hit.normal,
                            relative_velocity: v,
                            r_star: rad,
                            m_star: *mass,
                            dt,
                        };
                        let entry = &mut contacts[idx];
                        entry.seen = true;
                        if let Some(cf) = contact_force(c, &inp, &mut entry.state) {
                            f += cf.force;
                            t += arm.cross(&cf.force);
                            r += rolling::torque_magnitude(c.rolling_friction, cf.elastic_normal_force, arm.norm());
                            push.push(WallPush { wall: w as u16, force: cf.force, point: hit.point });
                        }
                    }
                }
            }
            // Only where there is something to drop: `retain` writes the length even of an
            // empty list, and so the line of every body's list would be written back.
            if !contacts.is_empty() {
                contacts.retain(|c| c.seen && c.state.formed());
            }
            *force = f;
            *torque = t;
            *roll = r;
            if let Some(h) = kick
                && !half_kick::<true>(h, vel, mom, omega, q, &f, &t, r, rates[b], inertia)
            {
                alarm.store(true, Ordering::Relaxed);
            }
        }
    }
}
