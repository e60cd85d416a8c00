//! Alpha filtering (seed 3.3.1, Algorithm 1): extremum-saddle arcs of
//! normalized weight at most alpha removed in increasing weight, a saddle
//! left regular merging its two arcs; and the automatic alpha from the gap
//! in the weight spectrum (figure 3.2).

use super::Removal;
use super::graph::{Graph, side_degrees};
use super::work::{Absorb, Work};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Automatic alpha from the gap in the weight spectrum (figure 3.2).
///
/// Looks at the normalized weights of the extremum-saddle arcs that alpha
/// could remove, sorted: when some weight below 0.02 (the noise level of
/// figure 3.2) is followed by one at least 4 times larger, alpha is the
/// weight before the largest such jump (the noise group), else 0. Real
/// limbs can weigh as little as 0.03 when one long arc dominates the range,
/// so the noise level is kept low; with a harmonic field, prefer keeping
/// the feature points ([`SimplifyOptions::keep`](super::SimplifyOptions::keep)) and removing the rest.
pub fn auto_alpha(g: &Graph) -> f64 {
    let w = g.weights();
    let (down, up) = side_degrees(g);
    let mut cand: Vec<f64> = g
        .arcs()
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

/// An arc in the removal queue, lightest first.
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

impl Work<'_> {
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

    /// Alpha filtering at `alpha`: sorted by weight (Algorithm 1), or in
    /// index order for the tests of figure 3.1. Returns the removals in
    /// order.
    pub(super) fn alpha(&mut self, alpha: f64, sorted: bool) -> Vec<Removal> {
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
}
