//! Conditioning: from a raw triangle soup ([`RawMesh`]) to a validated
//! [`ManifoldMesh`], every step counted in a [`ConditionReport`] and
//! switchable in [`ConditionOptions`].
//!
//! Place in the pipeline: after [`crate::io`], before every stage that needs
//! adjacency (fields, Reeb graph). Seed section 1.1 assumes a closed manifold
//! mesh; real assets are not, so this module makes one.
//!
//! # Steps, in order
//! 1. **Weld identical positions** (`weld_exact`): every vertex is replaced
//!    by the vertex of smallest index at exactly its position.
//! 2. **Weld within a tolerance** (`weld_tolerance`, relative to the
//!    bounding-box diagonal): vertices are visited in index order; each one
//!    joins the earliest kept vertex within the distance (found through a
//!    uniform grid hash of cell size = distance, 27 cells), or is kept.
//!    Greedy and deterministic; no chains (a kept vertex never moves).
//! 3. **Drop degenerate faces** (`drop_degenerate`): a repeated index after
//!    welding, or an area `<= min_area * diagonal^2` (exactly zero by default).
//! 4. **Drop duplicate faces** (`drop_duplicate`): same vertex set as an
//!    earlier face, whatever the orientation; the earliest is kept.
//! 5. **Glue** faces across edges: an edge with 2 faces glues them. An edge
//!    with more than 2 faces (non-manifold edge) glues its *first two* faces
//!    (in face order) and **detaches** the others: they keep the edge as a
//!    boundary of their own (step 7 gives them their own vertex copies).
//!    First-two, not an angular choice: it keeps conditioning idempotent.
//! 6. **Orient** (`orient`): breadth-first search over glued faces, flipping
//!    faces to agree with their neighbour. Where the search meets a glued edge
//!    that contradicts (a non-orientable, Möbius-like piece) the edge is
//!    **cut** (unglued). Then each piece is turned as a whole: a closed piece
//!    outward (positive signed volume, `outward`), an open one to the
//!    orientation that flips the fewest input faces.
//! 7. **Split non-manifold vertices** (`split_non_manifold`): every vertex
//!    gets one copy per fan of glued faces around it (a bow tie gives two
//!    vertices at the same position). When two faces that are not glued still
//!    share both copies of an edge (a cut in the middle of a surface), one more
//!    edge of the later face at the edge's smaller vertex is cut, until no such
//!    pair remains (`extra_cuts`).
//! 8. **Drop unreferenced vertices** (`drop_unreferenced`), then build the
//!    [`ManifoldMesh`].
//!
//! With every step on, step 8 cannot fail on a soup with finite positions
//! and indices in range and at least one good face. A step switched off may
//! leave a problem that [`ManifoldMesh::new`] then names
//! ([`ConditionError::Topology`]).
//!
//! Conventions: output vertices are ordered by their original (welded)
//! vertex, then by the smallest face of their fan; faces keep their input
//! order. [`Conditioned::original_vertex`] and [`Conditioned::original_face`]
//! map back to the [`RawMesh`] index space. Same input, same output, bit for
//! bit. Welding again a mesh with split vertices merges the copies, and
//! conditioning splits them again the same way: conditioning is idempotent
//! (with exact welding).
//!
//! # Knobs
//! | field | raise it when | lower it / turn off when |
//! |---|---|---|
//! | `weld_tolerance` | a scan or CAD export has cracks of near-equal vertices | parts that merely touch must stay apart |
//! | `min_area` | slivers make the cotangent Laplacian blow up | thin features vanish |
//! | `orient`, `outward` | (always on) | the file's orientation must be kept |
//!
//! Cost: O(F) expected time for bounded valence: equal positions through a
//! hash table, half-edges and duplicate faces by counting sorts on their
//! smaller vertex, and the half-edge buckets glued in step 5 renumbered
//! for the [`ManifoldMesh`] when no vertex is split (sorted again only
//! otherwise). At most about 150 bytes per face at peak besides the
//! result (the half-edge buckets take 24 bytes per face).
//! `examples/condition_speed`: the koala split to 3.6M vertices in 2.2 s on
//! one core of a lightly loaded machine (0.60 us per vertex), the largest
//! parts being the orientation search, the fan union-find, the half-edge
//! buckets and their pairing (0.25-0.35 s each).
//!
//! ```
//! use reebrig::mesh::{RawMesh, condition, ConditionOptions};
//! // A square whose two triangles do not share vertex indices, one flipped.
//! let raw = RawMesh {
//!     positions: vec![[0., 0., 0.], [1., 0., 0.], [1., 1., 0.],
//!                     [0., 0., 0.], [1., 1., 0.], [0., 1., 0.]],
//!     faces: vec![[0, 1, 2], [3, 5, 4]],
//!     non_triangle_faces: 0,
//! };
//! let c = condition(&raw, &ConditionOptions::default()).unwrap();
//! assert_eq!(c.mesh.num_vertices(), 4);
//! assert_eq!(c.report.welded_exact, 2);
//! assert_eq!(c.report.faces_flipped, 1);
//! assert_eq!(c.mesh.boundary_loops().len(), 1);
//! ```

