//! A batch of sphere pairs that may touch, laid out field by field, whose geometry, contact law
//! and torques run as one loop that the compiler vectorises: eight pairs side by side in the lanes
//! of an AVX-512 register or four in an AVX2 one (the widest the machine has), two with SSE2.
//!
//! The pair pass reads each pair's two spheres and pushes those it cannot rule out; a full batch
//! is evaluated at once, and the pass then adds the results to the spheres' sums in push order,
//! which is list order. One contact's work is a long chain of dependent operations that hardly
//! overlaps the next contact's when the pairs are taken one at a time (see
//! [`crate::contact::lanes`]); side by side in lanes the chains run together. Every lane does the
//! same operations in the same order as the one-pair code it replaced, so a run gives the same
//! bits as before, at any vector width. A pair that the branch-free law does not take (a contact
//! that forms, breaks or starts its JKR solve cold) is evaluated by [`contact_force`] when its
//! result is read.

use super::{SphereAt, SphereKin};
use crate::contact::lanes::{self, LaneInput, cross, dot, each, pick};
use crate::contact::{ContactInput, ContactState, PairConstants, contact_force};
use crate::math::Vec3;

/// Pairs per batch: enough to fill the lanes many times over, few enough that the batch (about
/// 23 kB) stays in the first-level cache beside the spheres it was read from.
pub(super) const BATCH: usize = 64;

/// The geometry of one pair at this step.
#[derive(Clone, Copy)]
struct Geometry {
    overlap: f64,
    /// Unit normal from the second sphere to the first.
    n: [f64; 3],
    /// Each centre's distance to the contact point, along ∓n, m.
    li: f64,
    lj: f64,
    /// Arms from the bodies' centres of mass to the contact point, m.
    ai: [f64; 3],
    aj: [f64; 3],
    /// The spheres are plain (offset zero from their bodies' centres of mass).
    plain_i: bool,
    plain_j: bool,
    /// Velocity of the first relative to the second at the contact point, m/s.
    v: [f64; 3],
    r_star: f64,
    m_star: f64,
    /// The overlap is beyond the pass's limit.
    alarm: bool,
}

/// What a contact's force adds to its spheres' sums besides the force.
#[derive(Clone, Copy)]
struct Moments {
    /// l·(n × F) for each end (both subtract it), N·m.
    ti: [f64; 3],
    tj: [f64; 3],
    /// μr·|Fₙ,elastic| times each end's arm length, N·m.
    roll_i: f64,
    roll_j: f64,
}

/// A batch of pairs: their spheres' records as pushed, then the results.
pub(super) struct PairBatch {
    len: usize,
    /// Some sphere of the batch's pairs is part of a clump (its offset is not zero): only then
    /// are the arms' lengths square roots to take.
    clumped: bool,
    /// The pair of each slot, an index into the block's pairs.
    pair: [u32; BATCH],
    d: [[f64; BATCH]; 3],
    ri: [f64; BATCH],
    rj: [f64; BATCH],
    mi: [f64; BATCH],
    mj: [f64; BATCH],
    vi: [[f64; BATCH]; 3],
    vj: [[f64; BATCH]; 3],
    wi: [[f64; BATCH]; 3],
    wj: [[f64; BATCH]; 3],
    oi: [[f64; BATCH]; 3],
    oj: [[f64; BATCH]; 3],
    /// The tangential spring: the state's as pushed, then the new one.
    t: [[f64; BATCH]; 3],
    warm: [f64; BATCH],
    breakoff: [f64; BATCH],
    // Results.
    ok: [bool; BATCH],
    alarm: [bool; BATCH],
    force: [[f64; BATCH]; 3],
    ti: [[f64; BATCH]; 3],
    tj: [[f64; BATCH]; 3],
    roll_i: [f64; BATCH],
    roll_j: [f64; BATCH],
    overlap: [f64; BATCH],
    root: [f64; BATCH],
}

