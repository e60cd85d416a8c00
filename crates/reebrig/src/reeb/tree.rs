//! The contour-tree path for meshes whose components are all closed of
//! genus 0 (Carr, Snoeyink and Axen 2003, "Computing contour trees in all
//! dimensions"): the Reeb graph is then a tree, the join tree (sublevel
//! components by union-find, increasing order) and the split tree
//! (superlevel components, decreasing order) determine it, and merging
//! them by peeling leaves gives the augmented contour tree in O(n) after
//! the sort (union-find with path halving).
//!
//! It produces exactly the graph of [`super::sweep`] (same node, arc and
//! seed numbering): on a tree, the contours through the upper edges of a
//! vertex `v` just above `v` are the superlevel components of its upper
//! neighbours at `v`'s level, so the up-arcs of `v` are those components,
//! ordered by their first upper neighbour in [`ManifoldMesh::outgoing`]
//! order (the sweep's order), and that neighbour is the arc's seed. Each
//! component is a slot below `v` in the split tree; the leaf peeling keeps
//! the slot of every split-tree child it splices, so each contour-tree
//! edge above `v` is known with its slot. Arcs are then the chains of
//! regular vertices above each node, walked upwards (already sorted).
//!
//! Precondition (checked by the caller): every component it is given is
//! closed with genus 0; interior multiple saddles are unfolded first (as
//! [`super::unfold`] does for the sweep, here from the unfolded faces
//! alone), so a vertex has at most two up-slots. Any inconsistency with
//! the link classification is [`ReebError::Internal`].

use super::lct::NIL;
use super::unfold::UnfoldedFaces;
use super::{Arc, ArcId, Node, NodeId, Place, ReebError, ReebGraph, SweepStats};
use crate::field::ScalarField;
use crate::field::critical::{Critical, CriticalKind};
use crate::mesh::adjacency::{Csr, RingError, rings_from_faces};
use crate::mesh::{ManifoldMesh, VertexId};
use crate::union_find::UnionFind;

/// Per-vertex tree state of the merge, kept together for locality.
#[derive(Clone, Copy)]
struct Vtx {
    /// Join-tree parent (the vertex where this sublevel component grows
    /// next), `NIL` at a join-tree root.
    jt_parent: u32,
    /// XOR of the join-tree children (the single child when `jt_down` is 1).
    jt_xor: u32,
    /// Split-tree parent (below), `NIL` at a split-tree root.
    st_parent: u32,
    /// XOR of the split-tree children.
    st_xor: u32,
    /// Number of join-tree children.
    jt_down: u16,
    /// Number of split-tree children.
    st_up: u8,
    /// The slot (up-group index) of this vertex below its split-tree parent.
    slot: u8,
}

/// Neighbour rings of a closed mesh given by its faces
/// ([`rings_from_faces`]), a ring that is not a closed fan being a bug.
fn rings(
    n: usize,
    faces: &[[u32; 3]],
    skip: impl Fn(usize) -> bool,
) -> Result<Csr<u32>, ReebError> {
    rings_from_faces(n, faces, skip).map_err(|e| {
        ReebError::internal(match e {
            RingError::NotACycle(v) => format!("the ring of v{v} is not a cycle on a closed mesh"),
            RingError::Open(v) => format!("the ring of v{v} does not close up"),
        })
    })
}

/// Link classification of an interior vertex `r` from its ring, in rank
/// space (a neighbour is lower when its id is smaller), as
/// [`crate::field::critical::classify`] does.
fn classify_ring(ring: &[u32], r: u32) -> Critical {
    let d = ring.len();
    let mut lower_runs = 0;
    let mut upper_runs = 0;
    let mut p = ring.last().is_some_and(|&w| w < r);
    for &w in ring {
        let l = w < r;
        if l && !p {
            lower_runs += 1;
        } else if !l && p {
            upper_runs += 1;
        }
        p = l;
    }
    if lower_runs == 0 && d > 0 {
        if ring[0] < r {
            lower_runs = 1;
        } else {
            upper_runs = 1;
        }
    }
    let kind = CriticalKind::from_runs(lower_runs, upper_runs);
    Critical {
        kind,
        lower_runs,
        upper_runs,
        boundary: false,
    }
}

