//! The one error type of the `rsm` crate.

use thiserror::Error;

/// Everything that can go wrong when building a design, reading a run table, fitting or optimising.
///
/// Each variant names the row, column, factor or term at fault and the reason, so that the CLI and
/// the server can show the message to the user as it is.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum RsmError {
    /// The number of factors is outside what the method supports.
    #[error("{design} needs {min} to {max} factors, got {got}")]
    FactorCount { design: &'static str, min: usize, max: usize, got: usize },
    /// A factor's definition is unusable (low ≥ high, empty or duplicated name, non-finite limit).
    #[error("factor {factor}: {reason}")]
    Factor { factor: String, reason: String },
    /// A cell of a run table could not be used.
    #[error("row {row}, column {column}: {reason}")]
    Cell { row: usize, column: String, reason: String },
    /// A column is missing, duplicated or unusable as a whole.
    #[error("column {column}: {reason}")]
    Column { column: String, reason: String },
    /// A model term could not be parsed or breaks hierarchy.
    #[error("term {term}: {reason}")]
    Term { term: String, reason: String },
    /// The data cannot support the requested model.
    #[error("model: {0}")]
    Model(String),
    /// An option is outside its valid range.
    #[error("{name}: {reason}")]
    Invalid { name: String, reason: String },
}

/// Shorthand for results in this crate.
pub type Result<T> = std::result::Result<T, RsmError>;

impl RsmError {
    /// An invalid option, named.
    pub fn invalid(name: impl Into<String>, reason: impl Into<String>) -> Self {
        RsmError::Invalid { name: name.into(), reason: reason.into() }
    }
}
