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
//! - [`FeatureMethod::LocalMaxima`]: the local maxima of the Dijkstra
//!   distance `d` from the source (under the total order value then id)
//!   whose persistence is at least `min_persistence * diagonal` (0-dim
//!   persistence of the superlevel sets of `d` by union-find: a maximum on
//!   a bump of the body dies quickly, the tip of a limb survives for the
//!   limb's length), then clustered as seed 2.3.3 asks: by decreasing `d`,
//!   a tip is kept only if no kept tip lies within geodesic distance
//!   `r = cluster_radius * diagonal` (one point per cluster, the farthest
//!   from the source).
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
//! | [`FeatureOptions::min_persistence`] (0.02) | bumps of the body become tips | short limbs are missed |
#![allow(clippy::neg_cmp_op_on_partial_ord)] // `!(x > t)` is the NaN-safe test

use super::distance::EdgeGraph;
use super::{FieldError, check_vertex};
use crate::mesh::{ManifoldMesh, VertexId, vec3};
use crate::union_find::UnionFind;

/// How automatic tips are found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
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
    /// Smallest persistence of a kept maximum (how far the distance must
    /// fall from it before a higher maximum is reached), relative to the
    /// diagonal. Default: 0.02.
    pub min_persistence: f64,
}

impl Default for FeatureOptions {
    fn default() -> Self {
        FeatureOptions {
            method: FeatureMethod::LocalMaxima,
            cluster_radius: 0.05,
            min_persistence: 0.02,
        }
    }
}