/// The vector widths the batch loop is compiled for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Width {
    /// Eight pairs side by side in an AVX-512 register. The loop is bound by its divisions and
    /// square roots, which take twice as long on eight lanes as on four, but the rest of it runs
    /// at twice the rate (measured: the peer benchmark at 5,000 spheres on one thread ran at
    /// 6.32 M particle-steps/s against 5.90 M with AVX2, three runs each in alternation).
    Avx512,
    /// Four in an AVX2 register.
    Avx2,
    /// The target's baseline: two with SSE2 on x86-64.
    Base,
}

impl Width {
    /// Whether this machine runs the width.
    fn runs_here(self) -> bool {
        match self {
            #[cfg(target_arch = "x86_64")]
            Width::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(target_arch = "x86_64")]
            Width::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(not(target_arch = "x86_64"))]
            Width::Avx512 | Width::Avx2 => false,
            Width::Base => true,
        }
    }

    /// The widest this machine runs.
    fn widest() -> Width {
        [Width::Avx512, Width::Avx2].into_iter().find(|w| w.runs_here()).unwrap_or(Width::Base)
    }
}

/// One sphere of a pair as the batch reads it: where it is, its record, and its arm (m; zero for
/// a plain sphere).
pub(super) type Sphere<'a> = (&'a SphereAt, &'a SphereKin, &'a Vec3);

/// One slot's result, as the pass adds it up.
pub(super) struct PairResult {
    /// Force on the first sphere, N.
    pub force: Vec3,
    /// Subtracted from each end's torque sum, N·m.
    pub ti: Vec3,
    pub tj: Vec3,
    /// Added to each end's rolling-torque sum, N·m.
    pub roll_i: f64,
    pub roll_j: f64,
    /// Overlap, m.
    pub overlap: f64,
}

fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

impl PairBatch {
    /// An empty batch, on the heap (it is 23 kB).
    pub fn boxed() -> Box<Self> {
        let z = [0.0; BATCH];
        let z3 = [z; 3];
        Box::new(PairBatch {
            len: 0,
            clumped: false,
            pair: [0; BATCH],
            d: z3,
            ri: z,
            rj: z,
            mi: z,
            mj: z,
            vi: z3,
            vj: z3,
            wi: z3,
            wj: z3,
            oi: z3,
            oj: z3,
            t: z3,
            warm: z,
            breakoff: z,
            ok: [false; BATCH],
            alarm: [false; BATCH],
            force: z3,
            ti: z3,
            tj: z3,
            roll_i: z,
            roll_j: z,
            overlap: z,
            root: z,
        })
    }

    /// Pairs in the batch.
    pub fn len(&self) -> usize {
        self.len
    }

    /// The batch is empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The batch is full: evaluate and read it before the next push.
    pub fn is_full(&self) -> bool {
        self.len == BATCH
    }

    /// The pair of slot `k`, an index into the block's pairs.
    pub fn pair(&self, k: usize) -> usize {
        self.pair[k] as usize
    }

    /// Empties the batch.
    pub fn clear(&mut self) {
        self.len = 0;
        self.clumped = false;
    }

