//! A Dirichlet problem solved with the factor of another one on the same
//! Laplacian whose constrained set differs in a few vertices.
//!
//! The rig's rerun from the head keeps most feature points of the first
//! pass (the limb tips) and moves the source: a fresh factorization of
//! `L_FF` (ordering and numeric, about 70 ms at 42k vertices) for a set
//! that differs in a handful of vertices. With `F1` the free vertices of
//! the factored problem, `R` the vertices newly constrained (in `F1`) and
//! `Q` the ones newly free (constrained in it), the new problem is the
//! bordered system
//!
//! ```text
//! L_11 y + L_1Q x_Q - E_R l = b_1     (rows of R absorb the multipliers l)
//! L_Q1 y + L_QQ x_Q         = b_Q
//! y_R                       = g_R
//! ```
//!
//! and with `G = L_11^-1` (the factor) `y = G b_1 - G L_1Q x_Q + G E_R l`:
//! the `|Q| + |R|` columns `G L_1Q` and `G E_R` are solved once (one
//! blocked solve), and each set of values costs one solve and a small
//! dense system (the Schur complement, LU with partial pivoting). Results
//! equal a fresh factorization's up to rounding; every solve checks its
//! residual on the new free vertices and fails (the caller factors afresh)
//! when it is not at rounding level.

use super::harmonic::{HarmonicSolver, check_constraints};
use super::laplacian::Laplacian;
use super::{FieldError, ScalarField};
use crate::mesh::{ManifoldMesh, VertexId};
use std::sync::Arc;

/// Most vertices by which the two constrained sets may differ: beyond, a
/// fresh factorization is about as cheap as the extra columns.
pub(crate) const MAX_CHANGES: usize = 24;

/// Largest residual accepted, relative to `diag * max |u|`.
const RESIDUAL_TOL: f64 = 1e-8;

/// The problem of `constrained` solved through a factored problem of the
/// same Laplacian ([`UpdatedSolver::new`]).
#[derive(Debug)]
pub(crate) struct UpdatedSolver {
    base: Arc<HarmonicSolver>,
    n: usize,
    constrained: Vec<VertexId>,
    /// Per vertex of `Q`, the vertex.
    released: Vec<u32>,
    /// Per vertex of `R`: its free index in the base and its slot in
    /// `constrained`.
    pinned: Vec<(u32, u32)>,
    /// (base free index, slot, weight): edges from `F1` to kept constrained vertices.
    coupling: Vec<(u32, u32, f64)>,
    /// (index in Q, slot, weight): edges from `Q` to kept constrained vertices.
    coupling_q: Vec<(u32, u32, f64)>,
    /// Per vertex of `Q`: (base free index, matrix entry) of its row of `L_Q1`.
    rows_q: Vec<Vec<(u32, f64)>>,
    /// `G [L_1Q | E_R]`, #free of the base by `m`, column-major.
    columns: Vec<f64>,
    /// The Schur complement's LU (m by m, row-major) and row permutation.
    lu: Vec<f64>,
    perm: Vec<usize>,
}