use super::adjacency::{Csr, EdgeGroups, NONE, corners_by_vertex, sorted_edge_buckets};
use super::analyze::{double_area, first_with_same_position};
use super::{ManifoldMesh, RawMesh, TopologyError, bounding_box, vec3};
use crate::union_find::UnionFind;
use serde::Serialize;
use std::collections::{HashMap, VecDeque};

/// Which conditioning steps run, and their tolerances.
#[derive(Clone, Debug, PartialEq)]
pub struct ConditionOptions {
    /// Weld vertices at exactly the same position.
    /// Default: true.
    pub weld_exact: bool,
    /// Also weld vertices closer than this fraction of the bounding-box
    /// diagonal (e.g. `1e-6`). Default: None (off).
    pub weld_tolerance: Option<f64>,
    /// Drop faces with a repeated index (after welding) or a tiny area.
    /// Default: true.
    pub drop_degenerate: bool,
    /// Faces of area `<= min_area * diagonal^2` are degenerate.
    /// Default: 0.0 (only exactly zero area).
    pub min_area: f64,
    /// Drop faces with the same vertex set as an earlier face.
    /// Default: true.
    pub drop_duplicate: bool,
    /// Drop vertices used by no face. Default: true.
    pub drop_unreferenced: bool,
    /// Orient each component consistently (cutting non-orientable ones).
    /// Default: true.
    pub orient: bool,
    /// Turn each closed piece so that its signed volume is positive (normals
    /// outward). Default: true.
    pub outward: bool,
    /// Detach extra faces at non-manifold edges and split non-manifold
    /// vertices into one copy per fan. Default: true.
    pub split_non_manifold: bool,
}

impl Default for ConditionOptions {
    fn default() -> Self {
        ConditionOptions {
            weld_exact: true,
            weld_tolerance: None,
            drop_degenerate: true,
            min_area: 0.0,
            drop_duplicate: true,
            drop_unreferenced: true,
            orient: true,
            outward: true,
            split_non_manifold: true,
        }
    }
}