    /// Adds pair `pair` (an index into the block's pairs) of spheres `i` and `j`, each where it
    /// is, its record and its arm, whose centres are `d` = centre i − centre j apart (the
    /// screening has it), with its contact state as it is now.
    #[inline(always)]
    pub fn push(&mut self, pair: usize, i: Sphere<'_>, j: Sphere<'_>, d: &Vec3, state: &ContactState) {
        let k = self.len;
        assert!(k < BATCH, "pair batch full");
        self.len += 1;
        self.pair[k] = pair as u32;
        let ((ai, ki, oi), (aj, kj, oj)) = (i, j);
        // The arms are written only in a batch with a clump sphere (the evaluation takes them as
        // zero in the others): a batch's first such pair zeroes the slots before it.
        if !(ki.plain & kj.plain) && !self.clumped {
            self.clumped = true;
            for c in 0..3 {
                self.oi[c][..k].fill(0.0);
                self.oj[c][..k].fill(0.0);
            }
        }
        for c in 0..3 {
            self.d[c][k] = d[c];
            self.vi[c][k] = ki.velocity[c];
            self.vj[c][k] = kj.velocity[c];
            self.wi[c][k] = ki.angular_velocity[c];
            self.wj[c][k] = kj.angular_velocity[c];
            self.t[c][k] = state.tangential[c];
        }
        if self.clumped {
            for c in 0..3 {
                self.oi[c][k] = oi[c];
                self.oj[c][k] = oj[c];
            }
        }
        (self.ri[k], self.rj[k], self.mi[k], self.mj[k]) = (ai.radius, aj.radius, ki.mass, kj.mass);
        self.warm[k] = f64::from(state.root_contact_radius);
        self.breakoff[k] = state.breakoff();
    }

    /// The pair geometry of slot `k`, as the one-pair pass computed it. `CLUMPED`: the batch has
    /// a clump sphere, and its arms are written (otherwise they are zero).
    #[inline(always)]
    fn geometry<const CLUMPED: bool>(&self, k: usize, limit: f64) -> Geometry {
        let at = |a: &[[f64; BATCH]; 3]| [a[0][k], a[1][k], a[2][k]];
        let d = at(&self.d);
        let (ri, rj) = (self.ri[k], self.rj[k]);
        let dist = dot(d, d).sqrt();
        let overlap = ri + rj - dist;
        let alarm = overlap > limit * ri.min(rj);
        let inv = 1.0 / dist;
        let far = dist > 0.0;
        let n = [pick(far, d[0] * inv, 0.0), pick(far, d[1] * inv, 0.0), pick(far, d[2] * inv, 1.0)];
        let (li, lj) = (ri - 0.5 * overlap, rj - 0.5 * overlap);
        let (oi, oj) = if CLUMPED { (at(&self.oi), at(&self.oj)) } else { ([0.0; 3], [0.0; 3]) };
        let ai = each(|c| oi[c] - n[c] * li);
        let aj = each(|c| oj[c] + n[c] * lj);
        let (wi, wj) = (cross(at(&self.wi), ai), cross(at(&self.wj), aj));
        let (vi, vj) = (at(&self.vi), at(&self.vj));
        let v = each(|c| (vi[c] + wi[c]) - (vj[c] + wj[c]));
        let (mi, mj) = (self.mi[k], self.mj[k]);
        Geometry {
            overlap,
            n,
            li,
            lj,
            ai,
            aj,
            plain_i: (oi[0] == 0.0) & (oi[1] == 0.0) & (oi[2] == 0.0),
            plain_j: (oj[0] == 0.0) & (oj[1] == 0.0) & (oj[2] == 0.0),
            v,
            r_star: ri * rj / (ri + rj),
            m_star: mi * mj / (mi + mj),
            alarm,
        }
    }

    /// Evaluates every pair of the batch with constants `c`, time step `dt` (s) and overlap limit
    /// `limit` (a fraction of the smaller radius), at the widest vector width the machine has;
    /// true when a pair overlaps beyond it.
    pub fn evaluate(&mut self, c: &PairConstants, dt: f64, limit: f64) -> bool {
        self.evaluate_at(Width::widest(), c, dt, limit)
    }

