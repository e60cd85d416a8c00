//! Harmonic fields: Laplace's equation with Dirichlet values at constrained
//! vertices, solved by sparse Cholesky (seed 2.3.3, DESIGN "Field").
//!
//! Place in the pipeline: `mesh -> field`; the Reeb graph is built on the
//! result, and the skinning stage reuses [`HarmonicSolver`] for many
//! right-hand sides (STYLE pattern 2).
//!
//! # Method
//! With `L` the stiffness matrix of [`super::laplacian`] (positive
//! semi-definite, `L · 1 = 0`), `C` the constrained vertices and `F` the
//! others, the harmonic field `u` has `u_C = g` and solves
//! `L_FF u_F = -L_FC g` (plus a source term for Poisson problems, used by
//! the heat method). `L_FF` is symmetric positive definite when every
//! connected component holds a constraint and the weights connect it; it is
//! factored once (faer supernodal LLT, AMD ordering: TOOLCHAIN.md), and each
//! new set of values costs two triangular solves. Twenty right-hand sides
//! solved at once cost about four single solves ([`HarmonicSolver::solve_many`]).
//!
//! # Conventions
//! Constraint values are given in the order of the constrained vertices
//! passed to [`HarmonicSolver::new`]. Output: one value per vertex (#V).
//!
//! # Errors
//! [`FieldError::FeatureOutOfRange`], [`FieldError::DuplicateFeature`],
//! [`FieldError::UnconstrainedComponent`] (naming the component: never NaN),
//! [`FieldError::SingularSystem`] (naming the vertex),
//! [`FieldError::BadConstraintValues`].
//!
//! # Example
//! ```
//! use reebrig::field::harmonic::{harmonic_field, HarmonicOptions};
//! use reebrig::mesh::VertexId;
//! let m = reebrig::shapes::icosphere(1.0, 3);
//! let f = harmonic_field(&m, &[(VertexId(0), 0.0), (VertexId(3), 1.0)], &HarmonicOptions::default()).unwrap();
//! assert_eq!(f.range(), (0.0, 1.0));
//! ```
//!
//! # Knobs and costs
//! | knob | effect |
//! |---|---|
//! | [`HarmonicOptions::laplacian`] | `ClampedCotan` (default) obeys the maximum principle; `Cotan` is the plain P1 operator (more accurate on good meshes, spurious extrema on obtuse ones) |
//!
//! Cost on one core (thread CPU time, `benches/field.rs`, the armadillo
//! subdivided to 58k vertices): Laplacian 5 ms, assembly 4 ms, symbolic
//! 28 ms, numeric 72 ms, one solve 12 ms, twenty solves 41 ms: the whole
//! field in about 125 ms. At 933k: 5.2 s, 1.3 GB peak.
#![allow(clippy::neg_cmp_op_on_partial_ord)] // `!(x > t)` is the NaN-safe test

use super::cholesky::{FactorError, SpdFactor, lower_from_edges};
use super::laplacian::{Laplacian, LaplacianKind};
use super::{FieldError, ScalarField, check_vertex};
use crate::mesh::{ManifoldMesh, VertexId};
use std::time::Instant;

/// Options of [`harmonic_field`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HarmonicOptions {
    /// Edge weights. Default: [`LaplacianKind::ClampedCotan`] (robust, no
    /// spurious extremum).
    pub laplacian: LaplacianKind,
}

/// Seconds spent in each step of building a [`HarmonicSolver`].
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct SolverTimings {
    /// Building the reduced matrix `L_FF` and the coupling to constraints.
    pub assembly: f64,
    /// Symbolic analysis (ordering, elimination tree, supernodes).
    pub symbolic: f64,
    /// Numeric factorization.
    pub numeric: f64,
}

/// A factored Dirichlet problem: solve for many sets of constraint values.
#[derive(Debug)]
pub struct HarmonicSolver {
    n: usize,
    constrained: Vec<VertexId>,
    /// Free vertices in increasing id order; position = free index.
    free: Vec<u32>,
    /// (free index, constraint slot, weight) for every edge free-constrained.
    coupling: Vec<(u32, u32, f64)>,
    factor: Option<SpdFactor>,
    /// Time spent in each step of [`HarmonicSolver::new`].
    pub timings: SolverTimings,
}