/// What each conditioning step did (counts are of the step's own input).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ConditionReport {
    /// Vertices in the input.
    pub vertices_in: usize,
    /// Faces in the input.
    pub faces_in: usize,
    /// Vertices merged into an earlier vertex at exactly the same position.
    pub welded_exact: usize,
    /// Vertices merged by the tolerance weld (on top of `welded_exact`).
    pub welded_tolerance: usize,
    /// The absolute weld distance used (0 when the tolerance weld is off).
    pub weld_distance: f64,
    /// Faces dropped for a repeated index (after welding).
    pub repeated_index_faces_removed: usize,
    /// Faces dropped for a (near) zero area.
    pub zero_area_faces_removed: usize,
    /// Faces dropped as duplicates of an earlier face.
    pub duplicate_faces_removed: usize,
    /// Vertices dropped because no face uses them (welded vertices not
    /// counted).
    pub unreferenced_vertices_removed: usize,
    /// Edges with more than two faces (after the steps above).
    pub non_manifold_edges: usize,
    /// Faces detached from a non-manifold edge (all but two per edge).
    pub faces_detached: usize,
    /// Faces whose orientation was reversed.
    pub faces_flipped: usize,
    /// Closed pieces turned outward as a whole (signed volume was negative).
    pub pieces_turned_outward: usize,
    /// Pieces (glued faces) that were not orientable.
    pub non_orientable_pieces: usize,
    /// Edges cut because the orientation contradicted itself around them.
    pub orientation_cuts: usize,
    /// Edges cut so that faces that are not glued share no edge.
    pub extra_cuts: usize,
    /// Vertices added by splitting non-manifold vertices into fans.
    pub vertices_split: usize,
    /// Vertices in the result.
    pub vertices_out: usize,
    /// Faces in the result.
    pub faces_out: usize,
}

/// The result of [`condition`].
#[derive(Clone, Debug)]
pub struct Conditioned {
    /// The validated mesh.
    pub mesh: ManifoldMesh,
    /// For each vertex of `mesh` (#V), its vertex in the [`RawMesh`] (the
    /// welded representative: the smallest index of its group).
    pub original_vertex: Vec<u32>,
    /// For each face of `mesh` (#F), its face in the [`RawMesh`].
    pub original_face: Vec<u32>,
    /// What each step did.
    pub report: ConditionReport,
}

/// Why a soup could not be conditioned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ConditionError {
    /// A vertex position is NaN or infinite. Fix: repair or re-export the file.
    #[error("vertex {vertex} has a non-finite coordinate; fix or re-export the mesh")]
    NonFinitePosition {
        /// The vertex at fault.
        vertex: u32,
    },
    /// A vertex coordinate is beyond [`MAX_COORDINATE`] in magnitude:
    /// squared distances and areas would overflow. Fix: rescale the mesh.
    #[error(
        "vertex {vertex} has a coordinate of {value:e}, beyond 1e30 in magnitude (distances would overflow); rescale the mesh"
    )]
    HugePosition {
        /// The vertex at fault.
        vertex: u32,
        /// Its coordinate of largest magnitude.
        value: f64,
    },
    /// A face refers to a vertex that does not exist.
    #[error("face {face} refers to vertex {vertex}, but the mesh has only {vertices} vertices")]
    IndexOutOfRange {
        /// The face at fault.
        face: u32,
        /// The index it holds.
        vertex: u32,
        /// The number of vertices.
        vertices: usize,
    },
    /// No face is left (the input had none, or all were degenerate or
    /// duplicates).
    #[error(
        "no usable face left ({faces_in} faces read, all empty, degenerate or duplicate); check the file"
    )]
    NoFaces {
        /// Faces in the input.
        faces_in: usize,
    },
    /// A weld tolerance that is negative or not finite.
    #[error("weld tolerance {0} must be a finite number >= 0")]
    BadTolerance(f64),
    /// The result is still not a manifold: a step was switched off (or, with
    /// every step on, a bug: please report it).
    #[error("the conditioned mesh is not manifold: {0}")]
    Topology(#[from] TopologyError),
}

