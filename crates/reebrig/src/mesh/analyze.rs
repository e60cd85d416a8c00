//! Topology of a raw triangle soup exactly as it was read, without any
//! repair: the numbers `reebrig info` prints at top level and the ones
//! `../shared/meshes/MANIFEST.tsv` lists.
//!
//! Place in the pipeline: after [`crate::io`], before and after
//! [`super::condition`] (the conditioned mesh is analysed by the same code,
//! so the two columns of `reebrig info` are comparable).
//!
//! # Definitions (index-based: two vertices at the same position are two
//! vertices until welded)
//! - **edge**: an unordered pair of distinct vertex indices used by a face
//!   side. A side whose two corners are the same index (a face with a
//!   repeated index) is no edge.
//! - **boundary edge**: used by exactly 1 face.
//! - **non-manifold edge**: used by more than 2 faces. An edge used by 2 faces
//!   running it in the *same* direction is manifold but badly oriented: it is
//!   counted in `inconsistent_edges`, not here (MANIFEST's beetle 47 and deer 2
//!   count only edges with more than 2 faces).
//! - **non-manifold vertex**: a vertex whose faces fall apart into more than
//!   one fan, faces being joined when they share an edge at the vertex (any
//!   edge, even a non-manifold one). The classic case is the "bow tie" or the
//!   pinch: two sheets touching at one vertex only (the cow and spiderman of
//!   MANIFEST, see below).
//! - **component**: faces connected through shared vertex *indices*
//!   (MANIFEST's crocodile 110 and teapot 4 are counted this way; welding
//!   equal positions joins them into 45 and 3). Vertices used by no face form
//!   no component; they are counted in `unreferenced_vertices`.
//! - **boundary loops**: per component of the graph of boundary edges, its
//!   cycle rank `E_b - V_b + 1`. On a manifold this is the number of boundary
//!   loops; it needs no choice where a boundary passes twice through a vertex
//!   (a figure-8 counts 2), so it does not depend on the index order.
//! - **duplicate positions**: vertices whose position is exactly (bitwise up
//!   to the sign of zero) the position of a vertex with a smaller index.
//! - **degenerate face**: a face with a repeated index, or with exactly zero
//!   area (its edge vectors have a zero cross product).
//! - **closed**: no boundary edge and no non-manifold edge.
//! - **Euler characteristic**: `V - E + F` with `V` the referenced vertices.
//! - **orientable component**: its faces, joined across edges with exactly 2
//!   faces, can be given one consistent orientation (a breadth-first search
//!   over faces finds no contradiction). A component with non-manifold edges
//!   is tested on its manifold edges only.
//! - **genus** (top level): `sum (2 - chi_c) / 2` over the components, and
//!   only when every component is closed, vertex-manifold and orientable;
//!   otherwise `None`, and [`TopologyReport::genus_undefined`] says why.
//!   Per component, the genus `(2 - b - chi) / 2` is given for every
//!   edge- and vertex-manifold orientable component (boundaries allowed).
//!
//! # The starred MANIFEST values
//! MANIFEST lists "0.5*" for the cow and "-0.5 (per comp: 0,-0.5)*" for
//! spiderman: the blind formula `(2 C - chi) / 2` applied to a closed,
//! edge-manifold mesh that has one **non-manifold vertex** (a pinch). The cow
//! is a sphere with two of its points glued into one vertex (chi = 1);
//! spiderman's second component is two spheres touching at one vertex
//! (chi = 3). Such a surface is no 2-manifold, so it has no genus: the report
//! gives `None` with the reason; conditioning splits the vertex (one copy per
//! fan) and the pieces get their genus (cow 0; spiderman 3 components of
//! genus 0).
//!
//! # Cost
//! O(F log F) time (one sort of the half-edges), about 40 bytes per face.
//!
//! ```
//! use reebrig::mesh::{RawMesh, analyze};
//! // Two triangles sharing only vertex 0: a bow tie.
//! let raw = RawMesh {
//!     positions: vec![[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [-1., 0., 0.], [-1., -1., 0.]],
//!     faces: vec![[0, 1, 2], [0, 3, 4]],
//!     non_triangle_faces: 0,
//! };
//! let r = analyze(&raw);
//! assert_eq!(r.components, 1);
//! assert_eq!(r.non_manifold_vertices, 1);
//! assert_eq!(r.boundary_loops, 2);
//! assert_eq!(r.genus, None);
//! ```