    /// [`PairBatch::evaluate`] at `width`, or without the vector extensions where the machine
    /// lacks it. Every width gives the same bits.
    fn evaluate_at(&mut self, width: Width, c: &PairConstants, dt: f64, limit: f64) -> bool {
        #[cfg(target_arch = "x86_64")]
        if width.runs_here() && width != Width::Base {
            // SAFETY: the CPU has the width's extensions, just checked; the functions are safe
            // Rust compiled for them. One of the workspace's three unsafe blocks (with the
            // prefetch and the passes' x86-64-v3 twins).
            #[allow(unsafe_code)]
            unsafe {
                match width {
                    Width::Avx512 => evaluate_avx512(self, c, dt, limit),
                    _ => evaluate_avx2(self, c, dt, limit),
                }
            };
            return self.alarm[..self.len].contains(&true);
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = width; // only the baseline there
        evaluate_lanes(self, c, dt, limit);
        self.alarm[..self.len].contains(&true)
    }

    /// The result of slot `k` after [`PairBatch::evaluate`] with the same `c` and `dt`, with
    /// `state` its contact's state as pushed (updated here); `None` when the pair is not in
    /// contact.
    #[inline(always)]
    pub fn result(&mut self, k: usize, c: &PairConstants, state: &mut ContactState, dt: f64) -> Option<PairResult> {
        debug_assert!(k < self.len);
        if self.ok[k] {
            state.tangential = Vec3::new(self.t[0][k], self.t[1][k], self.t[2][k]);
            state.root_contact_radius = self.root[k] as f32;
        } else if !self.slow(k, c, state, dt) {
            return None;
        }
        let at = |a: &[[f64; BATCH]; 3]| Vec3::new(a[0][k], a[1][k], a[2][k]);
        Some(PairResult {
            force: at(&self.force),
            ti: at(&self.ti),
            tj: at(&self.tj),
            roll_i: self.roll_i[k],
            roll_j: self.roll_j[k],
            overlap: self.overlap[k],
        })
    }

    /// Slot `k` through [`contact_force`]: its results into the slot; false when the pair is
    /// not in contact.
    #[inline(never)]
    fn slow(&mut self, k: usize, c: &PairConstants, state: &mut ContactState, dt: f64) -> bool {
        let g = if self.clumped {
            self.geometry::<true>(k, f64::INFINITY)
        } else {
            self.geometry::<false>(k, f64::INFINITY)
        };
        let inp = ContactInput {
            overlap: g.overlap,
            normal: v3(g.n),
            relative_velocity: v3(g.v),
            r_star: g.r_star,
            m_star: g.m_star,
            dt,
        };
        let Some(f) = contact_force(c, &inp, state) else { return false };
        let force = [f.force.x, f.force.y, f.force.z];
        let m = moments::<true>(&g, c.rolling_friction, force, f.elastic_normal_force);
        self.store(k, &g, force, &m);
        true
    }

    /// Writes one pair's results into slot `k`.
    // A plain index, not an iterator over `force`: see `lanes::each` for why iterator helpers are
    // kept out of the batch loop.
    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    fn store(&mut self, k: usize, g: &Geometry, force: [f64; 3], m: &Moments) {
        for c in 0..3 {
            self.force[c][k] = force[c];
            self.ti[c][k] = m.ti[c];
            self.tj[c][k] = m.tj[c];
        }
        (self.roll_i[k], self.roll_j[k], self.overlap[k]) = (m.roll_i, m.roll_j, g.overlap);
    }
}

/// The torques and rolling-torque magnitudes a contact's force adds to its spheres, as the
/// one-pair pass computed them: each end's torque about its centre is (∓n·l) × (±F) = −l·(n × F),
/// and EDEM's type A rolling torque scales with the distance from the body's centre of mass to
/// the contact point (the arm itself, exactly l for a plain sphere). `CLUMPED`: either sphere may
/// be part of a clump; when neither is, the arms' square roots (two of the seventeen divisions
/// and square roots the batch loop takes per cohesive contact, which bound it) are not taken.
#[inline(always)]
fn moments<const CLUMPED: bool>(
    g: &Geometry,
    rolling_friction: f64,
    force: [f64; 3],
    elastic_normal_force: f64,
) -> Moments {
    let roll = rolling_friction * elastic_normal_force.abs();
    let nf = cross(g.n, force);
    let (arm_i, arm_j) = if CLUMPED {
        (pick(g.plain_i, g.li, dot(g.ai, g.ai).sqrt()), pick(g.plain_j, g.lj, dot(g.aj, g.aj).sqrt()))
    } else {
        (g.li, g.lj)
    };
    Moments { ti: each(|c| nf[c] * g.li), tj: each(|c| nf[c] * g.lj), roll_i: roll * arm_i, roll_j: roll * arm_j }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn evaluate_avx2(b: &mut PairBatch, c: &PairConstants, dt: f64, limit: f64) {
    evaluate_lanes(b, c, dt, limit);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn evaluate_avx512(b: &mut PairBatch, c: &PairConstants, dt: f64, limit: f64) {
    evaluate_lanes(b, c, dt, limit);
}

#[inline(always)]
fn evaluate_lanes(b: &mut PairBatch, c: &PairConstants, dt: f64, limit: f64) {
    match (c.adhesion > 0.0, b.clumped) {
        (true, false) => evaluate_all::<true, false>(b, c, dt, limit),
        (true, true) => evaluate_all::<true, true>(b, c, dt, limit),
        (false, false) => evaluate_all::<false, false>(b, c, dt, limit),
        (false, true) => evaluate_all::<false, true>(b, c, dt, limit),
    }
}

/// Every slot (the unused ones compute harmless garbage), lane by lane.
#[inline(always)]
fn evaluate_all<const ADHESIVE: bool, const CLUMPED: bool>(b: &mut PairBatch, c: &PairConstants, dt: f64, limit: f64) {
    for k in 0..BATCH {
        let g = b.geometry::<CLUMPED>(k, limit);
        let inp = LaneInput {
            overlap: g.overlap,
            normal: g.n,
            velocity: g.v,
            r_star: g.r_star,
            m_star: g.m_star,
            tangential: [b.t[0][k], b.t[1][k], b.t[2][k]],
            warm: b.warm[k],
            breakoff: b.breakoff[k],
        };
        let out = lanes::law::<ADHESIVE>(c, dt, &inp);
        let m = moments::<CLUMPED>(&g, c.rolling_friction, out.force, out.elastic_normal_force);
        b.store(k, &g, out.force, &m);
        for i in 0..3 {
            b.t[i][k] = out.tangential[i];
        }
        b.root[k] = out.root_contact_radius;
        b.ok[k] = out.ok;
        b.alarm[k] = g.alarm;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::factory::SplitMix64;
    use crate::material::{PairParams, paper_soil};

    /// The distance from a body's centre of mass to a contact point: `lever` along the unit
    /// `toward` from a sphere whose centre is `offset` from the centre of mass (exactly `lever`
    /// for a plain sphere, without a square root), as the one-pair pass took it.
    fn arm_length(offset: &Vec3, toward: &Vec3, lever: f64) -> f64 {
        if *offset == Vec3::zeros() { lever } else { (offset + toward * lever).norm() }
    }

    /// A vector with components uniform in ±`scale`.
    fn vector(rng: &mut SplitMix64, scale: f64) -> Vec3 {
        Vec3::new(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)) * scale
    }

    /// A sphere as the one-pair code read it: its centre (m), radius (m), motion and arm (m).
    #[derive(Clone, Copy)]
    struct TestSphere {
        position: Vec3,
        radius: f64,
        velocity: Vec3,
        mass: f64,
        angular_velocity: Vec3,
        offset: Vec3,
    }

    impl TestSphere {
        /// Where it is and its record, as the pass gives them to the batch.
        fn parts(&self) -> (SphereAt, SphereKin) {
            let kin = SphereKin {
                velocity: self.velocity,
                mass: self.mass,
                angular_velocity: self.angular_velocity,
                material: 0,
                plain: self.offset == Vec3::zeros(),
            };
            (SphereAt { position: self.position, radius: self.radius }, kin)
        }
    }

    /// Pushes the pair of `ki` and `kj` into slot `k`'s place, as the pass does.
    fn push(batch: &mut PairBatch, k: usize, ki: &TestSphere, kj: &TestSphere, st: &ContactState) {
        let ((ai, ri), (aj, rj)) = (ki.parts(), kj.parts());
        batch.push(k, (&ai, &ri, &ki.offset), (&aj, &rj, &kj.offset), &(ki.position - kj.position), st);
    }

    fn sphere(rng: &mut SplitMix64, position: Vec3, clump: bool) -> TestSphere {
        let radius = 1e-3 * (0.8 + 0.4 * rng.next_f64());
        TestSphere {
            position,
            radius,
            velocity: vector(rng, 0.05),
            mass: 8e-6 * (0.5 + rng.next_f64()),
            angular_velocity: vector(rng, 20.0),
            offset: if clump { vector(rng, 1e-3) } else { Vec3::zeros() },
        }
    }

    /// The one-pair code the batch replaced: geometry, law, torques and rolling torques.
    fn one_pair(
        c: &PairConstants,
        ki: &TestSphere,
        kj: &TestSphere,
        st: &mut ContactState,
        dt: f64,
    ) -> Option<PairResult> {
        let d = ki.position - kj.position;
        let (ri, rj) = (ki.radius, kj.radius);
        let dist = d.norm_squared().sqrt();
        let overlap = ri + rj - dist;
        let n = if dist > 0.0 { d * (1.0 / dist) } else { Vec3::z() };
        let (li, lj) = (ri - 0.5 * overlap, rj - 0.5 * overlap);
        let ai = ki.offset - n * li;
        let aj = kj.offset + n * lj;
        let vi = ki.velocity + ki.angular_velocity.cross(&ai);
        let vj = kj.velocity + kj.angular_velocity.cross(&aj);
        let (mi, mj) = (ki.mass, kj.mass);
        let inp = ContactInput {
            overlap,
            normal: n,
            relative_velocity: vi - vj,
            r_star: ri * rj / (ri + rj),
            m_star: mi * mj / (mi + mj),
            dt,
        };
        let f = contact_force(c, &inp, st)?;
        let roll = c.rolling_friction * f.elastic_normal_force.abs();
        let nf = n.cross(&f.force);
        Some(PairResult {
            force: f.force,
            ti: nf * li,
            tj: nf * lj,
            roll_i: roll * arm_length(&ki.offset, &-n, li),
            roll_j: roll * arm_length(&kj.offset, &n, lj),
            overlap,
        })
    }

    fn same(a: &Option<PairResult>, b: &Option<PairResult>) -> bool {
        match (a, b) {
            (None, None) => true,
            (Some(a), Some(b)) => {
                a.force == b.force
                    && a.ti == b.ti
                    && a.tj == b.tj
                    && a.roll_i.to_bits() == b.roll_i.to_bits()
                    && a.roll_j.to_bits() == b.roll_j.to_bits()
                    && a.overlap.to_bits() == b.overlap.to_bits()
            }
            _ => false,
        }
    }

    #[test]
    fn a_batch_gives_the_bits_of_the_one_pair_code_at_every_vector_width_with_and_without_clumps() {
        let s = paper_soil();
        let dt = 1e-6;
        let mut rng = SplitMix64::new(11);
        for gamma in [0.0, 0.05] {
            let p =
                PairParams { restitution: 0.2, static_friction: 0.6, rolling_friction: 0.01, surface_energy: gamma };
            let c = PairConstants::new(&s, &s, &p);
            let widths = [Width::Avx512, Width::Avx2, Width::Base].into_iter().filter(|w| w.runs_here());
            for (width, clumps) in widths.flat_map(|w| [(w, true), (w, false)]) {
                let mut batch = PairBatch::boxed();
                let mut cases = Vec::new();
                for k in 0..BATCH {
                    let centre = vector(&mut rng, 1e-2);
                    let ki = sphere(&mut rng, centre, clumps && k % 3 == 0);
                    // The second sphere touching the first, just apart, or (rarely) on its centre.
                    let mut kj = sphere(&mut rng, centre, clumps && k % 4 == 0);
                    let gap = (ki.radius + kj.radius) * (1.0 - 4e-3 * rng.next_f64() + 1e-3);
                    if k != 5 {
                        kj.position -= vector(&mut rng, 1.0).normalize() * gap;
                    }
                    // A contact with history as a run leaves it, or a fresh one.
                    let mut st = ContactState::default();
                    if k % 7 != 0 {
                        for _ in 0..3 {
                            let _ = one_pair(&c, &ki, &kj, &mut st, dt);
                        }
                    }
                    push(&mut batch, k, &ki, &kj, &st);
                    cases.push((ki, kj, st));
                }
                assert_eq!(batch.clumped, clumps);
                assert!(batch.evaluate_at(width, &c, dt, 0.5), "slot 5, on its partner's centre, raises the alarm");
                assert_eq!(batch.alarm.iter().take(BATCH).filter(|&&a| a).count(), 1, "and no other");
                let (mut common, mut contacts) = (0, 0);
                for (k, (ki, kj, st)) in cases.iter().enumerate() {
                    assert_eq!(batch.pair(k), k);
                    let (mut a, mut b) = (*st, *st);
                    let want = one_pair(&c, ki, kj, &mut a, dt);
                    common += usize::from(batch.ok[k]);
                    let got = batch.result(k, &c, &mut b, dt);
                    contacts += usize::from(got.is_some());
                    assert!(same(&got, &want), "slot {k} (γ = {gamma}, {width:?}, clumps {clumps})");
                    assert_eq!(a, b, "slot {k}: the state");
                }
                assert!(common > BATCH / 2, "most pairs take the branch-free law ({common})");
                assert!(contacts < BATCH, "some pairs are apart ({contacts})");
            }
        }
    }

    #[test]
    fn a_reused_batch_whose_first_clump_pair_comes_late_reads_no_arm_of_its_last_use() {
        let s = paper_soil();
        let p = PairParams { restitution: 0.2, static_friction: 0.6, rolling_friction: 0.01, surface_energy: 0.05 };
        let c = PairConstants::new(&s, &s, &p);
        let dt = 1e-6;
        let mut rng = SplitMix64::new(5);
        // Two touching spheres, the first part of a clump when `clump`.
        let mut pair = |clump: bool| {
            let centre = vector(&mut rng, 1e-2);
            let ki = sphere(&mut rng, centre, clump);
            let mut kj = sphere(&mut rng, centre, false);
            kj.position -= vector(&mut rng, 1.0).normalize() * (ki.radius + kj.radius) * 0.999;
            (ki, kj)
        };
        let mut batch = PairBatch::boxed();
        // A first use with an arm in every slot.
        for k in 0..BATCH {
            let (ki, kj) = pair(true);
            push(&mut batch, k, &ki, &kj, &ContactState::default());
        }
        batch.evaluate(&c, dt, 0.5);
        batch.clear();
        // Then plain pairs, and a clump pair from slot 5 on.
        let cases: Vec<_> = (0..BATCH).map(|k| pair(k >= 5 && k % 2 == 1)).collect();
        for (k, (ki, kj)) in cases.iter().enumerate() {
            push(&mut batch, k, ki, kj, &ContactState::default());
            assert_eq!(batch.clumped, k >= 5, "slot {k}");
        }
        batch.evaluate(&c, dt, 0.5);
        for (k, (ki, kj)) in cases.iter().enumerate() {
            let (mut a, mut b) = (ContactState::default(), ContactState::default());
            let want = one_pair(&c, ki, kj, &mut a, dt);
            assert!(want.is_some(), "slot {k} touches");
            assert!(same(&batch.result(k, &c, &mut b, dt), &want), "slot {k}");
        }
    }
}
