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

use std::cmp::Ordering;
use std::collections::{BTreeMap, BinaryHeap};

/// Why a graph could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GraphError {
    /// An arc names a node that does not exist.
    #[error("arc {arc} refers to node {node}, but the graph has {nodes} nodes")]
    NodeOutOfRange {
        /// The arc.
        arc: usize,
        /// The node index it holds.
        node: usize,
        /// Number of nodes.
        nodes: usize,
    },
    /// An arc does not go from a lower to a higher node.
    #[error("arc {arc} does not go from a lower to a higher node")]
    NotIncreasing {
        /// The arc.
        arc: usize,
    },
    /// A node value is not finite.
    #[error("node {node} has a non-finite value")]
    NonFinite {
        /// The node.
        node: usize,
    },
}

/// A contour graph: node values and arcs from lower to higher node.
/// Node order is the total order of the field (value, then index).
#[derive(Clone, Debug, PartialEq)]
pub struct Graph {
    values: Vec<f64>,
    arcs: Vec<(usize, usize)>,
}

impl Graph {
    /// Builds a graph from node values (#N) and arcs `(lower, upper)` (#A).
    ///
    /// # Errors
    /// [`GraphError`] naming the arc or node at fault.
    pub fn new(values: Vec<f64>, arcs: Vec<(usize, usize)>) -> Result<Self, GraphError> {
        if let Some(n) = values.iter().position(|v| !v.is_finite()) {
            return Err(GraphError::NonFinite { node: n });
        }
        for (i, &(a, b)) in arcs.iter().enumerate() {
            for n in [a, b] {
                if n >= values.len() {
                    return Err(GraphError::NodeOutOfRange {
                        arc: i,
                        node: n,
                        nodes: values.len(),
                    });
                }
            }
            if !node_less(&values, a, b) {
                return Err(GraphError::NotIncreasing { arc: i });
            }
        }
        Ok(Graph { values, arcs })
    }
    /// Node values, #N.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    /// Arcs `(lower, upper)`, #A.
    pub fn arcs(&self) -> &[(usize, usize)] {
        &self.arcs
    }
    /// Range of the values (max - min), 0 for an empty graph.
    pub fn range(&self) -> f64 {
        let lo = self.values.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = self
            .values
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        if hi > lo { hi - lo } else { 0.0 }
    }
    /// Normalized weight of each original arc (seed 3.2), #A.
    pub fn weights(&self) -> Vec<f64> {
        let r = self.range();
        self.arcs
            .iter()
            .map(|&(a, b)| normalized(&self.values, a, b, r))
            .collect()
    }
}

fn node_less(values: &[f64], a: usize, b: usize) -> bool {
    match values[a].total_cmp(&values[b]) {
        Ordering::Less => true,
        Ordering::Greater => false,
        Ordering::Equal => a < b,
    }
}

fn normalized(values: &[f64], a: usize, b: usize, range: f64) -> f64 {
    if range > 0.0 {
        (values[a] - values[b]).abs() / range
    } else {
        0.0
    }
}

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
        let mut uf: Vec<usize> = (0..self.nodes.len()).collect();
        fn find(uf: &mut [usize], mut x: usize) -> usize {
            while uf[x] != x {
                uf[x] = uf[uf[x]];
                x = uf[x];
            }
            x
        }
        let mut comps = self.nodes.len();
        for a in &self.arcs {
            let (x, y) = (find(&mut uf, a.from), find(&mut uf, a.to));
            if x != y {
                uf[x] = y;
                comps -= 1;
            }
        }
        self.arcs.len() + comps - self.nodes.len()
    }
}

