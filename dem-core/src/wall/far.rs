//! Which spheres are too far from each wall to touch it before the next check.
//!
//! Most spheres of a pile are in the bulk, far from every wall, yet each step tested every sphere
//! against every wall. A sphere is marked far from a wall when its gap, at the neighbour list's
//! reference positions, exceeds the wall's detection range by a margin of one skin. Until the
//! next list build a sphere moves at most half a skin from those positions, so the marks hold as
//! long as the wall moves at most the other half. Each step bounds how far any wall point near the
//! spheres has moved since its marks were made (translation plus rotation angle times the reach
//! from a centre) and remarks a wall that has gone further; every list build remarks all walls.
//! Marks are skipped exactly where the test would have found nothing, so results are unchanged.
//!
//! Meshes are not marked (their own grid already answers far spheres quickly), nor walls past the
//! 64th (one bit per wall and sphere).

use super::{Placed, Pose};
use crate::math::Vec3;
use rayon::prelude::*;

/// Walls that can be marked: one bit each in a sphere's mask.
const MARKED_WALLS: usize = 64;

/// Where one wall's marks were made.
#[derive(Debug, Clone, Copy)]
struct Made {
    /// The wall's pose then.
    pose: Pose,
    /// A point the displacement is measured from (the wall's pivot then), m.
    centre: Vec3,
    /// Distance from `centre` beyond which no wall point can touch a sphere before the next
    /// list build, m: rotation moves a point at this distance by the angle times it.
    reach: f64,
}

impl Made {
    /// An upper bound on how far any wall point within `reach` of the centre has moved from the
    /// pose when the marks were made to `now`, m. Exact for the rigid motion: the centre's
    /// displacement plus the rotation angle times the distance.
    fn travel(&self, now: &Pose) -> f64 {
        let material = self.pose.unapply(&self.centre);
        let moved = (now.apply(&material) - self.centre).norm();
        let turn = (now.rotation * self.pose.rotation.inverse()).angle();
        moved + turn * self.reach
    }
}

/// Far marks of every sphere and wall.
#[derive(Debug, Clone, Default)]
pub struct FarMarks {
    /// Per sphere, bit w set when the sphere is far from wall w.
    bits: Vec<u64>,
    /// Per wall, where its marks were made (`None`: not marked, always tested).
    made: Vec<Option<Made>>,
    /// Bit w set when wall w's marks are valid.
    valid: u64,
}

impl FarMarks {
    /// The walls sphere `s` need not be tested against this step, one bit per wall.
    #[inline]
    pub fn far(&self, s: usize) -> u64 {
        self.bits.get(s).map_or(0, |b| b & self.valid)
    }

    /// Whether mask `far` (from [`FarMarks::far`]) says wall `w` need not be tested.
    #[inline]
    pub fn skips(far: u64, w: usize) -> bool {
        w < MARKED_WALLS && far & (1 << w) != 0
    }

    /// The mask [`FarMarks::far`] gives a sphere far from all of the first `walls` walls, or
    /// `None` when there are more walls than marks (some are always tested).
    #[inline]
    pub fn all_far_mask(walls: usize) -> Option<u64> {
        match walls {
            0..MARKED_WALLS => Some((1u64 << walls) - 1),
            MARKED_WALLS => Some(u64::MAX),
            _ => None,
        }
    }

    /// Brings the marks up to date for this step. `rebuilt`: the neighbour list was just built
    /// (its reference positions are `reference`, and spheres stay within `skin / 2` of them until
    /// the next build). `ranges`: each wall's detection range (JKR break-off gap), m.
    #[allow(clippy::too_many_arguments)]
    pub fn refresh(
        &mut self,
        rebuilt: bool,
        reference: &[Vec3],
        radius: &[f64],
        skin: f64,
        poses: &[Pose],
        placed: &[Placed],
        ranges: &[f64],
    ) {
        let walls = placed.len().min(MARKED_WALLS);
        self.made.resize(placed.len(), None);
        if self.bits.len() != reference.len() {
            self.bits = vec![0; reference.len()];
            self.valid = 0;
        }
        // Walls to mark now: all after a list build; otherwise those that moved too far.
        let mut stale = 0u64;
        for w in 0..walls {
            if matches!(placed[w], Placed::Mesh(..)) {
                self.made[w] = None;
                self.valid &= !(1 << w);
                continue;
            }
            let moved = match &self.made[w] {
                Some(m) => m.travel(&poses[w]) > 0.5 * skin,
                None => true,
            };
            if rebuilt || moved || self.valid & (1 << w) == 0 {
                stale |= 1 << w;
            }
        }
        if stale == 0 || reference.is_empty() {
            return;
        }
        let r_max = radius.iter().copied().fold(0.0, f64::max);
        for w in (0..walls).filter(|w| stale & (1 << w) != 0) {
            let centre = poses[w].pivot + poses[w].translation;
            let far_out = reference.par_iter().map(|x| (x - centre).norm()).reduce(|| 0.0, f64::max);
            self.made[w] = Some(Made { pose: poses[w], centre, reach: far_out + r_max + ranges[w] + skin });
        }
        self.bits.par_iter_mut().zip(reference.par_iter().zip(radius.par_iter())).for_each(|(bits, (x, &r))| {
            for w in (0..walls).filter(|w| stale & (1 << w) != 0) {
                if placed[w].is_far(x, r, ranges[w], skin) {
                    *bits |= 1 << w;
                } else {
                    *bits &= !(1 << w);
                }
            }
        });
        self.valid |= stale;
    }
}

