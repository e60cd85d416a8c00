//! glTF 2.0 and GLB reader: the `gltf` crate parses and validates the JSON
//! (and splits a GLB into its JSON and BIN chunks); buffers and accessors
//! are resolved here, with bounds checks, because the crate's loader
//! (`import` feature) pulls in image decoding and does not bound what a
//! file's counts make it allocate.
//!
//! Read: every primitive of mode TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN
//! of every node with a mesh in the default scene (else the first scene,
//! else every root node), with the node's world matrix applied to the
//! positions (the winding is reversed where the matrix mirrors). Points
//! and lines are skipped. Each primitive's vertices are appended (nothing
//! shared between primitives); non-indexed primitives use their vertices
//! in order. Positions may be `FLOAT` or, as KHR_mesh_quantization allows,
//! (normalized) integers; sparse accessors are applied. Buffers: the GLB
//! BIN chunk, `data:` URIs in base64, or files relative to the glTF file's
//! directory. A node with a skin keeps the mesh's own coordinates (the
//! glTF rule: the skinned node's transform is ignored). Morph targets are
//! ignored (the base shape is read).
//!
//! Errors name the accessor, buffer, node or primitive (and the JSON line
//! for syntax errors).

use super::{Ctx, Element, Place, ReadError};
use crate::mesh::RawMesh;
use ::gltf::accessor::{DataType, Dimensions};
use ::gltf::buffer::Source;
use ::gltf::mesh::{Mode, Semantic};
use std::path::{Path, PathBuf};

/// Limit on the element count of an accessor that has no data (all zeros):
/// nothing in the file bounds it.
const MAX_EMPTY_ACCESSOR: usize = 1 << 24;

/// Reads glTF JSON or GLB bytes; `name` is used in error messages, `base`
/// is the directory for external buffer files (`None`: such files are an
/// error).
///
/// # Errors
/// A [`ReadError`] naming the JSON line, accessor, buffer, node or
/// primitive at fault.
pub fn read(bytes: &[u8], name: &Path, base: Option<&Path>) -> Result<RawMesh, ReadError> {
    let ctx = Ctx { path: name };
    let (json_bytes, bin) = if bytes.starts_with(b"glTF") {
        split_glb(&ctx, bytes)?
    } else {
        (bytes, None)
    };
    if json_bytes.starts_with(b"glTF") {
        return Err(ctx.syntax(Place::byte(20), "the GLB JSON chunk holds another GLB"));
    }
    let raw = ::gltf::Gltf::from_slice_without_validation(json_bytes)
        .map_err(|e| gltf_error(&ctx, json_bytes, e))?;
    let blob = bin.map(<[u8]>::to_vec);
    let json = raw.document.into_json();
    precheck(&ctx, &json)?;
    let document = ::gltf::Document::from_json(json).map_err(|e| gltf_error(&ctx, bytes, e))?;
    let doc = ::gltf::Gltf { document, blob };
    let mut buffers = Buffers {
        data: vec![None; doc.buffers().len()],
        blob: doc.blob.as_deref(),
        base,
    };
    let roots: Vec<usize> = if let Some(s) = doc.default_scene().or_else(|| doc.scenes().next()) {
        s.nodes().map(|n| n.index()).collect()
    } else {
        let mut is_child = vec![false; doc.nodes().len()];
        for n in doc.nodes() {
            for c in n.children() {
                is_child[c.index()] = true;
            }
        }
        (0..is_child.len()).filter(|&i| !is_child[i]).collect()
    };
    let nodes: Vec<::gltf::Node> = doc.nodes().collect();
    let mut visited = vec![false; nodes.len()];
    let mut out = RawMesh::default();
    let mut stack: Vec<(usize, [[f64; 4]; 4])> =
        roots.into_iter().rev().map(|i| (i, IDENTITY)).collect();
    while let Some((ni, parent)) = stack.pop() {
        if std::mem::replace(&mut visited[ni], true) {
            return Err(ctx.syntax(
                Place::element(Element::Node(ni as u64)),
                "node reached twice: the node hierarchy has a cycle or a node with two parents (forbidden by glTF)",
            ));
        }
        let node = &nodes[ni];
        let local = node.transform().matrix();
        let mut l = [[0.0f64; 4]; 4];
        for (c, col) in local.iter().enumerate() {
            for (r, v) in col.iter().enumerate() {
                l[c][r] = f64::from(*v);
            }
        }
        let world = mul(&parent, &l);
        if let Some(mesh) = node.mesh() {
            let m = if node.skin().is_some() {
                IDENTITY
            } else {
                world
            };
            for prim in mesh.primitives() {
                read_primitive(&ctx, &mut buffers, &prim, mesh.index(), &m, &mut out)?;
            }
        }
        for c in node.children().collect::<Vec<_>>().into_iter().rev() {
            stack.push((c.index(), world));
        }
    }
    Ok(out)
}

