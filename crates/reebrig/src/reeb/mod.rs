//! The augmented Reeb graph of a scalar field on a manifold mesh (seed 2.1,
//! 2.2; DESIGN "Reeb graph").
//!
//! **What.** From a [`ManifoldMesh`] and a [`ScalarField`] on its vertices,
//! [`reeb_graph`] computes the Reeb graph of the piecewise-linear
//! interpolant: nodes are the critical vertices (minima, maxima, saddles
//! with their multiplicity, [`crate::field::critical`]), arcs are the
//! families of contours (connected components of level sets) between them.
//! It is exact for any genus and with boundaries, and holds one graph per
//! connected component of the mesh. The *augmentation* says, for every
//! vertex, the node it is or the arc it lies on ([`ReebGraph::vertex_arc`]),
//! and each arc lists its vertices sorted by the total order. The contour
//! query ([`contour()`]) is built on it.
//!
//! **Place in the pipeline.** `mesh -> field -> reeb -> simplify -> embed`.
//!
//! **Method.** A sweep over the vertices in increasing total order (value,
//! then vertex id) that keeps the level set at the current level as a
//! dynamic graph: its nodes are the *crossing edges* (mesh edges with one
//! end below and one above the level), and each triangle that crosses the
//! level joins its two crossing edges. A mesh edge `(a, b)` (rank `a` <
//! rank `b`) is alive while the level is between the ranks of `a` and `b`;
//! the junction a triangle `(a, b, c)` (sorted) makes is `ab-ac` while the
//! level is between `a` and `b`, then `ac-bc` until `c`. Every element's
//! deletion time is known when it is inserted, so connectivity is
//! *offline dynamic connectivity* (Parsa 2012, "A deterministic O(m log m)
//! time algorithm for the Reeb graph"): a link-cut tree keeps a maximum
//! spanning forest keyed by deletion time. With that key a tree edge that
//! is deleted never has a replacement, so trees are exactly the contours;
//! each insertion or deletion is O(log n) amortized, hence O(n log n) in the
//! worst case whatever the genus. The arc id of a contour is stored at the
//! root of its tree (roots of trees untouched by a vertex do not move). At
//! vertex `v` the contours through its lower edges are its down-arcs, those
//! through its upper edges, after the update, its up-arcs; a regular vertex
//! continues its arc. Work per vertex: one find-root per side for a regular
//! vertex, junctions to a never-linked edge are linked without a test, and
//! the dying part of the forest is cut off at its two ends and left.
//!
//! **Multiple saddles.** An interior saddle of multiplicity `m >= 2` can
//! split a contour and merge the pieces again at the same point, which
//! would pinch a loop of the surface. Such vertices are first *unfolded*
//! (split into `m` simple saddles at the same position, infinitesimally
//! apart in the order: the effect of a generic perturbation); the graph then
//! has `m` saddle nodes of multiplicity 1 on that vertex, consecutive in
//! node order and joined by arcs that contain no vertex and span no level.
//! Boundary saddles keep their multiplicity.
//!
//! **The contour-tree path.** On a component that is closed of genus 0
//! (Euler characteristic 2) the graph is a tree and [`reeb_graph`] takes
//! the faster route of Carr, Snoeyink and Axen 2003 ("Computing contour
//! trees in all dimensions", module `tree`): join and split trees by
//! union-find, merged by peeling leaves, O(n alpha(n)) after the sort, in
//! rank space (vertex `r` is the `r`-th in the order) so that the passes
//! read memory in order. Multiple saddles are unfolded exactly as for the
//! sweep, but the unfolded mesh is never built (its rings come from the
//! unfolded faces). It returns the very graph the sweep returns, numbering
//! included (nodes, arcs, seeds, augmentation; tested on icospheres and
//! creatures under random, height and harmonic fields):
//! the up-arcs of a vertex are the superlevel components of its upper
//! neighbours, ordered by their first neighbour around the vertex as the
//! sweep orders them. The other components (genus > 0, boundaries) take
//! the sweep; with both kinds in one mesh the two graphs are merged into
//! the sweep's numbering (nodes by the order of their vertices, arcs by
//! their lower node). [`reeb_graph_general`] forces the sweep everywhere.
//!
//! Why not the contour-splicing sweep of Cole-McLaughlin et al. 2003 (the
//! seed's reference)? It has the same bound but needs the contours as
//! oriented cyclic sequences in balanced trees and case analysis for
//! boundaries (open contours) and for multiple saddles; the dynamic
//! connectivity formulation needs no geometry and no orientation at all,
//! and boundaries are free (a contour ending on the boundary is just a path
//! in the dynamic graph). The test-only module `reference` is the slow
//! brute-force check (level-set components by union-find per interval
//! between consecutive critical values).
//!
//! **Conventions.** Ranks are [`ScalarField::rank`]: the order is total, so
//! every level strictly between two consecutive ranks is regular and every
//! vertex has a distinct level. Node ids ([`NodeId`]) index
//! [`ReebGraph::nodes`], which is sorted by the total order of the node
//! vertices (the nodes of an unfolded saddle are consecutive; the
//! vertex's [`Place`] is the first). Arc ids ([`ArcId`]) index [`ReebGraph::arcs`] in creation
//! order: by the rank of their lower node, then by the order their first
//! upper edge appears around that node. `component` is the index into
//! [`ManifoldMesh::components`].
//!
//! **Checks.** Every graph is checked ([`ReebGraph::check`]): Banchoff's
//! sum of indices equals V - E + F per component; the number of independent
//! loops equals the genus on every closed component, and lies between 0 and
//! the first Betti number `2g + b - 1` on a component with `b > 0` boundary
//! loops. A failure is [`ReebError::Internal`] ("this is a bug"), never a
//! wrong graph handed on.
//!
//! **Errors.** [`ReebError::FieldLength`] when the field does not have one
//! value per vertex.
//!
//! ```
//! use reebrig::{field::ScalarField, reeb::reeb_graph, shapes::torus};
//! let m = torus(1.0, 0.3, 24, 12);
//! // Height along x: a torus standing on its rim has 1 min, 2 saddles, 1 max.
//! let f = ScalarField::new(m.positions().iter().map(|p| p[0] + 0.01 * p[2]).collect()).unwrap();
//! let g = reeb_graph(&m, &f).unwrap();
//! assert_eq!(g.nodes.len(), 4);
//! assert_eq!(g.loops(), 1);
//! ```
//!
//! **Costs.** O(n log n) time. Measured (bench `reeb_cpu`, one core, CPU
//! time, sorting included, icospheres 40k to 2.6M vertices): the
//! contour-tree path runs 1.5M-3.5M vertices per second under height
//! fields and 0.74M-2.2M under random fields (full of multiple saddles;
//! cache misses make time per vertex grow 2-3x from 40k to 2.6M), with
//! 94 bytes per vertex of working memory (202 with unfolded saddles). The
//! general sweep (tori, and icospheres forced): 150k-300k vertices per
//! second under height fields, 100k-230k under random fields, 10-13x
//! slower than the tree path; the link-cut tree's splaying is 75 % of its
//! instructions; 226 bytes per vertex (about 410 with the unfolded mesh).

