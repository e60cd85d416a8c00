//! Large meshes: the whole job, mesh in memory to
//! GLB bytes, on meshes of about 100k, 500k, 1M and 2M vertices, with the
//! seconds of every stage and the microseconds per vertex (the scaling
//! should be linear: about the same per vertex at every size).
//!
//! The meshes are procedural (the quadruped of `shapes::quadruped`, at a
//! resolution that gives about N / 16 vertices, split twice 1-to-4 by
//! [`reebrig::shapes::subdivide`]), so the bench runs without
//! `../shared`; with it, the shared elephant split to 2.7M vertices is
//! added. Above the vertex budget every one takes the proxy path.
//!
//! `RAYON_NUM_THREADS=1 nice cargo bench -p reebrig --features bench --bench large` for the one-core
//! figures; `REEBRIG_LARGE_SIZES=100000,2000000` picks the sizes. Each
//! size runs once (a 2M-vertex job takes seconds); "first pass" is the
//! pass thrown away when the morphology reruns the pipeline with the
//! head as source (its conditioning and proxy are reused: they are
//! counted in their own columns). CPU is the process's user + system
//! time (Linux; 0 elsewhere), which a loaded machine inflates less than
//! the wall time.

use reebrig::mesh::RawMesh;
use reebrig::rig::{RigOptions, Stage, rig};
use reebrig::shapes::{CreatureParams, quadruped, subdivide};
use std::hint::black_box;
use std::time::Instant;

#[path = "support/mod.rs"]
mod support;
use support::{cpu_seconds, glb_of};

/// `positions` and `faces` split 1-to-4 `times` times.
fn split(mut positions: Vec<[f64; 3]>, mut faces: Vec<[u32; 3]>, times: u32) -> RawMesh {
    for _ in 0..times {
        faces = subdivide(&mut positions, &faces);
    }
    RawMesh {
        positions,
        faces,
        non_triangle_faces: 0,
    }
}

/// The quadruped at the resolution that gives about `n / 16` vertices,
/// split twice (about `n` vertices).
fn quadruped_of(n: usize) -> RawMesh {
    // About 1.03 res^2 vertices.
    let res = ((n as f64 / 16.0 / 1.03).sqrt().round() as u32).max(16);
    let c = quadruped(&CreatureParams {
        resolution: res,
        ..CreatureParams::default()
    });
    let (p, f) = c.mesh.into_parts();
    split(p, f, 2)
}

/// The shared elephant (42k vertices) split until it has `n`.
fn elephant(n: usize) -> Option<RawMesh> {
    let raw = reebrig::io::read_mesh(&support::shared_mesh("sumner_elephant_cragl.obj")).ok()?;
    let times = (0..8)
        .find(|&k| raw.positions.len() << (2 * k) >= n)
        .unwrap_or(8);
    Some(split(raw.positions, raw.faces, times))
}

const COLUMNS: [&str; 7] = [
    "condition",
    "proxy",
    "features",
    "field..morphology",
    "skin",
    "first pass (rest)",
    "glb",
];

/// Seconds per column, wall and CPU totals.
fn job(raw: &RawMesh) -> ([f64; 7], f64, f64) {
    let (t, c) = (Instant::now(), cpu_seconds());
    let r = rig(raw, &RigOptions::default(), &mut |_| {}).expect("rigged");
    let t_glb = Instant::now();
    black_box(glb_of(raw, &r));
    let glb_s = t_glb.elapsed().as_secs_f64();
    let (wall, cpu) = (t.elapsed().as_secs_f64(), cpu_seconds() - c);
    let mut col = [0.0; 7];
    let column = |s: Stage| match s {
        Stage::Condition => 0,
        Stage::Proxy => 1,
        Stage::Features => 2,
        Stage::Skin => 4,
        _ => 3,
    };
    for &(s, x) in &r.timings {
        col[column(s)] += x;
    }
    for &(s, x) in &r.first_pass_timings {
        match s {
            Stage::Condition | Stage::Proxy => col[column(s)] += x,
            _ => col[5] += x,
        }
    }
    // The rest of the thrown-away passes (their morphology, the hand-over).
    col[5] += (r.morphology.first_pass_seconds
        - r.first_pass_timings.iter().map(|t| t.1).sum::<f64>())
    .max(0.0);
    col[6] = glb_s;
    (col, wall, cpu)
}

fn main() {
    let sizes: Vec<usize> = std::env::var("REEBRIG_LARGE_SIZES")
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![100_000, 500_000, 1_000_000, 2_000_000]);
    let threads = rayon::current_num_threads();
    println!("large meshes, {threads} thread(s); seconds (wall) per stage");
    println!(
        "| mesh | vertices | {} | total s | CPU s | us/vertex (wall) | us/vertex (CPU) |",
        COLUMNS.join(" | ")
    );
    println!("|{}", "---|".repeat(COLUMNS.len() + 6));
    let mut meshes: Vec<(String, RawMesh)> = sizes
        .iter()
        .map(|&n| (format!("quadruped {n}"), quadruped_of(n)))
        .collect();
    if let Some(e) = elephant(2_000_000) {
        meshes.push(("elephant (split 3 times)".into(), e));
    }
    for (name, raw) in &meshes {
        let (col, wall, cpu) = job(raw);
        let n = raw.positions.len();
        let cells: Vec<String> = col.iter().map(|x| format!("{x:.2}")).collect();
        println!(
            "| {name} | {n} | {} | {wall:.2} | {cpu:.2} | {:.2} | {:.2} |",
            cells.join(" | "),
            wall * 1e6 / n as f64,
            cpu * 1e6 / n as f64
        );
    }
}
