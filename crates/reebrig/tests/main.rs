//! Every integration test of this crate, as modules of one test binary:
//! each file of `tests/` linked as a binary of its own cost more build time
//! than all their tests take to run. A new test file is a new `mod` line here.

mod common;
mod condition;
mod condition_shared_meshes;
mod field_shared_meshes;
mod morphology;
mod proxy_rig;
mod proxy_shared_meshes;
mod proxy_tips;
mod rerun_passes;
mod rig_creatures;
mod shared_meshes;
