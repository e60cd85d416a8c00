//! `reebrig rig MESH [-o rig.glb] [--bvh rig.bvh] [--json rig.json] [--rig-txt
//! rig.txt] [--ply rig.ply] [--svg rig.svg] [pipeline options] [--quiet]`: the
//! main job.

use super::pipeline::PipelineArgs;
use super::skeleton::write_skeleton_svg;
use crate::{Ctx, Failure};
use indicatif::{ProgressBar, ProgressStyle};
use reebrig::export::{ExportOptions, Rig as ExportRig, bvh, glb, ply};
use reebrig::io::rignet::{SkeletonRig, write_rig_text};
use reebrig::mesh::RawMesh;
use reebrig::rig::named::parse_scale;
use reebrig::rig::{Rig, RigOptions, Stage, WeightMethod, rig};
use reebrig::skin::SkinWeights;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Arguments of `reebrig rig`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub pipeline: PipelineArgs,
    /// The skinned glTF binary to write. Default: MESH's name with `.glb`
    /// in the current folder (`demo.glb` for the demo).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Also write the skeleton as BVH (rest pose, plus a test animation
    /// bending every joint with --bvh-animation).
    #[arg(long)]
    pub bvh: Option<PathBuf>,
    /// Add the test animation to the BVH.
    #[arg(long)]
    pub bvh_animation: bool,
    /// Also write the skeleton and weights as JSON, in MESH's own
    /// coordinates and units whatever --up and --scale say (as --rig-txt);
    /// `-` prints it alone on standard output.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Also write the rig in RigNet's text format (joints, root, hier, one
    /// skin line per vertex of MESH), in MESH's own coordinates and units
    /// whatever --up and --scale say, so it overlays the mesh as read.
    #[arg(long, value_name = "FILE")]
    pub rig_txt: Option<PathBuf>,
    /// Also write the mesh coloured by main bone (PLY).
    #[arg(long)]
    pub ply: Option<PathBuf>,
    /// Also write a picture of the skeleton in three views (SVG).
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Skin weights.
    #[arg(long, value_enum, default_value_t = WeightsArg::BoneHeat)]
    pub weights: WeightsArg,
    /// The mesh's up axis (the GLB, BVH and PLY are turned to +Y up).
    #[arg(long, value_enum, default_value_t = UpArg::Auto)]
    pub up: UpArg,
    /// Scale applied to the GLB, BVH and PLY (0.01 turns centimetres into
    /// metres); --json and --rig-txt stay in MESH's units.
    #[arg(long, default_value_t = 1.0, value_parser = parse_scale)]
    pub scale: f64,
}

/// `--weights`: how the skin weights are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum WeightsArg {
    /// Bone heat on the rig's own skeleton, as `reebrig skin` computes it.
    BoneHeat,
    /// Diffusion from the bones, seeded by the sweep.
    Heat,
    /// The sweep's binding blended along the field across each joint.
    Blend,
    /// Each vertex follows one joint.
    Rigid,
}

/// `--up`: the mesh's up axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum UpArg {
    /// The up the biped or quadruped template found, snapped to the
    /// nearest axis (+Y when no template applied).
    Auto,
    /// +Y (glTF's): written as is.
    Y,
    /// +Z: rotated to +Y up in the files written.
    Z,
}

/// The rig's weights as the export type.
pub fn export_weights(r: &Rig) -> Result<SkinWeights, Failure> {
    SkinWeights::from_sparse(&r.weights, r.skeleton().len()).map_err(Failure::internal)
}

/// The file frame from `--up` and `--scale`.
pub fn export_options(args: &Args) -> ExportOptions {
    ExportOptions {
        transform: match args.up {
            UpArg::Auto | UpArg::Y => None,
            UpArg::Z => Some(reebrig::export::Z_UP_TO_Y_UP),
        },
        scale: args.scale,
    }
}

/// The library's options from the flags of `reebrig rig`.
pub fn rig_options(args: &Args) -> RigOptions {
    let mut opts = args.pipeline.options();
    opts.weights = match args.weights {
        WeightsArg::BoneHeat => WeightMethod::BoneHeat,
        WeightsArg::Heat => WeightMethod::Heat,
        WeightsArg::Blend => WeightMethod::Blend,
        WeightsArg::Rigid => WeightMethod::Rigid,
    };
    opts
}

