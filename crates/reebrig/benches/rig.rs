//! The whole rig, per stage: file bytes -> mesh -> rig ->
//! GLB bytes, on procedural quadrupeds from about 10k to 200k vertices and,
//! when `../shared` is beside the checkout, on the 52k-vertex TOSCA
//! michael and the 42k-vertex elephant.
//!
//! - `nice cargo bench -p reebrig --features bench --bench rig`: criterion on the whole job (load to
//!   GLB bytes) for the ~50k-vertex quadruped, michael and the elephant, and
//!   on a slider move of the studio (group `slider`: [`Rigger::run_from`]
//!   from simplification, the threshold moved back and forth, on a kept
//!   rigger) for michael and the elephant; group `scaling`: the whole job
//!   from about 10k to about 1M vertices (quadrupeds, the elephant
//!   subdivided), throughput in vertices per second (`-- scaling` after
//!   `--bench rig` runs it alone).
//! - `REEBRIG_BENCH_ONESHOT=1 nice cargo bench -p reebrig --features bench --bench rig`: every mesh,
//!   the median of five runs of every stage (read, the first pass when
//!   the morphology reran the pipeline with the head as source, the
//!   stages of [`reebrig::rig::Rig::timings`], GLB bytes), printed as a markdown
//!   table with microseconds per vertex and the ratio of simplification +
//!   embedding to the harmonic field (the aim: under 1).
//!
//! Run with `RAYON_NUM_THREADS=1` for the one-core figures (the winding
//! numbers of the inside test are the only parallel part).

use criterion::{Criterion, Throughput, criterion_group};
use reebrig::io::{PlyEncoding, read_mesh_bytes, write_ply_to};
use reebrig::rig::{RigOptions, Rigger, Stage, rig};
use reebrig::shapes::{CreatureParams, quadruped, subdivide};
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

#[path = "support/mod.rs"]
mod support;

/// A named mesh file, as bytes.
struct Input {
    name: String,
    path: PathBuf,
    bytes: Vec<u8>,
}

fn quadruped_ply(resolution: u32) -> Input {
    let c = quadruped(&CreatureParams {
        resolution,
        ..CreatureParams::default()
    });
    let mut bytes = Vec::new();
    write_ply_to(
        &mut bytes,
        c.mesh.positions(),
        c.mesh.faces(),
        None,
        None,
        PlyEncoding::BinaryLittleEndian,
    )
    .expect("writing to memory");
    Input {
        name: format!("quadruped/{resolution} ({} v)", c.mesh.num_vertices()),
        path: PathBuf::from(format!("quadruped_{resolution}.ply")),
        bytes,
    }
}

fn shared(file: &str) -> Option<Input> {
    let path = support::shared_mesh(file);
    let bytes = std::fs::read(&path).ok()?;
    Some(Input {
        name: file.to_string(),
        path,
        bytes,
    })
}

