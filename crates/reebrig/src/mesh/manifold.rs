//! The validated manifold mesh (STYLE pattern 5) and its half-edge adjacency.

use super::adjacency::{
    Csr, NONE, half_edge_from, next_half_edge as next, prev_half_edge as prev, sorted_edge_buckets,
};
use super::{FaceId, VertexId};

/// Why a triangle list is not a consistently oriented 2-manifold.
///
/// Every variant names the first element at fault, in the mesh's own index
/// space. [`crate::mesh`]'s conditioning removes or repairs most of these;
/// the proxy path handles the rest.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TopologyError {
    /// The mesh has no triangle. Fix: give a file with at least one face.
    #[error("the mesh has no triangles")]
    Empty,
    /// A face refers to a vertex that does not exist.
    #[error("face {face} refers to vertex {vertex}, but the mesh has only {vertices} vertices")]
    IndexOutOfRange {
        /// The face at fault.
        face: u32,
        /// The index it holds.
        vertex: u32,
        /// The number of vertices.
        vertices: usize,
    },
    /// A vertex position is NaN or infinite.
    #[error("vertex {vertex} has a non-finite coordinate")]
    NonFinitePosition {
        /// The vertex at fault.
        vertex: u32,
    },
    /// A face uses the same vertex twice. Fix: condition the mesh (drops degenerate faces).
    #[error("face {face} uses the same vertex twice (degenerate); condition the mesh to drop it")]
    DegenerateFace {
        /// The face at fault.
        face: u32,
    },
    /// A vertex is used by no face. Fix: condition the mesh (drops unreferenced vertices).
    #[error("vertex {vertex} is used by no face; condition the mesh to drop it")]
    IsolatedVertex {
        /// The vertex at fault.
        vertex: u32,
    },
    /// More than two faces share an edge.
    #[error(
        "edge ({a}, {b}) is shared by {count} faces (non-manifold edge), first faces {faces:?}"
    )]
    NonManifoldEdge {
        /// One end of the edge.
        a: u32,
        /// The other end.
        b: u32,
        /// How many faces share it.
        count: usize,
        /// The first two faces that share it.
        faces: [u32; 2],
    },
    /// Two faces cross an edge in the same direction: orientations disagree.
    /// Fix: condition the mesh (orients each component consistently).
    #[error(
        "faces {faces:?} both run edge ({a}, {b}) in the same direction (inconsistent orientation); condition the mesh to orient it"
    )]
    InconsistentOrientation {
        /// One end of the edge.
        a: u32,
        /// The other end.
        b: u32,
        /// The two faces.
        faces: [u32; 2],
    },
    /// The faces around a vertex form more than one fan (a "bow tie").
    #[error("vertex {vertex} is non-manifold: its faces form {fans} separate fans")]
    NonManifoldVertex {
        /// The vertex at fault.
        vertex: u32,
        /// Number of fans (at least 2).
        fans: usize,
    },
    /// More vertices or faces than `u32` indices can hold.
    #[error("the mesh is too large: {0} elements exceed the u32 index space")]
    TooLarge(usize),
}

/// One connected component of a [`ManifoldMesh`].
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Component {
    /// Number of vertices.
    pub vertices: usize,
    /// Number of edges.
    pub edges: usize,
    /// Number of faces.
    pub faces: usize,
    /// Number of boundary loops (holes).
    pub boundary_loops: usize,
    /// V - E + F.
    pub euler_characteristic: i64,
    /// Genus of the orientable surface: (2 - boundary_loops - chi) / 2.
    pub genus: i64,
    /// The smallest vertex id in the component (components are ordered by it).
    pub first_vertex: u32,
}

impl Component {
    /// True when the component has no boundary.
    pub fn is_closed(&self) -> bool {
        self.boundary_loops == 0
    }
}

/// Id of a half-edge: `3 * face + k` runs from corner `k` of the face to
/// corner `(k + 1) % 3`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct HalfEdge(pub u32);

