//! The step's scalar passes compiled a second time for x86-64-v3 (AVX2, FMA, BMI), and run so
//! where the machine has it.
//!
//! The workspace builds for the target's baseline (SSE2 on x86-64), so that one binary runs on
//! every compute node. The per-body passes and the pair pass's screening are scalar code on
//! three-vectors, which the baseline compiles to two-operand instructions, with a register copy
//! before many of them, and to 2-wide shuffles; the VEX encoding of x86-64-v3 needs neither.
//! Measured on the peer benchmark in alternation with the baseline build, these twins (the
//! opening pass, the pair pass's blocks and the gather) were ahead in every pair: by 1.5–6.7 %
//! at 5,000 spheres on one thread (four pairs), 0–3.5 % on two (four), and 0.8–3.5 % at 20,000
//! spheres on two (three), about as much as the whole binary built for x86-64-v3. The contact
//! batch chooses its own vector width ([`super::pair_batch`]).
//!
//! Neither build contracts a multiply and an add into one fused operation (Rust never does), so
//! both give the same bits.

/// Whether the passes run their x86-64-v3 code: where the machine has the extensions of
/// [`v3_twin`]'s `target_feature` (and, in tests, unless told to take the baseline).
#[inline]
pub(super) fn v3_here() -> bool {
    #[cfg(test)]
    if tests::BASELINE.load(std::sync::atomic::Ordering::Relaxed) {
        return false;
    }
    machine_runs_v3()
}

/// Whether this machine has the extensions (the standard library caches the answer).
#[inline]
fn machine_runs_v3() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::is_x86_feature_detected as has;
        has!("avx2") && has!("bmi1") && has!("bmi2") && has!("fma") && has!("lzcnt") && has!("movbe") && has!("popcnt")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// In an `impl` block, `v3_twin!(name, name_v3, body, (arg: Type, …) -> Ret)` defines the method
/// `name`, which runs the method `body` (same arguments; `#[inline(always)]`, so that it is
/// compiled into each caller) compiled for x86-64-v3 where the machine has it ([`v3_here`]), and
/// for the baseline otherwise, with `name_v3` the x86-64-v3 copy. Attributes and a visibility
/// before `name` go on `name`.
macro_rules! v3_twin {
    ($(#[$attr:meta])* $vis:vis $name:ident, $v3:ident, $body:ident, ($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)?) => {
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2,bmi1,bmi2,fma,lzcnt,movbe,popcnt")]
        fn $v3(&self, $($arg: $ty),*) $(-> $ret)? {
            self.$body($($arg),*)
        }

        $(#[$attr])*
        $vis fn $name(&self, $($arg: $ty),*) $(-> $ret)? {
            #[cfg(target_arch = "x86_64")]
            if $crate::world::isa::v3_here() {
                // SAFETY: the CPU has every extension the copy is compiled with, just checked;
                // the copy is safe Rust. One of the workspace's three unsafe blocks (with the
                // prefetch and the contact batch's vector widths).
                #[allow(unsafe_code)]
                return unsafe { self.$v3($($arg),*) };
            }
            self.$body($($arg),*)
        }
    };
}
pub(super) use v3_twin;

#[cfg(test)]
mod tests {
    use super::{machine_runs_v3, v3_here};
    use crate::clump::ClumpTemplate;
    use crate::material::{MaterialTable, PairParams, paper_soil, q235_steel};
    use crate::math::{Quat, Vec3};
    use crate::wall::{Motion, Wall, WallShape};
    use crate::world::World;
    use std::sync::atomic::{AtomicBool, Ordering};

    /// Set: the passes take the baseline code wherever the machine runs x86-64-v3. Another test
    /// running meanwhile takes it too, which changes none of its bits (this test's point).
    pub(super) static BASELINE: AtomicBool = AtomicBool::new(false);

    /// Cohesive spheres and clumps dropped into a cup: every pass's paths (plain and clump
    /// chunks, in-block and straddling pairs, wall contacts, list builds).
    fn pile() -> World {
        let mut t = MaterialTable::new(vec![paper_soil(), q235_steel()]).unwrap();
        let p = PairParams { restitution: 0.3, static_friction: 0.6, rolling_friction: 0.05, surface_energy: 0.2 };
        t.set_pair(0, 0, p).unwrap();
        t.set_pair(0, 1, p).unwrap();
        let mut w = World::new(t, Vec3::new(0.0, 0.0, -9.81));
        let r = 2e-3;
        let clump = ClumpTemplate::tetrahedral_four(r).unwrap();
        let n = 9;
        for k in 0..n * n * 6 {
            let (x, y, z) = ((k % n) as f64, ((k / n) % n) as f64, (k / (n * n)) as f64);
            let p = Vec3::new(x, y, z) * 4.2 * r + Vec3::repeat(3.0 * r);
            let v = Vec3::new((k % 7) as f64 - 3.0, (k % 5) as f64 - 2.0, -10.0) * 0.05;
            if k % 3 == 0 {
                let q = Quat::from_euler_angles(0.1 * k as f64, 0.2, 0.3);
                w.add_clump(&clump, p, q, v, 0, 0).unwrap();
            } else {
                w.add_sphere(p, v, r * (0.8 + 0.05 * (k % 5) as f64), 0, 0).unwrap();
            }
        }
        // A floor and, around the lattice, an open cylinder (the peer benchmark's walls).
        let centre = Vec3::new(1.0, 1.0, 0.0) * (3.0 + 2.1 * (n - 1) as f64) * r;
        let walls = [
            WallShape::Plane { point: Vec3::zeros(), normal: Vec3::z() },
            WallShape::Cylinder { base: centre, axis: Vec3::z(), radius: 27.0 * r, height: 40.0 * r },
        ];
        for shape in walls {
            w.add_wall(Wall { name: "cup".into(), shape, material: 1, motion: Motion::fixed() }).unwrap();
        }
        w
    }

    /// On a machine without x86-64-v3 both runs take the baseline, and the test says nothing.
    #[test]
    fn the_x86_64_v3_passes_give_the_bits_of_the_baseline_passes() {
        let run = |baseline: bool| {
            BASELINE.store(baseline, Ordering::Relaxed);
            assert_eq!(v3_here(), !baseline && machine_runs_v3());
            let mut w = pile();
            for _ in 0..2000 {
                w.step().unwrap();
            }
            assert!(w.contact_count() > 300, "{} contacts", w.contact_count());
            assert!(w.wall_force.iter().all(|f| f.norm() > 0.0), "both walls touched: {:?}", w.wall_force);
            let bits = |v: &[Vec3]| {
                v.iter().flat_map(|x| x.iter().map(|c| c.to_bits()).collect::<Vec<_>>()).collect::<Vec<_>>()
            };
            (bits(&w.bodies.position), bits(&w.bodies.angular_momentum), bits(&w.wall_force))
        };
        let baseline = run(true);
        let v3 = run(false);
        BASELINE.store(false, Ordering::Relaxed);
        assert!(baseline == v3, "the two builds differ");
    }
}
