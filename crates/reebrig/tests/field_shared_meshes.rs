//! Spurious extrema of the harmonic field on the shared closed meshes:
//! with a non-negative Laplacian there must be none (discrete
//! maximum principle); the plain cotangent Laplacian is measured alongside.
//! Meshes are read with `reebrig::io::read_mesh` and conditioned with the
//! default options; those closed after conditioning are used.
//! Ignored: they need the collection (`common`).

use crate::common;

use reebrig::field::critical::{CriticalKind, classify_all};
use reebrig::field::features::{BoundaryValues, FeatureOptions, auto_features};
use reebrig::field::harmonic::HarmonicSolver;
use reebrig::field::laplacian::{Laplacian, LaplacianKind};
use reebrig::mesh::{ConditionOptions, ManifoldMesh, VertexId, condition};

fn spurious(m: &ManifoldMesh, kind: LaplacianKind) -> Option<(usize, usize, usize)> {
    let feats = auto_features(m, None, &FeatureOptions::default()).ok()?;
    let cons = feats.constraints(m, BoundaryValues::Distance).ok()?;
    let l = Laplacian::new(m, kind);
    let vs: Vec<VertexId> = cons.iter().map(|c| c.0).collect();
    let vals: Vec<f64> = cons.iter().map(|c| c.1).collect();
    let f = HarmonicSolver::new(m, &l, &vs).ok()?.solve(&vals).ok()?;
    let crit = classify_all(m, &f);
    let mut n = 0;
    for (v, c) in crit.iter().enumerate() {
        if matches!(c.kind, CriticalKind::Minimum | CriticalKind::Maximum)
            && !feats.contains(VertexId(v as u32))
        {
            n += 1;
        }
    }
    Some((n, feats.all().len(), l.nonpositive_edges))
}

fn shared_meshes(max_vertices: usize) -> Vec<(String, ManifoldMesh)> {
    let dir = common::require_shared_meshes();
    let rd = std::fs::read_dir(&dir).expect("the shared meshes folder is readable");
    let mut files: Vec<_> = rd.filter_map(|e| e.ok()).map(|e| e.path()).collect();
    files.sort();
    let mut out = Vec::new();
    for p in files {
        let Ok(raw) = reebrig::io::read_mesh(&p) else {
            continue;
        };
        if raw.positions.len() > max_vertices {
            continue;
        }
        let Ok(c) = condition(&raw, &ConditionOptions::default()) else {
            continue;
        };
        if c.mesh.is_closed() {
            out.push((p.file_name().unwrap().to_string_lossy().to_string(), c.mesh));
        }
    }
    out
}

/// The invariant on the default Laplacian, on the shared closed meshes of
/// up to 5k vertices (debug builds are slow; the full table below).
#[test]
#[ignore = "needs ../shared/meshes or $REEBRIG_SHARED_MESHES: .ci/run runs it in release"]
fn default_laplacian_leaves_no_spurious_extremum_on_shared_meshes() {
    for (name, m) in shared_meshes(5_000) {
        let r = spurious(&m, LaplacianKind::default());
        assert_eq!(r.map(|x| x.0), Some(0), "{name}: spurious extrema");
    }
}

/// The table that measures the three Laplacians: spurious extrema and
/// time per mesh (`cargo test --release --test field_shared_meshes --
/// --ignored --nocapture` prints it).
#[test]
#[ignore = "the full measurement table, needs ../shared/meshes: .ci/run runs it in release"]
fn spurious_extrema_table_cotan_vs_robust() {
    println!(
        "| mesh | V | features | cotan spurious (edges w<=0) | clamped spurious (floored) | iDT spurious (floored) (flips) | ms features+solve cotan / clamped / iDT |"
    );
    println!("|---|---|---|---|---|---|---|");
    let mut measured = 0;
    for (name, m) in shared_meshes(usize::MAX) {
        let t0 = std::time::Instant::now();
        let c = spurious(&m, LaplacianKind::Cotan);
        let t1 = std::time::Instant::now();
        let r = spurious(&m, LaplacianKind::ClampedCotan);
        let t2 = std::time::Instant::now();
        let i = spurious(&m, LaplacianKind::IntrinsicDelaunay);
        let t3 = std::time::Instant::now();
        let flips = Laplacian::new(&m, LaplacianKind::IntrinsicDelaunay).flips;
        let ms = |a: std::time::Instant, b: std::time::Instant| (b - a).as_secs_f64() * 1e3;
        let show = |x: Option<(usize, usize, usize)>| {
            x.map_or("fail".to_string(), |x| format!("{} ({})", x.0, x.2))
        };
        println!(
            "| {name} | {} | {} | {} | {} | {} ({flips}) | {:.0} / {:.0} / {:.0} |",
            m.num_vertices(),
            r.map_or(0, |x| x.1),
            show(c),
            show(r),
            show(i),
            ms(t0, t1),
            ms(t1, t2),
            ms(t2, t3)
        );
        assert_eq!(
            r.map(|x| x.0),
            Some(0),
            "{name}: clamped cotan left spurious extrema"
        );
        assert_eq!(
            i.map(|x| x.0),
            Some(0),
            "{name}: intrinsic Delaunay left spurious extrema"
        );
        measured += 1;
    }
    println!("{measured} closed meshes measured");
}
