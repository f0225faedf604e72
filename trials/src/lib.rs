//! The calibration trials of the paper, run on the DEM core and measured automatically: the
//! cylinder-lift angle of repose, the tilting-plate sliding angle and the rotary soil-throwing
//! field test. A trial is a library call (the worker uses it) and a CLI command.

pub mod measure;
