//! `reebrig eval PRED REF [--mesh MESH] [--json FILE|-] [-q]`: RigNet's
//! measures between a predicted rig and a reference rig
//! ([`reebrig::eval`]); `reebrig eval --dataset DIR [--json FILE]`: rig
//! every `NAME.obj` of DIR that has a `NAME_rig.txt` with the default
//! options and compare, one table row per character, then the means.
//!
//! Rigs are RigNet text (`.txt`), TGF (`.tgf`) or reebrig's rig JSON
//! (`.json`), see [`reebrig::io::rignet`]. Distances are printed in percent
//! of the normalising length and written to JSON as fractions (the keys of
//! [`reebrig::eval::RigMetrics`]). In dataset mode the JSON is
//! `{"rows": [{"name", "class", "class_ref", "error", ...metrics}], "means": {...}}`;
//! a character that cannot be read or rigged gets its error in its row and
//! the run goes on. The skin measures are left out in dataset mode: our
//! joints and the artist's have different names.

use super::emit_json;
use crate::{Ctx, Failure};
use anyhow::anyhow;
use reebrig::eval::{RigMetrics, evaluate};
use reebrig::io::rignet::{SkeletonRig, read_skeleton};
use reebrig::mesh::RawMesh;
use serde::Serialize;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Arguments of `reebrig eval`.
#[derive(clap::Args)]
pub struct Args {
    /// The predicted rig (RigNet .txt, .tgf or reebrig's .json).
    #[arg(required_unless_present = "dataset", conflicts_with = "dataset")]
    pub pred: Option<PathBuf>,
    /// The reference rig (an artist's), same formats.
    #[arg(required_unless_present = "dataset", conflicts_with = "dataset")]
    pub reference: Option<PathBuf>,
    /// The mesh the rigs are for: its longest side normalises the
    /// distances (else the reference joints' longest side), and it gives
    /// `bones_inside`.
    #[arg(long, value_name = "MESH", conflicts_with = "dataset")]
    pub mesh: Option<PathBuf>,
    /// Rig and compare every NAME.obj of DIR that has a NAME_rig.txt.
    #[arg(long, value_name = "DIR")]
    pub dataset: Option<PathBuf>,
    /// Write the measures as JSON to FILE, or to stdout alone with `-`.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// With --dataset: rig with this option of `reebrig rig` (its flag's
    /// name without the dashes), e.g. `--set subdivide=auto`; repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE", requires = "dataset")]
    pub set: Vec<String>,
}

/// Runs `reebrig eval`.
pub fn run(args: Args, ctx: &Ctx) -> Result<(), Failure> {
    match &args.dataset {
        Some(dir) => run_dataset(dir, &args, ctx.quiet),
        None => run_pair(&args, ctx.quiet),
    }
}

/// Reads a mesh, as a bad-input failure.
fn read_mesh(path: &Path) -> Result<RawMesh, Failure> {
    reebrig::io::read_mesh(path).map_err(Failure::input)
}

/// Compares the two rigs of the command line.
fn run_pair(args: &Args, quiet: bool) -> Result<(), Failure> {
    let (Some(pred), Some(reference)) = (&args.pred, &args.reference) else {
        return Err(Failure::input(anyhow!(
            "give PRED and REF, or --dataset DIR"
        )));
    };
    let mesh = args.mesh.as_deref().map(read_mesh).transpose()?;
    let vertices = mesh.as_ref().map(|m| m.positions.len());
    let pred = read_skeleton(pred, vertices).map_err(Failure::input)?;
    let reference = read_skeleton(reference, vertices).map_err(Failure::input)?;
    let m = evaluate(&pred, &reference, mesh.as_ref()).map_err(Failure::input)?;
    let to_stdout = args.json.as_deref() == Some(Path::new("-"));
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&m).map_err(Failure::internal)? + "\n";
        emit_json(path, &text)?;
    }
    if !quiet && !to_stdout {
        print!("{}", pair_text(&m));
    }
    Ok(())
}

/// A fraction as a percentage with two decimals, `-` for none.
fn pct(v: Option<f64>) -> String {
    v.map_or_else(|| "-".to_string(), |v| format!("{:.2}", 100.0 * v))
}