impl UpdatedSolver {
    /// The problem of `constrained` on `laplacian` (the one `base` was
    /// factored from), or `None` when the sets differ in more than
    /// [`MAX_CHANGES`] vertices or the small system is singular.
    ///
    /// # Errors
    /// As [`HarmonicSolver::new`] for the constrained list.
    pub fn new(
        base: &Arc<HarmonicSolver>,
        mesh: &ManifoldMesh,
        laplacian: &Laplacian,
        constrained: &[VertexId],
    ) -> Result<Option<UpdatedSolver>, FieldError> {
        let n = mesh.num_vertices();
        let slot = check_constraints(mesh, constrained, true)?;
        let free1 = base.free();
        if free1.is_empty() {
            return Ok(None);
        }
        let mut index1 = vec![u32::MAX; n];
        for (i, &v) in free1.iter().enumerate() {
            index1[v as usize] = i as u32;
        }
        let released: Vec<u32> = base
            .constrained()
            .iter()
            .filter(|v| slot[v.idx()] == u32::MAX)
            .map(|v| v.0)
            .collect();
        let pinned: Vec<(u32, u32)> = constrained
            .iter()
            .filter(|v| index1[v.idx()] != u32::MAX)
            .map(|v| (index1[v.idx()], slot[v.idx()]))
            .collect();
        let (nq, m) = (released.len(), released.len() + pinned.len());
        if m > MAX_CHANGES {
            return Ok(None);
        }
        let mut q_of = vec![u32::MAX; n];
        for (i, &q) in released.iter().enumerate() {
            q_of[q as usize] = i as u32;
        }
        let nf = free1.len();
        let mut columns = vec![0.0; nf * m];
        let mut coupling = Vec::new();
        let mut coupling_q = Vec::new();
        let mut rows_q = vec![Vec::new(); nq];
        let mut qq = vec![0.0; nq * nq];
        for (i, &q) in released.iter().enumerate() {
            qq[i * nq + i] = laplacian.diagonal[q as usize];
        }
        // Kept constrained: constrained here and not free in the base.
        let kept = |v: usize| slot[v] != u32::MAX && index1[v] == u32::MAX;
        for (e, &[a, b]) in mesh.edges().iter().enumerate() {
            let w = laplacian.weights[e];
            for (u, v) in [(a as usize, b as usize), (b as usize, a as usize)] {
                if index1[u] != u32::MAX {
                    if q_of[v] != u32::MAX {
                        columns[q_of[v] as usize * nf + index1[u] as usize] = -w;
                    } else if kept(v) {
                        coupling.push((index1[u], slot[v], w));
                    }
                } else if q_of[u] != u32::MAX {
                    let i = q_of[u] as usize;
                    if index1[v] != u32::MAX {
                        rows_q[i].push((index1[v], -w));
                    } else if q_of[v] != u32::MAX {
                        qq[i * nq + q_of[v] as usize] = -w;
                    } else if kept(v) {
                        coupling_q.push((i as u32, slot[v], w));
                    }
                }
            }
        }
        for (r, &(i, _)) in pinned.iter().enumerate() {
            columns[(nq + r) * nf + i as usize] = 1.0;
        }
        base.solve_free(&mut columns, m);
        let sign = |j: usize| if j < nq { -1.0 } else { 1.0 };
        let mut schur = vec![0.0; m * m];
        for i in 0..nq {
            for j in 0..m {
                let col = &columns[j * nf..(j + 1) * nf];
                let lc: f64 = rows_q[i].iter().map(|&(p, a)| a * col[p as usize]).sum();
                let own = if j < nq { qq[i * nq + j] } else { 0.0 };
                schur[i * m + j] = own + sign(j) * lc;
            }
        }
        for (r, &(p, _)) in pinned.iter().enumerate() {
            for j in 0..m {
                schur[(nq + r) * m + j] = sign(j) * columns[j * nf + p as usize];
            }
        }
        let Some((lu, perm)) = lu_factor(schur, m) else {
            return Ok(None);
        };
        Ok(Some(UpdatedSolver {
            base: Arc::clone(base),
            n,
            constrained: constrained.to_vec(),
            released,
            pinned,
            coupling,
            coupling_q,
            rows_q,
            columns,
            lu,
            perm,
        }))
    }

    /// The constrained vertices, in the order values are given.
    pub fn constrained(&self) -> &[VertexId] {
        &self.constrained
    }

    /// Solves for one set of values (one per constrained vertex, in order)
    /// on `laplacian` of `mesh` (those given to [`UpdatedSolver::new`]).
    ///
    /// # Errors
    /// [`FieldError::BadConstraintValues`] for a wrong count or a
    /// non-finite value; [`FieldError::SingularSystem`] when the residual
    /// is above rounding level (factor the problem afresh).
    pub fn solve(
        &self,
        mesh: &ManifoldMesh,
        laplacian: &Laplacian,
        values: &[f64],
    ) -> Result<ScalarField, FieldError> {
        if values.len() != self.constrained.len() || values.iter().any(|x| !x.is_finite()) {
            return Err(FieldError::BadConstraintValues(format!(
                "{} values (finite) expected for {} constrained vertices",
                values.len(),
                self.constrained.len()
            )));
        }
        let free1 = self.base.free();
        let (nf, nq, m) = (free1.len(), self.released.len(), self.perm.len());
        let mut y = vec![0.0; nf];
        for &(i, s, w) in &self.coupling {
            y[i as usize] += w * values[s as usize];
        }
        self.base.solve_free(&mut y, 1);
        let mut rhs = vec![0.0; m];
        for &(i, s, w) in &self.coupling_q {
            rhs[i as usize] += w * values[s as usize];
        }
        for (i, row) in self.rows_q.iter().enumerate() {
            rhs[i] -= row.iter().map(|&(p, a)| a * y[p as usize]).sum::<f64>();
        }
        for (r, &(p, s)) in self.pinned.iter().enumerate() {
            rhs[nq + r] = values[s as usize] - y[p as usize];
        }
        let z = lu_solve(&self.lu, &self.perm, rhs);
        for (j, &zj) in z.iter().enumerate() {
            let c = if j < nq { -zj } else { zj };
            let col = &self.columns[j * nf..(j + 1) * nf];
            for (yi, &ci) in y.iter_mut().zip(col) {
                *yi += c * ci;
            }
        }
        let mut u = vec![0.0; self.n];
        for (i, &v) in free1.iter().enumerate() {
            u[v as usize] = y[i];
        }
        for (i, &q) in self.released.iter().enumerate() {
            u[q as usize] = z[i];
        }
        for (s, v) in self.constrained.iter().enumerate() {
            u[v.idx()] = values[s];
        }
        self.check_residual(mesh, laplacian, &u)?;
        ScalarField::new(u)
    }

