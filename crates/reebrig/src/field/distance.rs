//! Distances and heights on a mesh: Dijkstra on the edge graph, geodesic
//! distance by the heat method, height along an axis or the principal axis
//! (seed 2.3.1, 2.3.2).
//!
//! Place in the pipeline: `mesh -> field`; the feature points
//! ([`super::features`]) and the boundary values of the harmonic field use
//! these distances.
//!
//! # Methods
//! - [`EdgeGraph::dijkstra`]: shortest paths along edges weighted by their
//!   Euclidean length (seed 2.3.2, \[LV99\]). Ties in the queue are broken by
//!   vertex id, so the visiting order (and every result) is deterministic.
//!   Unreachable vertices (another component) get `f64::INFINITY`.
//! - [`HeatSolver`]: the heat method (Crane, Weischedel, Wardetzky 2013):
//!   one step of heat flow `(M + t L) u = delta`, the normalized gradient
//!   `X = -grad u / |grad u|` per face, then `L phi = -div X` (with our sign
//!   convention, `L` positive semi-definite) pinned at one vertex per
//!   component, and `phi` shifted to 0 at the nearest source. Both matrices
//!   are factored once ([`super::harmonic::HarmonicSolver`] machinery) and
//!   reused for every set of sources. `t = time_factor * h^2`, `h` the mean
//!   edge length.
//! - [`height`]: `p · u` for a unit axis `u`, or along the principal axis of
//!   the area-weighted vertex cloud (largest eigenvalue of its covariance),
//!   its sign chosen so that the third moment along it is positive (the
//!   heavier tail points to +), or, for a symmetric cloud, so that its
//!   largest coordinate is positive: invariant under rotation and
//!   translation of the mesh.
//!
//! # Errors
//! [`FieldError::FeatureOutOfRange`] for a source that is not a vertex;
//! [`FieldError::SingularSystem`] from the factorizations;
//! [`FieldError::BadConstraintValues`] for a zero axis.
//!
//! ```
//! use reebrig::field::distance::EdgeGraph;
//! use reebrig::mesh::VertexId;
//! let m = reebrig::shapes::icosphere(1.0, 3);
//! let d = EdgeGraph::new(&m).dijkstra(&[VertexId(0)]).unwrap();
//! assert_eq!(d[0], 0.0);
//! assert!(d.iter().all(|x| *x >= 0.0 && *x < 4.0));
//! ```
//!
//! # Knobs
//! | knob | effect |
//! |---|---|
//! | [`HeatOptions::time_factor`] | larger = smoother distance, less accurate near the source; smaller = closer to the exact geodesic until it gets noisy |
//! | [`HeatOptions::laplacian`] | `Cotan` (default, most accurate on good meshes) or a robust kind on bad ones |
#![allow(clippy::neg_cmp_op_on_partial_ord)] // `!(x > t)` is the NaN-safe test

use super::harmonic::HarmonicSolver;
use super::laplacian::{Laplacian, LaplacianKind};
use super::{FieldError, check_vertex};
use crate::mesh::adjacency::{Csr, vertex_neighbours};
use crate::mesh::{ManifoldMesh, VertexId, vec3};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// The vertex-edge graph of a mesh, edges weighted by their length (CSR).
#[derive(Clone, Debug)]
pub struct EdgeGraph {
    offsets: Vec<u32>,
    neighbours: Vec<u32>,
    lengths: Vec<f64>,
}

#[derive(PartialEq)]
struct Item(f64, u32);
impl Eq for Item {}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Item {
    // Reversed: BinaryHeap is a max-heap, we pop the smallest (d, id).
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}

