//! Benchmark of the Reeb graph (sorting included): icospheres
//! (`icosphere(1, s)`, s = 5..9: 10k to 2.6M vertices; genus 0, so the
//! contour-tree path, and also forced through the general sweep) and tori
//! (genus 1: the general sweep), under a height field and a random field.
//! Reports vertices per second (criterion throughput) and, once per mesh,
//! the working memory per vertex.
//!
//! Run: `nice cargo bench -p reebrig --features bench --bench reeb`; `REEB_BENCH_MAX=N`
//! skips meshes above N vertices (default 200000; the single-run table
//! of `reeb_cpu` covers the larger ones).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use reebrig::field::ScalarField;
use reebrig::mesh::ManifoldMesh;
use reebrig::reeb::{reeb_graph, reeb_graph_general, reeb_graph_with_stats};
use reebrig::shapes::{icosphere, torus};
use std::hint::black_box;

#[path = "support/mod.rs"]
mod support;

fn bench(c: &mut Criterion) {
    let max: usize = std::env::var("REEB_BENCH_MAX")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(200_000);
    let mut meshes: Vec<(String, ManifoldMesh)> = Vec::new();
    for s in 5..=9u32 {
        if 10 * 4usize.pow(s) + 2 <= max {
            meshes.push((format!("icosphere{s}"), icosphere(1.0, s)));
        }
    }
    for n in [200u32, 800, 2000] {
        if (n * n / 4) as usize <= max {
            meshes.push((format!("torus{n}x{}", n / 4), torus(1.0, 0.3, n, n / 4)));
        }
    }
    let mut group = c.benchmark_group("reeb_sweep");
    group.sample_size(10);
    group.warm_up_time(std::time::Duration::from_millis(500));
    group.measurement_time(std::time::Duration::from_secs(3));
    for (name, m) in &meshes {
        let n = m.num_vertices();
        for (fname, values) in support::reeb_fields(m) {
            let f = ScalarField::new(values.clone()).unwrap();
            let (g, stats) = reeb_graph_with_stats(m, &f).unwrap();
            eprintln!(
                "{name} {fname}: {n} vertices, {} nodes, {} arcs, {:.0} bytes/vertex working memory",
                g.nodes.len(),
                g.arcs.len(),
                stats.working_bytes as f64 / n as f64
            );
            group.throughput(Throughput::Elements(n as u64));
            group.bench_with_input(BenchmarkId::new(name.as_str(), fname), &values, |b, v| {
                b.iter(|| {
                    let f = ScalarField::new(v.clone()).unwrap();
                    black_box(reeb_graph(m, &f).unwrap())
                })
            });
            if m.genus() == Some(0) {
                let id = BenchmarkId::new(format!("{name}-general"), fname);
                group.bench_with_input(id, &values, |b, v| {
                    b.iter(|| {
                        let f = ScalarField::new(v.clone()).unwrap();
                        black_box(reeb_graph_general(m, &f).unwrap())
                    })
                });
            }
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
