//! The sweep with offline dynamic connectivity (see the module doc of
//! [`super`]).
//!
//! Forest nodes: `0..E` are the mesh edges (key `u32::MAX`, never deleted
//! through the forest); `E + 2f + t` is junction `t` of face `f`: with the
//! corners of `f` sorted by rank `(a, b, c)`, junction 0 joins edges `ab` and
//! `ac` on the ranks `(a, b)`, junction 1 joins `ac` and `bc` on `(b, c)`.
//! The key of a junction is the rank at which it dies (`b`, resp. `c`).

use super::lct::{LinkCut, NIL};
use super::{Arc, ArcId, Node, NodeId, NodeKind, Place, ReebError, ReebGraph, SweepStats};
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

impl Forest<'_> {
    fn remove(&mut self, j: usize) -> Result<(), ReebError> {
        if !self.in_forest[j] {
            return Ok(());
        }
        self.in_forest[j] = false;
        let (x, y) = junction_ends(self.mesh, self.rank, j);
        let l = self.ne + j as u32;
        self.lc.make_root(l);
        if !(self.lc.cut_from_root(l, x) && self.lc.cut_from_root(l, y)) {
            return Err(ReebError::internal(format!(
                "junction {j} was not adjacent to its edges in the forest"
            )));
        }
        Ok(())
    }

    /// Removes junction 0 of a face whose middle corner is being swept: it
    /// joins a dying edge `x` to a living one `y`; only the link to `y` is
    /// cut, the rest (dying edges and junctions) is never visited again.
    fn remove_dying(&mut self, j: usize) -> Result<(), ReebError> {
        if !self.in_forest[j] {
            return Ok(());
        }
        self.in_forest[j] = false;
        let (_, y) = junction_ends(self.mesh, self.rank, j);
        let l = self.ne + j as u32;
        self.lc.make_root(l);
        if !self.lc.cut_from_root(l, y) {
            return Err(ReebError::internal(format!(
                "junction {j} was not adjacent to its living edge in the forest"
            )));
        }
        Ok(())
    }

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
            self.remove((m - self.ne) as usize)?;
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
pub(super) fn sweep(
    mesh: &ManifoldMesh,
    order: &ScalarField,
    crit: &[Critical],
    origin: Option<&[VertexId]>,
    f: &ScalarField,
    skip: Option<&[bool]>,
) -> Result<(ReebGraph, SweepStats), ReebError> {
    let o = |v: VertexId| origin.map_or(v, |m| m[v.idx()]);
    let f_order = order;
    let ne = mesh.num_edges();
    let nf = mesh.num_faces();
    let rank = f_order.ranks();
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
    let mut label: Vec<u32> = vec![NIL; ne + 2 * nf];
    let mut nodes: Vec<Node> = Vec::new();
    let mut arcs: Vec<Arc> = Vec::new();
    let mut vertex_arc = vec![Place::Node(NodeId(NIL)); f.len()];

    let mut incident: Vec<(u32, VertexId)> = Vec::new();
    let mut down: Vec<u32> = Vec::new();
    let mut ups: Vec<(u32, VertexId)> = Vec::new();
    for &v in f_order.sorted() {
        if skip.is_some_and(|s| s[mesh.component_of(v)]) {
            continue;
        }
        let r = rank[v.idx()];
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
        let c = &crit[v.idx()];
        let regular = c.kind == CriticalKind::Regular;
        // Down-arcs: the contours through the lower edges, before the update
        // (a regular vertex's lower edges are one run: one contour).
        down.clear();
        for &(e, w) in &incident {
            if rank[w.idx()] < r && (!regular || down.is_empty()) {
                let root = forest.lc.find_root(e);
                let a = label[root as usize];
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
        // Junctions that die at v, then those born at v.
        for h in mesh.outgoing(v) {
            let fi = h.0 as usize / 3;
            let s = sorted_corners(&faces[fi], rank);
            let pos = (0..3).find(|&k| faces[fi][s[k]] == v.0).unwrap_or(0);
            if pos == 1 {
                forest.remove_dying(2 * fi)?;
            } else if pos == 2 {
                // Joins two dying edges: left in the dead part of the forest.
                forest.in_forest[2 * fi + 1] = false;
            }
        }
        forest.last_root = None;
        for h in mesh.outgoing(v) {
            let fi = h.0 as usize / 3;
            let s = sorted_corners(&faces[fi], rank);
            let pos = (0..3).find(|&k| faces[fi][s[k]] == v.0).unwrap_or(2);
            if pos <= 1 {
                forest.insert(2 * fi + pos)?;
            }
        }
        // Up-arcs: the contours through the upper edges, after the update.
        ups.clear();
        if regular && let Some(r) = forest.last_root {
            // Free links after the last full insertion keep its root.
            ups.push((r, v));
        }
        for &(e, w) in &incident {
            if rank[w.idx()] > r && (!regular || ups.is_empty()) {
                let root = forest.lc.find_root(e);
                if !ups.iter().any(|&(x, _)| x == root) {
                    ups.push((root, w));
                }
            }
        }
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
        if c.kind == CriticalKind::Regular {
            let a = down[0];
            label[ups[0].0 as usize] = a;
            arcs[a as usize].vertices.push(o(v));
            vertex_arc[o(v).idx()] = Place::Arc(ArcId(a));
            continue;
        }
        let node = NodeId(nodes.len() as u32);
        nodes.push(Node {
            vertex: o(v),
            kind: match c.kind {
                CriticalKind::Minimum => NodeKind::Minimum,
                CriticalKind::Maximum => NodeKind::Maximum,
                _ => NodeKind::Saddle,
            },
            multiplicity: c.multiplicity(),
            value: f.value(o(v)),
            component: mesh.component_of(v) as u32,
        });
        if o(v) == v {
            vertex_arc[v.idx()] = Place::Node(node);
        }
        for &a in &down {
            arcs[a as usize].to = node;
        }
        for &(root, w) in &ups {
            label[root as usize] = arcs.len() as u32;
            arcs.push(Arc {
                from: node,
                to: NodeId(NIL),
                vertices: Vec::new(),
                seed: [o(v), o(w)],
            });
        }
    }
    if let Some(a) = arcs.iter().position(|a| a.to.0 == NIL) {
        return Err(ReebError::internal(format!(
            "arc {a} from {} never ends",
            nodes[arcs[a].from.idx()].vertex
        )));
    }
    let working_bytes = forest.lc.bytes()
        + forest.in_forest.capacity()
        + label.capacity() * 4
        + std::mem::size_of_val(crit)
        + vertex_arc.capacity() * std::mem::size_of::<Place>()
        + arcs
            .iter()
            .map(|a| a.vertices.capacity() * 4 + std::mem::size_of::<Arc>())
            .sum::<usize>()
        + nodes.capacity() * std::mem::size_of::<Node>();
    Ok((
        ReebGraph {
            nodes,
            arcs,
            vertex_arc,
            components: mesh.components().len(),
        },
        SweepStats { working_bytes },
    ))
}
