//! Reads every mesh of the shared collection and compares the counts with
//! its MANIFEST.tsv (`vertices` = vertices as stored in the file, `faces` =
//! triangles after fan triangulation, `non_tri_faces` = polygons with more
//! than 3 corners). Skips, with a message, when the collection is absent:
//! set `REEBRIG_SHARED_MESHES` to it, or keep it at `../shared/meshes`
//! next to the repository (`common::shared_meshes`).

mod common;

#[test]
fn every_shared_mesh_reads_with_manifest_counts() {
    let Some(dir) = common::shared_meshes() else {
        eprintln!("shared meshes not found (set REEBRIG_SHARED): test skipped");
        return;
    };
    let manifest =
        std::fs::read_to_string(dir.join("MANIFEST.tsv")).expect("MANIFEST.tsv readable");
    let mut lines = manifest.lines();
    let header: Vec<&str> = lines.next().expect("header").split('\t').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("column {name}"))
    };
    let (c_file, c_v, c_f, c_nt) = (
        col("file"),
        col("vertices"),
        col("faces"),
        col("non_tri_faces"),
    );
    let mut checked = 0;
    let mut failures = Vec::new();
    for line in lines.filter(|l| !l.trim().is_empty()) {
        let cells: Vec<&str> = line.split('\t').collect();
        let name = cells[c_file];
        let want_v: usize = cells[c_v].parse().expect("vertices");
        let want_f: usize = cells[c_f].parse().expect("faces");
        let want_nt: usize = cells[c_nt].parse().expect("non_tri_faces");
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
