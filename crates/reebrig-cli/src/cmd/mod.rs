//! One module per subcommand: each has `Args` (clap) and `run`.

pub mod batch;
pub mod demo;
pub mod demo_rig;
pub mod eval;
pub mod field;
pub mod graph;
pub mod info;
pub mod pipeline;
pub mod pose;
pub mod rig;
pub mod skeleton;