/// Automatic alpha from the gap in the weight spectrum (figure 3.2).
///
/// Looks at the normalized weights of the extremum-saddle arcs that alpha
/// could remove, sorted: when some weight below 0.02 (the noise level of
/// figure 3.2) is followed by one at least 4 times larger, alpha is the
/// weight before the largest such jump (the noise group), else 0. Real
/// limbs can weigh as little as 0.03 when one long arc dominates the range,
/// so the noise level is kept low; with a harmonic field, prefer keeping
/// the feature points ([`SimplifyOptions::keep`]) and removing the rest.
pub fn auto_alpha(g: &Graph) -> f64 {
    let w = g.weights();
    let (down, up) = side_degrees(g);
    let mut cand: Vec<f64> = g
        .arcs
        .iter()
        .enumerate()
        .filter(|&(_, &(a, b))| {
            let min_leaf = down[a] == 0 && up[a] == 1 && down[b] >= 2;
            let max_leaf = up[b] == 0 && down[b] == 1 && up[a] >= 2;
            min_leaf || max_leaf
        })
        .map(|(i, _)| w[i])
        .collect();
    cand.sort_by(f64::total_cmp);
    let mut best = (0.0, 0.0); // (ratio, alpha)
    for pair in cand.windows(2) {
        let (lo, hi) = (pair[0], pair[1]);
        if lo >= 0.02 {
            break;
        }
        let ratio = hi / lo.max(1e-12);
        if ratio >= 4.0 && ratio > best.0 {
            best = (ratio, lo);
        }
    }
    best.1
}

fn side_degrees(g: &Graph) -> (Vec<usize>, Vec<usize>) {
    let mut down = vec![0; g.values.len()];
    let mut up = vec![0; g.values.len()];
    for &(a, b) in &g.arcs {
        up[a] += 1;
        down[b] += 1;
    }
    (down, up)
}

/// Working state: a mutable graph of chains.
struct Work<'a> {
    values: Vec<f64>,
    range: f64,
    g: &'a Graph,
    /// Per working arc: (lower node, upper node, chain), None once gone.
    arcs: Vec<Option<(usize, usize, Vec<usize>)>>,
    /// Per node: incident working arcs.
    incident: Vec<Vec<usize>>,
    alive_node: Vec<bool>,
    /// Absorptions: (original arc, working arc or node it went to).
    absorbed: Vec<(usize, Absorb)>,
    contracted: Vec<(usize, usize)>,
    /// Union-find over nodes for beta contraction.
    parent: Vec<usize>,
    /// Nodes whose branch alpha must not remove.
    keep: Vec<bool>,
}

#[derive(Clone, Copy)]
enum Absorb {
    Arc(usize),
    Node(usize),
}

#[derive(PartialEq)]
struct Queued {
    weight: f64,
    arc: usize,
}
impl Eq for Queued {}
impl Ord for Queued {
    fn cmp(&self, o: &Self) -> Ordering {
        // BinaryHeap is a max-heap: reverse for increasing weight, then id.
        o.weight
            .total_cmp(&self.weight)
            .then_with(|| o.arc.cmp(&self.arc))
    }
}
impl PartialOrd for Queued {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

impl<'a> Work<'a> {
    fn new(g: &'a Graph) -> Self {
        let mut incident = vec![Vec::new(); g.values.len()];
        let arcs = g
            .arcs
            .iter()
            .enumerate()
            .map(|(i, &(a, b))| {
                incident[a].push(i);
                incident[b].push(i);
                Some((a, b, vec![i]))
            })
            .collect();
        Work {
            values: g.values.clone(),
            range: g.range(),
            g,
            arcs,
            incident,
            alive_node: vec![true; g.values.len()],
            absorbed: Vec::new(),
            contracted: Vec::new(),
            parent: (0..g.values.len()).collect(),
            keep: vec![false; g.values.len()],
        }
    }

    fn weight(&self, arc: usize) -> f64 {
        let (a, b, _) = self.arcs[arc].as_ref().expect("live arc");
        normalized(&self.values, *a, *b, self.range)
    }

    fn down_up(&self, n: usize) -> (usize, usize) {
        let mut d = 0;
        let mut u = 0;
        for &i in &self.incident[n] {
            let (a, _, _) = self.arcs[i].as_ref().expect("live arc");
            if *a == n { u += 1 } else { d += 1 }
        }
        (d, u)
    }