fn le32(b: &[u8], at: usize) -> Option<usize> {
    b.get(at..at + 4)
        .map(|x| u32::from_le_bytes([x[0], x[1], x[2], x[3]]) as usize)
}

/// Splits a GLB into its JSON and optional BIN chunks. Own code: the
/// crate's `Glb::from_slice` overflows on a header length below 12
/// (found by `fuzz_gltf`; gltf 1.4.1).
fn split_glb<'b>(
    ctx: &Ctx<'_>,
    bytes: &'b [u8],
) -> Result<(&'b [u8], Option<&'b [u8]>), ReadError> {
    let (Some(version), Some(length)) = (le32(bytes, 4), le32(bytes, 8)) else {
        return Err(ctx.truncated(Place::byte(bytes.len() as u64), "the 12-byte GLB header"));
    };
    if version != 2 {
        return Err(ctx.unsupported(
            Place::byte(4),
            format!("GLB version {version}: reebrig reads glTF 2.0"),
        ));
    }
    if length < 20 {
        return Err(ctx.syntax(
            Place::byte(8),
            format!("GLB length {length} is below the 20 bytes of header and JSON chunk header"),
        ));
    }
    if length > bytes.len() {
        return Err(ctx.truncated(
            Place::byte(bytes.len() as u64),
            format!(
                "the GLB header announces {length} bytes, the file has {}",
                bytes.len()
            ),
        ));
    }
    let data = &bytes[..length];
    let chunk = |at: usize| -> Result<Option<(usize, &'b [u8])>, ReadError> {
        let (Some(len), Some(kind)) = (le32(data, at), le32(data, at + 4)) else {
            return Ok(None);
        };
        let end = (at + 8)
            .checked_add(len)
            .filter(|&e| e <= data.len())
            .ok_or_else(|| {
                ctx.truncated(
                    Place::byte(at as u64),
                    format!("a GLB chunk of {len} bytes, {} left", data.len() - at - 8),
                )
            })?;
        Ok(Some((kind, &data[at + 8..end])))
    };
    const JSON: usize = 0x4E4F_534A;
    const BIN: usize = 0x004E_4942;
    let Some((JSON, json)) = chunk(12)? else {
        return Err(ctx.syntax(Place::byte(16), "the first GLB chunk must be JSON"));
    };
    let next = 20 + json.len().next_multiple_of(4);
    let bin = match chunk(next)? {
        Some((BIN, b)) => Some(b),
        _ => None,
    };
    Ok((json, bin))
}

/// Checks the accessor indices of every primitive before the crate's
/// validation, which indexes the POSITION accessor unchecked and panics on
/// an index out of range (found by `fuzz_gltf`; gltf-json 1.4.1).
fn precheck(ctx: &Ctx<'_>, json: &::gltf::json::Root) -> Result<(), ReadError> {
    let n = json.accessors.len();
    for (mi, m) in json.meshes.iter().enumerate() {
        for (pi, p) in m.primitives.iter().enumerate() {
            let targets = p
                .targets
                .iter()
                .flatten()
                .flat_map(|t| [t.positions, t.normals, t.tangents]);
            let all = p
                .attributes
                .values()
                .copied()
                .map(Some)
                .chain([p.indices])
                .chain(targets);
            if let Some(bad) = all.flatten().find(|i| i.value() >= n) {
                return Err(ctx.syntax(
                    Place::element(Element::Primitive {
                        mesh: mi as u64,
                        primitive: pi as u64,
                    }),
                    format!(
                        "refers to accessor {} but the file has {n} accessors",
                        bad.value()
                    ),
                ));
            }
        }
    }
    Ok(())
}

