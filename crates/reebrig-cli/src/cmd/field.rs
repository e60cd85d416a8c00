//! `reebrig field [MESH] [--kind harmonic|distance|height] [--laplacian
//! cotan|robust|idt] [--features auto|diameter|LIST] [--source S] [-o
//! out.ply] [--json]`: computes a scalar field on the mesh, classifies its
//! critical points, writes the values (PLY with a per-vertex `quality` and
//! colours) and reports.
//!
//! Vertex ids (in `--features`, `--source` and in the report) are those of
//! the file (before conditioning); a vertex merged away by conditioning is
//! mapped to the conditioned vertex at its position.
//!
//! JSON keys: `file`, `kind`, `laplacian`, `vertices` (conditioned),
//! `features` (vertex ids, sorted), `source` (the source of the first
//! component), `sources` (one per component), `minima`, `maxima`,
//! `saddles` (counts on the mesh's own links, seed 2.1.2),
//! `spurious_extrema` (minima and maxima that are not feature points;
//! for the harmonic kind), `range` ([min, max]), `seconds` (per step).

use super::pipeline::LaplacianArg;
use crate::{Ctx, Failure};
use anyhow::anyhow;
use reebrig::field::ScalarField;
use reebrig::field::critical::{CriticalKind, classify_all, count};
use reebrig::field::distance::{EdgeGraph, HeatOptions, HeightAxis, heat_geodesic, height};
use reebrig::field::features::{
    BoundaryValues, FeatureMethod, FeatureOptions, FeatureSet, auto_features, snap_points,
    user_features,
};
use reebrig::field::harmonic::HarmonicSolver;
use reebrig::field::laplacian::{Laplacian, LaplacianKind};
use reebrig::mesh::{ConditionOptions, ManifoldMesh, RawMesh, VertexId, condition};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Which function.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Kind {
    /// Harmonic field pinned at the feature points (seed 2.3.3).
    Harmonic,
    /// Geodesic distance from the source (Dijkstra, or heat with --heat).
    Distance,
    /// Height along --axis (default: the principal axis).
    Height,
}

/// Boundary values at the tips.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Values {
    /// Each tip its distance from the source (seed's choice).
    Distance,
    /// Every tip 1.
    Ones,
}