/// Values given to the feature points.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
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
        self.constraints_on(mesh, None, values)
    }

    /// [`FeatureSet::constraints`] with the edge graph of `mesh` already
    /// built (read only for [`BoundaryValues::Distance`]; `None` builds it).
    pub(crate) fn constraints_on(
        &self,
        mesh: &ManifoldMesh,
        graph: Option<&EdgeGraph>,
        values: BoundaryValues,
    ) -> Result<Vec<(VertexId, f64)>, FieldError> {
        let d = match (values, graph) {
            (BoundaryValues::Distance, Some(g)) => Some(g.dijkstra(&self.sources)?),
            (BoundaryValues::Distance, None) => Some(EdgeGraph::new(mesh).dijkstra(&self.sources)?),
            (BoundaryValues::Ones, _) => None,
        };
        self.constraints_from(mesh, d.as_deref())
    }

    /// The constraints with the geodesic distances from the sources given
    /// (`None`: [`BoundaryValues::Ones`]), as
    /// [`auto_features_with_distance`] returns them.
    pub(crate) fn constraints_from(
        &self,
        mesh: &ManifoldMesh,
        d: Option<&[f64]>,
    ) -> Result<Vec<(VertexId, f64)>, FieldError> {
        let mut out: Vec<(VertexId, f64)> = self.sources.iter().map(|s| (*s, 0.0)).collect();
        for (k, t) in self.tips.iter().enumerate() {
            check_vertex(self.sources.len() + k, *t, mesh.num_vertices())?;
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

/// Tips of `d` on `vs` (module doc): maxima of persistence at least
/// `min_pers`, then greedy clustering by decreasing `d` (a tip is dropped
/// when an accepted one lies within geodesic distance `r`).
fn tips_of(graph: &EdgeGraph, d: &[f64], vs: &[u32], r: f64, min_pers: f64) -> Vec<u32> {
    let pers = max_persistence(graph, d, vs);
    let mut cand: Vec<u32> = pers
        .iter()
        .filter(|(_, p)| *p >= min_pers)
        .map(|(v, _)| *v)
        .collect();
    cand.sort_unstable_by(|a, b| d[*b as usize].total_cmp(&d[*a as usize]).then(a.cmp(b)));
    let mut accepted: Vec<u32> = Vec::new();
    let mut is_tip = std::collections::HashSet::new();
    for m in cand {
        if graph.within(m, r, |w, _| !is_tip.contains(&w)) {
            is_tip.insert(m);
            accepted.push(m);
        }
    }
    accepted
}

/// Persistence of every local maximum of `d` on `vs` (superlevel-set
/// components by union-find, vertices by decreasing value then id; the
/// highest maximum of a component has infinite persistence). Returns
/// (maximum, persistence) pairs.
pub(crate) fn max_persistence(graph: &EdgeGraph, d: &[f64], vs: &[u32]) -> Vec<(u32, f64)> {
    let mut order: Vec<u32> = vs
        .iter()
        .copied()
        .filter(|v| d[*v as usize].is_finite())
        .collect();
    let key = |v: u32| (d[v as usize], v);
    order.sort_unstable_by(|a, b| {
        let (ka, kb) = (key(*a), key(*b));
        kb.0.total_cmp(&ka.0).then(kb.1.cmp(&ka.1))
    });
    // Union-find over the whole index space (vertices outside `vs` stay
    // unseen); per root: the maximum of its component. The root of a
    // merged set is the root of the component with the highest maximum.
    let mut uf = UnionFind::new(d.len());
    let mut seen = vec![false; d.len()];
    let mut top = vec![u32::MAX; d.len()];
    let higher = |a: u32, b: u32| {
        d[a as usize]
            .total_cmp(&d[b as usize])
            .then(a.cmp(&b))
            .is_gt()
    };
    let mut out = Vec::new();
    let mut roots: Vec<u32> = Vec::new();
    for &v in &order {
        seen[v as usize] = true;
        roots.clear();
        for (w, _) in graph.neighbours(v) {
            if seen[w as usize] && w != v {
                let r = uf.find(w);
                if !roots.contains(&r) {
                    roots.push(r);
                }
            }
        }
        if roots.is_empty() {
            top[v as usize] = v;
            continue;
        }
        // The component with the highest maximum survives.
        let mut best = roots[0];
        for &r in &roots[1..] {
            if higher(top[r as usize], top[best as usize]) {
                best = r;
            }
        }
        for &r in &roots {
            if r != best {
                let m = top[r as usize];
                out.push((m, d[m as usize] - d[v as usize]));
                uf.link(r, best);
            }
        }
        uf.link(v, best);
    }
    // Survivors: one per connected piece.
    let mut roots: Vec<u32> = order.iter().map(|v| uf.find(*v)).collect();
    roots.sort_unstable();
    roots.dedup();
    for r in roots {
        out.push((top[r as usize], f64::INFINITY));
    }
    out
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
    auto_features_on(mesh, &EdgeGraph::new(mesh), source, opts)
}

/// [`auto_features`] with the edge graph of `mesh` already built (the
/// rig keeps it across its passes).
pub(crate) fn auto_features_on(
    mesh: &ManifoldMesh,
    graph: &EdgeGraph,
    source: Option<VertexId>,
    opts: &FeatureOptions,
) -> Result<FeatureSet, FieldError> {
    Ok(auto_features_with_distance(mesh, graph, source, opts)?.0)
}

/// [`auto_features_on`] and, on a mesh of one component searched by
/// [`FeatureMethod::LocalMaxima`], the geodesic distances from its source
/// that the search computed (those [`FeatureSet::constraints`] reads for
/// [`BoundaryValues::Distance`]: not computed twice).
pub(crate) fn auto_features_with_distance(
    mesh: &ManifoldMesh,
    graph: &EdgeGraph,
    source: Option<VertexId>,
    opts: &FeatureOptions,
) -> Result<(FeatureSet, Option<Vec<f64>>), FieldError> {
    let n = mesh.num_vertices();
    if let Some(s) = source {
        check_vertex(0, s, n)?;
    }
    let r = opts.cluster_radius.max(0.0) * mesh.diagonal();
    let p = opts.min_persistence.max(0.0) * mesh.diagonal();
    let mut sources = Vec::new();
    let mut tips = Vec::new();
    let components = component_vertices(mesh);
    let mut kept = None;
    for (c, vs) in components.iter().enumerate() {
        let user = source.filter(|s| mesh.component_of(*s) == c);
        let (s, mut t) = match opts.method {
            FeatureMethod::LocalMaxima => {
                let s = user.unwrap_or_else(|| default_source_of(mesh, graph, vs));
                let d = graph.dijkstra(&[s])?;
                let t = tips_of(graph, &d, vs, r, p);
                if components.len() == 1 {
                    kept = Some(d);
                }
                (s, t)
            }
            FeatureMethod::Diameter => {
                let a = default_source_of(mesh, graph, vs);
                let da = graph.dijkstra(&[a])?;
                let b = farthest(&da, vs);
                let db = graph.dijkstra(&[VertexId(b)])?;
                let ta = tips_of(graph, &da, vs, r, p);
                let tb = tips_of(graph, &db, vs, r, p);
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
    Ok((FeatureSet { sources, tips }, kept))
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
        check_vertex(k, *v, n)?;
        if let Some(first) = seen.insert(*v, k) {
            return Err(FieldError::DuplicateFeature {
                vertex: v.0,
                first,
                second: k,
            });
        }
    }
    if let Some(s) = source {
        check_vertex(vertices.len(), s, n)?;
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
            let (q, _) = vec3::closest_on_triangle(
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::field::harmonic::{HarmonicOptions, harmonic_field};
    use crate::field::testutil::{SPIKES, spiky, transform};
    use crate::shapes::icosphere;

    /// The distances the search returns give the constraints of a fresh
    /// Dijkstra, bit for bit; two components: none returned.
    #[test]
    fn kept_distances_give_the_same_constraints() {
        let m = spiky(3);
        let g = EdgeGraph::new(&m);
        for source in [None, Some(VertexId(17))] {
            let opts = FeatureOptions::default();
            let (f, d) = auto_features_with_distance(&m, &g, source, &opts).unwrap();
            let fresh = f.constraints(&m, BoundaryValues::Distance).unwrap();
            let kept = f
                .constraints_from(&m, Some(&d.expect("one component")))
                .unwrap();
            assert_eq!(fresh, kept);
            assert_eq!(f, auto_features_on(&m, &g, source, &opts).unwrap());
        }
        let mut p = icosphere(1.0, 2).positions().to_vec();
        let mut t = icosphere(1.0, 2).faces().to_vec();
        let k = p.len() as u32;
        p.extend(
            icosphere(1.0, 2)
                .positions()
                .iter()
                .map(|q| vec3::add(*q, [5.0, 0.0, 0.0])),
        );
        t.extend(icosphere(1.0, 2).faces().iter().map(|f| f.map(|i| i + k)));
        let two = ManifoldMesh::new(p, t).unwrap();
        let g2 = EdgeGraph::new(&two);
        let (_, d) =
            auto_features_with_distance(&two, &g2, None, &FeatureOptions::default()).unwrap();
        assert!(d.is_none());
    }

    /// Index of the spike whose direction is nearest to `p`'s.
    fn spike_of(p: [f64; 3]) -> Option<usize> {
        let pn = vec3::scale(p, 1.0 / vec3::norm(p));
        SPIKES.iter().position(|(d, _)| {
            let dn = vec3::scale(*d, 1.0 / vec3::norm(*d));
            vec3::dot(pn, dn) > 0.97
        })
    }

    #[test]
    fn automatic_features_are_the_spike_tips() {
        let m = spiky(4);
        // The ball body (radius 1, diagonal about 9) has genuine maxima of
        // the distance between the spikes, of persistence about 0.26 = 0.03
        // diagonal: above the default threshold, below the spikes (> 1.5).
        let opts = FeatureOptions {
            min_persistence: 0.05,
            ..Default::default()
        };
        for method in [FeatureMethod::LocalMaxima, FeatureMethod::Diameter] {
            let f = auto_features(
                &m,
                None,
                &FeatureOptions {
                    method,
                    ..opts.clone()
                },
            )
            .unwrap();
            let mut hit: Vec<usize> = f
                .all()
                .iter()
                .map(|v| {
                    spike_of(m.position(*v))
                        .unwrap_or_else(|| panic!("{method:?}: {v} is on no spike"))
                })
                .collect();
            hit.sort_unstable();
            assert_eq!(
                hit,
                vec![0, 1, 2, 3, 4],
                "{method:?}: one feature per spike"
            );
        }
        // A user source on the body is kept, and the five tips still found.
        let body = (0..m.num_vertices() as u32)
            .map(VertexId)
            .find(|v| spike_of(m.position(*v)).is_none())
            .unwrap();
        let f = auto_features(&m, Some(body), &opts).unwrap();
        assert_eq!(f.sources, vec![body]);
        let mut hit: Vec<usize> = f
            .tips
            .iter()
            .filter_map(|v| spike_of(m.position(*v)))
            .collect();
        hit.sort_unstable();
        assert_eq!(hit, vec![0, 1, 2, 3, 4]);
    }

    #[test]
    fn features_and_field_survive_rotation_and_scaling() {
        let m = spiky(3);
        let opts = FeatureOptions::default();
        let f = auto_features(&m, None, &opts).unwrap();
        let cons = f.constraints(&m, BoundaryValues::Distance).unwrap();
        let u = harmonic_field(&m, &cons, &HarmonicOptions::default()).unwrap();
        let s = 2.5;
        let t = transform(&m, s);
        let ft = auto_features(&t, None, &opts).unwrap();
        assert_eq!(f, ft);
        let ct = ft.constraints(&t, BoundaryValues::Distance).unwrap();
        let ut = harmonic_field(&t, &ct, &HarmonicOptions::default()).unwrap();
        for (a, b) in u.values().iter().zip(ut.values()) {
            assert!((a * s - b).abs() < 1e-9 * s, "{a} vs {b}");
        }
    }

    #[test]
    fn boundary_values_follow_the_seed() {
        let m = spiky(3);
        let f = auto_features(&m, None, &FeatureOptions::default()).unwrap();
        let d = EdgeGraph::new(&m).dijkstra(&f.sources).unwrap();
        for (v, x) in f.constraints(&m, BoundaryValues::Distance).unwrap() {
            assert_eq!(x, d[v.idx()]);
        }
        let ones = f.constraints(&m, BoundaryValues::Ones).unwrap();
        assert_eq!(ones[0], (f.sources[0], 0.0));
        assert!(ones[1..].iter().all(|c| c.1 == 1.0));
    }

    #[test]
    fn user_features_and_snapping() {
        let m = icosphere(1.0, 3);
        let p = m.position(VertexId(17));
        let near = vec3::scale(p, 1.001);
        assert_eq!(snap_points(&m, &[near], 0.01).unwrap(), vec![VertexId(17)]);
        let err = snap_points(&m, &[[0.0, 0.0, 3.0]], 0.01).unwrap_err();
        assert!(matches!(
            err,
            FieldError::PointFarFromSurface { index: 0, .. }
        ));
        let f = user_features(&m, &[VertexId(4), VertexId(9), VertexId(2)], None).unwrap();
        assert_eq!(f.sources, vec![VertexId(4)]);
        assert_eq!(f.tips, vec![VertexId(2), VertexId(9)]);
        let f = user_features(&m, &[VertexId(4), VertexId(9)], Some(VertexId(30))).unwrap();
        assert_eq!(f.sources, vec![VertexId(30)]);
        assert_eq!(f.tips, vec![VertexId(4), VertexId(9)]);
        assert!(matches!(
            user_features(&m, &[VertexId(4), VertexId(4)], None),
            Err(FieldError::DuplicateFeature {
                vertex: 4,
                first: 0,
                second: 1
            })
        ));
        assert!(matches!(
            user_features(&m, &[VertexId(4), VertexId(9999)], None),
            Err(FieldError::FeatureOutOfRange { index: 1, .. })
        ));
    }

    /// Brute force: the persistence of a maximum m is d(m) minus the highest
    /// level t at which m is connected, through vertices with d >= t, to a
    /// vertex higher than m (in the total order).
    #[test]
    fn persistence_matches_brute_force_on_random_fields() {
        let m = icosphere(1.0, 2);
        let g = EdgeGraph::new(&m);
        let n = m.num_vertices();
        let mut rng = crate::field::testutil::Rng(99);
        let vs: Vec<u32> = (0..n as u32).collect();
        for _ in 0..3 {
            let d: Vec<f64> = (0..n).map(|_| (rng.next() * 50.0).floor()).collect();
            let higher = |a: usize, b: usize| d[a].total_cmp(&d[b]).then(a.cmp(&b)).is_gt();
            let fast = max_persistence(&g, &d, &vs);
            let mut levels: Vec<f64> = d.clone();
            levels.sort_by(|a, b| b.total_cmp(a));
            levels.dedup();
            for (mx, p) in fast {
                let mx = mx as usize;
                assert!(
                    g.neighbours(mx as u32).all(|(w, _)| higher(mx, w as usize)),
                    "{mx} is not a maximum"
                );
                // Highest level t (decreasing scan) at which a higher vertex is reachable.
                let mut expect = f64::INFINITY;
                for &t in &levels {
                    if t > d[mx] {
                        continue;
                    }
                    let mut seen = vec![false; n];
                    let mut stack = vec![mx];
                    seen[mx] = true;
                    let mut found = false;
                    while let Some(v) = stack.pop() {
                        if higher(v, mx) {
                            found = true;
                            break;
                        }
                        for (w, _) in g.neighbours(v as u32) {
                            let w = w as usize;
                            if !seen[w] && d[w] >= t {
                                seen[w] = true;
                                stack.push(w);
                            }
                        }
                    }
                    if found {
                        expect = d[mx] - t;
                        break;
                    }
                }
                assert_eq!(p, expect, "maximum {mx}");
            }
        }
    }

    #[test]
    fn every_component_gets_a_source() {
        let (mut p, mut f) = spiky(2).into_parts();
        let (p2, f2) = icosphere(0.5, 2).into_parts();
        let off = p.len() as u32;
        p.extend(p2.iter().map(|q| [q[0] + 9.0, q[1], q[2]]));
        f.extend(f2.iter().map(|t| t.map(|i| i + off)));
        let m = ManifoldMesh::new(p, f).unwrap();
        let fs = auto_features(&m, None, &FeatureOptions::default()).unwrap();
        assert_eq!(fs.sources.len(), 2);
        assert_eq!(m.component_of(fs.sources[1]), 1);
        let cons = fs.constraints(&m, BoundaryValues::Distance).unwrap();
        assert!(harmonic_field(&m, &cons, &HarmonicOptions::default()).is_ok());
    }
}
