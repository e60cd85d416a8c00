//! Analysis and conditioning speed on a ~1M-vertex soup: an icosphere
//! (655k vertices) exploded into one vertex triple per face (3.9M corner
//! vertices, every one welded back), and the clean icosphere. Prints
//! vertices per second of input.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use reebrig::mesh::{ConditionOptions, RawMesh, analyze, condition};
use reebrig::shapes::icosphere;
use std::hint::black_box;

fn soups() -> (RawMesh, RawMesh) {
    let m = icosphere(1.0, 8);
    let clean = RawMesh {
        positions: m.positions().to_vec(),
        faces: m.faces().to_vec(),
        non_triangle_faces: 0,
    };
    let mut positions = Vec::with_capacity(3 * clean.faces.len());
    let mut faces = Vec::with_capacity(clean.faces.len());
    for t in &clean.faces {
        let n = positions.len() as u32;
        for &v in t {
            positions.push(clean.positions[v as usize]);
        }
        faces.push([n, n + 1, n + 2]);
    }
    let exploded = RawMesh {
        positions,
        faces,
        non_triangle_faces: 0,
    };
    (clean, exploded)
}

fn bench(c: &mut Criterion) {
    let (clean, exploded) = soups();
    let opts = ConditionOptions::default();
    let mut g = c.benchmark_group("mesh");
    g.sample_size(10);
    for (name, raw) in [("clean", &clean), ("exploded", &exploded)] {
        g.throughput(Throughput::Elements(raw.positions.len() as u64));
        g.bench_function(format!("analyze/{name}"), |b| {
            b.iter(|| black_box(analyze(black_box(raw))))
        });
        g.bench_function(format!("condition/{name}"), |b| {
            b.iter(|| black_box(condition(black_box(raw), &opts).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
