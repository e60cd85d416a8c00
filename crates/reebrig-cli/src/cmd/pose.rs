//! `reebrig pose RIG.glb --rotate JOINT=AXIS,DEGREES ... [--dqs] -o posed.obj`:
//! reads a skinned GLB back ([`reebrig::io::read_skinned_glb`]), rotates
//! joints and writes the deformed mesh as OBJ (atomically), so that a user
//! or a test can see a bend.
//!
//! The GLB must have joints without rest rotation or scale and inverse
//! bind matrices equal to the inverse of the joints' world rest transforms,
//! which is what `reebrig` writes; other rigs are refused (exit 3) with a
//! message naming the joint. A `--rotate` of bad syntax is a usage error
//! (exit 2); one naming no joint of the rig is bad input (exit 3). Rotations are about the joint's rest position, their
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
    #[arg(long = "rotate", value_name = "JOINT=AXIS,DEGREES", value_parser = parse_rotation)]
    pub rotate: Vec<Rotation>,
    /// Dual quaternion skinning instead of linear blend skinning.
    #[arg(long)]
    pub dqs: bool,
    /// The posed mesh (OBJ).
    #[arg(short = 'o', long)]
    pub output: PathBuf,
}

/// One `--rotate JOINT=AXIS,DEGREES` as written: the joint is looked up in
/// the rig when it is read.
#[derive(Clone, Debug, PartialEq)]
pub struct Rotation {
    /// The joint's name or skin joint index, as given.
    pub joint: String,
    /// The rotation axis (not zero, not necessarily of unit length).
    pub axis: [f64; 3],
    /// The angle in degrees.
    pub degrees: f64,
}

/// Parses `JOINT=AXIS,DEGREES` (AXIS `x`, `y`, `z` or `a,b,c`); a bad
/// syntax is a usage error, reported by clap.
pub fn parse_rotation(spec: &str) -> Result<Rotation, String> {
    let (joint, rest) = spec
        .rsplit_once('=')
        .ok_or_else(|| format!("expected JOINT=AXIS,DEGREES, got {spec:?}"))?;
    let parts: Vec<&str> = rest.split(',').map(str::trim).collect();
    let num = |s: &str| {
        s.parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("{s:?} is not a number (expected JOINT=AXIS,DEGREES)"))
    };
    let (axis, degrees) = match parts.as_slice() {
        [a, d] => {
            let axis = match a.to_ascii_lowercase().as_str() {
                "x" => [1.0, 0.0, 0.0],
                "y" => [0.0, 1.0, 0.0],
                "z" => [0.0, 0.0, 1.0],
                _ => return Err(format!("axis {a:?} is not x, y, z or a,b,c")),
            };
            (axis, num(d)?)
        }
        [a, b, c, d] => {
            let axis = [num(a)?, num(b)?, num(c)?];
            if axis == [0.0; 3] {
                return Err("the axis is zero".into());
            }
            (axis, num(d)?)
        }
        _ => {
            return Err(format!(
                "expected JOINT=AXIS,DEGREES with AXIS x, y, z or a,b,c, got {spec:?}"
            ));
        }
    };
    Ok(Rotation {
        joint: joint.to_string(),
        axis,
        degrees,
    })
}

/// The joint a `--rotate` names: a joint name, else a skin joint index.
fn resolve_joint(
    r: &Rotation,
    skeleton: &Skeleton,
    skin_joints: &[JointId],
) -> anyhow::Result<JointId> {
    let joint = r.joint.as_str();
    if let Some(j) = skeleton.find(joint) {
        return Ok(j);
    }
    match joint.parse::<usize>() {
        Ok(k) if k < skin_joints.len() => Ok(skin_joints[k]),
        _ => {
            let known: Vec<&str> = skeleton
                .joints()
                .iter()
                .take(12)
                .map(|j| j.name.as_str())
                .collect();
            bail!(
                "--rotate {joint}=...: no joint named {joint:?} (and not an index below {}); joints: {}{}",
                skeleton.len(),
                known.join(", "),
                if skeleton.len() > 12 { ", ..." } else { "" }
            );
        }
    }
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
    for r in &args.rotate {
        let j = resolve_joint(r, &rig.skeleton, &rig.skin_joints).map_err(Failure::input)?;
        pose.rotate(j, r.axis, r.degrees).map_err(Failure::input)?;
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
