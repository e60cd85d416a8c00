//! `reebrig batch DIR [-o OUTDIR] [--jobs N]`: rig every mesh of a folder
//! in parallel, never stopping at a bad file; a TSV and a JSON report.

use super::pipeline::read;
use crate::{Ctx, Failure};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use reebrig::export::{ExportOptions, Rig as ExportRig, glb};
use reebrig::skin::SkinWeights;
use serde_json::json;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `reebrig batch`.
#[derive(clap::Args)]
pub struct Args {
    /// The folder of meshes (OBJ, OFF, PLY, STL, glTF, GLB).
    pub dir: PathBuf,
    /// Where the GLBs and the reports go (created if missing).
    #[arg(short, long, default_value = "rigs")]
    pub output: PathBuf,
    /// Meshes rigged at once. Default: the number of cores.
    #[arg(long)]
    pub jobs: Option<usize>,
}

const EXTENSIONS: [&str; 6] = ["obj", "off", "ply", "stl", "gltf", "glb"];

fn one(path: &Path, outdir: &Path) -> serde_json::Value {
    let file = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let start = Instant::now();
    let res = std::panic::catch_unwind(|| -> Result<serde_json::Value, String> {
        let raw = read(path).map_err(|f| format!("{:#}", f.error))?;
        // The defaults of `reebrig rig` (the library's).
        let opts = reebrig::rig::RigOptions::default();
        let r = reebrig::rig::rig(&raw, &opts, &mut |_| {}).map_err(|e| e.to_string())?;
        let w =
            SkinWeights::from_sparse(&r.weights, r.skeleton().len()).map_err(|e| e.to_string())?;
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let out = outdir.join(format!("{stem}.glb"));
        let er = ExportRig {
            positions: &raw.positions,
            faces: &raw.faces,
            skeleton: r.skeleton(),
            weights: &w,
        };
        // As `reebrig rig` by default: the up the template found turned to +Y.
        let eo = reebrig::rig::named::with_found_up(&ExportOptions::default(), &r.morphology);
        glb::write_glb(&out, &er, &eo).map_err(|e| e.to_string())?;
        let stages: serde_json::Map<String, serde_json::Value> = r
            .timings
            .iter()
            .map(|(s, t)| (s.name().to_string(), json!(t)))
            .collect();
        let sk = r.skeleton();
        let inside = sk
            .joints()
            .iter()
            .filter(|j| reebrig::mesh::winding_number(&raw.positions, &raw.faces, j.position) > 0.5)
            .count() as f64
            / sk.len() as f64;
        Ok(json!({
            "vertices": raw.positions.len(),
            "inside": inside,
            "twins": sk.joints().iter().filter(|j| j.twin.is_some()).count() / 2,
            "joints": r.skeleton().len(),
            "leaves": r.skeleton().leaves().len(),
            "loops": r.graph.loops(),
            "seconds": stages,
            "warnings": r.warnings,
            "path": r.path.kind.name(),
            "path_reason": r.path.reason,
            "proxy_vertices": r.proxy.as_ref().map(|p| p.mesh.num_vertices()),
            "morphology": r.morphology,
            "glb": out.file_name().map(|s| s.to_string_lossy().into_owned()),
        }))
    });
    let mut v = match res {
        Ok(Ok(v)) => v,
        Ok(Err(e)) => json!({ "error": e }),
        Err(_) => json!({ "error": "internal error (panic); this is a bug, please report it" }),
    };
    v["file"] = json!(file);
    v["ok"] = json!(v.get("error").is_none());
    v["total_seconds"] = json!(start.elapsed().as_secs_f64());
    v
}

/// Runs `reebrig batch`.
/// With `--quiet`: no progress bar, only the summary line.
pub fn run(args: Args, ctx: &Ctx) -> Result<(), Failure> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(&args.dir)
        .map_err(|e| Failure::input(anyhow::anyhow!("{}: {e}", args.dir.display())))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.is_file()
                && p.extension()
                    .and_then(|e| e.to_str())
                    .is_some_and(|e| EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
        })
        .collect();
    files.sort();
    std::fs::create_dir_all(&args.output)
        .map_err(|e| Failure::output(anyhow::anyhow!("{}: {e}", args.output.display())))?;
    let bar = if !ctx.quiet && std::io::stderr().is_terminal() {
        let b = ProgressBar::new(files.len() as u64);
        b.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} {msg} [{elapsed}]")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        Some(b)
    } else {
        None
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.jobs.unwrap_or(0))
        .build()
        .map_err(Failure::internal)?;
    let reports: Vec<serde_json::Value> = pool.install(|| {
        files
            .par_iter()
            .map(|p| {
                let r = one(p, &args.output);
                if let Some(b) = &bar {
                    b.inc(1);
                    b.set_message(r["file"].as_str().unwrap_or("").to_string());
                }
                r
            })
            .collect()
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let mut tsv = String::from(
        "file\tok\tvertices\tjoints\tleaves\ttwins\tinside\tloops\tseconds\twarnings_or_error\tpath\tproxy_vertices\n",
    );
    for r in &reports {
        let note = match r.get("error") {
            Some(e) => e.as_str().unwrap_or("").to_string(),
            None => r["warnings"]
                .as_array()
                .map(|w| {
                    w.iter()
                        .filter_map(|x| x.as_str())
                        .collect::<Vec<_>>()
                        .join("; ")
                })
                .unwrap_or_default(),
        };
        tsv.push_str(&format!(
            "{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{:.3}\t{}\t{}\t{}\n",
            r["file"].as_str().unwrap_or(""),
            r["ok"],
            r.get("vertices").map(|x| x.to_string()).unwrap_or_default(),
            r.get("joints").map(|x| x.to_string()).unwrap_or_default(),
            r.get("leaves").map(|x| x.to_string()).unwrap_or_default(),
            r.get("twins").map(|x| x.to_string()).unwrap_or_default(),
            r.get("inside")
                .and_then(|x| x.as_f64())
                .map(|x| format!("{x:.2}"))
                .unwrap_or_default(),
            r.get("loops").map(|x| x.to_string()).unwrap_or_default(),
            r["total_seconds"].as_f64().unwrap_or(0.0),
            note.replace(['\t', '\n'], " "),
            r.get("path").and_then(|x| x.as_str()).unwrap_or(""),
            r.get("proxy_vertices")
                .and_then(|x| x.as_u64())
                .map(|x| x.to_string())
                .unwrap_or_default(),
        ));
    }
    let failed = reports.iter().filter(|r| r["ok"] == json!(false)).count();
    reebrig::io::atomic_write(&args.output.join("report.tsv"), |w| {
        std::io::Write::write_all(w, tsv.as_bytes())
    })
    .map_err(Failure::output)?;
    let js =
        serde_json::to_string_pretty(&json!({ "files": reports })).map_err(Failure::internal)?;
    reebrig::io::atomic_write(&args.output.join("report.json"), |w| {
        std::io::Write::write_all(w, js.as_bytes())
    })
    .map_err(Failure::output)?;
    println!(
        "batch: {} rigged, {} failed; reports in {}",
        reports.len() - failed,
        failed,
        args.output.join("report.tsv").display()
    );
    Ok(())
}
