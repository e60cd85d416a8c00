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
    // Junctions: (edge, edge, birth rank, death rank).
    let mut junctions = Vec::new();
    for t in mesh.faces() {
        let mut c = *t;
        c.sort_by_key(|&v| rank[v as usize]);
        let (a, b, cc) = (c[0], c[1], c[2]);
        let (ra, rb, rc) = (rank[a as usize], rank[b as usize], rank[cc as usize]);
        junctions.push((edge_index(a, b), edge_index(a, cc), ra, rb));
        junctions.push((edge_index(a, cc), edge_index(b, cc), rb, rc));
    }
    let ne = edges.len();
    // Per-vertex incident edges.
    let mut inc: Vec<Vec<u32>> = vec![Vec::new(); mesh.num_vertices()];
    for (i, e) in edges.iter().enumerate() {
        inc[e.2 as usize].push(i as u32);
        inc[e.3 as usize].push(i as u32);
    }

    // Interval components get global ids; `classes` unions them.
    let mut classes = UnionFind::new(0);
    let mut starts: Vec<u32> = Vec::new(); // per component: start vertex or NIL
    let mut ends: Vec<u32> = Vec::new();
    let mut members: Vec<Vec<u32>> = Vec::new(); // regular vertices per component
    let mut prev: Vec<u32> = vec![NIL; ne];
    let k = cr.len();
    for j in 0..k {
        let c = by_rank[cr[j] as usize];
        // Components of interval (cr[j], cr[j+1]).
        let mut cur = vec![NIL; ne];
        if j + 1 < k {
            let (lo, hi) = (cr[j], cr[j + 1]);
            let mut uf = UnionFind::new(ne);
            for &(x, y, b, d) in &junctions {
                if b < hi && d > lo {
                    uf.union(x, y);
                }
            }
            let mut id_of_root = vec![NIL; ne];
            for (e, &(r0, r1, _, _)) in edges.iter().enumerate() {
                if r0 < hi && r1 > lo {
                    let root = uf.find(e as u32) as usize;
                    if id_of_root[root] == NIL {
                        id_of_root[root] = starts.len() as u32;
                        starts.push(NIL);
                        ends.push(NIL);
                        members.push(Vec::new());
                    }
                    cur[e] = id_of_root[root];
                }
            }
            classes.grow(starts.len());
            // Regular vertices strictly inside the interval.
            for r in lo + 1..hi {
                let v = by_rank[r as usize];
                let ids: Vec<u32> = inc[v.idx()].iter().map(|&e| cur[e as usize]).collect();
                assert!(ids.iter().all(|&x| x == ids[0] && x != NIL));
                members[ids[0] as usize].push(v.0);
            }
        }
        // Across c: mark, then match what does not touch c.
        let mut marked_prev = Vec::new();
        let mut marked_cur = Vec::new();
        for &e in &inc[c.idx()] {
            let (r0, _, _, _) = edges[e as usize];
            if r0 < cr[j] {
                marked_prev.push(prev[e as usize]);
            } else {
                marked_cur.push(cur[e as usize]);
            }
        }
        for &x in &marked_prev {
            assert!(x != NIL);
            assert!(ends[x as usize] == NIL || ends[x as usize] == c.0);
            ends[x as usize] = c.0;
        }
        for &y in &marked_cur {
            assert!(y != NIL);
            starts[y as usize] = c.0;
        }
        for (e, &(r0, r1, _, _)) in edges.iter().enumerate() {
            if r0 < cr[j] && cr[j] < r1 {
                let (x, y) = (prev[e], cur[e]);
                let mx = marked_prev.contains(&x);
                let my = marked_cur.contains(&y);
                assert_eq!(mx, my, "a contour touches {c} on one side only");
                if !mx {
                    assert!(x != NIL && y != NIL);
                    classes.union(x, y);
                }
            }
        }
        prev = cur;
    }
    // Each class: one start, one end, its members.
    let n = starts.len();
    let mut from = vec![NIL; n];
    let mut to = vec![NIL; n];
    let mut verts: Vec<Vec<VertexId>> = vec![Vec::new(); n];
    for i in 0..n {
        let r = classes.find(i as u32) as usize;
        if starts[i] != NIL {
            assert_eq!(from[r], NIL, "an arc starts twice");
            from[r] = starts[i];
        }
        if ends[i] != NIL {
            assert_eq!(to[r], NIL, "an arc ends twice");
            to[r] = ends[i];
        }
        verts[r].extend(members[i].iter().map(|&v| VertexId(v)));
    }
    let mut arcs = Vec::new();
    for i in 0..n {
        if classes.find(i as u32) as usize == i {
            assert!(from[i] != NIL && to[i] != NIL, "an arc without an end");
            let mut vs = std::mem::take(&mut verts[i]);
            vs.sort();
            arcs.push((VertexId(from[i]), VertexId(to[i]), vs));
        }
    }
    arcs.sort();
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
    let g = reference_graph(&u.mesh, &u.order);
    let o = |v: VertexId| u.origin[v.idx()];
    let mut nodes: Vec<VertexId> = g.nodes.iter().map(|&v| o(v)).collect();
    nodes.sort();
    let mut arcs: Vec<_> = g
        .arcs
        .iter()
        .map(|(a, b, vs)| {
            let mut vs: Vec<VertexId> = vs.iter().map(|&v| o(v)).collect();
            vs.sort();
            (o(*a), o(*b), vs)
        })
        .collect();
    arcs.sort();
    LabelledGraph { nodes, arcs }
}
