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
//!
//! ```
//! use rsm::design::box_behnken;
//! use rsm::{AnalysisOptions, Factor, FitData, analyze};
//!
//! // The paper's soil–Q235 steel factors (Table 2) in a 17-run Box–Behnken design.
//! let factors = vec![
//!     Factor::new("soil_steel.static_friction", 0.1, 0.6)?,
//!     Factor::new("soil_steel.rolling_friction", 0.02, 0.4)?,
//!     Factor::new("soil_steel.restitution", 0.1, 0.5)?,
//! ];
//! let design = box_behnken(factors.clone(), None)?;
//! assert_eq!(design.len(), 17);
//! // Responses would come from DEM runs; a known surface with a little noise stands in here.
//! let natural: Vec<Vec<f64>> = design.points.iter().map(|p| p.natural.clone()).collect();
//! let y = design
//!     .points
//!     .iter()
//!     .map(|p| 20.8 + 12.0 * p.coded[0] - 0.95 * p.coded[0].powi(2) + 0.1 * (p.std_order % 3) as f64)
//!     .collect();
//! let data = FitData::new("sliding_angle", factors, &natural, y)?;
//! let (fit, analysis) = analyze(&data, &AnalysisOptions::default())?;
//! assert!(analysis.statistics.r_squared > 0.99);
//! assert!((fit.predict(&[1.0, 0.0, 0.0]) - 31.85).abs() < 0.2);
//! # Ok::<(), rsm::RsmError>(())
//! ```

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