/// Conditions a raw soup into a [`ManifoldMesh`] (see the module doc for the
/// steps).
///
/// # Errors
/// [`ConditionError`]: non-finite positions, indices out of range, no face
/// left, a bad tolerance, or a problem left by a step switched off.
pub fn condition(raw: &RawMesh, opts: &ConditionOptions) -> Result<Conditioned, ConditionError> {
    let mut report = ConditionReport {
        vertices_in: raw.positions.len(),
        faces_in: raw.faces.len(),
        ..Default::default()
    };
    check_input(raw)?;
    let p = &raw.positions;
    let diag = bounding_box(p).map_or(0.0, |(lo, hi)| vec3::dist(lo, hi));
    let rep = weld(p, opts, diag, &mut report)?;
    let (faces, src) = clean_faces(raw, &rep, opts, diag, &mut report);
    if faces.is_empty() {
        return Err(ConditionError::NoFaces {
            faces_in: raw.faces.len(),
        });
    }
    let (mut glue, buckets) = glue(&faces, opts, &mut report);
    let mut flip = vec![false; faces.len()];
    if opts.orient {
        orient(p, &faces, &mut glue, &mut flip, opts.outward, &mut report);
    }
    let fans = split_fans(&faces, p.len(), &mut glue, opts, &mut report);
    let faces = Oriented { faces, flip, src };
    assemble(p, &rep, faces, fans, buckets, opts, report)
}

/// The largest coordinate magnitude accepted: its fourth power (products
/// of squared lengths, as in cotangent weights) stays far below
/// `f64::MAX`, and no real asset comes near it.
pub const MAX_COORDINATE: f64 = 1e30;

/// Finite positions of magnitude at most [`MAX_COORDINATE`], indices in
/// range, sizes within `u32`: what every computation on a raw soup needs
/// first.
pub(crate) fn check_input(raw: &RawMesh) -> Result<(), ConditionError> {
    let nv = raw.positions.len();
    let p = &raw.positions;
    if let Some(v) = p.iter().position(|q| !q.iter().all(|c| c.is_finite())) {
        return Err(ConditionError::NonFinitePosition { vertex: v as u32 });
    }
    if let Some(v) = p
        .iter()
        .position(|q| q.iter().any(|c| c.abs() > MAX_COORDINATE))
    {
        let value = p[v]
            .into_iter()
            .max_by(|a, b| a.abs().total_cmp(&b.abs()))
            .unwrap_or(0.0);
        return Err(ConditionError::HugePosition {
            vertex: v as u32,
            value,
        });
    }
    for (f, t) in raw.faces.iter().enumerate() {
        if let Some(&v) = t.iter().find(|&&v| v as usize >= nv) {
            return Err(ConditionError::IndexOutOfRange {
                face: f as u32,
                vertex: v,
                vertices: nv,
            });
        }
    }
    if nv >= NONE as usize || 3 * raw.faces.len() >= NONE as usize {
        return Err(TopologyError::TooLarge(nv.max(3 * raw.faces.len())).into());
    }
    Ok(())
}

/// Steps 1-2: the welded representative of every vertex, #V (the
/// smallest index of its group).
fn weld(
    p: &[[f64; 3]],
    opts: &ConditionOptions,
    diag: f64,
    report: &mut ConditionReport,
) -> Result<Vec<u32>, ConditionError> {
    let exact: Vec<u32> = if opts.weld_exact {
        first_with_same_position(p)
    } else {
        (0..p.len() as u32).collect()
    };
    report.welded_exact = exact
        .iter()
        .enumerate()
        .filter(|&(v, &r)| r as usize != v)
        .count();
    Ok(match opts.weld_tolerance {
        Some(t) if !(t.is_finite() && t >= 0.0) => return Err(ConditionError::BadTolerance(t)),
        Some(t) if t * diag > 0.0 => {
            report.weld_distance = t * diag;
            let rep = weld_grid(p, &exact, t * diag);
            report.welded_tolerance = rep.iter().zip(&exact).filter(|(r, e)| r != e).count();
            rep
        }
        _ => exact,
    })
}