impl EdgeGraph {
    /// Builds the graph from the mesh edges, O(E).
    pub fn new(mesh: &ManifoldMesh) -> EdgeGraph {
        let Csr {
            start: offsets,
            items: neighbours,
        } = vertex_neighbours(mesh.num_vertices(), mesh.edges());
        // dist(a, b) and dist(b, a) are the same number: (a - b)^2 = (b - a)^2.
        let lengths = (0..mesh.num_vertices())
            .flat_map(|v| {
                let pv = mesh.position(VertexId(v as u32));
                let ws = &neighbours[offsets[v] as usize..offsets[v + 1] as usize];
                ws.iter()
                    .map(move |&w| vec3::dist(pv, mesh.position(VertexId(w))))
            })
            .collect();
        EdgeGraph {
            offsets,
            neighbours,
            lengths,
        }
    }

    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.offsets.len() - 1
    }
    /// True for a graph on no vertex.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Neighbours of `v` with the edge lengths.
    pub fn neighbours(&self, v: u32) -> impl Iterator<Item = (u32, f64)> + '_ {
        let (a, b) = (
            self.offsets[v as usize] as usize,
            self.offsets[v as usize + 1] as usize,
        );
        self.neighbours[a..b]
            .iter()
            .copied()
            .zip(self.lengths[a..b].iter().copied())
    }

    /// Shortest-path length from the nearest of `sources` to every vertex,
    /// #V (`INFINITY` when unreachable). O(E log V).
    ///
    /// # Errors
    /// [`FieldError::FeatureOutOfRange`] for a source that is not a vertex.
    pub fn dijkstra(&self, sources: &[VertexId]) -> Result<Vec<f64>, FieldError> {
        let n = self.len();
        let mut d = vec![f64::INFINITY; n];
        let mut heap = BinaryHeap::new();
        for (k, s) in sources.iter().enumerate() {
            check_vertex(k, *s, n)?;
            d[s.idx()] = 0.0;
            heap.push(Item(0.0, s.0));
        }
        while let Some(Item(dv, v)) = heap.pop() {
            if dv > d[v as usize] {
                continue;
            }
            for (w, l) in self.neighbours(v) {
                let nd = dv + l;
                if nd < d[w as usize] {
                    d[w as usize] = nd;
                    heap.push(Item(nd, w));
                }
            }
        }
        Ok(d)
    }

    /// Visits the vertices within `radius` of `source` in increasing
    /// distance (ties by id), calling `visit(v, d)`; stops early when
    /// `visit` returns false. Returns false if stopped early.
    pub fn within(
        &self,
        source: u32,
        radius: f64,
        mut visit: impl FnMut(u32, f64) -> bool,
    ) -> bool {
        let mut d: std::collections::HashMap<u32, f64> = std::collections::HashMap::new();
        let mut heap = BinaryHeap::new();
        d.insert(source, 0.0);
        heap.push(Item(0.0, source));
        while let Some(Item(dv, v)) = heap.pop() {
            if dv > d[&v] {
                continue;
            }
            if !visit(v, dv) {
                return false;
            }
            for (w, l) in self.neighbours(v) {
                let nd = dv + l;
                if nd <= radius && d.get(&w).is_none_or(|x| nd < *x) {
                    d.insert(w, nd);
                    heap.push(Item(nd, w));
                }
            }
        }
        true
    }
}

/// Options of the heat method.
#[derive(Clone, Debug, PartialEq)]
pub struct HeatOptions {
    /// `t = time_factor * h^2`, `h` the mean edge length. Default: 1.0
    /// (Crane et al.'s choice).
    pub time_factor: f64,
    /// Laplacian used for both steps. Default: [`LaplacianKind::Cotan`].
    pub laplacian: LaplacianKind,
}

impl Default for HeatOptions {
    fn default() -> Self {
        HeatOptions {
            time_factor: 1.0,
            laplacian: LaplacianKind::Cotan,
        }
    }
}

/// Reusable heat-method geodesic distance: two factorizations, any sources.
#[derive(Debug)]
pub struct HeatSolver {
    heat: HarmonicSolver,
    poisson: HarmonicSolver,
    /// Per face: for corner k, the vector `N x e_k / (2A)` (gradient of the
    /// hat function of corner k), or zeros when degenerate. #F.
    grads: Vec<[[f64; 3]; 3]>,
    /// Per face: cotangent at each corner (0 when degenerate). #F.
    cots: Vec<[f64; 3]>,
    faces: Vec<[u32; 3]>,
    positions: Vec<[f64; 3]>,
    component_of: Vec<u32>,
    n_components: usize,
}

