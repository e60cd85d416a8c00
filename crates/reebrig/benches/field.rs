//! Benchmarks of the field stage (issue 3): Laplacian assembly, symbolic
//! and numeric Cholesky, one solve, twenty solves, and the whole harmonic
//! field, on the armadillo of ../shared/meshes subdivided 0-3 times (14.6k,
//! 58k, 233k, 932k vertices; icosphere 10k-655k when the folder is absent).
//!
//! - `cargo bench --bench field`: criterion on the two small sizes.
//! - `REEBRIG_BENCH_ONESHOT=1 cargo bench --bench field`: one timed run of
//!   every step at every size (up to `REEBRIG_BENCH_MAX` vertices, default
//!   1.1M), printed as a markdown table with the peak resident memory, and
//!   faer's simplicial factorization beside the supernodal one.
//!   `REEBRIG_BENCH_MTX=DIR` also writes each reduced matrix as Matrix
//!   Market (`DIR/field_<n>.mtx`) for `scripts/bench_scipy.py`.

use criterion::{Criterion, criterion_group};
use reebrig::field::features::{BoundaryValues, FeatureOptions, auto_features};
use reebrig::field::harmonic::HarmonicSolver;
use reebrig::field::laplacian::{Laplacian, LaplacianKind};
use reebrig::mesh::{ConditionOptions, ManifoldMesh, VertexId, condition};
use std::collections::HashMap;
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

/// Midpoint subdivision (each triangle into four; the connectivity of Loop
/// subdivision, positions left on the flat triangles).
fn subdivide(m: &ManifoldMesh) -> ManifoldMesh {
    let mut p = m.positions().to_vec();
    let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
    let mut f = Vec::with_capacity(4 * m.num_faces());
    let mut midpoint = |a: u32, b: u32, p: &mut Vec<[f64; 3]>| {
        *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
            let (x, y) = (p[a as usize], p[b as usize]);
            p.push([
                (x[0] + y[0]) / 2.0,
                (x[1] + y[1]) / 2.0,
                (x[2] + y[2]) / 2.0,
            ]);
            (p.len() - 1) as u32
        })
    };
    for &[a, b, c] in m.faces() {
        let ab = midpoint(a, b, &mut p);
        let bc = midpoint(b, c, &mut p);
        let ca = midpoint(c, a, &mut p);
        f.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
    }
    ManifoldMesh::new(p, f).expect("subdivision keeps the manifold")
}

fn base_meshes(max: usize) -> Vec<(String, ManifoldMesh)> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../../shared/meshes/odedstein_armadillo.obj");
    let path = if path.exists() {
        path
    } else {
        Path::new("/work/shared/meshes/odedstein_armadillo.obj").to_path_buf()
    };
    let mut out = Vec::new();
    if let Ok(raw) = reebrig::io::read_mesh(&path)
        && let Ok(c) = condition(&raw, &ConditionOptions::default())
    {
        let mut m = c.mesh;
        for s in 0..4 {
            if m.num_vertices() > max {
                break;
            }
            out.push((format!("armadillo/{s}"), m.clone()));
            if s < 3 {
                m = subdivide(&m);
            }
        }
    } else {
        for s in 5..9 {
            let m = reebrig::shapes::icosphere(1.0, s);
            if m.num_vertices() > max {
                break;
            }
            out.push((format!("icosphere/{s}"), m));
        }
    }
    out
}

/// Five feature vertices: the automatic ones on the unsubdivided mesh are
/// not needed for timing; take the extremes along x, y, z and two more.
fn constraints(m: &ManifoldMesh) -> (Vec<VertexId>, Vec<f64>) {
    let p = m.positions();
    let arg = |k: usize, sign: f64| {
        (0..p.len())
            .max_by(|a, b| (sign * p[*a][k]).total_cmp(&(sign * p[*b][k])))
            .unwrap() as u32
    };
    let mut v = vec![
        arg(0, 1.0),
        arg(0, -1.0),
        arg(1, 1.0),
        arg(1, -1.0),
        arg(2, 1.0),
    ];
    v.sort_unstable();
    v.dedup();
    let vals = (0..v.len()).map(|i| i as f64).collect();
    (v.into_iter().map(VertexId).collect(), vals)
}

fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(0.0, |kb| kb / 1024.0)
}

/// faer simplicial LLT on the same reduced matrix, for comparison:
/// (symbolic, numeric) seconds.
fn simplicial(m: &ManifoldMesh, l: &Laplacian, fixed: &[VertexId]) -> (f64, f64) {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::sparse::linalg::SupernodalThreshold;
    use faer::sparse::linalg::cholesky::*;
    use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
    let n = m.num_vertices();
    let mut free = vec![true; n];
    for v in fixed {
        free[v.idx()] = false;
    }
    let mut idx = vec![u32::MAX; n];
    let mut k = 0;
    for v in 0..n {
        if free[v] {
            idx[v] = k;
            k += 1;
        }
    }
    // Lower CSC: diagonal then neighbours above in each column.
    let mut cols: Vec<Vec<(u32, f64)>> = vec![Vec::new(); k as usize];
    for v in 0..n {
        if free[v] {
            cols[idx[v] as usize].push((idx[v], l.diagonal[v]));
        }
    }
    for (e, &[a, b]) in m.edges().iter().enumerate() {
        if free[a as usize] && free[b as usize] {
            cols[idx[a as usize] as usize].push((idx[b as usize], -l.weights[e]));
        }
    }
    let mut cp = vec![0u32];
    let mut ri = Vec::new();
    let mut va = Vec::new();
    for c in &mut cols {
        c.sort_unstable_by_key(|x| x.0);
        for (r, x) in c.iter() {
            ri.push(*r);
            va.push(*x);
        }
        cp.push(ri.len() as u32);
    }
    let kk = k as usize;
    let sym = SymbolicSparseColMatRef::new_checked(kk, kk, &cp, None, &ri);
    let t0 = Instant::now();
    let s = factorize_symbolic_cholesky(
        sym,
        faer::Side::Lower,
        SymmetricOrdering::Amd,
        CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SIMPLICIAL,
            ..Default::default()
        },
    )
    .unwrap();
    let t1 = Instant::now();
    let mut lv = vec![0.0; s.len_val()];
    let mut buf =
        MemBuffer::new(s.factorize_numeric_llt_scratch::<f64>(faer::Par::Seq, Default::default()));
    s.factorize_numeric_llt(
        &mut lv,
        SparseColMatRef::new(sym, &va),
        faer::Side::Lower,
        Default::default(),
        faer::Par::Seq,
        MemStack::new(&mut buf),
        Default::default(),
    )
    .unwrap();
    let t2 = Instant::now();
    ((t1 - t0).as_secs_f64(), (t2 - t1).as_secs_f64())
}

