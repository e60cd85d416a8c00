//! The 40 real meshes of `../shared/meshes`: the analysis as read matches
//! MANIFEST.tsv, and conditioning makes a valid `ManifoldMesh` of every one.
//!
//! Ignored: it needs the collection (`common`).

use crate::common;

use reebrig::mesh::{ConditionOptions, RawMesh, analyze, condition};

#[test]
#[ignore = "needs ../shared/meshes or $REEBRIG_SHARED_MESHES: .ci/run runs it in release"]
fn every_shared_mesh_matches_the_manifest_and_conditions() {
    let dir = common::require_shared_meshes();
    let manifest = std::fs::read_to_string(dir.join("MANIFEST.tsv")).unwrap();
    let mut lines = manifest.lines();
    let header: Vec<&str> = lines.next().unwrap().split('\t').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let mut failures = Vec::new();
    let mut count = 0;
    for line in lines.filter(|l| !l.trim().is_empty()) {
        let row: Vec<&str> = line.split('\t').collect();
        let file = row[col("file")];
        let num = |name: &str| row[col(name)].parse::<usize>().unwrap();
        let raw: RawMesh = match reebrig::io::read_mesh(&dir.join(file)) {
            Ok(m) => m,
            Err(e) => {
                failures.push(format!("{file}: read: {e}"));
                continue;
            }
        };
        count += 1;
        let r = analyze(&raw);
        let got = [
            r.vertices,
            r.faces,
            r.components,
            r.boundary_edges,
            r.non_manifold_edges,
            r.duplicate_positions,
            r.non_triangle_faces,
        ];
        let want = [
            num("vertices"),
            num("faces"),
            num("components"),
            num("boundary_edges"),
            num("nonmanifold_edges"),
            num("dup_positions"),
            num("non_tri_faces"),
        ];
        if got != want {
            failures.push(format!("{file}: as read {got:?}, manifest {want:?}"));
        }
        if r.closed != (row[col("closed")] == "yes") {
            failures.push(format!("{file}: closed {}", r.closed));
        }
        match condition(&raw, &ConditionOptions::default()) {
            Ok(c) => {
                let m = &c.mesh;
                let back = analyze(&RawMesh {
                    positions: m.positions().to_vec(),
                    faces: m.faces().to_vec(),
                    non_triangle_faces: 0,
                });
                if back.genus != m.genus()
                    || back.components != m.components().len()
                    || back.boundary_loops != m.boundary_loops().len()
                    || back.non_manifold_vertices + back.non_manifold_edges != 0
                {
                    failures.push(format!("{file}: conditioned analysis disagrees"));
                }
            }
            Err(e) => failures.push(format!("{file}: condition: {e}")),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert_eq!(count, 40);
}
