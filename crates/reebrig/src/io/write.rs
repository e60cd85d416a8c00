//! Writers: OBJ and PLY (ascii or binary little endian, optional
//! per-vertex scalar and colours), and [`atomic_write`], which every
//! command uses to write its output files.
//!
//! Output is deterministic: floats are written with Rust's shortest
//! round-trip formatting (reading the file back gives the same bits).

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// A file could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WriteError {
    /// Creating, writing or renaming failed. No file was left at `path`.
    /// Fix: check that the directory exists and is writable, and the disk
    /// space.
    #[error("{path}: cannot write: {source}")]
    Io {
        /// The output file.
        path: PathBuf,
        /// The system's error.
        source: io::Error,
    },
    /// The data to write is inconsistent (e.g. a scalar per vertex whose
    /// length is not the vertex count). This is a bug of the caller.
    #[error("{path}: {message}")]
    Invalid {
        /// The output file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// Writes a file atomically: `fill` writes into a buffered temporary file
/// in the same directory, which is then renamed to `path`. When `fill` or
/// any step fails the temporary file is removed and `path` is untouched.
/// A `path` that exists and is neither a regular file nor a directory (a
/// device such as `/dev/null` or `/dev/stdout`, a named pipe) is written in
/// place: renaming over it would replace the device itself.
///
/// ```
/// use std::io::Write;
/// let dir = std::env::temp_dir().join(format!("reebrig-doc-aw-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let p = dir.join("hello.txt");
/// reebrig::io::atomic_write(&p, |w| w.write_all(b"hi")).unwrap();
/// assert_eq!(std::fs::read(&p).unwrap(), b"hi");
/// std::fs::remove_dir_all(&dir).unwrap();
/// ```
///
/// # Errors
/// [`WriteError::Io`] naming `path`.
pub fn atomic_write<F>(path: &Path, fill: F) -> Result<(), WriteError>
where
    F: FnOnce(&mut BufWriter<File>) -> io::Result<()>,
{
    let err = |source| WriteError::Io {
        path: path.to_path_buf(),
        source,
    };
    if std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir()) {
        let file = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(err)?;
        let mut w = BufWriter::with_capacity(1 << 16, file);
        return fill(&mut w).and_then(|()| w.flush()).map_err(err);
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let file_name = path.file_name().ok_or_else(|| {
        err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "not a file name",
        ))
    })?;
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        file_name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let file = File::create(&tmp)?;
        let mut w = BufWriter::with_capacity(1 << 16, file);
        fill(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        drop(file);
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(err(e));
    }
    Ok(())
}

/// Encoding of a written PLY file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum PlyEncoding {
    /// `format ascii 1.0`.
    Ascii,
    /// `format binary_little_endian 1.0`.
    #[default]
    BinaryLittleEndian,
}

/// Writes a triangle mesh as PLY to `path` (atomically, see
/// [`atomic_write`]). Vertex properties: `double x y z`, then `double
/// quality` when `scalar` is given (the name MeshLab colours by), then
/// `uchar red green blue` when `colors` is given; faces: `list uchar int
/// vertex_indices`. `scalar` and `colors` have one entry per vertex.
///
/// # Errors
/// [`WriteError::Invalid`] when a per-vertex array has the wrong length,
/// [`WriteError::Io`] when writing fails.
pub fn write_ply(
    path: &Path,
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    scalar: Option<&[f64]>,
    colors: Option<&[[u8; 3]]>,
    encoding: PlyEncoding,
) -> Result<(), WriteError> {
    check_lengths(path, positions, faces, scalar, colors)?;
    atomic_write(path, |w| {
        write_ply_to(w, positions, faces, scalar, colors, encoding)
    })
}