fn oneshot() {
    let max: usize = std::env::var("REEBRIG_BENCH_MAX")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_100_000);
    let mtx = std::env::var("REEBRIG_BENCH_MTX").ok();
    println!(
        "| mesh | V | laplacian ms | assembly ms | symbolic ms | numeric ms | 1 solve ms | 20 solves ms | whole field ms | auto features ms | factor MB | peak RSS MB | simplicial symbolic / numeric ms |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for (name, m) in base_meshes(max) {
        let n = m.num_vertices();
        let (fixed, vals) = constraints(&m);
        let t0 = Instant::now();
        let l = Laplacian::new(&m, LaplacianKind::default());
        let t_lap = t0.elapsed().as_secs_f64();
        let s = HarmonicSolver::new(&m, &l, &fixed).unwrap();
        let whole = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let f = s.solve(&vals).unwrap();
        let one = t1.elapsed().as_secs_f64();
        black_box(f);
        let cols: Vec<Vec<f64>> = (0..20)
            .map(|j| vals.iter().map(|x| x * (j as f64 + 1.0)).collect())
            .collect();
        let t2 = Instant::now();
        black_box(s.solve_many(&cols).unwrap());
        let twenty = t2.elapsed().as_secs_f64();
        let whole = whole + one;
        let t3 = Instant::now();
        let feats = auto_features(&m, None, &FeatureOptions::default()).unwrap();
        black_box(feats.constraints(&m, BoundaryValues::Distance).unwrap());
        let t_feat = t3.elapsed().as_secs_f64();
        let fb = s.factor_bytes() as f64 / 1048576.0;
        let rss = peak_rss_mb();
        drop(s);
        let simp = if n <= 300_000 {
            let (a, b) = simplicial(&m, &l, &fixed);
            format!("{:.0} / {:.0}", a * 1e3, b * 1e3)
        } else {
            "skipped".into()
        };
        let ms = |x: f64| format!("{:.1}", x * 1e3);
        let sol = HarmonicSolver::new(&m, &l, &fixed).unwrap().timings;
        println!(
            "| {name} | {n} | {} | {} | {} | {} | {} | {} | {} | {} | {fb:.0} | {rss:.0} | {simp} |",
            ms(t_lap),
            ms(sol.assembly),
            ms(sol.symbolic),
            ms(sol.numeric),
            ms(one),
            ms(twenty),
            ms(whole),
            ms(t_feat),
        );
        if let Some(dir) = &mtx {
            let mut free = vec![true; n];
            for v in &fixed {
                free[v.idx()] = false;
            }
            let p = Path::new(dir).join(format!("field_{n}.mtx"));
            let mut w = std::io::BufWriter::new(std::fs::File::create(&p).unwrap());
            l.write_matrix_market(&m, &free, &mut w).unwrap();
        }
    }
}

fn bench(c: &mut Criterion) {
    for (name, m) in base_meshes(60_000) {
        let (fixed, vals) = constraints(&m);
        let mut g = c.benchmark_group(format!("field/{name}/{}", m.num_vertices()));
        g.sample_size(10);
        g.bench_function("laplacian", |b| {
            b.iter(|| Laplacian::new(&m, LaplacianKind::default()))
        });
        let l = Laplacian::new(&m, LaplacianKind::default());
        g.bench_function("factor (assembly+symbolic+numeric)", |b| {
            b.iter(|| HarmonicSolver::new(&m, &l, &fixed).unwrap())
        });
        let s = HarmonicSolver::new(&m, &l, &fixed).unwrap();
        g.bench_function("solve 1", |b| b.iter(|| s.solve(&vals).unwrap()));
        let cols: Vec<Vec<f64>> = (0..20).map(|_| vals.clone()).collect();
        g.bench_function("solve 20", |b| b.iter(|| s.solve_many(&cols).unwrap()));
        g.bench_function("whole harmonic field", |b| {
            b.iter(|| {
                let l = Laplacian::new(&m, LaplacianKind::default());
                HarmonicSolver::new(&m, &l, &fixed)
                    .unwrap()
                    .solve(&vals)
                    .unwrap()
            })
        });
        g.finish();
    }
}

criterion_group!(benches, bench);

fn main() {
    if std::env::var_os("REEBRIG_BENCH_ONESHOT").is_some() {
        oneshot();
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