    /// Fails unless `L u = 0` holds to rounding at every free vertex.
    fn check_residual(
        &self,
        mesh: &ManifoldMesh,
        laplacian: &Laplacian,
        u: &[f64],
    ) -> Result<(), FieldError> {
        let mut acc = vec![0.0; self.n];
        for (e, &[a, b]) in mesh.edges().iter().enumerate() {
            let w = laplacian.weights[e];
            acc[a as usize] += w * u[b as usize];
            acc[b as usize] += w * u[a as usize];
        }
        let mut fixed = vec![false; self.n];
        for v in &self.constrained {
            fixed[v.idx()] = true;
        }
        let scale = u
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()))
            .max(f64::MIN_POSITIVE);
        for v in 0..self.n {
            let d = laplacian.diagonal[v];
            if !fixed[v] && (d * u[v] - acc[v]).abs() > RESIDUAL_TOL * d * scale {
                return Err(FieldError::SingularSystem {
                    vertex: v as u32,
                    reason: "the updated solve's residual is above rounding".into(),
                });
            }
        }
        Ok(())
    }
}

/// LU with partial pivoting of the `m` by `m` row-major `a`; `None` when
/// a pivot is zero or tiny against the largest entry.
fn lu_factor(mut a: Vec<f64>, m: usize) -> Option<(Vec<f64>, Vec<usize>)> {
    let big = a.iter().fold(0.0f64, |x, y| x.max(y.abs()));
    let mut perm: Vec<usize> = (0..m).collect();
    for k in 0..m {
        let p = (k..m).max_by(|&i, &j| a[i * m + k].abs().total_cmp(&a[j * m + k].abs()))?;
        let pivot = a[p * m + k].abs();
        if pivot.is_nan() || pivot <= 1e-14 * big {
            return None;
        }
        if p != k {
            for j in 0..m {
                a.swap(k * m + j, p * m + j);
            }
            perm.swap(k, p);
        }
        for i in k + 1..m {
            let f = a[i * m + k] / a[k * m + k];
            a[i * m + k] = f;
            for j in k + 1..m {
                a[i * m + j] -= f * a[k * m + j];
            }
        }
    }
    Some((a, perm))
}