/// The Reeb graph of `f` on `mesh` as a contour tree, with the numbering of
/// [`super::sweep`] on the mesh unfolded by `unfolded` (when multiple
/// saddles were split). The unfolded mesh is never built: its rings come
/// from its faces. All the work is in *rank space* (vertex `r` is the
/// `r`-th in the order), so that the sweeps read memory in order and a
/// neighbour is lower exactly when its id is smaller.
///
/// With `keep` (per component of `mesh`), only the kept components are in
/// the graph (they must be closed of genus 0), and the other vertices'
/// places are left as `Place::Node(NodeId(u32::MAX))`.
///
/// Steps: the order and the rings in rank space, the join and split
/// trees, their merge by peeling leaves, then the labelling.
pub(super) fn contour_tree(
    mesh: &ManifoldMesh,
    f: &ScalarField,
    unfolded: Option<&UnfoldedFaces>,
    keep: Option<&[bool]>,
) -> Result<(ReebGraph, SweepStats), ReebError> {
    let (space, faces_bytes) = RankSpace::new(mesh, f, unfolded, keep)?;
    let n = space.n();
    let mut trees = join_tree(&space);
    let seed1 = split_tree(&space, &mut trees)?;
    let t_bytes = std::mem::size_of_val(trees.as_slice());
    let ct = peel_leaves(&space, trees)?;
    let graph = label(mesh, f, &space, &ct, &seed1)?;
    let working_bytes = t_bytes.max(faces_bytes)
        + space.rings.start.capacity() * 4
        + space.rings.items.capacity() * 4
        + seed1.capacity() * 4
        + ct.up.capacity() * 4
        + ct.down.capacity() * 2
        + n * 4
        + std::mem::size_of_val(space.crit.as_slice())
        + unfolded.map_or(0, |_| 8 * n)
        + space.skipped.capacity()
        + graph.output_bytes();
    Ok((graph, SweepStats { working_bytes }))
}

/// The vertices in rank space: the order (with the copies of unfolded
/// saddles right after their vertex), the rings and the classification
/// of every rank, and which ranks are left out.
struct RankSpace<'a> {
    /// Per rank: its vertex (of the unfolded mesh when there is one).
    sorted: std::borrow::Cow<'a, [VertexId]>,
    /// Per vertex of the unfolded mesh: the caller's vertex.
    origin: Option<&'a [VertexId]>,
    /// Per rank: left out (a component not kept); empty when none is.
    skipped: Vec<bool>,
    /// Per rank: its neighbours' ranks, counter-clockwise.
    rings: Csr<u32>,
    /// Per rank: its link classification.
    crit: Vec<Critical>,
}

impl<'a> RankSpace<'a> {
    /// The rank space of `f` on `mesh` (unfolded by `unfolded`), and the
    /// bytes its faces in rank space took while the rings were built.
    fn new(
        mesh: &ManifoldMesh,
        f: &'a ScalarField,
        unfolded: Option<&'a UnfoldedFaces>,
        keep: Option<&[bool]>,
    ) -> Result<(Self, usize), ReebError> {
        let origin = unfolded.map(|u| u.origin.as_slice());
        let n = origin.map_or(mesh.num_vertices(), <[VertexId]>::len);
        let (sorted, rank_u) = match unfolded {
            None => (std::borrow::Cow::Borrowed(f.sorted()), None),
            Some(u) => {
                let (s, r) = order_with_copies(mesh, f, u)?;
                (std::borrow::Cow::Owned(s), Some(r))
            }
        };
        let rank: &[u32] = rank_u.as_deref().unwrap_or(f.ranks());
        let mut space = RankSpace {
            sorted,
            origin,
            skipped: Vec::new(),
            rings: Csr::default(),
            crit: Vec::new(),
        };
        let faces = unfolded.map_or(mesh.faces(), |u| u.faces.as_slice());
        let faces_r: Vec<[u32; 3]> = faces.iter().map(|t| t.map(|v| rank[v as usize])).collect();
        space.skipped = keep.map_or_else(Vec::new, |k| {
            (0..n as u32)
                .map(|r| !k[mesh.component_of(space.out(r))])
                .collect()
        });
        space.rings = rings(n, &faces_r, |r| space.skip(r as u32))?;
        let faces_bytes = faces_r.capacity() * 12;
        drop(faces_r);
        space.crit = (0..n as u32)
            .map(|r| classify_ring(space.ring(r), r))
            .collect();
        Ok((space, faces_bytes))
    }

