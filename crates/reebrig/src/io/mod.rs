//! Mesh readers and writers: OBJ, OFF, PLY, STL, glTF/GLB into a
//! [`RawMesh`], and simple OBJ/PLY writers.
//!
//! **What.** [`read_mesh`] reads a file into a [`RawMesh`] (positions `f64`,
//! triangles `u32`), [`read_mesh_bytes`] does the same from memory;
//! [`detect_format`] tells the format from the content. [`write_ply`],
//! [`write_obj`] and [`atomic_write`] write files (temporary file, then
//! rename: an error never leaves a half-written output behind).
//!
//! **Place in the pipeline.** First stage: everything else starts from the
//! [`RawMesh`] read here. Nothing is welded, cleaned or re-ordered: vertices
//! are kept in file order (one per OBJ `v` line, per OFF/PLY vertex record;
//! STL and glTF primitives give a soup that the conditioning stage welds).
//!
//! **Formats.**
//!
//! | format | reader | notes |
//! |---|---|---|
//! | OBJ | own ([`obj`]) | polygons fan-triangulated; `v/vt/vn` corners; negative (relative) indices; groups, objects, materials, `vt`/`vn`/`l`/`p` lines ignored; all objects merged |
//! | OFF | own ([`off`]) | `OFF`, `COFF`, `NOFF`, `CNOFF`, `STOFF`, `4OFF`, `nOFF` headers; `#` comments; colours after a face's indices ignored |
//! | PLY | own ([`ply`]) | ascii, binary little and big endian; any scalar type for `x y z`; any list count/index type for `vertex_indices`/`vertex_index`; other elements skipped |
//! | STL | own ([`stl`]) | ascii and binary; 3 new vertices per triangle (no welding) |
//! | glTF 2.0 / GLB | `gltf` crate for the JSON, own accessor reading ([`gltf`]) | every TRIANGLES/STRIP/FAN primitive of every mesh node of the default scene, world transforms applied |
//!
//! Why own readers where crates exist: `tobj` reads about 0.4M vertices/s
//! (goal: 5M; `benches/read.rs` runs it next to ours on the same OBJ: ours
//! is 5-6 times faster) and reports errors without line numbers;
//! `ply-rs-bw` reads about 2M binary vertices/s (goal: 20M) and allocates
//! from the header's counts; `stl_io` welds vertices while reading and
//! gives no byte offsets. The readers here work on the whole file in
//! memory, never allocate more than the remaining bytes could hold, and
//! name the place of every error.
//!
//! Fuzzing: `fuzz/` at the repository root has one cargo-fuzz target per
//! reader (`fuzz/README.md`).
//!
//! **Format detection** ([`detect_format`]) looks at the content first:
//! `ply` magic, `glTF` magic (GLB), `{` (glTF JSON), an `OFF`-family
//! keyword, a binary STL whose size is exactly `84 + 50 n`, `solid` followed
//! by `facet`/`endsolid` (ascii STL), OBJ keywords (`v `, `f `, `vn `, ...).
//! The file name's extension decides only when the content does not.
//!
//! **Conventions.** Line numbers are 1-based; byte offsets and element
//! indices (vertex 7, face 12) are 0-based, counted in the file's own
//! numbering (a face is a polygon of the file, before triangulation).
//!
//! **Errors.** Every [`ReadError`] names the file and a [`Place`] (line,
//! byte offset, element) and says what to do. Bad input never panics (seeded
//! random and mutated inputs in the tests, and one fuzz target per reader,
//! check it).
//!
//! **Memory.** The file is read whole; a [`RawMesh`] costs 24 bytes per
//! vertex plus 12 per triangle (about 48 bytes per vertex for a closed
//! mesh). Capacities are never taken from a header's counts beyond what the
//! remaining bytes could encode.
//!
//! ```
//! use reebrig::io::{read_mesh_bytes, Format};
//! let obj = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
//! let m = read_mesh_bytes(obj, "square.obj".as_ref(), None).unwrap();
//! assert_eq!(m.positions.len(), 4);
//! assert_eq!(m.faces, vec![[0, 1, 2], [0, 2, 3]]);
//! assert_eq!(m.non_triangle_faces, 1);
//! ```

