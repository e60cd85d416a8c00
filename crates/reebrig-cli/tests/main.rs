//! Every integration test of this crate, as modules of one test binary:
//! each file of `tests/` linked as a binary of its own cost more build time
//! than all their tests take to run. A new test file is a new `mod` line here.

mod common;
mod eval_cli;
mod field_cli;
mod graph;
mod info;
mod options_cli;
mod pose_cli;
mod rig_cli;
mod skin_cli;
mod skin_input_cli;
