//! Bone heat as Blender computes it (`meshlaplacian.cc`, after Baran and
//! Popović 2007), on any triangle list, with a fallback where Blender gives
//! up: [`bone_heat`].
//!
//! **Formulation.** For each bone `b` the weight `w_b` solves
//! `(M^-1 K + H) w_b = H p_b`, that is the symmetric `(K + M H) w_b = M H
//! p_b`, with
//! - `K` the cotangent Laplacian, each triangle's cotangent divided by the
//!   number of triangles on the edge (half on an interior edge, whole on a
//!   boundary edge), negative cotangents kept;
//! - `M` twice Meyer's mixed area per vertex (the Voronoi area, or a share
//!   of an obtuse triangle's area), the row scale Blender applies;
//! - `H_v = n_v c / d_v^2`, `d_v` the distance from `v` to its nearest bone
//!   over `(cos + 1.001) / 2` (`cos` between the vertex normal and the
//!   direction from the bone: a bone the surface does not face counts
//!   farther), `n_v` the bones within a relative `1e-4` of that distance
//!   that `v` sees (the segment to the bone's closest point enters no
//!   triangle), `p_b(v) = 1 / n_v` for those bones;
//! - `c` = [`HeatWeightOptions::c`] (Blender's `C_WEIGHT`, 1);
//! - per bone, a weight below half the threshold
//!   ([`HeatWeightOptions::threshold`], Blender's 0.05) is dropped, one
//!   between half and the whole ramped to 0..threshold (Blender's
//!   `heat_limit_weight`).
//!
//! **Where Blender fails.** A connected piece where no vertex sees its
//! nearest bone makes the system singular (Blender: "failed to find
//! solution", the whole character unweighted): such a piece (a shell over
//! another, armour over a body) is looked at alone, its vertices seeing
//! through the other pieces; if still none sees, they take their nearest
//! bones, seen or not. A vertex whose weights all fall below the
//! limit keeps its raw positive weights. If the cotangent matrix is not
//! positive definite (negative cotangents on a bad mesh), the negative
//! cotangents are clamped to zero and the system factored again.
//!
//! **Cost.** #V by #bones distances, one or two segment queries per vertex,
//! one sparse factorization and one blocked solve of #bones right-hand
//! sides.

use super::heat::{HeatError, HeatWeightOptions};
use crate::field::cholesky::{SpdFactor, lower_from_edges};
use crate::mesh::vec3;
use crate::skeleton::JointId;
use crate::spatial::Bvh;
use rayon::prelude::*;

/// A bone: the segment `a`-`b` (a point when equal) moving `joint`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bone {
    /// Head.
    pub a: [f64; 3],
    /// Tail.
    pub b: [f64; 3],
    /// The joint it moves.
    pub joint: JointId,
}

/// Per vertex, `(joint, weight)` pairs.
pub(crate) type Rows = Vec<Vec<(JointId, f64)>>;

/// Bones within this relative distance of the nearest tie with it.
const DISTANCE_EPSILON: f64 = 1e-4;
/// Visibility segments start and end this fraction from their ends.
const RAY_MARGIN: f64 = 1e-5;
/// Least distance in `H`, over the bounding-box diagonal.
const MIN_DISTANCE: f64 = 1e-5;

/// What [`bone_heat`] did besides the weights.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct HeatReport {
    /// Vertices whose nearest bone is hidden (no source there).
    pub unseen: usize,
    /// Connected pieces where no vertex saw its bone (looked at alone).
    pub blind_pieces: usize,
    /// Vertices whose weights all fell below the limit (raw weights kept).
    pub below_limit: usize,
    /// Whether negative cotangents had to be clamped.
    pub clamped: bool,
}

/// The heat sources of each vertex: its nearest bones (ties), those it
/// sees, and the distance.
struct Sources {
    /// Per vertex, the bones that are sources there.
    bones: Vec<Vec<u32>>,
    /// Per vertex, the (facing) distance to the nearest bone.
    distance: Vec<f64>,
    /// Per vertex, its nearest bone, seen or not.
    nearest: Vec<u32>,
    unseen: usize,
    blind_pieces: usize,
}

