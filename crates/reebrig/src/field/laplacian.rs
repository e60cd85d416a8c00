//! Discrete Laplacians on a [`ManifoldMesh`]: the cotangent (P1 finite
//! element) stiffness matrix, robust variants with non-negative weights on
//! the mesh's own edges, and the lumped mass matrix.
//!
//! Place in the pipeline: `mesh -> field`. The harmonic solver
//! ([`super::harmonic`]) and the heat method ([`super::distance`]) are built
//! on it. Seed 2.3.3 (P1 elements); DESIGN "Field" (discrete maximum
//! principle).
//!
//! # Sign convention
//! `L` is the positive semi-definite stiffness matrix:
//! `L_ij = -w_ij` for an edge `ij`, `L_ii = sum_j w_ij`, zero elsewhere, so
//! `L · 1 = 0`, `L` is symmetric and `x^T L x = sum_edges w_ij (x_i - x_j)^2`
//! (the Dirichlet energy for the cotangent weights). The weight of an edge is
//! `w_ij = (cot a_ij + cot b_ij) / 2`, `a_ij`, `b_ij` the angles opposite the
//! edge (one on a boundary edge). `-L` is the (weak) Laplace-Beltrami
//! operator; the harmonic equation is `L u = 0` at the free vertices.
//!
//! # Kinds
//! | kind | weights | max principle | cost |
//! |---|---|---|---|
//! | [`LaplacianKind::Cotan`] | cotangent, negative on obtuse pairs | no | 1 pass |
//! | [`LaplacianKind::ClampedCotan`] | `max(cot, floor)` | yes | 1 pass |
//! | [`LaplacianKind::IntrinsicDelaunay`] | cotangent of the intrinsic Delaunay triangulation (edge flips, Fisher et al. 2006) on the original edges that survive the flips, `floor` elsewhere | yes | flips, about 3x cotan |
//!
//! With non-negative weights and every vertex connected by positive
//! weights, a harmonic function is at every free vertex a convex
//! combination of its neighbours, so it has no strict extremum away from
//! the constraints (discrete maximum principle). `floor` is
//! [`WEIGHT_FLOOR`] times the mean absolute cotangent weight: strictly
//! positive, so that no vertex is ever cut off.
//!
//! The default ([`LaplacianKind::default`]) is [`LaplacianKind::ClampedCotan`]:
//! on the shared closed meshes it leaves no spurious extremum, like the
//! intrinsic Delaunay variant, at a third of the cost (the measurements
//! are in `docs/decisions.md`).
//!
//! # Degenerate faces
//! A face whose doubled area is below `1e-14 * (longest side)^2` has no
//! well-defined angles: it contributes nothing to the weights or the mass
//! (counted in [`Laplacian::degenerate_faces`]); an edge whose faces are
//! all degenerate keeps weight 0 even in the robust kinds. A vertex whose
//! faces are all degenerate then has a zero row: the harmonic solver reports it as
//! [`super::FieldError::SingularSystem`]. Conditioning removes such faces.
//!
//! # Mass
//! Barycentric lumped mass: `M_ii = sum over faces at i of area / 3`.
//!
//! ```
//! use reebrig::field::laplacian::{Laplacian, LaplacianKind};
//! let m = reebrig::shapes::icosphere(1.0, 2);
//! let l = Laplacian::new(&m, LaplacianKind::Cotan);
//! let lx = l.apply(&m, &vec![1.0; m.num_vertices()]);
//! assert!(lx.iter().all(|y| y.abs() < 1e-12));
//! let area: f64 = l.mass.iter().sum(); // inscribed polyhedron: a bit below 4 pi
//! assert!(area < 4.0 * std::f64::consts::PI && area > 0.97 * 4.0 * std::f64::consts::PI);
//! ```
#![allow(clippy::neg_cmp_op_on_partial_ord)] // `!(x > t)` is the NaN-safe test

use crate::mesh::{ManifoldMesh, vec3};

/// Robust weights are at least this times the mean absolute cotangent
/// weight of the mesh.
pub const WEIGHT_FLOOR: f64 = 1e-6;

/// Which edge weights.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[non_exhaustive]
pub enum LaplacianKind {
    /// Plain cotangent weights (P1 finite elements); can be negative.
    Cotan,
    /// Cotangent weights clamped below at a small positive floor. The
    /// default "robust" Laplacian.
    #[default]
    ClampedCotan,
    /// Cotangent weights of the intrinsic Delaunay triangulation, kept on
    /// the mesh edges that are still edges of it, floor elsewhere.
    IntrinsicDelaunay,
}