/// The text report of one comparison.
fn pair_text(m: &RigMetrics) -> String {
    let rows = [
        ("CD-J2J", pct(Some(m.cd_j2j)), "% of the longest side"),
        ("CD-J2B", pct(m.cd_j2b), "%"),
        ("CD-B2B", pct(m.cd_b2b), "%"),
        ("bones inside", pct(m.bones_inside), "%"),
        ("skin precision", pct(m.skin_precision), "%"),
        ("skin recall", pct(m.skin_recall), "%"),
        (
            "skin L1",
            m.skin_l1.map_or_else(|| "-".into(), |v| format!("{v:.3}")),
            "",
        ),
        ("skin deform.", pct(m.skin_deformation), "% (random poses)"),
    ];
    let mut out = format!(
        "joints: {} predicted, {} reference; most children of one joint: {}\nlength: {}\n",
        m.joints_pred, m.joints_ref, m.max_children, m.length
    );
    for (name, value, unit) in rows {
        out.push_str(&format!("{name:<15} {value:>7} {unit}\n"));
    }
    out
}

/// One character of a dataset.
#[derive(Serialize)]
struct Row {
    name: String,
    /// The class our rig found.
    class: Option<String>,
    /// The class of MANIFEST.tsv.
    class_ref: Option<String>,
    /// Why the character has no measures.
    error: Option<String>,
    #[serde(flatten)]
    metrics: Option<RigMetrics>,
}

/// The characters of a dataset folder: every `NAME.obj` with a
/// `NAME_rig.txt`, sorted by name.
fn dataset_names(dir: &Path) -> Result<Vec<String>, Failure> {
    let entries =
        std::fs::read_dir(dir).map_err(|e| Failure::input(anyhow!("{}: {e}", dir.display())))?;
    let mut names: Vec<String> = entries
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.strip_suffix(".obj").map(str::to_string)
        })
        .filter(|n| dir.join(format!("{n}_rig.txt")).is_file())
        .collect();
    names.sort();
    Ok(names)
}

/// The `name -> class` column of DIR's MANIFEST.tsv (empty without one).
fn manifest_classes(dir: &Path) -> HashMap<String, String> {
    let Ok(text) = std::fs::read_to_string(dir.join("MANIFEST.tsv")) else {
        return HashMap::new();
    };
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split('\t').collect();
    let col = |key| header.iter().position(|h| *h == key);
    let (Some(name), Some(class)) = (col("name"), col("class")) else {
        return HashMap::new();
    };
    lines
        .filter_map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            Some((f.get(name)?.to_string(), f.get(class)?.to_string()))
        })
        .collect()
}

/// Rigs one character with the default options and compares it to the
/// artist's rig: (class found, measures).
fn eval_character(
    dir: &Path,
    name: &str,
    opts: &reebrig::rig::RigOptions,
) -> Result<(String, RigMetrics), String> {
    let mesh_path = dir.join(format!("{name}.obj"));
    let raw = reebrig::io::read_mesh(&mesh_path).map_err(|e| e.to_string())?;
    let reference = read_skeleton(
        &dir.join(format!("{name}_rig.txt")),
        Some(raw.positions.len()),
    )
    .map_err(|e| e.to_string())?
    .without_weights();
    let r = reebrig::rig::rig(&raw, opts, &mut |_| {}).map_err(|e| e.to_string())?;
    let pred = SkeletonRig::from_skeleton(r.skeleton(), None).map_err(|e| e.to_string())?;
    let class = serde_json::to_value(r.morphology.class)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default();
    let m = evaluate(&pred, &reference, Some(&raw)).map_err(|e| e.to_string())?;
    Ok((class, m))
}

/// Means over the rows that have measures.
#[derive(Serialize)]
struct Means {
    characters: usize,
    measured: usize,
    class_right: usize,
    class_known: usize,
    cd_j2j: Option<f64>,
    cd_j2b: Option<f64>,
    cd_b2b: Option<f64>,
    bones_inside: Option<f64>,
    joints_pred: Option<f64>,
    joints_ref: Option<f64>,
    /// Characters whose joint count is not within half to double the
    /// reference's.
    joints_off_2x: usize,
}