/// Bone heat weights (see the module doc) of `bones` on the triangles
/// `faces` of `positions`, whose tree is `tree`: per vertex `(joint,
/// weight)`, joints sorted, weights positive, not normalized (they sum to
/// about 1), never empty. `diagonal` is the mesh's bounding-box diagonal;
/// `opts` the heat constant and threshold.
///
/// # Errors
/// [`HeatError::Factor`] if the system cannot be factored even with
/// clamped cotangents (a bug); [`HeatError::Length`] without bones.
pub(crate) fn bone_heat(
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    tree: &Bvh,
    bones: &[Bone],
    diagonal: f64,
    opts: &HeatWeightOptions,
) -> Result<(Rows, HeatReport), HeatError> {
    let n = positions.len();
    if bones.is_empty() {
        return Err(HeatError::Length {
            vertices: n,
            binding: 0,
        });
    }
    let src = sources(positions, faces, tree, bones);
    let (edges, cot, area) = laplacian(positions, faces);
    let floor = (MIN_DISTANCE * diagonal).max(f64::MIN_POSITIVE);
    let area_floor = (1e-12 * diagonal * diagonal).max(f64::MIN_POSITIVE);
    let mh: Vec<f64> = (0..n)
        .map(|v| {
            let k = src.bones[v].len() as f64;
            if k == 0.0 {
                return 0.0;
            }
            2.0 * area[v].max(area_floor) * k * opts.c / src.distance[v].max(floor).powi(2)
        })
        .collect();
    let mut report = HeatReport {
        unseen: src.unseen,
        blind_pieces: src.blind_pieces,
        ..HeatReport::default()
    };
    let factor = match factor(&edges, &cot, &mh, false) {
        Some(f) => f,
        None => {
            report.clamped = true;
            factor(&edges, &cot, &mh, true).ok_or(HeatError::Factor)?
        }
    };
    let nb = bones.len();
    let mut b = vec![0.0; n * nb];
    for v in 0..n {
        let p = 1.0 / src.bones[v].len().max(1) as f64;
        for &s in &src.bones[v] {
            b[s as usize * n + v] = mh[v] * p;
        }
    }
    factor.solve_in_place(&mut b, nb);
    let rows: Vec<(Vec<(JointId, f64)>, bool)> = (0..n)
        .into_par_iter()
        .map(|v| vertex_row(bones, opts.threshold, |s| b[s * n + v]))
        .collect();
    report.below_limit = rows.iter().filter(|r| r.1).count();
    Ok((rows.into_iter().map(|r| r.0).collect(), report))
}

/// Each vertex rigidly on its first heat source (the nearest bone it sees;
/// in a piece where no vertex sees one, its nearest bone).
pub(crate) fn nearest_bones(
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    tree: &Bvh,
    bones: &[Bone],
) -> (Rows, HeatReport) {
    let src = sources(positions, faces, tree, bones);
    let rows = (0..positions.len())
        .map(|v| {
            let s = src.bones[v].first().copied().unwrap_or(src.nearest[v]);
            vec![(bones[s as usize].joint, 1.0)]
        })
        .collect();
    let report = HeatReport {
        unseen: src.unseen,
        blind_pieces: src.blind_pieces,
        ..HeatReport::default()
    };
    (rows, report)
}

/// The factor of `K + diag(mh)`, `None` if not positive definite; `clamp`
/// zeroes the negative cotangents first.
fn factor(edges: &[[u32; 2]], cot: &[f64], mh: &[f64], clamp: bool) -> Option<SpdFactor> {
    let n = mh.len();
    let w: Vec<f64> = cot
        .iter()
        .map(|&c| if clamp { c.max(0.0) } else { c })
        .collect();
    let mut diag = mh.to_vec();
    for (e, &[a, b]) in edges.iter().enumerate() {
        diag[a as usize] += w[e];
        diag[b as usize] += w[e];
    }
    let off: Vec<f64> = w.iter().map(|x| -x).collect();
    let index: Vec<u32> = (0..n as u32).collect();
    SpdFactor::new(&lower_from_edges(edges, &off, &diag, &index, n)).ok()
}

/// One vertex's row from its per-bone solution `x(bone)`: the limited
/// weights summed per joint, or the raw positive ones when none is left
/// (then `true`).
fn vertex_row(
    bones: &[Bone],
    threshold: f64,
    x: impl Fn(usize) -> f64,
) -> (Vec<(JointId, f64)>, bool) {
    let mut row: Vec<(JointId, f64)> = Vec::new();
    for (s, bone) in bones.iter().enumerate() {
        let w = limit_weight(x(s), threshold);
        if w > 0.0 {
            super::add_weight(&mut row, bone.joint, w);
        }
    }
    let empty = row.is_empty();
    if empty {
        for (s, bone) in bones.iter().enumerate() {
            let w = x(s);
            if w > 0.0 && w.is_finite() {
                super::add_weight(&mut row, bone.joint, w);
            }
        }
    }
    if row.is_empty() {
        row.push((bones[0].joint, 1.0));
    }
    row.sort_by_key(|e| e.0);
    (row, empty)
}

/// Blender's `heat_limit_weight` for the threshold `start`: 0 below
/// `start / 2`, a ramp from 0 to `start` up to `start`, the weight itself
/// above.
fn limit_weight(w: f64, start: f64) -> f64 {
    let end = 0.5 * start;
    if w < end {
        0.0
    } else if w < start {
        (w - end) / (start - end) * start
    } else {
        w
    }
}