pub mod gltf;
pub mod obj;
pub mod off;
pub mod ply;
pub mod rignet;
pub mod skinned;
pub mod stl;
mod text;
mod write;

pub use skinned::{SkinnedGlbError, SkinnedRig, read_skinned_glb};
pub use write::{
    PlyEncoding, WriteError, atomic_write, write_obj, write_obj_to, write_ply, write_ply_to,
};

use crate::mesh::RawMesh;
use std::fmt;
use std::path::{Path, PathBuf};

/// A mesh file format that reebrig reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Format {
    /// Wavefront OBJ (text).
    Obj,
    /// Object File Format (text), also COFF/NOFF/4OFF/STOFF.
    Off,
    /// Stanford PLY (ascii or binary).
    Ply,
    /// STL (ascii or binary).
    Stl,
    /// glTF 2.0 JSON (`.gltf`), buffers embedded as data URIs or in files
    /// next to it.
    Gltf,
    /// Binary glTF 2.0 (`.glb`).
    Glb,
}

impl Format {
    /// The format that a file extension (without dot, any case) usually
    /// means.
    pub fn from_extension(ext: &str) -> Option<Format> {
        match ext.to_ascii_lowercase().as_str() {
            "obj" => Some(Format::Obj),
            "off" | "coff" | "noff" => Some(Format::Off),
            "ply" => Some(Format::Ply),
            "stl" => Some(Format::Stl),
            "gltf" => Some(Format::Gltf),
            "glb" => Some(Format::Glb),
            _ => None,
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Format::Obj => "OBJ",
            Format::Off => "OFF",
            Format::Ply => "PLY",
            Format::Stl => "STL",
            Format::Gltf => "glTF",
            Format::Glb => "GLB",
        })
    }
}

/// An element of a file, for error messages (0-based, in the file's own
/// numbering).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Element {
    /// A vertex record.
    Vertex(u64),
    /// A face record (polygon, before triangulation).
    Face(u64),
    /// A glTF accessor.
    Accessor(u64),
    /// A glTF buffer.
    Buffer(u64),
    /// A glTF node.
    Node(u64),
    /// A glTF mesh primitive.
    Primitive {
        /// Index of the mesh.
        mesh: u64,
        /// Index of the primitive within the mesh.
        primitive: u64,
    },
}

impl fmt::Display for Element {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Element::Vertex(i) => write!(f, "vertex {i}"),
            Element::Face(i) => write!(f, "face {i}"),
            Element::Accessor(i) => write!(f, "accessor {i}"),
            Element::Buffer(i) => write!(f, "buffer {i}"),
            Element::Node(i) => write!(f, "node {i}"),
            Element::Primitive { mesh, primitive } => {
                write!(f, "mesh {mesh} primitive {primitive}")
            }
        }
    }
}

/// Where in a file an error is: any of line (1-based), byte offset
/// (0-based) and element.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Place {
    /// Line number, 1-based (text formats).
    pub line: Option<u64>,
    /// Byte offset from the start of the file, 0-based (binary formats).
    pub byte: Option<u64>,
    /// The element at fault.
    pub element: Option<Element>,
}

impl Place {
    /// At a line.
    pub fn line(line: u64) -> Place {
        Place {
            line: Some(line),
            ..Place::default()
        }
    }
    /// At a byte offset.
    pub fn byte(byte: u64) -> Place {
        Place {
            byte: Some(byte),
            ..Place::default()
        }
    }
    /// At an element.
    pub fn element(element: Element) -> Place {
        Place {
            element: Some(element),
            ..Place::default()
        }
    }
    /// The same place, with an element.
    pub fn with(mut self, element: Element) -> Place {
        self.element = Some(element);
        self
    }
}

