//! `reebrig skin MESH --skeleton RIG -o OUT.glb [--rig-txt OUT.txt] [--json
//! OUT.json] [--weights heat|nearest] [--max-influences 4] [--tip-weights]
//! [--quiet]`: skin weights for a skeleton the user already has
//! ([`reebrig::skin::bind`]).
//!
//! RIG is RigNet's text (`.txt`), TGF (`.tgf`), reebrig's rig JSON
//! (`.json`) or a skinned GLB (`.glb`: its skeleton is kept, its weights
//! replaced). The joint names and order of RIG are kept in every output
//! (the GLB lists a skeleton whose parents come after their children in
//! parent-first order instead, as the exporter requires). The mesh and the
//! skeleton must be in the same frame and units: a skeleton that does not
//! fit the mesh is refused (exit 3) and nothing is written; `--fit` first
//! scales a skeleton in other units (m, cm, mm, inches, feet) to the
//! mesh's ([`reebrig::skin::bind::fit_units`]).

use crate::{Ctx, Failure};
use reebrig::export::{ExportOptions, Rig as ExportRig, glb, json};
use reebrig::io::read_skeleton_without_weights;
use reebrig::io::rignet::{SkeletonRig, write_rig_text};
use reebrig::skin::bind::{
    BindDomain, BindError, BindMethod, BranchBones, SkinOptions, bind, export_skin, fit_units,
};
use std::path::PathBuf;

/// Arguments of `reebrig skin`.
#[derive(clap::Args)]
pub struct Args {
    /// The mesh (OBJ, OFF, PLY, STL, glTF/GLB), any triangle soup.
    pub mesh: PathBuf,
    /// The skeleton: RigNet .txt, .tgf, reebrig's .json or a skinned .glb.
    #[arg(long, value_name = "RIG")]
    pub skeleton: PathBuf,
    /// The skinned glTF binary to write.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Also write the rig in RigNet's text format (one skin line per
    /// vertex of MESH, joints in RIG's order).
    #[arg(long, value_name = "FILE")]
    pub rig_txt: Option<PathBuf>,
    /// Also write the skeleton, the weights and the report as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// How the weights are computed.
    #[arg(long, value_enum, default_value_t = WeightsArg::Heat)]
    pub weights: WeightsArg,
    /// Where they are computed.
    #[arg(long, value_enum, default_value_t = DomainArg::Welded)]
    pub domain: DomainArg,
    /// Most joints per vertex (glTF's JOINTS_0 holds 4).
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u8).range(1..=4))]
    pub max_influences: u8,
    /// Give the tips (joints without child, such as `*_end`) a region of
    /// their own (RigNet's convention); by default a joint is a bone head.
    #[arg(long)]
    pub tip_weights: bool,
    /// The bones of a joint with several children.
    #[arg(long, value_enum, default_value_t = BranchArg::Aligned)]
    pub branch_bones: BranchArg,
    /// Separate pieces of the mesh smaller than this fraction of its
    /// diagonal follow one joint (0: none).
    #[arg(long, default_value_t = SkinOptions::default().piece_fraction)]
    pub piece_fraction: f64,
    /// Proxy cells along the longest side (--domain proxy).
    #[arg(long, default_value_t = SkinOptions::default().resolution,
          value_parser = clap::value_parser!(u32).range(8..=1024))]
    pub resolution: u32,
    /// Heat weights below half of this are dropped, those up to it ramped
    /// down (Blender's 0.05), per bone, before normalizing.
    #[arg(long, default_value_t = SkinOptions::default().heat.threshold)]
    pub heat_threshold: f64,
    /// The heat constant c of H = c / d^2 (Blender's and Pinocchio's 1).
    #[arg(long, default_value_t = SkinOptions::default().heat.c)]
    pub heat_c: f64,
    /// The skeleton may be in other units than the mesh (m, cm, mm,
    /// inches, feet): scale it by the factor that puts the most joints
    /// inside the mesh (outputs use the scaled skeleton).
    #[arg(long)]
    pub fit: bool,
    /// Welded meshes with more vertices than this are simplified for the
    /// heat solve, the weights blended back to every vertex (0: never).
    #[arg(long, default_value_t = SkinOptions::default().coarse.above)]
    pub coarse_above: usize,
    /// Vertices aimed at on the simplified mesh.
    #[arg(long, default_value_t = SkinOptions::default().coarse.vertices as u32,
          value_parser = clap::value_parser!(u32).range(100..))]
    pub coarse_vertices: u32,
    /// Largest deviation of the simplified mesh, over the mesh's extent.
    #[arg(long, default_value_t = SkinOptions::default().coarse.error)]
    pub coarse_error: f64,
}

/// `--weights`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum WeightsArg {
    /// Bone heat: diffusion from the nearest visible bone, smooth across joints.
    Heat,
    /// Each vertex follows the nearest bone it sees, rigidly.
    Nearest,
}

