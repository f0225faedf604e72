//! Why a clump template, a density or a shape mix was refused.

/// Why a clump template, a density or a shape mix was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ClumpError {
    /// A template must have at least one sphere.
    #[error("clump template `{name}` has no spheres")]
    NoSpheres {
        /// The template's name.
        name: String,
    },
    /// A sphere radius is zero, negative or not finite.
    #[error("clump template `{name}`: sphere {index} has radius {radius} m; radii must be finite and > 0")]
    BadRadius {
        /// The template's name.
        name: String,
        /// Index of the offending sphere.
        index: usize,
        /// The radius given, in metres.
        radius: f64,
    },
    /// A sphere centre offset has a NaN or infinite coordinate.
    #[error("clump template `{name}`: sphere {index} has a non-finite centre offset")]
    BadOffset {
        /// The template's name.
        name: String,
        /// Index of the offending sphere.
        index: usize,
    },
    /// A density must be finite and positive.
    #[error("density {0} kg/m³ must be finite and > 0")]
    BadDensity(f64),
    /// A scale factor must be finite and positive.
    #[error("scale {0} must be finite and > 0")]
    BadScale(f64),
    /// A shape mix needs at least one template.
    #[error("shape mix has no templates")]
    EmptyMix,
    /// A mass fraction is negative or not finite.
    #[error("shape mix entry {index} (`{name}`) has mass fraction {fraction}; fractions must be finite and ≥ 0")]
    BadFraction {
        /// Index of the offending entry.
        index: usize,
        /// The template's name.
        name: String,
        /// The fraction given.
        fraction: f64,
    },
    /// All mass fractions are zero, so there is nothing to normalise.
    #[error("shape mix fractions sum to {0}; at least one must be > 0")]
    ZeroFractions(f64),
}

impl From<ClumpError> for crate::error::DemError {
    fn from(e: ClumpError) -> Self {
        Self::invalid("clump", e.to_string())
    }
}
