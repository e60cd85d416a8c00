//! Rigs a mesh and writes a skinned GLB: the library's whole job in one
//! program.
//!
//! `cargo run --release --example rig_a_mesh -- [MESH] [OUT.glb]`
//!
//! MESH is an OBJ, OFF, PLY, STL or glTF file; without it the procedural
//! quadruped of [`reebrig::shapes::quadruped`] is rigged. OUT defaults to
//! `rigged.glb`. The rig uses the default options; `reebrig rig` is the
//! command with all of them.

use reebrig::export::{ExportOptions, Rig as ExportRig, glb};
use reebrig::mesh::RawMesh;
use reebrig::rig::{RigOptions, rig};
use reebrig::shapes::{CreatureParams, quadruped};
use reebrig::skin::SkinWeights;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let raw = match args.next() {
        Some(file) => reebrig::io::read_mesh(file.as_ref())?,
        None => RawMesh::from(&quadruped(&CreatureParams::default()).mesh),
    };
    let out = PathBuf::from(args.next().unwrap_or_else(|| "rigged.glb".into()));

    let r = rig(&raw, &RigOptions::default(), &mut |_| {})?;
    let weights = SkinWeights::from_sparse(&r.weights, r.skeleton().len())?;
    let export = ExportRig {
        positions: &raw.positions,
        faces: &raw.faces,
        skeleton: r.skeleton(),
        weights: &weights,
    };
    glb::write_glb(&out, &export, &ExportOptions::default())?;
    println!(
        "{} vertices, {} joints, class {:?}: wrote {}",
        raw.positions.len(),
        r.skeleton().len(),
        r.morphology.class,
        out.display()
    );
    Ok(())
}
