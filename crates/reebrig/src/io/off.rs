//! OFF reader (Object File Format, Geomview), own code: no crate reads it.
//!
//! Read: an optional keyword line `[ST][C][N][4][n]OFF` (`OFF`, `COFF`,
//! `NOFF`, `CNOFF`, `STOFF`, `4OFF`, `nOFF` followed by the dimension), the
//! counts `#vertices #faces [#edges]` (on the keyword line or the next
//! significant line), one vertex per line (the first three numbers are the
//! position; normals, colours, texture coordinates after them are ignored),
//! one face per line `n i_1 ... i_n [colour]` (0-based indices, polygons
//! fan-triangulated). `#` starts a comment anywhere; blank lines are
//! skipped. Binary OFF (`OFF BINARY`) is not read.
//!
//! Errors name the line and the vertex or face (0-based). Counts beyond
//! what the rest of the file could hold are refused before any allocation
//! (a vertex line needs at least 6 bytes with its line end, a face line 8).

use super::text::{Lines, Tokens, is_blank, parse_f64, parse_i64, show, strip_comment};
use super::{Ctx, Element, Place, ReadError, check_finite, push_fan};
use crate::mesh::RawMesh;
use std::path::Path;

/// True for `OFF`, `COFF`, `NOFF`, `CNOFF`, `STOFF`, `4OFF`, `nOFF`, ... .
pub(crate) fn is_off_keyword(t: &[u8]) -> bool {
    let Some(prefix) = t.strip_suffix(b"OFF") else {
        return false;
    };
    let prefix = prefix.strip_prefix(b"ST").unwrap_or(prefix);
    let mut rest = prefix;
    for c in [b'C', b'N', b'4', b'n'] {
        if rest.first() == Some(&c) {
            rest = &rest[1..];
        }
    }
    rest.is_empty()
}

/// The lines of an OFF file that hold something besides a comment.
struct Significant<'a> {
    lines: Lines<'a>,
}

impl<'a> Significant<'a> {
    /// Next line that has something before its comment.
    fn next(&mut self) -> Option<&'a [u8]> {
        loop {
            let l = strip_comment(self.lines.next_line()?);
            if !is_blank(l) {
                return Some(l);
            }
        }
    }
}

/// What the header announces: the counts and the line they end on, and the
/// numbers on a vertex line (for the error messages).
struct Header {
    vertices: u64,
    faces: u64,
    count_line: u64,
    coords: usize,
}

/// Reads OFF bytes; `name` is used in error messages.
///
/// # Errors
/// A [`ReadError`] with the line at fault.
pub fn read(bytes: &[u8], name: &Path) -> Result<RawMesh, ReadError> {
    let ctx = Ctx { path: name };
    let body = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let mut sig = Significant {
        lines: Lines::new(body, 0, 0),
    };
    let header = read_header(&ctx, &mut sig)?;
    let positions = read_vertices(&ctx, &mut sig, &header)?;
    let (faces, non_tri) = read_faces(&ctx, &mut sig, &header)?;
    Ok(RawMesh {
        positions,
        faces,
        non_triangle_faces: non_tri,
    })
}

/// Reads the keyword (if any), the `nOFF` dimension and the counts, and
/// checks them: non-negative, within what the file could hold.
fn read_header(ctx: &Ctx, sig: &mut Significant) -> Result<Header, ReadError> {
    let Some(first) = sig.next() else {
        return Err(ReadError::Empty { path: ctx.path() });
    };
    let mut toks = Tokens::new(first);
    let mut counts: Vec<i64> = Vec::new();
    let mut coords = 3usize;
    let t0 = toks.next().unwrap_or_default();
    if is_off_keyword(t0) {
        let kw = t0;
        if kw.contains(&b'4') {
            coords = 4;
        }
        let mut rest: Vec<&[u8]> = toks.collect();
        if kw.contains(&b'n') {
            let dim = read_dimension(ctx, sig, &mut rest)?;
            coords = dim + usize::from(kw.contains(&b'4'));
        }
        if rest.first() == Some(&&b"BINARY"[..]) {
            return Err(ctx.unsupported(
                Place::line(sig.lines.line),
                "binary OFF is not read; convert it to ascii OFF or PLY",
            ));
        }
        push_counts(ctx, sig.lines.line, rest, &mut counts, |t| {
            format!("count `{}` is not an integer", show(t))
        })?;
    } else {
        // No keyword: the first line must be the counts.
        push_counts(ctx, sig.lines.line, Tokens::new(first), &mut counts, |t| {
            format!(
                "expected the OFF keyword or the counts line, found `{}`",
                show(t)
            )
        })?;
    }
    while counts.len() < 2 {
        let l = sig.next().ok_or_else(|| {
            ctx.truncated(
                Place::line(sig.lines.line),
                "the counts line `#vertices #faces #edges`",
            )
        })?;
        push_counts(ctx, sig.lines.line, Tokens::new(l), &mut counts, |t| {
            format!("count `{}` is not an integer", show(t))
        })?;
    }
    let count_line = sig.lines.line;
    let (nv, nf) = (counts[0], counts[1]);
    if nv < 0 || nf < 0 {
        return Err(ctx.syntax(
            Place::line(count_line),
            format!("negative count ({nv} vertices, {nf} faces)"),
        ));
    }
    Ok(Header {
        vertices: nv as u64,
        faces: nf as u64,
        count_line,
        coords,
    })
}

