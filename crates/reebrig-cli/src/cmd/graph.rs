//! `reebrig graph MESH [field options] [--json] [-o graph.svg]`: the Reeb
//! graph of a field on a mesh.
//!
//! Reads the mesh, conditions it (weld, clean, orient), computes the field
//! (`--kind harmonic` by default, `height`, or `distance`), builds the
//! checked Reeb graph and prints a summary (or JSON with `--json`); `-o`
//! writes an SVG picture with the nodes at the height of their values.
//!
//! JSON keys: `file`, `field`, `vertices` (of the conditioned mesh),
//! `nodes` (each `id`, `kind` = "minimum" | "maximum" | "saddle",
//! `multiplicity`, `value`, `vertex` = index in the file's vertex list,
//! `component`), `arcs` (each `id`, `from`, `to` = node ids, `vertices` =
//! number of regular vertices on the arc), `loops`, `components`.

use super::pipeline::LaplacianArg;
use crate::{Ctx, Failure};
use reebrig::field::ScalarField;
use reebrig::field::distance::{EdgeGraph, HeightAxis, height};
use reebrig::field::features::{BoundaryValues, FeatureOptions, auto_features, default_source};
use reebrig::field::harmonic::{HarmonicOptions, harmonic_field};
use reebrig::mesh::{ConditionOptions, ManifoldMesh, RawMesh, VertexId, condition};
use reebrig::reeb::{NodeKind, ReebGraph, reeb_graph};
use reebrig::view::node_kind_name;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Which field the graph is built on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Kind {
    /// Harmonic function with automatic feature points (the default).
    Harmonic,
    /// Height along an axis.
    Height,
    /// Edge-graph (Dijkstra) distance from the source.
    Distance,
}

/// The height axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Axis {
    /// The principal axis of the shape.
    Principal,
    /// +X.
    X,
    /// +Y.
    Y,
    /// +Z.
    Z,
}

/// Arguments of `reebrig graph`.
#[derive(clap::Args)]
pub struct Args {
    /// The mesh file (OBJ, OFF, PLY, STL, glTF, GLB). Without it: a built-in
    /// torus.
    pub mesh: Option<PathBuf>,
    /// The field. Default: harmonic.
    #[arg(long, value_enum, default_value = "harmonic")]
    pub kind: Kind,
    /// Height axis for `--kind height`. Default: principal.
    #[arg(long, value_enum, default_value = "principal")]
    pub axis: Axis,
    /// Source vertex (index in the file) for `distance` and `harmonic`.
    /// Default: the farthest vertex from the vertex nearest the centroid.
    #[arg(long)]
    pub source: Option<u32>,
    /// Laplacian weights for `--kind harmonic`. Default: robust.
    #[arg(long, value_enum, default_value = "robust")]
    pub laplacian: LaplacianArg,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write an SVG picture of the graph to this file.
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
}

/// Runs `reebrig graph`.
pub fn run(args: Args, ctx: &Ctx) -> Result<(), Failure> {
    let (raw, file) = match &args.mesh {
        Some(p) => (
            reebrig::io::read_mesh(p).map_err(Failure::input)?,
            p.display().to_string(),
        ),
        None => {
            let torus = reebrig::shapes::torus(1.0, 0.3, 48, 16);
            (RawMesh::from(&torus), "(built-in torus)".to_string())
        }
    };
    let c = condition(&raw, &ConditionOptions::default())
        .map_err(|e| Failure::input(anyhow::anyhow!("{file}: {e}")))?;
    let mesh = c.mesh;
    let original = c.original_vertex;
    let source = match args.source {
        None => None,
        Some(s) => Some(
            original
                .iter()
                .position(|&o| o == s)
                .map(|v| VertexId(v as u32))
                .ok_or_else(|| {
                    Failure::input(anyhow::anyhow!(
                        "{file}: --source {s} is not a vertex of the mesh (or was removed when conditioning it)"
                    ))
                })?,
        ),
    };
    let f = field(&mesh, &args, source)
        .map_err(|e| Failure::input(anyhow::anyhow!("{file}: computing the field: {e}")))?;
    let g = reeb_graph(&mesh, &f).map_err(Failure::internal)?;
    let kind = format!("{:?}", args.kind).to_lowercase();
    let out = if args.json {
        json(&file, &kind, &mesh, &g, &original).map_err(Failure::internal)?
    } else {
        text(&file, &kind, &mesh, &g)
    };
    if let Some(p) = &args.output {
        let name = std::path::Path::new(&file)
            .file_name()
            .map_or(file.clone(), |f| f.to_string_lossy().into_owned());
        let svg = reebrig::view::reeb_graph_svg(&g, &kind, &name);
        reebrig::io::atomic_write(p, |w| std::io::Write::write_all(w, svg.as_bytes()))
            .map_err(Failure::output)?;
    }
    super::print_report(&out, args.json, ctx)
}