    /// The arc is an extremum-saddle arc that alpha may remove: returns the
    /// saddle end.
    fn removable(&self, arc: usize) -> Option<usize> {
        let (a, b, _) = self.arcs[arc].as_ref()?;
        let (da, ua) = self.down_up(*a);
        let (db, ub) = self.down_up(*b);
        if da == 0 && ua == 1 && db >= 2 && !self.keep[*a] {
            Some(*b)
        } else if ub == 0 && db == 1 && ua >= 2 && !self.keep[*b] {
            Some(*a)
        } else {
            None
        }
    }

    fn remove_arc(&mut self, arc: usize) -> (usize, usize, Vec<usize>) {
        let (a, b, chain) = self.arcs[arc].take().expect("live arc");
        self.incident[a].retain(|&i| i != arc);
        self.incident[b].retain(|&i| i != arc);
        (a, b, chain)
    }

    /// If `n` has one arc below and one above, merge them; returns the new arc.
    fn merge_through(&mut self, n: usize) -> Option<usize> {
        if self.incident[n].len() != 2 {
            return None;
        }
        let (d, u) = self.down_up(n);
        if d != 1 || u != 1 {
            return None;
        }
        let (i, j) = (self.incident[n][0], self.incident[n][1]);
        let (lo_arc, hi_arc) = {
            let (_, bi, _) = self.arcs[i].as_ref().expect("live");
            if *bi == n { (i, j) } else { (j, i) }
        };
        let (a, _, mut chain) = self.remove_arc(lo_arc);
        let (_, b, hi_chain) = self.remove_arc(hi_arc);
        chain.extend(hi_chain);
        let new = self.arcs.len();
        self.arcs.push(Some((a, b, chain)));
        self.incident[a].push(new);
        self.incident[b].push(new);
        self.alive_node[n] = false;
        // Regions absorbed into either old arc follow the merged arc.
        for (_, to) in &mut self.absorbed {
            if let Absorb::Arc(x) = to
                && (*x == lo_arc || *x == hi_arc)
            {
                *to = Absorb::Arc(new);
            }
            if let Absorb::Node(x) = to
                && *x == n
            {
                *to = Absorb::Arc(new);
            }
        }
        Some(new)
    }

    fn alpha(&mut self, alpha: f64, sorted: bool) -> Vec<Removal> {
        let mut removals = Vec::new();
        if sorted {
            let mut heap = BinaryHeap::new();
            for i in 0..self.arcs.len() {
                if self.removable(i).is_some() && self.weight(i) <= alpha {
                    heap.push(Queued {
                        weight: self.weight(i),
                        arc: i,
                    });
                }
            }
            while let Some(Queued { arc, .. }) = heap.pop() {
                if self.arcs[arc].is_none() || self.removable(arc).is_none() {
                    continue; // stale: merged away or no longer a leaf branch
                }
                if let Some(new) = self.remove_branch(arc, &mut removals) {
                    if self.removable(new).is_some() && self.weight(new) <= alpha {
                        heap.push(Queued {
                            weight: self.weight(new),
                            arc: new,
                        });
                    }
                    // The far ends of the merged arc may now have new leaves.
                    let (a, b, _) = self.arcs[new].clone().expect("live");
                    for n in [a, b] {
                        for &i in &self.incident[n].clone() {
                            if i != new && self.removable(i).is_some() && self.weight(i) <= alpha {
                                heap.push(Queued {
                                    weight: self.weight(i),
                                    arc: i,
                                });
                            }
                        }
                    }
                }
            }
        } else {
            // The seed's figure 3.1, top row: arcs visited in index order,
            // repeated until nothing changes. Kept for the tests that show
            // why sorting matters.
            loop {
                let mut changed = false;
                for i in 0..self.arcs.len() {
                    if self.arcs[i].is_some()
                        && self.removable(i).is_some()
                        && self.weight(i) <= alpha
                    {
                        self.remove_branch(i, &mut removals);
                        changed = true;
                    }
                }
                if !changed {
                    break;
                }
            }
        }
        removals
    }

