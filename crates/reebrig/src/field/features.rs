//! Feature points: the vertices where the harmonic field is pinned (its
//! extrema: the tips of the limbs), found automatically or given by the
//! user (seed 2.3.2, 2.3.3; DESIGN "Field").
//!
//! Place in the pipeline: `mesh -> field`; the result feeds
//! [`super::harmonic`] through [`FeatureSet::constraints`].
//!
//! # Method
//! Every connected component is handled on its own: it gets one source and
//! its own tips.
//! - Source ([`default_source`]): the vertex farthest (Dijkstra) from the
//!   vertex nearest (Euclidean) to the component's centroid (seed 2.3.2).
//! - [`FeatureMethod::LocalMaxima`]: the vertices that are local maxima of
//!   the Dijkstra distance from the source (under the total order value then
//!   id) and, moreover, the largest value within geodesic distance `r` of
//!   themselves (`r = cluster_radius * diagonal`). This is the clustering of
//!   seed 2.3.3 (one point per cluster, the farthest from the source): two
//!   accepted tips are always more than `r` apart.
//! - [`FeatureMethod::Diameter`]: with `a` the default source and `b` the
//!   vertex farthest from `a` (the ends of the shape's diameter), the tips
//!   of the distance from `a` that have a tip of the distance from `b`
//!   within `r` (points extremal for both, Tierny et al. 2006), plus `b`;
//!   the source is `a`.
//! - User vertex ids ([`user_features`]), or 3-D points snapped to the
//!   nearest vertex of the nearest triangle ([`snap_points`]). The source of
//!   a component is the user's `source` if it lies on it, else the first
//!   listed feature on it.
//!
//! # Boundary values (seed 2.3.3)
//! [`BoundaryValues::Distance`] (default): 0 at the source, each tip its
//! Dijkstra distance from the source of its component (longer limbs get
//! larger values: lower gradients on short branches, which the seed finds
//! better). [`BoundaryValues::Ones`]: 0 at the source, 1 at every tip.
//!
//! # Errors
//! [`FieldError::FeatureOutOfRange`], [`FieldError::DuplicateFeature`],
//! [`FieldError::PointFarFromSurface`].
//!
//! ```
//! use reebrig::field::features::{auto_features, FeatureOptions};
//! let m = reebrig::shapes::icosphere(1.0, 3);
//! let f = auto_features(&m, None, &FeatureOptions::default()).unwrap();
//! assert_eq!(f.sources.len(), 1);
//! assert!(!f.tips.is_empty());
//! ```
//!
//! # Knobs
//! | knob | raise it when | lower it when |
//! |---|---|---|
//! | [`FeatureOptions::cluster_radius`] (0.05) | bumps and noise become tips | short limbs (ears, fingers) are missed |
//! | [`FeatureOptions::method`] | | |
#![allow(clippy::neg_cmp_op_on_partial_ord)] // `!(x > t)` is the NaN-safe test

use super::FieldError;
use super::distance::EdgeGraph;
use crate::mesh::{ManifoldMesh, VertexId, vec3};

/// How automatic tips are found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FeatureMethod {
    /// Local maxima of the distance from the source, clustered.
    #[default]
    LocalMaxima,
    /// Points extremal for the distances from both ends of the diameter.
    Diameter,
}

/// Options of [`auto_features`].
#[derive(Clone, Debug, PartialEq)]
pub struct FeatureOptions {
    /// Which detector. Default: [`FeatureMethod::LocalMaxima`].
    pub method: FeatureMethod,
    /// Clustering radius, relative to the bounding-box diagonal. Default: 0.05.
    pub cluster_radius: f64,
}

impl Default for FeatureOptions {
    fn default() -> Self {
        FeatureOptions {
            method: FeatureMethod::LocalMaxima,
            cluster_radius: 0.05,
        }
    }
}