/// Writes every file asked for; the GLB always.
pub fn write_outputs(
    raw: &RawMesh,
    r: &Rig,
    glb_path: &Path,
    extra: &Args,
    eo: &ExportOptions,
) -> Result<(), Failure> {
    let weights = export_weights(r)?;
    let er = ExportRig {
        positions: &raw.positions,
        faces: &raw.faces,
        skeleton: r.skeleton(),
        weights: &weights,
    };
    glb::write_glb(glb_path, &er, eo).map_err(Failure::output)?;
    if let Some(p) = &extra.bvh {
        let bo = bvh::BvhOptions {
            test_animation: extra.bvh_animation,
            ..bvh::BvhOptions::default()
        };
        bvh::write_bvh(p, &er, eo, &bo).map_err(Failure::output)?;
    }
    if let Some(p) = &extra.json {
        // As --rig-txt: in the mesh's own frame, so it overlays the mesh as
        // read (RigNet's convention); only the GLB, BVH and PLY are framed.
        let text = r.json_string(&er).map_err(Failure::internal)?;
        super::emit_json(p, &text)?;
    }
    if let Some(p) = &extra.rig_txt {
        // The skeleton and the weights are in the mesh's own frame (one row
        // per vertex as read); RigNet's files are read over the mesh as is.
        let text = SkeletonRig::from_skeleton(r.skeleton(), Some(&r.weights))
            .map_err(Failure::internal)?;
        write_rig_text(p, &text).map_err(Failure::output)?;
    }
    if let Some(p) = &extra.ply {
        ply::write_ply(p, &er, eo).map_err(Failure::output)?;
    }
    if let Some(p) = &extra.svg {
        write_skeleton_svg(p, r)?;
    }
    Ok(())
}