pub mod contour;
mod lct;
#[cfg(test)]
pub(crate) mod reference;
mod sweep;
#[cfg(test)]
mod tests;
mod tree;
mod unfold;

pub use contour::{Contour, ContourError, contour};

use crate::field::ScalarField;
use crate::field::critical::{self, Critical};
use crate::mesh::{ManifoldMesh, VertexId};

/// Index of a node in [`ReebGraph::nodes`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
pub struct NodeId(pub u32);

/// Index of an arc in [`ReebGraph::arcs`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
pub struct ArcId(pub u32);

impl NodeId {
    /// The index as a `usize`.
    #[inline]
    pub fn idx(self) -> usize {
        self.0 as usize
    }
}

impl ArcId {
    /// The index as a `usize`.
    #[inline]
    pub fn idx(self) -> usize {
        self.0 as usize
    }
}

/// What a node is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum NodeKind {
    /// A contour is born (no lower neighbour).
    Minimum,
    /// A contour dies (no upper neighbour).
    Maximum,
    /// Contours merge, split or change (several runs of lower and upper
    /// neighbours; on the boundary, anything but one run of each).
    Saddle,
}

/// A node: a critical vertex.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Node {
    /// The critical vertex.
    pub vertex: VertexId,
    /// Its kind.
    pub kind: NodeKind,
    /// Saddle multiplicity ([`Critical::multiplicity`]); 0 for extrema.
    pub multiplicity: u32,
    /// The field value at the vertex.
    pub value: f64,
    /// The mesh component (index into [`ManifoldMesh::components`]).
    pub component: u32,
}