/// Steps 3-4: the welded faces without the degenerate and duplicate ones,
/// and the input face of each.
fn clean_faces(
    raw: &RawMesh,
    rep: &[u32],
    opts: &ConditionOptions,
    diag: f64,
    report: &mut ConditionReport,
) -> (Vec<[u32; 3]>, Vec<u32>) {
    let p = &raw.positions;
    let mut faces: Vec<[u32; 3]> = Vec::with_capacity(raw.faces.len());
    let mut src: Vec<u32> = Vec::with_capacity(raw.faces.len());
    let min2 = 2.0 * opts.min_area * diag * diag;
    for (f, t) in raw.faces.iter().enumerate() {
        let t = t.map(|v| rep[v as usize]);
        if opts.drop_degenerate {
            if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
                report.repeated_index_faces_removed += 1;
                continue;
            }
            if double_area(p, &t) <= min2 {
                report.zero_area_faces_removed += 1;
                continue;
            }
        }
        faces.push(t);
        src.push(f as u32);
    }
    if opts.drop_duplicate {
        let keep = first_of_each_vertex_set(&faces, p.len());
        report.duplicate_faces_removed = keep.iter().filter(|&&k| !k).count();
        let mut i = 0;
        faces.retain(|_| {
            i += 1;
            keep[i - 1]
        });
        let mut i = 0;
        src.retain(|_| {
            i += 1;
            keep[i - 1]
        });
    }
    (faces, src)
}

/// Per face (#F): false when an earlier face has the same vertex set.
/// Faces grouped by their smallest vertex (a counting sort, faces in
/// increasing order), then each group sorted by the other two.
fn first_of_each_vertex_set(faces: &[[u32; 3]], nv: usize) -> Vec<bool> {
    let sorted: Vec<[u32; 3]> = faces
        .iter()
        .map(|t| {
            let mut k = *t;
            k.sort_unstable();
            k
        })
        .collect();
    let by_lowest = Csr::by_key(nv, sorted.iter().enumerate().map(|(f, k)| (k[0], f as u32)));
    let mut keep = vec![true; faces.len()];
    let mut group: Vec<(u32, u32, u32)> = Vec::new();
    for v in 0..nv {
        let fs = by_lowest.bucket(v);
        if fs.len() < 2 {
            continue;
        }
        group.clear();
        group.extend(fs.iter().map(|&f| {
            let k = sorted[f as usize];
            (k[1], k[2], f)
        }));
        group.sort_unstable();
        for w in group.windows(2) {
            if (w[0].0, w[0].1) == (w[1].0, w[1].1) {
                keep[w[1].2 as usize] = false;
            }
        }
    }
    keep
}

/// Step 5: per half-edge (#3F), the half-edge it is glued to (NONE when
/// none), and the sorted half-edge buckets it was read from.
fn glue(
    faces: &[[u32; 3]],
    opts: &ConditionOptions,
    report: &mut ConditionReport,
) -> (Vec<u32>, Csr<u64>) {
    let mut glue = vec![NONE; 3 * faces.len()];
    let buckets = sorted_edge_buckets(faces);
    for g in
        (0..buckets.len()).flat_map(|lo| buckets.bucket(lo).chunk_by(|a, b| a >> 32 == b >> 32))
    {
        if g.len() > 2 {
            report.non_manifold_edges += 1;
            report.faces_detached += g.len() - 2;
            if !opts.split_non_manifold {
                continue;
            }
        }
        if g.len() >= 2 {
            glue[g[0] as u32 as usize] = g[1] as u32;
            glue[g[1] as u32 as usize] = g[0] as u32;
        }
    }
    (glue, buckets)
}

/// The output vertices of step 7: per corner (#3F) its new vertex, and per
/// new vertex its original (welded) vertex.
struct Fans {
    new_id: Vec<u32>,
    original_vertex: Vec<u32>,
}

/// Step 7: one vertex per fan of glued faces (or per vertex, with
/// `split_non_manifold` off), cutting one more edge where two faces that
/// are not glued still share an edge, until none does.
fn split_fans(
    faces: &[[u32; 3]],
    nv: usize,
    glue: &mut [u32],
    opts: &ConditionOptions,
    report: &mut ConditionReport,
) -> Fans {
    let nf = faces.len();
    let corners = corners_by_vertex(faces, nv);
    let mut fans = Fans {
        new_id: vec![NONE; 3 * nf],
        original_vertex: Vec::new(),
    };
    for _round in 0..=3 * nf {
        number_fans(faces, &corners, glue, opts.split_non_manifold, &mut fans);
        // Faces that share an edge without being glued exist only next to
        // a non-manifold edge or an orientation cut.
        if !opts.split_non_manifold || report.non_manifold_edges + report.orientation_cuts == 0 {
            break;
        }
        let cut = cut_shared_edges(faces, &fans.new_id, glue);
        report.extra_cuts += cut;
        if cut == 0 {
            break;
        }
    }
    fans
}

