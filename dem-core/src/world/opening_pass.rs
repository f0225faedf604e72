//! The opening pass of a step over the bodies: the half kick with the last step's forces, the
//! drift of positions and orientations, and the placing of each body's spheres at its new pose
//! (with the pair pass's packed records), chunk by chunk.
//!
//! A chunk of plain spheres (one sphere each, at the centre of mass, with isotropic inertia) runs
//! a loop that reads no offsets and no sphere ranges, and turns no orientations unless asked
//! ([`super::World::track_sphere_orientations`]); a chunk of other isotropic bodies one whose
//! clump kick stays behind a call, and a chunk with clumps one with that kick inlined. Inlined in
//! one loop for both, the clump code made the spheres' kicks slower (4 % of a bench step); behind
//! a call, it made the clumps' slower (the quick repose trial took 7 % more time). The loops do
//! the operations they share in the same order.

use super::isa::v3_twin;
use super::kick_rate::KickRate;
use super::{SphereAt, SphereKin, half_kick, inverse_norm, placed};
use crate::math::{Quat, Vec3};
use crate::neighbor::NeighborList;
use crate::particle::Bodies;
use crate::prefetch::prefetch;
use std::sync::atomic::{AtomicBool, Ordering};

/// How many spheres ahead the pass asks for the lines it will write: enough to cover a load from
/// memory behind the bodies in between, few enough that the lines are still in the cache.
pub(super) const WRITE_AHEAD: usize = 8;

/// What the pass reads, for every body and sphere.
pub(super) struct OpeningPass<'a> {
    /// The half kick's time, s.
    pub h: f64,
    /// The drift's time step, s.
    pub dt: f64,
    /// The bodies' forces (N), torques (N·m), rolling-torque magnitudes (N·m), masses (kg) and
    /// principal moments (kg·m²).
    pub force: &'a [Vec3],
    pub torque: &'a [Vec3],
    pub roll: &'a [f64],
    pub mass: &'a [f64],
    pub inertia: &'a [Vec3],
    /// The bodies' half-kick factors for `h`.
    pub rates: &'a [KickRate],
    /// First sphere of each body, length bodies + 1.
    pub body_spheres: &'a [u32],
    /// The spheres' bodies, offsets in the body frame (m), radii (m) and materials.
    pub sphere_body: &'a [u32],
    pub offset: &'a [Vec3],
    pub radius: &'a [f64],
    pub material: &'a [u16],
    /// Says whether a sphere has moved too far since the last list build.
    pub neighbors: &'a NeighborList,
    /// Whether plain spheres' orientations are turned.
    pub turn_spheres: bool,
    /// Raised when a new velocity is not finite.
    pub alarm: &'a AtomicBool,
}

/// One chunk of bodies, from body `base`, and their spheres, from sphere `lo`.
pub(super) struct Chunk<'a> {
    pub base: usize,
    /// Every body of the chunk is one sphere at its centre of mass.
    pub plain: bool,
    /// Every body of the chunk has equal principal moments.
    pub isotropic: bool,
    pub velocity: &'a mut [Vec3],
    pub momentum: &'a mut [Vec3],
    pub omega: &'a mut [Vec3],
    pub orientation: &'a mut [Quat],
    pub position: &'a mut [Vec3],
    pub spheres: Placing<'a>,
}

/// Where one chunk's spheres go, from sphere `lo`: their positions, the pair pass's records and
/// centres, and their arms (written only in a chunk that is not plain).
pub(super) struct Placing<'a> {
    pub lo: usize,
    pub position: &'a mut [Vec3],
    pub kin: &'a mut [SphereKin],
    pub at: &'a mut [SphereAt],
    pub arm: &'a mut [Vec3],
}