impl Node {
    /// The node of critical vertex `vertex` classified `c` (not regular).
    pub(crate) fn critical(vertex: VertexId, c: &Critical, value: f64, component: u32) -> Node {
        Node {
            vertex,
            kind: match c.kind {
                critical::CriticalKind::Minimum => NodeKind::Minimum,
                critical::CriticalKind::Maximum => NodeKind::Maximum,
                _ => NodeKind::Saddle,
            },
            multiplicity: c.multiplicity(),
            value,
            component,
        }
    }
}

/// An arc: the contours between two nodes.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Arc {
    /// The lower node.
    pub from: NodeId,
    /// The upper node (higher in the total order than `from`).
    pub to: NodeId,
    /// The regular vertices the arc's contours sweep, increasing in the total
    /// order. May be empty (two critical points next to each other).
    pub vertices: Vec<VertexId>,
    /// A mesh edge `[from vertex, upper neighbour]` of the lower node's star
    /// whose contour, just above the lower node, is this arc's: where the
    /// contour query starts when no vertex of the arc is below the level.
    pub seed: [VertexId; 2],
}

/// Where a vertex lies in the graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[non_exhaustive]
pub enum Place {
    /// The vertex is this node (a critical vertex).
    Node(NodeId),
    /// The vertex is a regular vertex of this arc.
    Arc(ArcId),
}

/// The augmented Reeb graph of a field on a mesh, all components together.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ReebGraph {
    /// The nodes, increasing in the total order of their vertices.
    pub nodes: Vec<Node>,
    /// The arcs, each from its lower to its upper node.
    pub arcs: Vec<Arc>,
    /// Per vertex (#V): the node it is, or the arc it lies on.
    pub vertex_arc: Vec<Place>,
    /// Number of connected components (of the mesh, and of the graph).
    pub components: usize,
}

/// Why a Reeb graph could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ReebError {
    /// The field does not have one value per vertex. Fix: compute the field
    /// on this mesh.
    #[error("the field has {got} values but the mesh has {expected} vertices")]
    FieldLength {
        /// Vertices of the mesh.
        expected: usize,
        /// Values of the field.
        got: usize,
    },
    /// A consistency check failed: the graph would be wrong.
    #[error("internal error in the Reeb graph: {message}; this is a bug, please report it")]
    Internal {
        /// What was inconsistent.
        message: String,
    },
}

impl ReebError {
    pub(crate) fn internal(message: impl Into<String>) -> Self {
        ReebError::Internal {
            message: message.into(),
        }
    }
}

/// Working memory of one sweep.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SweepStats {
    /// Bytes held by the sweep's own arrays at their peak (the dynamic
    /// forest, labels, classification, output), besides mesh and field.
    pub working_bytes: usize,
}

/// The augmented Reeb graph of `f` on `mesh`, checked.
///
/// # Errors
/// [`ReebError::FieldLength`] when `f` has not one value per vertex;
/// [`ReebError::Internal`] when a consistency check fails (a bug).
pub fn reeb_graph(mesh: &ManifoldMesh, f: &ScalarField) -> Result<ReebGraph, ReebError> {
    reeb_graph_with_stats(mesh, f).map(|(g, _)| g)
}

