//! The contour query (DESIGN "Contours", seed 4.1): the contour of one arc
//! at one level, as a polyline, with its length and its length-weighted
//! centroid.
//!
//! **Method.** The level `t` cuts the total order after the last vertex of
//! value `<= t`; a mesh edge *crosses* the level when one end is at or below
//! it (value `<= t`) and the other above (value `> t`): the same
//! tie-breaking as the sweep. A crossing edge of the arc's contour comes from
//! the augmentation: the upper edges of the arc's highest vertex below the
//! level, or, when the arc has no vertex below the level (in particular when
//! it has no vertex at all), the arc's seed edge in the star of its lower
//! node ([`super::Arc::seed`]). Between that vertex (or node) and the level
//! no vertex of the arc is swept, so the contour keeps these edges. From
//! there the contour is walked face to face (each crossed triangle has
//! exactly two crossing edges) until it closes, or, on a surface with
//! boundary, in both directions until it reaches the boundary.
//!
//! **Conventions.** Points lie on the crossing edges, linearly
//! interpolated. A closed contour's last point joins its first. The
//! centroid weights each segment's midpoint by its length, so it does not
//! depend on how finely the mesh samples the contour; a contour of zero
//! length (all points on one vertex) gets the mean of its points.
//!
//! **Errors.** [`ContourError::NoSuchArc`], [`ContourError::LevelOutside`]
//! (the level must satisfy `f(from) <= t < f(to)`, best strictly inside);
//! [`ContourError::Internal`] when the walk does not close (a bug).
//!
//! **Cost.** O(log n + length of the contour).

use super::{ArcId, ReebGraph};
use crate::field::ScalarField;
use crate::mesh::{HalfEdge, ManifoldMesh, VertexId, vec3};

/// One contour.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Contour {
    /// The points, one per crossing edge, in walking order. #points by 3.
    pub points: Vec<[f64; 3]>,
    /// The crossing edge of each point as `[lower vertex, upper vertex]`.
    pub edges: Vec<[VertexId; 2]>,
    /// True for a closed polyline; false when both ends are on the boundary.
    pub closed: bool,
    /// Total length of the segments.
    pub length: f64,
    /// Length-weighted centroid of the segments.
    pub centroid: [f64; 3],
}

/// Why a contour query failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ContourError {
    /// The arc id is not in the graph.
    #[error("arc {arc} does not exist: the graph has {arcs} arcs")]
    NoSuchArc {
        /// The id asked for.
        arc: u32,
        /// Arcs in the graph.
        arcs: usize,
    },
    /// The level is not in the arc's range. Fix: ask for a level with
    /// `low <= level < high`.
    #[error("level {level} is outside arc {arc}'s range [{low}, {high})")]
    LevelOutside {
        /// The arc.
        arc: u32,
        /// The level asked for.
        level: f64,
        /// Value of the arc's lower node.
        low: f64,
        /// Value of the arc's upper node.
        high: f64,
    },
    /// The walk along the contour failed.
    #[error("internal error in the contour query: {message}; this is a bug, please report it")]
    Internal {
        /// What went wrong.
        message: String,
    },
}