impl HeatSolver {
    /// Factors `M + t L` and `L` (pinned at the first vertex of each
    /// component).
    ///
    /// # Errors
    /// [`FieldError::SingularSystem`] when a factorization fails.
    pub fn new(mesh: &ManifoldMesh, opts: &HeatOptions) -> Result<HeatSolver, FieldError> {
        let lap = Laplacian::new(mesh, opts.laplacian);
        let ne = mesh.num_edges().max(1);
        let h: f64 = mesh
            .edges()
            .iter()
            .map(|&[a, b]| vec3::dist(mesh.position(VertexId(a)), mesh.position(VertexId(b))))
            .sum::<f64>()
            / ne as f64;
        let t = opts.time_factor * h * h;
        let w: Vec<f64> = lap.weights.iter().map(|w| t * w).collect();
        let diag: Vec<f64> = lap
            .diagonal
            .iter()
            .zip(&lap.mass)
            .map(|(d, m)| m + t * d)
            .collect();
        // No constraint for the heat step: M + tL is positive definite. The
        // constraint check wants one per component, so factor with none by
        // calling the inner constructor on a mesh-wide empty set.
        let heat = HarmonicSolver::unconstrained(mesh, &w, &diag)?;
        let pins: Vec<VertexId> = mesh
            .components()
            .iter()
            .map(|c| VertexId(c.first_vertex))
            .collect();
        let poisson = HarmonicSolver::new(mesh, &lap, &pins)?;
        let pos = mesh.positions();
        let mut grads = Vec::with_capacity(mesh.num_faces());
        let mut cots = Vec::with_capacity(mesh.num_faces());
        for t in mesh.faces() {
            let p = t.map(|i| pos[i as usize]);
            let n = vec3::cross(vec3::sub(p[1], p[0]), vec3::sub(p[2], p[0]));
            let dbl = vec3::norm(n);
            let longest = (0..3)
                .map(|k| vec3::dist(p[k], p[(k + 1) % 3]))
                .fold(0.0, f64::max);
            if !(dbl > 1e-14 * longest * longest) {
                grads.push([[0.0; 3]; 3]);
                cots.push([0.0; 3]);
                continue;
            }
            let nu = vec3::scale(n, 1.0 / dbl);
            let mut g = [[0.0; 3]; 3];
            let mut c = [0.0; 3];
            for k in 0..3 {
                // Edge opposite corner k, counter-clockwise.
                let e = vec3::sub(p[(k + 2) % 3], p[(k + 1) % 3]);
                g[k] = vec3::scale(vec3::cross(nu, e), 1.0 / dbl);
                let u = vec3::sub(p[(k + 1) % 3], p[k]);
                let v = vec3::sub(p[(k + 2) % 3], p[k]);
                c[k] = vec3::dot(u, v) / dbl;
            }
            grads.push(g);
            cots.push(c);
        }
        Ok(HeatSolver {
            heat,
            poisson,
            grads,
            cots,
            faces: mesh.faces().to_vec(),
            positions: pos.to_vec(),
            component_of: mesh.component_ids().to_vec(),
            n_components: mesh.components().len(),
        })
    }

