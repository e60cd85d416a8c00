//! `reebrig info [MESH] [--json]`: counts and topology of a mesh as read
//! and after conditioning, what conditioning did, and what to do about the
//! problems found.
//!
//! JSON (one object): the keys of [`reebrig::mesh::TopologyReport`] for the
//! mesh as read at top level (`vertices`, `faces`, `components`,
//! `boundary_loops`, `boundary_edges`, `non_manifold_edges`,
//! `non_manifold_vertices`, `duplicate_positions`, `degenerate_faces`,
//! `closed`, `euler_characteristic`, `genus` (number or null), ...), the same
//! keys under `conditioned` (null, with `conditioning_error`, when
//! conditioning fails), plus `file`, `format` and `conditioning` (the
//! [`reebrig::mesh::ConditionReport`]) and `path` (`kind`: `direct` or
//! `proxy`, `reason`: the path `reebrig rig` takes with its defaults and
//! `--vertex-budget`, from
//! [`reebrig::proxy::choose_path`]).

use crate::{Ctx, Failure};
use reebrig::mesh::{
    ConditionOptions, ConditionReport, ManifoldMesh, RawMesh, TopologyReport, analyze, condition,
};
use std::path::PathBuf;

/// Arguments of `reebrig info`.
#[derive(clap::Args)]
pub struct Args {
    /// The mesh file (OBJ, OFF, PLY, STL, glTF, GLB; the format is detected
    /// from the content). Without it: the built-in demo shape.
    pub mesh: Option<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Also weld vertices closer than this fraction of the bounding-box
    /// diagonal (e.g. 1e-6) when conditioning. Default: exact positions only.
    #[arg(long, value_name = "FRACTION")]
    pub weld_tolerance: Option<f64>,
    /// Drop faces smaller than this fraction of the squared diagonal.
    /// Default: 0 (exactly zero area only).
    #[arg(long, value_name = "FRACTION", default_value_t = 0.0)]
    pub min_area: f64,
    /// The vertex budget of `reebrig rig --vertex-budget` (the path shown
    /// is the one `rig` takes with it); 0: no budget.
    #[arg(long, value_name = "VERTICES", default_value_t = reebrig::proxy::ProxyOptions::default().vertex_budget)]
    pub vertex_budget: usize,
}

/// The built-in demo shape, used when no MESH is given.
pub fn demo_mesh() -> ManifoldMesh {
    reebrig::shapes::demo().mesh
}

/// Runs `reebrig info`.
pub fn run(args: Args, ctx: &Ctx) -> Result<(), Failure> {
    let (raw, file, format) = match &args.mesh {
        Some(p) => {
            let bytes = std::fs::read(p)
                .map_err(|e| Failure::input(anyhow::anyhow!("{}: {e}", p.display())))?;
            let format = reebrig::io::detect_format(&bytes, p);
            let raw = reebrig::io::read_mesh_bytes(&bytes, p, format).map_err(Failure::input)?;
            let name = format.map_or_else(|| "unknown".to_string(), |f| f.to_string());
            (raw, p.display().to_string(), name)
        }
        None => (
            RawMesh::from(&demo_mesh()),
            "(built-in demo)".to_string(),
            "built-in".to_string(),
        ),
    };
    let opts = ConditionOptions {
        weld_tolerance: args.weld_tolerance,
        min_area: args.min_area,
        ..Default::default()
    };
    let read = analyze(&raw);
    let mut path = None;
    let (conditioned, report, error) = match condition(&raw, &opts) {
        Ok(c) => {
            // The path `reebrig rig` takes with its defaults.
            path = Some(reebrig::proxy::choose_path(
                &c,
                reebrig::proxy::ProxyPolicy::Auto,
                args.vertex_budget,
            ));
            let (positions, faces) = c.mesh.into_parts();
            let back = analyze(&RawMesh {
                positions,
                faces,
                non_triangle_faces: 0,
            });
            (Some(back), Some(c.report), None)
        }
        Err(e) => (None, None, Some(e.to_string())),
    };
    let found = Findings {
        file: &file,
        format: &format,
        read: &read,
        cond: conditioned.as_ref(),
        report: report.as_ref(),
        error: error.as_deref(),
    };
    let out = if args.json {
        json(&found, path.as_ref()).map_err(Failure::internal)?
    } else {
        let mut t = text(&found);
        if let Some(p) = &path {
            t.push_str(&format!("rig path: {} ({})\n", p.kind.name(), p.reason));
        }
        t
    };
    super::print_report(&out, args.json, ctx)
}

