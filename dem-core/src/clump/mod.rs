//! Rigid multi-sphere clump templates and their mass properties.
//!
//! A [`ClumpTemplate`] holds sphere offsets and radii in a body frame; its
//! [`mass_properties`](ClumpTemplate::mass_properties) integrate the union of the spheres (overlaps
//! counted once) and find the principal axes; [`ClumpTemplate::normalised`] re-expresses it about
//! its centre of mass in those axes, the frame a rigid-body integrator wants. A [`ShapeMix`] weights
//! templates by mass fraction; [`ShapeMix::paper_soil`] is the ginseng-soil paper's three clumps.

mod error;
mod gauss_legendre;
mod ginseng_soil;
mod mass;
mod mix;
mod template;
mod union_moments;

pub use error::ClumpError;
pub use ginseng_soil::{CENTRE_SPACING_PER_RADIUS, PAPER_FRACTIONS};
pub use mass::MassProperties;
pub use mix::ShapeMix;
pub use template::ClumpTemplate;