    /// Geodesic distance from the nearest of `sources`, #V; components
    /// without a source get `INFINITY`.
    ///
    /// # Errors
    /// [`FieldError::FeatureOutOfRange`] for a source that is not a vertex.
    pub fn distance(&self, sources: &[VertexId]) -> Result<Vec<f64>, FieldError> {
        let n = self.positions.len();
        let mut delta = vec![0.0; n];
        for (k, s) in sources.iter().enumerate() {
            check_vertex(k, *s, n)?;
            delta[s.idx()] = 1.0;
        }
        let u = self.heat.solve_poisson(&[], &delta)?;
        let mut div = vec![0.0; n];
        for (f, t) in self.faces.iter().enumerate() {
            let g = &self.grads[f];
            let mut gu = [0.0; 3];
            for k in 0..3 {
                gu = vec3::add(gu, vec3::scale(g[k], u[t[k] as usize]));
            }
            let norm = vec3::norm(gu);
            if !(norm > 0.0) {
                continue;
            }
            let x = vec3::scale(gu, -1.0 / norm);
            let c = self.cots[f];
            let p = t.map(|i| self.positions[i as usize]);
            for k in 0..3 {
                let (j, l) = ((k + 1) % 3, (k + 2) % 3);
                let e1 = vec3::sub(p[j], p[k]);
                let e2 = vec3::sub(p[l], p[k]);
                // cot of the angle opposite e1 is at l, opposite e2 at j.
                div[t[k] as usize] += 0.5 * (c[l] * vec3::dot(e1, x) + c[j] * vec3::dot(e2, x));
            }
        }
        let rhs: Vec<f64> = div.iter().map(|d| -d).collect();
        let pins = vec![0.0; self.n_components];
        let phi = self.poisson.solve_poisson(&pins, &rhs)?;
        let mut shift = vec![f64::INFINITY; self.n_components];
        for s in sources {
            let c = self.component_of[s.idx()] as usize;
            shift[c] = shift[c].min(phi[s.idx()]);
        }
        Ok(phi
            .iter()
            .enumerate()
            .map(|(v, p)| {
                let s = shift[self.component_of[v] as usize];
                if s.is_finite() {
                    (p - s).max(0.0)
                } else {
                    f64::INFINITY
                }
            })
            .collect())
    }
}

/// One-off heat-method geodesic distance from `sources`.
///
/// # Errors
/// As [`HeatSolver::new`] and [`HeatSolver::distance`].
pub fn heat_geodesic(
    mesh: &ManifoldMesh,
    sources: &[VertexId],
    opts: &HeatOptions,
) -> Result<Vec<f64>, FieldError> {
    HeatSolver::new(mesh, opts)?.distance(sources)
}

/// The axis of a height function.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[non_exhaustive]
pub enum HeightAxis {
    /// A fixed direction (normalized before use).
    Direction([f64; 3]),
    /// The principal axis of the shape (see the module doc).
    #[default]
    Principal,
}

/// The principal axis of the area-weighted vertex cloud and its centroid,
/// with the deterministic sign of the module doc.
pub fn principal_axis(mesh: &ManifoldMesh) -> ([f64; 3], [f64; 3]) {
    let pos = mesh.positions();
    let mut w = vec![0.0; pos.len()];
    for t in mesh.faces() {
        let p = t.map(|i| pos[i as usize]);
        let a = vec3::norm(vec3::cross(vec3::sub(p[1], p[0]), vec3::sub(p[2], p[0]))) / 6.0;
        for i in t {
            w[*i as usize] += a;
        }
    }
    let total: f64 = w.iter().sum();
    let (w, total) = if total > 0.0 {
        (w, total)
    } else {
        (vec![1.0; pos.len()], pos.len() as f64)
    };
    let mut c = [0.0; 3];
    for (p, wi) in pos.iter().zip(&w) {
        c = vec3::add(c, vec3::scale(*p, *wi));
    }
    c = vec3::scale(c, 1.0 / total);
    let mut cov = [[0.0; 3]; 3];
    for (p, wi) in pos.iter().zip(&w) {
        let d = vec3::sub(*p, c);
        for i in 0..3 {
            for j in 0..3 {
                cov[i][j] += wi * d[i] * d[j];
            }
        }
    }
    let (vals, vecs) = jacobi_eigen(cov);
    let k = (0..3)
        .max_by(|a, b| vals[*a].total_cmp(&vals[*b]).then(b.cmp(a)))
        .unwrap_or(0);
    let mut u = [vecs[0][k], vecs[1][k], vecs[2][k]];
    let m3: f64 = pos
        .iter()
        .zip(&w)
        .map(|(p, wi)| wi * vec3::dot(vec3::sub(*p, c), u).powi(3))
        .sum();
    let scale: f64 = pos
        .iter()
        .zip(&w)
        .map(|(p, wi)| wi * vec3::dot(vec3::sub(*p, c), u).abs().powi(3))
        .sum();
    let flip = if m3.abs() > 1e-6 * scale {
        m3 < 0.0
    } else {
        let kmax = (0..3)
            .max_by(|a, b| u[*a].abs().total_cmp(&u[*b].abs()))
            .unwrap_or(0);
        u[kmax] < 0.0
    };
    if flip {
        u = vec3::scale(u, -1.0);
    }
    (u, c)
}