    /// Removes a leaf branch; returns the arc merged through its saddle.
    fn remove_branch(&mut self, arc: usize, removals: &mut Vec<Removal>) -> Option<usize> {
        let saddle = self.removable(arc).expect("removable");
        let weight = self.weight(arc);
        let (a, b, chain) = self.remove_arc(arc);
        let leaf = if a == saddle { b } else { a };
        self.alive_node[leaf] = false;
        for &o in &chain {
            self.absorbed.push((o, Absorb::Node(saddle)));
        }
        // Branches absorbed earlier into this arc follow it.
        for (_, to) in &mut self.absorbed {
            if let Absorb::Arc(x) = to
                && *x == arc
            {
                *to = Absorb::Node(saddle);
            }
        }
        removals.push(Removal { chain, weight });
        self.merge_through(saddle)
    }

    fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }

    /// Contracts saddle-saddle arcs in increasing closeness: the field
    /// weight over `beta`, or the spatial shortness over `spatial`
    /// (whichever is smaller), while it is `<= 1`.
    fn beta(&mut self, beta: f64, spatial: f64, shortness: Option<Shortness<'_>>) {
        let shortness = shortness.filter(|_| spatial > 0.0);
        if beta <= 0.0 && shortness.is_none() {
            return;
        }
        let (down0, up0) = side_degrees(self.g);
        let is_saddle = |n: usize| down0[n] + up0[n] >= 3;
        // A chain's shortness never changes (contraction keeps the chains
        // of the arcs left): computed once per working arc.
        let mut short_of: Vec<Option<Option<f64>>> = vec![None; self.arcs.len()];
        #[allow(clippy::needless_range_loop)] // arcs and their cache together
        loop {
            // The lightest saddle-saddle arc that can be contracted.
            let mut best: Option<(f64, usize)> = None;
            for i in 0..self.arcs.len() {
                let Some((a, b, _)) = &self.arcs[i] else {
                    continue;
                };
                let (a, b) = (*a, *b);
                if !(is_saddle_now(self, a, &is_saddle) && is_saddle_now(self, b, &is_saddle)) {
                    continue;
                }
                let parallel = self.incident[a]
                    .iter()
                    .filter(|&&j| {
                        let (x, y, _) = self.arcs[j].as_ref().expect("live");
                        (*x == a && *y == b) || (*x == b && *y == a)
                    })
                    .count();
                if parallel > 1 {
                    continue;
                }
                let weight = self.weight(i);
                let mut ok = weight <= beta;
                let mut w = if beta > 0.0 {
                    weight / beta
                } else {
                    f64::INFINITY
                };
                if let Some(f) = shortness {
                    let r = *short_of[i].get_or_insert_with(|| {
                        let chain = &self.arcs[i].as_ref().expect("live").2;
                        f(chain)
                    });
                    if let Some(r) = r {
                        ok |= r <= spatial;
                        w = w.min(r / spatial);
                    }
                }
                if ok && best.is_none_or(|(bw, bi)| (w, i) < (bw, bi)) {
                    best = Some((w, i));
                }
            }
            let Some((_, arc)) = best else { break };
            let (a, b, chain) = self.remove_arc(arc);
            // Merge b into a.
            let moved = std::mem::take(&mut self.incident[b]);
            for &j in &moved {
                let e = self.arcs[j].as_mut().expect("live");
                if e.0 == b {
                    e.0 = a;
                }
                if e.1 == b {
                    e.1 = a;
                }
            }
            self.incident[a].extend(moved);
            self.alive_node[b] = false;
            self.parent[b] = a;
            let members_a = self.members_count(a);
            let members_b = self.members_count(b);
            let mean = (self.values[a] * members_a as f64 + self.values[b] * members_b as f64)
                / (members_a + members_b) as f64;
            self.values[a] = mean;
            for &o in &chain {
                self.contracted.push((o, a));
            }
            for (_, to) in &mut self.absorbed {
                match to {
                    Absorb::Arc(x) if *x == arc => *to = Absorb::Node(a),
                    Absorb::Node(x) if *x == b => *to = Absorb::Node(a),
                    _ => {}
                }
            }
        }
    }

    fn members_count(&mut self, root: usize) -> usize {
        (0..self.parent.len())
            .filter(|&x| self.find(x) == root)
            .count()
    }
}