/// A consistently oriented, edge- and vertex-manifold triangle mesh, possibly
/// with boundaries and several components; every vertex is used by a face.
///
/// Built by [`ManifoldMesh::new`]. Faces are counter-clockwise seen from the
/// side their normal points to; one-rings run counter-clockwise around that
/// normal. Memory: about 150 bytes per vertex.
///
/// ```
/// use reebrig::shapes::icosphere;
/// let m = icosphere(1.0, 2);
/// assert_eq!(m.euler_characteristic(), 2);
/// assert_eq!(m.genus(), Some(0));
/// let ring: Vec<_> = m.one_ring(reebrig::mesh::VertexId(0)).collect();
/// assert_eq!(ring.len(), 5); // an icosahedron corner
/// ```
#[derive(Clone, Debug)]
pub struct ManifoldMesh {
    positions: Vec<[f64; 3]>,
    faces: Vec<[u32; 3]>,
    /// Per half-edge: its twin, or NONE on the boundary. #3F.
    twin: Vec<u32>,
    /// Per half-edge: its undirected edge. #3F.
    edge_of: Vec<u32>,
    /// Undirected edges (a < b). #E.
    edges: Vec<[u32; 2]>,
    /// Per vertex: the outgoing half-edge the one-ring starts from (for a
    /// boundary vertex, its outgoing boundary half-edge). #V.
    vertex_he: Vec<u32>,
    /// Per vertex: on the boundary. #V.
    boundary: Vec<bool>,
    /// Per vertex: its component. #V.
    component_of: Vec<u32>,
    components: Vec<Component>,
    boundary_loops: Vec<Vec<VertexId>>,
}

impl ManifoldMesh {
    /// Checks that `faces` over `positions` is a consistently oriented
    /// manifold and builds its adjacency, in O(F log F).
    ///
    /// # Errors
    /// The first [`TopologyError`] found, naming the element at fault.
    pub fn new(positions: Vec<[f64; 3]>, faces: Vec<[u32; 3]>) -> Result<Self, TopologyError> {
        Self::build(positions, faces, None)
    }

    /// [`Self::new`] given the half-edges of `faces` already sorted:
    /// `keyed` must be exactly `adjacency::sorted_edge_buckets(&faces)` (the
    /// same mesh, errors and adjacency; conditioning derives the buckets
    /// from the ones it glued with instead of sorting again).
    pub(crate) fn with_sorted_keys(
        positions: Vec<[f64; 3]>,
        faces: Vec<[u32; 3]>,
        keyed: Csr<u64>,
    ) -> Result<Self, TopologyError> {
        Self::build(positions, faces, Some(keyed))
    }

    /// The steps of [`Self::new`]: check the faces, pair the half-edges,
    /// pick each vertex's start half-edge, check that every vertex has one
    /// fan, then number the components and walk the boundary loops.
    fn build(
        positions: Vec<[f64; 3]>,
        faces: Vec<[u32; 3]>,
        keyed: Option<Csr<u64>>,
    ) -> Result<Self, TopologyError> {
        let face_count = check_faces(&positions, &faces)?;
        // No face has two equal corners (checked above): every half-edge
        // is listed.
        let buckets = match keyed {
            Some(keyed) => {
                debug_assert!(keyed == sorted_edge_buckets(&faces));
                keyed
            }
            None => sorted_edge_buckets(&faces),
        };
        let Paired {
            twin,
            edge_of,
            edges,
        } = pair_half_edges(&faces, buckets)?;
        let (vertex_he, boundary) = start_half_edges(&faces, &twin, positions.len());
        let mut mesh = ManifoldMesh {
            positions,
            faces,
            twin,
            edge_of,
            edges,
            vertex_he,
            boundary,
            component_of: Vec::new(),
            components: Vec::new(),
            boundary_loops: Vec::new(),
        };
        mesh.check_fans(&face_count)?;
        mesh.build_components();
        mesh.build_boundary_loops();
        Ok(mesh)
    }

    /// One fan per vertex: the ring walk must visit every incident face
    /// (`face_count`, #V) (in parallel; the first vertex at fault, whatever
    /// the threads).
    fn check_fans(&self, face_count: &[u32]) -> Result<(), TopologyError> {
        let bad = {
            use rayon::prelude::*;
            face_count
                .par_iter()
                .enumerate()
                .position_first(|(v, &total)| {
                    self.faces_around(VertexId(v as u32)).count() != total as usize
                })
        };
        match bad {
            None => Ok(()),
            Some(v) => Err(TopologyError::NonManifoldVertex {
                vertex: v as u32,
                // Counted for the message: at least 2.
                fans: self.count_fans(v as u32, face_count[v] as usize),
            }),
        }
    }

