//! `reebrig demo-rig -o DIR` (hidden, for development and the client
//! checks): writes procedural rigs until the pipeline's own skeleton and
//! skinning are wired in:
//! - `demo.glb`, `demo.bvh` (with the test animation), `demo.json`,
//!   `demo.ply`: an icosphere stretched into a capsule along +Y, a 3-joint
//!   chain, the rigid nearest-bone fallback weights
//!   ([`reebrig::skin::nearest_bone_weights`]);
//! - `star.glb`, `star.bvh`, `star.json`, `star.ply`: a five-armed
//!   starfish (an icosphere pushed out along five directions), a branching
//!   16-joint skeleton and smooth weights (up to 4 influences, blended
//!   over 0.15 units around each bone boundary);
//! - `quadruped.glb`, `biped.glb`, `hand.glb`, `octopus.glb` (8 arms) and
//!   `creature.glb` (the demo quadruped of [`reebrig::shapes::demo`]),
//!   with their `.bvh`, `.json`, `.ply`: the procedural creatures with
//!   their true skeletons ([`skeleton_from_true`]) and the same blended
//!   weights (blend width 3 % of the bounding-box diagonal).

use crate::{Ctx, Failure};
use reebrig::export::{ExportOptions, Rig, bvh, glb, json, ply};
use reebrig::skeleton::{Joint, JointId, JointOrigin, Side, Skeleton};
use std::path::PathBuf;

/// Arguments of `reebrig demo-rig`.
#[derive(clap::Args)]
pub struct Args {
    /// The output folder (must exist).
    #[arg(short = 'o', long, default_value = ".")]
    pub output: PathBuf,
    /// Rig these mesh files with the pipeline (default options) and write
    /// `STEM.glb/.bvh/.json/.ply` for each instead of the procedural rigs;
    /// a file that fails is reported on stderr and skipped (exit 3 at the
    /// end if any failed).
    #[arg(long, num_args = 1..)]
    pub mesh: Vec<PathBuf>,
    /// Icosphere subdivisions (4 gives 2562 vertices).
    #[arg(long, default_value_t = 4)]
    pub subdivisions: u32,
}

/// The demo rig: positions, faces, skeleton.
pub fn capsule_rig(subdivisions: u32) -> (Vec<[f64; 3]>, Vec<[u32; 3]>, Skeleton) {
    reebrig::shapes::capsule_rig(0.2, 1.2, subdivisions)
}

/// The five-armed star: positions, faces, skeleton (root + 3 joints per arm).
pub fn star_rig(subdivisions: u32) -> (Vec<[f64; 3]>, Vec<[u32; 3]>, Skeleton) {
    let (p, faces) = reebrig::shapes::icosphere(1.0, subdivisions).into_parts();
    let arms: Vec<[f64; 3]> = (0..5)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 5.0;
            [a.cos(), 0.0, a.sin()]
        })
        .collect();
    let c = (35f64).to_radians().cos();
    let positions = p
        .iter()
        .map(|u| {
            let bump: f64 = arms
                .iter()
                .map(|a| {
                    let t = ((u[0] * a[0] + u[1] * a[1] + u[2] * a[2]) - c).max(0.0) / (1.0 - c);
                    t * t
                })
                .sum();
            let r = 0.35 + 0.9 * bump;
            [u[0] * r, u[1] * r * 0.6, u[2] * r]
        })
        .collect();
    let mut joints = vec![Joint::new("body", [0.0; 3], None)];
    for (k, a) in arms.iter().enumerate() {
        for (m, (part, d)) in [("base", 0.35), ("mid", 0.75), ("tip", 1.1)]
            .iter()
            .enumerate()
        {
            let parent = if m == 0 { 0 } else { joints.len() as u32 - 1 };
            joints.push(Joint::new(
                format!("arm{k}_{part}"),
                [a[0] * d, 0.0, a[2] * d],
                Some(JointId(parent)),
            ));
        }
    }
    (
        positions,
        faces,
        Skeleton::new(joints).expect("a valid tree"),
    )
}

/// The [`Skeleton`] of a creature's true skeleton: same joints, names and
/// parents; side from the words `left` / `right` in the name, twins from
/// [`reebrig::shapes::TrueSkeleton::twins`].
pub fn skeleton_from_true(t: &reebrig::shapes::TrueSkeleton) -> Skeleton {
    let mut joints: Vec<Joint> = (0..t.len())
        .map(|i| Joint {
            name: t.names[i].clone(),
            position: t.joints[i],
            parent: t.parents[i].map(|p| JointId(p as u32)),
            origin: JointOrigin::Template,
            twin: None,
            side: if t.names[i].contains("left") {
                Side::Left
            } else if t.names[i].contains("right") {
                Side::Right
            } else {
                Side::Center
            },
        })
        .collect();
    for (l, r) in t.twins() {
        joints[l].twin = Some(JointId(r as u32));
        joints[r].twin = Some(JointId(l as u32));
    }
    Skeleton::new(joints).expect("a true skeleton is parent-first with unique names")
}

