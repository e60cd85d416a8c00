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

use crate::Failure;
use reebrig::field::ScalarField;
use reebrig::field::distance::{EdgeGraph, HeightAxis, height};
use reebrig::field::features::{BoundaryValues, FeatureOptions, auto_features, default_source};
use reebrig::field::harmonic::{HarmonicOptions, harmonic_field};
use reebrig::field::laplacian::LaplacianKind;
use reebrig::mesh::{ConditionOptions, ManifoldMesh, RawMesh, VertexId, condition};
use reebrig::reeb::{NodeKind, ReebGraph, reeb_graph};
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

/// Laplacian weights of the harmonic field.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Weights {
    /// Cotangent weights clamped non-negative (no spurious extremum).
    Robust,
    /// Plain cotangent weights.
    Cotan,
    /// Intrinsic Delaunay cotangent weights.
    Delaunay,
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
    pub laplacian: Weights,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write an SVG picture of the graph to this file.
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
}

/// Runs `reebrig graph`.
pub fn run(args: Args) -> Result<(), Failure> {
    let (raw, file) = match &args.mesh {
        Some(p) => (
            reebrig::io::read_mesh(p).map_err(Failure::input)?,
            p.display().to_string(),
        ),
        None => {
            let (positions, faces) = reebrig::shapes::torus(1.0, 0.3, 48, 16).into_parts();
            let raw = RawMesh {
                positions,
                faces,
                non_triangle_faces: 0,
            };
            (raw, "(built-in torus)".to_string())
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
        let svg = svg(&g, &file, &kind);
        reebrig::io::atomic_write(p, |w| std::io::Write::write_all(w, svg.as_bytes()))
            .map_err(Failure::output)?;
    }
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    stdout
        .write_all(out.as_bytes())
        .and_then(|()| stdout.flush())
        .map_err(Failure::output)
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
            let laplacian = match args.laplacian {
                Weights::Robust => LaplacianKind::ROBUST,
                Weights::Cotan => LaplacianKind::Cotan,
                Weights::Delaunay => LaplacianKind::IntrinsicDelaunay,
            };
            harmonic_field(mesh, &cons, &HarmonicOptions { laplacian })
        }
    }
}

fn kind_name(k: NodeKind) -> &'static str {
    match k {
        NodeKind::Minimum => "minimum",
        NodeKind::Maximum => "maximum",
        NodeKind::Saddle => "saddle",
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
                "kind": kind_name(n.kind),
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

/// Escapes text for XML.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Horizontal positions of the nodes in [0, 1]: discovery order of a
/// walk from the lowest node of each component, then barycentre passes
/// (each node drawn towards its neighbours) with the nodes of each band of
/// values pushed apart so that none overlap. #nodes.
fn layout_x(g: &ReebGraph) -> Vec<f64> {
    let n = g.nodes.len();
    let mut adj: Vec<Vec<u32>> = vec![Vec::new(); n];
    for a in &g.arcs {
        adj[a.from.idx()].push(a.to.0);
        adj[a.to.idx()].push(a.from.0);
    }
    let mut order = vec![u32::MAX; n];
    let mut next = 0u32;
    for s in 0..n {
        if order[s] != u32::MAX {
            continue;
        }
        let mut stack = vec![s as u32];
        while let Some(x) = stack.pop() {
            if order[x as usize] != u32::MAX {
                continue;
            }
            order[x as usize] = next;
            next += 1;
            for &y in adj[x as usize].iter().rev() {
                if order[y as usize] == u32::MAX {
                    stack.push(y);
                }
            }
        }
    }
    if n < 2 {
        return vec![0.5; n];
    }
    let (lo, hi) = g
        .nodes
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), n| {
            (a.min(n.value), b.max(n.value))
        });
    let bands = 24usize;
    let band = |v: f64| {
        if hi > lo {
            (((v - lo) / (hi - lo)) * (bands as f64 - 1.0)).round() as usize
        } else {
            0
        }
    };
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); bands];
    for (i, nd) in g.nodes.iter().enumerate() {
        members[band(nd.value)].push(i);
    }
    let widest = members.iter().map(Vec::len).max().unwrap_or(1).max(2);
    let gap = 1.0 / widest as f64;
    let mut x: Vec<f64> = order.iter().map(|&o| o as f64 / n as f64).collect();
    for _ in 0..40 {
        let mut y = x.clone();
        for i in 0..n {
            if !adj[i].is_empty() {
                let m: f64 =
                    adj[i].iter().map(|&j| x[j as usize]).sum::<f64>() / adj[i].len() as f64;
                y[i] = 0.3 * x[i] + 0.7 * m;
            }
        }
        for m in &mut members {
            m.sort_by(|&a, &b| y[a].total_cmp(&y[b]).then(a.cmp(&b)));
            let mean = m.iter().map(|&i| y[i]).sum::<f64>() / m.len().max(1) as f64;
            // Push apart, keeping the band's mean.
            for k in 1..m.len() {
                if y[m[k]] < y[m[k - 1]] + gap {
                    y[m[k]] = y[m[k - 1]] + gap;
                }
            }
            let shift = mean - m.iter().map(|&i| y[i]).sum::<f64>() / m.len().max(1) as f64;
            for &i in m.iter() {
                y[i] += shift;
            }
        }
        x = y;
    }
    let (a, b) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    x.iter()
        .map(|v| if b > a { (v - a) / (b - a) } else { 0.5 })
        .collect()
}