impl fmt::Display for Place {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut parts = Vec::new();
        if let Some(l) = self.line {
            parts.push(format!("line {l}"));
        }
        if let Some(b) = self.byte {
            parts.push(format!("byte {b}"));
        }
        if let Some(e) = self.element {
            parts.push(e.to_string());
        }
        if parts.is_empty() {
            f.write_str("whole file")
        } else {
            f.write_str(&parts.join(", "))
        }
    }
}

/// Why a mesh file could not be read. Every variant names the file and,
/// where there is one, the place.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReadError {
    /// The file could not be opened or read. Fix: check the path and the
    /// permissions.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The system's error.
        source: std::io::Error,
    },
    /// The format is not one reebrig reads (neither the content nor the
    /// extension says). Fix: convert the mesh to one of the formats listed.
    #[error(
        "{path}: unknown mesh format ({detail}); reebrig reads OBJ, OFF, PLY, STL, glTF and GLB: convert the mesh to one of them"
    )]
    UnknownFormat {
        /// The file.
        path: PathBuf,
        /// What was seen (extension, first bytes).
        detail: String,
    },
    /// The file is empty (or only whitespace). Fix: export the mesh again.
    #[error("{path}: the file is empty; export the mesh again")]
    Empty {
        /// The file.
        path: PathBuf,
    },
    /// The file ends before the data its header or syntax announces
    /// (an interrupted copy or export). Fix: export or copy the file again.
    #[error(
        "{path}: {place}: file ends too early: {detail}; the file is truncated, export or copy it again"
    )]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Where the data stopped.
        place: Place,
        /// What was still expected.
        detail: String,
    },
    /// The header announces far more elements (over twice as many) than
    /// the file's size could hold; nothing was allocated for them. Fix: the header is corrupt, export
    /// the mesh again.
    #[error(
        "{path}: {place}: the header announces {claimed} {what} but the {remaining} bytes that follow can hold at most {max}; the header is corrupt or the file truncated, export it again"
    )]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// The header line or byte.
        place: Place,
        /// The count the header claims.
        claimed: u64,
        /// What is counted ("vertices", "faces", ...).
        what: &'static str,
        /// Bytes left after the header.
        remaining: u64,
        /// The most elements those bytes could encode.
        max: u64,
    },
    /// Text or bytes that do not follow the format. Fix: check the file at
    /// that place; re-export it.
    #[error("{path}: {place}: {message}")]
    Syntax {
        /// The file.
        path: PathBuf,
        /// Where.
        place: Place,
        /// What is wrong, and what was expected.
        message: String,
    },
    /// A face refers to a vertex that does not exist. Fix: the file is
    /// corrupt or was cut; export it again.
    #[error(
        "{path}: {place}: vertex index {index} out of range (the file has {vertices} vertices{note}); the file is corrupt or incomplete, export it again"
    )]
    IndexOutOfRange {
        /// The file.
        path: PathBuf,
        /// The face at fault.
        place: Place,
        /// The index as written in the file.
        index: i64,
        /// The number of vertices available to that face.
        vertices: u64,
        /// Extra explanation (OBJ indexing rules), may be empty.
        note: String,
    },
    /// A coordinate is NaN or infinite. Fix: repair the mesh in a modeller.
    #[error(
        "{path}: {place}: coordinate is {value} (not a finite number); repair the vertex in a modeller and export again"
    )]
    NonFinite {
        /// The file.
        path: PathBuf,
        /// The vertex at fault.
        place: Place,
        /// The value read.
        value: f64,
    },
    /// A face with fewer than 3 corners. Fix: remove it in a modeller.
    #[error(
        "{path}: {place}: face has {corners} corner(s), a face needs at least 3; remove it and export again"
    )]
    TooFewCorners {
        /// The file.
        path: PathBuf,
        /// The face at fault.
        place: Place,
        /// Its number of corners.
        corners: u64,
    },
    /// A feature of the format that reebrig does not read (PLY property
    /// type, binary OFF, glTF sparse or compressed data, ...). Fix: export
    /// without that feature, or convert to another format.
    #[error("{path}: {place}: {message}")]
    Unsupported {
        /// The file.
        path: PathBuf,
        /// Where.
        place: Place,
        /// What is not supported and what to do.
        message: String,
    },
    /// More vertices than a `u32` index can address.
    #[error(
        "{path}: {place}: more than 4294967295 vertices; reebrig indexes vertices with 32 bits, split the mesh"
    )]
    TooManyVertices {
        /// The file.
        path: PathBuf,
        /// Where the limit was passed.
        place: Place,
    },
}