    fn count_fans(&self, v: u32, total: usize) -> usize {
        let mut seen = std::collections::BTreeSet::new();
        let mut fans = 0;
        for h in 0..self.twin.len() as u32 {
            if self.from(HalfEdge(h)).0 != v || seen.contains(&(h / 3)) {
                continue;
            }
            // Walk clockwise to the fan's start, then counter-clockwise.
            let mut start = h;
            loop {
                let t = self.twin[start as usize];
                if t == NONE {
                    break;
                }
                let cw = next(t);
                if cw == h {
                    break;
                }
                start = cw;
            }
            fans += 1;
            let mut cur = start;
            loop {
                seen.insert(cur / 3);
                let t = self.twin[prev(cur) as usize];
                if t == NONE || t == start {
                    break;
                }
                cur = t;
            }
            if seen.len() >= total {
                break;
            }
        }
        fans.max(2)
    }

    fn build_components(&mut self) {
        // Union-find over the edges (the smaller root wins, so a set's
        // root is its smallest vertex): components are numbered in the
        // order of their smallest vertex.
        let nv = self.positions.len();
        let mut uf = crate::union_find::UnionFind::new(nv);
        for e in &self.edges {
            uf.union(e[0], e[1]);
        }
        let mut comp = vec![NONE; nv];
        let mut components = Vec::new();
        for s in 0..nv {
            let r = uf.find(s as u32) as usize;
            if r == s {
                comp[s] = components.len() as u32;
                components.push(Component {
                    vertices: 0,
                    edges: 0,
                    faces: 0,
                    boundary_loops: 0,
                    euler_characteristic: 0,
                    genus: 0,
                    first_vertex: s as u32,
                });
            } else {
                comp[s] = comp[r];
            }
            components[comp[s] as usize].vertices += 1;
        }
        for e in &self.edges {
            components[comp[e[0] as usize] as usize].edges += 1;
        }
        for t in &self.faces {
            components[comp[t[0] as usize] as usize].faces += 1;
        }
        self.component_of = comp;
        self.components = components;
    }

    fn build_boundary_loops(&mut self) {
        let mut done = vec![false; self.twin.len()];
        let mut loops = Vec::new();
        for h in 0..self.twin.len() {
            if self.twin[h] != NONE || done[h] {
                continue;
            }
            let mut lp = Vec::new();
            let mut cur = h as u32;
            while !done[cur as usize] {
                done[cur as usize] = true;
                let a = self.from(HalfEdge(cur));
                lp.push(a);
                let b = self.to(HalfEdge(cur));
                cur = self.vertex_he[b.idx()];
            }
            let c = self.component_of[lp[0].idx()] as usize;
            self.components[c].boundary_loops += 1;
            loops.push(lp);
        }
        for c in &mut self.components {
            c.euler_characteristic = c.vertices as i64 - c.edges as i64 + c.faces as i64;
            c.genus = (2 - c.boundary_loops as i64 - c.euler_characteristic) / 2;
        }
        self.boundary_loops = loops;
    }

