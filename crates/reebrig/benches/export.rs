//! Export and posing speed: GLB / BVH / JSON / PLY bytes and LBS / DQS of a
//! capsule rig (icosphere stretched along +Y, 3-joint chain, nearest-bone
//! weights) at 40k and 160k vertices. Run with `nice cargo bench -p reebrig --features bench --bench export`.

use criterion::{Criterion, criterion_group, criterion_main};
use reebrig::export::{ExportOptions, Rig, bvh, glb, json, ply};
use reebrig::pose::{Pose, deform_dqs, deform_lbs};
use reebrig::skeleton::JointId;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    for sub in [6u32, 7] {
        let (p, f, s) = reebrig::shapes::capsule_rig(0.3, 2.0, sub);
        let w = reebrig::skin::nearest_bone_weights(&p, &s);
        let rig = Rig {
            positions: &p,
            faces: &f,
            skeleton: &s,
            weights: &w,
        };
        let o = ExportOptions::default();
        let n = p.len();
        c.bench_function(&format!("glb_bytes {n} vertices"), |b| {
            b.iter(|| glb::glb_bytes(black_box(&rig), &o).unwrap())
        });
        c.bench_function(&format!("json_string {n} vertices"), |b| {
            b.iter(|| json::json_string(black_box(&rig), &o, None).unwrap())
        });
        c.bench_function(&format!("ply_bytes {n} vertices"), |b| {
            b.iter(|| ply::ply_bytes(black_box(&rig), &o).unwrap())
        });
        c.bench_function(&format!("bvh_string {n} vertices"), |b| {
            b.iter(|| bvh::bvh_string(black_box(&rig), &o, &bvh::BvhOptions::default()).unwrap())
        });
        let mut pose = Pose::rest(3);
        pose.rotate(JointId(1), [0.0, 0.0, 1.0], 60.0).unwrap();
        c.bench_function(&format!("deform_lbs {n} vertices"), |b| {
            b.iter(|| deform_lbs(black_box(&p), &w, &s, &pose).unwrap())
        });
        c.bench_function(&format!("deform_dqs {n} vertices"), |b| {
            b.iter(|| deform_dqs(black_box(&p), &w, &s, &pose).unwrap())
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
