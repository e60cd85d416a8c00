//! `reebrig skin` as a whole job: file bytes -> mesh -> weights for a
//! given skeleton ([`reebrig::skin::bind`]) -> GLB bytes, on the 42k-vertex
//! elephant and the 52k-vertex TOSCA michael of the shared meshes, each
//! with the skeleton `reebrig rig` builds for it (rigged once, outside the
//! timing); on a procedural quadruped with its true skeleton without them.
//!
//! One core, as the speed goal says: `RAYON_NUM_THREADS=1 taskset -c 1
//! nice cargo bench -p reebrig --features bench --bench skin`. The goal is ten times Blender's
//! bone-heat operator alone on the same mesh and skeleton (1.7 s on the
//! elephant, measured with `scripts/blender_bone_heat.py --time`).
//!
//! Groups: `skin` (the default job: large meshes on the coarse domain),
//! `skin_full` (the same with the full-resolution domain, the ratio the
//! coarse domain buys), `skin_scale` (the procedural quadruped subdivided
//! 1-to-4 up to about a million vertices: the time per vertex).

use criterion::{Criterion, criterion_group, criterion_main};
use reebrig::export::{ExportOptions, Rig as ExportRig, glb};
use reebrig::io::read_mesh_bytes;
use reebrig::io::rignet::SkeletonRig;
use reebrig::rig::{RigOptions, rig};
use reebrig::shapes::{CreatureParams, quadruped};
use reebrig::skin::bind::{SkinOptions, bind, export_skin};
use std::hint::black_box;
use std::path::{Path, PathBuf};

#[path = "support/mod.rs"]
mod support;

/// A mesh file's bytes and the skeleton to skin it with.
struct Case {
    name: String,
    path: PathBuf,
    bytes: Vec<u8>,
    rig: SkeletonRig,
}

/// A shared mesh with the skeleton `reebrig rig` gives it.
fn shared(file: &str) -> Option<Case> {
    let path = support::shared_mesh(file);
    let bytes = std::fs::read(&path).ok()?;
    let raw = read_mesh_bytes(&bytes, &path, None).ok()?;
    let r = rig(&raw, &RigOptions::default(), &mut |_| {}).ok()?;
    let rig = SkeletonRig::from_skeleton(r.skeleton(), None).ok()?;
    Some(Case {
        name: format!("{file} ({} v, {} joints)", raw.positions.len(), rig.len()),
        path,
        bytes,
        rig,
    })
}

/// The procedural quadruped (an OBJ in memory) and its true skeleton.
fn procedural() -> Case {
    let c = quadruped(&CreatureParams {
        resolution: 96,
        ..CreatureParams::default()
    });
    let mut obj = String::new();
    for p in c.mesh.positions() {
        obj.push_str(&format!("v {} {} {}\n", p[0], p[1], p[2]));
    }
    for t in c.mesh.faces() {
        obj.push_str(&format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1));
    }
    let mut text = String::new();
    for (name, p) in c.skeleton.names.iter().zip(&c.skeleton.joints) {
        text.push_str(&format!("joints {name} {} {} {}\n", p[0], p[1], p[2]));
    }
    for (child, parent) in c.skeleton.parents.iter().enumerate() {
        if let Some(parent) = parent {
            let names = &c.skeleton.names;
            text.push_str(&format!("hier {} {}\n", names[*parent], names[child]));
        }
    }
    let rig = reebrig::io::rignet::parse_rig_text(&text, None).expect("the true skeleton");
    Case {
        name: format!("quadruped/96 ({} v)", c.mesh.num_vertices()),
        path: PathBuf::from("quadruped.obj"),
        bytes: obj.into_bytes(),
        rig,
    }
}

/// The quadruped subdivided `times` times (an OBJ in memory).
fn subdivided(base: &Case, times: u32) -> Case {
    let raw = read_mesh_bytes(&base.bytes, &base.path, None).expect("the quadruped");
    let (mut p, mut f) = (raw.positions, raw.faces);
    for _ in 0..times {
        f = reebrig::shapes::subdivide(&mut p, &f);
    }
    let mut obj = String::new();
    for q in &p {
        obj.push_str(&format!("v {} {} {}\n", q[0], q[1], q[2]));
    }
    for t in &f {
        obj.push_str(&format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1));
    }
    Case {
        name: format!("quadruped/96 x4^{times} ({} v)", p.len()),
        path: base.path.clone(),
        bytes: obj.into_bytes(),
        rig: base.rig.clone(),
    }
}

/// Read, bind (`opts`), GLB bytes.
fn job(bytes: &[u8], path: &Path, rig: &SkeletonRig, opts: &SkinOptions) -> Vec<u8> {
    let raw = read_mesh_bytes(bytes, path, None).expect("readable");
    let b = bind(&raw.positions, &raw.faces, rig, opts).expect("bound");
    let (sk, weights) = export_skin(rig, &b.weights).expect("weights");
    let er = ExportRig {
        positions: &raw.positions,
        faces: &raw.faces,
        skeleton: &sk,
        weights: &weights,
    };
    glb::glb_bytes(&er, &ExportOptions::default()).expect("GLB")
}

fn bench(c: &mut Criterion) {
    let mut cases: Vec<Case> = ["sumner_elephant_cragl.obj", "tosca_michael0.off"]
        .iter()
        .filter_map(|f| shared(f))
        .collect();
    if cases.is_empty() {
        eprintln!("the shared meshes are not there: the procedural quadruped only");
        cases.push(procedural());
    }
    let full = SkinOptions {
        coarse: reebrig::skin::coarse::CoarseOptions {
            above: 0,
            ..Default::default()
        },
        ..SkinOptions::default()
    };
    for (group, opts) in [("skin", SkinOptions::default()), ("skin_full", full)] {
        let mut g = c.benchmark_group(group);
        g.sample_size(10);
        for case in &cases {
            g.bench_function(&case.name, |b| {
                b.iter(|| black_box(job(&case.bytes, &case.path, &case.rig, &opts)))
            });
        }
        g.finish();
    }
    let base = procedural();
    let mut g = c.benchmark_group("skin_scale");
    g.sample_size(10);
    for times in 0..4 {
        let case = subdivided(&base, times);
        g.bench_function(&case.name, |b| {
            b.iter(|| {
                black_box(job(
                    &case.bytes,
                    &case.path,
                    &case.rig,
                    &SkinOptions::default(),
                ))
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
