//! Reading speed of the mesh readers on a 1M-vertex grid (1000 x 1000
//! vertices, 1,998,002 triangles, bumpy so that coordinates have full
//! precision): binary PLY (float32 and float64 coordinates), OBJ as
//! exporters write it (6 decimals) and OBJ with shortest round-trip
//! doubles (17 significant digits, the slow float path), plus `tobj` on the
//! 6-decimal OBJ for comparison. Prints vertices per second (one read after
//! a warm-up, then criterion's statistics) and the bytes of the `RawMesh`
//! per vertex (allocated capacity).
//!
//! The machine may be shared: next to wall time, the parse of bytes
//! already in memory is also timed in CPU time of the thread
//! (`/proc/thread-self/schedstat`), which waiting for a core does not
//! inflate.
//!
//! Goals: binary PLY >= 20M vertices/s, OBJ >= 5M vertices/s,
//! memory under 200 bytes per vertex.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use reebrig::io::{PlyEncoding, read_mesh, write_obj, write_ply};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

const N: usize = 1000;

fn grid() -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut p = Vec::with_capacity(N * N);
    for j in 0..N {
        for i in 0..N {
            let (x, y) = (i as f64 / (N - 1) as f64, j as f64 / (N - 1) as f64);
            p.push([x, y, 0.1 * (7.0 * x).sin() * (5.0 * y).cos()]);
        }
    }
    let mut f = Vec::with_capacity(2 * (N - 1) * (N - 1));
    for j in 0..N - 1 {
        for i in 0..N - 1 {
            let v = (j * N + i) as u32;
            let n = N as u32;
            f.push([v, v + 1, v + n + 1]);
            f.push([v, v + n + 1, v + n]);
        }
    }
    (p, f)
}

fn write_ply_f32(path: &Path, p: &[[f64; 3]], f: &[[u32; 3]]) {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    write!(
        w,
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
         element face {}\nproperty list uchar int vertex_indices\nend_header\n",
        p.len(),
        f.len()
    )
    .unwrap();
    for q in p {
        for c in q {
            w.write_all(&(*c as f32).to_le_bytes()).unwrap();
        }
    }
    for t in f {
        w.write_all(&[3]).unwrap();
        for i in t {
            w.write_all(&(*i as i32).to_le_bytes()).unwrap();
        }
    }
}

fn write_obj_6(path: &Path, p: &[[f64; 3]], f: &[[u32; 3]]) {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    for q in p {
        writeln!(w, "v {:.6} {:.6} {:.6}", q[0], q[1], q[2]).unwrap();
    }
    for t in f {
        writeln!(w, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1).unwrap();
    }
}

fn report(label: &str, path: &Path, nv: usize, run: impl Fn() -> (usize, usize)) {
    run();
    let t = Instant::now();
    let (v, bytes) = run();
    let s = t.elapsed().as_secs_f64();
    assert_eq!(v, nv);
    let size = std::fs::metadata(path).unwrap().len() as f64;
    println!(
        "{label:<28} {:>7.1} M vertices/s  {:>6.1} ms  {:>6.0} MB/s  RawMesh {:>5.1} bytes/vertex  file {:>5.1} bytes/vertex",
        nv as f64 / s / 1e6,
        s * 1e3,
        size / s / 1e6,
        bytes as f64 / nv as f64,
        size / nv as f64,
    );
}

#[path = "support/mod.rs"]
mod support;
use support::thread_cpu_ns as cpu_ns;

fn ours(path: PathBuf) -> impl Fn() -> (usize, usize) {
    move || {
        let m = read_mesh(&path).unwrap();
        (
            m.positions.len(),
            m.positions.capacity() * 24 + m.faces.capacity() * 12,
        )
    }
}

fn bench(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("reebrig-bench-read-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (p, f) = grid();
    let nv = p.len();
    let files = [
        ("PLY binary float32", dir.join("g32.ply")),
        ("PLY binary float64", dir.join("g64.ply")),
        ("OBJ 6 decimals", dir.join("g6.obj")),
        ("OBJ round-trip doubles", dir.join("g17.obj")),
    ];
    write_ply_f32(&files[0].1, &p, &f);
    write_ply(
        &files[1].1,
        &p,
        &f,
        None,
        None,
        PlyEncoding::BinaryLittleEndian,
    )
    .unwrap();
    write_obj_6(&files[2].1, &p, &f);
    write_obj(&files[3].1, &p, &f).unwrap();
    drop((p, f));

    println!("one read each ({nv} vertices):");
    let (c0, t) = (cpu_ns(), Instant::now());
    let mut fill_p: Vec<[f64; 3]> = Vec::with_capacity(nv);
    let mut fill_f: Vec<[u32; 3]> = Vec::with_capacity(2 * nv);
    for i in 0..nv {
        fill_p.push([i as f64; 3]);
        fill_f.push([i as u32; 3]);
        fill_f.push([i as u32; 3]);
    }
    println!(
        "baseline: filling a RawMesh of that size (first touch of its {} MB): {:.1} ms wall, {:.1} ms CPU",
        (fill_p.capacity() * 24 + fill_f.capacity() * 12) >> 20,
        t.elapsed().as_secs_f64() * 1e3,
        (cpu_ns() - c0) as f64 * 1e-6
    );
    drop((fill_p, fill_f));
    for (label, path) in &files {
        report(label, path, nv, ours(path.clone()));
        let t = Instant::now();
        let bytes = std::fs::read(path).unwrap();
        let s = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let c0 = cpu_ns();
        let m = reebrig::io::read_mesh_bytes(&bytes, path, None).unwrap();
        let c = (cpu_ns() - c0) as f64 * 1e-9;
        let p = t.elapsed().as_secs_f64();
        println!(
            "  of which fs::read {:.1} ms, parsing {:.1} ms wall ({:.1} M vertices/s from memory), {:.1} ms on the CPU ({:.1} M vertices/s)",
            s * 1e3,
            p * 1e3,
            m.positions.len() as f64 / p / 1e6,
            c * 1e3,
            m.positions.len() as f64 / c / 1e6
        );
    }
    let obj6 = files[2].1.clone();
    report("tobj 4 on OBJ 6 decimals", &obj6, nv, || {
        let opts = tobj::LoadOptions {
            triangulate: true,
            ..Default::default()
        };
        let mut r = std::io::BufReader::new(std::fs::File::open(&obj6).unwrap());
        let (models, _) =
            tobj::load_obj_buf(&mut r, &opts, |_| Err(tobj::LoadError::GenericFailure)).unwrap();
        let v = models.iter().map(|m| m.mesh.positions.len() / 3).sum();
        let b = models
            .iter()
            .map(|m| m.mesh.positions.capacity() * 4 + m.mesh.indices.capacity() * 4)
            .sum();
        (v, b)
    });

    let mut g = c.benchmark_group("read_1M_vertices");
    g.sample_size(10);
    g.throughput(Throughput::Elements(nv as u64));
    for (label, path) in &files {
        let run = ours(path.clone());
        g.bench_function(*label, |b| b.iter(&run));
    }
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