use super::RawMesh;
use super::adjacency::{EdgeGroups, NONE, corners_by_vertex, half_edge_from as from};
use crate::union_find::UnionFind;
use serde::Serialize;

/// The topology of a triangle soup as read (see the module doc for every
/// definition). Serialized as the JSON of `reebrig info`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct TopologyReport {
    /// Number of vertices (all, referenced or not).
    pub vertices: usize,
    /// Number of triangles.
    pub faces: usize,
    /// Number of edges (unordered pairs of distinct indices).
    pub edges: usize,
    /// Faces of the file with more than 3 corners (fan-triangulated on read).
    pub non_triangle_faces: usize,
    /// Vertices used by no face.
    pub unreferenced_vertices: usize,
    /// Connected components (through shared vertex indices).
    pub components: usize,
    /// Boundary loops (sum of the cycle ranks of the boundary-edge graph).
    pub boundary_loops: usize,
    /// Edges used by exactly one face.
    pub boundary_edges: usize,
    /// Edges used by more than two faces.
    pub non_manifold_edges: usize,
    /// Vertices whose faces form more than one fan.
    pub non_manifold_vertices: usize,
    /// Edges used by two faces that run it in the same direction.
    pub inconsistent_edges: usize,
    /// Components that cannot be oriented consistently (Möbius-like).
    pub non_orientable_components: usize,
    /// Vertices at exactly the position of a vertex with a smaller index.
    pub duplicate_positions: usize,
    /// Faces with a repeated index or zero area.
    pub degenerate_faces: usize,
    /// No boundary edge and no non-manifold edge.
    pub closed: bool,
    /// V - E + F (referenced vertices only).
    pub euler_characteristic: i64,
    /// Total genus; `None` unless every component is closed, manifold and
    /// orientable.
    pub genus: Option<i64>,
    /// Why `genus` is `None` (empty when it is defined), e.g.
    /// `["boundary", "non-manifold vertices"]`.
    pub genus_undefined: Vec<&'static str>,
    /// Per component, ordered by smallest vertex index.
    pub per_component: Vec<ComponentReport>,
}

/// The topology of one connected component of a soup.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct ComponentReport {
    /// The smallest vertex index in the component.
    pub first_vertex: u32,
    /// Number of vertices.
    pub vertices: usize,
    /// Number of edges.
    pub edges: usize,
    /// Number of faces.
    pub faces: usize,
    /// Boundary edges.
    pub boundary_edges: usize,
    /// Boundary loops (cycle rank of its boundary-edge graph).
    pub boundary_loops: usize,
    /// Edges with more than two faces.
    pub non_manifold_edges: usize,
    /// Vertices with more than one fan.
    pub non_manifold_vertices: usize,
    /// True when it can be oriented consistently.
    pub orientable: bool,
    /// No boundary edge and no non-manifold edge.
    pub closed: bool,
    /// V - E + F.
    pub euler_characteristic: i64,
    /// `(2 - boundary_loops - chi) / 2` when the component is edge- and
    /// vertex-manifold and orientable; `None` otherwise.
    pub genus: Option<i64>,
}