    /// Vertex positions, #V by 3.
    pub fn positions(&self) -> &[[f64; 3]] {
        &self.positions
    }
    /// Position of one vertex.
    #[inline]
    pub fn position(&self, v: VertexId) -> [f64; 3] {
        self.positions[v.idx()]
    }
    /// Triangles, #F by 3, counter-clockwise.
    pub fn faces(&self) -> &[[u32; 3]] {
        &self.faces
    }
    /// Corners of one face.
    #[inline]
    pub fn face(&self, f: FaceId) -> [VertexId; 3] {
        let t = self.faces[f.idx()];
        [VertexId(t[0]), VertexId(t[1]), VertexId(t[2])]
    }
    /// Number of vertices.
    pub fn num_vertices(&self) -> usize {
        self.positions.len()
    }
    /// Number of faces.
    pub fn num_faces(&self) -> usize {
        self.faces.len()
    }
    /// Number of undirected edges.
    pub fn num_edges(&self) -> usize {
        self.edges.len()
    }
    /// Undirected edges `[a, b]` with `a < b`, #E by 2, sorted.
    pub fn edges(&self) -> &[[u32; 2]] {
        &self.edges
    }
    /// Consumes the mesh and returns its positions and faces.
    pub fn into_parts(self) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        (self.positions, self.faces)
    }

    /// Source vertex of a half-edge.
    #[inline]
    pub fn from(&self, h: HalfEdge) -> VertexId {
        VertexId(self.faces[h.0 as usize / 3][h.0 as usize % 3])
    }
    /// Target vertex of a half-edge.
    #[inline]
    pub fn to(&self, h: HalfEdge) -> VertexId {
        VertexId(self.faces[h.0 as usize / 3][(h.0 as usize % 3 + 1) % 3])
    }
    /// The face a half-edge belongs to.
    #[inline]
    pub fn he_face(&self, h: HalfEdge) -> FaceId {
        FaceId(h.0 / 3)
    }
    /// The opposite half-edge, `None` on the boundary.
    #[inline]
    pub fn twin(&self, h: HalfEdge) -> Option<HalfEdge> {
        let t = self.twin[h.0 as usize];
        (t != NONE).then_some(HalfEdge(t))
    }
    /// Next half-edge in the same face.
    #[inline]
    pub fn next(&self, h: HalfEdge) -> HalfEdge {
        HalfEdge(next(h.0))
    }
    /// Previous half-edge in the same face.
    #[inline]
    pub fn prev(&self, h: HalfEdge) -> HalfEdge {
        HalfEdge(prev(h.0))
    }
    /// The undirected edge of a half-edge (index into [`Self::edges`]).
    #[inline]
    pub fn edge_of(&self, h: HalfEdge) -> usize {
        self.edge_of[h.0 as usize] as usize
    }
    /// The face across side `k` of face `f` (the side from corner `k` to
    /// corner `k + 1`), `None` on the boundary.
    #[inline]
    pub fn face_neighbor(&self, f: FaceId, k: usize) -> Option<FaceId> {
        self.twin(HalfEdge(3 * f.0 + k as u32))
            .map(|t| self.he_face(t))
    }
    /// The outgoing half-edge a vertex's ring starts from (for a boundary
    /// vertex: its outgoing boundary half-edge).
    #[inline]
    pub fn vertex_half_edge(&self, v: VertexId) -> HalfEdge {
        HalfEdge(self.vertex_he[v.idx()])
    }

    /// True when the vertex lies on a boundary loop: its link is a path, not
    /// a cycle.
    #[inline]
    pub fn is_boundary(&self, v: VertexId) -> bool {
        self.boundary[v.idx()]
    }
    /// Per-vertex boundary flags, #V.
    pub fn boundary_flags(&self) -> &[bool] {
        &self.boundary
    }

    /// Outgoing half-edges of `v`, counter-clockwise, starting at
    /// [`Self::vertex_half_edge`].
    pub fn outgoing(&self, v: VertexId) -> Outgoing<'_> {
        let start = self.vertex_he[v.idx()];
        Outgoing {
            mesh: self,
            start,
            cur: start,
            done: false,
        }
    }

    /// The faces around `v`, counter-clockwise.
    pub fn faces_around(&self, v: VertexId) -> impl Iterator<Item = FaceId> + '_ {
        self.outgoing(v).map(|h| FaceId(h.0 / 3))
    }

    /// The link of `v` (seed 2.1.2): its neighbours counter-clockwise. For an
    /// interior vertex this is a cycle (the last neighbour is adjacent to the
    /// first); for a boundary vertex a path from one boundary neighbour to the
    /// other, with one more vertex than faces.
    pub fn one_ring(&self, v: VertexId) -> impl Iterator<Item = VertexId> + '_ {
        let boundary = self.boundary[v.idx()];
        let mut last = None;
        let mut it = self.outgoing(v);
        std::iter::from_fn(move || {
            if let Some(h) = it.next() {
                last = Some(h);
                Some(self.to(h))
            } else if boundary {
                last.take().map(|h| self.from(self.prev(h)))
            } else {
                None
            }
        })
    }

    /// Number of neighbours of `v`.
    pub fn valence(&self, v: VertexId) -> usize {
        self.outgoing(v).count() + usize::from(self.boundary[v.idx()])
    }

    /// The connected components, ordered by their smallest vertex id.
    pub fn components(&self) -> &[Component] {
        &self.components
    }
    /// Component of each vertex, #V.
    pub fn component_of(&self, v: VertexId) -> usize {
        self.component_of[v.idx()] as usize
    }
    /// Per-vertex component index, #V.
    pub fn component_ids(&self) -> &[u32] {
        &self.component_of
    }
    /// Boundary loops, each a cycle of vertices in the boundary's direction
    /// (the surface on the left).
    pub fn boundary_loops(&self) -> &[Vec<VertexId>] {
        &self.boundary_loops
    }
    /// True when no edge is on a boundary.
    pub fn is_closed(&self) -> bool {
        self.boundary_loops.is_empty()
    }
    /// V - E + F of the whole mesh.
    pub fn euler_characteristic(&self) -> i64 {
        self.positions.len() as i64 - self.edges.len() as i64 + self.faces.len() as i64
    }
    /// Total genus when every component is closed; `None` when some component
    /// has a boundary (report per component then).
    pub fn genus(&self) -> Option<i64> {
        self.is_closed()
            .then(|| self.components.iter().map(|c| c.genus).sum())
    }

    /// Length of the bounding-box diagonal (the scale tolerances are relative to).
    pub fn diagonal(&self) -> f64 {
        match super::bounding_box(&self.positions) {
            Some((lo, hi)) => super::vec3::dist(lo, hi),
            None => 0.0,
        }
    }
}