fn is_saddle_now(w: &Work<'_>, n: usize, orig: &dyn Fn(usize) -> bool) -> bool {
    orig(n) && w.incident[n].len() >= 3
}

fn finish(mut w: Work<'_>, alpha: f64, removals: Vec<Removal>) -> Simplified {
    let n = w.values.len();
    // Simplified nodes: alive roots that still carry an arc (or isolated
    // components reduced to a node).
    let mut node_index = vec![None; n];
    let mut nodes = Vec::new();
    let mut groups: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for x in 0..n {
        let r = w.find(x);
        groups.entry(r).or_default().push(x);
    }
    let mut order: Vec<(usize, Vec<usize>)> = groups
        .into_iter()
        .filter(|(r, _)| w.alive_node[*r])
        .collect();
    order.sort_by_key(|(_, m)| m[0]);
    for (r, members) in order {
        node_index[r] = Some(nodes.len());
        nodes.push(SimpleNode {
            members,
            value: w.values[r],
        });
    }
    let mut live: Vec<(usize, usize, usize, Vec<usize>)> = w
        .arcs
        .iter()
        .enumerate()
        .filter_map(|(i, a)| a.as_ref().map(|(x, y, c)| (i, *x, *y, c.clone())))
        .collect();
    live.sort_by_key(|(_, _, _, c)| c[0]);
    let mut work_to_simple = vec![usize::MAX; w.arcs.len()];
    let mut arcs = Vec::new();
    let mut fate = vec![Fate::Arc(usize::MAX); w.g.arcs.len()];
    for (i, a, b, chain) in live {
        let k = arcs.len();
        work_to_simple[i] = k;
        for &o in &chain {
            fate[o] = Fate::Arc(k);
        }
        let (fa, fb) = (
            node_index[a].expect("arc end alive"),
            node_index[b].expect("arc end alive"),
        );
        arcs.push(SimpleArc {
            from: fa,
            to: fb,
            weight: normalized(&w.values, a, b, w.range),
            chain,
        });
    }
    for &(o, to) in &w.absorbed.clone() {
        fate[o] = match to {
            Absorb::Arc(x) => Fate::AbsorbedByArc(work_to_simple[x]),
            Absorb::Node(x) => {
                let r = w.find(x);
                Fate::AbsorbedByNode(node_index[r].expect("absorbing node alive"))
            }
        };
    }
    for &(o, x) in &w.contracted.clone() {
        let r = w.find(x);
        fate[o] = Fate::Contracted(node_index[r].expect("contracted node alive"));
    }
    let node_of = (0..n)
        .map(|x| {
            let r = w.find(x);
            if w.alive_node[x] || (r != x && w.alive_node[r]) {
                node_index[r]
            } else {
                None
            }
        })
        .collect();
    Simplified {
        nodes,
        arcs,
        fate,
        node_of,
        alpha,
        removals,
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A "comb": the spine rises through saddles s1 < s2 < ... and each
    /// saddle has a branch up to a maximum.
    fn comb(branch: &[f64]) -> Graph {
        // node 0: minimum at 0; saddles at 1..=k, at values i/(k+1) * 0.5;
        // maxima after; the top of the spine is the last saddle's continuation.
        let k = branch.len();
        let mut values = vec![0.0];
        for i in 0..k {
            values.push(0.1 + 0.05 * i as f64);
        }
        let mut arcs = vec![];
        for i in 0..k {
            let below = if i == 0 { 0 } else { i };
            arcs.push((below, i + 1));
        }
        for (i, &b) in branch.iter().enumerate() {
            values.push(values[i + 1] + b);
            arcs.push((i + 1, values.len() - 1));
        }
        // spine top
        values.push(1.0);
        arcs.push((k, values.len() - 1));
        Graph::new(values, arcs).unwrap()
    }

    #[test]
    fn weights_are_normalized() {
        let g = comb(&[0.02, 0.5]);
        let w = g.weights();
        assert!(w.iter().all(|&x| (0.0..=1.0).contains(&x)));
        assert!(w.iter().any(|&x| (x - 0.02).abs() < 1e-12));
    }

    #[test]
    fn alpha_removes_light_branches_only_and_merges_chains() {
        let g = comb(&[0.02, 0.5, 0.03]);
        let s = simplify(
            &g,
            &SimplifyOptions {
                alpha: Some(0.05),
                beta: 0.0,
                ..SimplifyOptions::default()
            },
        );
        // Left: the minimum, the saddle of the 0.5 branch, two maxima.
        assert_eq!(s.nodes.len(), 4);
        assert_eq!(s.arcs.len(), 3);
        assert_eq!(s.loops(), 0);
        assert_eq!(s.removals.len(), 2);
        // Every original arc has a fate that points at something that exists.
        for f in &s.fate {
            match *f {
                Fate::Arc(i) | Fate::AbsorbedByArc(i) => assert!(i < s.arcs.len()),
                Fate::AbsorbedByNode(i) | Fate::Contracted(i) => assert!(i < s.nodes.len()),
            }
        }
        // Each surviving arc's chain is connected low to high.
        for a in &s.arcs {
            for pair in a.chain.windows(2) {
                assert_eq!(g.arcs()[pair[0]].1, g.arcs()[pair[1]].0);
            }
        }
    }

    /// Figure 3.1: with the same alpha, removing in index order erases a
    /// branch that sorted removal keeps.
    #[test]
    fn sorting_matters_figure_3_1() {
        // Minimum 0 at 0.0 -> saddle 4 (0.5) -> saddle 1 (0.80), which has
        // two branches up to maxima 2 (0.97, weight 0.17) and 3 (0.85,
        // weight 0.05); saddle 4 also leads to the top maximum 5 (1.0).
        let g = Graph::new(
            vec![0.0, 0.80, 0.97, 0.85, 0.5, 1.0],
            vec![(0, 4), (4, 1), (1, 2), (1, 3), (4, 5)],
        )
        .unwrap();
        let alpha = 0.18;
        let sorted = simplify(
            &g,
            &SimplifyOptions {
                alpha: Some(alpha),
                beta: 0.0,
                ..SimplifyOptions::default()
            },
        );
        let unsorted = simplify_unsorted(&g, alpha);
        // Sorted: the 0.05 branch goes first, the saddle becomes regular and
        // the 0.17 branch merges into a long arc (0.5 -> 0.97) that is kept.
        assert_eq!(sorted.removals.len(), 1);
        assert!(sorted.nodes.iter().any(|n| n.members == vec![2]));
        // Unsorted: the 0.17 branch comes first in index order and goes: the
        // long branch (maximum 2) is lost and the short one (maximum 3) kept.
        assert!(!unsorted.nodes.iter().any(|n| n.members == vec![2]));
        assert!(unsorted.nodes.iter().any(|n| n.members == vec![3]));
        assert!(!sorted.nodes.iter().any(|n| n.members == vec![3]));
    }

    #[test]
    fn kept_nodes_survive_any_alpha() {
        let g = comb(&[0.02, 0.5, 0.03]);
        // Maxima are nodes 4, 5, 6 (branches) and 7 (spine top).
        let s = simplify(
            &g,
            &SimplifyOptions {
                alpha: Some(1.0),
                beta: 0.0,
                keep: vec![0, 4, 6],
                ..SimplifyOptions::default()
            },
        );
        for n in [0, 4, 6] {
            assert!(s.node_of[n].is_some(), "node {n} removed");
        }
        assert!(s.node_of[5].is_none() || s.node_of[7].is_none());
    }

    /// The cow's graph (alec_cow.obj under the harmonic field): the legs
    /// weigh 0.03 to 0.1 next to a 0.78 head-to-body arc; the noise gap
    /// must not take the legs for noise.
    #[test]
    fn auto_alpha_keeps_light_limbs() {
        let vals = [
            0.0, 10.462, 10.487, 10.957, 10.962, 12.318, 12.32, 12.987, 12.991, 13.183, 13.215,
            13.698, 13.726, 14.117,
        ];
        let arcs = [
            (0, 3),
            (1, 3),
            (2, 4),
            (3, 4),
            (4, 5),
            (5, 6),
            (5, 11),
            (6, 7),
            (6, 12),
            (7, 9),
            (7, 8),
            (8, 10),
            (8, 13),
        ];
        let g = Graph::new(vals.to_vec(), arcs.to_vec()).unwrap();
        assert_eq!(auto_alpha(&g), 0.0);
    }

    #[test]
    fn auto_alpha_finds_the_noise_gap() {
        let g = comb(&[0.001, 0.0012, 0.4, 0.5, 0.0011]);
        let a = auto_alpha(&g);
        assert!((0.0012..0.4).contains(&a), "{a}");
        let s = simplify(&g, &SimplifyOptions::default());
        assert_eq!(s.removals.len(), 3);
        // No gap: nothing removed.
        let g = comb(&[0.3, 0.4, 0.5]);
        assert_eq!(auto_alpha(&g), 0.0);
    }

    #[test]
    fn levels_of_detail_are_monotone() {
        let g = comb(&[0.01, 0.05, 0.1, 0.2, 0.3]);
        let lods = levels_of_detail(&g, &[0.0, 0.02, 0.06, 0.15, 0.25, 0.35], 0.0);
        for pair in lods.windows(2) {
            assert!(pair[1].arcs.len() <= pair[0].arcs.len());
        }
        assert!(lods.last().unwrap().arcs.len() < lods[0].arcs.len());
    }

    /// Beta: two saddles close in value where two legs join become one
    /// saddle of higher degree (figure 3.3).
    #[test]
    fn beta_contracts_close_saddles() {
        // min 0 (head) -> saddle 1 (0.50) -> saddle 2 (0.51) -> legs 3, 4, 5.
        let g = Graph::new(
            vec![0.0, 0.50, 0.51, 1.0, 0.95, 0.97],
            vec![(0, 1), (1, 2), (1, 3), (2, 4), (2, 5)],
        )
        .unwrap();
        let s = simplify(
            &g,
            &SimplifyOptions {
                alpha: Some(0.0),
                beta: 0.02,
                ..SimplifyOptions::default()
            },
        );
        assert_eq!(s.nodes.len(), 5);
        assert_eq!(s.arcs.len(), 4);
        assert_eq!(s.fate[1], Fate::Contracted(s.node_of[1].unwrap()));
        let degs = s.degrees();
        assert_eq!(*degs.iter().max().unwrap(), 4);
        // Not contracted when beta is below the weight.
        let s = simplify(
            &g,
            &SimplifyOptions {
                alpha: Some(0.0),
                beta: 0.005,
                ..SimplifyOptions::default()
            },
        );
        assert_eq!(s.arcs.len(), 5);
    }

    /// Spatial beta: a saddle-saddle arc heavy in the field but short in
    /// space is contracted; the same arc long in space, or unmeasured, is
    /// not; `simplify` (no geometry) ignores the option.
    #[test]
    fn spatial_beta_contracts_arcs_short_in_space() {
        // min 0 -> saddle 1 (0.3) -> saddle 2 (0.6) -> legs; the arc 1-2
        // weighs 0.3, far above beta.
        let g = Graph::new(
            vec![0.0, 0.3, 0.6, 1.0, 0.95, 0.97],
            vec![(0, 1), (1, 2), (1, 3), (2, 4), (2, 5)],
        )
        .unwrap();
        let opts = SimplifyOptions {
            alpha: Some(0.0),
            beta: 0.01,
            spatial_beta: 1.0,
            ..SimplifyOptions::default()
        };
        let asked = std::cell::RefCell::new(Vec::new());
        let short = |chain: &[usize]| {
            asked.borrow_mut().push(chain.to_vec());
            Some(0.5)
        };
        let s = simplify_with(&g, &opts, Some(&short));
        assert_eq!(s.arcs.len(), 4);
        assert_eq!(s.fate[1], Fate::Contracted(s.node_of[1].unwrap()));
        assert_eq!(*s.degrees().iter().max().unwrap(), 4);
        // Only the saddle-saddle arc was measured, once.
        assert_eq!(*asked.borrow(), vec![vec![1]]);
        for long in [Some(1.5), None] {
            let q = move |_: &[usize]| long;
            let s = simplify_with(&g, &opts, Some(&q));
            assert_eq!(s.arcs.len(), 5, "shortness {long:?}");
        }
        assert_eq!(simplify(&g, &opts).arcs.len(), 5);
        let off = SimplifyOptions {
            spatial_beta: 0.0,
            ..opts.clone()
        };
        assert_eq!(simplify_with(&g, &off, Some(&short)).arcs.len(), 5);
    }

    /// Spatial beta never closes a loop on itself, however short.
    #[test]
    fn spatial_beta_keeps_loops() {
        let g = Graph::new(
            vec![0.0, 0.4, 0.6, 1.0],
            vec![(0, 1), (1, 2), (1, 2), (2, 3)],
        )
        .unwrap();
        let opts = SimplifyOptions {
            alpha: Some(0.0),
            spatial_beta: 1.0,
            ..SimplifyOptions::default()
        };
        let s = simplify_with(&g, &opts, Some(&|_: &[usize]| Some(0.0)));
        assert_eq!(s.loops(), 1);
        assert_eq!(s.arcs.len(), 4);
    }

    /// The closest arc goes first: of a chain of three saddles, the arc
    /// shorter in space is contracted, then the other when both pass.
    #[test]
    fn spatial_beta_contracts_the_closest_first() {
        // min 0 -> s1 (0.3) -> s2 (0.5) -> s3 (0.7) -> max 4; a leg at
        // each saddle (5, 6, 7).
        let g = Graph::new(
            vec![0.0, 0.3, 0.5, 0.7, 1.0, 0.9, 0.9, 0.9],
            vec![(0, 1), (1, 2), (2, 3), (3, 4), (1, 5), (2, 6), (3, 7)],
        )
        .unwrap();
        let opts = SimplifyOptions {
            alpha: Some(0.0),
            spatial_beta: 1.0,
            ..SimplifyOptions::default()
        };
        // Arc 1 (s1-s2) is 0.9 radii long, arc 2 (s2-s3) 0.4.
        let q = |c: &[usize]| Some(if c == [1] { 0.9 } else { 0.4 });
        let s = simplify_with(&g, &opts, Some(&q));
        assert!(matches!(s.fate[1], Fate::Contracted(_)));
        assert!(matches!(s.fate[2], Fate::Contracted(_)));
        assert_eq!(s.nodes.len(), 6);
        // With arc 1 too long, only s2 and s3 merge.
        let q = |c: &[usize]| Some(if c == [1] { 1.1 } else { 0.4 });
        let s = simplify_with(&g, &opts, Some(&q));
        assert!(matches!(s.fate[1], Fate::Arc(_)));
        assert_eq!(s.fate[2], Fate::Contracted(s.node_of[2].unwrap()));
        assert_eq!(s.node_of[2], s.node_of[3]);
    }

    #[test]
    fn beta_keeps_loops() {
        // A torus-like graph: min, split saddle, two parallel arcs, join
        // saddle, max. Contracting one parallel arc would erase the loop.
        let g = Graph::new(
            vec![0.0, 0.4, 0.41, 1.0],
            vec![(0, 1), (1, 2), (1, 2), (2, 3)],
        )
        .unwrap();
        let s = simplify(
            &g,
            &SimplifyOptions {
                alpha: Some(0.0),
                beta: 0.5,
                ..SimplifyOptions::default()
            },
        );
        assert_eq!(s.loops(), 1);
    }

    #[test]
    fn bad_graphs_are_errors() {
        assert!(matches!(
            Graph::new(vec![0.0, 1.0], vec![(0, 2)]),
            Err(GraphError::NodeOutOfRange {
                arc: 0,
                node: 2,
                ..
            })
        ));
        assert!(matches!(
            Graph::new(vec![0.0, 1.0], vec![(1, 0)]),
            Err(GraphError::NotIncreasing { arc: 0 })
        ));
        assert!(Graph::new(vec![f64::NAN], vec![]).is_err());
    }
}