fn field(
    mesh: &ManifoldMesh,
    args: &Args,
    source: Option<VertexId>,
) -> Result<ScalarField, reebrig::field::FieldError> {
    match args.kind {
        Kind::Height => {
            let axis = match args.axis {
                Axis::Principal => HeightAxis::Principal,
                Axis::X => HeightAxis::Direction([1.0, 0.0, 0.0]),
                Axis::Y => HeightAxis::Direction([0.0, 1.0, 0.0]),
                Axis::Z => HeightAxis::Direction([0.0, 0.0, 1.0]),
            };
            ScalarField::new(height(mesh, axis)?)
        }
        Kind::Distance => {
            let graph = EdgeGraph::new(mesh);
            let sources: Vec<VertexId> = match source {
                Some(s) => vec![s],
                None => (0..mesh.components().len())
                    .map(|c| default_source(mesh, &graph, c))
                    .collect(),
            };
            let d = graph.dijkstra(&sources)?;
            // Components without a source (a user source on another one):
            // distance 0 there, so that the field stays finite.
            ScalarField::new(
                d.into_iter()
                    .map(|x| if x.is_finite() { x } else { 0.0 })
                    .collect(),
            )
        }
        Kind::Harmonic => {
            let feats = auto_features(mesh, source, &FeatureOptions::default())?;
            let cons = feats.constraints(mesh, BoundaryValues::Distance)?;
            let laplacian = args.laplacian.into();
            harmonic_field(mesh, &cons, &HarmonicOptions { laplacian })
        }
    }
}

fn text(file: &str, kind: &str, mesh: &ManifoldMesh, g: &ReebGraph) -> String {
    let count = |k| g.nodes.iter().filter(|n| n.kind == k).count();
    let mut s = String::new();
    let _ = writeln!(s, "file        {file}");
    let _ = writeln!(s, "field       {kind}");
    let _ = writeln!(
        s,
        "mesh        {} vertices, {} faces, {} components",
        mesh.num_vertices(),
        mesh.num_faces(),
        g.components
    );
    let _ = writeln!(
        s,
        "nodes       {} ({} minima, {} maxima, {} saddles)",
        g.nodes.len(),
        count(NodeKind::Minimum),
        count(NodeKind::Maximum),
        count(NodeKind::Saddle)
    );
    let _ = writeln!(s, "arcs        {}", g.arcs.len());
    let _ = writeln!(s, "loops       {}", g.loops());
    s
}

fn json(
    file: &str,
    kind: &str,
    mesh: &ManifoldMesh,
    g: &ReebGraph,
    original: &[u32],
) -> Result<String, serde_json::Error> {
    use serde_json::json;
    let nodes: Vec<_> = g
        .nodes
        .iter()
        .enumerate()
        .map(|(i, n)| {
            json!({
                "id": i,
                "kind": node_kind_name(n.kind),
                "multiplicity": n.multiplicity,
                "value": n.value,
                "vertex": original[n.vertex.idx()],
                "component": n.component,
            })
        })
        .collect();
    let arcs: Vec<_> = g
        .arcs
        .iter()
        .enumerate()
        .map(|(i, a)| {
            json!({
                "id": i,
                "from": a.from.0,
                "to": a.to.0,
                "vertices": a.vertices.len(),
            })
        })
        .collect();
    let v = json!({
        "file": file,
        "field": kind,
        "vertices": mesh.num_vertices(),
        "nodes": nodes,
        "arcs": arcs,
        "loops": g.loops(),
        "components": g.components,
    });
    let mut s = serde_json::to_string_pretty(&v)?;
    s.push('\n');
    Ok(s)
}