    /// The number of ranks.
    fn n(&self) -> usize {
        self.sorted.len()
    }
    /// The caller's vertex of rank `r`.
    fn out(&self, r: u32) -> VertexId {
        let v = self.sorted[r as usize];
        self.origin.map_or(v, |m| m[v.idx()])
    }
    /// Whether rank `r` is no copy of an unfolded saddle.
    fn is_original(&self, r: u32) -> bool {
        let v = self.sorted[r as usize];
        self.origin.is_none_or(|m| m[v.idx()] == v)
    }
    /// Whether rank `r` is left out.
    fn skip(&self, r: u32) -> bool {
        !self.skipped.is_empty() && self.skipped[r as usize]
    }
    /// The ring of rank `r`.
    fn ring(&self, r: u32) -> &[u32] {
        self.rings.bucket(r as usize)
    }
}

/// The order of the unfolded mesh (an unfolded vertex's copies come right
/// after it) as (vertex per rank, rank per vertex).
///
/// # Errors
/// [`ReebError::Internal`] when the copies are not numbered consecutively.
fn order_with_copies(
    mesh: &ManifoldMesh,
    f: &ScalarField,
    u: &UnfoldedFaces,
) -> Result<(Vec<VertexId>, Vec<u32>), ReebError> {
    let n = u.origin.len();
    let m = mesh.num_vertices();
    // Copies of each vertex: consecutive ids from its first copy.
    let mut first_copy = vec![NIL; m];
    for (i, (o, &c)) in u.origin.iter().zip(&u.copy).enumerate() {
        if c == 1 {
            first_copy[o.idx()] = i as u32;
        }
    }
    let mut s: Vec<VertexId> = Vec::with_capacity(n);
    for &v in f.sorted() {
        s.push(v);
        let mut c = first_copy[v.idx()];
        while c != NIL && (c as usize) < n && u.origin[c as usize] == v {
            s.push(VertexId(c));
            c += 1;
        }
    }
    if s.len() != n {
        return Err(ReebError::internal(
            "the copies of unfolded saddles are not consecutive",
        ));
    }
    let mut r = vec![0u32; n];
    for (i, v) in s.iter().enumerate() {
        r[v.idx()] = i as u32;
    }
    Ok((s, r))
}

/// The join tree: the root of a sublevel component is its latest vertex
/// (a union-find whose root the caller picks).
fn join_tree(space: &RankSpace<'_>) -> Vec<Vtx> {
    let n = space.n();
    let mut t = vec![
        Vtx {
            jt_parent: NIL,
            jt_xor: 0,
            st_parent: NIL,
            st_xor: 0,
            jt_down: 0,
            st_up: 0,
            slot: 0,
        };
        n
    ];
    let mut uf = UnionFind::new(n);
    for v in 0..n as u32 {
        if space.skip(v) {
            continue;
        }
        for &u in space.ring(v) {
            if u < v {
                let r = uf.find(u);
                if r != v {
                    uf.link(r, v);
                    t[r as usize].jt_parent = v;
                    t[v as usize].jt_xor ^= r;
                    t[v as usize].jt_down += 1;
                }
            }
        }
    }
    t
}