impl ReadError {
    /// The file the error is about.
    pub fn path(&self) -> &Path {
        self.parts().0
    }

    /// The place at fault in the file, for the errors that name one.
    pub fn place(&self) -> Option<&Place> {
        self.parts().1
    }

    /// The file and, for the errors that name one, the place.
    fn parts(&self) -> (&Path, Option<&Place>) {
        use ReadError as E;
        match self {
            E::Io { path, .. } | E::UnknownFormat { path, .. } | E::Empty { path } => (path, None),
            E::Truncated { path, place, .. }
            | E::TooLarge { path, place, .. }
            | E::Syntax { path, place, .. }
            | E::IndexOutOfRange { path, place, .. }
            | E::NonFinite { path, place, .. }
            | E::TooFewCorners { path, place, .. }
            | E::Unsupported { path, place, .. }
            | E::TooManyVertices { path, place, .. } => (path, Some(place)),
        }
    }
}

/// Reads a mesh file, detecting its format from its content (the extension
/// decides only when the content does not). glTF files may refer to buffer
/// files next to them.
///
/// # Errors
/// A [`ReadError`] naming the file and the place at fault.
pub fn read_mesh(path: &Path) -> Result<RawMesh, ReadError> {
    let bytes = std::fs::read(path).map_err(|source| ReadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    read_mesh_bytes(&bytes, path, None)
}

/// Reads a mesh from bytes. `name` is used in error messages, for the
/// extension hint, and as the place relative to which a glTF's external
/// buffer files are looked up (its parent directory). `format`, when given,
/// skips detection.
///
/// # Errors
/// A [`ReadError`] naming `name` and the place at fault.
pub fn read_mesh_bytes(
    bytes: &[u8],
    name: &Path,
    format: Option<Format>,
) -> Result<RawMesh, ReadError> {
    read_bytes(bytes, name, format, name.parent())
}

/// Reads a mesh from its bytes alone, for bytes from an untrusted source
/// (an upload): as [`read_mesh_bytes`] with the format detected, but
/// nothing is ever read from the file system: a glTF that refers to an
/// external buffer file is refused. `name` is used in error messages and
/// for the extension hint only.
///
/// # Errors
/// A [`ReadError`] naming `name` and the place at fault.
pub fn read_mesh_in_memory(bytes: &[u8], name: &str) -> Result<RawMesh, ReadError> {
    read_bytes(bytes, Path::new(name), None, None)
}

/// [`read_mesh_bytes`], a glTF's external buffers looked up in `base`
/// (refused when `None`).
fn read_bytes(
    bytes: &[u8],
    name: &Path,
    format: Option<Format>,
    base: Option<&Path>,
) -> Result<RawMesh, ReadError> {
    if bytes.iter().all(|&b| text::is_space(b) || b == b'\n') {
        return Err(ReadError::Empty {
            path: name.to_path_buf(),
        });
    }
    let format = match format {
        Some(f) => f,
        None => detect_format(bytes, name).ok_or_else(|| ReadError::UnknownFormat {
            path: name.to_path_buf(),
            detail: describe_unknown(bytes, name),
        })?,
    };
    match format {
        Format::Obj => obj::read(bytes, name),
        Format::Off => off::read(bytes, name),
        Format::Ply => ply::read(bytes, name),
        Format::Stl => stl::read(bytes, name),
        Format::Gltf | Format::Glb => gltf::read(bytes, name, base),
    }
}

fn describe_unknown(bytes: &[u8], name: &Path) -> String {
    let ext = name
        .extension()
        .map(|e| format!("extension .{}", e.to_string_lossy()))
        .unwrap_or_else(|| "no extension".to_string());
    let head: String = bytes
        .iter()
        .take(16)
        .map(|&b| {
            if b.is_ascii_graphic() || b == b' ' {
                b as char
            } else {
                '.'
            }
        })
        .collect();
    format!("{ext}, content starts with \"{head}\"")
}

/// Tells the format of a mesh file from its content, then (when the
/// content says nothing) from the extension of `name`. `None` when neither
/// does.
///
/// ```
/// use reebrig::io::{detect_format, Format};
/// assert_eq!(detect_format(b"ply\nformat ascii 1.0\n", "x.bin".as_ref()), Some(Format::Ply));
/// assert_eq!(detect_format(b"OFF\n0 0 0\n", "x".as_ref()), Some(Format::Off));
/// assert_eq!(detect_format(b"# comment\nv 1 2 3\n", "x.txt".as_ref()), Some(Format::Obj));
/// assert_eq!(detect_format(b"\x00\x01", "x.stl".as_ref()), Some(Format::Stl));
/// assert_eq!(detect_format(b"\x00\x01", "x.xyz".as_ref()), None);
/// ```
pub fn detect_format(bytes: &[u8], name: &Path) -> Option<Format> {
    detect_from_content(bytes).or_else(|| {
        name.extension()
            .and_then(|e| e.to_str())
            .and_then(Format::from_extension)
    })
}

fn detect_from_content(bytes: &[u8]) -> Option<Format> {
    if bytes.starts_with(b"glTF") {
        return Some(Format::Glb);
    }
    if bytes.starts_with(b"ply\n") || bytes.starts_with(b"ply\r\n") {
        return Some(Format::Ply);
    }
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
        if 84 + 50 * n == bytes.len() as u64 {
            return Some(Format::Stl);
        }
    }
    let body = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let start = body
        .iter()
        .position(|&b| !(text::is_space(b) || b == b'\n'))?;
    let body = &body[start..];
    if body.first() == Some(&b'{') {
        return Some(Format::Gltf);
    }
    if stl::looks_ascii(body) {
        return Some(Format::Stl);
    }
    // Line-based look at the first 64 KiB: OFF keyword as first significant
    // token, or OBJ keywords.
    let head = &body[..body.len().min(1 << 16)];
    let mut lines = text::Lines::new(head, 0, 0);
    let mut first = true;
    while let Some(line) = lines.next_line() {
        let line = text::strip_comment(line);
        let mut toks = text::Tokens::new(line);
        let Some(t) = toks.next() else { continue };
        if first && off::is_off_keyword(t) {
            return Some(Format::Off);
        }
        first = false;
        if matches!(
            t,
            b"v" | b"f" | b"vn" | b"vt" | b"vp" | b"o" | b"g" | b"usemtl" | b"mtllib" | b"s"
        ) {
            return Some(Format::Obj);
        }
        if !(t.is_ascii() && t.iter().all(|b| b.is_ascii_graphic())) {
            return None;
        }
    }
    None
}

