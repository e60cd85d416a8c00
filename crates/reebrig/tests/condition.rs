//! Conditioning invariants on procedural soups: breaking a clean mesh in
//! known ways (split vertices, duplicate and degenerate faces, flipped faces,
//! shuffled indices, bow ties, fins on an edge, Möbius strips) and checking
//! that conditioning restores the known topology, is invariant under
//! re-indexing, idempotent and deterministic.

use reebrig::mesh::{
    ConditionError, ConditionOptions, Conditioned, ManifoldMesh, RawMesh, TopologyError, analyze,
    condition, vec3,
};
use reebrig::shapes::{icosphere, mobius_strip, torus};

/// A small deterministic generator (64-bit LCG).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 >> 33
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

fn soup(m: &ManifoldMesh) -> RawMesh {
    RawMesh::from(m)
}

/// The topology error that conditioning `raw` with `opts` leaves (a step
/// switched off); panics on any other result.
fn topology_error(raw: &RawMesh, opts: &ConditionOptions) -> TopologyError {
    match condition(raw, opts) {
        Err(ConditionError::Topology(e)) => e,
        other => panic!("expected a topology error, got {other:?}"),
    }
}

fn run(raw: &RawMesh) -> Conditioned {
    condition(raw, &ConditionOptions::default()).expect("conditioning succeeds")
}

/// Every face gets its own three vertices (a "triangle soup" export).
fn explode(raw: &RawMesh) -> RawMesh {
    let mut positions = Vec::new();
    let mut faces = Vec::new();
    for t in &raw.faces {
        let n = positions.len() as u32;
        for &v in t {
            positions.push(raw.positions[v as usize]);
        }
        faces.push([n, n + 1, n + 2]);
    }
    RawMesh {
        positions,
        faces,
        non_triangle_faces: 0,
    }
}

/// Flips faces at random; returns how many.
fn flip_some(raw: &mut RawMesh, rng: &mut Lcg, one_in: usize) -> usize {
    let mut n = 0;
    for t in &mut raw.faces {
        if rng.below(one_in) == 0 {
            t.swap(1, 2);
            n += 1;
        }
    }
    n
}

/// Random permutation of vertices and faces, and rotation of each face's
/// corners (orientation kept).
fn shuffle(raw: &RawMesh, rng: &mut Lcg) -> RawMesh {
    let nv = raw.positions.len();
    let mut perm: Vec<u32> = (0..nv as u32).collect();
    for i in (1..nv).rev() {
        perm.swap(i, rng.below(i + 1));
    }
    let mut positions = vec![[0.0; 3]; nv];
    for (v, &pv) in perm.iter().enumerate() {
        positions[pv as usize] = raw.positions[v];
    }
    let mut faces: Vec<[u32; 3]> = raw
        .faces
        .iter()
        .map(|t| {
            let t = t.map(|v| perm[v as usize]);
            let r = rng.below(3);
            [t[r], t[(r + 1) % 3], t[(r + 2) % 3]]
        })
        .collect();
    for i in (1..faces.len()).rev() {
        faces.swap(i, rng.below(i + 1));
    }
    RawMesh {
        positions,
        faces,
        non_triangle_faces: 0,
    }
}

/// Adds degenerate faces (repeated index, exactly zero area on new collinear
/// vertices) and duplicates (same and reversed orientation) of existing faces.
fn add_junk(raw: &mut RawMesh, rng: &mut Lcg) -> (usize, usize, usize) {
    let nf = raw.faces.len();
    let mut dup = 0;
    for _ in 0..5 {
        let t = raw.faces[rng.below(nf)];
        raw.faces
            .push(if dup % 2 == 0 { t } else { [t[0], t[2], t[1]] });
        dup += 1;
    }
    let t = raw.faces[rng.below(nf)];
    raw.faces.push([t[0], t[0], t[1]]);
    let n = raw.positions.len() as u32;
    raw.positions
        .extend([[10.0, 0.0, 0.0], [11.0, 0.0, 0.0], [12.0, 0.0, 0.0]]);
    raw.faces.push([n, n + 1, n + 2]);
    (dup, 1, 1)
}