impl Placed {
    /// Whether a sphere at `c` with radius `r` stays out of this wall's reach (`range` past
    /// touching) after the sphere and the wall together close up to `margin` of distance.
    pub fn is_far(&self, c: &Vec3, r: f64, range: f64, margin: f64) -> bool {
        match self {
            Placed::Mesh(..) => false,
            // One-sided: a centre behind the plane is never pulled through, but one within the
            // margin behind it could come back in front.
            Placed::Plane { point, normal } => {
                let d = (c - point).dot(normal);
                d >= r + range + margin || d < -margin
            }
            // These find the true distance to the shape (their quick rejections are bounds of
            // it), so a larger range is a larger distance.
            _ => self.hit(c, r, range + margin).is_none(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wall::{Motion, WallShape};

    fn marks_for(shape: &WallShape, motion: &Motion, positions: &[Vec3], skin: f64, t: f64) -> FarMarks {
        let pose = motion.pose(t);
        let mut m = FarMarks::default();
        let radius = vec![1e-3; positions.len()];
        m.refresh(true, positions, &radius, skin, &[pose], &[shape.placed(&pose)], &[0.0]);
        m
    }

    #[test]
    fn the_all_far_mask_skips_exactly_every_wall_there_is() {
        for walls in [0, 1, 2, 5, 63, 64] {
            let m = FarMarks::all_far_mask(walls).expect("no more walls than marks");
            assert!((0..walls).all(|w| FarMarks::skips(m, w)), "{walls} walls");
            // One wall less marked far: the mask no longer matches.
            if walls > 0 {
                let short = FarMarks::all_far_mask(walls - 1).unwrap();
                assert_ne!(short & m, m, "{walls} walls");
            }
        }
        // Beyond the marks some walls are always tested, so no mask says all are far.
        assert_eq!(FarMarks::all_far_mask(MARKED_WALLS + 1), None);
    }

    #[test]
    fn a_marked_sphere_cannot_touch_the_wall_within_its_budget() {
        let skin = 0.5e-3;
        let plane = WallShape::Plane { point: Vec3::zeros(), normal: Vec3::z() };
        let pts: Vec<Vec3> = (0..40).map(|k| Vec3::new(0.0, 0.0, k as f64 * 0.1e-3)).collect();
        let m = marks_for(&plane, &Motion::fixed(), &pts, skin, 0.0);
        for (s, x) in pts.iter().enumerate() {
            let far = m.far(s) & 1 == 1;
            // Moved half a skin towards the plane (the wall's half used up too): still no hit.
            let closer = x - Vec3::z() * skin;
            if far {
                assert!(plane.hit(&Motion::fixed().pose(0.0), &closer, 1e-3, 0.0).is_none(), "z = {}", x.z);
            }
            // Marked far exactly when the gap is beyond one skin.
            assert_eq!(far, x.z >= 1e-3 + skin, "z = {}", x.z);
        }
    }

    #[test]
    fn a_moving_wall_is_remarked_once_it_has_used_its_half_skin() {
        let skin = 0.5e-3;
        let plane = WallShape::Plane { point: Vec3::zeros(), normal: Vec3::z() };
        // The plate rises at 0.1 m/s: after 2.5 ms it has moved a quarter of a millimetre.
        let lift = Motion { velocity: Vec3::new(0.0, 0.0, 0.1), ..Motion::fixed() };
        let pts = vec![Vec3::new(0.0, 0.0, 1.6e-3)];
        let radius = vec![1e-3];
        let mut m = FarMarks::default();
        let at = |t: f64| (lift.pose(t), plane.placed(&lift.pose(t)));
        let (p, pl) = at(0.0);
        m.refresh(true, &pts, &radius, skin, &[p], &[pl], &[0.0]);
        assert_eq!(m.far(0), 1);
        let (p, pl) = at(2.4e-3);
        m.refresh(false, &pts, &radius, skin, &[p], &[pl], &[0.0]);
        assert_eq!(m.far(0), 1, "within budget the marks stand");
        let (p, pl) = at(2.6e-3);
        m.refresh(false, &pts, &radius, skin, &[p], &[pl], &[0.0]);
        assert_eq!(m.far(0), 0, "past it the wall is remarked, and the sphere is now near");
    }

    #[test]
    fn a_tilting_plate_counts_the_turn_at_the_far_end() {
        // Rotation about a pivot 0.1 m away: 0.1° moves the far end by 0.17 mm.
        let skin = 0.5e-3;
        let tilt = Motion { angular_velocity: Vec3::new(0.0, 1.0f64.to_radians(), 0.0), ..Motion::fixed() };
        let made = Made { pose: tilt.pose(0.0), centre: Vec3::zeros(), reach: 0.1 };
        let travel = made.travel(&tilt.pose(0.1));
        assert!((travel - 0.1 * 0.1f64.to_radians()).abs() < 1e-12, "{travel}");
        assert!(travel < 0.5 * skin);
    }

    #[test]
    fn meshes_are_never_marked() {
        let mesh = crate::mesh::generate::cuboid(Vec3::new(1.0, 1.0, 1.0)).unwrap();
        let shape = WallShape::Mesh(std::sync::Arc::new(mesh));
        let m = marks_for(&shape, &Motion::fixed(), &[Vec3::new(0.0, 0.0, 0.5)], 0.5e-3, 0.0);
        assert_eq!(m.far(0), 0);
    }
}
