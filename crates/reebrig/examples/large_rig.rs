//! Measures a rig of a large scan (issue 7, deliverable 4): a mesh file is
//! split 1-to-4 by edge midpoints until it has at least N vertices (the
//! shape does not change), then rigged with the defaults (above the
//! vertex budget: the proxy path), and the seconds of every stage are
//! printed, with the GLB written to memory.
//!
//! `cargo run --release --example large_rig -- FILE [N]` (N: 2 000 000).
//! Also prints the CPU time (the process's, Linux) and compares the
//! skeleton with the rig of the file as read (farthest joint from the
//! other skeleton's nearest, relative to the diagonal).

use std::time::Instant;

#[path = "../benches/support/cpu.rs"]
mod cpu;
use cpu::cpu_seconds;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let file = args.get(1).expect("usage: large_rig FILE [N]");
    let n: usize = args
        .get(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(2_000_000);
    let original = reebrig::io::read_mesh(std::path::Path::new(file)).expect("readable");
    let mut raw = original.clone();
    while raw.positions.len() < n {
        raw.faces = reebrig::shapes::subdivide(&mut raw.positions, &raw.faces);
    }
    println!(
        "{file}: {} vertices, {} faces",
        raw.positions.len(),
        raw.faces.len()
    );
    let (t, c) = (Instant::now(), cpu_seconds());
    let r =
        reebrig::rig::rig(&raw, &reebrig::rig::RigOptions::default(), &mut |_| {}).expect("rig");
    let (rig_s, rig_cpu) = (t.elapsed().as_secs_f64(), cpu_seconds() - c);
    for (stage, s) in &r.first_pass_timings {
        println!("  first pass {:<12} {s:.3} s", stage.name());
    }
    for (stage, s) in &r.timings {
        println!("  {:<12} {s:.3} s", stage.name());
    }
    println!(
        "  rig total {rig_s:.3} s (first pass {:.3} s, rerun: {}); path {} ({}); proxy {} vertices; {} joints",
        r.morphology.first_pass_seconds,
        r.morphology.rerun,
        r.path.kind.name(),
        r.path.reason,
        r.proxy.as_ref().map_or(0, |p| p.mesh.num_vertices()),
        r.skeleton().len()
    );
    println!("  rig CPU {rig_cpu:.3} s");
    let (t, c) = (Instant::now(), cpu_seconds());
    let weights =
        reebrig::skin::SkinWeights::from_sparse(&r.weights, r.skeleton().len()).expect("weights");
    let rig = reebrig::export::Rig {
        positions: &raw.positions,
        faces: &raw.faces,
        skeleton: r.skeleton(),
        weights: &weights,
    };
    let bytes = reebrig::export::glb::glb_bytes(&rig, &reebrig::export::ExportOptions::default())
        .expect("glb");
    let (glb_s, glb_cpu) = (t.elapsed().as_secs_f64(), cpu_seconds() - c);
    println!(
        "  glb          {glb_s:.3} s, CPU {glb_cpu:.3} s ({} bytes)",
        bytes.len()
    );
    let nv = raw.positions.len() as f64;
    println!(
        "  whole job {:.3} s wall, {:.3} s CPU: {:.2} / {:.2} us per vertex",
        rig_s + glb_s,
        rig_cpu + glb_cpu,
        (rig_s + glb_s) * 1e6 / nv,
        (rig_cpu + glb_cpu) * 1e6 / nv
    );
    // The same shape as read, rigged by the defaults (its own path): how
    // far the large rig's joints are from its joints.
    let o = reebrig::rig::rig(&original, &reebrig::rig::RigOptions::default(), &mut |_| {})
        .expect("rig of the file as read");
    let diag = reebrig::mesh::bounding_box(&original.positions)
        .map_or(1.0, |(lo, hi)| reebrig::mesh::vec3::dist(lo, hi));
    let far = |a: &reebrig::skeleton::Skeleton, b: &reebrig::skeleton::Skeleton| {
        a.joints()
            .iter()
            .map(|j| {
                b.joints()
                    .iter()
                    .map(|k| reebrig::mesh::vec3::dist(j.position, k.position))
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max)
            / diag
    };
    let leaves = |s: &reebrig::skeleton::Skeleton| {
        let mut children = vec![0; s.len()];
        for j in s.joints() {
            if let Some(p) = j.parent {
                children[p.0 as usize] += 1;
            }
        }
        children.iter().filter(|&&c| c == 0).count()
    };
    println!(
        "  against the file as read ({} path, {} joints, {} leaves, {:?}): large {} joints, {} leaves, {:?}; farthest joint {:.1} % / {:.1} % of the diagonal (large to read / read to large)",
        o.path.kind.name(),
        o.skeleton().len(),
        leaves(o.skeleton()),
        o.morphology.class,
        r.skeleton().len(),
        leaves(r.skeleton()),
        r.morphology.class,
        100.0 * far(r.skeleton(), o.skeleton()),
        100.0 * far(o.skeleton(), r.skeleton())
    );
}
