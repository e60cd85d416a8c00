//! The generic skeleton as an editable graph: an undirected graph whose
//! edges are the old bones, each a chain of editable joints that the
//! templates subdivide with their own joints, rename and re-side. The
//! template's result is read back out of it breadth-first from the pelvis
//! (`template::finish`).

use super::MorphologyInput;
use crate::skeleton::{JointId, JointOrigin, Side};

/// An editable joint.
#[derive(Clone, Debug)]
pub(super) struct Ej {
    /// Position.
    pub(super) pos: [f64; 3],
    /// Field level (NaN when unknown).
    pub(super) level: f64,
    /// The generic joint it is, `None` for a template joint.
    pub(super) old: Option<usize>,
    /// Name, once given.
    pub(super) name: Option<String>,
    /// Side.
    pub(super) side: Side,
    /// Mirror twin (an editable joint).
    pub(super) twin: Option<usize>,
}

impl Ej {
    /// A template joint named `name` on `side`.
    pub(super) fn template(pos: [f64; 3], level: f64, name: &str, side: Side) -> Ej {
        Ej {
            pos,
            level,
            old: None,
            name: Some(name.to_string()),
            side,
            twin: None,
        }
    }
}

/// The generic skeleton as an undirected graph whose edges are the old
/// bones, each a chain of editable joints (template joints subdivide them).
pub(super) struct Edit {
    /// The joints: the generic ones first (same ids), then the template's.
    pub(super) joints: Vec<Ej>,
    /// Per old bone (parent, child): its chain from parent to child.
    pub(super) chains: Vec<((usize, usize), Vec<usize>)>,
}

impl Edit {
    /// The generic skeleton of `input`, every bone a chain of two.
    pub(super) fn new(input: &MorphologyInput<'_>) -> Edit {
        let sk = &input.embedded.skeleton;
        let joints = sk
            .joints()
            .iter()
            .enumerate()
            .map(|(i, j)| Ej {
                pos: j.position,
                level: match j.origin {
                    JointOrigin::ArcLevel { level, .. } => level,
                    JointOrigin::Node { node } => input.simplified.nodes[node].value,
                    JointOrigin::Template => f64::NAN,
                },
                old: Some(i),
                name: None,
                side: Side::Center,
                twin: j.twin.map(JointId::idx),
            })
            .collect();
        let chains = sk
            .bones()
            .into_iter()
            .map(|(p, c)| ((p.idx(), c.idx()), vec![p.idx(), c.idx()]))
            .collect();
        Edit { joints, chains }
    }

    /// The joints next to `x` on some chain, sorted.
    pub(super) fn neighbours(&self, x: usize) -> Vec<usize> {
        let mut out = Vec::new();
        for (_, c) in &self.chains {
            for w in c.windows(2) {
                if w[0] == x {
                    out.push(w[1]);
                } else if w[1] == x {
                    out.push(w[0]);
                }
            }
        }
        out.sort_unstable();
        out
    }

    /// The path from x to y (both included), or empty.
    pub(super) fn path(&self, x: usize, y: usize) -> Vec<usize> {
        let mut prev = vec![usize::MAX; self.joints.len()];
        let mut queue = std::collections::VecDeque::from([x]);
        prev[x] = x;
        while let Some(u) = queue.pop_front() {
            if u == y {
                break;
            }
            for v in self.neighbours(u) {
                if prev[v] == usize::MAX {
                    prev[v] = u;
                    queue.push_back(v);
                }
            }
        }
        if prev[y] == usize::MAX {
            return Vec::new();
        }
        let mut p = vec![y];
        while *p.last().expect("non-empty") != x {
            p.push(prev[*p.last().expect("non-empty")]);
        }
        p.reverse();
        p
    }

    /// Inserts a joint between two adjacent joints.
    pub(super) fn insert(&mut self, x: usize, y: usize, j: Ej) -> usize {
        let id = self.joints.len();
        self.joints.push(j);
        for (_, c) in &mut self.chains {
            if let Some(k) = c
                .windows(2)
                .position(|w| (w[0] == x && w[1] == y) || (w[0] == y && w[1] == x))
            {
                c.insert(k + 1, id);
                return id;
            }
        }
        id
    }

    /// Inserts a joint at `level` on the path from x to y, between the two
    /// path joints whose levels bracket it (the first pair when none does).
    pub(super) fn insert_on_path(&mut self, x: usize, y: usize, j: Ej) -> Option<usize> {
        let p = self.path(x, y);
        if p.len() < 2 {
            return None;
        }
        let l = j.level;
        let k = p
            .windows(2)
            .position(|w| {
                let (a, b) = (self.joints[w[0]].level, self.joints[w[1]].level);
                (a.min(b) <= l && l <= a.max(b)) || a.is_nan() || b.is_nan()
            })
            .unwrap_or(0);
        Some(self.insert(p[k], p[k + 1], j))
    }

    /// Joints reachable from `start` without passing `stop`, breadth-first.
    pub(super) fn subtree(&self, start: usize, stop: usize) -> Vec<usize> {
        self.breadth_first(start, Some(stop)).0
    }

    /// The joints reachable from `start` (without passing `stop`) in
    /// breadth-first order, neighbours in id order, and each one's parent
    /// in that search (`usize::MAX` for `start` and the unreached).
    pub(super) fn breadth_first(
        &self,
        start: usize,
        stop: Option<usize>,
    ) -> (Vec<usize>, Vec<usize>) {
        let n = self.joints.len();
        let mut seen = vec![false; n];
        let mut parent = vec![usize::MAX; n];
        if let Some(stop) = stop {
            seen[stop] = true;
        }
        seen[start] = true;
        let mut order = vec![start];
        let mut k = 0;
        while k < order.len() {
            for v in self.neighbours(order[k]) {
                if !seen[v] {
                    seen[v] = true;
                    parent[v] = order[k];
                    order.push(v);
                }
            }
            k += 1;
        }
        (order, parent)
    }
}