/// An SVG picture: the vertical axis is the field value (up = higher),
/// nodes coloured by kind, arcs as lines, a legend and a value axis.
pub fn svg(g: &ReebGraph, file: &str, kind: &str) -> String {
    let (w, h) = (
        (260.0 + 30.0 * g.nodes.len() as f64).clamp(520.0, 1400.0),
        680.0,
    );
    let (left, right, top, bottom) = (130.0, 150.0, 60.0, 40.0);
    let (lo, hi) = g
        .nodes
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), n| {
            (a.min(n.value), b.max(n.value))
        });
    let (lo, hi) = if lo.is_finite() && hi > lo {
        (lo, hi)
    } else {
        (lo.min(0.0), lo.max(0.0) + 1.0)
    };
    let xs = layout_x(g);
    let px = |i: usize| left + xs[i] * (w - left - right);
    let py = |v: f64| top + (hi - v) / (hi - lo) * (h - top - bottom);
    let colour = |k: NodeKind| match k {
        NodeKind::Minimum => "#2b6cb0",
        NodeKind::Maximum => "#c53030",
        NodeKind::Saddle => "#2f855a",
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="10" y="20" font-size="14">Reeb graph of the {} field on {}</text><text x="10" y="38">{} nodes, {} arcs, {} loops</text>"#,
        esc(kind),
        esc(std::path::Path::new(file)
            .file_name()
            .map_or(file.into(), |f| f.to_string_lossy())
            .as_ref()),
        g.nodes.len(),
        g.arcs.len(),
        g.loops()
    );
    // Value axis with five ticks.
    let _ = writeln!(
        s,
        r##"<line x1="100" y1="{:.1}" x2="100" y2="{:.1}" stroke="#444"/>"##,
        py(hi),
        py(lo)
    );
    for k in 0..=4 {
        let v = lo + (hi - lo) * k as f64 / 4.0;
        let y = py(v);
        let _ = writeln!(
            s,
            r##"<line x1="95" y1="{y:.1}" x2="100" y2="{y:.1}" stroke="#444"/><text x="92" y="{:.1}" text-anchor="end">{}</text>"##,
            y + 4.0,
            fmt_value(v)
        );
    }
    let _ = writeln!(
        s,
        r##"<text x="14" y="{:.1}" transform="rotate(-90 14 {:.1})" text-anchor="middle">field value</text>"##,
        0.5 * (py(hi) + py(lo)),
        0.5 * (py(hi) + py(lo))
    );
    // Parallel arcs (same two nodes) bend apart so that each is visible.
    let mut count = std::collections::HashMap::new();
    for a in &g.arcs {
        *count.entry((a.from, a.to)).or_insert(0usize) += 1;
    }
    let mut seen = std::collections::HashMap::new();
    for a in &g.arcs {
        let (i, j) = (a.from.idx(), a.to.idx());
        let (x1, y1, x2, y2) = (px(i), py(g.nodes[i].value), px(j), py(g.nodes[j].value));
        let k = seen.entry((a.from, a.to)).or_insert(0usize);
        let total = count[&(a.from, a.to)];
        let bend = (*k as f64 - (total as f64 - 1.0) / 2.0) * 40.0;
        *k += 1;
        let (len, mx, my) = (
            ((x2 - x1).powi(2) + (y2 - y1).powi(2)).sqrt().max(1e-9),
            0.5 * (x1 + x2),
            0.5 * (y1 + y2),
        );
        let (cx, cy) = (mx - (y2 - y1) / len * bend, my + (x2 - x1) / len * bend);
        let _ = writeln!(
            s,
            r##"<path d="M{x1:.1} {y1:.1} Q{cx:.1} {cy:.1} {x2:.1} {y2:.1}" fill="none" stroke="#888" stroke-width="1.5"/>"##
        );
    }
    let r = if g.nodes.len() > 200 { 2.5 } else { 5.0 };
    for (i, n) in g.nodes.iter().enumerate() {
        let _ = writeln!(
            s,
            r#"<circle cx="{:.1}" cy="{:.1}" r="{r}" fill="{}"><title>node {i}: {} (multiplicity {}) at vertex {}, value {}</title></circle>"#,
            px(i),
            py(n.value),
            colour(n.kind),
            kind_name(n.kind),
            n.multiplicity,
            n.vertex.0,
            fmt_value(n.value)
        );
    }
    // Legend.
    let lx = w - right + 30.0;
    let _ = writeln!(
        s,
        r##"<rect x="{:.0}" y="30" width="110" height="66" fill="white" stroke="#ccc"/>"##,
        lx - 8.0
    );
    for (k, (name, kk)) in [
        ("minimum", NodeKind::Minimum),
        ("saddle", NodeKind::Saddle),
        ("maximum", NodeKind::Maximum),
    ]
    .iter()
    .enumerate()
    {
        let y = 46.0 + 18.0 * k as f64;
        let _ = writeln!(
            s,
            r#"<circle cx="{:.0}" cy="{y:.0}" r="5" fill="{}"/><text x="{:.0}" y="{:.0}">{name}</text>"#,
            lx + 4.0,
            colour(*kk),
            lx + 16.0,
            y + 4.0
        );
    }
    s.push_str("</svg>\n");
    s
}

/// A value with about 4 significant digits, deterministic.
fn fmt_value(v: f64) -> String {
    let a = v.abs();
    if v != 0.0 && !(1e-3..1e5).contains(&a) {
        format!("{v:.3e}")
    } else if a >= 100.0 {
        format!("{v:.1}")
    } else if a >= 1.0 {
        format!("{v:.3}")
    } else {
        format!("{v:.4}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn svg_has_one_circle_per_node_and_one_line_per_arc() {
        let m = reebrig::shapes::torus(1.0, 0.3, 24, 12);
        let f =
            ScalarField::new(m.positions().iter().map(|p| p[0] + 0.01 * p[2]).collect()).unwrap();
        let g = reeb_graph(&m, &f).unwrap();
        let s = svg(&g, "a<b>", "height");
        assert_eq!(s.matches("<circle").count(), g.nodes.len() + 3);
        assert_eq!(s.matches("stroke-width=\"1.5\"").count(), g.arcs.len());
        assert!(s.contains("a&lt;b&gt;"));
        assert_eq!(s, svg(&g, "a<b>", "height"));
    }
}
