//! What the integration tests share (each test file is its own crate and
//! includes this module with `mod common;`; the Reeb graph's unit tests
//! include it too, so nothing here names `reebrig`).
//!
//! The shared mesh collection is the folder `meshes/` of `../shared`
//! beside the checkout, or the folder `$REEBRIG_SHARED_MESHES` names (it
//! holds the meshes and their `MANIFEST.tsv`). The tests that read it are
//! `#[ignore]`d, so that `cargo test` passes on a fresh clone without it;
//! `.ci/run` runs them in release with `--ignored`, and they fail when the
//! collection is missing.

use std::path::PathBuf;

/// The shared mesh collection (the folder holding `MANIFEST.tsv`), or
/// `None` when it is absent. Looked for in order: `$REEBRIG_SHARED_MESHES`
/// (the folder itself, as `.ci/run` sets it), `../shared/meshes` beside
/// the checkout.
#[allow(dead_code)]
pub fn shared_meshes() -> Option<PathBuf> {
    let mut candidates = Vec::new();
    if let Some(s) = std::env::var_os("REEBRIG_SHARED_MESHES") {
        candidates.push(PathBuf::from(s));
    }
    let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    candidates.push(here.join("../../../shared/meshes"));
    candidates
        .into_iter()
        .find(|p| p.join("MANIFEST.tsv").is_file())
}

/// The shared mesh collection, for a test that cannot run without it.
///
/// # Panics
///
/// When it is missing, with a message saying where it is expected.
#[allow(dead_code)]
pub fn require_shared_meshes() -> PathBuf {
    shared_meshes().unwrap_or_else(|| {
        let beside = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/meshes");
        panic!(
            "the shared mesh collection was not found: expected MANIFEST.tsv in \
             $REEBRIG_SHARED_MESHES ({}) or in ../shared/meshes beside the checkout ({})",
            std::env::var("REEBRIG_SHARED_MESHES").unwrap_or_else(|_| "unset".into()),
            beside.display()
        )
    })
}

/// The rows of `MANIFEST.tsv` in `dir`, each a map from column name to
/// cell (blank lines skipped). Panics on an unreadable manifest: the tests
/// that call this have found the collection.
#[allow(dead_code)]
pub fn manifest(dir: &std::path::Path) -> Vec<std::collections::BTreeMap<String, String>> {
    let text = std::fs::read_to_string(dir.join("MANIFEST.tsv")).expect("MANIFEST.tsv readable");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header line").split('\t').collect();
    lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            header
                .iter()
                .zip(l.split('\t'))
                .map(|(h, c)| (h.to_string(), c.to_string()))
                .collect()
        })
        .collect()
}