/// Like [`reeb_graph`], also returning the sweep's memory use.
///
/// # Errors
/// As [`reeb_graph`].
pub fn reeb_graph_with_stats(
    mesh: &ManifoldMesh,
    f: &ScalarField,
) -> Result<(ReebGraph, SweepStats), ReebError> {
    reeb_graph_by(mesh, f, Path::Auto)
}

/// Like [`reeb_graph_with_stats`], always with the general sweep (dynamic
/// connectivity), even where the contour-tree path applies: the same graph,
/// slower; for benchmarks and comparisons.
///
/// # Errors
/// As [`reeb_graph`].
pub fn reeb_graph_general(
    mesh: &ManifoldMesh,
    f: &ScalarField,
) -> Result<(ReebGraph, SweepStats), ReebError> {
    reeb_graph_by(mesh, f, Path::General)
}

/// Which algorithm builds the graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Path {
    /// The contour tree where every component is closed of genus 0, the
    /// sweep otherwise.
    Auto,
    /// Always the sweep with dynamic connectivity.
    General,
}

/// [`reeb_graph_with_stats`] with the algorithm chosen by `path`.
pub(crate) fn reeb_graph_by(
    mesh: &ManifoldMesh,
    f: &ScalarField,
    path: Path,
) -> Result<(ReebGraph, SweepStats), ReebError> {
    if f.len() != mesh.num_vertices() {
        return Err(ReebError::FieldLength {
            expected: mesh.num_vertices(),
            got: f.len(),
        });
    }
    // Per component: its graph is a tree (closed, genus 0).
    let is_tree: Vec<bool> = mesh
        .components()
        .iter()
        .map(|c| path == Path::Auto && c.is_closed() && c.genus == 0)
        .collect();
    let (all, any) = (is_tree.iter().all(|&t| t), is_tree.iter().any(|&t| t));
    let crit = critical::classify_all(mesh, f);
    // The contour tree of the tree components.
    let tree_part = if any {
        let u = unfold::unfold_faces(mesh, f, &crit);
        let keep = (!all).then_some(is_tree.as_slice());
        let (g, mut stats) = tree::contour_tree(mesh, f, u.as_ref(), keep)?;
        if let Some(u) = &u {
            stats.working_bytes += u.faces.capacity() * 12 + u.origin.capacity() * 8;
        }
        if all {
            g.check(mesh, &crit)?;
            return Ok((g, stats));
        }
        Some((g, stats))
    } else {
        None
    };
    // The sweep of the others.
    let skip = any.then_some(is_tree.as_slice());
    let (g, stats) = match unfold::unfold(mesh, f, &crit) {
        None => {
            let (g, stats) = sweep::sweep(mesh, f, &crit, None, f, skip)?;
            if skip.is_none() {
                g.check(mesh, &crit)?;
            }
            (g, stats)
        }
        Some(u) => {
            let u = u.map_err(|e| ReebError::internal(format!("unfolding saddles: {e}")))?;
            let crit_u = critical::classify_all(&u.mesh, &u.order);
            let (g, mut stats) =
                sweep::sweep(&u.mesh, &u.order, &crit_u, Some(&u.origin), f, skip)?;
            if skip.is_none() {
                g.check(&u.mesh, &crit_u)?;
            }
            stats.working_bytes += u.mesh.num_faces() * 40 + u.mesh.num_vertices() * 60;
            (g, stats)
        }
    };
    match tree_part {
        None => Ok((g, stats)),
        Some((t, t_stats)) => {
            let merged = merge(mesh, f, t, g, &is_tree);
            merged.check(mesh, &crit)?;
            Ok((
                merged,
                SweepStats {
                    working_bytes: t_stats.working_bytes + stats.working_bytes,
                },
            ))
        }
    }
}

