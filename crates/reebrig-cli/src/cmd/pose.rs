//! `reebrig pose RIG.glb --rotate JOINT=AXIS,DEGREES ... [--dqs] -o posed.obj`:
//! reads a skinned GLB back ([`reebrig::io::read_skinned_glb`]), rotates
//! joints and writes the deformed mesh as OBJ (atomically), so that a user
//! or a test can see a bend.
//!
//! The GLB must have joints without rest rotation or scale and inverse
//! bind matrices equal to the inverse of the joints' world rest transforms,
//! which is what `reebrig` writes; other rigs are refused (exit 3) with a
//! message naming the joint. Rotations are about the joint's rest position, their
//! axis in the file's frame; several `--rotate` on one joint compose in
//! order.

use crate::{Ctx, Failure};
use anyhow::{anyhow, bail};
use reebrig::io::read_skinned_glb;
use reebrig::pose::{Pose, deform_dqs, deform_lbs};
use reebrig::skeleton::{JointId, Skeleton};
use std::path::{Path, PathBuf};

/// Arguments of `reebrig pose`.
#[derive(clap::Args)]
pub struct Args {
    /// The skinned GLB (as written by `reebrig`).
    pub rig: PathBuf,
    /// A rotation: JOINT=AXIS,DEGREES where JOINT is a joint name or skin
    /// joint index and AXIS is x, y, z or a vector a,b,c
    /// (e.g. `spine=z,45` or `2=1,0,1,-30`). Repeatable.
    #[arg(long = "rotate", value_name = "JOINT=AXIS,DEGREES")]
    pub rotate: Vec<String>,
    /// Dual quaternion skinning instead of linear blend skinning.
    #[arg(long)]
    pub dqs: bool,
    /// The posed mesh (OBJ).
    #[arg(short = 'o', long)]
    pub output: PathBuf,
}

/// Parses `JOINT=AXIS,DEGREES` into (joint, axis, degrees).
pub fn parse_rotation(
    spec: &str,
    skeleton: &Skeleton,
    skin_joints: &[JointId],
) -> anyhow::Result<(JointId, [f64; 3], f64)> {
    let (joint, rest) = spec
        .rsplit_once('=')
        .ok_or_else(|| anyhow!("--rotate {spec:?}: expected JOINT=AXIS,DEGREES"))?;
    let j = match skeleton.find(joint) {
        Some(j) => j,
        None => match joint.parse::<usize>() {
            Ok(k) if k < skin_joints.len() => skin_joints[k],
            _ => {
                let known: Vec<&str> = skeleton
                    .joints()
                    .iter()
                    .take(12)
                    .map(|j| j.name.as_str())
                    .collect();
                bail!(
                    "--rotate {spec:?}: no joint named {joint:?} (and not an index below {}); joints: {}{}",
                    skeleton.len(),
                    known.join(", "),
                    if skeleton.len() > 12 { ", ..." } else { "" }
                );
            }
        },
    };
    let parts: Vec<&str> = rest.split(',').map(str::trim).collect();
    let num = |s: &str| {
        s.parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| anyhow!("--rotate {spec:?}: {s:?} is not a number"))
    };
    let (axis, deg) = match parts.as_slice() {
        [a, d] => {
            let axis = match a.to_ascii_lowercase().as_str() {
                "x" => [1.0, 0.0, 0.0],
                "y" => [0.0, 1.0, 0.0],
                "z" => [0.0, 0.0, 1.0],
                _ => bail!("--rotate {spec:?}: axis {a:?} is not x, y, z or a,b,c"),
            };
            (axis, num(d)?)
        }
        [a, b, c, d] => {
            let axis = [num(a)?, num(b)?, num(c)?];
            if axis == [0.0; 3] {
                bail!("--rotate {spec:?}: the axis is zero");
            }
            (axis, num(d)?)
        }
        _ => bail!("--rotate {spec:?}: expected JOINT=AXIS,DEGREES with AXIS x, y, z or a,b,c"),
    };
    Ok((j, axis, deg))
}

fn read_file(path: &Path) -> Result<Vec<u8>, Failure> {
    std::fs::read(path).map_err(|e| Failure::input(anyhow!("{}: {e}", path.display())))
}

/// Runs `reebrig pose`.
/// Prints nothing (so `--quiet` changes nothing).
pub fn run(args: Args, _ctx: &Ctx) -> Result<(), Failure> {
    let bytes = read_file(&args.rig)?;
    let rig = read_skinned_glb(&bytes)
        .map_err(|e| Failure::input(anyhow!(e).context(args.rig.display().to_string())))?;
    let mut pose = Pose::rest(rig.skeleton.len());
    for spec in &args.rotate {
        let (j, axis, deg) =
            parse_rotation(spec, &rig.skeleton, &rig.skin_joints).map_err(Failure::input)?;
        pose.rotate(j, axis, deg).map_err(Failure::input)?;
    }
    let out = if args.dqs {
        deform_dqs(&rig.positions, &rig.weights, &rig.skeleton, &pose)
    } else {
        deform_lbs(&rig.positions, &rig.weights, &rig.skeleton, &pose)
    }
    .map_err(Failure::internal)?;
    reebrig::io::write_obj(&args.output, &out, &rig.faces).map_err(Failure::output)?;
    Ok(())
}
