//! The brute-force reference Reeb graph, for tests only: slow on purpose
//! (O(k (E + F)) for k critical points) and written without the sweep's
//! ideas, so that the two can be compared.
//!
//! Method: for every open interval between consecutive critical ranks, the
//! connected components of its preimage, by union-find over the mesh edges
//! alive in the interval (rank of one end below the interval's top, of the
//! other above its bottom) joined through the face junctions alive in it.
//! Across each critical vertex `c`, the components of the interval below and
//! above that do not touch `c` are matched through the edges that cross the
//! level of `c` exactly; those that touch it (through a lower, resp. upper,
//! edge of `c`) end, resp. start, there. An arc is a class of matched
//! components.

use crate::field::ScalarField;
use crate::field::critical::{CriticalKind, classify_all};
use crate::mesh::{ManifoldMesh, VertexId};
use crate::union_find::UnionFind;

use super::{Place, ReebGraph};

/// A Reeb graph as a labelled graph, for comparison up to arc numbering.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LabelledGraph {
    /// The critical vertices, sorted by id.
    pub nodes: Vec<VertexId>,
    /// Arcs as (lower vertex, upper vertex, regular vertices sorted by id),
    /// sorted.
    pub arcs: Vec<(VertexId, VertexId, Vec<VertexId>)>,
}

/// The labelled form of a graph from the sweep, checking that its
/// augmentation agrees with the arcs' vertex lists.
pub fn labelled(g: &ReebGraph) -> LabelledGraph {
    let mut nodes: Vec<VertexId> = g.nodes.iter().map(|n| n.vertex).collect();
    nodes.sort();
    let mut arcs: Vec<_> = g
        .arcs
        .iter()
        .enumerate()
        .map(|(i, a)| {
            for v in &a.vertices {
                assert_eq!(g.vertex_arc[v.idx()], Place::Arc(super::ArcId(i as u32)));
            }
            let mut vs = a.vertices.clone();
            vs.sort();
            (g.node(a.from).vertex, g.node(a.to).vertex, vs)
        })
        .collect();
    arcs.sort();
    // Every vertex is placed, on a node of its own or an arc listing it.
    for (v, p) in g.vertex_arc.iter().enumerate() {
        match *p {
            Place::Node(j) => assert_eq!(g.node(j).vertex.idx(), v),
            Place::Arc(a) => assert!(g.arc(a).vertices.contains(&VertexId(v as u32))),
        }
    }
    for n in &g.nodes {
        match g.vertex_arc[n.vertex.idx()] {
            Place::Node(j) => assert_eq!(g.node(j).vertex, n.vertex),
            p => panic!("node {} placed on {p:?}", n.vertex),
        }
    }
    LabelledGraph { nodes, arcs }
}

const NIL: u32 = u32::MAX;

/// The mesh as the reference sees it: every edge with the ranks of its
/// ends, every junction with the ranks it lives between, the edges of
/// every vertex.
struct Pieces {
    /// Per edge: (lower rank, upper rank, end, end).
    edges: Vec<(u32, u32, u32, u32)>,
    /// Per face, two junctions: (edge, edge, birth rank, death rank).
    junctions: Vec<(u32, u32, u32, u32)>,
    /// Per vertex: its incident edges.
    inc: Vec<Vec<u32>>,
}