/// Smooth demo weights: each bone (carried by its parent joint) within
/// `blend` of the nearest bone gets weight `(nearest + blend - d)^2`.
pub fn blended_bone_weights(
    positions: &[[f64; 3]],
    skeleton: &Skeleton,
    blend: f64,
) -> Result<reebrig::skin::SkinWeights, reebrig::skin::SkinError> {
    use reebrig::skin::point_segment_distance;
    let bones = skeleton.bones();
    let sparse: Vec<Vec<(JointId, f64)>> = positions
        .iter()
        .map(|&x| {
            let d: Vec<f64> = bones
                .iter()
                .map(|&(p, c)| {
                    point_segment_distance(
                        x,
                        skeleton.joint(p).position,
                        skeleton.joint(c).position,
                    )
                })
                .collect();
            let near = d.iter().copied().fold(f64::INFINITY, f64::min);
            bones
                .iter()
                .zip(&d)
                .filter(|(_, dk)| **dk < near + blend)
                .map(|(&(p, _), dk)| (p, (near + blend - dk).powi(2)))
                .collect()
        })
        .collect();
    reebrig::skin::SkinWeights::from_sparse(&sparse, skeleton.len())
}

fn rig_files(args: &Args, ctx: &Ctx) -> Result<(), Failure> {
    let mut failed = 0;
    for path in &args.mesh {
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "mesh".into());
        let result = (|| -> Result<usize, Failure> {
            let raw = reebrig::io::read_mesh(path).map_err(Failure::input)?;
            let r = reebrig::rig::rig(&raw, &reebrig::rig::RigOptions::default(), &mut |_| {})
                .map_err(Failure::input)?;
            let weights = reebrig::skin::SkinWeights::from_sparse(&r.weights, r.skeleton().len())
                .map_err(Failure::internal)?;
            write_all(
                &args.output,
                &stem,
                &raw.positions,
                &raw.faces,
                r.skeleton(),
                &weights,
            )?;
            Ok(r.skeleton().len())
        })();
        match result {
            Ok(_) if ctx.quiet => {}
            Ok(n) => eprintln!("{}: {n} joints -> {stem}.glb", path.display()),
            Err(f) => {
                eprintln!("{}: {:#}", path.display(), f.error);
                failed += 1;
            }
        }
    }
    if failed > 0 {
        return Err(Failure::input(anyhow::anyhow!(
            "{failed} of {} meshes failed",
            args.mesh.len()
        )));
    }
    Ok(())
}

/// Runs `reebrig demo-rig`.
pub fn run(args: Args, ctx: &Ctx) -> Result<(), Failure> {
    if !args.mesh.is_empty() {
        return rig_files(&args, ctx);
    }
    if args.subdivisions > 7 {
        return Err(Failure::input(anyhow::anyhow!(
            "--subdivisions {} is over 7",
            args.subdivisions
        )));
    }
    let (positions, faces, skeleton) = capsule_rig(args.subdivisions);
    let weights = reebrig::skin::nearest_bone_weights(&positions, &skeleton);
    write_all(
        &args.output,
        "demo",
        &positions,
        &faces,
        &skeleton,
        &weights,
    )?;
    let (positions, faces, skeleton) = star_rig(args.subdivisions);
    let weights = blended_bone_weights(&positions, &skeleton, 0.15).map_err(Failure::internal)?;
    write_all(
        &args.output,
        "star",
        &positions,
        &faces,
        &skeleton,
        &weights,
    )?;
    use reebrig::shapes::{CreatureParams, biped, demo, hand, octopus, quadruped};
    let p = CreatureParams::default();
    for (stem, c) in [
        ("quadruped", quadruped(&p)),
        ("biped", biped(&p)),
        ("hand", hand(&p)),
        ("octopus", octopus(8, &p)),
        ("creature", demo()),
    ] {
        let skeleton = skeleton_from_true(&c.skeleton);
        let positions = c.mesh.positions();
        let blend = 0.03 * c.mesh.diagonal();
        let weights =
            blended_bone_weights(positions, &skeleton, blend).map_err(Failure::internal)?;
        write_all(
            &args.output,
            stem,
            positions,
            c.mesh.faces(),
            &skeleton,
            &weights,
        )?;
    }
    Ok(())
}

fn write_all(
    d: &std::path::Path,
    stem: &str,
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    skeleton: &Skeleton,
    weights: &reebrig::skin::SkinWeights,
) -> Result<(), Failure> {
    let rig = Rig {
        positions,
        faces,
        skeleton,
        weights,
    };
    let o = ExportOptions::default();
    glb::write_glb(&d.join(format!("{stem}.glb")), &rig, &o).map_err(Failure::output)?;
    let b = bvh::BvhOptions {
        test_animation: true,
        ..Default::default()
    };
    bvh::write_bvh(&d.join(format!("{stem}.bvh")), &rig, &o, &b).map_err(Failure::output)?;
    json::write_json(&d.join(format!("{stem}.json")), &rig, &o, None).map_err(Failure::output)?;
    ply::write_ply(&d.join(format!("{stem}.ply")), &rig, &o).map_err(Failure::output)?;
    Ok(())
}