/// The checks on the input of [`ManifoldMesh::new`] that need no
/// adjacency: not empty, within `u32`, finite positions, indices in range,
/// no repeated corner, no unused vertex. Returns the number of faces at
/// each vertex, #V.
fn check_faces(positions: &[[f64; 3]], faces: &[[u32; 3]]) -> Result<Vec<u32>, TopologyError> {
    let nv = positions.len();
    let nf = faces.len();
    if nf == 0 {
        return Err(TopologyError::Empty);
    }
    if nv >= NONE as usize || 3 * nf >= NONE as usize {
        return Err(TopologyError::TooLarge(nv.max(3 * nf)));
    }
    if let Some(v) = positions
        .iter()
        .position(|p| !p.iter().all(|c| c.is_finite()))
    {
        return Err(TopologyError::NonFinitePosition { vertex: v as u32 });
    }
    let mut face_count = vec![0u32; nv];
    for (f, t) in faces.iter().enumerate() {
        for &v in t {
            if v as usize >= nv {
                return Err(TopologyError::IndexOutOfRange {
                    face: f as u32,
                    vertex: v,
                    vertices: nv,
                });
            }
        }
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            return Err(TopologyError::DegenerateFace { face: f as u32 });
        }
        for &v in t {
            face_count[v as usize] += 1;
        }
    }
    if let Some(v) = face_count.iter().position(|&c| c == 0) {
        return Err(TopologyError::IsolatedVertex { vertex: v as u32 });
    }
    Ok(face_count)
}

/// The half-edge pairing of [`pair_half_edges`].
struct Paired {
    /// Per half-edge: its twin, or NONE on the boundary. #3F.
    twin: Vec<u32>,
    /// Per half-edge: its undirected edge. #3F.
    edge_of: Vec<u32>,
    /// Undirected edges (a < b), sorted. #E.
    edges: Vec<[u32; 2]>,
}

/// Pairs the half-edges of `faces` from their sorted buckets
/// ([`sorted_edge_buckets`]): the half-edges of one undirected edge are
/// consecutive in the bucket of its smaller end.
///
/// # Errors
/// An edge with more than two faces, or two faces running it the same way.
fn pair_half_edges(faces: &[[u32; 3]], buckets: Csr<u64>) -> Result<Paired, TopologyError> {
    let nh = 3 * faces.len();
    let from = |h: usize| faces[h / 3][h % 3];
    let mut twin = vec![NONE; nh];
    let mut edge_of = vec![0u32; nh];
    let mut edges = Vec::with_capacity(nh / 2 + 1);
    for lo in 0..buckets.len() {
        for group in buckets.bucket(lo).chunk_by(|x, y| x >> 32 == y >> 32) {
            let (a, b) = (lo as u32, (group[0] >> 32) as u32);
            let e = edges.len() as u32;
            edges.push([a, b]);
            let h0 = group[0] as u32 as usize;
            match group.len() {
                1 => {}
                2 => {
                    let h1 = group[1] as u32 as usize;
                    if from(h0) == from(h1) {
                        return Err(TopologyError::InconsistentOrientation {
                            a,
                            b,
                            faces: [(h0 / 3) as u32, (h1 / 3) as u32],
                        });
                    }
                    twin[h0] = h1 as u32;
                    twin[h1] = h0 as u32;
                }
                count => {
                    let h1 = group[1] as u32 as usize;
                    return Err(TopologyError::NonManifoldEdge {
                        a,
                        b,
                        count,
                        faces: [(h0 / 3) as u32, (h1 / 3) as u32],
                    });
                }
            }
            for &item in group {
                edge_of[item as u32 as usize] = e;
            }
        }
    }
    Ok(Paired {
        twin,
        edge_of,
        edges,
    })
}

