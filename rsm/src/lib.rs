//! Response-surface methodology for DEM calibration.
//!
//! The statistics that turn DEM runs into calibrated parameters, as a calibration engineer knows them
//! from Design-Expert: experimental designs (Box–Behnken, central composite, three-level factorial)
//! and a checker for run tables; polynomial models fitted by least squares with the ANOVA table, fit
//! statistics, sequential fit summary, coefficients and diagnostics Design-Expert prints; and
//! Derringer–Suich desirability optimisation to measured targets with the set of equally good
//! solutions.
//!
//! No IO and no async: the CLI and the server read files and talk HTTP, this crate computes.

pub mod analysis;
pub mod anova;
pub mod coefficients;
pub mod data;
pub mod design;
pub mod diagnostics;
pub mod equation;
pub mod error;
pub mod factor;
pub mod fit;
pub mod format;
pub mod lsq;
pub mod model;
pub mod optimize;
pub mod predict;
pub mod reduce;
pub mod rng;
pub mod summary;
pub mod term;

pub use analysis::{Analysis, AnalysisOptions, analyze};
pub use error::{Result, RsmError};
pub use factor::Factor;
pub use fit::{Fit, FitData, fit};
pub use model::ModelKind;