fn gltf_error(ctx: &Ctx<'_>, bytes: &[u8], e: ::gltf::Error) -> ReadError {
    match e {
        ::gltf::Error::Deserialize(j) => {
            let mut place = Place::line(j.line() as u64);
            if bytes.starts_with(b"glTF") {
                place = Place::default();
            }
            if j.is_eof() {
                ctx.truncated(place, format!("the glTF JSON ends early ({j})"))
            } else {
                ctx.syntax(place, format!("glTF JSON: {j}"))
            }
        }
        ::gltf::Error::Binary(b) => ctx.syntax(Place::byte(0), format!("GLB container: {b}")),
        ::gltf::Error::Validation(v) => {
            let list: Vec<String> = v.iter().take(5).map(|(p, e)| format!("{p}: {e}")).collect();
            ctx.syntax(
                Place::default(),
                format!("invalid glTF: {}", list.join("; ")),
            )
        }
        other => ctx.syntax(Place::default(), format!("glTF: {other}")),
    }
}

const IDENTITY: [[f64; 4]; 4] = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

/// Product of column-major 4x4 matrices: `a * b`.
fn mul(a: &[[f64; 4]; 4], b: &[[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mut m = [[0.0; 4]; 4];
    for c in 0..4 {
        for r in 0..4 {
            m[c][r] = (0..4).map(|k| a[k][r] * b[c][k]).sum();
        }
    }
    m
}

fn apply(m: &[[f64; 4]; 4], p: [f64; 3]) -> [f64; 3] {
    let mut q = [0.0; 3];
    for (r, v) in q.iter_mut().enumerate() {
        *v = m[0][r] * p[0] + m[1][r] * p[1] + m[2][r] * p[2] + m[3][r];
    }
    q
}

fn det3(m: &[[f64; 4]; 4]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[2][1] * m[1][2])
        - m[1][0] * (m[0][1] * m[2][2] - m[2][1] * m[0][2])
        + m[2][0] * (m[0][1] * m[1][2] - m[1][1] * m[0][2])
}

struct Buffers<'a> {
    data: Vec<Option<Vec<u8>>>,
    blob: Option<&'a [u8]>,
    base: Option<&'a Path>,
}

impl Buffers<'_> {
    fn get(&mut self, ctx: &Ctx<'_>, b: &::gltf::Buffer<'_>) -> Result<&[u8], ReadError> {
        let i = b.index();
        let at = Place::element(Element::Buffer(i as u64));
        if self.data[i].is_none() {
            let bytes = match b.source() {
                Source::Bin => self
                    .blob
                    .ok_or_else(|| {
                        ctx.syntax(
                            at,
                            "the buffer refers to the GLB BIN chunk, which is missing",
                        )
                    })?
                    .to_vec(),
                Source::Uri(uri) if uri.starts_with("data:") => {
                    let comma = uri
                        .find(',')
                        .ok_or_else(|| ctx.syntax(at, "data URI without a comma"))?;
                    if !uri[..comma].ends_with(";base64") {
                        return Err(ctx.unsupported(at, "data URI not in base64"));
                    }
                    base64_decode(&uri.as_bytes()[comma + 1..])
                        .ok_or_else(|| ctx.syntax(at, "data URI: invalid base64"))?
                }
                Source::Uri(uri) => {
                    let base = self.base.ok_or_else(|| {
                        ctx.unsupported(
                            at,
                            format!("external buffer `{uri}` but no directory to look in"),
                        )
                    })?;
                    let file: PathBuf = base.join(percent_decode(uri));
                    std::fs::read(&file).map_err(|source| ReadError::Io { path: file, source })?
                }
            };
            if bytes.len() < b.length() {
                return Err(ctx.truncated(
                    at,
                    format!(
                        "buffer declares {} bytes, {} are present",
                        b.length(),
                        bytes.len()
                    ),
                ));
            }
            self.data[i] = Some(bytes);
        }
        Ok(self.data[i].as_deref().unwrap_or_default())
    }

    /// The bytes of a view, bounds-checked.
    fn view(
        &mut self,
        ctx: &Ctx<'_>,
        v: &::gltf::buffer::View<'_>,
        at: Place,
    ) -> Result<&[u8], ReadError> {
        let data = self.get(ctx, &v.buffer())?;
        let end = v.offset().checked_add(v.length());
        match end {
            Some(end) if end <= data.len() => Ok(&data[v.offset()..end]),
            _ => Err(ctx.syntax(
                at,
                format!(
                    "buffer view {} (bytes {}..+{}) lies outside its buffer of {} bytes",
                    v.index(),
                    v.offset(),
                    v.length(),
                    data.len()
                ),
            )),
        }
    }
}

