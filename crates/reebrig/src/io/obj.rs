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
use super::{Ctx, Element, Place, ReadError, check_finite, push_fan};
use crate::mesh::RawMesh;
use std::path::Path;

/// Reads OBJ bytes; `name` is used in error messages.
///
/// # Errors
/// A [`ReadError`] with the line at fault.
pub fn read(bytes: &[u8], name: &Path) -> Result<RawMesh, ReadError> {
    let ctx = Ctx { path: name };
    let mut obj = Reader::default();
    let mut lines = Lines::new(bytes, 0, 0);
    while let Some(line) = lines.next_line() {
        let mut toks = Tokens::new(line);
        let Some(kw) = toks.next() else { continue };
        match kw {
            b"v" => obj.vertex(&ctx, lines.line, toks)?,
            b"f" | b"fo" => obj.face(&ctx, lines.line, toks)?,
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
    obj.finish(&ctx)
}

/// The mesh read so far.
#[derive(Default)]
struct Reader {
    positions: Vec<[f64; 3]>,
    faces: Vec<[u32; 3]>,
    non_tri: usize,
    /// The corners of the face being read (a buffer kept across faces).
    corners: Vec<u32>,
    /// (line, face, index as written, resolved 0-based) of positive indices
    /// that point past the vertices read so far: checked at the end.
    forward: Vec<(u64, u64, i64, u64)>,
    face_no: u64,
}

impl Reader {
    /// Reads the coordinates of a `v` line (after its keyword).
    #[inline]
    fn vertex(&mut self, ctx: &Ctx, line: u64, mut toks: Tokens) -> Result<(), ReadError> {
        let vno = self.positions.len() as u64;
        let place = || Place::line(line).with(Element::Vertex(vno));
        let mut p = [0.0f64; 3];
        for (k, c) in p.iter_mut().enumerate() {
            let Some(t) = toks.next() else {
                return Err(ctx.syntax(
                    place(),
                    format!("`v` line has {k} coordinate(s), needs 3 (x y z)"),
                ));
            };
            *c = parse_f64(t)
                .ok_or_else(|| ctx.syntax(place(), format!("`{}` is not a number", show(t))))?;
        }
        check_finite(ctx, p, place)?;
        if self.positions.len() >= u32::MAX as usize {
            return Err(ReadError::TooManyVertices {
                path: ctx.path(),
                place: Place::line(line),
            });
        }
        self.positions.push(p);
        Ok(())
    }

    /// Reads the corners of an `f` line (after its keyword) and appends its
    /// fan triangulation.
    #[inline]
    fn face(&mut self, ctx: &Ctx, line: u64, toks: Tokens) -> Result<(), ReadError> {
        self.corners.clear();
        for t in toks {
            let c = self.corner(ctx, line, t)?;
            self.corners.push(c);
        }
        if self.corners.len() < 3 {
            return Err(ctx.too_few(
                Place::line(line).with(Element::Face(self.face_no)),
                self.corners.len() as u64,
            ));
        }
        if self.corners.len() > 3 {
            self.non_tri += 1;
        }
        push_fan(&mut self.faces, &self.corners);
        self.face_no += 1;
        Ok(())
    }

    /// The 0-based vertex of a corner `i`, `i/t`, `i/t/n` or `i//n`: a
    /// positive index is 1-based (one past the vertices read so far is
    /// remembered for the final check), a negative one counts back from the
    /// last vertex read.
    #[inline]
    fn corner(&mut self, ctx: &Ctx, line: u64, t: &[u8]) -> Result<u32, ReadError> {
        let nv = self.positions.len() as u64;
        let face_no = self.face_no;
        let head = match memchr::memchr(b'/', t) {
            Some(i) => &t[..i],
            None => t,
        };
        let place = || Place::line(line).with(Element::Face(face_no));
        let idx = parse_i64(head).ok_or_else(|| {
            ctx.syntax(
                place(),
                format!("corner `{}` does not start with a vertex index", show(t)),
            )
        })?;
        let resolved: u64 = if idx > 0 {
            let r = (idx - 1) as u64;
            if r >= nv {
                self.forward.push((line, face_no, idx, r));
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
        Ok(resolved as u32)
    }

    /// Checks what can only be checked at the end (at least one vertex, the
    /// forward references in range) and returns the mesh.
    fn finish(self, ctx: &Ctx) -> Result<RawMesh, ReadError> {
        if self.positions.is_empty() {
            return Err(ctx.syntax(
                Place::default(),
                "no vertex (`v` line) in the file: it is not an OBJ mesh",
            ));
        }
        let nv = self.positions.len() as u64;
        if let Some(&(line, face, idx, _)) = self.forward.iter().find(|f| f.3 >= nv) {
            return Err(ctx.out_of_range(Place::line(line).with(Element::Face(face)), idx, nv, ""));
        }
        Ok(RawMesh {
            positions: self.positions,
            faces: self.faces,
            non_triangle_faces: self.non_tri,
        })
    }
}
