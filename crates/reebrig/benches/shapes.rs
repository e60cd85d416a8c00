//! Build time of the procedural shapes: the creatures at
//! their default resolution (64 cells along the longest side), the demo
//! character (resolution 128) and the genus-g surfaces at their minimum
//! resolution. The goal is for tests: under 50 ms per default shape in a
//! debug build (measured by the ignored test `shapes::creature::tests::stats`);
//! this benchmark gives the release figures.

use criterion::{Criterion, criterion_group, criterion_main};
use reebrig::shapes::{CreatureParams, biped, demo, genus_surface, hand, octopus, quadruped};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let p = CreatureParams::default();
    let mut g = c.benchmark_group("shapes");
    g.sample_size(20);
    g.bench_function("quadruped", |b| b.iter(|| black_box(quadruped(&p))));
    g.bench_function("biped", |b| b.iter(|| black_box(biped(&p))));
    g.bench_function("hand", |b| b.iter(|| black_box(hand(&p))));
    g.bench_function("octopus8", |b| b.iter(|| black_box(octopus(8, &p))));
    g.bench_function("demo", |b| b.iter(|| black_box(demo())));
    g.bench_function("genus5", |b| b.iter(|| black_box(genus_surface(5, 0))));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
