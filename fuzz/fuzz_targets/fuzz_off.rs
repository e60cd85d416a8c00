//! Feeds arbitrary bytes to the Off reader; see `common.rs` for the check.
#![no_main]

#[path = "common.rs"]
mod common;

use libfuzzer_sys::fuzz_target;
use reebrig::io::Format;

fuzz_target!(|data: &[u8]| common::check_mesh_reader(data, Format::Off, "fuzz.off"));
