//! Benchmarks of the field stage: Laplacian assembly, symbolic
//! and numeric Cholesky, one solve, twenty solves, and the whole harmonic
//! field, on the armadillo of ../shared/meshes subdivided 0-3 times (14.6k,
//! 58k, 233k, 932k vertices; icosphere 10k-655k when the folder is absent).
//!
//! - `cargo bench -p reebrig --features bench --bench field`: criterion on the two small sizes.
//! - `REEBRIG_BENCH_ONESHOT=1 cargo bench -p reebrig --features bench --bench field`: one timed run of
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
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

#[path = "support/mod.rs"]
mod support;

/// `m` split 1-to-4 by edge midpoints ([`reebrig::shapes::subdivide`]:
/// the vertices of `m` keep their ids).
fn subdivide(m: &ManifoldMesh) -> ManifoldMesh {
    let mut p = m.positions().to_vec();
    let f = reebrig::shapes::subdivide(&mut p, m.faces());
    ManifoldMesh::new(p, f).expect("subdivision keeps the manifold")
}

fn base_meshes(max: usize) -> Vec<(String, ManifoldMesh)> {
    let path = support::shared_mesh("odedstein_armadillo.obj");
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

/// CPU seconds of this thread (the machine is shared: wall time includes
/// waiting for a core; every step here runs on one thread).
fn cpu() -> f64 {
    support::thread_cpu_ns() as f64 * 1e-9
}

/// (wall, cpu) seconds of `f`, and its result.
fn timed<T>(f: impl FnOnce() -> T) -> ((f64, f64), T) {
    let (w, c) = (Instant::now(), cpu());
    let r = f();
    ((w.elapsed().as_secs_f64(), cpu() - c), r)
}

fn oneshot() {
    let max: usize = std::env::var("REEBRIG_BENCH_MAX")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_100_000);
    let mtx = std::env::var("REEBRIG_BENCH_MTX").ok();
    println!("Thread CPU ms (wall ms in parentheses).");
    println!(
        "| mesh | V | laplacian (cotan / iDT) | assembly | symbolic | numeric | 1 solve | 20 solves | whole field | auto features | factor MB | peak RSS MB | simplicial symbolic / numeric |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for (name, m) in base_meshes(max) {
        let n = m.num_vertices();
        let (fixed, vals) = constraints(&m);
        let (t_lap, l) = timed(|| Laplacian::new(&m, LaplacianKind::default()));
        let (t_cot, _) = timed(|| Laplacian::new(&m, LaplacianKind::Cotan));
        let (t_idt, _) = timed(|| Laplacian::new(&m, LaplacianKind::IntrinsicDelaunay));
        let (t_fac, s) = timed(|| HarmonicSolver::new(&m, &l, &fixed).unwrap());
        let (t_one, f) = timed(|| s.solve(&vals).unwrap());
        black_box(f);
        let cols: Vec<Vec<f64>> = (0..20)
            .map(|j| vals.iter().map(|x| x * (j as f64 + 1.0)).collect())
            .collect();
        let (t_20, r) = timed(|| s.solve_many(&cols).unwrap());
        black_box(r);
        let (t_feat, c) = timed(|| {
            let feats = auto_features(&m, None, &FeatureOptions::default()).unwrap();
            feats.constraints(&m, BoundaryValues::Distance).unwrap()
        });
        black_box(c);
        let fb = s.factor_bytes() as f64 / 1048576.0;
        let rss = peak_rss_mb();
        drop(s);
        // Split of the factorization, from a second (CPU-timed) build.
        let c0 = cpu();
        let s2 = HarmonicSolver::new(&m, &l, &fixed).unwrap();
        let fac_cpu = cpu() - c0;
        let sw = s2.timings;
        let scale = fac_cpu / (sw.assembly + sw.symbolic + sw.numeric).max(1e-12);
        drop(s2);
        let simp = if n <= 300_000 {
            let c0 = cpu();
            let (a, b) = simplicial(&m, &l, &fixed);
            let sc = (cpu() - c0) / (a + b).max(1e-12);
            format!("{:.0} / {:.0}", a * sc * 1e3, b * sc * 1e3)
        } else {
            "skipped".into()
        };
        let ms = |t: (f64, f64)| format!("{:.1} ({:.0})", t.1 * 1e3, t.0 * 1e3);
        let split = |x: f64| format!("{:.1}", x * scale * 1e3);
        let whole = (t_lap.0 + t_fac.0 + t_one.0, t_lap.1 + t_fac.1 + t_one.1);
        println!(
            "| {name} | {n} | {} ({:.1} / {:.1}) | {} | {} | {} | {} | {} | {} | {} | {fb:.0} | {rss:.0} | {simp} |",
            ms(t_lap),
            t_cot.1 * 1e3,
            t_idt.1 * 1e3,
            split(sw.assembly),
            split(sw.symbolic),
            split(sw.numeric),
            ms(t_one),
            ms(t_20),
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
