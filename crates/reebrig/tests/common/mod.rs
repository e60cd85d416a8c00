//! What the integration tests share (each test file is its own crate and
//! includes this module with `mod common;`).

use std::path::PathBuf;

/// The shared mesh collection (the folder holding `MANIFEST.tsv`), or
/// `None` when it is absent (the tests that need it then skip with a
/// message). Looked for in order: `$REEBRIG_SHARED_MESHES` (the folder
/// itself, as `.ci/run` sets it), `$REEBRIG_SHARED/meshes`,
/// `../shared/meshes` beside the repository, `/work/shared/meshes`.
pub fn shared_meshes() -> Option<PathBuf> {
    let mut candidates = Vec::new();
    if let Some(s) = std::env::var_os("REEBRIG_SHARED_MESHES") {
        candidates.push(PathBuf::from(s));
    }
    if let Some(s) = std::env::var_os("REEBRIG_SHARED") {
        candidates.push(PathBuf::from(s).join("meshes"));
    }
    let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    candidates.push(here.join("../../../shared/meshes"));
    candidates.push(PathBuf::from("/work/shared/meshes"));
    candidates
        .into_iter()
        .find(|p| p.join("MANIFEST.tsv").is_file())
}