/// Checks a list of constrained vertices: in range, no duplicate, every
/// component covered.
pub(crate) fn check_constraints(
    mesh: &ManifoldMesh,
    constrained: &[VertexId],
    require_cover: bool,
) -> Result<Vec<u32>, FieldError> {
    let n = mesh.num_vertices();
    let mut slot = vec![u32::MAX; n];
    for (k, v) in constrained.iter().enumerate() {
        check_vertex(k, *v, n)?;
        if slot[v.idx()] != u32::MAX {
            return Err(FieldError::DuplicateFeature {
                vertex: v.0,
                first: slot[v.idx()] as usize,
                second: k,
            });
        }
        slot[v.idx()] = k as u32;
    }
    if !require_cover {
        return Ok(slot);
    }
    let mut covered = vec![false; mesh.components().len()];
    for v in constrained {
        covered[mesh.component_of(*v)] = true;
    }
    if let Some(c) = covered.iter().position(|c| !c) {
        let comp = &mesh.components()[c];
        return Err(FieldError::UnconstrainedComponent {
            component: c,
            first_vertex: comp.first_vertex,
            vertices: comp.vertices,
        });
    }
    Ok(slot)
}

impl HarmonicSolver {
    /// Factors the Dirichlet problem of `laplacian` (built on `mesh`) with
    /// the vertices `constrained` fixed. O(nnz(L factor)).
    ///
    /// # Errors
    /// See the module doc.
    pub fn new(
        mesh: &ManifoldMesh,
        laplacian: &Laplacian,
        constrained: &[VertexId],
    ) -> Result<Self, FieldError> {
        Self::with_shift(
            mesh,
            &laplacian.weights,
            &laplacian.diagonal,
            constrained,
            true,
        )
    }

    /// Factors the positive definite `diag(diagonal) - W` with no
    /// constraint (the heat step `M + t L`).
    pub(crate) fn unconstrained(
        mesh: &ManifoldMesh,
        weights: &[f64],
        diagonal: &[f64],
    ) -> Result<Self, FieldError> {
        Self::with_shift(mesh, weights, diagonal, &[], false)
    }

    /// The same on the matrix `diag(diagonal) - W` (off-diagonal `-w_e` on
    /// mesh edge `e`).
    fn with_shift(
        mesh: &ManifoldMesh,
        weights: &[f64],
        diagonal: &[f64],
        constrained: &[VertexId],
        require_cover: bool,
    ) -> Result<Self, FieldError> {
        let t0 = Instant::now();
        let n = mesh.num_vertices();
        let slot = check_constraints(mesh, constrained, require_cover)?;
        let mut index = vec![u32::MAX; n];
        let mut free = Vec::with_capacity(n - constrained.len());
        for v in 0..n {
            if slot[v] == u32::MAX {
                index[v] = free.len() as u32;
                free.push(v as u32);
            }
        }
        let mut coupling = Vec::new();
        for (e, &[a, b]) in mesh.edges().iter().enumerate() {
            let (sa, sb) = (slot[a as usize], slot[b as usize]);
            if sa == u32::MAX && sb != u32::MAX {
                coupling.push((index[a as usize], sb, weights[e]));
            } else if sb == u32::MAX && sa != u32::MAX {
                coupling.push((index[b as usize], sa, weights[e]));
            }
        }
        for &v in &free {
            let d = diagonal[v as usize];
            if !(d > 0.0) || !d.is_finite() {
                return Err(FieldError::SingularSystem {
                    vertex: v,
                    reason: format!(
                        "its diagonal entry is {d} (all its faces have zero area, or its weights cancel)"
                    ),
                });
            }
        }
        let off: Vec<f64> = weights.iter().map(|w| -w).collect();
        let a = lower_from_edges(mesh.edges(), &off, diagonal, &index, free.len());
        let assembly = t0.elapsed().as_secs_f64();
        let factor = if free.is_empty() {
            None
        } else {
            Some(SpdFactor::new(&a).map_err(|e| match e {
                FactorError::NotPositiveDefinite(i) => {
                    let vertex = i.map_or(free[0], |i| free[i]);
                    FieldError::SingularSystem {
                        vertex,
                        reason: "the matrix is not positive definite there (negative cotangent weights on a bad mesh?); use the robust Laplacian".into(),
                    }
                }
                FactorError::Generic => {
                    FieldError::Internal("sparse Cholesky failed to allocate".into())
                }
            })?)
        };
        let timings = SolverTimings {
            assembly,
            symbolic: factor.as_ref().map_or(0.0, |f| f.times.symbolic),
            numeric: factor.as_ref().map_or(0.0, |f| f.times.numeric),
        };
        Ok(HarmonicSolver {
            n,
            constrained: constrained.to_vec(),
            free,
            coupling,
            factor,
            timings,
        })
    }

