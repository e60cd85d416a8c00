//! `reebrig demo-rig -o DIR` (hidden, for development and the client
//! checks): writes `demo.glb`, `demo.bvh` (with the test animation),
//! `demo.json` and `demo.ply` for a procedural rig: an icosphere stretched
//! into a capsule along +Y with a 3-joint chain and the rigid
//! nearest-bone fallback weights ([`reebrig::skin::nearest_bone_weights`]),
//! until the pipeline's own skeleton and skinning land.

use crate::Failure;
use reebrig::export::{ExportOptions, Rig, bvh, glb, json, ply};
use reebrig::skeleton::{Joint, JointId, JointOrigin, Side, Skeleton};
use std::path::PathBuf;

/// Arguments of `reebrig demo-rig`.
#[derive(clap::Args)]
pub struct Args {
    /// The output folder (must exist).
    #[arg(short = 'o', long, default_value = ".")]
    pub output: PathBuf,
    /// Icosphere subdivisions (4 gives 2562 vertices).
    #[arg(long, default_value_t = 4)]
    pub subdivisions: u32,
}

/// The demo rig: positions, faces, skeleton.
pub fn capsule_rig(subdivisions: u32) -> (Vec<[f64; 3]>, Vec<[u32; 3]>, Skeleton) {
    let (p, faces) = reebrig::shapes::icosphere(0.2, subdivisions).into_parts();
    let positions = p
        .iter()
        .map(|q| [q[0], if q[1] > 0.0 { q[1] + 1.2 } else { q[1] }, q[2]])
        .collect();
    let j = |name: &str, y: f64, parent: Option<u32>| Joint {
        name: name.into(),
        position: [0.0, y, 0.0],
        parent: parent.map(JointId),
        origin: JointOrigin::Template,
        twin: None,
        side: Side::Center,
    };
    let skeleton = Skeleton::new(vec![
        j("root", 0.0, None),
        j("middle", 0.6, Some(0)),
        j("top", 1.2, Some(1)),
    ])
    .expect("a valid chain");
    (positions, faces, skeleton)
}

/// Runs `reebrig demo-rig`.
pub fn run(args: Args) -> Result<(), Failure> {
    if args.subdivisions > 7 {
        return Err(Failure::input(anyhow::anyhow!(
            "--subdivisions {} is over 7",
            args.subdivisions
        )));
    }
    let (positions, faces, skeleton) = capsule_rig(args.subdivisions);
    let weights = reebrig::skin::nearest_bone_weights(&positions, &skeleton);
    let rig = Rig {
        positions: &positions,
        faces: &faces,
        skeleton: &skeleton,
        weights: &weights,
    };
    let o = ExportOptions::default();
    let d = &args.output;
    glb::write_glb(&d.join("demo.glb"), &rig, &o).map_err(Failure::output)?;
    let b = bvh::BvhOptions {
        test_animation: true,
        ..Default::default()
    };
    bvh::write_bvh(&d.join("demo.bvh"), &rig, &o, &b).map_err(Failure::output)?;
    json::write_json(&d.join("demo.json"), &rig, &o, None).map_err(Failure::output)?;
    ply::write_ply(&d.join("demo.ply"), &rig, &o).map_err(Failure::output)?;
    Ok(())
}