/// The closest point of segment `a`-`b` to `x`.
pub(crate) fn closest_on_segment(x: [f64; 3], a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    let ab = vec3::sub(b, a);
    let l2 = vec3::dot(ab, ab);
    let t = if l2 > 0.0 {
        (vec3::dot(vec3::sub(x, a), ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    vec3::add(a, vec3::scale(ab, t))
}

/// Blender's `heat_source_distance`: the Euclidean distance from `x` to `q`
/// over `(cos + 1.001) / 2`, `cos` between `normal` and `x - q`.
pub(crate) fn facing_distance(x: [f64; 3], normal: [f64; 3], q: [f64; 3]) -> f64 {
    let d = vec3::sub(x, q);
    let l = vec3::norm(d);
    if l == 0.0 {
        return 0.0;
    }
    let cosine = vec3::dot(d, normal) / l;
    l / (0.5 * (cosine + 1.001))
}

/// Blender's vertex normals: the unit normals of the triangles around each
/// vertex summed, normalized (zero where they cancel).
pub(crate) fn vertex_normals(positions: &[[f64; 3]], faces: &[[u32; 3]]) -> Vec<[f64; 3]> {
    let mut acc = vec![[0.0; 3]; positions.len()];
    for f in faces {
        let [a, b, c] = f.map(|i| positions[i as usize]);
        let n = vec3::cross(vec3::sub(b, a), vec3::sub(c, a));
        let l = vec3::norm(n);
        if l > 0.0 {
            for &i in f {
                acc[i as usize] = vec3::add(acc[i as usize], vec3::scale(n, 1.0 / l));
            }
        }
    }
    acc.into_iter()
        .map(|n| {
            let l = vec3::norm(n);
            if l > 0.0 { vec3::scale(n, 1.0 / l) } else { n }
        })
        .collect()
}

/// Per vertex, the bones at the least facing distance (ties within
/// [`DISTANCE_EPSILON`]) that it sees. A connected piece where no vertex
/// sees one (a shell over another piece, armour over a body) is looked at
/// alone: its vertices see through the other pieces; if still none sees,
/// they take their nearest bones, seen or not.
fn sources(positions: &[[f64; 3]], faces: &[[u32; 3]], tree: &Bvh, bones: &[Bone]) -> Sources {
    let normals = vertex_normals(positions, faces);
    let mut in_face = vec![false; positions.len()];
    for f in faces {
        for &i in f {
            in_face[i as usize] = true;
        }
    }
    let sees = |tree: &Bvh, v: usize, s: u32| {
        let (x, b) = (positions[v], &bones[s as usize]);
        !in_face[v]
            || !tree.segment_enters(
                x,
                closest_on_segment(x, b.a, b.b),
                [RAY_MARGIN, 1.0 - RAY_MARGIN],
            )
    };
    let found: Vec<(Vec<u32>, f64)> = (0..positions.len())
        .into_par_iter()
        .map(|v| {
            let x = positions[v];
            let d: Vec<f64> = bones
                .iter()
                .map(|b| facing_distance(x, normals[v], closest_on_segment(x, b.a, b.b)))
                .collect();
            let least = d.iter().copied().fold(f64::INFINITY, f64::min);
            let near: Vec<u32> = (0..bones.len() as u32)
                .filter(|&s| d[s as usize] <= least * (1.0 + DISTANCE_EPSILON))
                .collect();
            (near, least)
        })
        .collect();
    let mut seen: Vec<Vec<u32>> = (0..positions.len())
        .into_par_iter()
        .map(|v| {
            found[v]
                .0
                .iter()
                .copied()
                .filter(|&s| sees(tree, v, s))
                .collect()
        })
        .collect();
    let unseen = seen.iter().filter(|s| s.is_empty()).count();
    let piece = pieces(positions.len(), faces);
    let np = piece.iter().map(|&p| p as usize + 1).max().unwrap_or(0);
    let mut lit = vec![false; np];
    for (v, s) in seen.iter().enumerate() {
        lit[piece[v] as usize] |= !s.is_empty();
    }
    let blind_pieces = lit.iter().filter(|l| !**l).count();
    if blind_pieces > 0 {
        let mut own_faces: Vec<Vec<[u32; 3]>> = vec![Vec::new(); np];
        for f in faces {
            if !lit[piece[f[0] as usize] as usize] {
                own_faces[piece[f[0] as usize] as usize].push(*f);
            }
        }
        let mut members: Vec<Vec<usize>> = vec![Vec::new(); np];
        for v in 0..positions.len() {
            if !lit[piece[v] as usize] {
                members[piece[v] as usize].push(v);
            }
        }
        for p in (0..np).filter(|&p| !lit[p]) {
            let own = Bvh::new(positions, &own_faces[p]);
            for &v in &members[p] {
                seen[v] = found[v]
                    .0
                    .iter()
                    .copied()
                    .filter(|&s| sees(&own, v, s))
                    .collect();
            }
            if members[p].iter().all(|&v| seen[v].is_empty()) {
                for &v in &members[p] {
                    seen[v].clone_from(&found[v].0);
                }
            }
        }
    }
    Sources {
        bones: seen,
        distance: found.iter().map(|f| f.1).collect(),
        nearest: found
            .iter()
            .map(|f| f.0.first().copied().unwrap_or(0))
            .collect(),
        unseen,
        blind_pieces,
    }
}

/// The connected piece of every vertex (by the triangles), numbered in
/// order of first vertex.
fn pieces(n: usize, faces: &[[u32; 3]]) -> Vec<u32> {
    glued_pieces(crate::union_find::UnionFind::new(n), faces)
}

/// The pieces of `uf` (vertices already joined) once `faces` glue their
/// corners, numbered in order of first vertex.
pub(crate) fn glued_pieces(mut uf: crate::union_find::UnionFind, faces: &[[u32; 3]]) -> Vec<u32> {
    for t in faces {
        uf.union(t[0], t[1]);
        uf.union(t[0], t[2]);
    }
    let n = uf.len();
    let mut id = vec![u32::MAX; n];
    let mut next = 0;
    (0..n as u32)
        .map(|v| {
            let r = uf.find(v) as usize;
            if id[r] == u32::MAX {
                id[r] = next;
                next += 1;
            }
            id[r]
        })
        .collect()
}

/// The cotangent of the angle at `o` between `p` and `q` (0 on a
/// degenerate triangle).
fn cotangent(o: [f64; 3], p: [f64; 3], q: [f64; 3]) -> f64 {
    let (a, b) = (vec3::sub(p, o), vec3::sub(q, o));
    let c = vec3::norm(vec3::cross(a, b));
    if c > 1e-12 * vec3::norm(a) * vec3::norm(b) {
        vec3::dot(a, b) / c
    } else {
        0.0
    }
}

/// Blender's Laplacian of the triangles: the edges (sorted, `a < b`), each
/// edge's weight (the cotangents of its triangles over their number), and
/// per vertex its mixed area (Meyer et al. 2002, Blender's variant).
fn laplacian(positions: &[[f64; 3]], faces: &[[u32; 3]]) -> (Vec<[u32; 2]>, Vec<f64>, Vec<f64>) {
    let mut area = vec![0.0; positions.len()];
    let mut half: Vec<([u32; 2], f64)> = Vec::with_capacity(3 * faces.len());
    for f in faces {
        let v = f.map(|i| positions[i as usize]);
        // t[k]: the cotangent at corner k, opposite the edge (k+1, k+2).
        let t: [f64; 3] = std::array::from_fn(|k| cotangent(v[k], v[(k + 1) % 3], v[(k + 2) % 3]));
        for k in 0..3 {
            let (a, b) = (f[(k + 1) % 3], f[(k + 2) % 3]);
            half.push(([a.min(b), a.max(b)], t[k]));
        }
        let obtuse = (0..3).find(|&k| {
            vec3::dot(
                vec3::sub(v[(k + 1) % 3], v[k]),
                vec3::sub(v[(k + 2) % 3], v[k]),
            ) < 0.0
        });
        if let Some(o) = obtuse {
            let a = 0.5 * vec3::norm(vec3::cross(vec3::sub(v[1], v[0]), vec3::sub(v[2], v[0])));
            for k in 0..3 {
                area[f[k] as usize] += if k == o { a } else { 0.5 * a };
            }
        } else {
            let l2: [f64; 3] = std::array::from_fn(|k| {
                let e = vec3::sub(v[(k + 1) % 3], v[(k + 2) % 3]);
                vec3::dot(e, e)
            });
            for k in 0..3 {
                let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                area[f[k] as usize] += 0.25 * (t[i] * l2[i] + t[j] * l2[j]);
            }
        }
    }
    half.sort_by_key(|e| e.0);
    let mut edges: Vec<[u32; 2]> = Vec::new();
    let mut cot: Vec<f64> = Vec::new();
    let mut i = 0;
    while i < half.len() {
        let key = half[i].0;
        let mut j = i;
        let mut sum = 0.0;
        while j < half.len() && half[j].0 == key {
            sum += half[j].1;
            j += 1;
        }
        edges.push(key);
        cot.push(sum / (j - i) as f64);
        i = j;
    }
    (edges, cot, area)
}

#[cfg(test)]
mod tests;
