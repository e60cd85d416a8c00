//! PLY reader (Stanford polygon format): ascii, binary little endian and
//! binary big endian, own code.
//!
//! Why not `ply-rs-bw`: with typed `PropertyAccess` structs it reads about
//! 2M binary vertices/s (0.45 s for 1M), ten times under the 20M goal, its
//! generic element is 5x slower still, and it reserves memory from the
//! header's counts. This reader walks the bytes in place with one fixed
//! stride per element when the element has no list property.
//!
//! Read: the `vertex` element's `x`, `y`, `z` (any scalar type: `char`,
//! `uchar`, `short`, `ushort`, `int`, `uint`, `float`, `double` and their
//! `int8`..`float64` spellings), the `face` element's list `vertex_indices`
//! (or `vertex_index`) with any count and index types (polygons
//! fan-triangulated). All other properties and elements (normals, colours,
//! `edge`, `material`, ...) are skipped, whatever their position in the
//! file. Data after the last element is ignored.
//!
//! Errors: header lines by line number; binary data by byte offset, ascii
//! data by line, both with the vertex or face index. An element count that
//! the remaining bytes could not hold is refused before any allocation; a
//! list longer than the bytes left is reported as truncated.

use super::text::{Lines, Tokens, parse_f64, parse_i64, show};
use super::{Ctx, Element, Place, ReadError, check_finite, push_fan};
use crate::mesh::RawMesh;
use std::path::Path;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Ty {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Ty {
    fn parse(t: &[u8]) -> Option<Ty> {
        Some(match t {
            b"char" | b"int8" => Ty::I8,
            b"uchar" | b"uint8" => Ty::U8,
            b"short" | b"int16" => Ty::I16,
            b"ushort" | b"uint16" => Ty::U16,
            b"int" | b"int32" => Ty::I32,
            b"uint" | b"uint32" => Ty::U32,
            b"float" | b"float32" => Ty::F32,
            b"double" | b"float64" => Ty::F64,
            _ => return None,
        })
    }
    fn size(self) -> usize {
        match self {
            Ty::I8 | Ty::U8 => 1,
            Ty::I16 | Ty::U16 => 2,
            Ty::I32 | Ty::U32 | Ty::F32 => 4,
            Ty::F64 => 8,
        }
    }
    fn is_float(self) -> bool {
        matches!(self, Ty::F32 | Ty::F64)
    }
    /// Reads a value; `b` holds at least `size()` bytes.
    #[inline(always)]
    fn get(self, b: &[u8], big: bool) -> f64 {
        macro_rules! rd {
            ($t:ty, $n:expr) => {{
                let mut a = [0u8; $n];
                a.copy_from_slice(&b[..$n]);
                (if big {
                    <$t>::from_be_bytes(a)
                } else {
                    <$t>::from_le_bytes(a)
                }) as f64
            }};
        }
        match self {
            Ty::I8 => b[0] as i8 as f64,
            Ty::U8 => b[0] as f64,
            Ty::I16 => rd!(i16, 2),
            Ty::U16 => rd!(u16, 2),
            Ty::I32 => rd!(i32, 4),
            Ty::U32 => rd!(u32, 4),
            Ty::F32 => rd!(f32, 4),
            Ty::F64 => rd!(f64, 8),
        }
    }
}

#[derive(Clone, Debug)]
enum Prop {
    Scalar { ty: Ty, name: Vec<u8> },
    List { count: Ty, item: Ty, name: Vec<u8> },
}

impl Prop {
    fn name(&self) -> &[u8] {
        match self {
            Prop::Scalar { name, .. } | Prop::List { name, .. } => name,
        }
    }
}

#[derive(Clone, Debug)]
struct ElementDef {
    name: Vec<u8>,
    count: u64,
    line: u64,
    props: Vec<Prop>,
}

impl ElementDef {
    /// Record size when every property is a scalar.
    fn fixed_size(&self) -> Option<usize> {
        self.props.iter().try_fold(0usize, |acc, p| match p {
            Prop::Scalar { ty, .. } => Some(acc + ty.size()),
            Prop::List { .. } => None,
        })
    }
    /// Smallest possible record size in bytes (binary: lists empty; ascii:
    /// one digit and a separator per value).
    fn min_size(&self, ascii: bool) -> usize {
        self.props
            .iter()
            .map(|p| match (p, ascii) {
                (_, true) => 2,
                (Prop::Scalar { ty, .. }, false) => ty.size(),
                (Prop::List { count, .. }, false) => count.size(),
            })
            .sum()
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Encoding {
    Ascii,
    Le,
    Be,
}

struct Header {
    encoding: Encoding,
    elements: Vec<ElementDef>,
    /// Byte offset of the data.
    body: usize,
    /// Number of the last header line.
    lines: u64,
}

fn parse_header(bytes: &[u8], ctx: &Ctx<'_>) -> Result<Header, ReadError> {
    let mut lines = Lines::new(bytes, 0, 0);
    let magic = lines.next_line().unwrap_or_default();
    if Tokens::new(magic).next() != Some(b"ply") {
        return Err(ctx.syntax(
            Place::line(1),
            "not a PLY file: the first line must be `ply`",
        ));
    }
    let mut encoding = None;
    let mut elements: Vec<ElementDef> = Vec::new();
    loop {
        let Some(line) = lines.next_line() else {
            return Err(ctx.truncated(
                Place::line(lines.line),
                "the header has no `end_header` line",
            ));
        };
        let at = Place::line(lines.line);
        let mut toks = Tokens::new(line);
        let Some(kw) = toks.next() else { continue };
        match kw {
            b"comment" | b"obj_info" => {}
            b"format" => {
                let f = toks.next().unwrap_or_default();
                encoding = Some(match f {
                    b"ascii" => Encoding::Ascii,
                    b"binary_little_endian" => Encoding::Le,
                    b"binary_big_endian" => Encoding::Be,
                    _ => {
                        return Err(ctx.unsupported(
                            at,
                            format!(
                                "unknown PLY format `{}` (known: ascii, binary_little_endian, binary_big_endian)",
                                show(f)
                            ),
                        ));
                    }
                });
            }
            b"element" => {
                let name = toks.next().unwrap_or_default().to_vec();
                let c = toks.next().unwrap_or_default();
                let count = parse_i64(c).filter(|&n| n >= 0).ok_or_else(|| {
                    ctx.syntax(
                        at,
                        format!("element count `{}` is not a non-negative integer", show(c)),
                    )
                })? as u64;
                elements.push(ElementDef {
                    name,
                    count,
                    line: lines.line,
                    props: Vec::new(),
                });
            }
            b"property" => {
                let Some(el) = elements.last_mut() else {
                    return Err(ctx.syntax(at, "`property` before any `element`"));
                };
                let t = toks.next().unwrap_or_default();
                let ty_of = |t: &[u8]| {
                    Ty::parse(t).ok_or_else(|| {
                        ctx.unsupported(
                            at,
                            format!(
                                "unknown PLY property type `{}` (known: char uchar short ushort int uint float double, int8..float64); re-export the file with standard types",
                                show(t)
                            ),
                        )
                    })
                };
                let prop = if t == b"list" {
                    let count = ty_of(toks.next().unwrap_or_default())?;
                    let item = ty_of(toks.next().unwrap_or_default())?;
                    if count.is_float() {
                        return Err(ctx.unsupported(at, "a list count of floating-point type"));
                    }
                    Prop::List {
                        count,
                        item,
                        name: toks.next().unwrap_or_default().to_vec(),
                    }
                } else {
                    Prop::Scalar {
                        ty: ty_of(t)?,
                        name: toks.next().unwrap_or_default().to_vec(),
                    }
                };
                el.props.push(prop);
            }
            b"end_header" => break,
            _ => {
                return Err(ctx.syntax(at, format!("unknown PLY header keyword `{}`", show(kw))));
            }
        }
    }
    let encoding = encoding
        .ok_or_else(|| ctx.syntax(Place::line(lines.line), "the header has no `format` line"))?;
    Ok(Header {
        encoding,
        elements,
        body: bytes.len() - lines.remaining(),
        lines: lines.line,
    })
}

/// What to do with each property of the vertex and face elements.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Role {
    Skip,
    Coord(usize),
    Indices,
}

/// Reads PLY bytes; `name` is used in error messages.
///
/// # Errors
/// A [`ReadError`] naming the header line, or the byte offset (binary) or
/// line (ascii) and the vertex or face at fault.
pub fn read(bytes: &[u8], name: &Path) -> Result<RawMesh, ReadError> {
    let ctx = Ctx { path: name };
    let h = parse_header(bytes, &ctx)?;
    let vi = h
        .elements
        .iter()
        .position(|e| e.name == b"vertex")
        .ok_or_else(|| ctx.syntax(Place::line(h.lines), "no `element vertex` in the header"))?;
    let ve = &h.elements[vi];
    let mut vroles = vec![Role::Skip; ve.props.len()];
    for (k, axis) in [b"x", b"y", b"z"].iter().enumerate() {
        let p = ve
            .props
            .iter()
            .position(|p| p.name() == &axis[..])
            .ok_or_else(|| {
                ctx.syntax(
                    Place::line(ve.line),
                    format!("element vertex has no property `{}`", axis[0] as char),
                )
            })?;
        if matches!(ve.props[p], Prop::List { .. }) {
            return Err(ctx.syntax(Place::line(ve.line), "vertex coordinate declared as a list"));
        }
        vroles[p] = Role::Coord(k);
    }
    let nv = ve.count;
    let fi = h.elements.iter().position(|e| e.name == b"face");
    let mut froles = Vec::new();
    if let Some(fi) = fi {
        let fe = &h.elements[fi];
        froles = vec![Role::Skip; fe.props.len()];
        let p = fe
            .props
            .iter()
            .position(|p| matches!(p, Prop::List { name, .. } if name == b"vertex_indices" || name == b"vertex_index"))
            .ok_or_else(|| ctx.syntax(Place::line(fe.line), "element face has no list property `vertex_indices`"))?;
        froles[p] = Role::Indices;
    }
    let mut out = Out {
        positions: Vec::new(),
        faces: Vec::new(),
        non_tri: 0,
        corners: Vec::with_capacity(8),
        nv,
    };
    let ascii = h.encoding == Encoding::Ascii;
    let mut src = Source {
        bytes,
        pos: h.body,
        lines: Lines::new(bytes, h.body, h.lines),
        toks: Tokens::new(&[]),
        big: h.encoding == Encoding::Be,
        ascii,
    };
    for (ei, e) in h.elements.iter().enumerate() {
        let remaining = bytes.len() - src.pos.min(bytes.len());
        let cap = ctx.capacity(
            Place::line(e.line),
            e.count,
            "records",
            remaining,
            e.min_size(ascii),
        )?;
        let kind = if ei == vi {
            if nv > u32::MAX as u64 {
                return Err(ReadError::TooManyVertices {
                    path: ctx.path(),
                    place: Place::line(e.line),
                });
            }
            out.positions.reserve_exact(cap);
            Kind::Vertex(&vroles)
        } else if Some(ei) == fi {
            out.faces.reserve(cap);
            Kind::Face(&froles)
        } else {
            Kind::Other
        };
        if e.props.is_empty() {
            continue;
        }
        if !ascii && let (Some(stride), Kind::Vertex(roles)) = (e.fixed_size(), kind) {
            read_fixed_vertices(&ctx, &mut src, e, stride, roles, &mut out)?;
            continue;
        }
        if !ascii
            && let Kind::Face(roles) = kind
            && read_binary_faces(&ctx, &mut src, e, roles, &mut out)?
        {
            continue;
        }
        for i in 0..e.count {
            read_record(&ctx, &mut src, e, i, kind, &mut out)?;
        }
    }
    Ok(RawMesh {
        positions: out.positions,
        faces: out.faces,
        non_triangle_faces: out.non_tri,
    })
}

#[derive(Clone, Copy)]
enum Kind<'r> {
    Vertex(&'r [Role]),
    Face(&'r [Role]),
    Other,
}

struct Out {
    positions: Vec<[f64; 3]>,
    faces: Vec<[u32; 3]>,
    non_tri: usize,
    corners: Vec<u32>,
    nv: u64,
}

/// The data cursor: a byte offset (binary) or a token stream (ascii).
struct Source<'a> {
    bytes: &'a [u8],
    pos: usize,
    lines: Lines<'a>,
    toks: Tokens<'a>,
    big: bool,
    ascii: bool,
}

impl<'a> Source<'a> {
    fn place(&self) -> Place {
        if self.ascii {
            Place::line(self.lines.line.max(1))
        } else {
            Place::byte(self.pos as u64)
        }
    }

    fn next_token(&mut self) -> Option<&'a [u8]> {
        loop {
            if let Some(t) = self.toks.next() {
                return Some(t);
            }
            let l = self.lines.next_line()?;
            self.toks = Tokens::new(l);
        }
    }

    /// Reads one value of type `ty`.
    #[inline]
    fn value(
        &mut self,
        ctx: &Ctx<'_>,
        ty: Ty,
        what: &str,
        el: Option<Element>,
    ) -> Result<f64, ReadError> {
        let with = |p: Place| match el {
            Some(e) => p.with(e),
            None => p,
        };
        if self.ascii {
            let Some(t) = self.next_token() else {
                return Err(ctx.truncated(with(self.place()), format!("{what} expected")));
            };
            return parse_f64(t).ok_or_else(|| {
                ctx.syntax(
                    with(self.place()),
                    format!("{what}: `{}` is not a number", show(t)),
                )
            });
        }
        let n = ty.size();
        let Some(b) = self.bytes.get(self.pos..self.pos + n) else {
            return Err(ctx.truncated(
                with(self.place()),
                format!(
                    "{what} ({n} bytes) expected, {} left",
                    self.bytes.len().saturating_sub(self.pos)
                ),
            ));
        };
        self.pos += n;
        Ok(ty.get(b, self.big))
    }
}

fn read_fixed_vertices(
    ctx: &Ctx<'_>,
    src: &mut Source<'_>,
    e: &ElementDef,
    stride: usize,
    roles: &[Role],
    out: &mut Out,
) -> Result<(), ReadError> {
    let mut offs = [(0usize, Ty::F32); 3];
    let mut off = 0;
    for (p, r) in e.props.iter().zip(roles) {
        if let (Prop::Scalar { ty, .. }, Role::Coord(k)) = (p, r) {
            offs[*k] = (off, *ty);
        }
        if let Prop::Scalar { ty, .. } = p {
            off += ty.size();
        }
    }
    let avail = (src.bytes.len() - src.pos) / stride;
    let n = (e.count as usize).min(avail);
    let data = &src.bytes[src.pos..src.pos + n * stride];
    let big = src.big;
    let same = offs.iter().all(|o| o.1 == offs[0].1);
    let o = [offs[0].0, offs[1].0, offs[2].0];
    let f32le = |b: &[u8]| f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64;
    let f64le = |b: &[u8]| f64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]);
    let any = |k: usize, b: &[u8]| offs[k].1.get(b, big);
    let start = src.pos;
    match (same && !big, offs[0].1) {
        (true, Ty::F32) => fill(ctx, data, stride, start, o, |_, b| f32le(b), out)?,
        (true, Ty::F64) => fill(ctx, data, stride, start, o, |_, b| f64le(b), out)?,
        _ => fill(ctx, data, stride, start, o, any, out)?,
    }
    src.pos += n * stride;
    if (n as u64) < e.count {
        return Err(ctx.truncated(
            Place::byte(src.pos as u64).with(Element::Vertex(n as u64)),
            format!("{} vertices announced, {n} complete", e.count),
        ));
    }
    Ok(())
}