    /// The free vertices in increasing id (position = free index).
    pub(super) fn free(&self) -> &[u32] {
        &self.free
    }

    /// Solves `L_FF X = B` in place (`b`: #free by `k`, column-major);
    /// nothing to do when every vertex is constrained.
    pub(super) fn solve_free(&self, b: &mut [f64], k: usize) {
        if let Some(f) = &self.factor {
            f.solve_in_place(b, k);
        }
    }

    /// The constrained vertices, in the order values are given.
    pub fn constrained(&self) -> &[VertexId] {
        &self.constrained
    }

    /// Bytes held by the Cholesky factor.
    pub fn factor_bytes(&self) -> usize {
        self.factor.as_ref().map_or(0, SpdFactor::factor_bytes)
    }

    /// Solves for one set of constraint values (one per constrained vertex,
    /// in order) and returns the field with its total order.
    ///
    /// # Errors
    /// [`FieldError::BadConstraintValues`] for a wrong count or a non-finite
    /// value.
    pub fn solve(&self, values: &[f64]) -> Result<ScalarField, FieldError> {
        let mut out = self.solve_many(&[values.to_vec()])?;
        ScalarField::new(out.pop().expect("one column"))
    }

    /// Solves for many sets of constraint values at once (one blocked
    /// triangular solve). Returns one #V vector per column.
    ///
    /// # Errors
    /// As [`HarmonicSolver::solve`].
    pub fn solve_many(&self, columns: &[Vec<f64>]) -> Result<Vec<Vec<f64>>, FieldError> {
        self.solve_inner(columns, None)
    }

    /// Poisson: `L_FF u_F = s_F - L_FC g` with a per-vertex source `s` (#V,
    /// entries at constrained vertices ignored).
    pub(crate) fn solve_poisson(
        &self,
        values: &[f64],
        source: &[f64],
    ) -> Result<Vec<f64>, FieldError> {
        let mut r = self.solve_inner(&[values.to_vec()], Some(source))?;
        Ok(r.pop().expect("one column"))
    }

    fn solve_inner(
        &self,
        columns: &[Vec<f64>],
        source: Option<&[f64]>,
    ) -> Result<Vec<Vec<f64>>, FieldError> {
        let nc = self.constrained.len();
        for (j, c) in columns.iter().enumerate() {
            if c.len() != nc {
                return Err(FieldError::BadConstraintValues(format!(
                    "column {j} has {} values for {nc} constrained vertices",
                    c.len()
                )));
            }
            if let Some(k) = c.iter().position(|x| !x.is_finite()) {
                return Err(FieldError::BadConstraintValues(format!(
                    "value {k} of column {j} (vertex {}) is not finite",
                    self.constrained[k].0
                )));
            }
        }
        let nf = self.free.len();
        let k = columns.len();
        let mut b = vec![0.0; nf * k];
        for (j, c) in columns.iter().enumerate() {
            let col = &mut b[j * nf..(j + 1) * nf];
            if let Some(s) = source {
                for (i, &v) in self.free.iter().enumerate() {
                    col[i] = s[v as usize];
                }
            }
            for &(i, s, w) in &self.coupling {
                col[i as usize] += w * c[s as usize];
            }
        }
        if let Some(f) = &self.factor {
            f.solve_in_place(&mut b, k);
        }
        let mut out = Vec::with_capacity(k);
        for (j, c) in columns.iter().enumerate() {
            let mut u = vec![0.0; self.n];
            for (i, &v) in self.free.iter().enumerate() {
                u[v as usize] = b[j * nf + i];
            }
            for (s, v) in self.constrained.iter().enumerate() {
                u[v.idx()] = c[s];
            }
            if let Some(v) = u.iter().position(|x| !x.is_finite()) {
                return Err(FieldError::SingularSystem {
                    vertex: v as u32,
                    reason: "the solve produced a non-finite value".into(),
                });
            }
            out.push(u);
        }
        Ok(out)
    }
}