/// Arguments of `reebrig field`.
#[derive(clap::Args)]
pub struct Args {
    /// The mesh file (OBJ, OFF, PLY, STL, glTF, GLB). Without it: the
    /// built-in demo shape.
    pub mesh: Option<PathBuf>,
    /// The function to compute.
    #[arg(long, value_enum, default_value_t = Kind::Harmonic)]
    pub kind: Kind,
    /// Edge weights of the harmonic field.
    #[arg(long, value_enum, default_value_t = LaplacianArg::Robust)]
    pub laplacian: LaplacianArg,
    /// Feature points: `auto` (local maxima of the distance from the
    /// source), `diameter` (extremal for both ends of the diameter), or a
    /// comma-separated list of vertex ids.
    #[arg(long, default_value = "auto", value_name = "auto|diameter|LIST", value_parser = parse_feature_arg)]
    pub features: FeatureArg,
    /// Feature points as 3-D points snapped to the surface:
    /// `x,y,z;x,y,z;...` (added to --features when that is a list;
    /// replaces `auto`).
    #[arg(long, value_name = "POINTS", value_parser = parse_points)]
    pub points: Option<Points>,
    /// The source vertex (value 0). Default: the farthest vertex from the
    /// vertex nearest the centroid (auto), or the first listed feature.
    #[arg(long)]
    pub source: Option<u32>,
    /// Values at the tips.
    #[arg(long, value_enum, default_value_t = Values::Distance)]
    pub values: Values,
    /// Clustering radius of the automatic features (fraction of the diagonal).
    #[arg(long, default_value_t = 0.05)]
    pub cluster_radius: f64,
    /// Smallest persistence of an automatic feature (fraction of the diagonal).
    #[arg(long, default_value_t = 0.02)]
    pub min_persistence: f64,
    /// Snapping tolerance of --points (fraction of the diagonal).
    #[arg(long, default_value_t = 0.02)]
    pub snap_tolerance: f64,
    /// Height axis `x,y,z` (with --kind height). Default: principal axis.
    #[arg(long, value_name = "x,y,z", value_parser = parse_axis)]
    pub axis: Option<[f64; 3]>,
    /// Geodesic distance by the heat method instead of Dijkstra (--kind distance).
    #[arg(long)]
    pub heat: bool,
    /// Write the field as PLY (per-vertex `quality` and colours).
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// What `--features` names: an automatic method, or file vertex ids.
#[derive(Clone, Debug, PartialEq)]
pub enum FeatureArg {
    /// Tips found by this method.
    Auto(FeatureMethod),
    /// These vertices of the file.
    Listed(Vec<u32>),
}

/// `auto`, `diameter` or a comma-separated list of vertex ids (empty items
/// skipped).
pub fn parse_feature_arg(s: &str) -> Result<FeatureArg, String> {
    match s.trim() {
        "auto" => Ok(FeatureArg::Auto(FeatureMethod::LocalMaxima)),
        "diameter" => Ok(FeatureArg::Auto(FeatureMethod::Diameter)),
        list => list
            .split(',')
            .filter(|t| !t.trim().is_empty())
            .map(|t| {
                t.trim().parse::<u32>().map_err(|_| {
                    format!("{t:?} is not a vertex id (use auto, diameter or a list of vertex ids)")
                })
            })
            .collect::<Result<_, _>>()
            .map(FeatureArg::Listed),
    }
}

/// The points of `--points`, in the file's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Points(pub Vec<[f64; 3]>);

/// `x,y,z;x,y,z;...` (empty items skipped).
pub fn parse_points(s: &str) -> Result<Points, String> {
    parse_triples(s).map(Points)
}

/// One direction `x,y,z`.
pub fn parse_axis(s: &str) -> Result<[f64; 3], String> {
    match parse_triples(s)?[..] {
        [d] => Ok(d),
        _ => Err(format!("{s:?}: give one x,y,z")),
    }
}

/// Points `x,y,z` separated by `;`, each of three finite numbers.
fn parse_triples(s: &str) -> Result<Vec<[f64; 3]>, String> {
    s.split(';')
        .filter(|t| !t.trim().is_empty())
        .map(|t| {
            let c: Option<Vec<f64>> = t.split(',').map(|x| x.trim().parse().ok()).collect();
            match c.as_deref() {
                Some(&[x, y, z]) if [x, y, z].iter().all(|v| v.is_finite()) => Ok([x, y, z]),
                _ => Err(format!("{t:?}: expected three finite numbers x,y,z")),
            }
        })
        .collect()
}

/// Blue (low) to red (high) through white, for the PLY colours.
fn color(t: f64) -> [u8; 3] {
    let t = t.clamp(0.0, 1.0);
    let (r, g, b) = if t < 0.5 {
        let s = t * 2.0;
        (s, s, 1.0)
    } else {
        let s = (1.0 - t) * 2.0;
        (1.0, s, s)
    };
    [r, g, b].map(|c| (c * 255.0).round() as u8)
}

/// Seconds per step, reported under `seconds` in the JSON.
type Seconds = serde_json::Map<String, serde_json::Value>;

/// Records the time since `t` as step `name`.
fn step(seconds: &mut Seconds, name: &str, t: Instant) {
    seconds.insert(name.into(), serde_json::json!(t.elapsed().as_secs_f64()));
}

/// A library error about the mesh as bad input, prefixed with the file.
fn bad(file: &str, e: impl std::fmt::Display) -> Failure {
    Failure::input(anyhow!("{file}: {e}"))
}

/// Reads the mesh, or builds the demo shape; returns it and its name.
fn load(args: &Args) -> Result<(RawMesh, String), Failure> {
    Ok(match &args.mesh {
        Some(p) => (
            reebrig::io::read_mesh(p).map_err(Failure::input)?,
            p.display().to_string(),
        ),
        None => (
            RawMesh::from(&super::info::demo_mesh()),
            "(built-in demo)".into(),
        ),
    })
}

/// Vertex ids of the file against those of the conditioned mesh.
struct Ids<'a> {
    file: &'a str,
    raw: &'a RawMesh,
    mesh: &'a ManifoldMesh,
    /// Per file vertex: the first conditioned vertex made from it (u32::MAX: none).
    to_new: Vec<u32>,
    /// Per conditioned vertex: its file vertex.
    original: &'a [u32],
}

impl<'a> Ids<'a> {
    fn new(file: &'a str, raw: &'a RawMesh, mesh: &'a ManifoldMesh, original: &'a [u32]) -> Self {
        let mut to_new = vec![u32::MAX; raw.positions.len()];
        for (v, o) in original.iter().enumerate() {
            if to_new[*o as usize] == u32::MAX {
                to_new[*o as usize] = v as u32;
            }
        }
        Ids {
            file,
            raw,
            mesh,
            to_new,
            original,
        }
    }