/// What `info` found about one mesh: its name and format, its topology
/// as read and after conditioning, and the conditioning's report or error.
#[derive(Clone, Copy)]
struct Findings<'a> {
    file: &'a str,
    format: &'a str,
    read: &'a TopologyReport,
    cond: Option<&'a TopologyReport>,
    report: Option<&'a ConditionReport>,
    error: Option<&'a str>,
}

/// The findings and the rig path as one JSON object (the topology as read
/// at the top level).
fn json(
    found: &Findings,
    path: Option<&reebrig::proxy::RigPath>,
) -> Result<String, serde_json::Error> {
    let Findings {
        file,
        format,
        read,
        cond: conditioned,
        report,
        error,
    } = *found;
    let mut top = serde_json::Map::new();
    top.insert("file".into(), file.into());
    top.insert("format".into(), format.into());
    if let serde_json::Value::Object(m) = serde_json::to_value(read)? {
        top.extend(m);
    }
    top.insert("conditioned".into(), serde_json::to_value(conditioned)?);
    top.insert("conditioning".into(), serde_json::to_value(report)?);
    if let Some(e) = error {
        top.insert("conditioning_error".into(), e.into());
    }
    top.insert("path".into(), serde_json::to_value(path)?);
    let mut s = serde_json::to_string_pretty(&serde_json::Value::Object(top))?;
    s.push('\n');
    Ok(s)
}