/// Merges the graph `a` of the components with `in_a` and the graph `b` of
/// the others into the numbering one sweep over all of them gives: nodes
/// by the order of their vertices (the nodes of an unfolded saddle stay
/// consecutive), arcs by their lower node, in each graph's order.
fn merge(
    mesh: &ManifoldMesh,
    f: &ScalarField,
    a: ReebGraph,
    b: ReebGraph,
    in_a: &[bool],
) -> ReebGraph {
    let rank = f.ranks();
    // New node ids, by a two-way merge on the rank of the node vertex.
    let (na, nb) = (a.nodes.len(), b.nodes.len());
    let mut new_a = vec![0u32; na];
    let mut new_b = vec![0u32; nb];
    let mut nodes = Vec::with_capacity(na + nb);
    let (mut i, mut j) = (0, 0);
    while i < na || j < nb {
        let take_a =
            j == nb || (i < na && rank[a.nodes[i].vertex.idx()] < rank[b.nodes[j].vertex.idx()]);
        if take_a {
            new_a[i] = nodes.len() as u32;
            nodes.push(a.nodes[i]);
            i += 1;
        } else {
            new_b[j] = nodes.len() as u32;
            nodes.push(b.nodes[j]);
            j += 1;
        }
    }
    // Arcs: each graph's arcs are already by lower node; merge on it.
    let renumber = |arc: Arc, map: &[u32]| Arc {
        from: NodeId(map[arc.from.idx()]),
        to: NodeId(map[arc.to.idx()]),
        ..arc
    };
    let (ma, mb) = (a.arcs.len(), b.arcs.len());
    let mut arc_a = vec![0u32; ma];
    let mut arc_b = vec![0u32; mb];
    let mut arcs = Vec::with_capacity(ma + mb);
    let mut ia = a
        .arcs
        .into_iter()
        .map(|x| renumber(x, &new_a))
        .enumerate()
        .peekable();
    let mut ib = b
        .arcs
        .into_iter()
        .map(|x| renumber(x, &new_b))
        .enumerate()
        .peekable();
    loop {
        let take_a = match (ia.peek(), ib.peek()) {
            (Some((_, x)), Some((_, y))) => x.from < y.from,
            (Some(_), None) => true,
            (None, Some(_)) => false,
            (None, None) => break,
        };
        let (k, arc, map) = if take_a {
            let (k, arc) = ia.next().expect("peeked");
            (k, arc, &mut arc_a)
        } else {
            let (k, arc) = ib.next().expect("peeked");
            (k, arc, &mut arc_b)
        };
        map[k] = arcs.len() as u32;
        arcs.push(arc);
    }
    let vertex_arc = (0..mesh.num_vertices())
        .map(|v| {
            let (p, nodes, arcs) = if in_a[mesh.component_of(VertexId(v as u32))] {
                (a.vertex_arc[v], &new_a, &arc_a)
            } else {
                (b.vertex_arc[v], &new_b, &arc_b)
            };
            let id = |map: &[u32], k: usize| map.get(k).copied().unwrap_or(u32::MAX);
            match p {
                Place::Node(n) => Place::Node(NodeId(id(nodes, n.idx()))),
                Place::Arc(x) => Place::Arc(ArcId(id(arcs, x.idx()))),
            }
        })
        .collect();
    ReebGraph {
        nodes,
        arcs,
        vertex_arc,
        components: mesh.components().len(),
    }
}

impl ReebGraph {
    /// Bytes held by the graph itself: the places, the arcs with their
    /// vertex lists, the nodes (capacities, as allocated).
    pub(crate) fn output_bytes(&self) -> usize {
        self.vertex_arc.capacity() * std::mem::size_of::<Place>()
            + self
                .arcs
                .iter()
                .map(|a| a.vertices.capacity() * 4 + std::mem::size_of::<Arc>())
                .sum::<usize>()
            + self.nodes.capacity() * std::mem::size_of::<Node>()
    }