fn signed_volume(m: &ManifoldMesh) -> f64 {
    let p = m.positions();
    m.faces()
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| p[v as usize]);
            vec3::dot(a, vec3::cross(b, c)) / 6.0
        })
        .sum()
}

/// The topology of a conditioned mesh, as the analysis of its soup sees it,
/// must agree with the ManifoldMesh's own.
fn check_consistent(c: &Conditioned) {
    let m = &c.mesh;
    let r = analyze(&soup(m));
    assert_eq!(r.components, m.components().len());
    assert_eq!(r.boundary_loops, m.boundary_loops().len());
    assert_eq!(r.euler_characteristic, m.euler_characteristic());
    assert_eq!(r.genus, m.genus());
    assert_eq!(r.non_manifold_edges + r.non_manifold_vertices, 0);
    assert_eq!(r.inconsistent_edges + r.non_orientable_components, 0);
    assert_eq!(c.original_vertex.len(), m.num_vertices());
    assert_eq!(c.original_face.len(), m.num_faces());
}

fn shapes() -> Vec<(ManifoldMesh, i64)> {
    vec![(icosphere(1.0, 2), 0), (torus(2.0, 0.7, 20, 10), 1)]
}

#[test]
fn clean_shapes_pass_through_unchanged() {
    for (m, g) in shapes() {
        let c = run(&soup(&m));
        check_consistent(&c);
        assert_eq!(c.mesh.positions(), m.positions());
        assert_eq!(c.mesh.faces(), m.faces());
        assert_eq!(c.mesh.genus(), Some(g));
        let r = &c.report;
        assert_eq!(
            r.welded_exact + r.faces_flipped + r.vertices_split + r.duplicate_faces_removed,
            0
        );
    }
}

#[test]
fn exploded_soup_with_junk_and_flips_restores_topology() {
    let mut rng = Lcg(7);
    for (m, g) in shapes() {
        let mut raw = explode(&soup(&m));
        let flipped = flip_some(&mut raw, &mut rng, 4);
        let (dup, rep, zero) = add_junk(&mut raw, &mut rng);
        let before = analyze(&raw);
        assert_eq!(
            before.components,
            m.num_faces() + 1,
            "exploded: one per face"
        );
        assert_eq!(before.genus, None);
        let c = run(&raw);
        check_consistent(&c);
        let r = &c.report;
        assert_eq!(r.welded_exact, 3 * m.num_faces() - m.num_vertices());
        assert_eq!(r.duplicate_faces_removed, dup);
        assert_eq!(r.repeated_index_faces_removed, rep);
        assert_eq!(r.zero_area_faces_removed, zero);
        assert_eq!(r.unreferenced_vertices_removed, 3);
        assert_eq!(r.faces_flipped, flipped, "closed: flipped back outward");
        assert_eq!(c.mesh.num_vertices(), m.num_vertices());
        assert_eq!(c.mesh.num_faces(), m.num_faces());
        assert_eq!(c.mesh.genus(), Some(g));
        assert_eq!(c.mesh.euler_characteristic(), m.euler_characteristic());
        assert_eq!(c.mesh.components().len(), 1);
        assert!(signed_volume(&c.mesh) > 0.0);
        // Every output vertex sits where its original vertex was.
        for (v, &o) in c.original_vertex.iter().enumerate() {
            assert_eq!(c.mesh.positions()[v], raw.positions[o as usize]);
        }
    }
}

#[test]
fn inward_sphere_is_turned_outward() {
    let m = icosphere(1.0, 1);
    let mut raw = soup(&m);
    for t in &mut raw.faces {
        t.swap(1, 2);
    }
    let c = run(&raw);
    assert_eq!(c.report.faces_flipped, m.num_faces());
    assert_eq!(c.report.pieces_turned_outward, 1);
    assert!(signed_volume(&c.mesh) > 0.0);
    // With `outward` off the file's (consistent) orientation is kept.
    let opts = ConditionOptions {
        outward: false,
        ..Default::default()
    };
    let c = condition(&raw, &opts).unwrap();
    assert_eq!(c.report.faces_flipped, 0);
    assert!(signed_volume(&c.mesh) < 0.0);
}

