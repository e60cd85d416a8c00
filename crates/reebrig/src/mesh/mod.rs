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

pub(crate) mod adjacency;
mod analyze;
mod condition;
mod manifold;
mod winding;

pub use analyze::{ComponentReport, TopologyReport, analyze};
pub(crate) use condition::check_input;
pub use condition::{
    ConditionError, ConditionOptions, ConditionReport, Conditioned, MAX_COORDINATE, condition,
};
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

/// A manifold mesh's vertices and faces, as they are, as if read from a
/// file (the input of [`crate::rig::rig`] for a procedural shape).
impl From<&ManifoldMesh> for RawMesh {
    fn from(m: &ManifoldMesh) -> Self {
        RawMesh {
            positions: m.positions().to_vec(),
            faces: m.faces().to_vec(),
            non_triangle_faces: 0,
        }
    }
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

/// The longest side of the bounding box of points (0 when empty).
pub(crate) fn longest_side(points: &[[f64; 3]]) -> f64 {
    bounding_box(points).map_or(0.0, |(lo, hi)| {
        (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max)
    })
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

    /// Closest point to `p` on triangle `abc` and its barycentric coordinates
    /// (Ericson, Real-Time Collision Detection 5.1.5); a degenerate
    /// triangle gives its first corner.
    pub fn closest_on_triangle(
        p: [f64; 3],
        a: [f64; 3],
        b: [f64; 3],
        c: [f64; 3],
    ) -> ([f64; 3], [f64; 3]) {
        let ab = sub(b, a);
        let ac = sub(c, a);
        let ap = sub(p, a);
        let d1 = dot(ab, ap);
        let d2 = dot(ac, ap);
        if d1 <= 0.0 && d2 <= 0.0 {
            return (a, [1.0, 0.0, 0.0]);
        }
        let bp = sub(p, b);
        let d3 = dot(ab, bp);
        let d4 = dot(ac, bp);
        if d3 >= 0.0 && d4 <= d3 {
            return (b, [0.0, 1.0, 0.0]);
        }
        let vc = d1 * d4 - d3 * d2;
        if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
            let v = d1 / (d1 - d3);
            return (add(a, scale(ab, v)), [1.0 - v, v, 0.0]);
        }
        let cp = sub(p, c);
        let d5 = dot(ab, cp);
        let d6 = dot(ac, cp);
        if d6 >= 0.0 && d5 <= d6 {
            return (c, [0.0, 0.0, 1.0]);
        }
        let vb = d5 * d2 - d1 * d6;
        if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
            let w = d2 / (d2 - d6);
            return (add(a, scale(ac, w)), [1.0 - w, 0.0, w]);
        }
        let va = d3 * d6 - d5 * d4;
        if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
            let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
            return (add(b, scale(sub(c, b), w)), [0.0, 1.0 - w, w]);
        }
        let denom = va + vb + vc;
        if denom == 0.0 || !denom.is_finite() {
            // Degenerate triangle: its first corner.
            return (a, [1.0, 0.0, 0.0]);
        }
        let v = vb / denom;
        let w = vc / denom;
        (add(add(a, scale(ab, v)), scale(ac, w)), [1.0 - v - w, v, w])
    }

    /// Distance from `p` to the triangle `abc`: the distance to
    /// [`closest_on_triangle`].
    pub fn point_triangle_distance(p: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
        dist(p, closest_on_triangle(p, a, b, c).0)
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
