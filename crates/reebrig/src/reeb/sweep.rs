//! The sweep with offline dynamic connectivity (see the module doc of
//! [`super`]).
//!
//! Forest nodes: `0..E` are the mesh edges (key `u32::MAX`, never deleted
//! through the forest); `E + 2f + t` is junction `t` of face `f`: with the
//! corners of `f` sorted by rank `(a, b, c)`, junction 0 joins edges `ab` and
//! `ac` on the ranks `(a, b)`, junction 1 joins `ac` and `bc` on `(b, c)`.
//! The key of a junction is the rank at which it dies (`b`, resp. `c`).

use super::lct::{LinkCut, NIL};
use super::{Arc, ArcId, Node, NodeId, Place, ReebError, ReebGraph, SweepStats};
use crate::field::ScalarField;
use crate::field::critical::{Critical, CriticalKind};
use crate::mesh::{ManifoldMesh, VertexId};

/// Corner positions of face `f` sorted by rank.
#[inline]
fn sorted_corners(t: &[u32; 3], rank: &[u32]) -> [usize; 3] {
    let r = [
        rank[t[0] as usize],
        rank[t[1] as usize],
        rank[t[2] as usize],
    ];
    let mut s = [0usize, 1, 2];
    if r[s[0]] > r[s[1]] {
        s.swap(0, 1);
    }
    if r[s[1]] > r[s[2]] {
        s.swap(1, 2);
    }
    if r[s[0]] > r[s[1]] {
        s.swap(0, 1);
    }
    s
}

/// The half-edge of face `f` joining corners `i` and `j`, as an edge index.
#[inline]
fn edge_between(mesh: &ManifoldMesh, f: usize, i: usize, j: usize) -> u32 {
    let k = if (i + 1) % 3 == j { i } else { j };
    mesh.edge_of(crate::mesh::HalfEdge((3 * f + k) as u32)) as u32
}

/// The two mesh edges junction `j` (`2f + t`) joins.
#[inline]
fn junction_ends(mesh: &ManifoldMesh, rank: &[u32], j: usize) -> (u32, u32) {
    let f = j / 2;
    let s = sorted_corners(&mesh.faces()[f], rank);
    if j.is_multiple_of(2) {
        (
            edge_between(mesh, f, s[0], s[1]),
            edge_between(mesh, f, s[0], s[2]),
        )
    } else {
        (
            edge_between(mesh, f, s[0], s[2]),
            edge_between(mesh, f, s[1], s[2]),
        )
    }
}

struct Forest<'a> {
    mesh: &'a ManifoldMesh,
    rank: &'a [u32],
    lc: LinkCut,
    ne: u32,
    /// Per junction: currently a tree edge of the forest.
    in_forest: Vec<bool>,
    /// Per mesh edge: never linked yet (a singleton tree).
    fresh: Vec<bool>,
    /// The root of the tree the last full insertion left, when known.
    last_root: Option<u32>,
}

/// Which links of a junction [`Forest::remove`] cuts.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Cut {
    /// Both: the junction leaves the forest and its two edges stay.
    Both,
    /// Only the link to its living edge: the junction joins a dying edge
    /// to a living one, and the dying part is never visited again.
    LivingOnly,
}

impl Forest<'_> {
    /// Takes junction `j` out of the forest (when it is in), cutting the
    /// links `cut` says.
    fn remove(&mut self, j: usize, cut: Cut) -> Result<(), ReebError> {
        if !self.in_forest[j] {
            return Ok(());
        }
        self.in_forest[j] = false;
        let (x, y) = junction_ends(self.mesh, self.rank, j);
        let l = self.ne + j as u32;
        self.lc.make_root(l);
        let ok = match cut {
            Cut::Both => self.lc.cut_from_root(l, x) && self.lc.cut_from_root(l, y),
            Cut::LivingOnly => self.lc.cut_from_root(l, y),
        };
        if !ok {
            let which = match cut {
                Cut::Both => "its edges",
                Cut::LivingOnly => "its living edge",
            };
            return Err(ReebError::internal(format!(
                "junction {j} was not adjacent to {which} in the forest"
            )));
        }
        Ok(())
    }

    /// Inserts junction `j`: a free link when one of its edges is a
    /// singleton, else a link that keeps the forest a maximum spanning
    /// forest by deletion time (swapping out the junction that dies first
    /// on the cycle, or staying out).
    fn insert(&mut self, j: usize) -> Result<(), ReebError> {
        let (x, y) = junction_ends(self.mesh, self.rank, j);
        let l = self.ne + j as u32;
        let (fx, fy) = (self.fresh[x as usize], self.fresh[y as usize]);
        if fx || fy {
            // A singleton cannot be connected to anything: link for free.
            let (single, other) = if fx { (x, y) } else { (y, x) };
            self.lc.attach(l, other);
            self.lc.attach(single, l);
            self.fresh[x as usize] = false;
            self.fresh[y as usize] = false;
            self.in_forest[j] = true;
            return Ok(());
        }
        self.lc.make_root(x);
        let r = self.lc.find_root(y);
        self.last_root = Some(r);
        if r == x {
            let m = self.lc.path_min_from_root(y);
            if self.lc.key(m) >= self.lc.key(l) || m < self.ne {
                return Ok(()); // stays out of the forest
            }
            // Swap: the junction leaving first goes out of the forest.
            self.remove((m - self.ne) as usize, Cut::Both)?;
            self.lc.make_root(x);
            self.last_root = None;
        }
        // x's tree hangs below y's: y's root stays the root.
        self.lc.attach(l, y);
        self.lc.attach(x, l);
        self.in_forest[j] = true;
        Ok(())
    }
}

