//! Simplification of a contour graph (seed chapter 3): alpha filtering of
//! extremum-saddle arcs, beta contraction of saddle-saddle arcs, levels of
//! detail.
//!
//! Input: a [`Graph`] (nodes with their field value, arcs from the lower to
//! the higher node), as built from the Reeb graph. Output: a
//! [`Simplified`] graph whose every arc is a chain of original arcs and which
//! says, for every original arc, where it went ([`Fate`]); the skinning and
//! embedding stages follow that map back to the mesh.
//!
//! ## Method
//! - Weight of an arc (seed 3.2): `|f(a) - f(b)|`, normalized by the range of
//!   f over the graph, so `0 <= weight <= 1`.
//! - Alpha (seed 3.3.1, Algorithm 1): extremum-saddle arcs of normalized
//!   weight `<= alpha` are removed in increasing weight from a priority queue
//!   updated as arcs merge: when a saddle is left with one arc below and one
//!   above it becomes regular and its two arcs merge into one, which may be a
//!   new extremum-saddle arc, queued if light enough. Only a branch that
//!   hangs on the same side as the extremum is removed (a minimum below a
//!   join saddle, a maximum above a split saddle), as in persistence
//!   simplification: removing it leaves the rest of the graph a valid contour
//!   graph. Sorting matters (figure 3.1): removing in file order can erase
//!   long branches (see the tests).
//! - Automatic alpha ([`auto_alpha`], figure 3.2): the noise branches are
//!   much lighter than the real ones; alpha is set just above the light group
//!   when the weight spectrum has a clear gap, else 0 (nothing removed).
//! - Beta (seed 3.3.2): saddle-saddle arcs of weight `<= beta` are
//!   contracted in increasing weight, so that two nearby simple saddles of a
//!   symmetric model become one saddle of higher multiplicity (figures
//!   3.3 - 3.5). An arc is never contracted when it would close a loop on
//!   itself (another arc joins the same two nodes): loops of the graph are
//!   the genus of the surface and are kept.
//! - Spatial beta (beyond the seed, [`simplify_with`]): a saddle-saddle
//!   arc is also contracted when it is short in space, its length over
//!   the radius of its contours (a query the caller gives: the pipeline
//!   measures the curve of contour centroids and the contours' perimeters)
//!   at most `spatial_beta`. Two forks closer to each other than the body
//!   between them is thick are one junction, whatever their field values:
//!   a field-only beta splits or merges such forks on near-ties (the same
//!   shape through a volumetric proxy, or posed, forked differently),
//!   a contour-radius scale does not depend on how the field is spread.
//!   Both rules share one queue: the arc whose `weight / beta` or
//!   `shortness / spatial_beta` is smallest goes first.
//!
//! ## Files
//! `graph` (the input [`Graph`] and arc weights), `alpha` (Algorithm 1 and
//! [`auto_alpha`]), `beta` (field and spatial contraction), `work` (the
//! mutable graph of chains both edit, and its conversion into a
//! [`Simplified`] graph). Place in the pipeline: after
//! [`reeb`](crate::reeb), before [`embed`](crate::embed).
//!
//! ## Knobs
//! | option | default | raise it to | lower it to |
//! |---|---|---|---|
//! | `alpha` | auto | drop more small branches (ears, fingers: levels of detail, figure 3.7) | keep every feature |
//! | `beta` | 0 | merge saddles of symmetric parts into one | keep every saddle apart |
//! | `spatial_beta` | 0 (1 in the pipeline) | merge forks further apart in space (in contour radii) | keep forks apart that are close in space |
//!
//! Cost: O(A log A) for A arcs.
//!
//! ```
//! use reebrig::simplify::{Graph, SimplifyOptions, simplify};
//! // A minimum (0), a saddle (1) where a light noise minimum (2) joins,
//! // and a maximum (3).
//! let g = Graph::new(vec![0.0, 0.5, 0.45, 1.0], vec![(0, 1), (2, 1), (1, 3)]).unwrap();
//! let s = simplify(&g, &SimplifyOptions { alpha: Some(0.1), beta: 0.0, ..SimplifyOptions::default() });
//! assert_eq!(s.arcs.len(), 1); // one arc, minimum to maximum
//! assert_eq!(s.arcs[0].chain, vec![0, 2]);
//! ```

mod alpha;
mod beta;
mod graph;
#[cfg(test)]
mod tests;
mod work;

use crate::union_find::UnionFind;
pub use alpha::auto_alpha;
pub use graph::{Graph, GraphError};
use work::{Work, finish};

/// Options of [`simplify`].
#[derive(Clone, Debug, PartialEq)]
pub struct SimplifyOptions {
    /// Remove extremum-saddle arcs of normalized weight `<= alpha`; `None`
    /// chooses it with [`auto_alpha`]. Default: `None` (automatic).
    pub alpha: Option<f64>,
    /// Contract saddle-saddle arcs of normalized weight `<= beta`.
    /// Default: 0 (contract nothing).
    pub beta: f64,
    /// Original nodes whose branch alpha never removes (the feature points
    /// of a harmonic field: the limbs the user asked for). Default: empty.
    pub keep: Vec<usize>,
    /// Also contract a saddle-saddle arc whose spatial shortness (its
    /// length in space over the radius of its contours, given by the
    /// `shortness` query of [`simplify_with`]) is `<= spatial_beta`: two
    /// forks closer to each other than the body between them is thick
    /// are one junction. Ignored by [`simplify`], which has no geometry.
    /// Default: 0 (off).
    pub spatial_beta: f64,
}