impl LaplacianKind {
    /// The robust choice the CLI's `--laplacian robust` maps to.
    pub const ROBUST: LaplacianKind = LaplacianKind::ClampedCotan;

    /// True when every weight is non-negative by construction.
    pub fn is_nonnegative(self) -> bool {
        self != LaplacianKind::Cotan
    }
}

/// A Laplacian stored by mesh edge: weights on [`ManifoldMesh::edges`].
#[derive(Clone, Debug)]
pub struct Laplacian {
    /// The kind it was built with.
    pub kind: LaplacianKind,
    /// Per undirected edge (same order as [`ManifoldMesh::edges`]): `w_ij`. #E.
    pub weights: Vec<f64>,
    /// Per vertex: `L_ii = sum_j w_ij`. #V.
    pub diagonal: Vec<f64>,
    /// Per vertex: lumped (barycentric) mass. #V.
    pub mass: Vec<f64>,
    /// Faces skipped as degenerate (zero area).
    pub degenerate_faces: usize,
    /// Edges whose weight was raised to the floor (robust kinds) or is
    /// negative (cotan).
    pub nonpositive_edges: usize,
    /// Edge flips done (intrinsic Delaunay only).
    pub flips: usize,
}

/// Cotangent of the angle at `p` in triangle `p q r`, `None` if degenerate.
#[inline]
fn cot_at(p: [f64; 3], q: [f64; 3], r: [f64; 3]) -> (f64, f64) {
    let u = vec3::sub(q, p);
    let v = vec3::sub(r, p);
    let c = vec3::norm(vec3::cross(u, v));
    (vec3::dot(u, v), c)
}

/// Per-face (cot at corner 0, 1, 2, area) or None when degenerate.
fn face_cots(p: [[f64; 3]; 3]) -> Option<([f64; 3], f64)> {
    let mut cots = [0.0; 3];
    let mut dbl_area = 0.0;
    let mut longest: f64 = 0.0;
    for k in 0..3 {
        longest = longest.max(vec3::dist(p[k], p[(k + 1) % 3]));
    }
    for k in 0..3 {
        let (d, c) = cot_at(p[k], p[(k + 1) % 3], p[(k + 2) % 3]);
        dbl_area = c;
        if !(c > 1e-14 * longest * longest) {
            return None;
        }
        cots[k] = d / c;
    }
    Some((cots, dbl_area / 2.0))
}

impl Laplacian {
    /// Assembles the Laplacian of `mesh`: one pass over the faces, O(F)
    /// (plus the flips for [`LaplacianKind::IntrinsicDelaunay`]).
    pub fn new(mesh: &ManifoldMesh, kind: LaplacianKind) -> Laplacian {
        let nv = mesh.num_vertices();
        let ne = mesh.num_edges();
        let mut weights = vec![0.0; ne];
        let mut mass = vec![0.0; nv];
        let mut degenerate = 0usize;
        // Edges with at least one non-degenerate face: only those are
        // raised to the floor (a vertex whose faces all have zero area stays
        // cut off, and the solver names it).
        let mut alive = vec![false; ne];
        let pos = mesh.positions();
        for (f, t) in mesh.faces().iter().enumerate() {
            let p = t.map(|i| pos[i as usize]);
            match face_cots(p) {
                Some((cots, area)) => {
                    for k in 0..3 {
                        // Half-edge 3f+k runs corner k -> k+1; the opposite
                        // corner is k+2.
                        let e = mesh.edge_of(crate::mesh::HalfEdge(3 * f as u32 + k as u32));
                        weights[e] += 0.5 * cots[(k + 2) % 3];
                        alive[e] = true;
                        mass[t[k] as usize] += area / 3.0;
                    }
                }
                None => degenerate += 1,
            }
        }
        let mut flips = 0;
        let mean_abs = if ne > 0 {
            weights.iter().map(|w| w.abs()).sum::<f64>() / ne as f64
        } else {
            0.0
        };
        let floor = WEIGHT_FLOOR * mean_abs.max(f64::MIN_POSITIVE);
        let mut nonpositive = 0usize;
        match kind {
            LaplacianKind::Cotan => {
                nonpositive = weights.iter().filter(|w| **w <= 0.0).count();
            }
            LaplacianKind::ClampedCotan => {
                for (w, _) in weights.iter_mut().zip(&alive).filter(|x| *x.1) {
                    if *w < floor {
                        *w = floor;
                        nonpositive += 1;
                    }
                }
            }
            LaplacianKind::IntrinsicDelaunay => {
                let (w, n) = idt::weights(mesh);
                flips = n;
                weights = w;
                for (w, _) in weights.iter_mut().zip(&alive).filter(|x| *x.1) {
                    if *w < floor {
                        *w = floor;
                        nonpositive += 1;
                    }
                }
            }
        }
        let mut diagonal = vec![0.0; nv];
        for (e, &[a, b]) in mesh.edges().iter().enumerate() {
            diagonal[a as usize] += weights[e];
            diagonal[b as usize] += weights[e];
        }
        Laplacian {
            kind,
            weights,
            diagonal,
            mass,
            degenerate_faces: degenerate,
            nonpositive_edges: nonpositive,
            flips,
        }
    }