/// Computes the [`TopologyReport`] of a soup as it is, without any repair.
/// Faces with an index out of range are not expected (readers reject them);
/// they are skipped here rather than panicking.
pub fn analyze(raw: &RawMesh) -> TopologyReport {
    let nv = raw.positions.len();
    let faces: Vec<[u32; 3]> = raw
        .faces
        .iter()
        .copied()
        .filter(|t| t.iter().all(|&v| (v as usize) < nv))
        .collect();
    let nf = faces.len();
    let VertexComponents {
        referenced,
        comp_of,
        mut comps,
    } = vertex_components(&faces, nv);
    let groups = EdgeGroups::new(&faces);
    let edges = count_edges(&faces, &groups, &comp_of, &mut comps);
    let loops_of = boundary_loops(nv, &edges.boundary_graph, &comp_of, comps.len());
    let nmv = non_manifold_vertices(&faces, nv);
    for &v in &nmv {
        comps[comp_of[v as usize] as usize].non_manifold_vertices += 1;
    }
    for f in non_orientable_faces(&faces, &groups) {
        comps[comp_of[faces[f as usize][0] as usize] as usize].orientable = false;
    }
    for (c, l) in comps.iter_mut().zip(&loops_of) {
        c.boundary_loops = *l as usize;
        c.closed = c.boundary_edges == 0 && c.non_manifold_edges == 0;
        c.euler_characteristic = c.vertices as i64 - c.edges as i64 + c.faces as i64;
        let manifold = c.non_manifold_edges == 0 && c.non_manifold_vertices == 0;
        c.genus = (manifold && c.orientable)
            .then(|| (2 - c.boundary_loops as i64 - c.euler_characteristic) / 2);
    }

    let referenced_count = referenced.iter().filter(|&&r| r).count();
    let why = genus_undefined(nf, &edges, !nmv.is_empty(), &comps);
    let genus = why
        .is_empty()
        .then(|| comps.iter().map(|c| c.genus.unwrap_or(0)).sum());
    TopologyReport {
        vertices: nv,
        faces: raw.faces.len(),
        edges: edges.edges,
        non_triangle_faces: raw.non_triangle_faces,
        unreferenced_vertices: nv - referenced_count,
        components: comps.len(),
        boundary_loops: loops_of.iter().sum::<i64>() as usize,
        boundary_edges: edges.boundary,
        non_manifold_edges: edges.non_manifold,
        non_manifold_vertices: nmv.len(),
        inconsistent_edges: edges.inconsistent,
        non_orientable_components: comps.iter().filter(|c| !c.orientable).count(),
        duplicate_positions: duplicate_positions(&raw.positions),
        degenerate_faces: raw
            .faces
            .iter()
            .filter(|t| is_degenerate(&raw.positions, t))
            .count(),
        closed: edges.boundary == 0 && edges.non_manifold == 0,
        euler_characteristic: referenced_count as i64 - edges.edges as i64 + nf as i64,
        genus,
        genus_undefined: why,
        per_component: comps,
    }
}

/// The components of a soup through shared vertex indices.
struct VertexComponents {
    /// Per vertex (#V): used by a face.
    referenced: Vec<bool>,
    /// Per vertex (#V): its component, NONE when unreferenced.
    comp_of: Vec<u32>,
    /// Per component, ordered by smallest vertex: its vertex and face
    /// counts (the rest filled in later).
    comps: Vec<ComponentReport>,
}

/// Vertex components by union-find over face corners.
fn vertex_components(faces: &[[u32; 3]], nv: usize) -> VertexComponents {
    let mut uf = UnionFind::new(nv);
    let mut referenced = vec![false; nv];
    for t in faces {
        for &v in t {
            referenced[v as usize] = true;
        }
        uf.union(t[0], t[1]);
        uf.union(t[0], t[2]);
    }
    let mut comp_of = vec![NONE; nv];
    let mut comps: Vec<ComponentReport> = Vec::new();
    for v in 0..nv {
        if !referenced[v] {
            continue;
        }
        let r = uf.find(v as u32) as usize;
        if comp_of[r] == NONE {
            comp_of[r] = comps.len() as u32;
            comps.push(ComponentReport {
                first_vertex: v as u32,
                vertices: 0,
                edges: 0,
                faces: 0,
                boundary_edges: 0,
                boundary_loops: 0,
                non_manifold_edges: 0,
                non_manifold_vertices: 0,
                orientable: true,
                closed: true,
                euler_characteristic: 0,
                genus: None,
            });
        }
        let c = comp_of[r];
        comp_of[v] = c;
        comps[c as usize].vertices += 1;
    }
    for t in faces {
        comps[comp_of[t[0] as usize] as usize].faces += 1;
    }
    VertexComponents {
        referenced,
        comp_of,
        comps,
    }
}

