//! What the benches share (each bench is its own crate and includes this
//! file with `#[path = "support/mod.rs"] mod support;`): CPU clocks, the
//! shared mesh collection, the GLB of a rig, the test fields of the Reeb
//! graph benches.

#![allow(dead_code)]

use reebrig::export::{ExportOptions, Rig as ExportRig, glb};
use reebrig::mesh::{ManifoldMesh, RawMesh};
use reebrig::rig::Rig;
use reebrig::skin::SkinWeights;
use std::path::PathBuf;

/// User + system seconds of this process (Linux `/proc/self/stat`; 0
/// elsewhere).
pub fn cpu_seconds() -> f64 {
    let s = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let fields: Vec<&str> = s
        .rsplit(')')
        .next()
        .unwrap_or("")
        .split_whitespace()
        .collect();
    let tick = |i: usize| fields.get(i).and_then(|x| x.parse::<f64>().ok());
    match (tick(11), tick(12)) {
        (Some(u), Some(s)) => (u + s) / 100.0,
        _ => 0.0,
    }
}

/// Nanoseconds this thread has run on a core (Linux
/// `/proc/thread-self/schedstat`; 0 elsewhere). A loaded machine inflates
/// it less than the wall time: waiting for a core is not counted.
pub fn thread_cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|x| x.parse().ok()))
        .unwrap_or(0)
}

/// The file `file` of the shared mesh collection: in
/// `$REEBRIG_SHARED_MESHES`, else in `../shared/meshes` beside the
/// checkout (as the tests look for it). The benches that use it run
/// without it, on procedural meshes only.
pub fn shared_mesh(file: &str) -> PathBuf {
    std::env::var_os("REEBRIG_SHARED_MESHES")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/meshes"))
        .join(file)
}

/// The GLB bytes of `r`, the rig of `raw`, with the default export
/// options.
pub fn glb_of(raw: &RawMesh, r: &Rig) -> Vec<u8> {
    let weights = SkinWeights::from_sparse(&r.weights, r.skeleton().len()).expect("weights");
    let er = ExportRig {
        positions: &raw.positions,
        faces: &raw.faces,
        skeleton: r.skeleton(),
        weights: &weights,
    };
    glb::glb_bytes(&er, &ExportOptions::default()).expect("glb")
}

/// The two fields the Reeb graph benches sweep: a tilted height (few
/// critical points) and a xorshift random value per vertex (a critical
/// point at almost every vertex).
pub fn reeb_fields(m: &ManifoldMesh) -> [(&'static str, Vec<f64>); 2] {
    let height = m
        .positions()
        .iter()
        .map(|p| p[2] + 0.1 * p[0] + 0.01 * p[1])
        .collect();
    let mut s = 0x9E3779B97F4A7C15u64;
    let random = (0..m.num_vertices())
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64
        })
        .collect();
    [("height", height), ("random", random)]
}