    /// The conditioned vertex of file vertex `id` (`what` names it in
    /// errors); a vertex merged away maps to the vertex at its position.
    fn map(&self, id: u32, what: &str) -> Result<VertexId, Failure> {
        let (file, n_raw, k) = (self.file, self.to_new.len(), id as usize);
        if k >= n_raw {
            return Err(Failure::input(anyhow!(
                "{file}: {what} {id} is not a vertex (the file has {n_raw})"
            )));
        }
        if self.to_new[k] != u32::MAX {
            return Ok(VertexId(self.to_new[k]));
        }
        let v = snap_points(self.mesh, &[self.raw.positions[k]], 1e-9)
            .map_err(|e| Failure::input(anyhow!("{file}: {what} {id}: {e}")))?;
        Ok(v[0])
    }

    /// The file ids of conditioned vertices.
    fn back(&self, v: &[VertexId]) -> Vec<u32> {
        v.iter().map(|x| self.original[x.idx()]).collect()
    }
}

/// The feature points (none for the height field): automatic, listed by
/// `--features`, and/or `--points` snapped to the surface.
fn features(
    args: &Args,
    ids: &Ids,
    source: Option<VertexId>,
) -> Result<Option<FeatureSet>, Failure> {
    if args.kind == Kind::Height {
        return Ok(None);
    }
    let (mesh, file) = (ids.mesh, ids.file);
    let mut listed: Vec<VertexId> = Vec::new();
    let auto = match &args.features {
        FeatureArg::Auto(method) => Some(*method),
        FeatureArg::Listed(list) => {
            for &id in list {
                listed.push(ids.map(id, "feature")?);
            }
            None
        }
    };
    if let Some(Points(pts)) = &args.points {
        listed.extend(
            snap_points(mesh, pts, args.snap_tolerance)
                .map_err(|e| Failure::input(anyhow!("{file}: --points: {e}")))?,
        );
    }
    let fs = match auto {
        Some(method) if args.points.is_none() => auto_features(
            mesh,
            source,
            &FeatureOptions {
                method,
                cluster_radius: args.cluster_radius,
                min_persistence: args.min_persistence,
            },
        ),
        _ => user_features(mesh, &listed, source),
    }
    .map_err(|e| bad(file, e))?;
    Ok(Some(fs))
}

/// The harmonic field pinned at the features (seed 2.3.3), timing the
/// Laplacian, the factorization and the solve.
fn harmonic(
    mesh: &ManifoldMesh,
    file: &str,
    fs: &FeatureSet,
    args: &Args,
    seconds: &mut Seconds,
) -> Result<Vec<f64>, Failure> {
    let bv = match args.values {
        Values::Distance => BoundaryValues::Distance,
        Values::Ones => BoundaryValues::Ones,
    };
    let cons = fs.constraints(mesh, bv).map_err(|e| bad(file, e))?;
    let t = Instant::now();
    let lap = Laplacian::new(mesh, args.laplacian.into());
    step(seconds, "laplacian", t);
    let vs: Vec<VertexId> = cons.iter().map(|c| c.0).collect();
    let vals: Vec<f64> = cons.iter().map(|c| c.1).collect();
    let solver = HarmonicSolver::new(mesh, &lap, &vs).map_err(|e| bad(file, e))?;
    seconds.insert("assembly".into(), solver.timings.assembly.into());
    seconds.insert("symbolic".into(), solver.timings.symbolic.into());
    seconds.insert("numeric".into(), solver.timings.numeric.into());
    let t = Instant::now();
    let f = solver.solve(&vals).map_err(|e| bad(file, e))?;
    seconds.insert("solve".into(), t.elapsed().as_secs_f64().into());
    Ok(f.values().to_vec())
}

/// The values of the field asked for by `--kind`.
fn values(
    mesh: &ManifoldMesh,
    file: &str,
    feats: Option<&FeatureSet>,
    args: &Args,
    seconds: &mut Seconds,
) -> Result<Vec<f64>, Failure> {
    Ok(match args.kind {
        Kind::Harmonic => harmonic(mesh, file, feats.expect("features computed"), args, seconds)?,
        Kind::Distance => {
            let t = Instant::now();
            let fs = feats.expect("features computed");
            let d = if args.heat {
                heat_geodesic(mesh, &fs.sources, &HeatOptions::default())
            } else {
                EdgeGraph::new(mesh).dijkstra(&fs.sources)
            }
            .map_err(|e| bad(file, e))?;
            step(seconds, "distance", t);
            d
        }
        Kind::Height => {
            let t = Instant::now();
            let axis = match args.axis {
                None => HeightAxis::Principal,
                Some(d) => HeightAxis::Direction(d),
            };
            let h = height(mesh, axis).map_err(|e| Failure::input(anyhow!("{e}")))?;
            step(seconds, "height", t);
            h
        }
    })
}