/// Faces of an icosphere with z > 0: an open disk.
fn cap() -> RawMesh {
    let m = icosphere(1.0, 2);
    let p = m.positions();
    let mut raw = soup(&m);
    raw.faces
        .retain(|t| t.iter().all(|&v| p[v as usize][2] > 0.1));
    raw
}

#[test]
fn open_disk_keeps_the_majority_orientation() {
    let mut rng = Lcg(3);
    let mut raw = cap();
    let nf = raw.faces.len();
    let flipped = flip_some(&mut raw, &mut rng, 5);
    assert!(flipped > 0 && 2 * flipped < nf);
    let c = run(&raw);
    check_consistent(&c);
    assert_eq!(c.report.faces_flipped, flipped);
    assert_eq!(c.mesh.boundary_loops().len(), 1);
    assert_eq!(c.mesh.components()[0].genus, 0);
    // Mostly flipped: the majority wins the other way.
    let mut raw2 = cap();
    for t in &mut raw2.faces {
        t.swap(1, 2);
    }
    let c2 = run(&raw2);
    assert_eq!(c2.report.faces_flipped, 0);
}

#[test]
fn reindexing_gives_the_same_counts_and_topology() {
    let mut rng = Lcg(11);
    for (m, g) in shapes() {
        let mut raw = explode(&soup(&m));
        flip_some(&mut raw, &mut rng, 3);
        add_junk(&mut raw, &mut rng);
        let a = run(&raw);
        for _ in 0..3 {
            let s = shuffle(&raw, &mut rng);
            let b = run(&s);
            check_consistent(&b);
            let (ra, rb) = (&a.report, &b.report);
            assert_eq!(ra.welded_exact, rb.welded_exact);
            assert_eq!(ra.duplicate_faces_removed, rb.duplicate_faces_removed);
            assert_eq!(
                ra.repeated_index_faces_removed,
                rb.repeated_index_faces_removed
            );
            assert_eq!(ra.zero_area_faces_removed, rb.zero_area_faces_removed);
            assert_eq!(
                ra.unreferenced_vertices_removed,
                rb.unreferenced_vertices_removed
            );
            assert_eq!(ra.vertices_out, rb.vertices_out);
            assert_eq!(ra.faces_out, rb.faces_out);
            assert_eq!(b.mesh.genus(), Some(g));
            // The analysis of the raw soup does not depend on the indexing.
            let (x, y) = (analyze(&raw), analyze(&s));
            assert_eq!(
                (
                    x.components,
                    x.boundary_loops,
                    x.boundary_edges,
                    x.euler_characteristic
                ),
                (
                    y.components,
                    y.boundary_loops,
                    y.boundary_edges,
                    y.euler_characteristic
                )
            );
            assert_eq!(
                (
                    x.duplicate_positions,
                    x.degenerate_faces,
                    x.inconsistent_edges
                ),
                (
                    y.duplicate_positions,
                    y.degenerate_faces,
                    y.inconsistent_edges
                )
            );
        }
    }
}

/// Two icospheres glued at one vertex (the spiderman case), with an
/// optional third one; the glued vertex is vertex 0 of each.
fn bow_tie(copies: usize) -> RawMesh {
    let a = icosphere(1.0, 1);
    let mut raw = soup(&a);
    for k in 1..copies {
        let n = raw.positions.len() as u32 - 1;
        let dx = 3.0 * k as f64;
        for q in &a.positions()[1..] {
            raw.positions.push([q[0] + dx, q[1], q[2]]);
        }
        for t in a.faces() {
            raw.faces.push(t.map(|v| if v == 0 { 0 } else { v + n }));
        }
    }
    raw
}