fn component(dt: DataType, b: &[u8], normalized: bool) -> f64 {
    let v = match dt {
        DataType::I8 => b[0] as i8 as f64,
        DataType::U8 => b[0] as f64,
        DataType::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
        DataType::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
        DataType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
        DataType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
    };
    if !normalized {
        return v;
    }
    match dt {
        DataType::I8 => (v / 127.0).max(-1.0),
        DataType::U8 => v / 255.0,
        DataType::I16 => (v / 32767.0).max(-1.0),
        DataType::U16 => v / 65535.0,
        DataType::U32 => v / 4294967295.0,
        DataType::F32 => v,
    }
}

/// Reads an accessor of `dims` components into `out` (flattened, as f64).
fn read_accessor(
    ctx: &Ctx<'_>,
    buffers: &mut Buffers<'_>,
    acc: &::gltf::Accessor<'_>,
    dims: usize,
    out: &mut Vec<f64>,
) -> Result<(), ReadError> {
    let at = Place::element(Element::Accessor(acc.index() as u64));
    let dt = acc.data_type();
    let csize = dt.size();
    let esize = csize * dims;
    let count = acc.count();
    let normalized = acc.normalized();
    out.clear();
    match acc.view() {
        Some(view) => {
            let stride = view.stride().unwrap_or(esize).max(esize);
            let data = buffers.view(ctx, &view, at)?;
            let need = if count == 0 {
                Some(0)
            } else {
                (count - 1)
                    .checked_mul(stride)
                    .and_then(|x| x.checked_add(esize))
                    .and_then(|x| x.checked_add(acc.offset()))
            };
            if need.is_none_or(|n| n > data.len()) {
                return Err(ctx.syntax(
                    at,
                    format!(
                        "{count} elements of {esize} bytes (stride {stride}, offset {}) do not fit in buffer view {} of {} bytes",
                        acc.offset(),
                        view.index(),
                        data.len()
                    ),
                ));
            }
            out.reserve_exact(count * dims);
            for e in 0..count {
                let o = acc.offset() + e * stride;
                for c in 0..dims {
                    out.push(component(dt, &data[o + c * csize..], normalized));
                }
            }
        }
        None => {
            if count > MAX_EMPTY_ACCESSOR {
                return Err(ctx.unsupported(
                    at,
                    format!("an accessor without data announces {count} elements (limit {MAX_EMPTY_ACCESSOR})"),
                ));
            }
            out.resize(count * dims, 0.0);
        }
    }
    if let Some(sp) = acc.sparse() {
        let n = sp.count();
        let isz = match sp.indices().index_type() {
            ::gltf::accessor::sparse::IndexType::U8 => 1,
            ::gltf::accessor::sparse::IndexType::U16 => 2,
            ::gltf::accessor::sparse::IndexType::U32 => 4,
        };
        let idx_view = sp.indices().view();
        let ioff = sp.indices().offset();
        let idata = buffers.view(ctx, &idx_view, at)?.to_vec();
        let vdata = buffers.view(ctx, &sp.values().view(), at)?.to_vec();
        let voff = sp.values().offset();
        let fits = |off: usize, size: usize, len: usize| {
            n.checked_mul(size)
                .and_then(|x| x.checked_add(off))
                .is_some_and(|x| x <= len)
        };
        if !fits(ioff, isz, idata.len()) || !fits(voff, esize, vdata.len()) {
            return Err(ctx.syntax(
                at,
                format!("sparse accessor: {n} entries do not fit in their buffer views"),
            ));
        }
        for s in 0..n {
            let b = &idata[ioff + s * isz..];
            let target = match isz {
                1 => b[0] as usize,
                2 => u16::from_le_bytes([b[0], b[1]]) as usize,
                _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize,
            };
            if target >= count {
                return Err(ctx.syntax(
                    at,
                    format!("sparse index {target} beyond the accessor's {count} elements"),
                ));
            }
            for c in 0..dims {
                out[target * dims + c] =
                    component(dt, &vdata[voff + s * esize + c * csize..], normalized);
            }
        }
    }
    Ok(())
}