/// Values given to the feature points.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BoundaryValues {
    /// 0 at the source, the tip's distance from the source elsewhere.
    #[default]
    Distance,
    /// 0 at the source, 1 at every tip.
    Ones,
}

/// Feature points: one source per component and the tips.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FeatureSet {
    /// One source per component, in component order.
    pub sources: Vec<VertexId>,
    /// The other feature points, sorted by vertex id.
    pub tips: Vec<VertexId>,
}

impl FeatureSet {
    /// Sources and tips, sorted by vertex id.
    pub fn all(&self) -> Vec<VertexId> {
        let mut v: Vec<VertexId> = self.sources.iter().chain(&self.tips).copied().collect();
        v.sort_unstable();
        v
    }

    /// True when `v` is a source or a tip.
    pub fn contains(&self, v: VertexId) -> bool {
        self.sources.contains(&v) || self.tips.binary_search(&v).is_ok()
    }

    /// The Dirichlet constraints of the harmonic field: sources first (value
    /// 0), then tips in id order.
    ///
    /// # Errors
    /// [`FieldError::FeatureOutOfRange`] if a vertex is not in `mesh`.
    pub fn constraints(
        &self,
        mesh: &ManifoldMesh,
        values: BoundaryValues,
    ) -> Result<Vec<(VertexId, f64)>, FieldError> {
        let d = match values {
            BoundaryValues::Distance => Some(EdgeGraph::new(mesh).dijkstra(&self.sources)?),
            BoundaryValues::Ones => None,
        };
        let mut out: Vec<(VertexId, f64)> = self.sources.iter().map(|s| (*s, 0.0)).collect();
        for (k, t) in self.tips.iter().enumerate() {
            if t.idx() >= mesh.num_vertices() {
                return Err(FieldError::FeatureOutOfRange {
                    index: self.sources.len() + k,
                    vertex: t.0 as u64,
                    vertices: mesh.num_vertices(),
                });
            }
            let v = match &d {
                Some(d) => d[t.idx()],
                None => 1.0,
            };
            // A tip on a component without source (cannot happen through
            // this module's constructors): keep the solve finite.
            out.push((*t, if v.is_finite() { v } else { 1.0 }));
        }
        Ok(out)
    }
}

/// Per component: its vertices in increasing id.
fn component_vertices(mesh: &ManifoldMesh) -> Vec<Vec<u32>> {
    let mut out = vec![Vec::new(); mesh.components().len()];
    for (v, c) in mesh.component_ids().iter().enumerate() {
        out[*c as usize].push(v as u32);
    }
    out
}

/// The vertex of `vertices` nearest to their centroid (ties: smallest id).
fn nearest_to_centroid(mesh: &ManifoldMesh, vertices: &[u32]) -> u32 {
    let mut c = [0.0; 3];
    for v in vertices {
        c = vec3::add(c, mesh.position(VertexId(*v)));
    }
    c = vec3::scale(c, 1.0 / vertices.len().max(1) as f64);
    let mut best = (f64::INFINITY, u32::MAX);
    for &v in vertices {
        let d = vec3::dist(mesh.position(VertexId(v)), c);
        if d < best.0 {
            best = (d, v);
        }
    }
    best.1
}

/// The vertex of `vertices` with the largest `d` (ties: smallest id).
fn farthest(d: &[f64], vertices: &[u32]) -> u32 {
    let mut best = (f64::NEG_INFINITY, u32::MAX);
    for &v in vertices {
        if d[v as usize] > best.0 {
            best = (d[v as usize], v);
        }
    }
    best.1
}

/// The deterministic source of component `component`: the vertex farthest
/// (Dijkstra) from the vertex nearest to the centroid (seed 2.3.2).
pub fn default_source(mesh: &ManifoldMesh, graph: &EdgeGraph, component: usize) -> VertexId {
    let vs = &component_vertices(mesh)[component];
    default_source_of(mesh, graph, vs)
}