#[test]
fn bow_tie_vertex_is_split_into_fans() {
    for copies in [2, 3] {
        let raw = bow_tie(copies);
        let r = analyze(&raw);
        assert_eq!(r.components, 1);
        assert_eq!(r.non_manifold_vertices, 1);
        assert_eq!(r.genus, None);
        assert_eq!(
            r.euler_characteristic,
            2 * copies as i64 - (copies as i64 - 1)
        );
        let c = run(&raw);
        check_consistent(&c);
        assert_eq!(c.report.vertices_split, copies - 1);
        assert_eq!(c.mesh.components().len(), copies);
        assert_eq!(c.mesh.genus(), Some(0));
        assert_eq!(c.mesh.euler_characteristic(), 2 * copies as i64);
        assert_eq!(
            c.original_vertex.iter().filter(|&&o| o == 0).count(),
            copies
        );
    }
}

#[test]
fn fin_on_an_edge_is_detached() {
    let m = icosphere(1.0, 1);
    let mut raw = soup(&m);
    let [a, b, _] = raw.faces[0];
    let n = raw.positions.len() as u32;
    raw.positions.push([3.0, 3.0, 3.0]);
    raw.faces.push([a, b, n]);
    let r = analyze(&raw);
    assert_eq!(r.non_manifold_edges, 1);
    assert!(!r.closed);
    let c = run(&raw);
    check_consistent(&c);
    assert_eq!(c.report.non_manifold_edges, 1);
    assert_eq!(c.report.faces_detached, 1);
    // The sphere (its two faces come first) stays whole; the fin is apart.
    let comps = c.mesh.components();
    assert_eq!(comps.len(), 2);
    let sphere = comps.iter().find(|k| k.faces == m.num_faces()).unwrap();
    assert!(sphere.is_closed());
    assert_eq!(sphere.genus, 0);
    let fin = comps.iter().find(|k| k.faces == 1).unwrap();
    assert_eq!(fin.boundary_loops, 1);
    // Any indexing: same counts, a valid mesh with the same Euler sum.
    let mut rng = Lcg(5);
    for _ in 0..4 {
        let s = shuffle(&raw, &mut rng);
        let d = run(&s);
        check_consistent(&d);
        assert_eq!(d.report.non_manifold_edges, 1);
        assert_eq!(d.report.faces_detached, 1);
        assert_eq!(d.mesh.num_faces(), c.mesh.num_faces());
    }
}

#[test]
fn mobius_strip_is_cut_into_an_oriented_disk() {
    for n in [5, 8, 13] {
        let raw = mobius_strip(n);
        let r = analyze(&raw);
        assert_eq!(r.non_orientable_components, 1);
        assert_eq!(r.euler_characteristic, 0);
        let c = run(&raw);
        check_consistent(&c);
        assert_eq!(c.report.non_orientable_pieces, 1);
        assert!(c.report.orientation_cuts >= 1);
        assert_eq!(c.mesh.num_faces(), raw.faces.len());
        // Cutting only removes gluing: every face is kept, all in one or more
        // orientable disks whose Euler characteristic went up.
        assert!(c.mesh.euler_characteristic() >= 1);
        for k in c.mesh.components() {
            assert!(k.boundary_loops >= 1);
        }
    }
}

#[test]
fn conditioning_is_idempotent_and_deterministic() {
    let mut rng = Lcg(23);
    let mut soups: Vec<RawMesh> = Vec::new();
    for (m, _) in shapes() {
        let mut raw = explode(&soup(&m));
        flip_some(&mut raw, &mut rng, 3);
        add_junk(&mut raw, &mut rng);
        soups.push(shuffle(&raw, &mut rng));
    }
    soups.push(bow_tie(3));
    soups.push(mobius_strip(7));
    soups.push(cap());
    let mut fin = soup(&icosphere(1.0, 1));
    let [a, b, _] = fin.faces[3];
    let n = fin.positions.len() as u32;
    fin.positions.push([2.0, 0.0, 0.0]);
    fin.positions.push([0.0, 2.0, 0.0]);
    fin.faces.insert(0, [a, b, n]);
    fin.faces.push([b, a, n + 1]);
    soups.push(fin);
    for raw in &soups {
        let once = run(raw);
        let again = run(raw);
        assert_eq!(once.mesh.positions(), again.mesh.positions());
        assert_eq!(once.mesh.faces(), again.mesh.faces());
        assert_eq!(once.original_vertex, again.original_vertex);
        assert_eq!(once.report, again.report);
        let twice = run(&soup(&once.mesh));
        assert_eq!(once.mesh.positions(), twice.mesh.positions());
        assert_eq!(once.mesh.faces(), twice.mesh.faces());
        assert_eq!(twice.report.faces_flipped, 0);
        assert_eq!(twice.report.duplicate_faces_removed, 0);
    }
}