/// `--branch-bones`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum BranchArg {
    /// One bone to each child.
    All,
    /// One bone, to the child with the largest subtree.
    Largest,
    /// One bone, to the child most in line with the joint's own bone (at
    /// the root: the largest subtree).
    Aligned,
    /// One bone, to the mean of the children.
    Mean,
}

/// `--domain`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum DomainArg {
    /// A watertight proxy of the asset (any soup; weights transferred back).
    Proxy,
    /// The mesh itself with vertices at equal positions welded.
    Welded,
}

/// The library's options from the command line.
fn options(args: &Args) -> SkinOptions {
    SkinOptions {
        method: match args.weights {
            WeightsArg::Heat => BindMethod::Heat,
            WeightsArg::Nearest => BindMethod::Nearest,
        },
        domain: match args.domain {
            DomainArg::Proxy => BindDomain::Proxy,
            DomainArg::Welded => BindDomain::Welded,
        },
        max_influences: args.max_influences as usize,
        tip_weights: args.tip_weights,
        branch_bones: match args.branch_bones {
            BranchArg::All => BranchBones::All,
            BranchArg::Largest => BranchBones::Largest,
            BranchArg::Aligned => BranchBones::Aligned,
            BranchArg::Mean => BranchBones::Mean,
        },
        piece_fraction: args.piece_fraction,
        resolution: args.resolution,
        heat: reebrig::skin::heat::HeatWeightOptions {
            c: args.heat_c,
            threshold: args.heat_threshold,
        },
        coarse: reebrig::skin::coarse::CoarseOptions {
            above: args.coarse_above,
            vertices: args.coarse_vertices as usize,
            error: args.coarse_error,
        },
    }
}

/// Runs `reebrig skin`.
pub fn run(args: Args, ctx: &Ctx) -> Result<(), Failure> {
    let raw = reebrig::io::read_mesh(&args.mesh).map_err(Failure::input)?;
    let mut rig = read_skeleton_without_weights(&args.skeleton).map_err(Failure::input)?;
    let over = || format!("{} over {}", args.skeleton.display(), args.mesh.display());
    if args.fit {
        let Some((factor, scaled)) = fit_units(&rig, &raw.positions, &raw.faces) else {
            return Err(Failure::input(anyhow::anyhow!(
                "{}: no change of units (m, cm, mm, inches, feet) puts a quarter of the joints inside the mesh: give the skeleton made for this mesh, in its frame",
                over()
            )));
        };
        if factor != 1.0 && !ctx.quiet {
            eprintln!("--fit: the skeleton scaled by {factor} to the mesh's units");
        }
        rig = scaled;
    }
    let bound = bind(&raw.positions, &raw.faces, &rig, &options(&args)).map_err(|e| match e {
        BindError::Heat(_) => Failure::internal(e),
        BindError::JointFarFromMesh { .. }
        | BindError::SkeletonTooSmall { .. }
        | BindError::SkeletonOutside { .. }
            if !args.fit =>
        {
            Failure::input(anyhow::Error::new(e).context(format!(
                "{} (if only the units differ, --fit scales the skeleton to the mesh's)",
                over()
            )))
        }
        _ => Failure::input(anyhow::Error::new(e).context(over())),
    })?;
    // The exporter's skeleton is parent-first: the rig's own order when it
    // is (RigNet's files, reebrig's, glTF's usually are).
    let (sk, weights) = export_skin(&rig, &bound.weights).map_err(Failure::internal)?;
    let er = ExportRig {
        positions: &raw.positions,
        faces: &raw.faces,
        skeleton: &sk,
        weights: &weights,
    };
    let eo = ExportOptions::default();
    glb::write_glb(&args.output, &er, &eo).map_err(Failure::output)?;
    if let Some(p) = &args.rig_txt {
        let text = SkeletonRig::try_new(
            rig.names().to_vec(),
            rig.positions().to_vec(),
            rig.parents().to_vec(),
            Some(bound.weights.clone()),
        )
        .map_err(Failure::internal)?;
        write_rig_text(p, &text).map_err(Failure::output)?;
    }
    if let Some(p) = &args.json {
        let report = serde_json::to_value(&bound.report).map_err(Failure::internal)?;
        json::write_json_with(p, &er, &eo, &[("skin", &report)]).map_err(Failure::output)?;
    }
    if !ctx.quiet {
        let r = &bound.report;
        println!(
            "Skinned {}: {} vertices, {} joints; {} domain of {} vertices{}, {} unseen, {} rigid piece(s), {} of {} joints inside; {:.2} s in all. Wrote {}.",
            args.mesh.display(),
            raw.positions.len(),
            rig.len(),
            r.domain,
            r.domain_vertices,
            if r.resolution > 0 {
                format!(" (resolution {})", r.resolution)
            } else {
                String::new()
            },
            r.unseen,
            r.rigid_pieces,
            r.joints_inside,
            rig.len(),
            ctx.start.elapsed().as_secs_f64(),
            args.output.display()
        );
    }
    Ok(())
}
