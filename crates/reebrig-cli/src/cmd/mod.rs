//! One module per subcommand: each has `Args` (clap) and `run`.

pub mod demo_rig;
pub mod info;
pub mod pose;