fn default_source_of(mesh: &ManifoldMesh, graph: &EdgeGraph, vs: &[u32]) -> VertexId {
    let c = nearest_to_centroid(mesh, vs);
    let d = graph
        .dijkstra(&[VertexId(c)])
        .expect("the centroid vertex is in range");
    VertexId(farthest(&d, vs))
}

/// Tips of `d` on `vs`: link-local maxima that are also the largest within
/// geodesic distance `r` (module doc), by decreasing `d`.
fn tips_of(graph: &EdgeGraph, d: &[f64], vs: &[u32], r: f64) -> Vec<u32> {
    let above = |a: u32, b: u32| {
        d[a as usize]
            .total_cmp(&d[b as usize])
            .then(a.cmp(&b))
            .is_gt()
    };
    let mut cand: Vec<u32> = vs
        .iter()
        .copied()
        .filter(|&v| d[v as usize].is_finite() && graph.neighbours(v).all(|(w, _)| above(v, w)))
        .collect();
    cand.sort_unstable_by(|a, b| d[*b as usize].total_cmp(&d[*a as usize]).then(a.cmp(b)));
    cand.into_iter()
        .filter(|&m| graph.within(m, r, |w, _| !above(w, m)))
        .collect()
}

/// Automatic feature points on every component (module doc). `source`:
/// the user's source, used for its component instead of the default one
/// (ignored with [`FeatureMethod::Diameter`], whose source is the end of
/// the diameter).
///
/// # Errors
/// [`FieldError::FeatureOutOfRange`] when `source` is not a vertex.
pub fn auto_features(
    mesh: &ManifoldMesh,
    source: Option<VertexId>,
    opts: &FeatureOptions,
) -> Result<FeatureSet, FieldError> {
    let n = mesh.num_vertices();
    if let Some(s) = source
        && s.idx() >= n
    {
        return Err(FieldError::FeatureOutOfRange {
            index: 0,
            vertex: s.0 as u64,
            vertices: n,
        });
    }
    let graph = EdgeGraph::new(mesh);
    let r = opts.cluster_radius.max(0.0) * mesh.diagonal();
    let mut sources = Vec::new();
    let mut tips = Vec::new();
    for (c, vs) in component_vertices(mesh).iter().enumerate() {
        let user = source.filter(|s| mesh.component_of(*s) == c);
        let (s, mut t) = match opts.method {
            FeatureMethod::LocalMaxima => {
                let s = user.unwrap_or_else(|| default_source_of(mesh, &graph, vs));
                let d = graph.dijkstra(&[s])?;
                (s, tips_of(&graph, &d, vs, r))
            }
            FeatureMethod::Diameter => {
                let a = default_source_of(mesh, &graph, vs);
                let da = graph.dijkstra(&[a])?;
                let b = farthest(&da, vs);
                let db = graph.dijkstra(&[VertexId(b)])?;
                let ta = tips_of(&graph, &da, vs, r);
                let tb = tips_of(&graph, &db, vs, r);
                let mut near_b = vec![false; n];
                for &m in &tb {
                    graph.within(m, r, |w, _| {
                        near_b[w as usize] = true;
                        true
                    });
                }
                let mut t: Vec<u32> = ta.into_iter().filter(|m| near_b[*m as usize]).collect();
                if !t.contains(&b) {
                    t.push(b);
                }
                (a, t)
            }
        };
        t.retain(|v| *v != s.0);
        sources.push(s);
        tips.extend(t.into_iter().map(VertexId));
    }
    tips.sort_unstable();
    tips.dedup();
    Ok(FeatureSet { sources, tips })
}