/// Numbers the corner classes into `fans`: corners are joined across glued
/// edges (or all corners of a vertex, without `split`); classes are
/// numbered by their vertex, then by their smallest corner.
fn number_fans(faces: &[[u32; 3]], corners: &Csr<u32>, glue: &[u32], split: bool, fans: &mut Fans) {
    let nf = faces.len();
    let mut uf = UnionFind::new(3 * nf);
    if split {
        for (h, &t) in glue.iter().enumerate() {
            if t == NONE || (t as usize) < h {
                continue;
            }
            let (f, g) = (h / 3, t as usize / 3);
            let k = h % 3;
            for c in [k, (k + 1) % 3] {
                let v = faces[f][c];
                let cg = faces[g].iter().position(|&w| w == v).unwrap_or(0);
                uf.union((3 * f + c) as u32, (3 * g + cg) as u32);
            }
        }
    } else {
        // One class per vertex: join every corner to the vertex's first.
        for v in 0..corners.len() {
            let cs = corners.bucket(v);
            for &c in cs.iter().skip(1) {
                uf.union(cs[0], c);
            }
        }
    }
    fans.new_id.fill(NONE);
    fans.original_vertex.clear();
    let mut root_id = vec![NONE; 3 * nf];
    for v in 0..corners.len() {
        for &c in corners.bucket(v) {
            let r = uf.find(c) as usize;
            if root_id[r] == NONE {
                root_id[r] = fans.original_vertex.len() as u32;
                fans.original_vertex.push(v as u32);
            }
            fans.new_id[c as usize] = root_id[r];
        }
    }
}

/// Where faces that are not glued share an edge of the split mesh
/// (`new_id`, per corner), cuts the side of each such face but one glued
/// pair (or the first) at the edge's smaller vertex. Returns the cuts.
fn cut_shared_edges(faces: &[[u32; 3]], new_id: &[u32], glue: &mut [u32]) -> usize {
    let split: Vec<[u32; 3]> = (0..faces.len())
        .map(|f| [new_id[3 * f], new_id[3 * f + 1], new_id[3 * f + 2]])
        .collect();
    let mut cut = 0;
    for g in EdgeGroups::new(&split).iter() {
        if g.len() == 1 || (g.len() == 2 && glue[g[0].1 as usize] == g[1].1) {
            continue;
        }
        // Faces of the group to detach: all but a glued pair (or the first).
        let pair = g
            .iter()
            .find(|e| g.iter().any(|o| glue[e.1 as usize] == o.1))
            .map(|e| (e.1, glue[e.1 as usize]));
        for (i, e) in g.iter().enumerate() {
            let h = e.1;
            let keep = match pair {
                Some((a, b)) => h == a || h == b,
                None => i == 0,
            };
            if keep {
                continue;
            }
            let (f, k) = (h as usize / 3, h as usize % 3);
            let (a, b) = (faces[f][k], faces[f][(k + 1) % 3]);
            // The face's other side at the smaller end of the edge.
            let other = if a < b {
                3 * f + (k + 2) % 3
            } else {
                3 * f + (k + 1) % 3
            };
            let t = glue[other];
            if t != NONE {
                glue[other] = NONE;
                glue[t as usize] = NONE;
                cut += 1;
            }
        }
    }
    cut
}

/// The kept faces after step 6: corners in the welded index space, whether
/// each is reversed, and each one's input face.
struct Oriented {
    faces: Vec<[u32; 3]>,
    flip: Vec<bool>,
    src: Vec<u32>,
}