fn read_primitive(
    ctx: &Ctx<'_>,
    buffers: &mut Buffers<'_>,
    prim: &::gltf::Primitive<'_>,
    mesh: usize,
    world: &[[f64; 4]; 4],
    out: &mut RawMesh,
) -> Result<(), ReadError> {
    let at = Place::element(Element::Primitive {
        mesh: mesh as u64,
        primitive: prim.index() as u64,
    });
    let mode = prim.mode();
    if !matches!(
        mode,
        Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
    ) {
        return Ok(());
    }
    let Some(pos) = prim.get(&Semantic::Positions) else {
        return Err(ctx.syntax(at, "primitive without POSITION attribute"));
    };
    if pos.dimensions() != Dimensions::Vec3 {
        return Err(ctx.syntax(at, format!("POSITION accessor {} is not VEC3", pos.index())));
    }
    let mut vals = Vec::new();
    read_accessor(ctx, buffers, &pos, 3, &mut vals)?;
    let nv = (vals.len() / 3) as u64;
    let base = out.positions.len() as u64;
    if base + nv > u32::MAX as u64 {
        return Err(ReadError::TooManyVertices {
            path: ctx.path(),
            place: at,
        });
    }
    out.positions.reserve_exact(nv as usize);
    for (k, p) in vals.chunks_exact(3).enumerate() {
        let q = apply(world, [p[0], p[1], p[2]]);
        super::check_finite(ctx, q, || {
            Place::element(Element::Accessor(pos.index() as u64)).with(Element::Vertex(k as u64))
        })?;
        out.positions.push(q);
    }
    let idx: Vec<u64> = match prim.indices() {
        Some(ia) => {
            if ia.dimensions() != Dimensions::Scalar
                || !matches!(ia.data_type(), DataType::U8 | DataType::U16 | DataType::U32)
                || ia.normalized()
            {
                return Err(ctx.syntax(
                    at,
                    format!(
                        "index accessor {} is not an unsigned integer scalar",
                        ia.index()
                    ),
                ));
            }
            read_accessor(ctx, buffers, &ia, 1, &mut vals)?;
            let mut v = Vec::with_capacity(vals.len());
            for (k, &x) in vals.iter().enumerate() {
                let i = x as u64;
                if i >= nv {
                    return Err(ctx.out_of_range(
                        Place::element(Element::Accessor(ia.index() as u64))
                            .with(Element::Face((k / 3) as u64)),
                        i as i64,
                        nv,
                        " in this primitive",
                    ));
                }
                v.push(i);
            }
            v
        }
        None => (0..nv).collect(),
    };
    let flip = det3(world) < 0.0;
    let mut push = |a: u64, b: u64, c: u64| {
        let t = [(base + a) as u32, (base + b) as u32, (base + c) as u32];
        out.faces.push(if flip { [t[0], t[2], t[1]] } else { t });
    };
    match mode {
        Mode::Triangles => {
            for t in idx.chunks_exact(3) {
                push(t[0], t[1], t[2]);
            }
        }
        Mode::TriangleStrip => {
            for i in 0..idx.len().saturating_sub(2) {
                if i.is_multiple_of(2) {
                    push(idx[i], idx[i + 1], idx[i + 2]);
                } else {
                    push(idx[i + 1], idx[i], idx[i + 2]);
                }
            }
        }
        _ => {
            for i in 1..idx.len().saturating_sub(1) {
                push(idx[0], idx[i], idx[i + 1]);
            }
        }
    }
    Ok(())
}

/// Decodes standard base64 (with or without padding, whitespace ignored);
/// `None` on an invalid character.
pub(crate) fn base64_decode(s: &[u8]) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(s.len() / 4 * 3 + 3);
    let mut acc: u32 = 0;
    let mut bits = 0;
    for &c in s {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            b'=' => break,
            b' ' | b'\n' | b'\r' | b'\t' => continue,
            _ => return None,
        };
        acc = (acc << 6) | u32::from(v);
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Some(out)
}

fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%'
            && i + 2 < b.len()
            && let Some(h) = std::str::from_utf8(&b[i + 1..i + 3])
                .ok()
                .and_then(|h| u8::from_str_radix(h, 16).ok())
        {
            out.push(h);
            i += 3;
            continue;
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}