/// The contour of `arc` at `level`; `graph` must be the Reeb graph of `f`
/// on `mesh`.
///
/// ```
/// use reebrig::{field::ScalarField, reeb::{reeb_graph, contour, ArcId}, shapes::icosphere};
/// let m = icosphere(1.0, 3);
/// let f = ScalarField::new(m.positions().iter().map(|p| p[2] + 0.1 * p[0]).collect()).unwrap();
/// let g = reeb_graph(&m, &f).unwrap();
/// let c = contour(&m, &f, &g, ArcId(0), 0.0).unwrap();
/// assert!(c.closed && c.length > 5.0);
/// ```
///
/// # Errors
/// See the module doc.
pub fn contour(
    mesh: &ManifoldMesh,
    f: &ScalarField,
    graph: &ReebGraph,
    arc: ArcId,
    level: f64,
) -> Result<Contour, ContourError> {
    let a = graph.arcs.get(arc.idx()).ok_or(ContourError::NoSuchArc {
        arc: arc.0,
        arcs: graph.arcs.len(),
    })?;
    let (lo, hi) = (graph.node(a.from).value, graph.node(a.to).value);
    if !(lo <= level && level < hi) {
        return Err(ContourError::LevelOutside {
            arc: arc.0,
            level,
            low: lo,
            high: hi,
        });
    }
    let internal = |m: String| ContourError::Internal { message: m };
    // Ranks below the level: 0..cut.
    let cut = f.sorted().partition_point(|&v| f.value(v) <= level) as u32;
    let rank = f.ranks();
    let below = |v: VertexId| rank[v.idx()] < cut;
    // The starting edge (w, u) with w below and u above.
    let k = a.vertices.partition_point(|&v| rank[v.idx()] < cut);
    let (w, u) = if k > 0 {
        let w = a.vertices[k - 1];
        let u = mesh
            .one_ring(w)
            .find(|&u| rank[u.idx()] > rank[w.idx()])
            .ok_or_else(|| internal(format!("regular {w} has no upper neighbour")))?;
        (w, u)
    } else {
        (a.seed[0], a.seed[1])
    };
    if !below(w) || below(u) {
        return Err(internal(format!("start edge ({w}, {u}) does not cross")));
    }
    let start = half_edge_between(mesh, w, u)
        .ok_or_else(|| internal(format!("no half-edge between {w} and {u}")))?;
    let crosses = |h: HalfEdge| below(mesh.from(h)) != below(mesh.to(h));
    let limit = 3 * mesh.num_faces() + 2;
    // Walks from `h` through its face and onwards; returns the half-edges
    // met after `h` and whether the walk came back to `stop`.
    let walk = |h0: HalfEdge, stop: HalfEdge| -> Result<(Vec<HalfEdge>, bool), ContourError> {
        let mut out = Vec::new();
        let mut h = h0;
        for _ in 0..limit {
            let n = mesh.next(h);
            let e = if crosses(n) { n } else { mesh.prev(h) };
            if !crosses(e) {
                return Err(internal("a crossed face with one crossing edge".into()));
            }
            match mesh.twin(e) {
                None => {
                    out.push(e);
                    return Ok((out, false));
                }
                Some(t) if t == stop => return Ok((out, true)),
                Some(t) => {
                    out.push(t);
                    h = t;
                }
            }
        }
        Err(internal("the contour walk does not end".into()))
    };
    let (fwd, closed) = walk(start, start)?;
    let mut hs = Vec::new();
    if !closed && let Some(t) = mesh.twin(start) {
        let (back, _) = walk(t, t)?;
        hs.extend(back.into_iter().rev());
    }
    hs.push(start);
    hs.extend(fwd);
    let mut points = Vec::with_capacity(hs.len());
    let mut edges = Vec::with_capacity(hs.len());
    for h in hs {
        let (mut p, mut q) = (mesh.from(h), mesh.to(h));
        if !below(p) {
            std::mem::swap(&mut p, &mut q);
        }
        let (fp, fq) = (f.value(p), f.value(q));
        let s = if fq > fp {
            ((level - fp) / (fq - fp)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        points.push(vec3::lerp(mesh.position(p), mesh.position(q), s));
        edges.push([p, q]);
    }
    let (length, centroid) = length_and_centroid(&points, closed);
    Ok(Contour {
        points,
        edges,
        closed,
        length,
        centroid,
    })
}

/// A half-edge joining `a` and `b` (either direction).
fn half_edge_between(mesh: &ManifoldMesh, a: VertexId, b: VertexId) -> Option<HalfEdge> {
    let mut last = None;
    for h in mesh.outgoing(a) {
        if mesh.to(h) == b {
            return Some(h);
        }
        last = Some(h);
    }
    let p = mesh.prev(last?);
    (mesh.from(p) == b).then_some(p)
}

/// Length and length-weighted centroid of a polyline.
pub fn length_and_centroid(points: &[[f64; 3]], closed: bool) -> (f64, [f64; 3]) {
    let n = points.len();
    let segs = if closed { n } else { n.saturating_sub(1) };
    let mut len = 0.0;
    let mut acc = [0.0; 3];
    for i in 0..segs {
        let (p, q) = (points[i], points[(i + 1) % n]);
        let l = vec3::dist(p, q);
        len += l;
        acc = vec3::add(acc, vec3::scale(vec3::lerp(p, q, 0.5), l));
    }
    let c = if len > 0.0 {
        vec3::scale(acc, 1.0 / len)
    } else if n > 0 {
        let s = points.iter().fold([0.0; 3], |s, p| vec3::add(s, *p));
        vec3::scale(s, 1.0 / n as f64)
    } else {
        [0.0; 3]
    };
    (len, c)
}