/// Feature points given as vertex ids. The source of each component is
/// `source` if it lies on it (added if not listed), else the first listed
/// feature on it; a component with no feature gets none (the harmonic
/// solver then names it in [`FieldError::UnconstrainedComponent`]).
///
/// # Errors
/// [`FieldError::FeatureOutOfRange`] (also for `source`, reported with
/// index = the list length), [`FieldError::DuplicateFeature`].
pub fn user_features(
    mesh: &ManifoldMesh,
    vertices: &[VertexId],
    source: Option<VertexId>,
) -> Result<FeatureSet, FieldError> {
    let n = mesh.num_vertices();
    let mut seen = std::collections::HashMap::new();
    for (k, v) in vertices.iter().enumerate() {
        if v.idx() >= n {
            return Err(FieldError::FeatureOutOfRange {
                index: k,
                vertex: v.0 as u64,
                vertices: n,
            });
        }
        if let Some(first) = seen.insert(*v, k) {
            return Err(FieldError::DuplicateFeature {
                vertex: v.0,
                first,
                second: k,
            });
        }
    }
    if let Some(s) = source
        && s.idx() >= n
    {
        return Err(FieldError::FeatureOutOfRange {
            index: vertices.len(),
            vertex: s.0 as u64,
            vertices: n,
        });
    }
    let nc = mesh.components().len();
    let mut src: Vec<Option<VertexId>> = vec![None; nc];
    if let Some(s) = source {
        src[mesh.component_of(s)] = Some(s);
    }
    for v in vertices {
        let c = mesh.component_of(*v);
        if src[c].is_none() {
            src[c] = Some(*v);
        }
    }
    let sources: Vec<VertexId> = src.into_iter().flatten().collect();
    let mut tips: Vec<VertexId> = vertices
        .iter()
        .copied()
        .filter(|v| !sources.contains(v))
        .collect();
    tips.sort_unstable();
    Ok(FeatureSet { sources, tips })
}

/// Closest point to `p` on triangle `abc` (Ericson, Real-Time Collision
/// Detection 5.1.5).
fn closest_on_triangle(p: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> [f64; 3] {
    use vec3::{add, dot, scale, sub};
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ap = sub(p, a);
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = sub(p, b);
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return add(a, scale(ab, v));
    }
    let cp = sub(p, c);
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return add(a, scale(ac, w));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return add(b, scale(sub(c, b), w));
    }
    let denom = va + vb + vc;
    if !(denom.abs() > 0.0) {
        return a;
    }
    let v = vb / denom;
    let w = vc / denom;
    add(a, add(scale(ab, v), scale(ac, w)))
}

/// Snaps 3-D points to the surface: for each point, the nearest triangle
/// (brute force, O(F) per point; ties: smallest face id), then its corner
/// nearest to the closest point. `tolerance` is relative to the diagonal.
///
/// # Errors
/// [`FieldError::PointFarFromSurface`] when a point is farther than
/// `tolerance * diagonal` from the surface (or not finite).
pub fn snap_points(
    mesh: &ManifoldMesh,
    points: &[[f64; 3]],
    tolerance: f64,
) -> Result<Vec<VertexId>, FieldError> {
    let tol = tolerance * mesh.diagonal();
    let pos = mesh.positions();
    let mut out = Vec::with_capacity(points.len());
    for (k, p) in points.iter().enumerate() {
        let mut best = (f64::INFINITY, [0.0; 3], 0usize);
        for (f, t) in mesh.faces().iter().enumerate() {
            let q = closest_on_triangle(
                *p,
                pos[t[0] as usize],
                pos[t[1] as usize],
                pos[t[2] as usize],
            );
            let d = vec3::dist(*p, q);
            if d < best.0 {
                best = (d, q, f);
            }
        }
        if !(best.0 <= tol) {
            return Err(FieldError::PointFarFromSurface {
                index: k,
                point: *p,
                distance: best.0,
                tolerance: tol,
            });
        }
        let t = mesh.faces()[best.2];
        let v = *t
            .iter()
            .min_by(|a, b| {
                vec3::dist(pos[**a as usize], best.1)
                    .total_cmp(&vec3::dist(pos[**b as usize], best.1))
                    .then(a.cmp(b))
            })
            .expect("three corners");
        out.push(VertexId(v));
    }
    Ok(out)
}