    /// The node with this id.
    pub fn node(&self, n: NodeId) -> &Node {
        &self.nodes[n.idx()]
    }
    /// The arc with this id.
    pub fn arc(&self, a: ArcId) -> &Arc {
        &self.arcs[a.idx()]
    }
    /// Where vertex `v` lies.
    pub fn place(&self, v: VertexId) -> Place {
        self.vertex_arc[v.idx()]
    }

    /// Per node: `[down-degree, up-degree]` (arcs ending at it from below,
    /// arcs leaving it upwards). #nodes.
    pub fn degrees(&self) -> Vec<[u32; 2]> {
        let mut d = vec![[0u32; 2]; self.nodes.len()];
        for a in &self.arcs {
            d[a.to.idx()][0] += 1;
            d[a.from.idx()][1] += 1;
        }
        d
    }

    /// Number of arcs incident to node `n` (loops counted twice; there are
    /// none: arcs always rise).
    pub fn degree(&self, n: NodeId) -> u32 {
        self.arcs
            .iter()
            .map(|a| u32::from(a.from == n) + u32::from(a.to == n))
            .sum()
    }

    /// Independent cycles of the graph: arcs - nodes + connected components.
    pub fn loops(&self) -> i64 {
        self.arcs.len() as i64 - self.nodes.len() as i64 + self.graph_components() as i64
    }

    /// Per mesh component: arcs - nodes + 1 of its graph (its loops).
    /// #components.
    pub fn component_loops(&self) -> Vec<i64> {
        let mut l = vec![1i64; self.components];
        for n in &self.nodes {
            l[n.component as usize] -= 1;
        }
        for a in &self.arcs {
            l[self.nodes[a.from.idx()].component as usize] += 1;
        }
        l
    }

    /// Connected components of the graph itself, by union-find over arcs.
    pub fn graph_components(&self) -> usize {
        let mut uf = crate::union_find::UnionFind::new(self.nodes.len());
        let joins = self
            .arcs
            .iter()
            .filter(|a| uf.union(a.from.0, a.to.0))
            .count();
        self.nodes.len() - joins
    }

    /// The cheap checks run on every graph (module doc, "Checks"), with the
    /// classification `critical` of every vertex (#V).
    ///
    /// # Errors
    /// [`ReebError::Internal`] naming the check and component that failed.
    pub fn check(&self, mesh: &ManifoldMesh, critical: &[Critical]) -> Result<(), ReebError> {
        let comps = mesh.components();
        if self.components != comps.len() || self.graph_components() != comps.len() {
            return Err(ReebError::internal(format!(
                "the graph has {} components but the mesh has {}",
                self.graph_components(),
                comps.len()
            )));
        }
        let mut euler = vec![0i64; comps.len()];
        for (v, c) in critical.iter().enumerate() {
            euler[mesh.component_of(VertexId(v as u32))] += c.index();
        }
        let loops = self.component_loops();
        for (i, c) in comps.iter().enumerate() {
            if euler[i] != c.euler_characteristic {
                return Err(ReebError::internal(format!(
                    "component {i}: Banchoff's sum of indices is {} but V - E + F is {}",
                    euler[i], c.euler_characteristic
                )));
            }
            let ok = if c.is_closed() {
                loops[i] == c.genus
            } else {
                loops[i] >= 0 && loops[i] < 2 * c.genus + c.boundary_loops as i64
            };
            if !ok {
                return Err(ReebError::internal(format!(
                    "component {i}: the graph has {} loops for genus {} with {} boundary loops",
                    loops[i], c.genus, c.boundary_loops
                )));
            }
        }
        for a in &self.arcs {
            let (lo, hi) = (self.node(a.from).vertex, self.node(a.to).vertex);
            if !(a.from < a.to && self.node(a.from).component == self.node(a.to).component) {
                return Err(ReebError::internal(format!(
                    "arc from {lo} to {hi} does not rise within one component"
                )));
            }
        }
        Ok(())
    }
}
