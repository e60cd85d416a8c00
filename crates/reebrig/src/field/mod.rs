//! Scalar functions on the vertices of a mesh and their total order.
//!
//! Every later stage (critical points, Reeb graph, contours, skinning) runs
//! on a [`ScalarField`]: one finite value per vertex, made injective by the
//! total order "value, then vertex id" (simulation of simplicity, DESIGN
//! "Conventions"), so that every stage is deterministic.

pub(crate) mod cholesky;
pub mod critical;
pub mod distance;
pub mod features;
pub mod harmonic;
pub mod laplacian;
pub(crate) mod update;

use crate::mesh::VertexId;

/// Why a field could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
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
    /// A feature point (or constrained vertex) is not a vertex of the mesh.
    /// Fix: give ids below the vertex count.
    #[error("feature point #{index} is vertex {vertex}, but the mesh has only {vertices} vertices")]
    FeatureOutOfRange {
        /// Position of the feature in the list given.
        index: usize,
        /// The id given.
        vertex: u64,
        /// Vertices of the mesh.
        vertices: usize,
    },
    /// A 3-D feature point is farther from the surface than the tolerance.
    /// Fix: give a point on the surface, or raise the snapping tolerance.
    #[error(
        "feature point #{index} {point:?} is {distance} from the surface (tolerance {tolerance})"
    )]
    PointFarFromSurface {
        /// Position of the point in the list given.
        index: usize,
        /// The point.
        point: [f64; 3],
        /// Its distance to the nearest surface point.
        distance: f64,
        /// The tolerance (absolute).
        tolerance: f64,
    },
    /// Two feature points fall on the same vertex. Fix: drop one of them.
    #[error("feature points #{first} and #{second} are both vertex {vertex}")]
    DuplicateFeature {
        /// The vertex.
        vertex: u32,
        /// Position of the first one in the list.
        first: usize,
        /// Position of the second one.
        second: usize,
    },
    /// A connected component has no constrained vertex, so its harmonic
    /// values are undetermined. Fix: add a feature point on it (the
    /// automatic features put a source on every component).
    #[error(
        "component {component} (first vertex {first_vertex}, {vertices} vertices) has no feature point; add one on it"
    )]
    UnconstrainedComponent {
        /// Index of the component in [`crate::mesh::ManifoldMesh::components`].
        component: usize,
        /// Its smallest vertex id.
        first_vertex: u32,
        /// Its vertex count.
        vertices: usize,
    },
    /// The linear system is singular: a vertex is attached to the rest by
    /// zero weights only (all its faces have zero area) or the matrix is not
    /// positive definite. Fix: condition the mesh (drops degenerate faces),
    /// or use the robust Laplacian.
    #[error("the Laplacian system is singular at vertex {vertex}: {reason}")]
    SingularSystem {
        /// The vertex at fault.
        vertex: u32,
        /// What was found.
        reason: String,
    },
    /// A constraint value is NaN or infinite, or the number of values does
    /// not match the constrained vertices.
    #[error("bad constraint values: {0}")]
    BadConstraintValues(String),
    /// A failure that is a bug in reebrig (please report it).
    #[error("internal error (a bug, please report it): {0}")]
    Internal(String),
}

/// [`FieldError::FeatureOutOfRange`] when `v`, entry `index` of a list of
/// vertices, is not one of the `n` vertices of the mesh.
pub(crate) fn check_vertex(index: usize, v: VertexId, n: usize) -> Result<(), FieldError> {
    if v.idx() >= n {
        return Err(FieldError::FeatureOutOfRange {
            index,
            vertex: v.0 as u64,
            vertices: n,
        });
    }
    Ok(())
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

/// Shapes and helpers shared by the field tests.
#[cfg(test)]
pub(crate) mod testutil {
    use crate::mesh::{ManifoldMesh, vec3};

    /// Deterministic xorshift in [0, 1).
    pub struct Rng(pub u64);
    impl Rng {
        pub fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Spike directions and lengths of [`spiky`]: asymmetric on purpose (no
    /// ties in distances).
    pub const SPIKES: [([f64; 3], f64); 5] = [
        ([1.0, 0.1, 0.05], 3.2),
        ([-0.9, 0.3, 0.1], 2.4),
        ([0.1, 1.0, -0.2], 1.8),
        ([0.2, -0.3, 1.0], 2.8),
        ([-0.1, -0.6, -1.0], 2.0),
    ];

    /// A sphere with five spikes of different lengths (a crude creature):
    /// the tips are the feature points one expects.
    pub fn spiky(subdivisions: u32) -> ManifoldMesh {
        let s = crate::shapes::icosphere(1.0, subdivisions);
        let (p, f) = s.into_parts();
        let p = p
            .into_iter()
            .map(|q| {
                let mut r = 1.0;
                for (d, len) in SPIKES {
                    let d = vec3::scale(d, 1.0 / vec3::norm(d));
                    let c = vec3::dot(q, d).clamp(-1.0, 1.0);
                    let ang = c.acos();
                    r += len * (-(ang / 0.2).powi(2)).exp();
                }
                vec3::scale(q, r)
            })
            .collect();
        ManifoldMesh::new(p, f).unwrap()
    }

    /// Moves every vertex randomly by up to `amount` times the mean edge
    /// length (makes obtuse triangles and negative cotangent weights).
    pub fn jitter(m: &ManifoldMesh, amount: f64, seed: u64) -> ManifoldMesh {
        let h: f64 = m
            .edges()
            .iter()
            .map(|&[a, b]| vec3::dist(m.positions()[a as usize], m.positions()[b as usize]))
            .sum::<f64>()
            / m.num_edges() as f64;
        let mut rng = Rng(seed);
        let p = m
            .positions()
            .iter()
            .map(|q| {
                let d = [rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5];
                vec3::add(*q, vec3::scale(d, 2.0 * amount * h))
            })
            .collect();
        ManifoldMesh::new(p, m.faces().to_vec()).unwrap()
    }

    /// Rotation (about an oblique axis), uniform scale and translation.
    #[allow(dead_code)]
    pub fn transform(m: &ManifoldMesh, scale: f64) -> ManifoldMesh {
        let (a, b, c) = (0.7f64, -0.4f64, 1.1f64);
        let rx = |p: [f64; 3]| {
            [
                p[0],
                a.cos() * p[1] - a.sin() * p[2],
                a.sin() * p[1] + a.cos() * p[2],
            ]
        };
        let ry = |p: [f64; 3]| {
            [
                b.cos() * p[0] + b.sin() * p[2],
                p[1],
                -b.sin() * p[0] + b.cos() * p[2],
            ]
        };
        let rz = |p: [f64; 3]| {
            [
                c.cos() * p[0] - c.sin() * p[1],
                c.sin() * p[0] + c.cos() * p[1],
                p[2],
            ]
        };
        let p = m
            .positions()
            .iter()
            .map(|q| vec3::add(vec3::scale(rz(ry(rx(*q))), scale), [3.0, -2.0, 0.5]))
            .collect();
        ManifoldMesh::new(p, m.faces().to_vec()).unwrap()
    }
}
