//! Feeds arbitrary bytes to the Obj reader: it must return (Ok or Err), never
//! panic, and whatever it accepts must be a valid RawMesh.
#![no_main]

use libfuzzer_sys::fuzz_target;
use reebrig::io::{Format, read_mesh_bytes};

fuzz_target!(|data: &[u8]| {
    if let Ok(m) = read_mesh_bytes(data, "fuzz.obj".as_ref(), Some(Format::Obj)) {
        let n = m.positions.len() as u32;
        assert!(m.faces.iter().flatten().all(|&i| i < n));
        assert!(m.positions.iter().flatten().all(|c| c.is_finite()));
    }
});
