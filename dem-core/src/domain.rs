//! The simulation domain: an axis-aligned box outside which bodies are deleted, as EDEM deletes
//! particles that leave its domain and LIGGGHTS loses atoms past a fixed boundary.
//!
//! Without one, a clump that rolls off a tilting plate falls for ever: it moves more than half a
//! Verlet skin every step, so the neighbour list is rebuilt every step for the whole sample
//! (measured in the quick slide trial: 231–245 s for a run its neighbours finish in 31–58 s).
//! A body is deleted at the first neighbour-list build after its centre of mass has left the
//! box; a body moving that fast forces a build within a step or two, so it is gone before it can
//! cost anything, while a body resting just outside waits for the next build.

use crate::error::{DemError, Result};
use crate::math::Vec3;

/// An axis-aligned box, m. Bodies whose centre of mass lies outside it are deleted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Domain {
    min: Vec3,
    max: Vec3,
}

impl Domain {
    /// The box from `min` to `max` (m); every coordinate finite and `min < max` on each axis.
    pub fn new(min: Vec3, max: Vec3) -> Result<Self> {
        if !min.iter().chain(max.iter()).all(|v| v.is_finite()) {
            return Err(DemError::invalid("domain", "min and max must be finite"));
        }
        for (axis, name) in ["x", "y", "z"].iter().enumerate() {
            if min[axis] >= max[axis] {
                return Err(DemError::invalid(
                    "domain",
                    format!("min.{name} ({}) must be below max.{name} ({})", min[axis], max[axis]),
                ));
            }
        }
        Ok(Domain { min, max })
    }

    /// The lower corner, m.
    pub fn min(&self) -> Vec3 {
        self.min
    }

    /// The upper corner, m.
    pub fn max(&self) -> Vec3 {
        self.max
    }

    /// Whether `p` lies in the box (its faces included).
    pub fn contains(&self, p: &Vec3) -> bool {
        (0..3).all(|a| self.min[a] <= p[a] && p[a] <= self.max[a])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_holds_its_inside_and_faces_and_refuses_inverted_corners() {
        let d = Domain::new(Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, 1.0, 2.0)).unwrap();
        assert!(d.contains(&Vec3::new(0.0, 0.0, 1.0)));
        assert!(d.contains(&Vec3::new(1.0, -1.0, 0.0)), "faces are inside");
        assert!(!d.contains(&Vec3::new(0.0, 0.0, -1e-9)));
        assert!(!d.contains(&Vec3::new(0.0, 1.5, 1.0)));
        let e = Domain::new(Vec3::new(0.0, 0.0, 3.0), Vec3::new(1.0, 1.0, 2.0)).unwrap_err();
        assert!(e.to_string().contains("min.z (3) must be below max.z (2)"), "{e}");
        assert!(Domain::new(Vec3::new(f64::NAN, 0.0, 0.0), Vec3::new(1.0, 1.0, 1.0)).is_err());
    }
}
