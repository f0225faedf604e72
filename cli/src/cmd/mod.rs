//! One module per subcommand.

pub mod bench;
pub mod design;
pub mod fit;
pub mod optimize;
pub mod run;
pub mod trial;