/// Writes PLY (see [`write_ply`]) to any writer. The lengths of `scalar`
/// and `colors` must equal the vertex count (an `InvalidInput` error
/// otherwise).
///
/// # Errors
/// The writer's error.
pub fn write_ply_to<W: Write>(
    w: &mut W,
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    scalar: Option<&[f64]>,
    colors: Option<&[[u8; 3]]>,
    encoding: PlyEncoding,
) -> io::Result<()> {
    if scalar.is_some_and(|s| s.len() != positions.len())
        || colors.is_some_and(|c| c.len() != positions.len())
    {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "per-vertex scalar or colours: length differs from the vertex count",
        ));
    }
    let fmt = match encoding {
        PlyEncoding::Ascii => "ascii",
        PlyEncoding::BinaryLittleEndian => "binary_little_endian",
    };
    writeln!(w, "ply\nformat {fmt} 1.0\ncomment written by reebrig")?;
    writeln!(w, "element vertex {}", positions.len())?;
    writeln!(w, "property double x\nproperty double y\nproperty double z")?;
    if scalar.is_some() {
        writeln!(w, "property double quality")?;
    }
    if colors.is_some() {
        writeln!(
            w,
            "property uchar red\nproperty uchar green\nproperty uchar blue"
        )?;
    }
    writeln!(w, "element face {}", faces.len())?;
    writeln!(w, "property list uchar int vertex_indices\nend_header")?;
    match encoding {
        PlyEncoding::Ascii => {
            for (i, p) in positions.iter().enumerate() {
                write!(w, "{} {} {}", p[0], p[1], p[2])?;
                if let Some(s) = scalar {
                    write!(w, " {}", s[i])?;
                }
                if let Some(c) = colors {
                    write!(w, " {} {} {}", c[i][0], c[i][1], c[i][2])?;
                }
                writeln!(w)?;
            }
            for f in faces {
                writeln!(w, "3 {} {} {}", f[0], f[1], f[2])?;
            }
        }
        PlyEncoding::BinaryLittleEndian => {
            for (i, p) in positions.iter().enumerate() {
                for c in p {
                    w.write_all(&c.to_le_bytes())?;
                }
                if let Some(s) = scalar {
                    w.write_all(&s[i].to_le_bytes())?;
                }
                if let Some(c) = colors {
                    w.write_all(&c[i])?;
                }
            }
            for f in faces {
                w.write_all(&[3])?;
                for &i in f {
                    w.write_all(&(i as i32).to_le_bytes())?;
                }
            }
        }
    }
    Ok(())
}

/// Writes a triangle mesh as OBJ (`v` and `f` lines, 1-based) to `path`,
/// atomically (see [`atomic_write`]).
///
/// # Errors
/// [`WriteError::Io`] when writing fails.
pub fn write_obj(
    path: &Path,
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
) -> Result<(), WriteError> {
    atomic_write(path, |w| write_obj_to(w, positions, faces))
}

/// Writes OBJ (see [`write_obj`]) to any writer.
///
/// # Errors
/// The writer's error.
pub fn write_obj_to<W: Write>(
    w: &mut W,
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
) -> io::Result<()> {
    writeln!(w, "# written by reebrig")?;
    for p in positions {
        writeln!(w, "v {} {} {}", p[0], p[1], p[2])?;
    }
    for f in faces {
        writeln!(w, "f {} {} {}", f[0] + 1, f[1] + 1, f[2] + 1)?;
    }
    Ok(())
}

fn check_lengths(
    path: &Path,
    positions: &[[f64; 3]],
    _faces: &[[u32; 3]],
    scalar: Option<&[f64]>,
    colors: Option<&[[u8; 3]]>,
) -> Result<(), WriteError> {
    let n = positions.len();
    let bad = |what: &str, len: usize| WriteError::Invalid {
        path: path.to_path_buf(),
        message: format!(
            "{what} has {len} entries for {n} vertices (this is a bug, please report it)"
        ),
    };
    if let Some(s) = scalar.filter(|s| s.len() != n) {
        return Err(bad("the per-vertex scalar", s.len()));
    }
    if let Some(c) = colors.filter(|c| c.len() != n) {
        return Err(bad("the per-vertex colours", c.len()));
    }
    Ok(())
}