    /// `L x` for a per-vertex vector `x` (#V), O(E).
    pub fn apply(&self, mesh: &ManifoldMesh, x: &[f64]) -> Vec<f64> {
        let mut y: Vec<f64> = self.diagonal.iter().zip(x).map(|(d, x)| d * x).collect();
        for (e, &[a, b]) in mesh.edges().iter().enumerate() {
            let w = self.weights[e];
            y[a as usize] -= w * x[b as usize];
            y[b as usize] -= w * x[a as usize];
        }
        y
    }

    /// The full symmetric matrix as faer CSC (both triangles), #V by #V.
    pub fn to_sparse(&self, mesh: &ManifoldMesh) -> faer::sparse::SparseColMat<u32, f64> {
        let mut trip = Vec::with_capacity(mesh.num_vertices() + 2 * mesh.num_edges());
        for (v, d) in self.diagonal.iter().enumerate() {
            trip.push(faer::sparse::Triplet::new(v as u32, v as u32, *d));
        }
        for (e, &[a, b]) in mesh.edges().iter().enumerate() {
            trip.push(faer::sparse::Triplet::new(a, b, -self.weights[e]));
            trip.push(faer::sparse::Triplet::new(b, a, -self.weights[e]));
        }
        let n = mesh.num_vertices();
        faer::sparse::SparseColMat::try_new_from_triplets(n, n, &trip)
            .expect("indices are in range by construction")
    }

    /// Writes the matrix restricted to the vertices with `free[v]` (#V
    /// flags; with constrained vertices removed this is the SPD matrix the
    /// harmonic solver factors) as Matrix Market `coordinate real
    /// symmetric`, lower triangle, 1-based, free vertices renumbered in
    /// increasing id.
    ///
    /// # Errors
    /// The writer's I/O error.
    pub fn write_matrix_market(
        &self,
        mesh: &ManifoldMesh,
        free: &[bool],
        out: &mut impl std::io::Write,
    ) -> std::io::Result<()> {
        let mut index = vec![u32::MAX; free.len()];
        let mut n = 0u32;
        for (v, f) in free.iter().enumerate() {
            if *f {
                index[v] = n;
                n += 1;
            }
        }
        let a = super::cholesky::lower_from_edges(
            mesh.edges(),
            &self.weights.iter().map(|w| -w).collect::<Vec<_>>(),
            &self.diagonal,
            &index,
            n as usize,
        );
        writeln!(out, "%%MatrixMarket matrix coordinate real symmetric")?;
        writeln!(out, "{} {} {}", n, n, a.values.len())?;
        for c in 0..a.n {
            for p in a.col_ptr[c] as usize..a.col_ptr[c + 1] as usize {
                writeln!(out, "{} {} {:e}", a.row_idx[p] + 1, c + 1, a.values[p])?;
            }
        }
        Ok(())
    }
}

/// Intrinsic Delaunay triangulation by edge flips on intrinsic lengths.
mod idt {
    use crate::mesh::adjacency::{NONE, next_half_edge as nxt, prev_half_edge as prv};
    use crate::mesh::{HalfEdge, ManifoldMesh, VertexId, vec3};

    fn cot_from_lengths(a: f64, b: f64, c: f64) -> Option<f64> {
        // cot of the angle opposite side a.
        let s = (a + b + c) / 2.0;
        let a2 = s * (s - a) * (s - b) * (s - c);
        if !(a2 > 0.0) {
            return None;
        }
        let area = a2.sqrt();
        Some((b * b + c * c - a * a) / (4.0 * area))
    }

