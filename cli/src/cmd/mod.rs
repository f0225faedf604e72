//! One module per subcommand.

pub mod design;
pub mod fit;
pub mod optimize;
