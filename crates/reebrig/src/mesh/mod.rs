//! Meshes: the raw triangle soup read from a file, its conditioning, its
//! topology report, and the validated manifold mesh the later stages use.
//!
//! - [`RawMesh`]: positions and triangles as read, no guarantee at all.
//! - [`analyze`]: the topology of a soup as read, without repair
//!   ([`TopologyReport`]: components, boundary loops, non-manifold edges and
//!   vertices, orientability, Euler characteristic, genus where defined).
//! - [`condition`]: weld, drop degenerate/duplicate faces and unreferenced
//!   vertices, orient, cut non-manifold parts, into a [`ManifoldMesh`]
//!   ([`Conditioned`], every step counted in a [`ConditionReport`]).
//! - [`ManifoldMesh`]: a consistently oriented, edge- and vertex-manifold
//!   triangle mesh (boundaries allowed) with half-edge adjacency, per-vertex
//!   one-rings in cyclic order (the link of seed section 2.1.2), boundary
//!   loops and connected components. Built once by
//!   [`ManifoldMesh::new`], which names the first element at fault;
//!   later stages take it by reference and never check it again
//!   (STYLE pattern 5).
//!
//! Index spaces: vertices and faces are `u32` inside (memory: a 1M-vertex
//! mesh must fit in about 200 bytes per vertex) and cross module boundaries
//! as [`VertexId`] and [`FaceId`].

mod analyze;
mod condition;
mod manifold;
mod winding;

pub use analyze::{ComponentReport, TopologyReport, analyze};
pub use condition::{ConditionError, ConditionOptions, ConditionReport, Conditioned, condition};
pub use manifold::{Component, HalfEdge, ManifoldMesh, Outgoing, TopologyError};
pub use winding::{winding_number, winding_numbers};

/// Index of a vertex: position in [`RawMesh::positions`] or
/// [`ManifoldMesh::positions`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
pub struct VertexId(pub u32);

/// Index of a triangle: position in the mesh's face list.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
pub struct FaceId(pub u32);

impl VertexId {
    /// The index as a `usize`, for indexing per-vertex vectors.
    #[inline]
    pub fn idx(self) -> usize {
        self.0 as usize
    }
}

impl FaceId {
    /// The index as a `usize`, for indexing per-face vectors.
    #[inline]
    pub fn idx(self) -> usize {
        self.0 as usize
    }
}

impl std::fmt::Display for VertexId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "vertex {}", self.0)
    }
}

impl std::fmt::Display for FaceId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "face {}", self.0)
    }
}

/// A triangle soup as read from a file: no guarantee of any kind (repeated
/// positions, degenerate or duplicate faces, non-manifold edges, several
/// components are all allowed). Every index in `faces` is `< positions.len()`
/// (readers check it).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RawMesh {
    /// Vertex positions, #V by 3, in the file's own units and frame.
    pub positions: Vec<[f64; 3]>,
    /// Triangles, #F by 3, vertex indices into `positions`. Polygons of the
    /// file are fan-triangulated by the readers.
    pub faces: Vec<[u32; 3]>,
    /// Number of faces of the file that had more than 3 corners (before
    /// triangulation).
    pub non_triangle_faces: usize,
}

impl RawMesh {
    /// Axis-aligned bounding box `(min, max)`; `None` for an empty mesh.
    pub fn bounding_box(&self) -> Option<([f64; 3], [f64; 3])> {
        bounding_box(&self.positions)
    }
}

/// Axis-aligned bounding box `(min, max)` of points; `None` when empty.
pub fn bounding_box(points: &[[f64; 3]]) -> Option<([f64; 3], [f64; 3])> {
    let first = *points.first()?;
    let mut lo = first;
    let mut hi = first;
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    Some((lo, hi))
}

/// Small vector helpers on `[f64; 3]`, shared by the stages.
pub mod vec3 {
    /// a - b
    #[inline]
    pub fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
    }
    /// a + b
    #[inline]
    pub fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
    }
    /// s * a
    #[inline]
    pub fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
        [a[0] * s, a[1] * s, a[2] * s]
    }
    /// Dot product.
    #[inline]
    pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    }
    /// Cross product.
    #[inline]
    pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    }
    /// Euclidean norm.
    #[inline]
    pub fn norm(a: [f64; 3]) -> f64 {
        dot(a, a).sqrt()
    }
    /// Distance between two points.
    #[inline]
    pub fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
        norm(sub(a, b))
    }
    /// Linear interpolation a + t (b - a).
    #[inline]
    pub fn lerp(a: [f64; 3], b: [f64; 3], t: f64) -> [f64; 3] {
        add(a, scale(sub(b, a), t))
    }

    /// Distance from `x` to the segment `[a, b]` (a point when `a == b`).
    pub fn point_segment_distance(x: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
        let ab = sub(b, a);
        let l2 = dot(ab, ab);
        let t = if l2 > 0.0 {
            (dot(sub(x, a), ab) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        dist(x, add(a, scale(ab, t)))
    }
}
