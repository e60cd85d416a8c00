//! STL reader, ascii and binary, own code.
//!
//! Why not `stl_io`: its `read_stl` welds vertices while reading (the soup
//! must reach the conditioning stage as it is, so that the weld is
//! reported), and its errors carry no byte offset or line. The format is
//! small enough to read here directly.
//!
//! STL has no shared vertices: every triangle gets 3 new vertices (vertex
//! `3t + k` is corner `k` of triangle `t`), in file order; normals and the
//! binary attribute word are ignored. Ascii facets with more than 3
//! vertices are fan-triangulated (their corners still get their own
//! vertices).
//!
//! Binary or ascii: a file whose size is exactly `84 + 50 n` (`n` the count
//! at byte 80) is binary, even when it starts with `solid` (many exporters
//! write that); otherwise a file starting with `solid` whose next line
//! starts with `facet` or `endsolid` is ascii; anything else is binary.
//!
//! Errors: binary by byte offset and face (triangle) index, ascii by line.

use super::text::{Lines, Tokens, parse_f64, show};
use super::{Ctx, Element, Place, ReadError, check_finite};
use crate::mesh::RawMesh;
use std::path::Path;

/// True when the text starts like an ascii STL (`solid` then `facet` or
/// `endsolid` as the first word of the next non-blank line).
pub(crate) fn looks_ascii(body: &[u8]) -> bool {
    if !body.starts_with(b"solid") {
        return false;
    }
    let head = &body[..body.len().min(4096)];
    let mut lines = Lines::new(head, 0, 0);
    lines.next_line();
    while let Some(l) = lines.next_line() {
        if let Some(t) = Tokens::new(l).next() {
            return t == b"facet" || t == b"endsolid";
        }
    }
    true
}

fn binary_size_matches(bytes: &[u8]) -> bool {
    bytes.len() >= 84 && {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
        84 + 50 * n == bytes.len() as u64
    }
}

/// Reads STL bytes (ascii or binary, told from the content); `name` is used
/// in error messages.
///
/// # Errors
/// A [`ReadError`] naming the byte offset (binary) or line (ascii).
pub fn read(bytes: &[u8], name: &Path) -> Result<RawMesh, ReadError> {
    let ctx = Ctx { path: name };
    let trimmed = {
        let s = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
        let start = s
            .iter()
            .position(|&b| !(super::text::is_space(b) || b == b'\n'))
            .unwrap_or(s.len());
        &s[start..]
    };
    if !binary_size_matches(bytes) && looks_ascii(trimmed) {
        read_ascii(bytes, &ctx)
    } else {
        read_binary(bytes, &ctx)
    }
}

fn read_binary(bytes: &[u8], ctx: &Ctx<'_>) -> Result<RawMesh, ReadError> {
    if bytes.len() < 84 {
        return Err(ctx.truncated(
            Place::byte(bytes.len() as u64),
            format!(
                "a binary STL starts with an 84-byte header, the file has {} bytes",
                bytes.len()
            ),
        ));
    }
    let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
    let data = &bytes[84..];
    let cap = ctx.capacity(Place::byte(80), n, "triangles", data.len(), 50)?;
    if 3 * n > u32::MAX as u64 {
        return Err(ReadError::TooManyVertices {
            path: ctx.path(),
            place: Place::byte(80),
        });
    }
    let mut positions = Vec::with_capacity(3 * cap);
    let mut faces = Vec::with_capacity(cap);
    let complete = (data.len() / 50).min(n as usize);
    for (t, rec) in data.chunks_exact(50).take(complete).enumerate() {
        for k in 0..3 {
            let o = 12 + 12 * k;
            let c = |j: usize| {
                let b = &rec[o + 4 * j..o + 4 * j + 4];
                f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64
            };
            let p = [c(0), c(1), c(2)];
            check_finite(ctx, p, || {
                Place::byte((84 + 50 * t + o) as u64).with(Element::Vertex((3 * t + k) as u64))
            })?;
            positions.push(p);
        }
        let v = 3 * t as u32;
        faces.push([v, v + 1, v + 2]);
    }
    if (complete as u64) < n {
        return Err(ctx.truncated(
            Place::byte((84 + 50 * complete) as u64).with(Element::Face(complete as u64)),
            format!("the header announces {n} triangles of 50 bytes, {complete} are complete"),
        ));
    }
    Ok(RawMesh {
        positions,
        faces,
        non_triangle_faces: 0,
    })
}

