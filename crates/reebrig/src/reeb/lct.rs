//! A link-cut tree (Sleator and Tarjan 1983) over arena vectors, with the
//! path minimum of a per-node key: the dynamic forest of the sweep.
//!
//! Nodes are `u32` indices; `NIL` is "none". Every operation is
//! O(log n) amortized. Only what the sweep needs: `find_root`, `link` of a
//! root below a node, `cut` of a tree edge, the node of minimum key on a
//! path, and `make_root`.

pub(crate) const NIL: u32 = u32::MAX;

#[derive(Clone, Copy)]
struct Node {
    ch: [u32; 2],
    /// Splay parent, or path-parent when this node is a splay root.
    p: u32,
    /// The node's own key (smaller = leaves the forest earlier).
    key: u32,
    /// The node of minimum key in this splay subtree.
    agg: u32,
    /// Pending reversal of this splay subtree.
    rev: bool,
}

pub(crate) struct LinkCut {
    t: Vec<Node>,
    stack: Vec<u32>,
}

impl LinkCut {
    /// `n` singleton trees with the given keys.
    pub(crate) fn new(keys: impl Iterator<Item = u32>) -> Self {
        let t = keys
            .enumerate()
            .map(|(i, key)| Node {
                ch: [NIL; 2],
                p: NIL,
                key,
                agg: i as u32,
                rev: false,
            })
            .collect();
        LinkCut {
            t,
            stack: Vec::new(),
        }
    }

    #[inline]
    fn is_splay_root(&self, x: u32) -> bool {
        let p = self.t[x as usize].p;
        p == NIL || (self.t[p as usize].ch[0] != x && self.t[p as usize].ch[1] != x)
    }

    #[inline]
    fn push(&mut self, x: u32) {
        let n = &mut self.t[x as usize];
        if n.rev {
            n.rev = false;
            n.ch.swap(0, 1);
            let [a, b] = n.ch;
            if a != NIL {
                self.t[a as usize].rev ^= true;
            }
            if b != NIL {
                self.t[b as usize].rev ^= true;
            }
        }
    }

    #[inline]
    fn pull(&mut self, x: u32) {
        let n = self.t[x as usize];
        let mut best = x;
        let mut key = n.key;
        for c in n.ch {
            if c != NIL {
                let a = self.t[c as usize].agg;
                let k = self.t[a as usize].key;
                if k < key {
                    key = k;
                    best = a;
                }
            }
        }
        self.t[x as usize].agg = best;
    }

    /// Rotates `x` above its splay parent. Updates the parent's aggregate
    /// but not `x`'s (the caller pulls `x` once at the end of the splay).
    #[inline]
    fn rotate(&mut self, x: u32) {
        let p = self.t[x as usize].p;
        let [p0, _] = self.t[p as usize].ch;
        let g = self.t[p as usize].p;
        let dir = usize::from(p0 != x);
        let b = self.t[x as usize].ch[1 - dir];
        if g != NIL {
            // Unless p is a splay root (g is then only its path-parent).
            let gch = &mut self.t[g as usize].ch;
            if gch[0] == p {
                gch[0] = x;
            } else if gch[1] == p {
                gch[1] = x;
            }
        }
        self.t[x as usize].p = g;
        self.t[x as usize].ch[1 - dir] = p;
        self.t[p as usize].p = x;
        self.t[p as usize].ch[dir] = b;
        if b != NIL {
            self.t[b as usize].p = p;
        }
        self.pull(p);
    }

    fn splay(&mut self, x: u32) {
        // Push pending reversals from the splay root down to x.
        self.stack.clear();
        let mut y = x;
        self.stack.push(y);
        while !self.is_splay_root(y) {
            y = self.t[y as usize].p;
            self.stack.push(y);
        }
        while let Some(z) = self.stack.pop() {
            self.push(z);
        }
        while !self.is_splay_root(x) {
            let p = self.t[x as usize].p;
            if !self.is_splay_root(p) {
                let g = self.t[p as usize].p;
                let zigzig = (self.t[g as usize].ch[0] == p) == (self.t[p as usize].ch[0] == x);
                if zigzig {
                    self.rotate(p);
                } else {
                    self.rotate(x);
                }
            }
            self.rotate(x);
        }
        self.pull(x);
    }

    /// Makes the root-to-`x` path preferred; `x` ends at the splay root with
    /// no right child.
    fn access(&mut self, x: u32) {
        let mut last = NIL;
        let mut y = x;
        while y != NIL {
            self.splay(y);
            self.t[y as usize].ch[1] = last;
            self.pull(y);
            last = y;
            y = self.t[y as usize].p;
        }
        self.splay(x);
    }