/// The edge counts of a soup (see the module doc for each kind).
struct EdgeCounts {
    edges: usize,
    boundary: usize,
    non_manifold: usize,
    inconsistent: usize,
    /// The boundary edges.
    boundary_graph: Vec<[u32; 2]>,
}

/// Counts the edges of each kind, over the soup and into each component.
fn count_edges(
    faces: &[[u32; 3]],
    groups: &EdgeGroups,
    comp_of: &[u32],
    comps: &mut [ComponentReport],
) -> EdgeCounts {
    let mut n = EdgeCounts {
        edges: 0,
        boundary: 0,
        non_manifold: 0,
        inconsistent: 0,
        boundary_graph: Vec::new(),
    };
    for g in groups.iter() {
        let [a, b] = groups.key(g);
        let c = &mut comps[comp_of[a as usize] as usize];
        n.edges += 1;
        c.edges += 1;
        match g.len() {
            1 => {
                n.boundary += 1;
                c.boundary_edges += 1;
                n.boundary_graph.push([a, b]);
            }
            2 => {
                if from(faces, g[0].1) == from(faces, g[1].1) {
                    n.inconsistent += 1;
                }
            }
            _ => {
                n.non_manifold += 1;
                c.non_manifold_edges += 1;
            }
        }
    }
    n
}

/// Boundary loops per component (#components): the cycle rank
/// `E_b - V_b + C_b` of the boundary graph.
fn boundary_loops(
    nv: usize,
    boundary_graph: &[[u32; 2]],
    comp_of: &[u32],
    ncomps: usize,
) -> Vec<i64> {
    let mut buf = UnionFind::new(nv);
    let mut on_boundary = vec![false; nv];
    let mut loops_of = vec![0i64; ncomps];
    for &[a, b] in boundary_graph {
        let c = comp_of[a as usize] as usize;
        loops_of[c] += 1; // + E_b
        for v in [a, b] {
            if !on_boundary[v as usize] {
                on_boundary[v as usize] = true;
                loops_of[c] -= 1; // - V_b
            }
        }
        buf.union(a, b);
    }
    for v in 0..nv {
        if on_boundary[v] && buf.find(v as u32) == v as u32 {
            loops_of[comp_of[v] as usize] += 1; // + C_b
        }
    }
    loops_of
}

/// Why the total genus is undefined (empty when it is defined).
fn genus_undefined(
    nf: usize,
    edges: &EdgeCounts,
    non_manifold_vertices: bool,
    comps: &[ComponentReport],
) -> Vec<&'static str> {
    let mut why = Vec::new();
    if nf == 0 {
        why.push("no faces");
    }
    if edges.boundary > 0 {
        why.push("boundary");
    }
    if edges.non_manifold > 0 {
        why.push("non-manifold edges");
    }
    if non_manifold_vertices {
        why.push("non-manifold vertices");
    }
    if comps.iter().any(|c| !c.orientable) {
        why.push("non-orientable");
    }
    why
}

/// True when the face repeats an index or has exactly zero area. Faces with
/// an index out of range count as degenerate.
pub(crate) fn is_degenerate(p: &[[f64; 3]], t: &[u32; 3]) -> bool {
    if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
        return true;
    }
    if t.iter().any(|&v| v as usize >= p.len()) {
        return true;
    }
    double_area(p, t) == 0.0
}

/// Twice the area of a face.
pub(crate) fn double_area(p: &[[f64; 3]], t: &[u32; 3]) -> f64 {
    use super::vec3::{cross, norm, sub};
    let (a, b, c) = (p[t[0] as usize], p[t[1] as usize], p[t[2] as usize]);
    norm(cross(sub(b, a), sub(c, a)))
}

/// A position key equal for equal positions (`-0.0` and `0.0` alike).
pub(crate) fn position_key(p: &[f64; 3]) -> [u64; 3] {
    p.map(|c| if c == 0.0 { 0 } else { c.to_bits() })
}

