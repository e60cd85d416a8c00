//! Wavefront OBJ reader (own streaming parser).
//!
//! Why not `tobj`: it measured 2.5 s for a 1M-vertex OBJ (0.4M vertices/s,
//! the goal is 5M), its errors carry no line numbers, and merging its
//! per-object models while keeping the file's vertex order takes a second
//! pass. This parser makes one pass over the bytes in memory.
//!
//! Read: `v x y z [w | r g b]` (the first three numbers), `f` lines with
//! corners `i`, `i/t`, `i/t/n`, `i//n`; positive indices are 1-based,
//! negative ones relative to the vertices read so far (`-1` is the last).
//! Polygons are fan-triangulated from their first corner. Ignored:
//! comments, `vt`, `vn`, `vp`, `l`, `p`, `g`, `o`, `s`, `usemtl`, `mtllib`
//! and any other keyword. All objects and groups are merged into one mesh,
//! vertices in file order (one per `v` line). A face may refer to a vertex
//! defined further down (tolerated, checked at the end). Line
//! continuation with `\` is not read.
//!
//! Errors: a file without any `v` line, a line keyword with binary bytes
//! (a binary file taken for OBJ), a `v` line with fewer than 3 numbers or a non-number, NaN or
//! infinite coordinates, index 0, an index beyond the vertices (negative
//! ones: beyond the start), a face with fewer than 3 corners: each names
//! the line and the vertex or face number (0-based).

use super::text::{Lines, Tokens, parse_f64, parse_i64, show};
use super::{Ctx, Element, Place, ReadError, check_finite};
use crate::mesh::RawMesh;
use std::path::Path;

/// Reads OBJ bytes; `name` is used in error messages.
///
/// # Errors
/// A [`ReadError`] with the line at fault.
pub fn read(bytes: &[u8], name: &Path) -> Result<RawMesh, ReadError> {
    let ctx = Ctx { path: name };
    let mut positions: Vec<[f64; 3]> = Vec::new();
    let mut faces: Vec<[u32; 3]> = Vec::new();
    let mut non_tri = 0usize;
    let mut corners: Vec<u32> = Vec::with_capacity(8);
    // (line, face, index as written, resolved 0-based) of positive indices
    // that point past the vertices read so far: checked at the end.
    let mut forward: Vec<(u64, u64, i64, u64)> = Vec::new();
    let mut face_no: u64 = 0;
    let mut lines = Lines::new(bytes, 0, 0);
    while let Some(line) = lines.next_line() {
        let mut toks = Tokens::new(line);
        let Some(kw) = toks.next() else { continue };
        match kw {
            b"v" => {
                let vno = positions.len() as u64;
                let mut p = [0.0f64; 3];
                for (k, c) in p.iter_mut().enumerate() {
                    let Some(t) = toks.next() else {
                        return Err(ctx.syntax(
                            Place::line(lines.line).with(Element::Vertex(vno)),
                            format!("`v` line has {k} coordinate(s), needs 3 (x y z)"),
                        ));
                    };
                    *c = parse_f64(t).ok_or_else(|| {
                        ctx.syntax(
                            Place::line(lines.line).with(Element::Vertex(vno)),
                            format!("`{}` is not a number", show(t)),
                        )
                    })?;
                }
                check_finite(&ctx, p, || {
                    Place::line(lines.line).with(Element::Vertex(vno))
                })?;
                if positions.len() >= u32::MAX as usize {
                    return Err(ReadError::TooManyVertices {
                        path: ctx.path(),
                        place: Place::line(lines.line),
                    });
                }
                positions.push(p);
            }
            b"f" | b"fo" => {
                corners.clear();
                let nv = positions.len() as u64;
                for t in toks {
                    let head = match memchr::memchr(b'/', t) {
                        Some(i) => &t[..i],
                        None => t,
                    };
                    let place = || Place::line(lines.line).with(Element::Face(face_no));
                    let idx = parse_i64(head).ok_or_else(|| {
                        ctx.syntax(
                            place(),
                            format!("corner `{}` does not start with a vertex index", show(t)),
                        )
                    })?;
                    let resolved: u64 = if idx > 0 {
                        let r = (idx - 1) as u64;
                        if r >= nv {
                            forward.push((lines.line, face_no, idx, r));
                        }
                        r
                    } else if idx < 0 {
                        let back = idx.unsigned_abs();
                        if back > nv {
                            return Err(ctx.out_of_range(
                                place(),
                                idx,
                                nv,
                                " read so far: a negative index counts back from the last vertex read",
                            ));
                        }
                        nv - back
                    } else {
                        return Err(ctx.syntax(
                            place(),
                            "vertex index 0: OBJ indices start at 1 (or -1 for the last vertex)",
                        ));
                    };
                    if resolved >= u32::MAX as u64 {
                        return Err(ctx.out_of_range(place(), idx, nv, ""));
                    }
                    corners.push(resolved as u32);
                }
                if corners.len() < 3 {
                    return Err(ctx.too_few(
                        Place::line(lines.line).with(Element::Face(face_no)),
                        corners.len() as u64,
                    ));
                }
                if corners.len() > 3 {
                    non_tri += 1;
                }
                let c0 = corners[0];
                for w in corners[1..].windows(2) {
                    faces.push([c0, w[0], w[1]]);
                }
                face_no += 1;
            }
            _ => {
                if let Some(&bad) = kw.iter().find(|b| !b.is_ascii_graphic()) {
                    return Err(ctx.syntax(
                        Place::line(lines.line),
                        format!("byte 0x{bad:02x} in a line keyword: binary data, not OBJ text"),
                    ));
                }
            }
        }
    }
    if positions.is_empty() {
        return Err(ctx.syntax(
            Place::default(),
            "no vertex (`v` line) in the file: it is not an OBJ mesh",
        ));
    }
    let nv = positions.len() as u64;
    if let Some(&(line, face, idx, _)) = forward.iter().find(|f| f.3 >= nv) {
        return Err(ctx.out_of_range(Place::line(line).with(Element::Face(face)), idx, nv, ""));
    }
    Ok(RawMesh {
        positions,
        faces,
        non_triangle_faces: non_tri,
    })
}