/// Read, rig and write the GLB bytes; the per-stage seconds, read first
/// and GLB last.
fn job(input: &Input, opts: &RigOptions) -> (usize, Vec<(&'static str, f64)>) {
    let t = Instant::now();
    let raw = read_mesh_bytes(&input.bytes, &input.path, None).expect("readable");
    let mut stages = vec![("read", t.elapsed().as_secs_f64())];
    let r = rig(&raw, opts, &mut |_| {}).expect("rigged");
    // A rerun with the head as source (morphology) reports the passes it
    // threw away apart.
    stages.push(("first pass", r.morphology.first_pass_seconds));
    stages.extend(r.timings.iter().map(|(s, t)| (s.name(), *t)));
    let t = Instant::now();
    black_box(support::glb_of(&raw, &r));
    stages.push(("glb", t.elapsed().as_secs_f64()));
    (raw.positions.len(), stages)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn oneshot(inputs: &[Input]) {
    let opts = RigOptions::default();
    let mut header = false;
    for input in inputs {
        let runs: Vec<_> = (0..5).map(|_| job(input, &opts)).collect();
        let n = runs[0].0;
        // A fixed set of columns: the proxy stage runs on some meshes only.
        let names = [
            "read",
            "first pass",
            "condition",
            "proxy",
            "features",
            "field",
            "reeb",
            "simplify",
            "embed",
            "morphology",
            "skin",
            "glb",
        ];
        let stage = |r: &(usize, Vec<(&'static str, f64)>), name: &str| {
            r.1.iter().filter(|s| s.0 == name).fold(0.0, |a, s| a + s.1)
        };
        let med: Vec<f64> = names
            .iter()
            .map(|&name| median(runs.iter().map(|r| stage(r, name)).collect()))
            .collect();
        if !header {
            println!(
                "| mesh | vertices | {} | total ms | us/vertex | (simplify+embed)/field |",
                names.join(" ms | ") + " ms"
            );
            println!("|{}", "---|".repeat(names.len() + 5));
            header = true;
        }
        let get = |name: &str| {
            names
                .iter()
                .position(|&x| x == name)
                .map_or(0.0, |k| med[k])
        };
        let total: f64 = med.iter().sum();
        let cells: Vec<String> = med.iter().map(|t| format!("{:.1}", t * 1e3)).collect();
        println!(
            "| {} | {n} | {} | {:.1} | {:.2} | {:.3} |",
            input.name,
            cells.join(" | "),
            total * 1e3,
            total * 1e6 / n as f64,
            (get("simplify") + get("embed")) / get("field"),
        );
    }
}

fn inputs(oneshot: bool) -> Vec<Input> {
    let sizes: &[u32] = if oneshot {
        &[100, 160, 230, 330]
    } else {
        &[230]
    };
    let mut v: Vec<Input> = sizes.iter().map(|&r| quadruped_ply(r)).collect();
    v.extend(SHARED.iter().filter_map(|f| shared(f)));
    v
}

/// The shared meshes of the goals: 52k vertices through the proxy, 42k
/// direct.
const SHARED: [&str; 2] = ["tosca_michael0.off", "sumner_elephant_cragl.obj"];

/// A slider move on a kept rigger: simplification again with the
/// threshold `beta`, and the stages after it.
fn slider(c: &mut Criterion) {
    let mut g = c.benchmark_group("slider");
    g.sample_size(10);
    for input in SHARED.iter().filter_map(|f| shared(f)) {
        let raw = read_mesh_bytes(&input.bytes, &input.path, None).expect("readable");
        let opts = RigOptions::default();
        let mut rigger = Rigger::new(&raw, &opts, &mut |_| {}).expect("rigged");
        rigger.run(&mut |_| {}).expect("rigged");
        let beta = opts.simplify.beta;
        let mut moved = opts.clone();
        let mut step = 0u32;
        g.bench_function(format!("simplify beta {}", input.name), |b| {
            b.iter(|| {
                step += 1;
                moved.simplify.beta = beta * if step.is_multiple_of(2) { 1.0 } else { 1.25 };
                black_box(rigger.run_from(Stage::Simplify, &moved, &mut |_| {}))
            })
        });
    }
    g.finish();
}

/// The elephant midpoint-subdivided `times` times (42k, 169k, 677k
/// vertices: the same shape, so the same skeleton), as PLY bytes.
fn elephant_subdivided(times: u32) -> Option<Input> {
    let e = shared("sumner_elephant_cragl.obj")?;
    let raw = read_mesh_bytes(&e.bytes, &e.path, None).expect("readable");
    let (mut positions, mut faces) = (raw.positions, raw.faces);
    for _ in 0..times {
        faces = subdivide(&mut positions, &faces);
    }
    let mut bytes = Vec::new();
    write_ply_to(
        &mut bytes,
        &positions,
        &faces,
        None,
        None,
        PlyEncoding::BinaryLittleEndian,
    )
    .expect("writing to memory");
    Some(Input {
        name: format!("elephant x{} ({} v)", 4u32.pow(times), positions.len()),
        path: PathBuf::from("elephant.ply"),
        bytes,
    })
}

/// Time per vertex of the whole job from about 10k to about 1M vertices:
/// procedural quadrupeds (10k, 54k, 250k) and the elephant subdivided
/// (42k, 169k, 677k); criterion's throughput is vertices per second.
fn scaling(c: &mut Criterion) {
    let opts = RigOptions::default();
    let mut v: Vec<Input> = [100, 230, 500].iter().map(|&r| quadruped_ply(r)).collect();
    v.extend((0..3).filter_map(elephant_subdivided));
    let mut g = c.benchmark_group("scaling");
    g.sample_size(10);
    for input in v {
        let raw = read_mesh_bytes(&input.bytes, &input.path, None).expect("readable");
        g.throughput(Throughput::Elements(raw.positions.len() as u64));
        g.bench_function(format!("load to glb {}", input.name), |b| {
            b.iter(|| job(black_box(&input), &opts))
        });
    }
    g.finish();
}

fn bench(c: &mut Criterion) {
    let opts = RigOptions::default();
    for input in inputs(false) {
        let mut g = c.benchmark_group("rig");
        g.sample_size(10);
        g.bench_function(format!("load to glb {}", input.name), |b| {
            b.iter(|| job(black_box(&input), &opts))
        });
        g.finish();
    }
}

criterion_group!(benches, bench, slider, scaling);

fn main() {
    if std::env::var_os("REEBRIG_BENCH_ONESHOT").is_some() {
        oneshot(&inputs(true));
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
