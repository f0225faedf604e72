//! Why a trial could not run.

use thiserror::Error;

/// A trial error: bad input (naming the field), or a part that failed.
#[derive(Debug, Error)]
pub enum TrialError {
    /// A parameter is unknown or out of range.
    #[error("parameter {name}: {reason}")]
    Parameter {
        /// The parameter's name, as `--set` takes it.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// The DEM set-up was refused (materials, walls, time step).
    #[error(transparent)]
    Dem(#[from] dem_core::DemError),
    /// The particle factory could not fill the region.
    #[error(transparent)]
    Factory(#[from] dem_core::factory::FactoryError),
    /// A mesh could not be generated.
    #[error(transparent)]
    Mesh(#[from] dem_core::mesh::MeshError),
    /// Outputs could not be written.
    #[error(transparent)]
    Output(#[from] dem_core::output::OutputError),
    /// A file could not be written.
    #[error("cannot write {path}: {reason}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        reason: String,
    },
}