impl Default for SimplifyOptions {
    fn default() -> Self {
        SimplifyOptions {
            alpha: None,
            beta: 0.0,
            keep: Vec::new(),
            spatial_beta: 0.0,
        }
    }
}

/// Where an original arc went.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "kind", content = "index")]
#[non_exhaustive]
pub enum Fate {
    /// Part of the chain of this simplified arc.
    Arc(usize),
    /// Removed by alpha; its region now belongs to this simplified arc
    /// (the arc that runs through the saddle it hung from).
    AbsorbedByArc(usize),
    /// Removed by alpha; its region belongs to this simplified node (the
    /// saddle it hung from, still a saddle).
    AbsorbedByNode(usize),
    /// Contracted by beta into this simplified node.
    Contracted(usize),
}

/// A node of the simplified graph.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SimpleNode {
    /// Original nodes merged here (several after beta contraction), sorted.
    pub members: Vec<usize>,
    /// Field value: the mean of the members' values.
    pub value: f64,
}

/// An arc of the simplified graph, from its lower to its upper node.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SimpleArc {
    /// Lower node (index into [`Simplified::nodes`]).
    pub from: usize,
    /// Upper node.
    pub to: usize,
    /// Original arcs, from the lower end to the upper end.
    pub chain: Vec<usize>,
    /// Normalized weight (value difference over the original range).
    pub weight: f64,
}

/// One alpha removal, in the order it happened.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Removal {
    /// Original arcs of the removed branch.
    pub chain: Vec<usize>,
    /// Its normalized weight when removed.
    pub weight: f64,
}

/// The result of [`simplify`].
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Simplified {
    /// Nodes, ordered by their smallest original member.
    pub nodes: Vec<SimpleNode>,
    /// Arcs, ordered by their first original arc.
    pub arcs: Vec<SimpleArc>,
    /// Per original arc, where it went, #A.
    pub fate: Vec<Fate>,
    /// Per original node, the simplified node it became, if it survived
    /// (nodes that became regular, and removed extrema, have `None`), #N.
    pub node_of: Vec<Option<usize>>,
    /// The alpha used.
    pub alpha: f64,
    /// The removals, in order (levels of detail replay them).
    pub removals: Vec<Removal>,
}

impl Simplified {
    /// Number of arcs at each node, #nodes.
    pub fn degrees(&self) -> Vec<usize> {
        let mut d = vec![0; self.nodes.len()];
        for a in &self.arcs {
            d[a.from] += 1;
            d[a.to] += 1;
        }
        d
    }
    /// Independent loops: arcs - nodes + connected components.
    pub fn loops(&self) -> usize {
        let mut uf = UnionFind::new(self.nodes.len());
        let mut comps = self.nodes.len();
        for a in &self.arcs {
            if uf.union(a.from as u32, a.to as u32) {
                comps -= 1;
            }
        }
        self.arcs.len() + comps - self.nodes.len()
    }
}

/// The spatial shortness of a chain of original arcs (from its lower to
/// its upper end): its length in space over the radius of its contours,
/// `None` when it cannot be measured (it is then never contracted for
/// being short).
pub type Shortness<'a> = &'a dyn Fn(&[usize]) -> Option<f64>;

/// Simplifies a contour graph: alpha filtering, then beta contraction.
pub fn simplify(g: &Graph, opts: &SimplifyOptions) -> Simplified {
    simplify_with(g, opts, None)
}

/// [`simplify`] with a geometric query: beta contraction also contracts
/// the saddle-saddle arcs whose `shortness` is at most
/// [`SimplifyOptions::spatial_beta`]. Arcs are contracted one at a time,
/// the closest first, closeness being the smaller of `weight / beta` and
/// `shortness / spatial_beta`.
pub fn simplify_with(
    g: &Graph,
    opts: &SimplifyOptions,
    shortness: Option<Shortness<'_>>,
) -> Simplified {
    let alpha = opts.alpha.unwrap_or_else(|| auto_alpha(g));
    let mut w = Work::new(g);
    for &n in &opts.keep {
        if n < w.keep.len() {
            w.keep[n] = true;
        }
    }
    let removals = w.alpha(alpha, true);
    w.beta(opts.beta, opts.spatial_beta, shortness);
    finish(w, alpha, removals)
}

/// Levels of detail (figure 3.7): the graph simplified at each alpha.
pub fn levels_of_detail(g: &Graph, alphas: &[f64], beta: f64) -> Vec<Simplified> {
    alphas
        .iter()
        .map(|&a| {
            simplify(
                g,
                &SimplifyOptions {
                    alpha: Some(a),
                    beta,
                    ..SimplifyOptions::default()
                },
            )
        })
        .collect()
}

/// Alpha filtering without sorting (figure 3.1, top): arcs in index order.
/// Shown only to test why sorting matters; do not use.
#[doc(hidden)]
pub fn simplify_unsorted(g: &Graph, alpha: f64) -> Simplified {
    let mut w = Work::new(g);
    let removals = w.alpha(alpha, false);
    finish(w, alpha, removals)
}

/// [`simplify`] with the given alpha and beta and no other option.
#[cfg(test)]
pub(crate) fn simplify_ab(g: &Graph, alpha: f64, beta: f64) -> Simplified {
    simplify(
        g,
        &SimplifyOptions {
            alpha: Some(alpha),
            beta,
            ..SimplifyOptions::default()
        },
    )
}
