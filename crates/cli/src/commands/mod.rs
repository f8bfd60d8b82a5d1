//! One module per subcommand, each with its arguments and its `run`.

pub mod avatar;
pub mod check;
pub mod convert;
pub mod coverage;
pub mod export;
pub mod poses;
pub mod render;
pub mod timeline;
pub mod view;