/// For each vertex, the smallest index with exactly its position (itself
/// when it is the first), in O(V) expected: vertices are visited in index
/// order and looked up by [`position_key`] in an open-addressing table
/// (linear probing, at most half full), so the first vertex at a position
/// is the one kept. The result does not depend on the hash.
pub(crate) fn first_with_same_position(p: &[[f64; 3]]) -> Vec<u32> {
    let bits = (2 * p.len()).max(16).next_power_of_two().trailing_zeros();
    let mask = (1usize << bits) - 1;
    let mut table = vec![NONE; mask + 1];
    let keys: Vec<[u64; 3]> = p.iter().map(position_key).collect();
    let mut rep = vec![0u32; p.len()];
    for (v, key) in keys.iter().enumerate() {
        let h = key[0].wrapping_mul(0x9e37_79b9_7f4a_7c15).rotate_left(21)
            ^ key[1].wrapping_mul(0xc2b2_ae3d_27d4_eb4f)
            ^ key[2].wrapping_mul(0x1656_67b1_9e37_79f9).rotate_left(42);
        let mut slot = (h.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> (64 - bits)) as usize;
        loop {
            let u = table[slot];
            if u == NONE {
                table[slot] = v as u32;
                rep[v] = v as u32;
                break;
            }
            if keys[u as usize] == *key {
                rep[v] = u;
                break;
            }
            slot = (slot + 1) & mask;
        }
    }
    rep
}

fn duplicate_positions(p: &[[f64; 3]]) -> usize {
    first_with_same_position(p)
        .iter()
        .enumerate()
        .filter(|&(v, &r)| r as usize != v)
        .count()
}

/// Vertices with more than one fan (faces joined through shared edges at the
/// vertex), in increasing order.
fn non_manifold_vertices(faces: &[[u32; 3]], nv: usize) -> Vec<u32> {
    let corners = corners_by_vertex(faces, nv);
    let mut out = Vec::new();
    let mut pairs: Vec<(u32, u32)> = Vec::new();
    let mut local = UnionFind::new(0);
    for v in 0..nv {
        let fs = corners.bucket(v);
        if fs.len() < 2 {
            continue;
        }
        pairs.clear();
        for (i, &c) in fs.iter().enumerate() {
            for &w in &faces[c as usize / 3] {
                if w as usize != v {
                    pairs.push((w, i as u32));
                }
            }
        }
        pairs.sort_unstable();
        local.reset(fs.len());
        for w in pairs.windows(2) {
            if w[0].0 == w[1].0 {
                local.union(w[0].1, w[1].1);
            }
        }
        let fans = (0..fs.len() as u32).filter(|&i| local.find(i) == i).count();
        if fans > 1 {
            out.push(v as u32);
        }
    }
    out
}