/// The split tree into `t`, slots in the order of their first upper
/// neighbour. Returns, per rank, the first upper neighbour of up-slot 1
/// (slot 0's is the first upper neighbour), NIL when there is one slot.
///
/// # Errors
/// [`ReebError::Internal`] when a vertex has more than two contours above.
fn split_tree(space: &RankSpace<'_>, t: &mut [Vtx]) -> Result<Vec<u32>, ReebError> {
    let n = space.n();
    let mut seed1 = vec![NIL; n];
    let mut uf = UnionFind::new(n);
    for v in (0..n as u32).rev() {
        if space.skip(v) {
            continue;
        }
        for &w in space.ring(v) {
            if w > v {
                let r = uf.find(w);
                if r != v {
                    let s = t[v as usize].st_up;
                    if s >= 2 {
                        return Err(ReebError::internal(format!(
                            "{} has more than two contours above it on a genus-0 surface",
                            space.out(v)
                        )));
                    }
                    if s == 1 {
                        seed1[v as usize] = w;
                    }
                    uf.link(r, v);
                    t[r as usize].st_parent = v;
                    t[r as usize].slot = s;
                    t[v as usize].st_xor ^= r;
                    t[v as usize].st_up = s + 1;
                }
            }
        }
    }
    Ok(seed1)
}

/// The contour tree as the merge of the join and split trees leaves it.
struct ContourTree {
    /// `up[2v + s]`: the contour-tree neighbour above `v` in slot `s`.
    up: Vec<u32>,
    /// Per rank: its number of neighbours below.
    down: Vec<u16>,
}

/// Merges the join and split trees `t` by peeling leaves.
///
/// # Errors
/// [`ReebError::Internal`] for a leaf without a parent.
fn peel_leaves(space: &RankSpace<'_>, mut t: Vec<Vtx>) -> Result<ContourTree, ReebError> {
    let n = space.n();
    let mut up = vec![NIL; 2 * n];
    let mut ct_down = vec![0u16; n];
    let leaf = |x: &Vtx| (x.st_up == 0 && x.jt_down == 1) || (x.st_up == 1 && x.jt_down == 0);
    let mut queue: Vec<u32> = (0..n as u32).filter(|&x| leaf(&t[x as usize])).collect();
    while let Some(x) = queue.pop() {
        let tx = t[x as usize];
        let y = if tx.st_up == 0 && tx.jt_down == 1 {
            // Upper leaf: its edge goes down to its split-tree parent.
            let y = tx.st_parent;
            if y == NIL {
                return Err(ReebError::internal(format!(
                    "upper leaf {} has no split-tree parent",
                    space.out(x)
                )));
            }
            up[2 * y as usize + tx.slot as usize] = x;
            ct_down[x as usize] += 1;
            let ty = &mut t[y as usize];
            ty.st_xor ^= x;
            ty.st_up -= 1;
            // Splice x out of the join tree.
            let c = tx.jt_xor;
            t[c as usize].jt_parent = tx.jt_parent;
            if tx.jt_parent != NIL {
                t[tx.jt_parent as usize].jt_xor ^= x ^ c;
            }
            y
        } else if tx.st_up == 1 && tx.jt_down == 0 {
            // Lower leaf: its edge goes up to its join-tree parent, in the
            // slot of its remaining split-tree child.
            let y = tx.jt_parent;
            if y == NIL {
                return Err(ReebError::internal(format!(
                    "lower leaf {} has no join-tree parent",
                    space.out(x)
                )));
            }
            let c = tx.st_xor;
            up[2 * x as usize + t[c as usize].slot as usize] = y;
            ct_down[y as usize] += 1;
            let ty = &mut t[y as usize];
            ty.jt_xor ^= x;
            ty.jt_down -= 1;
            // Splice x out of the split tree: c takes x's place and slot.
            t[c as usize].st_parent = tx.st_parent;
            t[c as usize].slot = tx.slot;
            if tx.st_parent != NIL {
                t[tx.st_parent as usize].st_xor ^= x ^ c;
            }
            y
        } else {
            continue;
        };
        t[x as usize].jt_down = 0;
        t[x as usize].st_up = 0;
        if leaf(&t[y as usize]) {
            queue.push(y);
        }
    }
    Ok(ContourTree { up, down: ct_down })
}