/// One-off harmonic field: builds the Laplacian, factors, solves.
///
/// `constraints`: (vertex, value) pairs, one per constrained vertex.
///
/// # Errors
/// See the module doc.
pub fn harmonic_field(
    mesh: &ManifoldMesh,
    constraints: &[(VertexId, f64)],
    opts: &HarmonicOptions,
) -> Result<ScalarField, FieldError> {
    let l = Laplacian::new(mesh, opts.laplacian);
    let vs: Vec<VertexId> = constraints.iter().map(|c| c.0).collect();
    let vals: Vec<f64> = constraints.iter().map(|c| c.1).collect();
    HarmonicSolver::new(mesh, &l, &vs)?.solve(&vals)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::field::critical::{CriticalKind, classify_all};
    use crate::field::testutil::{Rng, jitter, spiky};
    use crate::shapes::{icosphere, torus};

    fn random_constraints(n: usize, k: usize, rng: &mut Rng) -> Vec<(VertexId, f64)> {
        let mut picked: Vec<u32> = Vec::new();
        while picked.len() < k {
            let v = (rng.next() * n as f64) as u32;
            if !picked.contains(&v) {
                picked.push(v);
            }
        }
        picked
            .into_iter()
            .map(|v| (VertexId(v), rng.next() * 10.0))
            .collect()
    }

    /// Discrete maximum principle: with non-negative weights no vertex
    /// other than a constrained one is a minimum or a maximum, and the
    /// values stay within the range of the constraints.
    #[test]
    fn robust_harmonic_fields_have_no_interior_extremum() {
        let mut rng = Rng(42);
        let meshes = [
            icosphere(1.0, 3),
            jitter(&icosphere(1.0, 3), 0.3, 9),
            torus(1.0, 0.3, 40, 16),
            jitter(&torus(1.0, 0.3, 40, 16), 0.3, 2),
            spiky(3),
        ];
        for m in &meshes {
            for kind in [
                LaplacianKind::ClampedCotan,
                LaplacianKind::IntrinsicDelaunay,
            ] {
                let l = Laplacian::new(m, kind);
                for k in [2, 3, 7] {
                    let cons = random_constraints(m.num_vertices(), k, &mut rng);
                    let vs: Vec<VertexId> = cons.iter().map(|c| c.0).collect();
                    let vals: Vec<f64> = cons.iter().map(|c| c.1).collect();
                    let f = HarmonicSolver::new(m, &l, &vs)
                        .unwrap()
                        .solve(&vals)
                        .unwrap();
                    let lo = vals.iter().cloned().fold(f64::INFINITY, f64::min);
                    let hi = vals.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                    let (a, b) = f.range();
                    assert!(a >= lo - 1e-9 && b <= hi + 1e-9);
                    for (v, c) in classify_all(m, &f).iter().enumerate() {
                        if matches!(c.kind, CriticalKind::Minimum | CriticalKind::Maximum) {
                            assert!(
                                vs.contains(&VertexId(v as u32)),
                                "{kind:?}: spurious extremum at {v}"
                            );
                        }
                    }
                }
            }
        }
    }

    /// Reference: Gauss-Seidel on the same equations (u_i = sum w u_j /
    /// sum w), iterated to convergence.
    #[test]
    fn matches_gauss_seidel_on_a_small_mesh() {
        let m = jitter(&icosphere(1.0, 2), 0.2, 4);
        let mut rng = Rng(3);
        for kind in [LaplacianKind::Cotan, LaplacianKind::ClampedCotan] {
            let l = Laplacian::new(&m, kind);
            let cons = random_constraints(m.num_vertices(), 4, &mut rng);
            let mut u = vec![0.0; m.num_vertices()];
            let mut fixed = vec![false; m.num_vertices()];
            for (v, x) in &cons {
                u[v.idx()] = *x;
                fixed[v.idx()] = true;
            }
            let mut nb: Vec<Vec<(usize, f64)>> = vec![Vec::new(); m.num_vertices()];
            for (e, &[a, b]) in m.edges().iter().enumerate() {
                nb[a as usize].push((b as usize, l.weights[e]));
                nb[b as usize].push((a as usize, l.weights[e]));
            }
            for _ in 0..20000 {
                for i in 0..u.len() {
                    if !fixed[i] {
                        let s: f64 = nb[i].iter().map(|(j, w)| w * u[*j]).sum();
                        u[i] = s / l.diagonal[i];
                    }
                }
            }
            let f = harmonic_field(&m, &cons, &HarmonicOptions { laplacian: kind }).unwrap();
            for (a, b) in f.values().iter().zip(&u) {
                assert!((a - b).abs() < 1e-8, "{kind:?}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn solve_many_equals_single_solves_and_reuses_the_factor() {
        let m = torus(1.0, 0.4, 24, 10);
        let l = Laplacian::new(&m, LaplacianKind::Cotan);
        let vs = [VertexId(0), VertexId(77), VertexId(150)];
        let s = HarmonicSolver::new(&m, &l, &vs).unwrap();
        let cols = vec![
            vec![0.0, 1.0, 2.0],
            vec![5.0, -1.0, 0.5],
            vec![1.0, 1.0, 1.0],
        ];
        let many = s.solve_many(&cols).unwrap();
        // Blocked and single solves round differently (SIMD), by an ulp.
        for (c, u) in cols.iter().zip(&many) {
            let one = s.solve(c).unwrap();
            assert!(
                one.values()
                    .iter()
                    .zip(u)
                    .all(|(a, b)| (a - b).abs() < 1e-12)
            );
        }
        // Constant constraints give the constant field.
        assert!(many[2].iter().all(|x| (x - 1.0).abs() < 1e-12));
    }

    #[test]
    fn bad_constraints_are_clear_errors() {
        let m = icosphere(1.0, 2);
        let l = Laplacian::new(&m, LaplacianKind::ClampedCotan);
        let n = m.num_vertices();
        assert!(matches!(
            HarmonicSolver::new(&m, &l, &[VertexId(0), VertexId(n as u32)]),
            Err(FieldError::FeatureOutOfRange { index: 1, .. })
        ));
        assert!(matches!(
            HarmonicSolver::new(&m, &l, &[VertexId(4), VertexId(5), VertexId(4)]),
            Err(FieldError::DuplicateFeature {
                vertex: 4,
                first: 0,
                second: 2
            })
        ));
        let s = HarmonicSolver::new(&m, &l, &[VertexId(4)]).unwrap();
        assert!(matches!(
            s.solve(&[f64::NAN]),
            Err(FieldError::BadConstraintValues(_))
        ));
        assert!(matches!(
            s.solve(&[1.0, 2.0]),
            Err(FieldError::BadConstraintValues(_))
        ));
        // Two spheres, a constraint on the second only.
        let (mut p, mut f) = icosphere(1.0, 1).into_parts();
        let (p2, f2) = icosphere(1.0, 1).into_parts();
        let off = p.len() as u32;
        p.extend(p2.iter().map(|q| [q[0] + 5.0, q[1], q[2]]));
        f.extend(f2.iter().map(|t| t.map(|i| i + off)));
        let two = ManifoldMesh::new(p, f).unwrap();
        let err = harmonic_field(
            &two,
            &[(VertexId(off + 3), 1.0)],
            &HarmonicOptions::default(),
        );
        assert_eq!(
            err.unwrap_err(),
            FieldError::UnconstrainedComponent {
                component: 0,
                first_vertex: 0,
                vertices: 42
            }
        );
        // All faces of zero area: singular, named, no NaN.
        let (_, f) = icosphere(1.0, 1).into_parts();
        let flat = ManifoldMesh::new(vec![[1.0, 2.0, 3.0]; 42], f).unwrap();
        for kind in [LaplacianKind::Cotan, LaplacianKind::ClampedCotan] {
            let err = harmonic_field(
                &flat,
                &[(VertexId(0), 0.0)],
                &HarmonicOptions { laplacian: kind },
            );
            assert!(
                matches!(err, Err(FieldError::SingularSystem { .. })),
                "{kind:?}: {err:?}"
            );
        }
    }

    #[test]
    fn every_vertex_constrained_gives_the_values_back() {
        let m = icosphere(1.0, 0);
        let vs: Vec<(VertexId, f64)> = (0..12).map(|v| (VertexId(v), v as f64)).collect();
        let f = harmonic_field(&m, &vs, &HarmonicOptions::default()).unwrap();
        assert_eq!(
            f.values(),
            &(0..12).map(|v| v as f64).collect::<Vec<_>>()[..]
        );
    }
}
