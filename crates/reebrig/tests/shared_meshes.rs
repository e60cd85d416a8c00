//! Reads every mesh of the shared collection and compares the counts with
//! its MANIFEST.tsv (`vertices` = vertices as stored in the file, `faces` =
//! triangles after fan triangulation, `non_tri_faces` = polygons with more
//! than 3 corners). Ignored: it needs the collection (`common`).

use crate::common;

#[test]
#[ignore = "needs ../shared/meshes or $REEBRIG_SHARED_MESHES: .ci/run runs it in release"]
fn every_shared_mesh_reads_with_manifest_counts() {
    let dir = common::require_shared_meshes();
    let mut checked = 0;
    let mut failures = Vec::new();
    for row in common::manifest(&dir) {
        let name = row["file"].as_str();
        let want_v: usize = row["vertices"].parse().expect("vertices");
        let want_f: usize = row["faces"].parse().expect("faces");
        let want_nt: usize = row["non_tri_faces"].parse().expect("non_tri_faces");
        match reebrig::io::read_mesh(&dir.join(name)) {
            Ok(m) => {
                let got = (m.positions.len(), m.faces.len(), m.non_triangle_faces);
                if got != (want_v, want_f, want_nt) {
                    failures.push(format!(
                        "{name}: got {got:?}, manifest ({want_v}, {want_f}, {want_nt})"
                    ));
                }
            }
            Err(e) => failures.push(format!("{name}: {e}")),
        }
        checked += 1;
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(checked >= 40, "only {checked} meshes in the manifest");
}
