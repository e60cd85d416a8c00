//! Beta contraction (seed 3.3.2): saddle-saddle arcs light in the field
//! (`weight <= beta`) or, beyond the seed, short in space (`shortness <=
//! spatial_beta`) contracted closest first, never closing a loop on itself.

use super::Shortness;
use super::graph::side_degrees;
use super::work::{Absorb, Work};

impl Work<'_> {
    /// Contracts saddle-saddle arcs in increasing closeness: the field
    /// weight over `beta`, or the spatial shortness over `spatial`
    /// (whichever is smaller), while it is `<= 1`.
    pub(super) fn beta(&mut self, beta: f64, spatial: f64, shortness: Option<Shortness<'_>>) {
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
            self.merged.link(b as u32, a as u32);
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

    /// The number of original nodes merged into `root`.
    fn members_count(&mut self, root: usize) -> usize {
        (0..self.merged.len())
            .filter(|&x| self.find(x) == root)
            .count()
    }
}

/// Node `n` was a saddle of the original graph and still has three arcs.
fn is_saddle_now(w: &Work<'_>, n: usize, orig: &dyn Fn(usize) -> bool) -> bool {
    orig(n) && w.incident[n].len() >= 3
}