/// Pushes the positions of `data`'s fixed-size records; `get(k, bytes)`
/// reads coordinate `k` at the start of `bytes`.
#[inline(always)]
fn fill(
    ctx: &Ctx<'_>,
    data: &[u8],
    stride: usize,
    start: usize,
    o: [usize; 3],
    get: impl Fn(usize, &[u8]) -> f64,
    out: &mut Out,
) -> Result<(), ReadError> {
    for (i, rec) in data.chunks_exact(stride).enumerate() {
        let p = [
            get(0, &rec[o[0]..]),
            get(1, &rec[o[1]..]),
            get(2, &rec[o[2]..]),
        ];
        if !(p[0].is_finite() && p[1].is_finite() && p[2].is_finite()) {
            check_finite(ctx, p, || {
                Place::byte((start + i * stride) as u64).with(Element::Vertex(i as u64))
            })?;
        }
        out.positions.push(p);
    }
    Ok(())
}

/// Binary faces whose only list is the index list: one tight loop. Returns
/// `false` (nothing read) for other layouts, left to [`read_record`].
fn read_binary_faces(
    ctx: &Ctx<'_>,
    src: &mut Source<'_>,
    e: &ElementDef,
    roles: &[Role],
    out: &mut Out,
) -> Result<bool, ReadError> {
    let (mut pre, mut post, mut list) = (0usize, 0usize, None);
    for (p, r) in e.props.iter().zip(roles) {
        match (p, r, list) {
            (Prop::Scalar { ty, .. }, _, None) => pre += ty.size(),
            (Prop::Scalar { ty, .. }, _, Some(_)) => post += ty.size(),
            (Prop::List { count, item, .. }, Role::Indices, None) if !item.is_float() => {
                list = Some((*count, *item))
            }
            _ => return Ok(false),
        }
    }
    let Some((cty, ity)) = list else {
        return Ok(false);
    };
    let (csize, isize) = (cty.size(), ity.size());
    let bytes = src.bytes;
    let big = src.big;
    let nv = out.nv;
    let nvf = nv as f64;
    let mut pos = src.pos;
    for f in 0..e.count {
        let at = |p: usize| Place::byte(p as u64).with(Element::Face(f));
        let Some(cb) = bytes.get(pos + pre..pos + pre + csize) else {
            return Err(ctx.truncated(
                at(pos),
                format!("{} faces announced, {f} complete", e.count),
            ));
        };
        let n = cty.get(cb, big) as i64;
        if n < 3 {
            return Err(ctx.too_few(at(pos), n.max(0) as u64));
        }
        let n = n as usize;
        let ib = pos + pre + csize;
        let end = n.checked_mul(isize).and_then(|x| x.checked_add(ib + post));
        let Some(end) = end.filter(|&x| x <= bytes.len()) else {
            return Err(ctx.truncated(
                at(pos),
                format!(
                    "a face of {n} corners, {} bytes left",
                    bytes.len() - ib.min(bytes.len())
                ),
            ));
        };
        // Out-of-range indices are remembered and reported after the face.
        let mut bad: Option<f64> = None;
        let mut idx = |k: usize| -> u32 {
            let v = ity.get(&bytes[ib + k * isize..], big);
            if !(v >= 0.0 && v < nvf) {
                bad = Some(v);
            }
            v as u32
        };
        if n == 3 {
            let t = [idx(0), idx(1), idx(2)];
            out.faces.push(t);
        } else {
            let c0 = idx(0);
            let mut prev = idx(1);
            for k in 2..n {
                let c = idx(k);
                out.faces.push([c0, prev, c]);
                prev = c;
            }
            out.non_tri += 1;
        }
        if let Some(v) = bad {
            return Err(ctx.out_of_range(at(pos), v as i64, nv, ", indices start at 0"));
        }
        pos = end;
    }
    src.pos = pos;
    Ok(true)
}