/// Step 8: the output faces and positions, the unreferenced vertices
/// dropped (or kept), the [`ManifoldMesh`] built.
fn assemble(
    p: &[[f64; 3]],
    rep: &[u32],
    faces: Oriented,
    fans: Fans,
    buckets: Csr<u64>,
    opts: &ConditionOptions,
    mut report: ConditionReport,
) -> Result<Conditioned, ConditionError> {
    let nv = p.len();
    let nf = faces.faces.len();
    let Fans {
        new_id,
        mut original_vertex,
    } = fans;
    let mut out_faces: Vec<[u32; 3]> = Vec::with_capacity(nf);
    for f in 0..nf {
        let t = [new_id[3 * f], new_id[3 * f + 1], new_id[3 * f + 2]];
        out_faces.push(if faces.flip[f] { [t[0], t[2], t[1]] } else { t });
    }
    let mut used_orig = vec![false; nv];
    for &v in &original_vertex {
        used_orig[v as usize] = true;
    }
    let distinct_used = used_orig.iter().filter(|&&u| u).count();
    report.vertices_split = original_vertex.len() - distinct_used;
    let unreferenced: Vec<u32> = (0..nv as u32)
        .filter(|&v| rep[v as usize] == v && !used_orig[v as usize])
        .collect();
    report.unreferenced_vertices_removed = unreferenced.len();
    if !opts.drop_unreferenced {
        report.unreferenced_vertices_removed = 0;
        original_vertex.extend(&unreferenced);
    }
    let positions: Vec<[f64; 3]> = original_vertex.iter().map(|&v| p[v as usize]).collect();
    report.vertices_out = positions.len();
    report.faces_out = nf;
    let mesh = if report.vertices_split == 0 {
        let keyed = renumber_buckets(nv, &faces, &new_id, &original_vertex, &out_faces, buckets);
        ManifoldMesh::with_sorted_keys(positions, out_faces, keyed)?
    } else {
        drop(buckets);
        ManifoldMesh::new(positions, out_faces)?
    };
    Ok(Conditioned {
        mesh,
        original_vertex,
        original_face: faces.src,
        report,
    })
}

/// The glued half-edge buckets renumbered for the output mesh, when no
/// vertex was split. Each used vertex has one copy, numbered in increasing
/// order: the keys renumbered (and their sides turned where a face flips)
/// are the sorted keys of the result. Faces stay in order and an edge's
/// half-edges lie in distinct faces, so the order within an edge is kept.
fn renumber_buckets(
    nv: usize,
    faces: &Oriented,
    new_id: &[u32],
    original_vertex: &[u32],
    out_faces: &[[u32; 3]],
    buckets: Csr<u64>,
) -> Csr<u64> {
    let Csr {
        start: key_start,
        items: mut keyed,
    } = buckets;
    let mut to_new = vec![NONE; nv];
    for (c, &id) in new_id.iter().enumerate() {
        to_new[faces.faces[c / 3][c % 3] as usize] = id;
    }
    {
        use rayon::prelude::*;
        let flip = &faces.flip;
        keyed.par_iter_mut().for_each(|e| {
            let (hi, h) = ((*e >> 32) as usize, *e as u32);
            let f = h / 3;
            let h = if flip[f as usize] {
                3 * f + 2 - h % 3
            } else {
                h
            };
            *e = ((to_new[hi] as u64) << 32) | h as u64;
        });
    }
    // Buckets by the new smaller end: a vertex used by no face has an
    // empty bucket, so dropping it keeps the others' bounds.
    let total = keyed.len() as u32;
    let max_used = out_faces
        .iter()
        .flatten()
        .max()
        .map_or(0, |&m| m as usize + 1);
    let mut start: Vec<u32> = original_vertex[..max_used]
        .iter()
        .map(|&v| key_start.get(v as usize).copied().unwrap_or(total))
        .collect();
    start.push(total);
    Csr {
        start,
        items: keyed,
    }
}