/// Solves `A x = b` with the factors of [`lu_factor`].
fn lu_solve(lu: &[f64], perm: &[usize], b: Vec<f64>) -> Vec<f64> {
    let m = perm.len();
    let mut x: Vec<f64> = perm.iter().map(|&p| b[p]).collect();
    for i in 0..m {
        for j in 0..i {
            x[i] -= lu[i * m + j] * x[j];
        }
    }
    for i in (0..m).rev() {
        for j in i + 1..m {
            x[i] -= lu[i * m + j] * x[j];
        }
        x[i] /= lu[i * m + i];
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::field::laplacian::LaplacianKind;

    /// A fresh factorization's field for `constraints`.
    fn fresh(mesh: &ManifoldMesh, l: &Laplacian, constraints: &[(VertexId, f64)]) -> Vec<f64> {
        let vs: Vec<VertexId> = constraints.iter().map(|c| c.0).collect();
        let vals: Vec<f64> = constraints.iter().map(|c| c.1).collect();
        let f = HarmonicSolver::new(mesh, l, &vs)
            .unwrap()
            .solve(&vals)
            .unwrap();
        (0..mesh.num_vertices())
            .map(|v| f.value(VertexId(v as u32)))
            .collect()
    }

    fn updated(
        base: &Arc<HarmonicSolver>,
        mesh: &ManifoldMesh,
        l: &Laplacian,
        constraints: &[(VertexId, f64)],
    ) -> Option<Vec<f64>> {
        let vs: Vec<VertexId> = constraints.iter().map(|c| c.0).collect();
        let vals: Vec<f64> = constraints.iter().map(|c| c.1).collect();
        let s = UpdatedSolver::new(base, mesh, l, &vs).unwrap()?;
        let f = s.solve(mesh, l, &vals).unwrap();
        Some(
            (0..mesh.num_vertices())
                .map(|v| f.value(VertexId(v as u32)))
                .collect(),
        )
    }

    fn max_diff(a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
    }

    /// Constraint sets that release, pin and keep vertices (neighbours of
    /// each other among them, so that every coupling kind occurs): the
    /// updated field equals a fresh factorization's to 1e-10.
    #[test]
    fn updated_fields_equal_fresh_factorizations() {
        for kind in [LaplacianKind::ClampedCotan, LaplacianKind::Cotan] {
            let mesh = crate::shapes::icosphere(1.0, 3);
            let l = Laplacian::new(&mesh, kind);
            // A neighbour of `v` that none of the lists below uses.
            let used = [0u32, 7, 11, 12, 40, 90, 200, 333, 500, 600];
            let nb = |v: u32| -> u32 {
                mesh.edges()
                    .iter()
                    .filter(|e| e[0] == v || e[1] == v)
                    .map(|e| if e[0] == v { e[1] } else { e[0] })
                    .find(|w| !used.contains(w))
                    .unwrap()
            };
            let c1: Vec<(VertexId, f64)> = [0u32, 7, 40, 90, 200, 333, nb(90)]
                .iter()
                .enumerate()
                .map(|(k, &v)| (VertexId(v), k as f64 * 0.3))
                .collect();
            let vs1: Vec<VertexId> = c1.iter().map(|c| c.0).collect();
            let base = Arc::new(HarmonicSolver::new(&mesh, &l, &vs1).unwrap());
            let cases: Vec<Vec<(u32, f64)>> = vec![
                // Source moved to a neighbour of a released vertex.
                vec![
                    (nb(0), 0.0),
                    (7, 1.0),
                    (40, 2.0),
                    (90, 0.5),
                    (200, 1.5),
                    (333, 0.2),
                ],
                // Only additions (one next to a kept vertex).
                vec![
                    (0, 0.0),
                    (7, 1.0),
                    (40, 2.0),
                    (90, 0.5),
                    (200, 1.5),
                    (333, 0.2),
                    (nb(90), 0.1),
                    (nb(7), 3.0),
                    (500, -1.0),
                ],
                // Only removals, values in another order.
                vec![(333, 0.0), (40, 1.0), (0, 2.0)],
                // Disjoint.
                vec![(11, 0.0), (12, 1.0), (600, 2.0)],
            ];
            for case in cases {
                let c2: Vec<(VertexId, f64)> =
                    case.iter().map(|&(v, x)| (VertexId(v), x)).collect();
                let want = fresh(&mesh, &l, &c2);
                let got = updated(&base, &mesh, &l, &c2).expect("within the change limit");
                assert!(
                    max_diff(&want, &got) < 1e-10,
                    "{kind:?} {case:?}: {}",
                    max_diff(&want, &got)
                );
            }
        }
    }

    /// Too many changes: none; a component without constraint: the error
    /// of a fresh solver.
    #[test]
    fn limits_and_errors() {
        let mesh = crate::shapes::icosphere(1.0, 3);
        let l = Laplacian::new(&mesh, LaplacianKind::ClampedCotan);
        let base = Arc::new(HarmonicSolver::new(&mesh, &l, &[VertexId(0), VertexId(5)]).unwrap());
        let many: Vec<VertexId> = (100..100 + MAX_CHANGES as u32 + 1).map(VertexId).collect();
        assert!(
            UpdatedSolver::new(&base, &mesh, &l, &many)
                .unwrap()
                .is_none()
        );
        assert!(UpdatedSolver::new(&base, &mesh, &l, &[]).is_err());
        let dup = [VertexId(3), VertexId(3)];
        assert!(matches!(
            UpdatedSolver::new(&base, &mesh, &l, &dup),
            Err(FieldError::DuplicateFeature { .. })
        ));
    }
}