impl Pieces {
    fn new(mesh: &ManifoldMesh, rank: &[u32]) -> Self {
        let edges: Vec<(u32, u32, u32, u32)> = mesh
            .edges()
            .iter()
            .map(|e| {
                let (ra, rb) = (rank[e[0] as usize], rank[e[1] as usize]);
                (ra.min(rb), ra.max(rb), e[0], e[1])
            })
            .collect();
        let edge_index = |a: u32, b: u32| -> u32 {
            mesh.edges()
                .binary_search(&[a.min(b), a.max(b)])
                .expect("face edge") as u32
        };
        let mut junctions = Vec::new();
        for t in mesh.faces() {
            let mut c = *t;
            c.sort_by_key(|&v| rank[v as usize]);
            let (a, b, cc) = (c[0], c[1], c[2]);
            let (ra, rb, rc) = (rank[a as usize], rank[b as usize], rank[cc as usize]);
            junctions.push((edge_index(a, b), edge_index(a, cc), ra, rb));
            junctions.push((edge_index(a, cc), edge_index(b, cc), rb, rc));
        }
        let mut inc: Vec<Vec<u32>> = vec![Vec::new(); mesh.num_vertices()];
        for (i, e) in edges.iter().enumerate() {
            inc[e.2 as usize].push(i as u32);
            inc[e.3 as usize].push(i as u32);
        }
        Pieces {
            edges,
            junctions,
            inc,
        }
    }
}

/// The components of every interval so far (global ids) and the classes
/// they are matched into.
#[derive(Default)]
struct Intervals {
    /// Unions the components of one arc.
    classes: UnionFind,
    /// Per component: the vertex it starts at, or NIL.
    starts: Vec<u32>,
    /// Per component: the vertex it ends at, or NIL.
    ends: Vec<u32>,
    /// Per component: its regular vertices.
    members: Vec<Vec<u32>>,
}

impl Intervals {
    /// The components of the open interval `(lo, hi)` of ranks: per edge
    /// (#E), the id of its component, NIL for the edges not alive in it.
    fn components(&mut self, p: &Pieces, by_rank: &[VertexId], lo: u32, hi: u32) -> Vec<u32> {
        let ne = p.edges.len();
        let mut cur = vec![NIL; ne];
        let mut uf = UnionFind::new(ne);
        for &(x, y, b, d) in &p.junctions {
            if b < hi && d > lo {
                uf.union(x, y);
            }
        }
        let mut id_of_root = vec![NIL; ne];
        for (e, &(r0, r1, _, _)) in p.edges.iter().enumerate() {
            if r0 < hi && r1 > lo {
                let root = uf.find(e as u32) as usize;
                if id_of_root[root] == NIL {
                    id_of_root[root] = self.starts.len() as u32;
                    self.starts.push(NIL);
                    self.ends.push(NIL);
                    self.members.push(Vec::new());
                }
                cur[e] = id_of_root[root];
            }
        }
        self.classes.grow(self.starts.len());
        // Regular vertices strictly inside the interval.
        for r in lo + 1..hi {
            let v = by_rank[r as usize];
            let ids: Vec<u32> = p.inc[v.idx()].iter().map(|&e| cur[e as usize]).collect();
            assert!(ids.iter().all(|&x| x == ids[0] && x != NIL));
            self.members[ids[0] as usize].push(v.0);
        }
        cur
    }

    /// Across critical vertex `c` of rank `rc`: the components below
    /// (`prev`) and above (`cur`) that touch `c` end, resp. start, there;
    /// the others are matched through the edges that cross the level.
    fn cross(&mut self, p: &Pieces, c: VertexId, rc: u32, prev: &[u32], cur: &[u32]) {
        let mut marked_prev = Vec::new();
        let mut marked_cur = Vec::new();
        for &e in &p.inc[c.idx()] {
            let (r0, _, _, _) = p.edges[e as usize];
            if r0 < rc {
                marked_prev.push(prev[e as usize]);
            } else {
                marked_cur.push(cur[e as usize]);
            }
        }
        for &x in &marked_prev {
            assert!(x != NIL);
            assert!(self.ends[x as usize] == NIL || self.ends[x as usize] == c.0);
            self.ends[x as usize] = c.0;
        }
        for &y in &marked_cur {
            assert!(y != NIL);
            self.starts[y as usize] = c.0;
        }
        for (e, &(r0, r1, _, _)) in p.edges.iter().enumerate() {
            if r0 < rc && rc < r1 {
                let (x, y) = (prev[e], cur[e]);
                let mx = marked_prev.contains(&x);
                let my = marked_cur.contains(&y);
                assert_eq!(mx, my, "a contour touches {c} on one side only");
                if !mx {
                    assert!(x != NIL && y != NIL);
                    self.classes.union(x, y);
                }
            }
        }
    }