/// Greedy grid weld: each vertex (in index order) that `exact` keeps joins
/// the earliest kept vertex within `dist`, or is kept itself.
fn weld_grid(p: &[[f64; 3]], exact: &[u32], dist: f64) -> Vec<u32> {
    let cell = |q: &[f64; 3]| q.map(|c| (c / dist).floor() as i64);
    let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    let mut rep = vec![0u32; p.len()];
    for v in 0..p.len() {
        if exact[v] as usize != v {
            rep[v] = rep[exact[v] as usize];
            continue;
        }
        let c = cell(&p[v]);
        let mut best = NONE;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let key = [
                        c[0].saturating_add(dx),
                        c[1].saturating_add(dy),
                        c[2].saturating_add(dz),
                    ];
                    if let Some(list) = grid.get(&key) {
                        for &u in list {
                            if u < best && vec3::dist(p[u as usize], p[v]) <= dist {
                                best = u;
                            }
                        }
                    }
                }
            }
        }
        if best == NONE {
            rep[v] = v as u32;
            grid.entry(c).or_default().push(v as u32);
        } else {
            rep[v] = best;
        }
    }
    rep
}

/// Step 6: BFS orientation over glued faces, cutting contradictions, then
/// turning each piece (outward when closed, fewest flips when open).
fn orient(
    p: &[[f64; 3]],
    faces: &[[u32; 3]],
    glue: &mut [u32],
    flip: &mut [bool],
    outward: bool,
    report: &mut ConditionReport,
) {
    let nf = faces.len();
    let from = |h: u32| faces[h as usize / 3][h as usize % 3];
    let centre = bounding_box(p).map_or([0.0; 3], |(lo, hi)| vec3::lerp(lo, hi, 0.5));
    let mut seen = vec![false; nf];
    let mut queue = VecDeque::new();
    let mut piece = Vec::new();
    for s in 0..nf {
        if seen[s] {
            continue;
        }
        seen[s] = true;
        flip[s] = false;
        queue.push_back(s as u32);
        piece.clear();
        let mut contradictions = 0;
        // Gathered while the search pops each face (its flip is final
        // then): an open side, the signed volume (summed in pop order),
        // the flipped faces.
        let mut open = false;
        let mut vol = 0.0;
        let mut flips = 0;
        while let Some(f) = queue.pop_front() {
            piece.push(f);
            let ff = flip[f as usize];
            flips += ff as usize;
            if outward {
                let [a, b, c] = faces[f as usize].map(|v| vec3::sub(p[v as usize], centre));
                let d = vec3::dot(a, vec3::cross(b, c));
                vol += if ff { -d } else { d };
            }
            for k in 0..3 {
                let h = 3 * f + k;
                let t = glue[h as usize];
                if t == NONE {
                    open = true;
                    continue;
                }
                let g = (t / 3) as usize;
                let want = ff ^ (from(h) == from(t));
                if !seen[g] {
                    seen[g] = true;
                    flip[g] = want;
                    queue.push_back(g as u32);
                } else if flip[g] != want {
                    glue[h as usize] = NONE;
                    glue[t as usize] = NONE;
                    contradictions += 1;
                }
            }
        }
        report.orientation_cuts += contradictions;
        if contradictions > 0 {
            report.non_orientable_pieces += 1;
        }
        // A cut opens two sides of the piece; otherwise every side was
        // glued when its face was popped, and only cuts unglue.
        let closed = !open && contradictions == 0;
        let mut turn = None;
        if closed && outward && vol != 0.0 {
            turn = Some(vol < 0.0);
        }
        let turn = turn.unwrap_or(2 * flips > piece.len());
        if turn {
            for &f in &piece {
                flip[f as usize] = !flip[f as usize];
            }
        }
        let flipped = if turn { piece.len() - flips } else { flips };
        if closed && outward && 2 * flipped > piece.len() {
            report.pieces_turned_outward += 1;
        }
        report.faces_flipped += flipped;
    }
}
