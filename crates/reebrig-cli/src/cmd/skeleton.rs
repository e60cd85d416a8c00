//! `reebrig skeleton MESH [pipeline options] [--json] [-o skeleton.svg]`.

use super::pipeline::PipelineArgs;
use crate::{Ctx, Failure};
use reebrig::rig::{Rig, rig};
use serde_json::json;
use std::path::{Path, PathBuf};

/// Arguments of `reebrig skeleton`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub pipeline: PipelineArgs,
    /// Print the skeleton as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write a picture: the skeleton over the mesh in three views (SVG).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

/// The skeleton JSON (keys read by outside tools: keep them stable).
pub fn skeleton_json(r: &Rig) -> serde_json::Value {
    let sk = r.skeleton();
    let joints: Vec<_> = sk
        .joints()
        .iter()
        .map(|j| {
            json!({
                "name": j.name,
                "position": j.position,
                "parent": j.parent.map(|p| p.0),
                "twin": j.twin.map(|t| t.0),
                "side": j.side,
                "origin": j.origin,
            })
        })
        .collect();
    json!({
        "joints": joints,
        "symmetry": r.symmetry_json(),
        "leaves": sk.leaves().len(),
        "loops": r.graph.loops(),
        "warnings": r.warnings,
        "morphology": r.morphology,
    })
}

/// Writes the picture of the rig's skeleton over its mesh in three views
/// (SVG, atomically; exit code 4 when it cannot be written).
pub fn write_skeleton_svg(path: &Path, r: &Rig) -> Result<(), Failure> {
    let svg = reebrig::view::skeleton_svg(
        r.mesh().positions(),
        r.mesh().faces(),
        r.skeleton(),
        &Default::default(),
    );
    reebrig::io::atomic_write(path, |w| std::io::Write::write_all(w, svg.as_bytes()))
        .map_err(Failure::output)
}

/// Runs `reebrig skeleton`.
pub fn run(args: Args, ctx: &Ctx) -> Result<(), Failure> {
    let opts = args.pipeline.options();
    let (raw, name) = args.pipeline.load()?;
    let r = rig(&raw, &opts, &mut |_| {}).map_err(Failure::input)?;
    if let Some(out) = &args.output {
        write_skeleton_svg(out, &r)?;
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&skeleton_json(&r)).map_err(Failure::internal)?
        );
    } else if !ctx.quiet {
        let sk = r.skeleton();
        println!(
            "{name}: {} joints, {} bones, {} tips, {} twin pairs, {:.3} s, {} path ({})",
            sk.len(),
            sk.bones().len(),
            sk.leaves().len(),
            sk.joints().iter().filter(|j| j.twin.is_some()).count() / 2,
            ctx.start.elapsed().as_secs_f64(),
            r.path.kind.name(),
            r.path.reason
        );
        for w in &r.warnings {
            println!("warning: {w}");
        }
        if let Some(out) = &args.output {
            println!("picture written to {}", out.display());
        }
    }
    Ok(())
}