fn read_ascii(bytes: &[u8], ctx: &Ctx<'_>) -> Result<RawMesh, ReadError> {
    let mut positions: Vec<[f64; 3]> = Vec::new();
    let mut faces: Vec<[u32; 3]> = Vec::new();
    let mut non_tri = 0;
    let mut facet: Option<(u64, Vec<[f64; 3]>)> = None;
    let mut in_solid = false;
    let mut face_no = 0u64;
    let mut lines = Lines::new(bytes, 0, 0);
    while let Some(line) = lines.next_line() {
        let mut toks = Tokens::new(line);
        let Some(kw) = toks.next() else { continue };
        let at = Place::line(lines.line);
        match kw {
            b"solid" if !in_solid && facet.is_none() => in_solid = true,
            b"endsolid" if in_solid && facet.is_none() => in_solid = false,
            b"facet" if in_solid && facet.is_none() => {
                facet = Some((lines.line, Vec::with_capacity(3)))
            }
            b"outer" | b"endloop" if facet.is_some() => {}
            b"vertex" if facet.is_some() => {
                let mut p = [0.0; 3];
                for (k, c) in p.iter_mut().enumerate() {
                    let t = toks.next().ok_or_else(|| {
                        ctx.syntax(
                            at.with(Element::Face(face_no)),
                            format!("`vertex` has {k} coordinate(s), needs 3"),
                        )
                    })?;
                    *c = parse_f64(t).ok_or_else(|| {
                        ctx.syntax(
                            at.with(Element::Face(face_no)),
                            format!("`{}` is not a number", show(t)),
                        )
                    })?;
                }
                let vno = positions.len() as u64 + facet.as_ref().map_or(0, |f| f.1.len() as u64);
                check_finite(ctx, p, || at.with(Element::Vertex(vno)))?;
                if let Some((_, c)) = facet.as_mut() {
                    c.push(p);
                }
            }
            b"endfacet" if facet.is_some() => {
                let (_, corners) = facet.take().unwrap_or_default();
                if corners.len() < 3 {
                    return Err(ctx.too_few(at.with(Element::Face(face_no)), corners.len() as u64));
                }
                if positions.len() + corners.len() > u32::MAX as usize {
                    return Err(ReadError::TooManyVertices {
                        path: ctx.path(),
                        place: at,
                    });
                }
                if corners.len() > 3 {
                    non_tri += 1;
                }
                let base = positions.len() as u32;
                for k in 1..corners.len() as u32 - 1 {
                    faces.push([base, base + k, base + k + 1]);
                }
                positions.extend_from_slice(&corners);
                face_no += 1;
            }
            _ => {
                return Err(ctx.syntax(
                    at,
                    format!(
                        "unexpected `{}` in ascii STL ({})",
                        show(kw),
                        if facet.is_some() {
                            "inside a facet: expected outer loop, vertex, endloop or endfacet"
                        } else if in_solid {
                            "expected facet or endsolid"
                        } else {
                            "expected solid"
                        }
                    ),
                ));
            }
        }
    }
    if let Some((start, _)) = facet {
        return Err(ctx.truncated(
            Place::line(lines.line).with(Element::Face(face_no)),
            format!("the facet opened on line {start} is not closed"),
        ));
    }
    if in_solid {
        return Err(ctx.truncated(Place::line(lines.line), "`endsolid` missing"));
    }
    Ok(RawMesh {
        positions,
        faces,
        non_triangle_faces: non_tri,
    })
}
