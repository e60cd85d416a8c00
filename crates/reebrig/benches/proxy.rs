//! Proxy path speed: a 42k-vertex dirty asset (a procedural
//! quadruped with two separate eyes, so `--proxy auto` takes the proxy)
//! from OBJ bytes to skinned GLB bytes; the proxy alone against its grid
//! resolution. Run with
//! `nice cargo bench -p reebrig --features bench --bench proxy` (set `RAYON_NUM_THREADS=1` for the
//! one-core figure). Measured on a shared 2-core machine, one thread,
//! load 2.5: OBJ to GLB 0.56 s; the proxy alone 0.37 s at resolution 128.
//! The proxy's time grows as about res^1.8 (4.3k / 9.5k / 16.9k / 38k /
//! 68k proxy vertices at resolution 64 / 96 / 128 / 192 / 256, 4.3 to 4.5
//! res^2 winding queries).

use criterion::{Criterion, criterion_group, criterion_main};
use reebrig::mesh::RawMesh;
use reebrig::proxy::{ProxyOptions, build_proxy};
use reebrig::rig::{RigOptions, rig};
use reebrig::shapes::{CreatureParams, icosphere, quadruped};
use std::hint::black_box;
use std::path::Path;

#[path = "support/mod.rs"]
mod support;

/// A quadruped of about `50k` vertices plus two eyeballs as separate
/// components.
fn dirty_quadruped() -> RawMesh {
    let c = quadruped(&CreatureParams {
        resolution: 200,
        ..CreatureParams::default()
    });
    let mut positions = c.mesh.positions().to_vec();
    let mut faces = c.mesh.faces().to_vec();
    let head = c.skeleton.joints[c.skeleton.index_of("head").unwrap_or(0)];
    let eye = icosphere(0.02, 2);
    for s in [-1.0, 1.0] {
        let n = positions.len() as u32;
        positions.extend(eye.positions().iter().map(|q| {
            [
                q[0] + head[0] + 0.05,
                q[1] + head[1] + 0.03,
                q[2] + s * 0.04,
            ]
        }));
        faces.extend(eye.faces().iter().map(|t| t.map(|i| i + n)));
    }
    RawMesh {
        positions,
        faces,
        non_triangle_faces: 0,
    }
}

fn bench(c: &mut Criterion) {
    let m = dirty_quadruped();
    let mut obj = Vec::new();
    reebrig::io::write_obj_to(&mut obj, &m.positions, &m.faces).unwrap();
    eprintln!(
        "asset: {} vertices, {} faces",
        m.positions.len(),
        m.faces.len()
    );
    let mut g = c.benchmark_group("proxy");
    g.sample_size(10);
    g.warm_up_time(std::time::Duration::from_secs(1));
    g.measurement_time(std::time::Duration::from_secs(8));
    g.bench_function(format!("obj_to_glb_{}k", m.positions.len() / 1000), |b| {
        b.iter(|| {
            let raw = reebrig::io::read_mesh_bytes(&obj, Path::new("a.obj"), None).unwrap();
            let r = rig(&raw, &RigOptions::default(), &mut |_| {}).unwrap();
            assert_eq!(r.path.kind, reebrig::proxy::PathKind::Proxy);
            black_box(support::glb_of(&raw, &r))
        })
    });
    for res in [64u32, 96, 128, 192, 256] {
        let o = ProxyOptions {
            resolution: res,
            vertex_budget: usize::MAX,
            ..ProxyOptions::default()
        };
        let p = build_proxy(&m.positions, &m.faces, &o).unwrap();
        eprintln!(
            "resolution {res}: {} proxy vertices, {} winding queries",
            p.mesh.num_vertices(),
            p.samples_evaluated
        );
        g.bench_function(format!("build_proxy_res{res}"), |b| {
            b.iter(|| black_box(build_proxy(&m.positions, &m.faces, &o).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