/// Per vertex (#V): the half-edge its ring starts from (the outgoing
/// boundary half-edge if any, else its first outgoing half-edge) and
/// whether it is on the boundary.
fn start_half_edges(faces: &[[u32; 3]], twin: &[u32], nv: usize) -> (Vec<u32>, Vec<bool>) {
    let mut vertex_he = vec![NONE; nv];
    let mut boundary = vec![false; nv];
    for (h, &t) in twin.iter().enumerate() {
        let v = half_edge_from(faces, h as u32) as usize;
        if t == NONE {
            boundary[v] = true;
            vertex_he[v] = h as u32;
        } else if vertex_he[v] == NONE {
            vertex_he[v] = h as u32;
        }
    }
    (vertex_he, boundary)
}

/// Iterator over the outgoing half-edges of a vertex, counter-clockwise.
pub struct Outgoing<'a> {
    mesh: &'a ManifoldMesh,
    start: u32,
    cur: u32,
    done: bool,
}

impl Iterator for Outgoing<'_> {
    type Item = HalfEdge;
    fn next(&mut self) -> Option<HalfEdge> {
        if self.done {
            return None;
        }
        let h = self.cur;
        let t = self.mesh.twin[prev(h) as usize];
        if t == NONE || t == self.start {
            self.done = true;
        } else {
            self.cur = t;
        }
        Some(HalfEdge(h))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        // Two triangles sharing the diagonal 0-2.
        let p = vec![[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]];
        (p, vec![[0, 1, 2], [0, 2, 3]])
    }

    #[test]
    fn square_has_one_boundary_loop_and_paths_as_links() {
        let (p, f) = square();
        let m = ManifoldMesh::new(p, f).unwrap();
        assert_eq!(m.num_edges(), 5);
        assert_eq!(m.boundary_loops().len(), 1);
        assert_eq!(m.boundary_loops()[0].len(), 4);
        assert_eq!(m.components()[0].genus, 0);
        assert_eq!(m.euler_characteristic(), 1);
        assert!(m.genus().is_none());
        let ring0: Vec<u32> = m.one_ring(VertexId(0)).map(|v| v.0).collect();
        assert_eq!(ring0, vec![1, 2, 3]);
        let ring1: Vec<u32> = m.one_ring(VertexId(1)).map(|v| v.0).collect();
        assert_eq!(ring1, vec![2, 0]);
        assert_eq!(m.valence(VertexId(0)), 3);
    }

    #[test]
    fn tetrahedron_rings_are_cycles() {
        let p = vec![[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [0., 0., 1.]];
        let f = vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]];
        let m = ManifoldMesh::new(p, f).unwrap();
        assert!(m.is_closed());
        assert_eq!(m.genus(), Some(0));
        for v in 0..4 {
            let ring: Vec<_> = m.one_ring(VertexId(v)).collect();
            assert_eq!(ring.len(), 3);
            // consecutive ring vertices share an edge
            for i in 0..3 {
                let (a, b) = (ring[i].0, ring[(i + 1) % 3].0);
                let key = [a.min(b), a.max(b)];
                assert!(m.edges().binary_search(&key).is_ok());
            }
        }
    }

    #[test]
    fn errors_name_the_element() {
        let (p, _) = square();
        assert_eq!(
            ManifoldMesh::new(p.clone(), vec![[0, 1, 2], [0, 1, 3]]).unwrap_err(),
            TopologyError::InconsistentOrientation {
                a: 0,
                b: 1,
                faces: [0, 1]
            }
        );
        assert!(matches!(
            ManifoldMesh::new(p.clone(), vec![[0, 1, 9]]),
            Err(TopologyError::IndexOutOfRange {
                face: 0,
                vertex: 9,
                ..
            })
        ));
        assert!(matches!(
            ManifoldMesh::new(p.clone(), vec![[0, 1, 1], [0, 2, 3]]),
            Err(TopologyError::DegenerateFace { face: 0 })
        ));
        assert!(matches!(
            ManifoldMesh::new(p.clone(), vec![[0, 1, 2]]),
            Err(TopologyError::IsolatedVertex { vertex: 3 })
        ));
        let p5 = vec![[0.; 3]; 5];
        assert!(matches!(
            ManifoldMesh::new(p5.clone(), vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]]),
            Err(TopologyError::NonManifoldEdge { count: 3, .. })
        ));
        // Bow tie: two triangles touching at vertex 0 only.
        assert!(matches!(
            ManifoldMesh::new(p5, vec![[0, 1, 2], [0, 3, 4]]),
            Err(TopologyError::NonManifoldVertex { vertex: 0, fans: 2 })
        ));
    }
}
