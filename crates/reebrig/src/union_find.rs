//! The one union-find (disjoint sets) of the crate: components of meshes,
//! of level sets (the brute-force Reeb graph), of graphs and of feature
//! clusters.
//!
//! Path halving, and a deterministic union: [`UnionFind::union`] makes the
//! smaller root the root, so the representative of a set is its smallest
//! element whatever the order of the unions. [`UnionFind::link`] hangs one
//! root under another chosen by the caller, for algorithms whose
//! representative carries meaning (the highest vertex of a join tree).

/// Disjoint sets over `0..n` (`u32` elements: vertex, face or node ids).
#[derive(Clone, Debug, Default)]
pub(crate) struct UnionFind {
    parent: Vec<u32>,
}

impl UnionFind {
    /// `n` singletons.
    pub(crate) fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n as u32).collect(),
        }
    }

    /// Back to `n` singletons, reusing the allocation.
    pub(crate) fn reset(&mut self, n: usize) {
        self.parent.clear();
        self.parent.extend(0..n as u32);
    }

    /// Adds singletons up to `n` elements (no change when it has as many).
    #[cfg(test)]
    pub(crate) fn grow(&mut self, n: usize) {
        let len = self.parent.len() as u32;
        self.parent.extend(len..n as u32);
    }

    /// The number of elements.
    #[allow(dead_code)]
    pub(crate) fn len(&self) -> usize {
        self.parent.len()
    }

    /// The root of `x`'s set (path halving).
    pub(crate) fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let p = self.parent[self.parent[x as usize] as usize];
            self.parent[x as usize] = p;
            x = p;
        }
        x
    }

    /// Joins the sets of `a` and `b`; the smaller root becomes the root.
    /// Returns whether they were apart.
    pub(crate) fn union(&mut self, a: u32, b: u32) -> bool {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra == rb {
            return false;
        }
        let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
        self.parent[hi as usize] = lo;
        true
    }

    /// Hangs the root `root` under `into` (both must be roots; the caller
    /// decides which one represents the joined set).
    pub(crate) fn link(&mut self, root: u32, into: u32) {
        debug_assert_eq!(self.parent[root as usize], root);
        debug_assert_eq!(self.parent[into as usize], into);
        self.parent[root as usize] = into;
    }
}

#[cfg(test)]
mod tests {
    use super::UnionFind;

    /// Against a brute-force labelling: after any unions, two elements
    /// share a root exactly when a flood fill over the union edges joins
    /// them, and every root is its set's smallest element.
    #[test]
    fn matches_flood_fill_and_roots_are_smallest() {
        let n = 40u32;
        let edges: Vec<(u32, u32)> = (0..60u32)
            .map(|i| ((i * 7 + 3) % n, (i * 13 + 5) % n))
            .collect();
        let mut uf = UnionFind::new(n as usize);
        for &(a, b) in &edges {
            uf.union(a, b);
        }
        let mut label = vec![u32::MAX; n as usize];
        for s in 0..n {
            if label[s as usize] != u32::MAX {
                continue;
            }
            let mut stack = vec![s];
            label[s as usize] = s;
            while let Some(x) = stack.pop() {
                for &(a, b) in &edges {
                    for (p, q) in [(a, b), (b, a)] {
                        if p == x && label[q as usize] == u32::MAX {
                            label[q as usize] = s;
                            stack.push(q);
                        }
                    }
                }
            }
        }
        for x in 0..n {
            assert_eq!(uf.find(x), label[x as usize], "element {x}");
        }
        assert!(!uf.union(0, 0));
    }

    /// `link` keeps the caller's representative.
    #[test]
    fn link_keeps_the_chosen_root() {
        let mut uf = UnionFind::new(4);
        uf.link(0, 3);
        assert_eq!(uf.find(0), 3);
        uf.reset(2);
        assert_eq!(uf.len(), 2);
        assert_eq!(uf.find(1), 1);
    }
}
