//! PLY reader (in progress).

use super::{Ctx, Place, ReadError};
use crate::mesh::RawMesh;
use std::path::Path;

/// Reads PLY bytes; `name` is used in error messages.
///
/// # Errors
/// Always [`ReadError::Unsupported`] for now.
pub fn read(bytes: &[u8], name: &Path) -> Result<RawMesh, ReadError> {
    let _ = bytes;
    Err(Ctx { path: name }.unsupported(Place::default(), "PLY reading is not written yet"))
}