/// Writes the field as PLY: `quality` the value, colours blue to red.
fn write_field_ply(path: &Path, mesh: &ManifoldMesh, field: &ScalarField) -> Result<(), Failure> {
    let (lo, hi) = field.range();
    let span = if hi > lo { hi - lo } else { 1.0 };
    let colors: Vec<[u8; 3]> = field
        .values()
        .iter()
        .map(|x| color((x - lo) / span))
        .collect();
    reebrig::io::write_ply(
        path,
        mesh.positions(),
        mesh.faces(),
        Some(field.values()),
        Some(&colors),
        reebrig::io::PlyEncoding::BinaryLittleEndian,
    )
    .map_err(Failure::output)
}

/// What the report says, gathered.
struct Report<'a> {
    file: &'a str,
    vertices: usize,
    lap_kind: LaplacianKind,
    features: Vec<u32>,
    sources: Vec<u32>,
    counts: reebrig::field::critical::CriticalCounts,
    spurious: Option<usize>,
    range: (f64, f64),
    seconds: Seconds,
}

/// Prints the report (JSON with `--json`; text unless `--quiet`).
fn print(args: &Args, r: Report, ctx: &Ctx) -> Result<(), Failure> {
    if args.json {
        let j = serde_json::json!({
            "file": r.file,
            "kind": format!("{:?}", args.kind).to_lowercase(),
            "laplacian": format!("{:?}", r.lap_kind),
            "vertices": r.vertices,
            "features": r.features,
            "source": r.sources.first(),
            "sources": r.sources,
            "minima": r.counts.minima,
            "maxima": r.counts.maxima,
            "saddles": r.counts.saddles,
            "spurious_extrema": r.spurious,
            "range": [r.range.0, r.range.1],
            "seconds": r.seconds,
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&j).map_err(Failure::internal)?
        );
    } else if !ctx.quiet {
        println!("{}: {} vertices, {:?} field", r.file, r.vertices, args.kind);
        println!("features {:?} source {:?}", r.features, r.sources);
        println!(
            "minima {} maxima {} saddles {} spurious extrema {}",
            r.counts.minima,
            r.counts.maxima,
            r.counts.saddles,
            r.spurious.map_or("-".into(), |s| s.to_string())
        );
        let total = r
            .seconds
            .get("total")
            .and_then(|v| v.as_f64())
            .unwrap_or(0.0);
        println!("{:.3} s", total);
    }
    Ok(())
}

/// Runs `reebrig field`.
pub fn run(args: Args, ctx: &Ctx) -> Result<(), Failure> {
    let mut seconds = Seconds::new();
    let t = Instant::now();
    let (raw, file) = load(&args)?;
    step(&mut seconds, "read", t);
    let t = Instant::now();
    let cond = condition(&raw, &ConditionOptions::default()).map_err(|e| bad(&file, e))?;
    let mesh: &ManifoldMesh = &cond.mesh;
    step(&mut seconds, "condition", t);
    let ids = Ids::new(&file, &raw, mesh, &cond.original_vertex);
    let source = args.source.map(|s| ids.map(s, "source")).transpose()?;

    let t = Instant::now();
    let feats = features(&args, &ids, source)?;
    step(&mut seconds, "features", t);
    let field = ScalarField::new(values(mesh, &file, feats.as_ref(), &args, &mut seconds)?)
        .map_err(Failure::internal)?;

    let t = Instant::now();
    let crit = classify_all(mesh, &field);
    let counts = count(&crit);
    let spurious = feats.as_ref().map(|fs| {
        crit.iter()
            .enumerate()
            .filter(|(v, c)| {
                matches!(c.kind, CriticalKind::Minimum | CriticalKind::Maximum)
                    && !fs.contains(VertexId(*v as u32))
            })
            .count()
    });
    step(&mut seconds, "critical", t);

    if let Some(out) = &args.output {
        let t = Instant::now();
        write_field_ply(out, mesh, &field)?;
        step(&mut seconds, "write", t);
    }
    seconds.insert("total".into(), ctx.start.elapsed().as_secs_f64().into());

    let mut features: Vec<u32> = feats
        .as_ref()
        .map(|f| ids.back(&f.all()))
        .unwrap_or_default();
    features.sort_unstable();
    let sources: Vec<u32> = feats
        .as_ref()
        .map(|f| ids.back(&f.sources))
        .unwrap_or_default();
    let report = Report {
        file: &file,
        vertices: mesh.num_vertices(),
        lap_kind: args.laplacian.into(),
        features,
        sources,
        counts,
        spurious,
        range: field.range(),
        seconds,
    };
    print(&args, report, ctx)
}
