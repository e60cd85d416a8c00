//! The check every mesh-reader target makes: the reader returns (Ok or Err)
//! without panicking, and whatever it accepts is a valid `RawMesh` (every
//! face index names a vertex, every coordinate is finite).

use reebrig::io::{Format, read_mesh_bytes};

/// Reads `data` with `format` forced (the file name only supplies the
/// extension the reader reports in errors) and checks an accepted mesh.
pub fn check_mesh_reader(data: &[u8], format: Format, name: &str) {
    if let Ok(m) = read_mesh_bytes(data, name.as_ref(), Some(format)) {
        let n = m.positions.len() as u32;
        assert!(m.faces.iter().flatten().all(|&i| i < n));
        assert!(m.positions.iter().flatten().all(|c| c.is_finite()));
    }
}
