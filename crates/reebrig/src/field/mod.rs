//! Scalar functions on the vertices of a mesh and their total order.
//!
//! Every later stage (critical points, Reeb graph, contours, skinning) runs
//! on a [`ScalarField`]: one finite value per vertex, made injective by the
//! total order "value, then vertex id" (simulation of simplicity, DESIGN
//! "Conventions"), so that every stage is deterministic.

pub mod critical;

use crate::mesh::VertexId;

/// Why a field could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FieldError {
    /// A value is NaN or infinite.
    #[error("the field value at vertex {vertex} is not finite")]
    NonFinite {
        /// The vertex at fault.
        vertex: u32,
    },
    /// The field has a different length than the mesh has vertices.
    #[error("the field has {got} values but the mesh has {expected} vertices")]
    WrongLength {
        /// Vertices of the mesh.
        expected: usize,
        /// Values given.
        got: usize,
    },
}

/// One value per vertex with the total order (value, then vertex id).
///
/// ```
/// use reebrig::field::ScalarField;
/// use reebrig::mesh::VertexId;
/// let f = ScalarField::new(vec![0.5, 0.0, 0.5]).unwrap();
/// // Ties are broken by vertex id: vertex 0 comes before vertex 2.
/// assert!(f.less(VertexId(0), VertexId(2)));
/// assert_eq!(f.sorted()[0], VertexId(1));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct ScalarField {
    values: Vec<f64>,
    /// Per vertex: its position in the total order. #V.
    rank: Vec<u32>,
    /// Vertices in increasing order. #V.
    sorted: Vec<VertexId>,
}

impl ScalarField {
    /// Builds the total order of `values` (one per vertex), O(V log V).
    ///
    /// # Errors
    /// [`FieldError::NonFinite`] naming the first NaN or infinite value.
    pub fn new(values: Vec<f64>) -> Result<Self, FieldError> {
        if let Some(v) = values.iter().position(|x| !x.is_finite()) {
            return Err(FieldError::NonFinite { vertex: v as u32 });
        }
        let mut sorted: Vec<VertexId> = (0..values.len() as u32).map(VertexId).collect();
        sorted.sort_unstable_by(|a, b| {
            values[a.idx()]
                .total_cmp(&values[b.idx()])
                .then(a.0.cmp(&b.0))
        });
        let mut rank = vec![0u32; values.len()];
        for (r, v) in sorted.iter().enumerate() {
            rank[v.idx()] = r as u32;
        }
        Ok(ScalarField {
            values,
            rank,
            sorted,
        })
    }

    /// Like [`ScalarField::new`], checking the length against a vertex count.
    ///
    /// # Errors
    /// [`FieldError::WrongLength`] or [`FieldError::NonFinite`].
    pub fn for_vertices(values: Vec<f64>, vertices: usize) -> Result<Self, FieldError> {
        if values.len() != vertices {
            return Err(FieldError::WrongLength {
                expected: vertices,
                got: values.len(),
            });
        }
        Self::new(values)
    }

    /// The values, #V.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    /// The value at a vertex.
    #[inline]
    pub fn value(&self, v: VertexId) -> f64 {
        self.values[v.idx()]
    }
    /// Position of `v` in the total order (0 = lowest).
    #[inline]
    pub fn rank(&self, v: VertexId) -> u32 {
        self.rank[v.idx()]
    }
    /// Per-vertex ranks, #V.
    pub fn ranks(&self) -> &[u32] {
        &self.rank
    }
    /// Vertices in increasing order.
    pub fn sorted(&self) -> &[VertexId] {
        &self.sorted
    }
    /// True when `a` comes before `b` in the total order.
    #[inline]
    pub fn less(&self, a: VertexId, b: VertexId) -> bool {
        self.rank[a.idx()] < self.rank[b.idx()]
    }
    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.values.len()
    }
    /// True for a field on no vertex.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
    /// (min, max) of the values; (0, 0) when empty.
    pub fn range(&self) -> (f64, f64) {
        match (self.sorted.first(), self.sorted.last()) {
            (Some(a), Some(b)) => (self.value(*a), self.value(*b)),
            _ => (0.0, 0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_is_total_and_rejects_nan() {
        let f = ScalarField::new(vec![1.0, -1.0, 1.0, 0.0]).unwrap();
        let s: Vec<u32> = f.sorted().iter().map(|v| v.0).collect();
        assert_eq!(s, vec![1, 3, 0, 2]);
        assert_eq!(f.rank(VertexId(2)), 3);
        assert_eq!(f.range(), (-1.0, 1.0));
        assert_eq!(
            ScalarField::new(vec![0.0, f64::NAN]).unwrap_err(),
            FieldError::NonFinite { vertex: 1 }
        );
        assert!(ScalarField::for_vertices(vec![0.0], 2).is_err());
    }
}
