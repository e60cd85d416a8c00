//! STL reader (in progress).

use super::{Ctx, Place, ReadError};
use crate::mesh::RawMesh;
use std::path::Path;

/// Reads STL bytes; `name` is used in error messages.
///
/// # Errors
/// Always [`ReadError::Unsupported`] for now.
pub fn read(bytes: &[u8], name: &Path) -> Result<RawMesh, ReadError> {
    let _ = bytes;
    Err(Ctx { path: name }.unsupported(Place::default(), "STL reading is not written yet"))
}

/// True when the text starts like an ascii STL (`solid` then `facet` or `endsolid`).
pub(crate) fn looks_ascii(body: &[u8]) -> bool {
    if !body.starts_with(b"solid") {
        return false;
    }
    let head = &body[..body.len().min(4096)];
    let mut lines = super::text::Lines::new(head, 0, 0);
    lines.next_line();
    while let Some(l) = lines.next_line() {
        if let Some(t) = super::text::Tokens::new(l).next() {
            return t == b"facet" || t == b"endsolid";
        }
    }
    true
}