/// Error-building context of one reader: the file name.
pub(crate) struct Ctx<'a> {
    pub path: &'a Path,
}

impl Ctx<'_> {
    pub fn path(&self) -> PathBuf {
        self.path.to_path_buf()
    }
    pub fn syntax(&self, place: Place, message: impl Into<String>) -> ReadError {
        ReadError::Syntax {
            path: self.path(),
            place,
            message: message.into(),
        }
    }
    pub fn unsupported(&self, place: Place, message: impl Into<String>) -> ReadError {
        ReadError::Unsupported {
            path: self.path(),
            place,
            message: message.into(),
        }
    }
    pub fn truncated(&self, place: Place, detail: impl Into<String>) -> ReadError {
        ReadError::Truncated {
            path: self.path(),
            place,
            detail: detail.into(),
        }
    }
    pub fn non_finite(&self, place: Place, value: f64) -> ReadError {
        ReadError::NonFinite {
            path: self.path(),
            place,
            value,
        }
    }
    pub fn too_few(&self, place: Place, corners: u64) -> ReadError {
        ReadError::TooFewCorners {
            path: self.path(),
            place,
            corners,
        }
    }
    pub fn out_of_range(&self, place: Place, index: i64, vertices: u64, note: &str) -> ReadError {
        ReadError::IndexOutOfRange {
            path: self.path(),
            place,
            index,
            vertices,
            note: note.to_string(),
        }
    }
    /// Checks a header's count against what `remaining` bytes can hold at
    /// `min_size` bytes per element (separator included): more than twice
    /// that is [`ReadError::TooLarge`]; otherwise returns the capacity to
    /// reserve (never more than the bytes can hold), and a shortfall is
    /// found as [`ReadError::Truncated`] where the data ends.
    pub fn capacity(
        &self,
        place: Place,
        claimed: u64,
        what: &'static str,
        remaining: usize,
        min_size: usize,
    ) -> Result<usize, ReadError> {
        // `min_size` counts a separator after each element; the last one
        // may lack it, hence the + 1.
        let max = (remaining + 1)
            .checked_div(min_size)
            .map_or(u64::MAX, |m| m as u64);
        // A count a little beyond the bytes is a truncated file: let the
        // reader report where the data stops. Far beyond: a corrupt header.
        if claimed > max.saturating_mul(2).saturating_add(16) {
            return Err(ReadError::TooLarge {
                path: self.path(),
                place,
                claimed,
                what,
                remaining: remaining as u64,
                max,
            });
        }
        Ok(claimed.min(max).min(1 << 28) as usize)
    }
}