    /// The intrinsic triangulation being flipped: faces, half-edge twins
    /// and edges (#3F), edge lengths and one half-edge per edge (#E).
    struct Intrinsic {
        fv: Vec<[u32; 3]>,
        twin: Vec<u32>,
        edge: Vec<u32>,
        len: Vec<f64>,
        he_of: Vec<u32>,
    }

    impl Intrinsic {
        /// The mesh itself, with its Euclidean edge lengths.
        fn new(mesh: &ManifoldMesh) -> Self {
            let nf = mesh.num_faces();
            let ne = mesh.num_edges();
            let mut t = Intrinsic {
                fv: mesh.faces().to_vec(),
                twin: vec![NONE; 3 * nf],
                edge: vec![0u32; 3 * nf],
                len: vec![0.0; ne],
                he_of: vec![0u32; ne],
            };
            for h in 0..3 * nf as u32 {
                let hh = HalfEdge(h);
                t.twin[h as usize] = mesh.twin(hh).map_or(NONE, |t| t.0);
                let e = mesh.edge_of(hh);
                t.edge[h as usize] = e as u32;
                t.he_of[e] = h;
                t.len[e] = vec3::dist(mesh.position(mesh.from(hh)), mesh.position(mesh.to(hh)));
            }
            t
        }

        /// Flips edge `e` when it is not Delaunay and its two triangles
        /// form a convex quad: the new length and the four outer edges,
        /// `None` when it stays.
        fn try_flip(&mut self, e: u32) -> Option<(f64, [u32; 4])> {
            let (twin, edge, len) = (&self.twin, &self.edge, &self.len);
            let h = self.he_of[e as usize];
            let t = twin[h as usize];
            if t == NONE {
                return None;
            }
            let (h1, h2, t1, t2) = (nxt(h), prv(h), nxt(t), prv(t));
            let l_ij = len[e as usize];
            let l_jk = len[edge[h1 as usize] as usize];
            let l_ki = len[edge[h2 as usize] as usize];
            let l_il = len[edge[t1 as usize] as usize];
            let l_lj = len[edge[t2 as usize] as usize];
            let ck = cot_from_lengths(l_ij, l_jk, l_ki)?;
            let cl = cot_from_lengths(l_ij, l_il, l_lj)?;
            if ck + cl >= -1e-12 {
                return None;
            }
            // Convexity at i and j: lay the two triangles out in the plane
            // on either side of i-j.
            let xk = (l_ij * l_ij + l_ki * l_ki - l_jk * l_jk) / (2.0 * l_ij);
            let yk = (l_ki * l_ki - xk * xk).max(0.0).sqrt();
            let xl = (l_ij * l_ij + l_il * l_il - l_lj * l_lj) / (2.0 * l_ij);
            let yl = -(l_il * l_il - xl * xl).max(0.0).sqrt();
            // Segment k-l must cross the open segment i-j (x in (0, l_ij)).
            let s = yk / (yk - yl);
            let xc = xk + s * (xl - xk);
            if !(xc > 1e-12 * l_ij && xc < l_ij * (1.0 - 1e-12)) {
                return None;
            }
            let new_len = ((xk - xl).powi(2) + (yk - yl).powi(2)).sqrt();
            let (f0, f1) = (h / 3, t / 3);
            if f0 == f1 {
                return None;
            }
            let fv = &mut self.fv;
            let i = fv[f0 as usize][(h % 3) as usize];
            let j = fv[f0 as usize][(h1 % 3) as usize];
            let k = fv[f0 as usize][(h2 % 3) as usize];
            let l = fv[f1 as usize][(t2 % 3) as usize];
            // Outer half-edges: h2 k->i, t1 i->l, t2 l->j, h1 j->k.
            let outer = [
                (twin[h2 as usize], edge[h2 as usize]),
                (twin[t1 as usize], edge[t1 as usize]),
                (twin[t2 as usize], edge[t2 as usize]),
                (twin[h1 as usize], edge[h1 as usize]),
            ];
            fv[f0 as usize] = [k, i, l];
            fv[f1 as usize] = [l, j, k];
            let slots = [3 * f0, 3 * f0 + 1, 3 * f1, 3 * f1 + 1];
            for (s, (tw, ed)) in slots.iter().zip(outer) {
                self.twin[*s as usize] = tw;
                self.edge[*s as usize] = ed;
                self.he_of[ed as usize] = *s;
                if tw != NONE {
                    self.twin[tw as usize] = *s;
                }
            }
            let (n0, n1) = (3 * f0 + 2, 3 * f1 + 2);
            self.twin[n0 as usize] = n1;
            self.twin[n1 as usize] = n0;
            self.edge[n0 as usize] = e;
            self.edge[n1 as usize] = e;
            self.he_of[e as usize] = n0;
            self.len[e as usize] = new_len;
            Some((new_len, outer.map(|(_, ed)| ed)))
        }

