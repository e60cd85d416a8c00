//! Tests of the readers and writers. Every bad-input file is made here, in a
//! temporary directory or in memory.

use super::*;
use crate::shapes;
use std::sync::atomic::{AtomicUsize, Ordering};

/// A fresh temporary directory, removed on drop.
pub(crate) struct TempDir(pub PathBuf);

impl TempDir {
    pub fn new(tag: &str) -> TempDir {
        static N: AtomicUsize = AtomicUsize::new(0);
        let p = std::env::temp_dir().join(format!(
            "reebrig-io-{tag}-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        std::fs::create_dir_all(&p).unwrap();
        TempDir(p)
    }
    pub fn file(&self, name: &str, bytes: &[u8]) -> PathBuf {
        let p = self.0.join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

pub(crate) fn sphere() -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    shapes::icosphere(1.3, 2).into_parts()
}

fn read_str(s: &str, name: &str) -> Result<RawMesh, ReadError> {
    read_mesh_bytes(s.as_bytes(), name.as_ref(), None)
}

fn msg(e: &ReadError) -> String {
    e.to_string()
}

/// Where a reader error must point.
#[derive(Clone, Copy, Debug)]
enum At {
    /// This line (1-based).
    Line(u64),
    /// This byte offset.
    Byte(u64),
    /// Some line.
    SomeLine,
    /// Some byte offset.
    SomeByte,
    /// The place is not checked.
    Any,
}

/// The index and the vertex count of an index-out-of-range error.
fn index_and_count(e: &ReadError) -> Option<(i64, u64)> {
    match e {
        ReadError::IndexOutOfRange {
            index, vertices, ..
        } => Some((*index, *vertices)),
        _ => None,
    }
}

/// Reads `bytes` as the file `name`, which must fail with the variant
/// `kind` (its name as `Debug` prints it) at `at`, naming `element` when
/// one is given. Returns the error for the checks particular to a case.
#[track_caller]
fn fails(
    bytes: impl AsRef<[u8]>,
    name: &str,
    kind: &str,
    at: At,
    element: Option<Element>,
) -> ReadError {
    let e = read_mesh_bytes(bytes.as_ref(), name.as_ref(), None).unwrap_err();
    let debug = format!("{e:?}");
    assert!(
        debug.strip_prefix(kind).is_some_and(|r| r.starts_with(' ')),
        "expected {kind}, got {debug}"
    );
    let place = e.place();
    let (line, byte) = (place.and_then(|p| p.line), place.and_then(|p| p.byte));
    let ok = match at {
        At::Line(n) => line == Some(n),
        At::Byte(n) => byte == Some(n),
        At::SomeLine => line.is_some(),
        At::SomeByte => byte.is_some(),
        At::Any => true,
    };
    assert!(ok, "expected the place {at:?}, got {debug}");
    if let Some(el) = element {
        assert_eq!(place.and_then(|p| p.element), Some(el), "{debug}");
    }
    e
}

pub(crate) fn off_text(p: &[[f64; 3]], f: &[[u32; 3]]) -> String {
    let mut s = format!("OFF\n{} {} 0\n", p.len(), f.len());
    for q in p {
        s += &format!("{} {} {}\n", q[0], q[1], q[2]);
    }
    for t in f {
        s += &format!("3 {} {} {}\n", t[0], t[1], t[2]);
    }
    s
}

pub(crate) fn obj_bytes(p: &[[f64; 3]], f: &[[u32; 3]]) -> Vec<u8> {
    let mut v = Vec::new();
    write_obj_to(&mut v, p, f).unwrap();
    v
}

// ---------- OBJ ----------

#[test]
fn obj_round_trip_is_bit_exact() {
    let (p, f) = sphere();
    let dir = TempDir::new("obj");
    let path = dir.0.join("s.obj");
    write_obj(&path, &p, &f).unwrap();
    let m = read_mesh(&path).unwrap();
    assert_eq!(m.positions.len(), p.len());
    for (a, b) in m.positions.iter().zip(&p) {
        for k in 0..3 {
            assert_eq!(a[k].to_bits(), b[k].to_bits());
        }
    }
    assert_eq!(m.faces, f);
    assert_eq!(m.non_triangle_faces, 0);
}

#[test]
fn obj_corner_syntax_negative_indices_groups_and_polygons() {
    let s = "# header\nmtllib a.mtl\no first\nv 0 0 0\nv 1 0 0 1.0\nv 1 1 0 0.5 0.5 0.5\nvt 0 0\nvn 0 0 1\n\
             g g1\nusemtl m\ns 1\nf 1/1/1 2/1/1 3/1/1\no second\nv 0 1 0\r\nf -4//1 -2//1 -1//1\n\
             v 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nv 0.5 0.5 2\nf 5/1 6/1 7/1 8/1 9/1\nl 1 2\np 3\n";
    let m = read_str(s, "a.obj").unwrap();
    assert_eq!(m.positions.len(), 9, "one vertex per v line");
    assert_eq!(m.positions[3], [0.0, 1.0, 0.0]);
    assert_eq!(m.faces[0], [0, 1, 2]);
    // -4 with 4 vertices read is vertex 0, -2 is 2, -1 is 3.
    assert_eq!(m.faces[1], [0, 2, 3]);
    // Pentagon fan from its first corner.
    assert_eq!(&m.faces[2..], &[[4, 5, 6], [4, 6, 7], [4, 7, 8]]);
    assert_eq!(m.non_triangle_faces, 1);
}

#[test]
fn obj_forward_reference_is_tolerated() {
    let m = read_str("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n", "f.obj").unwrap();
    assert_eq!(m.faces, vec![[0, 1, 2]]);
}

#[test]
fn obj_errors_name_line_and_element() {
    use Element::{Face, Vertex};
    let bad = |text: &str, kind, at, element| fails(text, "a.obj", kind, at, element);
    let e = bad(
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n",
        "IndexOutOfRange",
        At::Line(4),
        Some(Face(0)),
    );
    assert_eq!(index_and_count(&e), Some((4, 3)));
    assert!(
        msg(&e).starts_with("a.obj: line 4, face 0: vertex index 4 out of range"),
        "{}",
        msg(&e)
    );
    let e = bad(
        "v 0 0 0\nv 1 0 0\nf 1 2 -3\n",
        "IndexOutOfRange",
        At::Line(3),
        None,
    );
    assert_eq!(index_and_count(&e), Some((-3, 2)));
    bad(
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n",
        "Syntax",
        At::Line(4),
        None,
    );
    bad(
        "v 0 0 0\nv 1 nan 0\n",
        "NonFinite",
        At::Line(2),
        Some(Vertex(1)),
    );
    let e = bad("v 0 0 0\nv 1 0 -inf\n", "NonFinite", At::Any, None);
    assert!(
        matches!(e, ReadError::NonFinite { value, .. } if value == f64::NEG_INFINITY),
        "{e:?}"
    );
    let e = bad(
        "v 0 0 0\nv 1 0 0\nf 1 2\n",
        "TooFewCorners",
        At::Line(3),
        None,
    );
    assert!(matches!(e, ReadError::TooFewCorners { corners: 2, .. }));
    // Truncated in the middle of a line.
    bad("v 0 0 0\nv 1 0", "Syntax", At::Line(2), None);
    let e = bad("v 0 0 0\nv 1 x 0\n", "Syntax", At::Any, None);
    assert!(msg(&e).contains("`x` is not a number"), "{}", msg(&e));
}

// ---------- OFF ----------

#[test]
fn off_round_trip_is_bit_exact() {
    let (p, f) = sphere();
    let m = read_str(&off_text(&p, &f), "s.off").unwrap();
    assert_eq!(m.positions, p);
    assert_eq!(m.faces, f);
}

#[test]
fn off_variants_comments_colours() {
    let s = "# made by hand\nCOFF 5 2 0 # counts on the keyword line\n\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n\
             1 1 0 1 2 3 4\n0 1 0 1 1 1 1\n  # comment line\n0.5 0.5 1 0 0 0 0\n4 0 1 2 3 255 0 0\n3 0 1 4 0.5 0.5 0.5 1\n";
    let m = read_str(s, "c.off").unwrap();
    assert_eq!(m.positions.len(), 5);
    assert_eq!(m.positions[4], [0.5, 0.5, 1.0]);
    assert_eq!(m.faces, vec![[0, 1, 2], [0, 2, 3], [0, 1, 4]]);
    assert_eq!(m.non_triangle_faces, 1);
    for kw in ["NOFF", "CNOFF", "STOFF", "4OFF"] {
        let s = format!("{kw}\n3 1 0\n0 0 0 9\n1 0 0 9\n0 1 0 9\n3 0 1 2\n");
        let m = read_str(&s, "x.txt").unwrap_or_else(|e| panic!("{kw}: {e}"));
        assert_eq!(m.faces, vec![[0, 1, 2]]);
    }
    let m = read_str("nOFF 3\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "x.off").unwrap();
    assert_eq!(m.positions[1], [1.0, 0.0, 0.0]);
}

#[test]
fn off_errors() {
    use Element::{Face, Vertex};
    let bad = |text: &str, kind, at, element| fails(text, "t.off", kind, at, element);
    let verts = "0 0 0\n1 0 0\n0 1 0\n";
    let tri = format!("OFF\n3 1 0\n{verts}");
    bad(
        "OFF\n3 1 0\n0 0 0\n1 0 0\n",
        "Truncated",
        At::Any,
        Some(Vertex(2)),
    );
    bad(
        &format!("OFF\n3 2 0\n{verts}3 0 1 2\n"),
        "Truncated",
        At::Any,
        Some(Face(1)),
    );
    let e = bad(
        "OFF\n1000000000000 1 0\n0 0 0\n",
        "TooLarge",
        At::Line(2),
        None,
    );
    assert!(matches!(
        e,
        ReadError::TooLarge {
            claimed: 1_000_000_000_000,
            ..
        }
    ));
    bad(
        "OFF\n3 1000000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
        "TooLarge",
        At::Any,
        None,
    );
    let e = bad(
        &format!("{tri}3 0 1 3\n"),
        "IndexOutOfRange",
        At::Line(6),
        Some(Face(0)),
    );
    assert_eq!(index_and_count(&e), Some((3, 3)));
    let e = bad(
        &format!("{tri}3 0 1 -1\n"),
        "IndexOutOfRange",
        At::Any,
        None,
    );
    assert!(matches!(e, ReadError::IndexOutOfRange { index: -1, .. }));
    bad(
        "OFF\n3 1 0\n0 0 0\n1 NaN 0\n0 1 0\n3 0 1 2\n",
        "NonFinite",
        At::Line(4),
        Some(Vertex(1)),
    );
    let e = bad(&format!("{tri}2 0 1\n"), "TooFewCorners", At::Any, None);
    assert!(matches!(e, ReadError::TooFewCorners { corners: 2, .. }));
    bad(&format!("{tri}4 0 1 2\n"), "Syntax", At::Any, None);
    bad("OFF BINARY\n", "Unsupported", At::Any, None);
    bad("OFF\n", "Truncated", At::Any, None);
}

// ---------- detection, empty, unknown ----------

#[test]
fn empty_and_unknown_files() {
    let dir = TempDir::new("empty");
    for name in [
        "e.obj", "e.off", "e.ply", "e.stl", "e.gltf", "e.glb", "e.xyz",
    ] {
        let p = dir.file(name, b"");
        let e = read_mesh(&p).unwrap_err();
        assert!(matches!(e, ReadError::Empty { .. }), "{name}: {e:?}");
        assert!(msg(&e).contains(name));
        let p = dir.file(name, b"  \n\t\r\n");
        assert!(matches!(
            read_mesh(&p).unwrap_err(),
            ReadError::Empty { .. }
        ));
    }
    let p = dir.file("x.xyz", b"\x00\x01\x02garbage\xff");
    let e = read_mesh(&p).unwrap_err();
    assert!(matches!(e, ReadError::UnknownFormat { .. }), "{e:?}");
    let m = msg(&e);
    assert!(
        m.contains("x.xyz") && m.contains("OBJ, OFF, PLY, STL, glTF and GLB") && m.contains(".xyz"),
        "{m}"
    );
    let e = read_mesh(&dir.0.join("missing.obj")).unwrap_err();
    assert!(matches!(e, ReadError::Io { .. }), "{e:?}");
}

#[test]
fn detection_prefers_content_over_extension() {
    let (p, f) = sphere();
    let off = off_text(&p, &f);
    assert_eq!(
        detect_format(off.as_bytes(), "a.obj".as_ref()),
        Some(Format::Off)
    );
    let m = read_mesh_bytes(off.as_bytes(), "mislabelled.obj".as_ref(), None).unwrap();
    assert_eq!(m.faces.len(), f.len());
    let obj = obj_bytes(&p, &f);
    assert_eq!(detect_format(&obj, "a.off".as_ref()), Some(Format::Obj));
    assert_eq!(
        detect_format(b"{\"asset\":{}}", "a".as_ref()),
        Some(Format::Gltf)
    );
    assert_eq!(
        detect_format(b"glTF\x02\0\0\0", "a".as_ref()),
        Some(Format::Glb)
    );
    assert_eq!(
        detect_format(b"solid x\nfacet normal 0 0 1\n", "a".as_ref()),
        Some(Format::Stl)
    );
    let mut bin = vec![0u8; 84 + 50];
    bin[80] = 1;
    bin[..5].copy_from_slice(b"solid");
    assert_eq!(detect_format(&bin, "a".as_ref()), Some(Format::Stl));
    assert_eq!(detect_format(b"hello world", "a".as_ref()), None);
}

// ---------- writers ----------

/// A named pipe (as `/dev/null` or `/dev/stdout`, not a regular file) is
/// written in place and stays a pipe: a rename over it would replace it
/// with a regular file (as root, `-o /dev/null` replaced the device).
#[cfg(unix)]
#[test]
fn atomic_write_into_a_pipe_keeps_the_pipe() {
    use std::os::unix::fs::FileTypeExt;
    let dir = TempDir::new("aw-fifo");
    let p = dir.0.join("pipe");
    let made = std::process::Command::new("mkfifo").arg(&p).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("no mkfifo here: skipped");
        return;
    }
    let reader = {
        let p = p.clone();
        std::thread::spawn(move || std::fs::read(&p).unwrap())
    };
    atomic_write(&p, |w| {
        use std::io::Write;
        w.write_all(b"through the pipe")
    })
    .unwrap();
    assert!(std::fs::metadata(&p).unwrap().file_type().is_fifo());
    assert_eq!(reader.join().unwrap(), b"through the pipe");
    assert_eq!(
        std::fs::read_dir(&dir.0).unwrap().count(),
        1,
        "no temporary file"
    );
}

#[test]
fn atomic_write_leaves_nothing_on_error() {
    let dir = TempDir::new("aw");
    let p = dir.0.join("out.txt");
    let e = atomic_write(&p, |w| {
        use std::io::Write;
        w.write_all(b"partial")?;
        Err(std::io::Error::other("boom"))
    })
    .unwrap_err();
    assert!(e.to_string().contains("out.txt"));
    assert!(!p.exists());
    assert_eq!(
        std::fs::read_dir(&dir.0).unwrap().count(),
        0,
        "temporary file removed"
    );
    let e = write_ply(
        &p,
        &[[0.0; 3]],
        &[],
        Some(&[1.0, 2.0]),
        None,
        PlyEncoding::Ascii,
    )
    .unwrap_err();
    assert!(matches!(e, WriteError::Invalid { .. }));
    assert!(!p.exists());
}

// ---------- PLY ----------

/// PLY scalar type names and how to encode a value of each.
const PLY_TYPES: [&str; 16] = [
    "char", "uchar", "short", "ushort", "int", "uint", "float", "double", "int8", "uint8", "int16",
    "uint16", "int32", "uint32", "float32", "float64",
];

fn encode(ty: &str, v: f64, big: bool, out: &mut Vec<u8>) {
    macro_rules! put {
        ($t:ty) => {{
            let x = v as $t;
            out.extend_from_slice(&if big {
                x.to_be_bytes()
            } else {
                x.to_le_bytes()
            });
        }};
    }
    match ty {
        "char" | "int8" => put!(i8),
        "uchar" | "uint8" => put!(u8),
        "short" | "int16" => put!(i16),
        "ushort" | "uint16" => put!(u16),
        "int" | "int32" => put!(i32),
        "uint" | "uint32" => put!(u32),
        "float" | "float32" => put!(f32),
        "double" | "float64" => put!(f64),
        _ => panic!("{ty}"),
    }
}

/// A PLY of `p` and polygons `f` with the given types; an extra `edge`
/// element and extra vertex/face properties test skipping.
pub(crate) fn ply_bytes(
    format: &str,
    p: &[[f64; 3]],
    f: &[Vec<u32>],
    coord_ty: &str,
    count_ty: &str,
    index_ty: &str,
) -> Vec<u8> {
    let mut h = format!(
        "ply\r\nformat {format} 1.0\ncomment test\nelement edge 1\nproperty int a\nproperty list uchar float b\n\
         element vertex {}\nproperty uchar red\nproperty {coord_ty} x\nproperty {coord_ty} y\nproperty {coord_ty} z\n\
         property list uchar int junk\nelement face {}\nproperty float q\nproperty list {count_ty} {index_ty} vertex_indices\n\
         end_header\n",
        p.len(),
        f.len()
    );
    let mut out = Vec::new();
    if format == "ascii" {
        h += "7 2 0.5 1.5\n";
        for q in p {
            h += &format!("9 {} {} {} 1 5\n", q[0], q[1], q[2]);
        }
        for t in f {
            h += &format!("0.25 {}", t.len());
            for i in t {
                h += &format!(" {i}");
            }
            h += "\n";
        }
        return h.into_bytes();
    }
    let big = format == "binary_big_endian";
    out.extend_from_slice(h.as_bytes());
    encode("int", 7.0, big, &mut out);
    out.push(2);
    encode("float", 0.5, big, &mut out);
    encode("float", 1.5, big, &mut out);
    for q in p {
        out.push(9);
        for &c in q {
            encode(coord_ty, c, big, &mut out);
        }
        out.push(1);
        encode("int", 5.0, big, &mut out);
    }
    for t in f {
        encode("float", 0.25, big, &mut out);
        encode(count_ty, t.len() as f64, big, &mut out);
        for &i in t {
            encode(index_ty, f64::from(i), big, &mut out);
        }
    }
    out
}

fn small_polys() -> (Vec<[f64; 3]>, Vec<Vec<u32>>) {
    let mut p = crate::shapes::testutil::unit_square();
    p.push([2.0, 3.0, 4.0]);
    let f = vec![vec![0, 1, 2, 3], vec![1, 4, 2]];
    (p, f)
}

#[test]
fn ply_every_encoding_and_type() {
    let (p, f) = small_polys();
    for format in ["ascii", "binary_little_endian", "binary_big_endian"] {
        for ct in PLY_TYPES {
            for (count_ty, index_ty) in [
                ("uchar", "int"),
                ("uint8", "uint32"),
                ("int", "ushort"),
                ("ushort", "char"),
                ("uint", "uint"),
            ] {
                let b = ply_bytes(format, &p, &f, ct, count_ty, index_ty);
                let m = read_mesh_bytes(&b, "t.ply".as_ref(), None)
                    .unwrap_or_else(|e| panic!("{format} {ct} {count_ty} {index_ty}: {e}"));
                assert_eq!(m.positions, p, "{format} {ct}");
                assert_eq!(m.faces, vec![[0, 1, 2], [0, 2, 3], [1, 4, 2]]);
                assert_eq!(m.non_triangle_faces, 1);
            }
        }
    }
}

#[test]
fn ply_writer_round_trips_with_scalar_and_colours() {
    let (p, f) = sphere();
    let s: Vec<f64> = p.iter().map(|q| q[0] * 0.1 + q[2]).collect();
    let c: Vec<[u8; 3]> = (0..p.len()).map(|i| [i as u8, 2, 3]).collect();
    let dir = TempDir::new("plyw");
    for enc in [PlyEncoding::Ascii, PlyEncoding::BinaryLittleEndian] {
        let path = dir.0.join("s.ply");
        write_ply(&path, &p, &f, Some(&s), Some(&c), enc).unwrap();
        let m = read_mesh(&path).unwrap();
        assert_eq!(m.positions, p, "{enc:?}");
        assert_eq!(m.faces, f);
        let again = {
            let mut v = Vec::new();
            write_ply_to(&mut v, &p, &f, Some(&s), Some(&c), enc).unwrap();
            v
        };
        assert_eq!(std::fs::read(&path).unwrap(), again, "deterministic bytes");
    }
}

#[test]
fn ply_errors() {
    use Element::{Face, Vertex};
    let (p, f) = small_polys();
    let bad = |b: &[u8], kind, at, element| fails(b, "e.ply", kind, at, element);
    // Unknown property type, named with its header line.
    let e = bad(
        b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n1\n",
        "Unsupported",
        At::Line(4),
        None,
    );
    assert!(msg(&e).contains("float128"));
    // Header announcing 10^12 vertices.
    let e = bad(b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n\0\0\0\0", "TooLarge", At::Line(3), None);
    assert!(matches!(
        e,
        ReadError::TooLarge {
            claimed: 1_000_000_000_000,
            ..
        }
    ));
    bad(b"ply\nformat ascii 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n", "TooLarge", At::Any, None);
    // Truncated binary, in the faces: byte offset and face index.
    let full = ply_bytes("binary_little_endian", &p, &f, "float", "uchar", "int");
    bad(
        &full[..full.len() - 3],
        "Truncated",
        At::SomeByte,
        Some(Face(1)),
    );
    // Truncated binary in the vertices.
    let hdr_end = full.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
    let e = read_mesh_bytes(&full[..hdr_end + 20], "e.ply".as_ref(), None).unwrap_err();
    assert!(
        matches!(e, ReadError::Truncated { .. } | ReadError::TooLarge { .. }),
        "{e:?}"
    );
    assert!(msg(&e).contains("truncated"));
    // Truncated ascii.
    let full = ply_bytes("ascii", &p, &f, "float", "uchar", "int");
    bad(
        &full[..full.len() - 4],
        "Truncated",
        At::SomeLine,
        Some(Face(1)),
    );
    // Index out of range.
    let out = [vec![0, 1, 5]];
    let b = ply_bytes("binary_big_endian", &p, &out, "double", "uchar", "int");
    let e = bad(&b, "IndexOutOfRange", At::SomeByte, Some(Face(0)));
    assert_eq!(index_and_count(&e), Some((5, 5)));
    let b = ply_bytes("ascii", &p, &out, "double", "uchar", "int");
    bad(&b, "IndexOutOfRange", At::SomeLine, None);
    // Face with 2 corners.
    let b = ply_bytes(
        "binary_little_endian",
        &p,
        &[vec![0, 1]],
        "float",
        "uchar",
        "int",
    );
    let e = bad(&b, "TooFewCorners", At::Any, None);
    assert!(matches!(e, ReadError::TooFewCorners { corners: 2, .. }));
    // NaN and infinite coordinates.
    let mut q = p.clone();
    q[3][1] = f64::NAN;
    let b = ply_bytes("binary_little_endian", &q, &f, "float", "uchar", "int");
    bad(&b, "NonFinite", At::SomeByte, Some(Vertex(3)));
    q[3][1] = f64::INFINITY;
    let b = ply_bytes("ascii", &q, &f, "double", "uchar", "int");
    bad(&b, "NonFinite", At::Any, Some(Vertex(3)));
    // Header problems.
    bad(
        b"ply\nformat ascii 1.0\nelement vertex 0\n",
        "Truncated",
        At::Any,
        None,
    );
    bad(b"ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n", "Syntax", At::Any, None);
    bad(
        b"ply\nformat binary_middle_endian 1.0\nend_header\n",
        "Unsupported",
        At::Line(2),
        None,
    );
}

// ---------- STL ----------

fn stl_binary(p: &[[f64; 3]], f: &[[u32; 3]], header: &[u8]) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b[..header.len()].copy_from_slice(header);
    b.extend_from_slice(&(f.len() as u32).to_le_bytes());
    for t in f {
        b.extend_from_slice(&[0u8; 12]);
        for &i in t {
            for c in p[i as usize] {
                b.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        b.extend_from_slice(&[0, 0]);
    }
    b
}

fn stl_ascii(p: &[[f64; 3]], f: &[[u32; 3]]) -> String {
    let mut s = String::from("solid test\n");
    for t in f {
        s += "  facet normal 0 0 1\n    outer loop\n";
        for &i in t {
            let q = p[i as usize];
            s += &format!("      vertex {} {} {}\n", q[0], q[1], q[2]);
        }
        s += "    endloop\n  endfacet\n";
    }
    s += "endsolid test\n";
    s
}

#[test]
fn stl_binary_and_ascii_give_the_soup() {
    let (p, f) = sphere();
    for header in [&b"binary"[..], &b"solid but binary"[..]] {
        let b = stl_binary(&p, &f, header);
        assert_eq!(detect_format(&b, "x".as_ref()), Some(Format::Stl));
        let m = read_mesh_bytes(&b, "s.stl".as_ref(), None).unwrap();
        assert_eq!(m.positions.len(), 3 * f.len());
        for (t, tri) in f.iter().enumerate() {
            assert_eq!(
                m.faces[t],
                [3 * t as u32, 3 * t as u32 + 1, 3 * t as u32 + 2]
            );
            for k in 0..3 {
                let want = p[tri[k] as usize].map(|c| c as f32 as f64);
                assert_eq!(m.positions[3 * t + k], want);
            }
        }
    }
    let s = stl_ascii(&p, &f);
    let m = read_mesh_bytes(s.as_bytes(), "a.stl".as_ref(), None).unwrap();
    assert_eq!(m.positions.len(), 3 * f.len());
    assert_eq!(m.positions[3 * 5 + 1], p[f[5][1] as usize]);
    assert_eq!(m.faces.len(), f.len());
}

#[test]
fn stl_errors() {
    let (p, f) = sphere();
    let bad = |b: &[u8], kind, at, element| fails(b, "e.stl", kind, at, element);
    let b = stl_binary(&p, &f, b"bin");
    let e = bad(&b[..b.len() - 10], "Truncated", At::SomeByte, None);
    assert!(matches!(
        e.place().and_then(|p| p.element),
        Some(Element::Face(_))
    ));
    bad(&b[..50], "Truncated", At::Any, None);
    let mut big = b[..84 + 50].to_vec();
    big[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
    bad(&big, "TooLarge", At::Any, None);
    let mut nan = b.clone();
    nan[84 + 50 * 3 + 12 + 4..84 + 50 * 3 + 12 + 8].copy_from_slice(&f32::NAN.to_le_bytes());
    bad(&nan, "NonFinite", At::Any, Some(Element::Vertex(9)));
    let s = stl_ascii(&p, &f);
    let cut = s.find("endloop").unwrap();
    bad(&s.as_bytes()[..cut], "Truncated", At::SomeLine, None);
    let e = bad(b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid x\n", "TooFewCorners", At::Line(7), None);
    assert!(matches!(e, ReadError::TooFewCorners { corners: 2, .. }));
    bad(
        b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 inf 0\n",
        "NonFinite",
        At::Line(5),
        None,
    );
    bad(
        b"solid x\nfacet normal 0 0 1\nbanana\n",
        "Syntax",
        At::Line(3),
        None,
    );
}

// ---------- glTF / GLB ----------

fn b64(data: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in data.chunks(3) {
        let n = (u32::from(c[0]) << 16)
            | (u32::from(*c.get(1).unwrap_or(&0)) << 8)
            | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            if k <= c.len() {
                s.push(A[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// The quad's buffer: 4 float positions then 6 u16 indices.
fn quad_buffer(indices: [u16; 6]) -> Vec<u8> {
    let mut b = Vec::new();
    for p in [
        [0.0f32, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ] {
        for c in p {
            b.extend_from_slice(&c.to_le_bytes());
        }
    }
    for i in indices {
        b.extend_from_slice(&i.to_le_bytes());
    }
    b
}

fn quad_json(buffer: &str, count: usize) -> String {
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0,3]}}],
"nodes":[{{"translation":[10,0,0],"children":[1,2]}},{{"mesh":0}},{{"scale":[-1,1,1],"mesh":1}},
 {{"mesh":2,"matrix":[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,5,1]}},{{"mesh":0}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}},
 {{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}},{{"attributes":{{"POSITION":0}},"mode":1}}]}},
 {{"primitives":[{{"attributes":{{"POSITION":0}},"mode":5}}]}}],
"buffers":[{{"byteLength":60{buffer}}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":48}},{{"buffer":0,"byteOffset":48,"byteLength":12}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":{count},"type":"VEC3","min":[0,0,0],"max":[1,1,0]}},
 {{"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}}]}}"#
    )
}

fn glb(json: &str, bin: &[u8]) -> Vec<u8> {
    let mut j = json.as_bytes().to_vec();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let mut b = bin.to_vec();
    while !b.len().is_multiple_of(4) {
        b.push(0);
    }
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&((12 + 8 + j.len() + 8 + b.len()) as u32).to_le_bytes());
    out.extend_from_slice(&(j.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&j);
    out.extend_from_slice(&(b.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&b);
    out
}

fn expect_quad_scene(m: &RawMesh) {
    let want_p: Vec<[f64; 3]> = vec![
        [10.0, 0.0, 0.0],
        [11.0, 0.0, 0.0],
        [11.0, 1.0, 0.0],
        [10.0, 1.0, 0.0],
        [10.0, 0.0, 0.0],
        [9.0, 0.0, 0.0],
        [9.0, 1.0, 0.0],
        [10.0, 1.0, 0.0],
        [0.0, 0.0, 5.0],
        [1.0, 0.0, 5.0],
        [1.0, 1.0, 5.0],
        [0.0, 1.0, 5.0],
    ];
    assert_eq!(m.positions, want_p);
    // Mirrored node: winding reversed; strip: alternating winding.
    assert_eq!(
        m.faces,
        vec![
            [0, 1, 2],
            [0, 2, 3],
            [4, 6, 5],
            [4, 7, 6],
            [8, 9, 10],
            [10, 9, 11]
        ]
    );
}

#[test]
fn glb_gltf_data_uri_and_external_buffer() {
    let buf = quad_buffer([0, 1, 2, 0, 2, 3]);
    let g = glb(&quad_json("", 4), &buf);
    assert_eq!(detect_format(&g, "x".as_ref()), Some(Format::Glb));
    expect_quad_scene(&read_mesh_bytes(&g, "q.glb".as_ref(), None).unwrap());

    let uri = format!(
        r#","uri":"data:application/octet-stream;base64,{}""#,
        b64(&buf)
    );
    let j = quad_json(&uri, 4);
    expect_quad_scene(&read_mesh_bytes(j.as_bytes(), "q.gltf".as_ref(), None).unwrap());

    let dir = TempDir::new("gltf");
    dir.file("quad data.bin", &buf);
    let p = dir.file(
        "q.gltf",
        quad_json(r#","uri":"quad%20data.bin""#, 4).as_bytes(),
    );
    expect_quad_scene(&read_mesh(&p).unwrap());
    std::fs::remove_file(dir.0.join("quad data.bin")).unwrap();
    let e = read_mesh(&p).unwrap_err();
    assert!(
        matches!(&e, ReadError::Io { path, .. } if path.ends_with("quad data.bin")),
        "{e:?}"
    );
}

#[test]
fn gltf_errors() {
    use Element::{Accessor, Buffer};
    let buf = quad_buffer([0, 1, 2, 0, 2, 3]);
    let rd = |b: &[u8]| read_mesh_bytes(b, "e.glb".as_ref(), None).unwrap_err();
    let bad = |b: &[u8], kind, at, element| fails(b, "e.glb", kind, at, element);
    // Accessor larger than its view.
    bad(
        &glb(&quad_json("", 400), &buf),
        "Syntax",
        At::Any,
        Some(Accessor(0)),
    );
    // An accessor announcing 10^12 elements: refused, nothing allocated.
    let huge = glb(&quad_json("", 1_000_000_000_000), &buf);
    bad(&huge, "Syntax", At::Any, Some(Accessor(0)));
    // Index out of range.
    let out = glb(&quad_json("", 4), &quad_buffer([0, 1, 2, 0, 2, 7]));
    let e = bad(&out, "IndexOutOfRange", At::Any, None);
    assert_eq!(index_and_count(&e), Some((7, 4)));
    // Buffer shorter than declared.
    bad(
        &glb(&quad_json("", 4), &buf[..40]),
        "Truncated",
        At::Any,
        Some(Buffer(0)),
    );
    // Truncated GLB container, malformed JSON.
    let g = glb(&quad_json("", 4), &buf);
    let _ = rd(&g[..g.len() / 2]);
    let json = b"{\"asset\":{\"version\":\"2.0\"},\n\"nodes\":[{]}";
    fails(json, "e.gltf", "Syntax", At::Line(2), None);
    let json = b"{\"asset\":{\"version\":\"2.0\"},\n\"nodes\":[";
    fails(json, "e.gltf", "Truncated", At::Any, None);
    // Regression (fuzz_gltf): a POSITION accessor index out of range made
    // gltf-json's validation panic.
    let j = quad_json("", 4).replace(
        r#"{"attributes":{"POSITION":0},"mode":5}"#,
        r#"{"attributes":{"POSITION":5},"mode":5}"#,
    );
    assert!(j.contains("\"POSITION\":5"));
    let primitive = Element::Primitive {
        mesh: 2,
        primitive: 0,
    };
    bad(&glb(&j, &buf), "Syntax", At::Any, Some(primitive));
    // Regression (fuzz_gltf): a GLB header length below 12 overflowed in
    // the gltf crate's GLB splitter.
    let mut g = glb(&quad_json("", 4), &buf);
    g[8..12].copy_from_slice(&2u32.to_le_bytes());
    bad(&g, "Syntax", At::Byte(8), None);
    let g = glb(&quad_json("", 4), &buf);
    for cut in [0, 5, 11, 12, 19, 20, 40, g.len() - 1] {
        let _ = rd(&g[..cut.max(4)]);
    }
    // NaN position.
    let mut nan = buf.clone();
    nan[16..20].copy_from_slice(&f32::NAN.to_le_bytes());
    bad(&glb(&quad_json("", 4), &nan), "NonFinite", At::Any, None);
}

// ---------- no panic on any input ----------

fn seeds() -> Vec<Vec<u8>> {
    let (p, f) = small_polys();
    let tris: Vec<[u32; 3]> = vec![[0, 1, 2], [0, 2, 3], [1, 4, 2]];
    let buf = quad_buffer([0, 1, 2, 0, 2, 3]);
    vec![
        obj_bytes(&p, &tris),
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 -1/1\nf -3//1 -2//1 -1//1 1//1\n".to_vec(),
        off_text(&p, &tris).into_bytes(),
        ply_bytes("ascii", &p, &f, "float", "uchar", "int"),
        ply_bytes("binary_little_endian", &p, &f, "double", "ushort", "uint"),
        ply_bytes("binary_big_endian", &p, &f, "short", "uchar", "int"),
        stl_binary(&p, &tris, b"x"),
        stl_ascii(&p, &tris).into_bytes(),
        glb(&quad_json("", 4), &buf),
        quad_json(
            &format!(
                r#","uri":"data:application/octet-stream;base64,{}""#,
                b64(&buf)
            ),
            4,
        )
        .into_bytes(),
    ]
}

const FORMATS: [Option<Format>; 7] = [
    None,
    Some(Format::Obj),
    Some(Format::Off),
    Some(Format::Ply),
    Some(Format::Stl),
    Some(Format::Gltf),
    Some(Format::Glb),
];

/// Reads with every format; the only requirement is to return.
fn read_all_ways(bytes: &[u8]) {
    for f in FORMATS {
        let r = read_mesh_bytes(bytes, "fuzz.bin".as_ref(), f);
        if let Ok(m) = r {
            let n = m.positions.len() as u32;
            assert!(
                m.faces.iter().flatten().all(|&i| i < n),
                "an index out of range got through"
            );
            assert!(m.positions.iter().flatten().all(|c| c.is_finite()));
        }
    }
}

#[test]
fn every_seed_reads() {
    for (k, s) in seeds().iter().enumerate() {
        let m =
            read_mesh_bytes(s, "seed".as_ref(), None).unwrap_or_else(|e| panic!("seed {k}: {e}"));
        assert!(!m.faces.is_empty(), "seed {k}");
    }
}

/// Random input never panics a reader: random byte strings, and the valid
/// seed files mutated by a few random edits (overwrite, insert or delete a
/// byte, put a digit or a separator) and cut short. Seeded, so every run
/// reads the same cases; the fuzz targets (`fuzz/`) search the same space
/// without a budget.
mod no_panic {
    use super::*;
    use crate::field::testutil::Rng;

    /// A uniform index below `n` (`n > 0`).
    fn below(rng: &mut Rng, n: usize) -> usize {
        ((rng.next() * n as f64) as usize).min(n - 1)
    }

    /// Reads `bytes` every way, naming the case and the input on a panic.
    fn check(case: usize, bytes: &[u8]) {
        if std::panic::catch_unwind(|| read_all_ways(bytes)).is_err() {
            panic!(
                "case {case}: a reader panicked on {:?}",
                String::from_utf8_lossy(bytes)
            );
        }
    }

    #[test]
    fn random_bytes() {
        let mut rng = Rng(0x2545_F491_4F6C_DD1D);
        for case in 0..128 {
            let len = below(&mut rng, 600);
            let bytes: Vec<u8> = (0..len).map(|_| below(&mut rng, 256) as u8).collect();
            check(case, &bytes);
        }
    }

    #[test]
    fn mutated_valid_files() {
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        let seeds = seeds();
        for case in 0..256 {
            let mut b = seeds[case % seeds.len()].clone();
            for _ in 0..1 + below(&mut rng, 7) {
                if b.is_empty() {
                    break;
                }
                let i = below(&mut rng, b.len());
                let byte = below(&mut rng, 256) as u8;
                match below(&mut rng, 4) {
                    0 => b[i] = byte,
                    1 => b.insert(i, byte),
                    2 => {
                        b.remove(i);
                    }
                    _ => b[i] = b"0123456789-. \n/e"[usize::from(byte) % 16],
                }
            }
            if rng.next() < 0.5 && !b.is_empty() {
                let n = below(&mut rng, b.len());
                b.truncate(n);
            }
            check(case, &b);
        }
    }
}

#[test]
fn binary_garbage_is_an_error_for_every_extension() {
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    let garbage: Vec<u8> = (0..1000)
        .map(|_| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 56) as u8
        })
        .collect();
    let dir = TempDir::new("garbage");
    for ext in ["obj", "off", "ply", "stl", "gltf", "glb", "bin"] {
        let p = dir.file(&format!("g.{ext}"), &garbage);
        let e = read_mesh(&p).unwrap_err();
        assert!(msg(&e).contains(&format!("g.{ext}")), "{ext}: {e}");
    }
    let e = read_str("hello world\n", "t.obj").unwrap_err();
    assert!(matches!(e, ReadError::Syntax { .. }), "{e:?}");
}

#[test]
fn a_skeleton_without_weights_skips_the_skin_lines_unread() {
    let skeleton = "joints a 0 0 0\njoints b 0 1 0\nroot a\nhier a b\n";
    let d = TempDir::new("skeleton-only");
    // A skin line naming an unknown joint: an error for the full reader,
    // skipped by the skeleton reader, which finds the same skeleton.
    let with_skin = d.file(
        "r.txt",
        format!("skin 0 a 1\n{skeleton}skin 1 zed 1\n").as_bytes(),
    );
    assert!(rignet::read_skeleton(&with_skin, None).is_err());
    let rig = read_skeleton_without_weights(&with_skin).unwrap();
    let want = rignet::parse_rig_text(skeleton, None).unwrap();
    assert_eq!(rig, want);
    assert!(rig.weights().is_none());
    // Errors still name the file's own line.
    let bad = d.file(
        "bad.txt",
        format!("skin 0 a 1\n{skeleton}hier a zed\n").as_bytes(),
    );
    let e = read_skeleton_without_weights(&bad).unwrap_err().to_string();
    assert!(e.contains("line 6"), "{e}");
}
