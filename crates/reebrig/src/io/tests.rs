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
    let e = read_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "a.obj").unwrap_err();
    assert!(
        matches!(
            e,
            ReadError::IndexOutOfRange {
                index: 4,
                vertices: 3,
                place: Place {
                    line: Some(4),
                    element: Some(Element::Face(0)),
                    ..
                },
                ..
            }
        ),
        "{e:?}"
    );
    assert!(
        msg(&e).starts_with("a.obj: line 4, face 0: vertex index 4 out of range"),
        "{}",
        msg(&e)
    );

    let e = read_str("v 0 0 0\nv 1 0 0\nf 1 2 -3\n", "a.obj").unwrap_err();
    assert!(
        matches!(
            e,
            ReadError::IndexOutOfRange {
                index: -3,
                vertices: 2,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(msg(&e).contains("line 3"));

    let e = read_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "a.obj").unwrap_err();
    assert!(
        matches!(
            e,
            ReadError::Syntax {
                place: Place { line: Some(4), .. },
                ..
            }
        ),
        "{e:?}"
    );

    let e = read_str("v 0 0 0\nv 1 nan 0\n", "a.obj").unwrap_err();
    assert!(
        matches!(
            e,
            ReadError::NonFinite {
                place: Place {
                    line: Some(2),
                    element: Some(Element::Vertex(1)),
                    ..
                },
                ..
            }
        ),
        "{e:?}"
    );
    let e = read_str("v 0 0 0\nv 1 0 -inf\n", "a.obj").unwrap_err();
    assert!(
        matches!(e, ReadError::NonFinite { value, .. } if value == f64::NEG_INFINITY),
        "{e:?}"
    );

    let e = read_str("v 0 0 0\nv 1 0 0\nf 1 2\n", "a.obj").unwrap_err();
    assert!(
        matches!(
            e,
            ReadError::TooFewCorners {
                corners: 2,
                place: Place { line: Some(3), .. },
                ..
            }
        ),
        "{e:?}"
    );

    // Truncated in the middle of a line.
    let e = read_str("v 0 0 0\nv 1 0", "a.obj").unwrap_err();
    assert!(
        matches!(
            e,
            ReadError::Syntax {
                place: Place { line: Some(2), .. },
                ..
            }
        ),
        "{e:?}"
    );
    let e = read_str("v 0 0 0\nv 1 x 0\n", "a.obj").unwrap_err();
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
    let e = read_str("OFF\n3 1 0\n0 0 0\n1 0 0\n", "t.off").unwrap_err();
    assert!(
        matches!(
            e,
            ReadError::Truncated {
                place: Place {
                    element: Some(Element::Vertex(2)),
                    ..
                },
                ..
            }
        ),
        "{e:?}"
    );
    let e = read_str("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "t.off").unwrap_err();
    assert!(
        matches!(
            e,
            ReadError::Truncated {
                place: Place {
                    element: Some(Element::Face(1)),
                    ..
                },
                ..
            }
        ),
        "{e:?}"
    );
    let e = read_str("OFF\n1000000000000 1 0\n0 0 0\n", "t.off").unwrap_err();
    assert!(
        matches!(
            e,
            ReadError::TooLarge {
                claimed: 1_000_000_000_000,
                place: Place { line: Some(2), .. },
                ..
            }
        ),
        "{e:?}"
    );
    let e = read_str(
        "OFF\n3 1000000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
        "t.off",
    )
    .unwrap_err();
    assert!(matches!(e, ReadError::TooLarge { .. }), "{e:?}");
    let e = read_str("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", "t.off").unwrap_err();
    assert!(
        matches!(
            e,
            ReadError::IndexOutOfRange {
                index: 3,
                vertices: 3,
                place: Place {
                    line: Some(6),
                    element: Some(Element::Face(0)),
                    ..
                },
                ..
            }
        ),
        "{e:?}"
    );
    let e = read_str("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n", "t.off").unwrap_err();
    assert!(
        matches!(e, ReadError::IndexOutOfRange { index: -1, .. }),
        "{e:?}"
    );
    let e = read_str("OFF\n3 1 0\n0 0 0\n1 NaN 0\n0 1 0\n3 0 1 2\n", "t.off").unwrap_err();
    assert!(
        matches!(
            e,
            ReadError::NonFinite {
                place: Place {
                    line: Some(4),
                    element: Some(Element::Vertex(1)),
                    ..
                },
                ..
            }
        ),
        "{e:?}"
    );
    let e = read_str("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", "t.off").unwrap_err();
    assert!(
        matches!(e, ReadError::TooFewCorners { corners: 2, .. }),
        "{e:?}"
    );
    let e = read_str("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n", "t.off").unwrap_err();
    assert!(matches!(e, ReadError::Syntax { .. }), "{e:?}");
    let e = read_str("OFF BINARY\n", "t.off").unwrap_err();
    assert!(matches!(e, ReadError::Unsupported { .. }), "{e:?}");
    let e = read_str("OFF\n", "t.off").unwrap_err();
    assert!(matches!(e, ReadError::Truncated { .. }), "{e:?}");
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
