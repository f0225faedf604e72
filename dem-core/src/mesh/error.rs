//! Why a mesh, an STL file or a generated shape was refused.

/// Why a mesh, an STL file or a generated shape was refused. Every variant names the place (line,
/// triangle, vertex or parameter) and the reason.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// An ASCII STL line does not fit the grammar.
    #[error("ASCII STL line {line}: {reason}")]
    AsciiSyntax {
        /// 1-based line number.
        line: usize,
        /// What was expected and what was found.
        reason: String,
    },
    /// A binary STL file ends before its declared triangle count.
    #[error(
        "binary STL declares {declared} triangles ({expected} bytes) but has {actual} bytes: triangle {first_incomplete} (0-based) is cut off"
    )]
    TruncatedBinary {
        /// The triangle count in the header.
        declared: u32,
        /// The length the header implies, 84 + 50 × declared.
        expected: u64,
        /// The length of the data.
        actual: u64,
        /// The first triangle that is not complete.
        first_incomplete: u32,
    },
    /// A binary STL file is longer than its declared triangle count.
    #[error("binary STL declares {declared} triangles ({expected} bytes) but has {actual} bytes: trailing data")]
    TrailingBinary {
        /// The triangle count in the header.
        declared: u32,
        /// The length the header implies, 84 + 50 × declared.
        expected: u64,
        /// The length of the data.
        actual: u64,
    },
    /// A binary STL triangle cannot be used.
    #[error("binary STL triangle {triangle} (0-based): {reason}")]
    BinaryTriangle {
        /// 0-based triangle index.
        triangle: u32,
        /// Why.
        reason: String,
    },
    /// Too short to be binary STL and not ASCII STL either.
    #[error("{bytes} bytes are neither ASCII STL (which begins with `solid`) nor binary STL (at least 84 bytes)")]
    NotStl {
        /// The length of the data.
        bytes: usize,
    },
    /// A mesh must have at least one triangle.
    #[error("the mesh has no triangles")]
    Empty,
    /// A triangle refers to a vertex that does not exist.
    #[error("triangle {triangle} refers to vertex {index}, but there are {count} vertices")]
    VertexIndex {
        /// 0-based triangle index.
        triangle: usize,
        /// The vertex index it holds.
        index: u32,
        /// The number of vertices.
        count: usize,
    },
    /// A triangle uses the same vertex twice (it has collapsed to a segment or a point).
    #[error("triangle {triangle} uses vertex {index} twice")]
    RepeatedVertex {
        /// 0-based triangle index.
        triangle: usize,
        /// The repeated vertex index.
        index: u32,
    },
    /// A vertex has a NaN or infinite coordinate.
    #[error("vertex {vertex} has a non-finite coordinate")]
    NonFiniteVertex {
        /// 0-based vertex index.
        vertex: usize,
    },
    /// More vertices than a `u32` index can address.
    #[error("{count} vertices exceed the u32 index range")]
    TooManyVertices {
        /// The number of vertices.
        count: usize,
    },
    /// A parameter of a generated shape or of welding is out of range.
    #[error("{name}: {reason}")]
    Parameter {
        /// The parameter's name.
        name: &'static str,
        /// Why it was refused.
        reason: String,
    },
    /// A file could not be read.
    #[error("reading {path}: {reason}")]
    Io {
        /// The path as given.
        path: String,
        /// The operating system's message.
        reason: String,
    },
}

impl MeshError {
    /// A parameter out of range, named.
    pub(crate) fn parameter(name: &'static str, reason: impl Into<String>) -> Self {
        MeshError::Parameter { name, reason: reason.into() }
    }
}