/// Eigen-decomposition of a symmetric 3x3 matrix by cyclic Jacobi: values
/// and vectors (columns).
fn jacobi_eigen(mut a: [[f64; 3]; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _ in 0..50 {
        let off = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
        let diag = a[0][0].powi(2) + a[1][1].powi(2) + a[2][2].powi(2);
        if off <= 1e-30 * diag.max(f64::MIN_POSITIVE) {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q].abs() < 1e-300 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            for row in a.iter_mut() {
                let (akp, akq) = (row[p], row[q]);
                row[p] = c * akp - s * akq;
                row[q] = s * akp + c * akq;
            }
            let (rp, rq) = (a[p], a[q]);
            for k in 0..3 {
                a[p][k] = c * rp[k] - s * rq[k];
                a[q][k] = s * rp[k] + c * rq[k];
            }
            for row in v.iter_mut() {
                let (vkp, vkq) = (row[p], row[q]);
                row[p] = c * vkp - s * vkq;
                row[q] = s * vkp + c * vkq;
            }
        }
    }
    ([a[0][0], a[1][1], a[2][2]], v)
}

/// Height of every vertex along `axis`, #V. For [`HeightAxis::Principal`]
/// the height is measured from the centroid.
///
/// # Errors
/// [`FieldError::BadConstraintValues`] for a zero or non-finite direction.
pub fn height(mesh: &ManifoldMesh, axis: HeightAxis) -> Result<Vec<f64>, FieldError> {
    let (u, c) = match axis {
        HeightAxis::Direction(d) => {
            let n = vec3::norm(d);
            if !(n > 0.0 && n.is_finite()) {
                return Err(FieldError::BadConstraintValues(format!(
                    "height axis {d:?} has no direction"
                )));
            }
            (vec3::scale(d, 1.0 / n), [0.0; 3])
        }
        HeightAxis::Principal => principal_axis(mesh),
    };
    Ok(mesh
        .positions()
        .iter()
        .map(|p| vec3::dot(vec3::sub(*p, c), u))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::field::testutil::{jitter, transform};
    use crate::shapes::{icosphere, torus};

    /// Brute force: Bellman-Ford relaxation over all edges until stable.
    fn bellman_ford(m: &ManifoldMesh, sources: &[VertexId]) -> Vec<f64> {
        let mut d = vec![f64::INFINITY; m.num_vertices()];
        for s in sources {
            d[s.idx()] = 0.0;
        }
        loop {
            let mut changed = false;
            for &[a, b] in m.edges() {
                let l = vec3::dist(m.positions()[a as usize], m.positions()[b as usize]);
                for (x, y) in [(a, b), (b, a)] {
                    if d[x as usize] + l < d[y as usize] {
                        d[y as usize] = d[x as usize] + l;
                        changed = true;
                    }
                }
            }
            if !changed {
                return d;
            }
        }
    }

    #[test]
    fn dijkstra_matches_bellman_ford() {
        let m = jitter(&torus(1.0, 0.4, 30, 12), 0.3, 5);
        let g = EdgeGraph::new(&m);
        for sources in [
            vec![VertexId(0)],
            vec![VertexId(7), VertexId(200), VertexId(301)],
        ] {
            let a = g.dijkstra(&sources).unwrap();
            let b = bellman_ford(&m, &sources);
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).abs() <= 1e-12 * y.max(1.0), "{x} vs {y}");
            }
        }
        assert!(matches!(
            g.dijkstra(&[VertexId(100_000)]),
            Err(FieldError::FeatureOutOfRange { .. })
        ));
    }

    #[test]
    fn within_visits_exactly_the_ball() {
        let m = icosphere(1.0, 3);
        let g = EdgeGraph::new(&m);
        let d = g.dijkstra(&[VertexId(5)]).unwrap();
        let mut seen = Vec::new();
        g.within(5, 0.4, |v, dv| {
            assert!((dv - d[v as usize]).abs() < 1e-12);
            seen.push(v);
            true
        });
        seen.sort_unstable();
        let expect: Vec<u32> = (0..m.num_vertices() as u32)
            .filter(|v| d[*v as usize] <= 0.4)
            .collect();
        assert_eq!(seen, expect);
    }

    #[test]
    fn heat_geodesic_is_close_to_great_circle_distance() {
        let m = icosphere(1.0, 4);
        let s = VertexId(0);
        let ps = m.position(s);
        let d = heat_geodesic(&m, &[s], &HeatOptions::default()).unwrap();
        let mut worst: f64 = 0.0;
        let mut mean = 0.0;
        for (v, p) in m.positions().iter().enumerate() {
            let exact = vec3::dot(*p, ps).clamp(-1.0, 1.0).acos();
            if exact > 0.3 {
                let rel = (d[v] - exact).abs() / exact;
                worst = worst.max(rel);
                mean += rel / m.num_vertices() as f64;
            }
        }
        assert!(worst < 0.05 && mean < 0.02, "worst {worst}, mean {mean}");
        // Dijkstra overestimates (zig-zag paths): the heat method does better.
        let dj = EdgeGraph::new(&m).dijkstra(&[s]).unwrap();
        let far = (0..m.num_vertices())
            .max_by(|a, b| dj[*a].total_cmp(&dj[*b]))
            .unwrap();
        assert!(dj[far] > std::f64::consts::PI * 1.01);
        assert!((d[far] - std::f64::consts::PI).abs() < 0.05 * std::f64::consts::PI);
    }

    #[test]
    fn heat_solver_reuses_its_factors_for_other_sources() {
        let m = icosphere(1.0, 3);
        let h = HeatSolver::new(&m, &HeatOptions::default()).unwrap();
        let a = h.distance(&[VertexId(3)]).unwrap();
        let b = h.distance(&[VertexId(3), VertexId(100)]).unwrap();
        assert_eq!(a[3], 0.0);
        // The distance to the nearer of two sources, up to the method's error.
        let c = h.distance(&[VertexId(100)]).unwrap();
        assert!(b[100] < 0.02);
        for v in 0..b.len() {
            assert!(
                (b[v] - a[v].min(c[v])).abs() < 0.15,
                "{v}: {} vs {} {}",
                b[v],
                a[v],
                c[v]
            );
        }
    }

    #[test]
    fn principal_height_is_invariant_under_rigid_motion() {
        // An egg: stretched along x, heavier on one side (third moment).
        let (p, f) = icosphere(1.0, 3).into_parts();
        let p = p
            .into_iter()
            .map(|q| [3.0 * q[0] + 0.5 * q[0] * q[0], q[1], 0.8 * q[2]])
            .collect();
        let m = ManifoldMesh::new(p, f).unwrap();
        let (u, _) = principal_axis(&m);
        assert!(u[0].abs() > 0.99, "{u:?}");
        let h = height(&m, HeightAxis::Principal).unwrap();
        let t = transform(&m, 1.0);
        let ht = height(&t, HeightAxis::Principal).unwrap();
        for (a, b) in h.iter().zip(&ht) {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
        let hz = height(&m, HeightAxis::Direction([0.0, 0.0, 2.0])).unwrap();
        assert_eq!(hz[7], m.positions()[7][2]);
        assert!(height(&m, HeightAxis::Direction([0.0; 3])).is_err());
    }
}
