//! GLTF reader (in progress).

use super::{Ctx, Place, ReadError};
use crate::mesh::RawMesh;
use std::path::Path;

/// Reads GLTF bytes; `name` is used in error messages.
///
/// # Errors
/// Always [`ReadError::Unsupported`] for now.
pub fn read(bytes: &[u8], name: &Path, _base: Option<&Path>) -> Result<RawMesh, ReadError> {
    let _ = bytes;
    Err(Ctx { path: name }.unsupported(Place::default(), "GLTF reading is not written yet"))
}
