//! One module per subcommand: each has `Args` (clap) and `run`.

pub mod demo;
pub mod field;
pub mod graph;
pub mod info;
pub mod pipeline;
pub mod skeleton;