#[test]
fn tolerance_weld_closes_cracks_that_exact_weld_leaves() {
    let m = icosphere(1.0, 2);
    let mut raw = explode(&soup(&m));
    let mut rng = Lcg(99);
    for q in &mut raw.positions {
        for c in q.iter_mut() {
            *c += (rng.below(1000) as f64 - 500.0) * 1e-12;
        }
    }
    let exact = run(&raw);
    assert_eq!(exact.mesh.components().len(), m.num_faces());
    let opts = ConditionOptions {
        weld_tolerance: Some(1e-6),
        ..Default::default()
    };
    let c = condition(&raw, &opts).unwrap();
    check_consistent(&c);
    assert_eq!(c.mesh.num_vertices(), m.num_vertices());
    assert_eq!(c.mesh.genus(), Some(0));
    assert!(c.report.welded_tolerance > 0);
    assert!(c.report.weld_distance > 0.0);
    assert!(matches!(
        condition(
            &raw,
            &ConditionOptions {
                weld_tolerance: Some(-1.0),
                ..Default::default()
            }
        ),
        Err(ConditionError::BadTolerance(_))
    ));
}

#[test]
fn bad_input_and_switched_off_steps_give_named_errors() {
    let mut raw = soup(&icosphere(1.0, 0));
    raw.positions[4][1] = f64::NAN;
    assert_eq!(
        condition(&raw, &ConditionOptions::default()).unwrap_err(),
        ConditionError::NonFinitePosition { vertex: 4 }
    );
    // Finite but huge: squared distances would overflow.
    let mut raw = soup(&icosphere(1.0, 0));
    raw.positions[7][2] = -3e300;
    assert_eq!(
        condition(&raw, &ConditionOptions::default()).unwrap_err(),
        ConditionError::HugePosition {
            vertex: 7,
            value: -3e300
        }
    );
    let mut raw = soup(&icosphere(1.0, 0));
    raw.faces[2][1] = 99;
    assert!(matches!(
        condition(&raw, &ConditionOptions::default()),
        Err(ConditionError::IndexOutOfRange {
            face: 2,
            vertex: 99,
            ..
        })
    ));
    let empty = RawMesh::default();
    assert!(matches!(
        condition(&empty, &ConditionOptions::default()),
        Err(ConditionError::NoFaces { faces_in: 0 })
    ));
    let mut raw = soup(&icosphere(1.0, 0));
    raw.faces.push([0, 0, 1]);
    // Kept, a repeated-index face has its two equal corners in separate fans:
    // the split turns it into a zero-area triangle between two copies.
    let off = ConditionOptions {
        drop_degenerate: false,
        ..Default::default()
    };
    let c = condition(&raw, &off).unwrap();
    assert_eq!(c.mesh.num_faces(), 21);
    assert!(c.report.vertices_split >= 1);
    assert_eq!(c.report.non_manifold_edges, 1);
    let off = ConditionOptions {
        drop_degenerate: false,
        split_non_manifold: false,
        ..Default::default()
    };
    assert!(matches!(
        topology_error(&raw, &off),
        TopologyError::DegenerateFace { .. }
    ));
    let off = ConditionOptions {
        split_non_manifold: false,
        ..Default::default()
    };
    assert!(matches!(
        topology_error(&bow_tie(2), &off),
        TopologyError::NonManifoldVertex { .. }
    ));
    let mut flipped = soup(&icosphere(1.0, 0));
    flipped.faces[0].swap(1, 2);
    let off = ConditionOptions {
        orient: false,
        ..Default::default()
    };
    assert!(matches!(
        topology_error(&flipped, &off),
        TopologyError::InconsistentOrientation { .. }
    ));
}
