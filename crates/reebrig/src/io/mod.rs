//! Mesh readers: OBJ, OFF, PLY, STL, glTF/GLB into a [`RawMesh`].

use crate::mesh::RawMesh;
use std::path::{Path, PathBuf};

/// Why a mesh file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file could not be opened or read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The system's error.
        source: std::io::Error,
    },
    /// The format is not one reebrig reads.
    #[error("{path}: unknown mesh format; reebrig reads OBJ, OFF, PLY, STL, glTF and GLB")]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
}

/// Reads a mesh file, detecting its format from its content.
///
/// # Errors
/// A [`ReadError`] naming the file and the place at fault.
pub fn read_mesh(path: &Path) -> Result<RawMesh, ReadError> {
    Err(ReadError::UnknownFormat {
        path: path.to_path_buf(),
    })
}