    /// Makes `x` the root of its tree.
    pub(crate) fn make_root(&mut self, x: u32) {
        self.access(x);
        self.t[x as usize].rev ^= true;
        self.push(x);
    }

    /// The root of `x`'s tree. Does not change which node is the root.
    pub(crate) fn find_root(&mut self, x: u32) -> u32 {
        self.access(x);
        let mut r = x;
        loop {
            self.push(r);
            let l = self.t[r as usize].ch[0];
            if l == NIL {
                break;
            }
            r = l;
        }
        self.splay(r);
        r
    }

    /// Hangs the root `x` (of a tree not containing `y`) below `y`.
    /// Precondition: `x` is the root of its tree and the splay root
    /// (true right after `make_root(x)` or for a singleton).
    #[inline]
    pub(crate) fn attach(&mut self, x: u32, y: u32) {
        self.t[x as usize].p = y;
    }

    /// Removes the tree edge between the root `x` and its neighbour `y`.
    /// Precondition: `x` was just made the root of its tree.
    pub(crate) fn cut_from_root(&mut self, x: u32, y: u32) -> bool {
        self.access(y);
        // The path root..y is x, y: x is y's left child with no children.
        let l = self.t[y as usize].ch[0];
        if l != x || self.t[x as usize].ch != [NIL; 2] {
            return false;
        }
        self.t[y as usize].ch[0] = NIL;
        self.t[x as usize].p = NIL;
        self.pull(y);
        true
    }

    /// The node of minimum key on the path from the root to `y`.
    pub(crate) fn path_min_from_root(&mut self, y: u32) -> u32 {
        self.access(y);
        self.t[y as usize].agg
    }

    /// The key of a node.
    #[inline]
    pub(crate) fn key(&self, x: u32) -> u32 {
        self.t[x as usize].key
    }

    /// Memory in bytes.
    pub(crate) fn bytes(&self) -> usize {
        self.t.capacity() * std::mem::size_of::<Node>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Naive forest for comparison: adjacency lists and BFS.
    fn connected(adj: &[Vec<u32>], a: u32, b: u32) -> bool {
        let mut seen = vec![false; adj.len()];
        let mut st = vec![a];
        seen[a as usize] = true;
        while let Some(x) = st.pop() {
            if x == b {
                return true;
            }
            for &y in &adj[x as usize] {
                if !seen[y as usize] {
                    seen[y as usize] = true;
                    st.push(y);
                }
            }
        }
        false
    }

    #[test]
    fn random_links_and_cuts_agree_with_bfs() {
        let n = 40u32;
        let mut s = 12345u64;
        let mut rnd = move |m: u32| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s % m as u64) as u32
        };
        let mut lc = LinkCut::new((0..n).map(|i| (i * 7919) % 101));
        let mut adj: Vec<Vec<u32>> = vec![Vec::new(); n as usize];
        let mut edges: Vec<(u32, u32)> = Vec::new();
        for _ in 0..3000 {
            let a = rnd(n);
            let b = rnd(n);
            if a == b {
                continue;
            }
            let same = lc.find_root(a) == lc.find_root(b);
            assert_eq!(same, connected(&adj, a, b));
            if !same {
                lc.make_root(a);
                lc.attach(a, b);
                adj[a as usize].push(b);
                adj[b as usize].push(a);
                edges.push((a, b));
            } else {
                // Path minimum against a naive path search.
                lc.make_root(a);
                let m = lc.path_min_from_root(b);
                let mut path = vec![a];
                fn dfs(adj: &[Vec<u32>], x: u32, t: u32, p: u32, path: &mut Vec<u32>) -> bool {
                    if x == t {
                        return true;
                    }
                    for &y in &adj[x as usize] {
                        if y != p {
                            path.push(y);
                            if dfs(adj, y, t, x, path) {
                                return true;
                            }
                            path.pop();
                        }
                    }
                    false
                }
                assert!(dfs(&adj, a, b, NIL, &mut path));
                let best = path.iter().map(|&x| lc.key(x)).min().unwrap();
                assert_eq!(lc.key(m), best);
                if !edges.is_empty() && rnd(2) == 0 {
                    let i = rnd(edges.len() as u32) as usize;
                    let (x, y) = edges.swap_remove(i);
                    lc.make_root(x);
                    assert!(lc.cut_from_root(x, y));
                    adj[x as usize].retain(|&z| z != y);
                    adj[y as usize].retain(|&z| z != x);
                }
            }
        }
    }
}