/// Sweeps `mesh` in the order `order`; `origin` maps its vertices to those
/// of the caller's mesh (when saddles were unfolded), whose field `f` gives
/// the node values. With `skip` (per component of `mesh`), the skipped
/// components are left out of the graph (their vertices' places stay
/// `Place::Node(NodeId(u32::MAX))`).
///
/// Per vertex, in order: its incident edges, its down-arcs (before the
/// update), the forest update, its up-arcs (after it), then the vertex
/// continues its arc or becomes a node.
pub(super) fn sweep(
    mesh: &ManifoldMesh,
    order: &ScalarField,
    crit: &[Critical],
    origin: Option<&[VertexId]>,
    f: &ScalarField,
    skip: Option<&[bool]>,
) -> Result<(ReebGraph, SweepStats), ReebError> {
    let ne = mesh.num_edges();
    let nf = mesh.num_faces();
    let rank = order.ranks();
    let faces = mesh.faces();
    let keys = (0..ne).map(|_| u32::MAX).chain((0..2 * nf).map(|j| {
        let t = &faces[j / 2];
        let s = sorted_corners(t, rank);
        rank[t[s[1 + j % 2]] as usize]
    }));
    let mut forest = Forest {
        mesh,
        rank,
        lc: LinkCut::new(keys),
        ne: ne as u32,
        in_forest: vec![false; 2 * nf],
        fresh: vec![true; ne],
        last_root: None,
    };
    let mut out = Labels {
        origin,
        f,
        label: vec![NIL; ne + 2 * nf],
        nodes: Vec::new(),
        arcs: Vec::new(),
        vertex_arc: vec![Place::Node(NodeId(NIL)); f.len()],
    };
    let mut incident: Vec<(u32, VertexId)> = Vec::new();
    let mut down: Vec<u32> = Vec::new();
    let mut ups: Vec<(u32, VertexId)> = Vec::new();
    for &v in order.sorted() {
        if skip.is_some_and(|s| s[mesh.component_of(v)]) {
            continue;
        }
        let c = &crit[v.idx()];
        let regular = c.kind == CriticalKind::Regular;
        incident_edges(mesh, v, &mut incident);
        out.down_arcs(&mut forest, v, &incident, regular, &mut down)?;
        update_forest(&mut forest, v)?;
        up_arcs(&mut forest, v, &incident, regular, &mut ups);
        let consistent = match c.kind {
            CriticalKind::Minimum => down.is_empty() && !ups.is_empty(),
            CriticalKind::Maximum => ups.is_empty() && !down.is_empty(),
            CriticalKind::Regular => down.len() == 1 && ups.len() == 1,
            CriticalKind::Saddle => !down.is_empty() && !ups.is_empty(),
        };
        if !consistent {
            return Err(ReebError::internal(format!(
                "{v} is classified {:?} but touches {} contours below and {} above",
                c.kind,
                down.len(),
                ups.len()
            )));
        }
        if regular {
            out.continue_arc(v, down[0], ups[0].0);
        } else {
            out.add_node(mesh, v, c, &down, &ups);
        }
    }
    let Labels {
        label,
        nodes,
        arcs,
        vertex_arc,
        ..
    } = out;
    if let Some(a) = arcs.iter().position(|a| a.to.0 == NIL) {
        return Err(ReebError::internal(format!(
            "arc {a} from {} never ends",
            nodes[arcs[a].from.idx()].vertex
        )));
    }
    let graph = ReebGraph {
        nodes,
        arcs,
        vertex_arc,
        components: mesh.components().len(),
    };
    let working_bytes = forest.lc.bytes()
        + forest.in_forest.capacity()
        + label.capacity() * 4
        + std::mem::size_of_val(crit)
        + graph.output_bytes();
    Ok((graph, SweepStats { working_bytes }))
}

/// The mesh edges around `v` with their other ends, counter-clockwise
/// (for a boundary vertex, the last boundary edge too), into `incident`.
fn incident_edges(mesh: &ManifoldMesh, v: VertexId, incident: &mut Vec<(u32, VertexId)>) {
    incident.clear();
    let mut last = None;
    for h in mesh.outgoing(v) {
        incident.push((mesh.edge_of(h) as u32, mesh.to(h)));
        last = Some(h);
    }
    if mesh.is_boundary(v)
        && let Some(h) = last
    {
        let p = mesh.prev(h);
        incident.push((mesh.edge_of(p) as u32, mesh.from(p)));
    }
}