/// Faces where the orientation BFS (across edges with exactly 2 faces) found
/// a contradiction: one per non-orientable face-connected piece at least.
fn non_orientable_faces(faces: &[[u32; 3]], groups: &EdgeGroups) -> Vec<u32> {
    let nf = faces.len();
    // Twin across 2-face edges.
    let mut twin = vec![NONE; 3 * nf];
    for g in groups.iter() {
        if g.len() == 2 {
            twin[g[0].1 as usize] = g[1].1;
            twin[g[1].1 as usize] = g[0].1;
        }
    }
    let mut flip = vec![u8::MAX; nf];
    let mut bad = Vec::new();
    let mut queue = std::collections::VecDeque::new();
    for s in 0..nf {
        if flip[s] != u8::MAX {
            continue;
        }
        flip[s] = 0;
        queue.push_back(s as u32);
        while let Some(f) = queue.pop_front() {
            for k in 0..3 {
                let h = 3 * f + k;
                let t = twin[h as usize];
                if t == NONE {
                    continue;
                }
                let g = t / 3;
                let same_dir = from(faces, h) == from(faces, t);
                let want = flip[f as usize] ^ u8::from(same_dir);
                if flip[g as usize] == u8::MAX {
                    flip[g as usize] = want;
                    queue.push_back(g);
                } else if flip[g as usize] != want {
                    bad.push(f);
                }
            }
        }
    }
    bad
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes::{icosphere, torus};

    /// A soup of these positions and faces, as a reader gives it.
    fn soup(positions: Vec<[f64; 3]>, faces: Vec<[u32; 3]>) -> RawMesh {
        RawMesh {
            positions,
            faces,
            non_triangle_faces: 0,
        }
    }

    #[test]
    fn agrees_with_manifold_mesh_on_clean_shapes() {
        for m in [icosphere(1.0, 2), torus(2.0, 0.5, 24, 12)] {
            let r = analyze(&RawMesh::from(&m));
            assert_eq!(r.vertices, m.num_vertices());
            assert_eq!(r.edges, m.num_edges());
            assert_eq!(r.components, m.components().len());
            assert_eq!(r.euler_characteristic, m.euler_characteristic());
            assert_eq!(r.genus, m.genus());
            assert!(r.closed);
            assert_eq!(r.boundary_loops, 0);
            assert_eq!(r.non_manifold_vertices + r.non_manifold_edges, 0);
            assert_eq!(r.inconsistent_edges, 0);
            assert!(r.genus_undefined.is_empty());
        }
    }

    #[test]
    fn open_strip_counts() {
        // A 3x1 strip of quads: 8 vertices, 6 faces, one boundary loop.
        let mut p = Vec::new();
        for i in 0..4 {
            p.push([i as f64, 0., 0.]);
            p.push([i as f64, 1., 0.]);
        }
        let mut f = Vec::new();
        for i in 0..3u32 {
            let (a, b, c, d) = (2 * i, 2 * i + 2, 2 * i + 3, 2 * i + 1);
            f.push([a, b, c]);
            f.push([a, c, d]);
        }
        let r = analyze(&soup(p, f));
        assert_eq!(r.boundary_edges, 8);
        assert_eq!(r.boundary_loops, 1);
        assert_eq!(r.euler_characteristic, 1);
        assert_eq!(r.per_component[0].genus, Some(0));
        assert_eq!(r.genus, None);
        assert_eq!(r.genus_undefined, vec!["boundary"]);
        assert!(!r.closed);
    }

    #[test]
    fn mobius_strip_is_non_orientable() {
        let r = analyze(&crate::shapes::mobius_strip(6));
        assert_eq!(r.non_orientable_components, 1);
        assert_eq!(r.boundary_loops, 1);
        assert_eq!(r.euler_characteristic, 0);
        assert!(r.genus_undefined.contains(&"non-orientable"));
        assert_eq!(r.per_component[0].genus, None);
    }

    #[test]
    fn pinched_sphere_has_a_non_manifold_vertex_and_no_genus() {
        // Two icospheres glued at one vertex (spiderman's second component).
        let a = icosphere(1.0, 1);
        let mut p = a.positions().to_vec();
        let mut f = a.faces().to_vec();
        let n = p.len() as u32;
        // Second sphere: copy, with its vertex 0 replaced by the first's vertex 0.
        for q in a.positions() {
            p.push([q[0] + 2.0, q[1], q[2]]);
        }
        for t in a.faces() {
            f.push(t.map(|v| if v == 0 { 0 } else { v + n }));
        }
        let r = analyze(&soup(p, f));
        assert_eq!(r.components, 1);
        assert_eq!(r.unreferenced_vertices, 1);
        assert_eq!(r.non_manifold_vertices, 1);
        assert_eq!(r.euler_characteristic, 3);
        assert!(r.closed);
        assert_eq!(r.genus, None);
        assert_eq!(r.genus_undefined, vec!["non-manifold vertices"]);
    }

    #[test]
    fn three_faces_on_an_edge_and_duplicates() {
        let p = vec![
            [0., 0., 0.],
            [1., 0., 0.],
            [0., 1., 0.],
            [0., -1., 0.],
            [0., 0., 1.],
            [0., 0., 1.],
        ];
        let f = vec![[0, 1, 2], [1, 0, 3], [0, 1, 4], [0, 0, 1], [0, 1, 5]];
        let r = analyze(&soup(p, f));
        assert_eq!(r.non_manifold_edges, 1);
        assert_eq!(r.duplicate_positions, 1);
        assert_eq!(r.degenerate_faces, 1);
        assert!(!r.closed);
    }
}