/// The dimension of `nOFF`, the first of `rest` or of the next significant
/// line (whose other tokens become `rest`); 3 to 64.
fn read_dimension<'a>(
    ctx: &Ctx,
    sig: &mut Significant<'a>,
    rest: &mut Vec<&'a [u8]>,
) -> Result<usize, ReadError> {
    if rest.is_empty() {
        let l = sig
            .next()
            .ok_or_else(|| ctx.truncated(Place::line(sig.lines.line), "the dimension of nOFF"))?;
        *rest = Tokens::new(l).collect();
    }
    let dim_tok = rest.remove(0);
    let dim = parse_i64(dim_tok).ok_or_else(|| {
        ctx.syntax(
            Place::line(sig.lines.line),
            format!("nOFF dimension `{}` is not an integer", show(dim_tok)),
        )
    })?;
    if !(3..=64).contains(&dim) {
        return Err(ctx.unsupported(
            Place::line(sig.lines.line),
            format!("nOFF of dimension {dim}: reebrig reads 3-D meshes only"),
        ));
    }
    Ok(dim as usize)
}

/// Parses the tokens as integer counts onto `counts`; `message` says what
/// is wrong with a token that is not one.
fn push_counts<'a>(
    ctx: &Ctx,
    line: u64,
    tokens: impl IntoIterator<Item = &'a [u8]>,
    counts: &mut Vec<i64>,
    message: impl Fn(&[u8]) -> String,
) -> Result<(), ReadError> {
    for t in tokens {
        counts.push(parse_i64(t).ok_or_else(|| ctx.syntax(Place::line(line), message(t)))?);
    }
    Ok(())
}

/// Reads the announced vertex lines: the first three numbers of each, which
/// must be finite.
fn read_vertices(ctx: &Ctx, sig: &mut Significant, h: &Header) -> Result<Vec<[f64; 3]>, ReadError> {
    let (nv, count_line) = (h.vertices, h.count_line);
    let cap = ctx.capacity(
        Place::line(count_line),
        nv,
        "vertices",
        sig.lines.remaining(),
        5,
    )?;
    if nv > u32::MAX as u64 {
        return Err(ReadError::TooManyVertices {
            path: ctx.path(),
            place: Place::line(count_line),
        });
    }
    let mut positions: Vec<[f64; 3]> = Vec::with_capacity(cap);
    for v in 0..nv {
        let Some(l) = sig.next() else {
            return Err(ctx.truncated(
                Place::line(sig.lines.line).with(Element::Vertex(v)),
                format!("{nv} vertices announced on line {count_line}, {v} found"),
            ));
        };
        let place = || Place::line(sig.lines.line).with(Element::Vertex(v));
        let mut toks = Tokens::new(l);
        let mut p = [0.0f64; 3];
        for (k, c) in p.iter_mut().enumerate() {
            let t = toks.next().ok_or_else(|| {
                ctx.syntax(
                    place(),
                    format!("vertex line has {k} number(s), needs {}", h.coords),
                )
            })?;
            *c = parse_f64(t)
                .ok_or_else(|| ctx.syntax(place(), format!("`{}` is not a number", show(t))))?;
        }
        check_finite(ctx, p, place)?;
        positions.push(p);
    }
    Ok(positions)
}

/// Reads the announced face lines, fan-triangulating polygons; returns the
/// triangles and how many faces were not triangles.
fn read_faces(
    ctx: &Ctx,
    sig: &mut Significant,
    h: &Header,
) -> Result<(Vec<[u32; 3]>, usize), ReadError> {
    let (nv, nf, count_line) = (h.vertices, h.faces, h.count_line);
    let cap = ctx.capacity(
        Place::line(count_line),
        nf,
        "faces",
        sig.lines.remaining(),
        7,
    )?;
    let mut faces: Vec<[u32; 3]> = Vec::with_capacity(cap);
    let mut non_tri = 0usize;
    let mut corners: Vec<u32> = Vec::with_capacity(8);
    for f in 0..nf {
        let Some(l) = sig.next() else {
            return Err(ctx.truncated(
                Place::line(sig.lines.line).with(Element::Face(f)),
                format!("{nf} faces announced on line {count_line}, {f} found"),
            ));
        };
        let place = || Place::line(sig.lines.line).with(Element::Face(f));
        let mut toks = Tokens::new(l);
        let t = toks.next().unwrap_or_default();
        let n = parse_i64(t).ok_or_else(|| {
            ctx.syntax(
                place(),
                format!("corner count `{}` is not an integer", show(t)),
            )
        })?;
        if n < 3 {
            return Err(ctx.too_few(place(), n.max(0) as u64));
        }
        corners.clear();
        for k in 0..n {
            let t = toks.next().ok_or_else(|| {
                ctx.syntax(place(), format!("face announces {n} corners, has {k}"))
            })?;
            let i = parse_i64(t).ok_or_else(|| {
                ctx.syntax(place(), format!("index `{}` is not an integer", show(t)))
            })?;
            if i < 0 || i as u64 >= nv {
                return Err(ctx.out_of_range(place(), i, nv, ", indices start at 0"));
            }
            corners.push(i as u32);
        }
        if n > 3 {
            non_tri += 1;
        }
        push_fan(&mut faces, &corners);
    }
    Ok((faces, non_tri))
}