/// The forest update at `v`: the junctions that die at `v` go, then those
/// born at `v` come in.
fn update_forest(forest: &mut Forest<'_>, v: VertexId) -> Result<(), ReebError> {
    let (mesh, rank) = (forest.mesh, forest.rank);
    let faces = mesh.faces();
    // Where `v` is among the rank-sorted corners of the face of `h`.
    let position = |h: crate::mesh::HalfEdge, default: usize| {
        let fi = h.0 as usize / 3;
        let s = sorted_corners(&faces[fi], rank);
        (
            fi,
            (0..3).find(|&k| faces[fi][s[k]] == v.0).unwrap_or(default),
        )
    };
    for h in mesh.outgoing(v) {
        match position(h, 0) {
            (fi, 1) => forest.remove(2 * fi, Cut::LivingOnly)?,
            // Joins two dying edges: left in the dead part of the forest.
            (fi, 2) => forest.in_forest[2 * fi + 1] = false,
            _ => {}
        }
    }
    forest.last_root = None;
    for h in mesh.outgoing(v) {
        let (fi, pos) = position(h, 2);
        if pos <= 1 {
            forest.insert(2 * fi + pos)?;
        }
    }
    Ok(())
}

/// The up-arcs of `v`: the trees (by root) through its upper edges, after
/// the update, each with the first upper neighbour on it, into `ups` (a
/// regular vertex's upper edges are one run: one contour).
fn up_arcs(
    forest: &mut Forest<'_>,
    v: VertexId,
    incident: &[(u32, VertexId)],
    regular: bool,
    ups: &mut Vec<(u32, VertexId)>,
) {
    let rank = forest.rank;
    let r = rank[v.idx()];
    ups.clear();
    if regular && let Some(root) = forest.last_root {
        // Free links after the last full insertion keep its root.
        ups.push((root, v));
    }
    for &(e, w) in incident {
        if rank[w.idx()] > r && (!regular || ups.is_empty()) {
            let root = forest.lc.find_root(e);
            if !ups.iter().any(|&(x, _)| x == root) {
                ups.push((root, w));
            }
        }
    }
}

/// The graph being labelled: the arc of each forest root, and the nodes,
/// arcs and places so far.
struct Labels<'a> {
    origin: Option<&'a [VertexId]>,
    f: &'a ScalarField,
    /// Per forest node (#E + 2F): the arc of the tree it is the root of.
    label: Vec<u32>,
    nodes: Vec<Node>,
    arcs: Vec<Arc>,
    vertex_arc: Vec<Place>,
}

impl Labels<'_> {
    /// The caller's vertex of `v`.
    fn o(&self, v: VertexId) -> VertexId {
        self.origin.map_or(v, |m| m[v.idx()])
    }

    /// The down-arcs of `v`: the arcs of the contours through its lower
    /// edges, before the update, into `down`.
    fn down_arcs(
        &self,
        forest: &mut Forest<'_>,
        v: VertexId,
        incident: &[(u32, VertexId)],
        regular: bool,
        down: &mut Vec<u32>,
    ) -> Result<(), ReebError> {
        let rank = forest.rank;
        let r = rank[v.idx()];
        down.clear();
        for &(e, w) in incident {
            if rank[w.idx()] < r && (!regular || down.is_empty()) {
                let root = forest.lc.find_root(e);
                let a = self.label[root as usize];
                if a == NIL {
                    return Err(ReebError::internal(format!(
                        "the contour through the lower edge ({v}, {w}) has no arc"
                    )));
                }
                if !down.contains(&a) {
                    down.push(a);
                }
            }
        }
        Ok(())
    }

    /// A regular vertex: it lies on arc `a`, which now goes on in the tree
    /// rooted at `root`.
    fn continue_arc(&mut self, v: VertexId, a: u32, root: u32) {
        let ov = self.o(v);
        self.label[root as usize] = a;
        self.arcs[a as usize].vertices.push(ov);
        self.vertex_arc[ov.idx()] = Place::Arc(ArcId(a));
    }

    /// A critical vertex: a node, where the `down` arcs end and one arc
    /// starts per tree of `ups`.
    fn add_node(
        &mut self,
        mesh: &ManifoldMesh,
        v: VertexId,
        c: &Critical,
        down: &[u32],
        ups: &[(u32, VertexId)],
    ) {
        let ov = self.o(v);
        let node = NodeId(self.nodes.len() as u32);
        let component = mesh.component_of(v) as u32;
        self.nodes
            .push(Node::critical(ov, c, self.f.value(ov), component));
        if ov == v {
            self.vertex_arc[v.idx()] = Place::Node(node);
        }
        for &a in down {
            self.arcs[a as usize].to = node;
        }
        for &(root, w) in ups {
            self.label[root as usize] = self.arcs.len() as u32;
            self.arcs.push(Arc {
                from: node,
                to: NodeId(NIL),
                vertices: Vec::new(),
                seed: [ov, self.o(w)],
            });
        }
    }
}
