//! Timed runs per mesh, field and path, 10k to 2.6M vertices, repeated
//! until they add up to 0.5 s of CPU (the clock below ticks in
//! milliseconds), reporting per run the wall time and the thread's own CPU
//! time (from /proc/thread-self/schedstat, robust to a loaded machine),
//! vertices per CPU second (sorting included:
//! `ScalarField::new` is inside the timed part) and working memory per
//! vertex. Paths: `auto` is [`reeb_graph_with_stats`] (the contour tree on
//! the genus-0 icospheres, the sweep on the tori), `general` forces the
//! sweep with dynamic connectivity ([`reeb_graph_general`]).
//!
//! Run: `nice cargo bench -p reebrig --features bench --bench reeb_cpu`; `REEB_BENCH_MAX=N`
//! skips meshes above N vertices (default 3000000), `REEB_BENCH_GENERAL=0`
//! skips the (slow) general path on the icospheres.

use reebrig::field::ScalarField;
use reebrig::mesh::ManifoldMesh;
use reebrig::reeb::{ReebError, ReebGraph, SweepStats, reeb_graph_general, reeb_graph_with_stats};
use reebrig::shapes::{icosphere, torus};
use std::time::Instant;

#[path = "support/mod.rs"]
mod support;
use support::thread_cpu_ns as cpu_ns;

type Graph = fn(&ManifoldMesh, &ScalarField) -> Result<(ReebGraph, SweepStats), ReebError>;

fn run(name: &str, m: &ManifoldMesh, general: bool) {
    let n = m.num_vertices();
    let mut paths: Vec<(&str, Graph)> = vec![("auto", reeb_graph_with_stats)];
    if general {
        paths.push(("general", reeb_graph_general));
    }
    for (fname, vals) in support::reeb_fields(m) {
        for &(pname, graph) in &paths {
            let (c0, t0) = (cpu_ns(), Instant::now());
            let (mut sort, mut reps) = (0u64, 0u32);
            let (g, stats) = loop {
                let c = cpu_ns();
                let f = ScalarField::new(vals.clone()).unwrap();
                sort += cpu_ns() - c;
                let out = graph(m, &f).unwrap();
                reps += 1;
                if cpu_ns() - c0 >= 500_000_000 {
                    break out;
                }
            };
            let (c2, wall) = (cpu_ns(), t0.elapsed());
            let r = f64::from(reps);
            let cpu = (c2 - c0) as f64 * 1e-9 / r;
            println!(
                "| {name} | {fname} | {pname} | {n} | {} | {reps} | {:.4} | {:.4} | {:.4} | {:.0} | {:.0} | {:.0} |",
                g.nodes.len(),
                wall.as_secs_f64() / r,
                cpu,
                sort as f64 * 1e-9 / r,
                n as f64 / cpu,
                cpu * 1e9 / n as f64,
                stats.working_bytes as f64 / n as f64
            );
        }
    }
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let var = |k: &str, d: usize| {
        std::env::var(k)
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(d)
    };
    let max = var("REEB_BENCH_MAX", 3_000_000);
    let general = var("REEB_BENCH_GENERAL", 1) != 0;
    println!(
        "| mesh | field | path | vertices | nodes | runs | wall s | cpu s (sort+graph) | sort s | vertices/cpu-s | ns/vertex | bytes/vertex |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for s in 5..=9u32 {
        if 10 * 4usize.pow(s) + 2 <= max {
            run(&format!("icosphere{s}"), &icosphere(1.0, s), general);
        }
    }
    for k in [200u32, 800, 2000, 2800] {
        if (k * k / 4) as usize <= max {
            run(
                &format!("torus{k}x{}", k / 4),
                &torus(1.0, 0.3, k, k / 4),
                false,
            );
        }
    }
}