/// Runs the pipeline with a spinner per stage on a terminal.
pub fn run_pipeline(raw: &RawMesh, opts: &RigOptions, show: bool) -> Result<Rig, Failure> {
    let bar = if show {
        let b = ProgressBar::new_spinner();
        b.set_style(
            ProgressStyle::with_template("{spinner} {prefix:>9} {msg} [{elapsed}]")
                .unwrap_or_else(|_| ProgressStyle::default_spinner()),
        );
        b.enable_steady_tick(Duration::from_millis(100));
        Some(b)
    } else {
        None
    };
    let mut stage_no = 0;
    let result = rig(raw, opts, &mut |s: Stage| {
        stage_no += 1;
        if let Some(b) = &bar {
            b.set_prefix(format!("[{stage_no}/8]"));
            b.set_message(s.name());
        }
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    result.map_err(Failure::input)
}

/// The one-paragraph summary; `seconds`: the wall time of the command.
pub fn summary(name: &str, r: &Rig, out: &Path, seconds: f64) -> String {
    let sk = r.skeleton();
    let times: Vec<String> = r
        .timings
        .iter()
        .map(|(s, t)| format!("{} {:.0} ms", s.name(), t * 1e3))
        .collect();
    let mut s = format!(
        "Rigged {name}: {} vertices, {} joints, {} bones, {} tips, {} twin pairs, {} loop(s) in the contour graph; {:.2} s in all ({}). Wrote {}.",
        r.weights.len(),
        sk.len(),
        sk.bones().len(),
        sk.leaves().len(),
        sk.joints().iter().filter(|j| j.twin.is_some()).count() / 2,
        r.graph.loops(),
        seconds,
        times.join(", "),
        out.display()
    );
    s.push_str(&format!(
        "\npath: {} ({})",
        r.path.kind.name(),
        r.path.reason
    ));
    let m = &r.morphology;
    s.push_str(&format!(
        "\nMorphology: {:?}, template {}, head {} (confidence {:.2}{})",
        m.class,
        m.template,
        m.head.how,
        m.head.confidence,
        if m.rerun {
            ", rerun with the head as source"
        } else {
            ""
        }
    ));
    if let (Some(p), Some(a)) = (m.dot_pelvis, m.dot_shoulders) {
        s.push_str(&format!(", |N_P.dos| {p:.2}, |N_A.dos| {a:.2}"));
    }
    s.push('.');
    for w in &r.warnings {
        s.push_str(&format!("\nwarning: {w}"));
    }
    s
}

/// Runs `reebrig rig`.
pub fn run(mut args: Args, ctx: &Ctx) -> Result<(), Failure> {
    let opts = rig_options(&args);
    let (raw, name) = args.pipeline.load()?;
    let out = args.output.take().unwrap_or_else(|| {
        let stem = args
            .pipeline
            .mesh
            .as_ref()
            .and_then(|p| p.file_stem())
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "demo".into());
        PathBuf::from(format!("{stem}.glb"))
    });
    let show = !ctx.quiet && std::io::stderr().is_terminal();
    let r = run_pipeline(&raw, &opts, show)?;
    let eo = match args.up {
        UpArg::Auto => reebrig::rig::named::with_found_up(&export_options(&args), &r.morphology),
        UpArg::Y | UpArg::Z => export_options(&args),
    };
    write_outputs(&raw, &r, &out, &args, &eo)?;
    // With `--json -` standard output holds the JSON alone.
    if !ctx.quiet && args.json.as_deref() != Some(Path::new("-")) {
        let seconds = ctx.start.elapsed().as_secs_f64();
        println!("{}", summary(&name, &r, &out, seconds));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;
    use reebrig::rig::named::{NamedOptions, OPTIONS};

    #[derive(Parser)]
    struct Cmd {
        #[command(flatten)]
        args: Args,
    }

    /// What the options of a run are: the pipeline's, the files' and
    /// whether the up axis is found.
    type Both = (RigOptions, ExportOptions, bool);

    /// The options of `reebrig rig FLAGS` and of the library's named
    /// options given the same names and values.
    fn both(pairs: &[(&str, &str)]) -> (Both, Both) {
        let mut argv = vec!["rig".to_string()];
        for (k, v) in pairs {
            argv.push(format!("--{k}"));
            argv.push(v.to_string());
        }
        let cmd = Cmd::try_parse_from(&argv).unwrap_or_else(|e| panic!("{argv:?}: {e}"));
        let named = NamedOptions::from_pairs(pairs.iter().copied()).unwrap();
        (
            (
                rig_options(&cmd.args),
                export_options(&cmd.args),
                cmd.args.up == UpArg::Auto,
            ),
            (named.rig, named.export, named.up_auto),
        )
    }

    #[test]
    fn the_flags_and_the_named_options_agree() {
        let (cli, lib) = both(&[]);
        assert_eq!(cli, lib, "defaults");
        for o in OPTIONS {
            if let Some(d) = o.default {
                let (cli, lib) = both(&[(o.name, d)]);
                assert_eq!(cli, lib, "{} = {d}", o.name);
            }
        }
        for pairs in [
            &[("features", "3,1,2"), ("source", "5")][..],
            &[("features", "0:1:2,3:4:5"), ("head", "1:1:1")],
            &[("head", "4"), ("template", "biped"), ("names", "mixamo")],
            &[("laplacian", "cotan"), ("alpha", "0.25"), ("beta", "0.5")],
            &[
                ("laplacian", "delaunay"),
                ("spatial-beta", "0"),
                ("sigma", "0.2"),
            ],
            &[("subdivide", "gamma=0.3"), ("root", "0:-1:2")],
            &[
                ("subdivide", "arcs=1,4"),
                ("proxy", "always"),
                ("pieces", "ignore"),
            ],
            &[
                ("proxy", "never"),
                ("proxy-resolution", "256"),
                ("vertex-budget", "5"),
            ],
            &[
                ("template", "none"),
                ("weights", "blend"),
                ("up", "z"),
                ("scale", "0.01"),
            ],
            &[
                ("template", "quadruped"),
                ("weights", "rigid"),
                ("subdivide", "auto"),
            ],
        ] {
            let (cli, lib) = both(pairs);
            assert_eq!(cli, lib, "{pairs:?}");
        }
    }
}
