//! One timed run per mesh and field, up to 2.6M vertices, reporting wall
//! time and the thread's own CPU time (from /proc/thread-self/schedstat,
//! robust to a loaded machine), vertices per CPU second and working memory
//! per vertex. Run: `nice cargo bench -p reebrig --bench reeb_cpu`.

use reebrig::field::ScalarField;
use reebrig::field::critical::classify_all;
use reebrig::mesh::ManifoldMesh;
use reebrig::reeb::reeb_graph_with_stats;
use reebrig::shapes::{icosphere, torus};
use std::time::Instant;

fn cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|x| x.parse().ok()))
        .unwrap_or(0)
}

fn run(name: &str, m: &ManifoldMesh) {
    let n = m.num_vertices();
    let height: Vec<f64> = m
        .positions()
        .iter()
        .map(|p| p[2] + 0.1 * p[0] + 0.01 * p[1])
        .collect();
    let mut s = 0x9E3779B97F4A7C15u64;
    let random: Vec<f64> = (0..n)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64
        })
        .collect();
    for (fname, vals) in [("height", height), ("random", random)] {
        let (c0, t0) = (cpu_ns(), Instant::now());
        let f = ScalarField::new(vals).unwrap();
        let c1 = cpu_ns();
        let crit = classify_all(m, &f);
        let c2 = cpu_ns();
        drop(crit);
        let c3 = cpu_ns();
        let (g, stats) = reeb_graph_with_stats(m, &f).unwrap();
        let (c4, wall) = (cpu_ns(), t0.elapsed());
        let cpu = (c4 - c0 - (c3 - c1)) as f64 * 1e-9; // sort + graph
        println!(
            "| {name} | {fname} | {n} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.0} | {:.0} |",
            g.nodes.len(),
            wall.as_secs_f64(),
            cpu,
            (c1 - c0) as f64 * 1e-9,
            (c2 - c1) as f64 * 1e-9,
            n as f64 / cpu,
            stats.working_bytes as f64 / n as f64
        );
    }
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let max: usize = std::env::var("REEB_BENCH_MAX")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3_000_000);
    println!(
        "| mesh | field | vertices | nodes | wall s | cpu s (sort+graph) | sort s | classify s | vertices/cpu-s | bytes/vertex |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for s in 5..=9u32 {
        if 10 * 4usize.pow(s) + 2 <= max {
            run(&format!("icosphere{s}"), &icosphere(1.0, s));
        }
    }
    for k in [200u32, 800, 2000, 2800] {
        if (k * k / 4) as usize <= max {
            run(&format!("torus{k}x{}", k / 4), &torus(1.0, 0.3, k, k / 4));
        }
    }
}
