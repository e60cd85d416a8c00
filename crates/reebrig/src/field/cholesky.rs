//! Sparse symmetric positive definite factorization (faer supernodal LLT
//! with AMD ordering), shared by the harmonic solver and the heat method.
//!
//! The matrix is given as its lower triangle in compressed sparse columns
//! (row indices sorted in each column, diagonal first). The symbolic analysis
//! (ordering + elimination tree + supernodes) is done once in
//! [`SpdFactor::new`]; [`SpdFactor::refactor`] reuses it for new values on
//! the same pattern. TOOLCHAIN.md: supernodal beats simplicial by 3x on the
//! numeric step at 173k vertices and more at 1M, so it is forced.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltError as DenseLltError;
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};
use std::time::Instant;

/// A lower-triangular CSC pattern with values: `n` by `n`.
#[derive(Clone, Debug)]
pub(crate) struct LowerCsc {
    pub n: usize,
    /// n + 1
    pub col_ptr: Vec<u32>,
    /// nnz, sorted per column, diagonal first
    pub row_idx: Vec<u32>,
    /// nnz
    pub values: Vec<f64>,
}

/// Why a factorization failed, in the matrix's own index space.
#[derive(Clone, Copy, Debug)]
pub(crate) enum FactorError {
    /// The matrix is not numerically positive definite; the row/column
    /// (original index) where the pivot failed, when known.
    NotPositiveDefinite(Option<usize>),
    /// faer could not allocate or the structure overflowed.
    Generic,
}

/// Seconds spent in each step.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct FactorTimes {
    pub symbolic: f64,
    pub numeric: f64,
}

/// A symbolic + numeric Cholesky factor.
pub(crate) struct SpdFactor {
    symbolic: SymbolicCholesky<u32>,
    l_values: Vec<f64>,
    pub times: FactorTimes,
}

impl std::fmt::Debug for SpdFactor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SpdFactor")
            .field("n", &self.symbolic.nrows())
            .field("factor_values", &self.l_values.len())
            .finish()
    }
}

impl SpdFactor {
    /// Symbolic analysis and numeric factorization of `a` (n >= 1).
    pub fn new(a: &LowerCsc) -> Result<Self, FactorError> {
        let t0 = Instant::now();
        let sym = SymbolicSparseColMatRef::new_checked(a.n, a.n, &a.col_ptr, None, &a.row_idx);
        let symbolic = factorize_symbolic_cholesky(
            sym,
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams {
                supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
                ..Default::default()
            },
        )
        .map_err(|_| FactorError::Generic)?;
        let t1 = Instant::now();
        let mut f = SpdFactor {
            l_values: vec![0.0; symbolic.len_val()],
            symbolic,
            times: FactorTimes {
                symbolic: (t1 - t0).as_secs_f64(),
                numeric: 0.0,
            },
        };
        f.refactor(a)?;
        Ok(f)
    }

    /// Numeric factorization of new values on the pattern given to `new`.
    pub fn refactor(&mut self, a: &LowerCsc) -> Result<(), FactorError> {
        let t0 = Instant::now();
        let sym = SymbolicSparseColMatRef::new_checked(a.n, a.n, &a.col_ptr, None, &a.row_idx);
        let mat = SparseColMatRef::new(sym, &a.values);
        let mut buf = MemBuffer::new(
            self.symbolic
                .factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
        );
        let res = self.symbolic.factorize_numeric_llt(
            &mut self.l_values,
            mat,
            Side::Lower,
            Default::default(),
            Par::Seq,
            MemStack::new(&mut buf),
            Default::default(),
        );
        self.times.numeric = t0.elapsed().as_secs_f64();
        match res {
            Ok(_) => Ok(()),
            Err(DenseLltError::NonPositivePivot { index }) => {
                // `index` is in the permuted order: map back.
                let orig = self
                    .symbolic
                    .perm()
                    .map(|p| p.arrays().0.get(index).map(|&i| i as usize))
                    .unwrap_or(Some(index));
                Err(FactorError::NotPositiveDefinite(orig))
            }
        }
    }

    /// Solves A X = B in place; `b` is n x k column-major (column j at
    /// `b[j*n..(j+1)*n]`).
    pub fn solve_in_place(&self, b: &mut [f64], k: usize) {
        let n = self.symbolic.nrows();
        debug_assert_eq!(b.len(), n * k);
        if n == 0 || k == 0 {
            return;
        }
        let llt = LltRef::new(&self.symbolic, &self.l_values);
        let mut buf = MemBuffer::new(llt.solve_in_place_scratch::<f64>(k, Par::Seq));
        let rhs = MatMut::from_column_major_slice_mut(b, n, k);
        llt.solve_in_place_with_conj(Conj::No, rhs, Par::Seq, MemStack::new(&mut buf));
    }

    /// Bytes held by the factor values.
    pub fn factor_bytes(&self) -> usize {
        self.l_values.len() * 8
    }
}

/// Builds the lower triangle of `diag_i + sum off-diagonal` restricted to
/// the `free` vertices from an undirected edge list sorted by `(a, b)`,
/// `a < b`, with one off-diagonal value per edge. `index[v]` is the free
/// index of vertex v or `u32::MAX`; it must be increasing on the free
/// vertices, so that the sorted edge list yields sorted columns directly
/// (no sort, one linear pass).
pub(crate) fn lower_from_edges(
    edges: &[[u32; 2]],
    off: &[f64],
    diag: &[f64],
    index: &[u32],
    n_free: usize,
) -> LowerCsc {
    let mut count = vec![1u32; n_free + 1];
    for &[a, b] in edges {
        let (ia, ib) = (index[a as usize], index[b as usize]);
        if ia != u32::MAX && ib != u32::MAX {
            count[ia as usize] += 1;
        }
    }
    let mut col_ptr = Vec::with_capacity(n_free + 1);
    let mut acc = 0u32;
    for c in count.iter().take(n_free) {
        col_ptr.push(acc);
        acc += c;
    }
    col_ptr.push(acc);
    let nnz = acc as usize;
    let mut row_idx = vec![0u32; nnz];
    let mut values = vec![0.0; nnz];
    let mut fill: Vec<u32> = col_ptr[..n_free].to_vec();
    for (v, &i) in index.iter().enumerate() {
        if i != u32::MAX {
            let p = fill[i as usize] as usize;
            row_idx[p] = i;
            values[p] = diag[v];
            fill[i as usize] += 1;
        }
    }
    for (e, &[a, b]) in edges.iter().enumerate() {
        let (ia, ib) = (index[a as usize], index[b as usize]);
        if ia != u32::MAX && ib != u32::MAX {
            let p = fill[ia as usize] as usize;
            row_idx[p] = ib;
            values[p] = off[e];
            fill[ia as usize] += 1;
        }
    }
    LowerCsc {
        n: n_free,
        col_ptr,
        row_idx,
        values,
    }
}
