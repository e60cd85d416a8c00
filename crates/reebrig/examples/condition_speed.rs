//! Times mesh conditioning alone on a large mesh (issue 7, deliverable 4):
//! a mesh file is split 1-to-4 by edge midpoints until it has at least N
//! vertices, then conditioned R times; prints the best wall and CPU
//! seconds, microseconds per vertex, and a digest of the whole result
//! (mesh, maps, report, adjacency) so that two builds can be compared.
//!
//! `cargo run --release --example condition_speed -- FILE [N] [R]`
//! (N: 2 000 000, R: 3). `SOUP=1` explodes the mesh into a soup first
//! (every face its own three vertices), so that welding does the work.

use std::time::Instant;

#[path = "../benches/support/cpu.rs"]
mod cpu;
use cpu::cpu_seconds;

/// FNV-1a over 64-bit words.
struct Digest(u64);
impl Digest {
    fn word(&mut self, w: u64) {
        for b in w.to_le_bytes() {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x100000001b3);
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let file = args.get(1).expect("usage: condition_speed FILE [N] [R]");
    let n: usize = args
        .get(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(2_000_000);
    let reps: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(3);
    let mut raw = reebrig::io::read_mesh(std::path::Path::new(file)).expect("readable");
    while raw.positions.len() < n {
        raw.faces = reebrig::shapes::subdivide(&mut raw.positions, &raw.faces);
    }
    if std::env::var("SOUP").is_ok() {
        let mut positions = Vec::with_capacity(3 * raw.faces.len());
        for (f, t) in raw.faces.iter_mut().enumerate() {
            for (k, v) in t.iter_mut().enumerate() {
                positions.push(raw.positions[*v as usize]);
                *v = (3 * f + k) as u32;
            }
        }
        raw.positions = positions;
    }
    let nv = raw.positions.len();
    println!("{file}: {nv} vertices, {} faces", raw.faces.len());
    let opts = reebrig::mesh::ConditionOptions::default();
    let (mut best_wall, mut best_cpu) = (f64::INFINITY, f64::INFINITY);
    let mut last = None;
    for _ in 0..reps {
        let (t, c) = (Instant::now(), cpu_seconds());
        let out = reebrig::mesh::condition(&raw, &opts).expect("conditioned");
        best_wall = best_wall.min(t.elapsed().as_secs_f64());
        best_cpu = best_cpu.min(cpu_seconds() - c);
        last = Some(out);
    }
    let c = last.expect("one repetition");
    let m = &c.mesh;
    let mut d = Digest(0xcbf29ce484222325);
    for p in m.positions() {
        for x in p {
            d.word(x.to_bits());
        }
    }
    for t in m.faces() {
        for &v in t {
            d.word(v as u64);
        }
    }
    for e in m.edges() {
        d.word(((e[0] as u64) << 32) | e[1] as u64);
    }
    for h in 0..3 * m.num_faces() as u32 {
        let h = reebrig::mesh::HalfEdge(h);
        d.word(m.twin(h).map_or(u64::MAX, |t| t.0 as u64));
        d.word(m.edge_of(h) as u64);
    }
    for v in 0..m.num_vertices() as u32 {
        let v = reebrig::mesh::VertexId(v);
        d.word(m.vertex_half_edge(v).0 as u64);
        d.word(m.is_boundary(v) as u64);
        d.word(m.component_of(v) as u64);
    }
    for l in m.boundary_loops() {
        d.word(l.len() as u64);
        for v in l {
            d.word(v.0 as u64);
        }
    }
    for &v in c.original_vertex.iter().chain(&c.original_face) {
        d.word(v as u64);
    }
    let report = format!("{:?} {:?}", c.report, m.components());
    for b in report.bytes() {
        d.word(b as u64);
    }
    println!(
        "  condition best of {reps}: {best_wall:.3} s wall, {best_cpu:.3} s CPU, {:.3} us per vertex (wall)",
        best_wall * 1e6 / nv as f64
    );
    println!("  digest {:016x}", d.0);
}