    /// The arcs: each class, with one start, one end and its members.
    fn arcs(mut self) -> Vec<(VertexId, VertexId, Vec<VertexId>)> {
        let n = self.starts.len();
        let mut from = vec![NIL; n];
        let mut to = vec![NIL; n];
        let mut verts: Vec<Vec<VertexId>> = vec![Vec::new(); n];
        for i in 0..n {
            let r = self.classes.find(i as u32) as usize;
            if self.starts[i] != NIL {
                assert_eq!(from[r], NIL, "an arc starts twice");
                from[r] = self.starts[i];
            }
            if self.ends[i] != NIL {
                assert_eq!(to[r], NIL, "an arc ends twice");
                to[r] = self.ends[i];
            }
            verts[r].extend(self.members[i].iter().map(|&v| VertexId(v)));
        }
        let mut arcs = Vec::new();
        for i in 0..n {
            if self.classes.find(i as u32) as usize == i {
                assert!(from[i] != NIL && to[i] != NIL, "an arc without an end");
                let mut vs = std::mem::take(&mut verts[i]);
                vs.sort();
                arcs.push((VertexId(from[i]), VertexId(to[i]), vs));
            }
        }
        arcs.sort();
        arcs
    }
}

/// The reference graph of `f` on `mesh`. Panics when its own consistency
/// assertions fail (test code).
pub fn reference_graph(mesh: &ManifoldMesh, f: &ScalarField) -> LabelledGraph {
    let rank = f.ranks();
    let crit = classify_all(mesh, f);
    let mut cr: Vec<u32> = (0..mesh.num_vertices())
        .filter(|&v| crit[v].kind != CriticalKind::Regular)
        .map(|v| rank[v])
        .collect();
    cr.sort();
    let by_rank = f.sorted();
    let pieces = Pieces::new(mesh, rank);
    let ne = pieces.edges.len();
    let mut intervals = Intervals::default();
    let mut prev: Vec<u32> = vec![NIL; ne];
    let k = cr.len();
    for j in 0..k {
        let c = by_rank[cr[j] as usize];
        let cur = if j + 1 < k {
            intervals.components(&pieces, by_rank, cr[j], cr[j + 1])
        } else {
            vec![NIL; ne]
        };
        intervals.cross(&pieces, c, cr[j], &prev, &cur);
        prev = cur;
    }
    let arcs = intervals.arcs();
    let mut nodes: Vec<VertexId> = cr.iter().map(|&r| by_rank[r as usize]).collect();
    nodes.sort();
    LabelledGraph { nodes, arcs }
}

/// The reference graph on the unfolded mesh (multiple saddles split, as the
/// sweep does), its vertices mapped back to `mesh`'s.
pub fn reference_unfolded(mesh: &ManifoldMesh, f: &ScalarField) -> LabelledGraph {
    let crit = classify_all(mesh, f);
    let Some(u) = super::unfold::unfold(mesh, f, &crit) else {
        return reference_graph(mesh, f);
    };
    let u = u.expect("unfolded mesh is manifold");
    reference_graph(&u.mesh, &u.order).mapped(|v| u.origin[v.idx()])
}

impl LabelledGraph {
    /// The graph with every vertex `v` renamed `to(v)`, sorted again.
    pub fn mapped(&self, to: impl Fn(VertexId) -> VertexId) -> LabelledGraph {
        let mut nodes: Vec<VertexId> = self.nodes.iter().map(|&v| to(v)).collect();
        nodes.sort();
        let mut arcs: Vec<_> = self
            .arcs
            .iter()
            .map(|(a, b, vs)| {
                let mut vs: Vec<VertexId> = vs.iter().map(|&v| to(v)).collect();
                vs.sort();
                (to(*a), to(*b), vs)
            })
            .collect();
        arcs.sort();
        LabelledGraph { nodes, arcs }
    }
}