impl OpeningPass<'_> {
    v3_twin!(
        /// Kicks, drifts and places one chunk; true when some sphere has moved more than half
        /// the skin since the last list build.
        pub chunk,
        chunk_v3,
        spheres_or_clumps,
        (c: Chunk<'_>) -> bool
    );

    /// [`OpeningPass::chunk`], for either build.
    #[inline(always)]
    fn spheres_or_clumps(&self, c: Chunk) -> bool {
        if c.isotropic {
            if c.plain { self.run::<false, true>(c) } else { self.run::<false, false>(c) }
        } else {
            self.with_clumps(c)
        }
    }

    v3_twin!(
        /// [`OpeningPass::run`] with the clump kick inlined, in a function of its own.
        #[inline(never)]
        with_clumps,
        with_clumps_v3,
        run_clumps,
        (c: Chunk<'_>) -> bool
    );

    /// [`OpeningPass::run`] with the clump kick inlined, for either build.
    #[inline(always)]
    fn run_clumps(&self, c: Chunk) -> bool {
        self.run::<true, false>(c)
    }

    /// The chunk's bodies in order, each kicked, drifted and placed (`INLINE_SPIN` as in
    /// [`half_kick`]; `PLAIN`: every body is a plain sphere with isotropic inertia).
    #[inline(always)]
    fn run<const INLINE_SPIN: bool, const PLAIN: bool>(&self, c: Chunk) -> bool {
        let mut moved = false;
        let Chunk { base, velocity, momentum, omega, orientation, position, spheres: mut placing, .. } = c;
        let lo = placing.lo;
        for k in 0..velocity.len() {
            let bi = base + k;
            // A plain chunk's body k has sphere lo + k.
            let spheres = if PLAIN {
                lo + k..lo + k + 1
            } else {
                self.body_spheres[bi] as usize..self.body_spheres[bi + 1] as usize
            };
            // The spheres' records and positions are only written here, so their lines would
            // come into the cache when the store reaches it, and every later store, and any load
            // that waits on one, would queue behind it. Asked for a few bodies ahead, they are
            // there when written.
            let ahead = spheres.start - lo + WRITE_AHEAD;
            if ahead < placing.kin.len() {
                prefetch(&placing.kin[ahead]);
                prefetch(&placing.position[ahead]);
                prefetch(&placing.at[ahead]);
            }
            let (v, l, w, q, x) =
                (&mut velocity[k], &mut momentum[k], &mut omega[k], &mut orientation[k], &mut position[k]);
            moved |= self.body::<INLINE_SPIN, PLAIN>(bi, v, l, w, q, x, spheres, &mut placing);
        }
        moved
    }

    /// One body kicked, drifted and placed. Its state comes in as references of its own, which
    /// the compiler knows no other store can touch. Read from the chunk's slices, the new spin was
    /// loaded again for the spheres' records after it had been stored in halves, which the store
    /// buffer cannot forward: the load waited for every older store to reach the cache. Measured
    /// at 80,000 spheres on 2 threads, that load held 37 % of the pass's samples, 21 % with the
    /// write-ahead alone and 10–15 % with both (the compiler still reloads the spin, but the
    /// stores ahead of it are now quick).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn body<const INLINE_SPIN: bool, const PLAIN: bool>(
        &self,
        bi: usize,
        v: &mut Vec3,
        l: &mut Vec3,
        w: &mut Vec3,
        q: &mut Quat,
        x: &mut Vec3,
        spheres: std::ops::Range<usize>,
        placing: &mut Placing<'_>,
    ) -> bool {
        let (h, dt) = (self.h, self.dt);
        let (m, inertia, rate) = (self.mass[bi], &self.inertia[bi], self.rates[bi]);
        if !half_kick::<INLINE_SPIN>(h, v, l, w, q, &self.force[bi], &self.torque[bi], self.roll[bi], rate, inertia) {
            self.alarm.store(true, Ordering::Relaxed);
        }
        *x += *v * dt;
        // Nothing of a plain sphere with isotropic inertia depends on its orientation: turning it
        // took a fifth of the pass (at 80,000 free-falling spheres on one thread).
        if !PLAIN || self.turn_spheres {
            // q̇ = ½(0, ω)⊗q, one step and renormalised: no trigonometry per body and step.
            let hq = 0.5 * dt;
            let qi = q.into_inner();
            let dq = nalgebra::Quaternion::new(0.0, w.x * hq, w.y * hq, w.z * hq) * qi;
            let qn = qi + dq;
            *q = Quat::new_unchecked(qn * inverse_norm(qn.norm_squared()));
        }
        // An isotropic body's ω = L/I does not depend on its orientation: the kick has
        // already set it.
        if !PLAIN && !rate.isotropic() {
            *w = Bodies::omega_from_momentum(q, inertia, l);
        }
        let mut moved = false;
        let zero = Vec3::zeros();
        for s in spheres {
            debug_assert_eq!(self.sphere_body[s] as usize, bi);
            let offset = if PLAIN { &zero } else { &self.offset[s] };
            debug_assert!(!PLAIN || self.offset[s] == Vec3::zeros());
            let (a, k, r) = placed(q, x, v, m, w, offset, self.radius[s], self.material[s]);
            let at = s - placing.lo;
            placing.position[at] = a.position;
            moved |= self.neighbors.moved_too_far(s, &a.position);
            placing.at[at] = a;
            placing.kin[at] = k;
            if !PLAIN {
                placing.arm[at] = r;
            }
        }
        moved
    }
}