/// The mean of the values present.
fn mean(values: impl Iterator<Item = Option<f64>>) -> Option<f64> {
    let v: Vec<f64> = values.flatten().collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// The means of a table.
fn means(rows: &[Row]) -> Means {
    let ms: Vec<&RigMetrics> = rows.iter().filter_map(|r| r.metrics.as_ref()).collect();
    let known = rows
        .iter()
        .filter(|r| r.class.is_some() && r.class_ref.is_some());
    Means {
        characters: rows.len(),
        measured: ms.len(),
        class_right: known.clone().filter(|r| r.class == r.class_ref).count(),
        class_known: known.count(),
        cd_j2j: mean(ms.iter().map(|m| Some(m.cd_j2j))),
        cd_j2b: mean(ms.iter().map(|m| m.cd_j2b)),
        cd_b2b: mean(ms.iter().map(|m| m.cd_b2b)),
        bones_inside: mean(ms.iter().map(|m| m.bones_inside)),
        joints_pred: mean(ms.iter().map(|m| Some(m.joints_pred as f64))),
        joints_ref: mean(ms.iter().map(|m| Some(m.joints_ref as f64))),
        joints_off_2x: ms
            .iter()
            .filter(|m| m.joints_pred * 2 < m.joints_ref || m.joints_pred > 2 * m.joints_ref)
            .count(),
    }
}

/// The table of a dataset run, then the means.
fn table(rows: &[Row], means: &Means) -> String {
    let mut out = format!(
        "{:<22} {:<10} {:<10} {:>5} {:>5} {:>7} {:>7} {:>7} {:>7} {:>5}\n",
        "name", "class", "manifest", "pred", "ref", "J2J%", "J2B%", "B2B%", "inside%", "kids"
    );
    for r in rows {
        let class = r.class.as_deref().unwrap_or("-");
        let class_ref = r.class_ref.as_deref().unwrap_or("-");
        match (&r.metrics, &r.error) {
            (Some(m), _) => out.push_str(&format!(
                "{:<22} {:<10} {:<10} {:>5} {:>5} {:>7} {:>7} {:>7} {:>7} {:>5}\n",
                r.name,
                class,
                class_ref,
                m.joints_pred,
                m.joints_ref,
                pct(Some(m.cd_j2j)),
                pct(m.cd_j2b),
                pct(m.cd_b2b),
                pct(m.bones_inside),
                m.max_children
            )),
            (None, e) => out.push_str(&format!(
                "{:<22} {:<10} {:<10} error: {}\n",
                r.name,
                class,
                class_ref,
                e.as_deref().unwrap_or("?")
            )),
        }
    }
    let count = |v: Option<f64>| v.map_or_else(|| "-".into(), |v| format!("{v:.1}"));
    out.push_str(&format!(
        "{:<22} {:<21} {:>5} {:>5} {:>7} {:>7} {:>7} {:>7}\n",
        format!("mean of {}/{}", means.measured, means.characters),
        format!("class {}/{}", means.class_right, means.class_known),
        count(means.joints_pred),
        count(means.joints_ref),
        pct(means.cd_j2j),
        pct(means.cd_j2b),
        pct(means.cd_b2b),
        pct(means.bones_inside),
    ));
    out.push_str(&format!(
        "joint count more than 2x off on {} of {}\n",
        means.joints_off_2x, means.measured
    ));
    out
}

/// The rig options of `--set NAME=VALUE` pairs, through the CLI's named
/// options (the same names, values and messages as `reebrig rig`).
fn rig_options(pairs: &[String]) -> Result<reebrig::rig::RigOptions, Failure> {
    let split = pairs.iter().map(|p| {
        p.split_once('=')
            .ok_or_else(|| Failure::input(anyhow!("--set {p:?}: give NAME=VALUE")))
    });
    let pairs: Vec<(&str, &str)> = split.collect::<Result<_, _>>()?;
    reebrig::rig::named::NamedOptions::from_pairs(pairs)
        .map(|o| o.rig)
        .map_err(|e| Failure::input(anyhow!("--set: {e}")))
}

/// Rigs and compares every character of a dataset folder.
fn run_dataset(dir: &Path, args: &Args, quiet: bool) -> Result<(), Failure> {
    let names = dataset_names(dir)?;
    if names.is_empty() {
        return Err(Failure::input(anyhow!(
            "{}: no NAME.obj with a NAME_rig.txt",
            dir.display()
        )));
    }
    let opts = rig_options(&args.set)?;
    let classes = manifest_classes(dir);
    let rows: Vec<Row> = names
        .into_iter()
        .map(|name| {
            let class_ref = classes.get(&name).cloned();
            // A panic in one character is that row's error, not the run's end.
            let result = std::panic::catch_unwind(|| eval_character(dir, &name, &opts))
                .unwrap_or_else(|_| Err("internal error (a bug): the rig panicked".into()));
            match result {
                Ok((class, m)) => Row {
                    name,
                    class: Some(class),
                    class_ref,
                    error: None,
                    metrics: Some(m),
                },
                Err(e) => Row {
                    name,
                    class: None,
                    class_ref,
                    error: Some(e),
                    metrics: None,
                },
            }
        })
        .collect();
    let means = means(&rows);
    let to_stdout = args.json.as_deref() == Some(Path::new("-"));
    if let Some(path) = &args.json {
        let value = serde_json::json!({ "rows": rows, "means": means });
        let text = serde_json::to_string_pretty(&value).map_err(Failure::internal)? + "\n";
        emit_json(path, &text)?;
    }
    if !quiet && !to_stdout {
        print!("{}", table(&rows, &means));
    }
    Ok(())
}