fn read_record(
    ctx: &Ctx<'_>,
    src: &mut Source<'_>,
    e: &ElementDef,
    i: u64,
    kind: Kind<'_>,
    out: &mut Out,
) -> Result<(), ReadError> {
    let (el, roles) = match kind {
        Kind::Vertex(r) => (Some(Element::Vertex(i)), Some(r)),
        Kind::Face(r) => (Some(Element::Face(i)), Some(r)),
        Kind::Other => (None, None),
    };
    let start = src.place();
    let at = |p: Place| match el {
        Some(e) => p.with(e),
        None => p,
    };
    let mut pos = [0.0f64; 3];
    for (k, p) in e.props.iter().enumerate() {
        let role = roles.map_or(Role::Skip, |r| r[k]);
        match p {
            Prop::Scalar { ty, .. } => {
                let v = src.value(ctx, *ty, "a property value", el)?;
                if let Role::Coord(c) = role {
                    pos[c] = v;
                }
            }
            Prop::List { count, item, .. } => {
                let n = src.value(ctx, *count, "a list count", el)?;
                if !(n >= 0.0 && n.fract() == 0.0) {
                    return Err(ctx.syntax(
                        at(start),
                        format!("list count {n} is not a non-negative integer"),
                    ));
                }
                let n = n as u64;
                let left = src.bytes.len().saturating_sub(src.pos) as u64;
                if !src.ascii && n.saturating_mul(item.size() as u64) > left {
                    return Err(ctx.truncated(
                        at(src.place()),
                        format!(
                            "a list of {n} values of {} bytes, {left} bytes left",
                            item.size()
                        ),
                    ));
                }
                if role == Role::Indices {
                    if n < 3 {
                        return Err(ctx.too_few(at(start), n));
                    }
                    out.corners.clear();
                    for _ in 0..n {
                        let v = src.value(ctx, *item, "a vertex index", el)?;
                        if v.fract() != 0.0 || !v.is_finite() {
                            return Err(ctx
                                .syntax(at(start), format!("vertex index {v} is not an integer")));
                        }
                        if v < 0.0 || v >= out.nv as f64 {
                            return Err(ctx.out_of_range(
                                at(start),
                                v as i64,
                                out.nv,
                                ", indices start at 0",
                            ));
                        }
                        out.corners.push(v as u32);
                    }
                    if n > 3 {
                        out.non_tri += 1;
                    }
                    push_fan(&mut out.faces, &out.corners);
                } else {
                    for _ in 0..n {
                        src.value(ctx, *item, "a list value", el)?;
                    }
                }
            }
        }
    }
    if let Kind::Vertex(_) = kind {
        check_finite(ctx, pos, || at(start))?;
        out.positions.push(pos);
    }
    Ok(())
}