/// The findings as a table (as read, conditioned) and notes for a reader.
fn text(found: &Findings) -> String {
    let Findings {
        file,
        format,
        read,
        cond,
        report,
        error,
    } = *found;
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(s, "{file} ({format})");
    let _ = writeln!(s, "{:<24}{:>12}{:>14}", "", "as read", "conditioned");
    type Row = (&'static str, fn(&TopologyReport) -> String);
    let rows: [Row; 15] = [
        ("vertices", |r| r.vertices.to_string()),
        ("faces", |r| r.faces.to_string()),
        ("components", |r| r.components.to_string()),
        ("boundary loops", |r| r.boundary_loops.to_string()),
        ("boundary edges", |r| r.boundary_edges.to_string()),
        ("non-manifold edges", |r| r.non_manifold_edges.to_string()),
        ("non-manifold vertices", |r| {
            r.non_manifold_vertices.to_string()
        }),
        ("inconsistent edges", |r| r.inconsistent_edges.to_string()),
        ("non-orientable comps", |r| {
            r.non_orientable_components.to_string()
        }),
        ("duplicate positions", |r| r.duplicate_positions.to_string()),
        ("degenerate faces", |r| r.degenerate_faces.to_string()),
        ("unreferenced vertices", |r| {
            r.unreferenced_vertices.to_string()
        }),
        ("closed", |r| {
            if r.closed { "yes" } else { "no" }.to_string()
        }),
        ("Euler characteristic", |r| {
            r.euler_characteristic.to_string()
        }),
        ("genus", |r| r.genus.map_or("-".into(), |g| g.to_string())),
    ];
    for (name, f) in rows {
        let c = cond.map_or("-".to_string(), f);
        let _ = writeln!(s, "{name:<24}{:>12}{c:>14}", f(read));
    }
    if !read.genus_undefined.is_empty() {
        let _ = writeln!(
            s,
            "\ngenus as read: undefined ({})",
            read.genus_undefined.join(", ")
        );
    }
    if let Some(c) = cond
        && !c.genus_undefined.is_empty()
    {
        let open: Vec<String> = c
            .per_component
            .iter()
            .map(|k| k.genus.map_or("-".into(), |g| g.to_string()))
            .collect();
        let shown = if open.len() > 12 {
            format!("{}, ...", open[..12].join(", "))
        } else {
            open.join(", ")
        };
        let _ = writeln!(
            s,
            "genus conditioned: undefined ({}); per component (with boundary): {shown}",
            c.genus_undefined.join(", ")
        );
    }
    if let Some(e) = error {
        let _ = writeln!(s, "\nconditioning failed: {e}");
    }
    if let Some(r) = report {
        let _ = writeln!(s, "\nconditioning:");
        let lines = steps(r);
        if lines.is_empty() {
            let _ = writeln!(s, "  nothing to do: the mesh was already a clean manifold");
        }
        for l in lines {
            let _ = writeln!(s, "  {l}");
        }
    }
    let tips = advice(read, cond);
    if !tips.is_empty() {
        let _ = writeln!(s, "\nwhat to do:");
        for l in tips {
            let _ = writeln!(s, "  {l}");
        }
    }
    s
}

/// What each count of [`step_counts`] means, in the same order.
const STEP_LABELS: [&str; 14] = [
    "vertices welded (identical positions)",
    "vertices welded (within tolerance)",
    "faces dropped (repeated vertex)",
    "faces dropped (zero area)",
    "faces dropped (duplicates)",
    "vertices dropped (used by no face)",
    "non-manifold edges (extra faces detached)",
    "faces detached from non-manifold edges",
    "faces flipped to a consistent orientation",
    "closed pieces turned outward",
    "non-orientable pieces (cut to orient them)",
    "edges cut to orient",
    "edges cut to separate detached faces",
    "vertices added by splitting non-manifold vertices",
];

/// The counts of the conditioning report in the order of [`STEP_LABELS`].
fn step_counts(r: &ConditionReport) -> [usize; 14] {
    [
        r.welded_exact,
        r.welded_tolerance,
        r.repeated_index_faces_removed,
        r.zero_area_faces_removed,
        r.duplicate_faces_removed,
        r.unreferenced_vertices_removed,
        r.non_manifold_edges,
        r.faces_detached,
        r.faces_flipped,
        r.pieces_turned_outward,
        r.non_orientable_pieces,
        r.orientation_cuts,
        r.extra_cuts,
        r.vertices_split,
    ]
}

/// One line per conditioning step that changed something.
fn steps(r: &ConditionReport) -> Vec<String> {
    step_counts(r)
        .into_iter()
        .zip(STEP_LABELS)
        .filter(|&(n, _)| n > 0)
        .map(|(n, what)| format!("{what}: {n}"))
        .collect()
}

/// Advice on the problems found.
fn advice(read: &TopologyReport, cond: Option<&TopologyReport>) -> Vec<String> {
    let mut v = Vec::new();
    let Some(c) = cond else {
        v.push("the mesh could not be conditioned: re-export it as a triangle mesh".into());
        return v;
    };
    if read.components > 1 && c.components < read.components {
        v.push(format!(
            "{} pieces as read joined into {} by welding shared positions",
            read.components, c.components
        ));
    }
    if c.components > read.components {
        v.push(format!(
            "{} components after cutting non-manifold parts apart: small ones are usually debris to delete",
            c.components
        ));
    } else if c.components > 1 {
        v.push(format!(
            "{} separate components: if they are one body that merely touches, try --weld-tolerance 1e-5",
            c.components
        ));
    }
    if c.boundary_loops > 0 {
        v.push(format!(
            "open surface ({} boundary loops): holes change the skeleton; close them in a modeller if unintended",
            c.boundary_loops
        ));
    }
    if read.non_manifold_edges + read.non_manifold_vertices > 0 {
        v.push(
            "non-manifold parts were cut apart (faces detached, vertices split): check the result in a viewer"
                .into(),
        );
    }
    if c.duplicate_positions > 0 {
        v.push(format!(
            "the {} duplicate positions after conditioning are the copies made by splitting: they are different vertices now",
            c.duplicate_positions
        ));
    }
    if read.non_orientable_components > 0 {
        v.push("a non-orientable (Möbius-like) piece was cut to orient it".into());
    }
    v
}