/// Appends the fan triangulation of a polygon from its first corner:
/// `corners.len() - 2` triangles (`corners` has 3 or more).
#[inline]
pub(crate) fn push_fan(faces: &mut Vec<[u32; 3]>, corners: &[u32]) {
    let c0 = corners[0];
    for w in corners[1..].windows(2) {
        faces.push([c0, w[0], w[1]]);
    }
}

/// Checks that a vertex position is finite.
#[inline]
pub(crate) fn check_finite(
    ctx: &Ctx<'_>,
    p: [f64; 3],
    place: impl FnOnce() -> Place,
) -> Result<(), ReadError> {
    if p[0].is_finite() && p[1].is_finite() && p[2].is_finite() {
        Ok(())
    } else {
        let bad = p.into_iter().find(|v| !v.is_finite()).unwrap_or(f64::NAN);
        Err(ctx.non_finite(place(), bad))
    }
}

/// [`rignet::read_skeleton`] without the weights, for a caller that
/// replaces them: a rig text's `skin` lines are skipped unread (a bad one is
/// no error; the lines of errors stay the file's).
///
/// # Errors
/// [`rignet::SkeletonFileError`] naming the file (and the line).
pub fn read_skeleton_without_weights(
    path: &Path,
) -> Result<rignet::SkeletonRig, rignet::SkeletonFileError> {
    use rignet::{SkeletonFileError, SkeletonFormat};
    if SkeletonFormat::from_path(path) != Some(SkeletonFormat::RigText) {
        return rignet::read_skeleton(path, None).map(rignet::SkeletonRig::without_weights);
    }
    let text = std::fs::read_to_string(path).map_err(|cause| SkeletonFileError::Io {
        path: path.to_path_buf(),
        cause,
    })?;
    let mut kept = String::new();
    for line in text.lines() {
        if line.split_whitespace().next() != Some("skin") {
            kept.push_str(line);
        }
        kept.push('\n');
    }
    rignet::parse_rig_text(&kept, None).map_err(|cause| SkeletonFileError::Invalid {
        path: path.to_path_buf(),
        cause,
    })
}

#[cfg(test)]
mod tests;