        /// The cotangent weight of every edge from the intrinsic lengths,
        /// summed face by face in face order.
        fn cotan_weights(&self) -> Vec<f64> {
            let mut w = vec![0.0; self.len.len()];
            for f in 0..self.fv.len() {
                let ls = [0, 1, 2].map(|k| self.len[self.edge[3 * f + k] as usize]);
                for k in 0..3 {
                    // Side k (corner k -> k+1) is opposite corner k+2.
                    if let Some(c) = cot_from_lengths(ls[k], ls[(k + 1) % 3], ls[(k + 2) % 3]) {
                        w[self.edge[3 * f + k] as usize] += 0.5 * c;
                    }
                }
            }
            w
        }
    }

    /// Weight per original edge (0 for flipped-away edges), and flips.
    pub(super) fn weights(mesh: &ManifoldMesh) -> (Vec<f64>, usize) {
        let ne = mesh.num_edges();
        let mut tri = Intrinsic::new(mesh);
        let mut orig = vec![true; ne];
        let mut stack: Vec<u32> = (0..ne as u32).rev().collect();
        let mut queued = vec![true; ne];
        let mut flips = 0usize;
        let max_flips = 20 * ne + 100;
        while let Some(e) = stack.pop() {
            queued[e as usize] = false;
            if flips >= max_flips {
                continue;
            }
            let Some((new_len, outer)) = tri.try_flip(e) else {
                continue;
            };
            // Flipped back onto the original edge (same ends, same length)?
            let [a, b] = mesh.edges()[e as usize];
            let [k, l] = {
                let n0 = tri.he_of[e as usize] as usize;
                let t = tri.fv[n0 / 3];
                [t[0], t[2]]
            };
            let same_ends = (k.min(l), k.max(l)) == (a, b);
            let l0 = vec3::dist(mesh.position(VertexId(a)), mesh.position(VertexId(b)));
            orig[e as usize] = same_ends && (new_len - l0).abs() <= 1e-9 * l0;
            flips += 1;
            for ed in outer {
                if !queued[ed as usize] {
                    queued[ed as usize] = true;
                    stack.push(ed);
                }
            }
        }
        let mut w = tri.cotan_weights();
        for e in 0..ne {
            if !orig[e] {
                w[e] = 0.0;
            }
        }
        (w, flips)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::field::testutil::{Rng, jitter, spiky};
    use crate::shapes::{icosphere, torus};

    fn meshes() -> Vec<ManifoldMesh> {
        let s = icosphere(1.0, 3);
        vec![
            jitter(&s, 0.3, 7),
            s,
            torus(1.0, 0.3, 30, 12),
            jitter(&torus(1.0, 0.3, 30, 12), 0.35, 3),
            spiky(3),
        ]
    }

    const KINDS: [LaplacianKind; 3] = [
        LaplacianKind::Cotan,
        LaplacianKind::ClampedCotan,
        LaplacianKind::IntrinsicDelaunay,
    ];

    #[test]
    fn constants_in_kernel_symmetric_and_psd() {
        let mut rng = Rng(11);
        for m in meshes() {
            for kind in KINDS {
                let l = Laplacian::new(&m, kind);
                let y = l.apply(&m, &vec![1.0; m.num_vertices()]);
                let scale = l.diagonal.iter().fold(0.0f64, |a, b| a.max(b.abs()));
                assert!(
                    y.iter().all(|v| v.abs() <= 1e-12 * scale),
                    "{kind:?}: L1 != 0"
                );
                // Symmetry of the assembled matrix.
                let s = l.to_sparse(&m);
                let d = s.to_dense();
                for i in 0..m.num_vertices().min(200) {
                    for j in 0..m.num_vertices().min(200) {
                        assert_eq!(d[(i, j)], d[(j, i)]);
                    }
                }
                for _ in 0..5 {
                    let x: Vec<f64> = (0..m.num_vertices()).map(|_| rng.next() - 0.5).collect();
                    let lx = l.apply(&m, &x);
                    let q: f64 = x.iter().zip(&lx).map(|(a, b)| a * b).sum();
                    assert!(q >= -1e-12 * scale, "{kind:?}: x^T L x = {q}");
                }
                if kind.is_nonnegative() {
                    assert!(
                        l.weights.iter().all(|w| *w > 0.0),
                        "{kind:?}: a weight <= 0"
                    );
                }
            }
        }
    }

    #[test]
    fn jittered_meshes_do_have_negative_cotan_weights() {
        // Otherwise the robust tests above would test nothing.
        let m = jitter(&icosphere(1.0, 3), 0.3, 7);
        assert!(
            Laplacian::new(&m, LaplacianKind::Cotan)
                .weights
                .iter()
                .any(|w| *w < 0.0)
        );
    }

    /// P1 stiffness from hat-function gradients, an independent formula:
    /// K_ij = sum_f area_f grad(phi_i) . grad(phi_j).
    #[test]
    fn cotan_matches_p1_stiffness_from_gradients() {
        let m = jitter(&icosphere(1.0, 2), 0.2, 5);
        let n = m.num_vertices();
        let mut k = vec![vec![0.0; n]; n];
        for t in m.faces() {
            let p = t.map(|i| m.positions()[i as usize]);
            let nrm = vec3::cross(vec3::sub(p[1], p[0]), vec3::sub(p[2], p[0]));
            let a2 = vec3::norm(nrm);
            let nu = vec3::scale(nrm, 1.0 / a2);
            let g: Vec<[f64; 3]> = (0..3)
                .map(|c| {
                    vec3::scale(
                        vec3::cross(nu, vec3::sub(p[(c + 2) % 3], p[(c + 1) % 3])),
                        1.0 / a2,
                    )
                })
                .collect();
            for i in 0..3 {
                for j in 0..3 {
                    k[t[i] as usize][t[j] as usize] += a2 / 2.0 * vec3::dot(g[i], g[j]);
                }
            }
        }
        let l = Laplacian::new(&m, LaplacianKind::Cotan)
            .to_sparse(&m)
            .to_dense();
        for i in 0..n {
            for j in 0..n {
                assert!(
                    (l[(i, j)] - k[i][j]).abs() < 1e-10,
                    "({i},{j}) {} vs {}",
                    l[(i, j)],
                    k[i][j]
                );
            }
        }
    }

    #[test]
    fn intrinsic_delaunay_leaves_delaunay_meshes_alone_and_flips_bad_ones() {
        let m = icosphere(1.0, 3); // all angles acute: already Delaunay
        let c = Laplacian::new(&m, LaplacianKind::Cotan);
        let i = Laplacian::new(&m, LaplacianKind::IntrinsicDelaunay);
        assert_eq!(i.flips, 0);
        for (a, b) in c.weights.iter().zip(&i.weights) {
            assert!((a - b).abs() < 1e-12);
        }
        let j = jitter(&m, 0.3, 7);
        let i = Laplacian::new(&j, LaplacianKind::IntrinsicDelaunay);
        assert!(i.flips > 0);
        // The flips keep the total area (mass) unchanged.
        let c = Laplacian::new(&j, LaplacianKind::Cotan);
        let (a, b): (f64, f64) = (c.mass.iter().sum(), i.mass.iter().sum());
        assert!((a - b).abs() < 1e-12 * a);
    }

    #[test]
    fn mass_sums_to_area_and_degenerate_faces_are_skipped() {
        let m = icosphere(1.0, 4);
        let l = Laplacian::new(&m, LaplacianKind::Cotan);
        let area: f64 = l.mass.iter().sum();
        assert!((area - 4.0 * std::f64::consts::PI).abs() < 0.02);
        let (_, f) = icosphere(1.0, 1).into_parts();
        let flat = ManifoldMesh::new(vec![[0.0; 3]; 42], f).unwrap();
        let l = Laplacian::new(&flat, LaplacianKind::ClampedCotan);
        assert_eq!(l.degenerate_faces, flat.num_faces());
        assert!(l.weights.iter().all(|w| w.is_finite()));
    }
}
