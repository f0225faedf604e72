//! Axis-aligned bounding boxes.

use crate::math::Vec3;

/// An axis-aligned box `[min, max]`, in metres. A box with `min > max` on some axis is empty.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// The corner with the smallest coordinates.
    pub min: Vec3,
    /// The corner with the largest coordinates.
    pub max: Vec3,
}

impl Aabb {
    /// The box with the given corners.
    pub fn new(min: Vec3, max: Vec3) -> Self {
        Aabb { min, max }
    }

    /// The smallest box holding all `points`, or `None` when there are none.
    pub fn from_points<'a>(points: impl IntoIterator<Item = &'a Vec3>) -> Option<Self> {
        let mut points = points.into_iter();
        let first = *points.next()?;
        Some(points.fold(Aabb::new(first, first), |b, p| Aabb::new(b.min.inf(p), b.max.sup(p))))
    }

    /// The box around a sphere.
    pub fn around_sphere(centre: &Vec3, radius: f64) -> Self {
        let r = Vec3::repeat(radius);
        Aabb::new(centre - r, centre + r)
    }

    /// Edge lengths along x, y, z (negative on an empty axis).
    pub fn extent(&self) -> Vec3 {
        self.max - self.min
    }

    /// The length of the diagonal.
    pub fn diagonal(&self) -> f64 {
        self.extent().norm()
    }

    /// The centre point.
    pub fn centre(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// The box grown by `margin` on every side.
    pub fn expanded(&self, margin: f64) -> Self {
        let m = Vec3::repeat(margin);
        Aabb::new(self.min - m, self.max + m)
    }

    /// The smallest box holding both.
    pub fn union(&self, other: &Aabb) -> Self {
        Aabb::new(self.min.inf(&other.min), self.max.sup(&other.max))
    }

    /// Whether the two closed boxes share a point.
    pub fn intersects(&self, other: &Aabb) -> bool {
        (0..3).all(|k| self.min[k] <= other.max[k] && other.min[k] <= self.max[k])
    }

    /// Whether `p` lies in the closed box.
    pub fn contains(&self, p: &Vec3) -> bool {
        (0..3).all(|k| self.min[k] <= p[k] && p[k] <= self.max[k])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_of_points_holds_them_and_touching_boxes_intersect() {
        let pts = [Vec3::new(1.0, -2.0, 0.5), Vec3::new(-1.0, 3.0, 0.0), Vec3::new(0.0, 0.0, 2.0)];
        let b = Aabb::from_points(&pts).unwrap();
        assert_eq!(b.min, Vec3::new(-1.0, -2.0, 0.0));
        assert_eq!(b.max, Vec3::new(1.0, 3.0, 2.0));
        assert!(pts.iter().all(|p| b.contains(p)));
        let touching = Aabb::new(Vec3::new(1.0, 3.0, 2.0), Vec3::repeat(5.0));
        assert!(b.intersects(&touching));
        assert!(!b.intersects(&touching.expanded(-1e-9)));
        assert!(Aabb::from_points(&[]).is_none());
    }
}
