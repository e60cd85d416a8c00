//! The working state of simplification: a mutable graph whose arcs are
//! chains of original arcs, the record of where removed and contracted
//! arcs went, and the conversion into a [`Simplified`] graph.

use super::graph::{Graph, normalized};
use super::{Fate, Removal, SimpleArc, SimpleNode, Simplified};
use crate::union_find::UnionFind;
use std::collections::BTreeMap;

/// Working state: a mutable graph of chains.
pub(super) struct Work<'a> {
    /// Node values (a contracted node has its members' mean).
    pub(super) values: Vec<f64>,
    /// The original graph's value range (for normalized weights).
    pub(super) range: f64,
    /// The original graph.
    pub(super) g: &'a Graph,
    /// Per working arc: (lower node, upper node, chain), None once gone.
    pub(super) arcs: Vec<Option<(usize, usize, Vec<usize>)>>,
    /// Per node: incident working arcs.
    pub(super) incident: Vec<Vec<usize>>,
    /// Per node: still in the graph.
    pub(super) alive_node: Vec<bool>,
    /// Absorptions: (original arc, working arc or node it went to).
    pub(super) absorbed: Vec<(usize, Absorb)>,
    /// Contractions: (original arc, node it was contracted into).
    pub(super) contracted: Vec<(usize, usize)>,
    /// Nodes merged by beta contraction (the surviving node is the
    /// representative).
    pub(super) merged: UnionFind,
    /// Nodes whose branch alpha must not remove.
    pub(super) keep: Vec<bool>,
}

/// Where the region of a removed or contracted original arc went.
#[derive(Clone, Copy)]
pub(super) enum Absorb {
    /// To this working arc.
    Arc(usize),
    /// To this node.
    Node(usize),
}

impl<'a> Work<'a> {
    /// The working state of `g` before any change.
    pub(super) fn new(g: &'a Graph) -> Self {
        let mut incident = vec![Vec::new(); g.values().len()];
        let arcs = g
            .arcs()
            .iter()
            .enumerate()
            .map(|(i, &(a, b))| {
                incident[a].push(i);
                incident[b].push(i);
                Some((a, b, vec![i]))
            })
            .collect();
        Work {
            values: g.values().to_vec(),
            range: g.range(),
            g,
            arcs,
            incident,
            alive_node: vec![true; g.values().len()],
            absorbed: Vec::new(),
            contracted: Vec::new(),
            merged: UnionFind::new(g.values().len()),
            keep: vec![false; g.values().len()],
        }
    }

    /// The normalized weight of a live working arc.
    pub(super) fn weight(&self, arc: usize) -> f64 {
        let (a, b, _) = self.arcs[arc].as_ref().expect("live arc");
        normalized(&self.values, *a, *b, self.range)
    }

    /// The numbers of live arcs below and above node `n`.
    pub(super) fn down_up(&self, n: usize) -> (usize, usize) {
        let mut d = 0;
        let mut u = 0;
        for &i in &self.incident[n] {
            let (a, _, _) = self.arcs[i].as_ref().expect("live arc");
            if *a == n { u += 1 } else { d += 1 }
        }
        (d, u)
    }

    /// Takes a live arc out of the graph; returns its ends and chain.
    pub(super) fn remove_arc(&mut self, arc: usize) -> (usize, usize, Vec<usize>) {
        let (a, b, chain) = self.arcs[arc].take().expect("live arc");
        self.incident[a].retain(|&i| i != arc);
        self.incident[b].retain(|&i| i != arc);
        (a, b, chain)
    }

    /// The node that stands for `x` after the contractions.
    pub(super) fn find(&mut self, x: usize) -> usize {
        self.merged.find(x as u32) as usize
    }
}

/// The simplified graph the working state has become: the surviving
/// nodes (ordered by smallest member) and arcs (ordered by first original
/// arc), and the fate of every original arc and node.
pub(super) fn finish(mut w: Work<'_>, alpha: f64, removals: Vec<Removal>) -> Simplified {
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
    let mut fate = vec![Fate::Arc(usize::MAX); w.g.arcs().len()];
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