/// The labelling: nodes in increasing order, arcs as the chains of regular
/// vertices above each node (a tree per component: fewer arcs than nodes).
///
/// # Errors
/// [`ReebError::Internal`] where the tree disagrees with the link
/// classification.
fn label(
    mesh: &ManifoldMesh,
    f: &ScalarField,
    space: &RankSpace<'_>,
    ct: &ContourTree,
    seed1: &[u32],
) -> Result<ReebGraph, ReebError> {
    let n = space.n();
    let (crit, up) = (&space.crit, &ct.up);
    let ncrit = (0..n as u32)
        .filter(|&r| !space.skip(r) && crit[r as usize].kind != CriticalKind::Regular)
        .count();
    let mut nodes: Vec<Node> = Vec::with_capacity(ncrit);
    let mut arcs: Vec<Arc> = Vec::with_capacity(ncrit);
    let mut vertex_arc = vec![Place::Node(NodeId(NIL)); f.len()];
    let mut node_of = vec![NIL; n];
    let mut chain: Vec<VertexId> = Vec::new();
    for v in 0..n as u32 {
        if space.skip(v) {
            continue;
        }
        let vi = v as usize;
        let c = &crit[vi];
        let slots = u32::from(up[2 * vi] != NIL) + u32::from(up[2 * vi + 1] != NIL);
        let down = u32::from(ct.down[vi]);
        let consistent = match c.kind {
            CriticalKind::Minimum => down == 0 && slots == 1,
            CriticalKind::Maximum => slots == 0 && down == 1,
            CriticalKind::Regular => down == 1 && slots == 1,
            CriticalKind::Saddle => down >= 1 && slots >= 1 && down + slots == 3,
        };
        if !consistent || (slots == 2) != (seed1[vi] != NIL) || (slots > 0 && up[2 * vi] == NIL) {
            return Err(ReebError::internal(format!(
                "{} is classified {:?} but the contour tree has {down} arcs below and {slots} above",
                space.out(v),
                c.kind
            )));
        }
        let ov = space.out(v);
        if c.kind == CriticalKind::Regular {
            if !matches!(vertex_arc[ov.idx()], Place::Arc(_)) {
                return Err(ReebError::internal(format!(
                    "regular vertex {ov} lies on no arc of the contour tree"
                )));
            }
            continue;
        }
        let node = NodeId(nodes.len() as u32);
        node_of[vi] = node.0;
        let component = mesh.component_of(ov) as u32;
        nodes.push(Node::critical(ov, c, f.value(ov), component));
        if space.is_original(v) {
            vertex_arc[ov.idx()] = Place::Node(node);
        }
        for s in 0..slots as usize {
            let w = if s == 0 {
                space
                    .ring(v)
                    .iter()
                    .copied()
                    .find(|&w| w > v)
                    .unwrap_or(NIL)
            } else {
                seed1[vi]
            };
            let a = arcs.len() as u32;
            chain.clear();
            let mut x = up[2 * vi + s];
            loop {
                if x == NIL {
                    return Err(ReebError::internal(format!(
                        "the contour-tree arc above {ov} ends nowhere"
                    )));
                }
                if crit[x as usize].kind != CriticalKind::Regular {
                    break;
                }
                let ox = space.out(x);
                chain.push(ox);
                vertex_arc[ox.idx()] = Place::Arc(ArcId(a));
                x = up[2 * x as usize];
            }
            arcs.push(Arc {
                from: node,
                // The upper node's rank for now; its id below.
                to: NodeId(x),
                // One allocation of the exact size per arc.
                vertices: chain.to_vec(),
                seed: [ov, space.out(w)],
            });
        }
    }
    for a in &mut arcs {
        a.to = NodeId(node_of[a.to.idx()]);
    }
    Ok(ReebGraph {
        nodes,
        arcs,
        vertex_arc,
        components: mesh.components().len(),
    })
}
