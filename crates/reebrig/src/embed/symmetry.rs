//! Symmetry of a contour graph (seed 4.2, Algorithm 2), decided exactly with
//! canonical forms of rooted trees (Aho, Hopcroft and Ullman).
//!
//! From the source node (a leaf, normally the head), the graph is walked as
//! a tree rooted there. At each node of the axis, the subtrees hanging from
//! it (other than the one the axis came from) are sorted into classes of
//! equal subtrees; when exactly one class has a single member, that subtree
//! continues the axis (it has no twin, so the symmetry maps it onto
//! itself); otherwise the axis stops. Classes of two are left/right twins,
//! classes of `k > 2` a rotational symmetry (the octopus's arms).
//!
//! "Equal" is exact on the shape of the tree: two rooted trees are
//! isomorphic when their AHU canonical labels agree. On top of the shape,
//! the normalized weights of corresponding arcs must agree within
//! [`SymmetryOptions::weight_tolerance`], so that a leg is not the twin of a
//! tail of the same shape.
//!
//! The seed walks from the source of the field, which it puts on the head
//! by hand. Our automatic source may sit on a hand or a foot, from where no
//! symmetry is seen: [`detect_symmetry_from_best_leaf`] walks from every
//! leaf and keeps the walk that finds the most symmetry (the head or the
//! tail): the most nodes in symmetric classes, two per twin pair and one
//! per member of a rotational class, then the most twin pairs.
//!
//! Beyond the seed, where the walk would stop: the short saddle-saddle
//! arcs down the axis are contracted and the subtrees hanging from the
//! whole chain compared ([`SymmetryOptions::axis_merge`]: a biped's arms
//! leave the torso at two saddles a little apart), and at the first saddle
//! light single bumps are passed over ([`SymmetryOptions::ornament`]).
//! A class found over a chain is reported at the chain node its deepest
//! member hangs from; its arcs may hang from other chain nodes.
//!
//! Graphs with loops (genus > 0) are walked through a breadth-first spanning
//! tree from the root; the arcs left out do not take part.
//!
//! Cost: O(N log N) for N nodes (labels are interned in a map).

use std::collections::BTreeMap;

/// Options of [`detect_symmetry`].
#[derive(Clone, Debug, PartialEq)]
pub struct SymmetryOptions {
    /// Largest difference between the normalized weights of corresponding
    /// arcs of two subtrees that are still twins. Default: 0.05.
    pub weight_tolerance: f64,
    /// In [`detect_symmetry_from_best_leaf`]: walk from the leaf that finds
    /// the most symmetry when it finds more than the given source (a source
    /// on a hand or a foot sees no symmetry; the head or the tail does).
    /// Default: true.
    pub best_leaf: bool,
    /// Where the walk would stop (not exactly one unpaired subtree), the
    /// saddle-saddle arcs of normalized weight at most this, going down
    /// the axis, are contracted: the subtrees hanging from the whole chain
    /// are compared. A biped's arms leave the torso at two saddles a
    /// little apart (alec_homer 0.013, the knight 0.021 apart); beta
    /// (0.01) did not merge them. 0 turns it off. Default: 0.04.
    pub axis_merge: f64,
    /// Where the walk would still stop at the first saddle from the root:
    /// when all unpaired subtrees but the heaviest are single arcs (bumps
    /// at a head's neck: hair, a nose, a pommel; the knight's weighs 0.07
    /// of the body) weighing together at most this fraction of the
    /// heaviest, the axis goes on into the heaviest. Further down, and in
    /// [`detect_symmetry_from_best_leaf`] from other leaves than the
    /// source, it is not used: there it let walks wander into any heavy
    /// subtree (a teapot became a quadruped). 0 turns it off.
    /// Default: 0.15.
    pub ornament: f64,
}

impl Default for SymmetryOptions {
    fn default() -> Self {
        SymmetryOptions {
            weight_tolerance: 0.05,
            best_leaf: true,
            axis_merge: 0.04,
            ornament: 0.15,
        }
    }
}

/// A class of equal subtrees hanging from one node.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SymmetryClass {
    /// The node they hang from (over a contracted chain, see
    /// [`SymmetryOptions::axis_merge`], the node of the deepest member).
    pub node: usize,
    /// The first arc of each subtree, in arc order.
    pub arcs: Vec<usize>,
}

/// The symmetry found by [`detect_symmetry`].
#[derive(Clone, Debug, PartialEq, Default, serde::Serialize)]
pub struct Symmetry {
    /// Nodes on the axis, from the root.
    pub axis_nodes: Vec<usize>,
    /// Arcs on the axis, from the root.
    pub axis_arcs: Vec<usize>,
    /// Classes of two equal subtrees hanging from axis nodes.
    pub mirror: Vec<SymmetryClass>,
    /// Classes of more than two equal subtrees (rotational symmetry).
    pub rotational: Vec<SymmetryClass>,
    /// Pairs of twin nodes (smaller index first) matched through the
    /// canonical isomorphism of the two subtrees of each mirror class.
    pub twin_nodes: Vec<(usize, usize)>,
    /// Pairs of twin arcs, as for the nodes.
    pub twin_arcs: Vec<(usize, usize)>,
}

struct Tree {
    /// Per node: (child, arc) pairs, in arc order.
    children: Vec<Vec<(usize, usize)>>,
    /// Canonical shape label per node.
    label: Vec<u32>,
    /// Normalized weight per arc.
    weight: Vec<f64>,
}

impl Tree {
    /// Children sorted canonically: by shape label, then by weight signature.
    fn canonical_children(&self, n: usize) -> Vec<(usize, usize)> {
        let mut c = self.children[n].clone();
        c.sort_by(|x, y| {
            self.label[x.0]
                .cmp(&self.label[y.0])
                .then_with(|| self.total(x.0, x.1).total_cmp(&self.total(y.0, y.1)))
                .then(x.1.cmp(&y.1))
        });
        c
    }

    fn total(&self, n: usize, arc: usize) -> f64 {
        self.weight[arc]
            + self.children[n]
                .iter()
                .map(|&(c, a)| self.total(c, a))
                .sum::<f64>()
    }

    /// Weights of the subtree through `arc` into `n`, in canonical order.
    fn signature(&self, n: usize, arc: usize, out: &mut Vec<f64>) {
        out.push(self.weight[arc]);
        for (c, a) in self.canonical_children(n) {
            self.signature(c, a, out);
        }
    }

    /// Pairs corresponding nodes and arcs of two isomorphic subtrees.
    fn match_subtrees(
        &self,
        (n1, a1): (usize, usize),
        (n2, a2): (usize, usize),
        nodes: &mut Vec<(usize, usize)>,
        arcs: &mut Vec<(usize, usize)>,
    ) {
        nodes.push((n1.min(n2), n1.max(n2)));
        arcs.push((a1.min(a2), a1.max(a2)));
        let c1 = self.canonical_children(n1);
        let c2 = self.canonical_children(n2);
        for (x, y) in c1.into_iter().zip(c2) {
            self.match_subtrees(x, y, nodes, arcs);
        }
    }

    fn equal(&self, x: (usize, usize), y: (usize, usize), tol: f64) -> bool {
        if self.label[x.0] != self.label[y.0] {
            return false;
        }
        let (mut sx, mut sy) = (Vec::new(), Vec::new());
        self.signature(x.0, x.1, &mut sx);
        self.signature(y.0, y.1, &mut sy);
        sx.len() == sy.len() && sx.iter().zip(&sy).all(|(a, b)| (a - b).abs() <= tol)
    }
}

/// Splits a class of three or more subtrees where the sorted total weights
/// show one gap much wider than the others: a neck a little heavier than
/// two equal legs is within the tolerance of both, but the legs are twins
/// and the neck continues the axis. Arms of nearly equal weights (the
/// octopus) have no dominant gap and stay one rotational class.
fn split_at_gaps(
    tree: &Tree,
    classes: Vec<Vec<(usize, usize)>>,
    tol: f64,
) -> Vec<Vec<(usize, usize)>> {
    let mut out = Vec::new();
    let mut todo = classes;
    todo.reverse();
    while let Some(mut c) = todo.pop() {
        if c.len() < 3 {
            out.push(c);
            continue;
        }
        let key = |x: &(usize, usize)| tree.total(x.0, x.1);
        c.sort_by(|x, y| key(x).total_cmp(&key(y)).then(x.1.cmp(&y.1)));
        let gaps: Vec<f64> = c.windows(2).map(|w| key(&w[1]) - key(&w[0])).collect();
        let (at, widest) =
            gaps.iter()
                .copied()
                .enumerate()
                .fold(
                    (0, f64::NEG_INFINITY),
                    |b, (i, g)| if g > b.1 { (i, g) } else { b },
                );
        let others = gaps
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != at)
            .map(|(_, &g)| g)
            .fold(0.0, f64::max);
        if widest > 0.1 * tol && widest > 3.0 * others {
            let hi = c.split_off(at + 1);
            // Arc order inside each part, as the classes were built.
            let mut lo = c;
            let mut hi = hi;
            lo.sort_by_key(|x| x.1);
            hi.sort_by_key(|x| x.1);
            todo.push(hi);
            todo.push(lo);
        } else {
            c.sort_by_key(|x| x.1);
            out.push(c);
        }
    }
    out
}

/// One step of the walk: the chain of axis nodes whose hanging subtrees
/// were compared (`[cur]` without contraction), their classes, the node
/// each member hangs from (by its arc), and where the axis goes on.
struct Step {
    chain: Vec<usize>,
    classes: Vec<Vec<(usize, usize)>>,
    parent: BTreeMap<usize, usize>,
    next: Option<(usize, usize)>,
}

/// The subtrees hanging from `chain` (each node's children but the next
/// chain node), sorted into classes of equal subtrees.
fn step_over(tree: &Tree, chain: &[usize], tol: f64) -> Step {
    let mut parent = BTreeMap::new();
    let mut kids = Vec::new();
    for (i, &n) in chain.iter().enumerate() {
        for k in tree.canonical_children(n) {
            if chain.get(i + 1) != Some(&k.0) {
                parent.insert(k.1, n);
                kids.push(k);
            }
        }
    }
    let mut classes: Vec<Vec<(usize, usize)>> = Vec::new();
    for k in kids {
        match classes.iter_mut().find(|c| tree.equal(c[0], k, tol)) {
            Some(c) => c.push(k),
            None => classes.push(vec![k]),
        }
    }
    Step {
        chain: chain.to_vec(),
        classes: split_at_gaps(tree, classes, tol),
        parent,
        next: None,
    }
}

/// Where the axis goes on from a step: the one unpaired subtree, or with
/// `ornament > 0` the heaviest when all other unpaired ones are single
/// arcs lighter together than `ornament` times it. It must hang from the
/// chain's last node.
fn next_of(tree: &Tree, st: &Step, ornament: f64) -> Option<(usize, usize)> {
    let singles: Vec<(usize, usize)> = st
        .classes
        .iter()
        .filter(|c| c.len() == 1)
        .map(|c| c[0])
        .collect();
    let next = match singles.len() {
        0 => None,
        1 => Some(singles[0]),
        _ if ornament > 0.0 => {
            let total = |x: &(usize, usize)| tree.total(x.0, x.1);
            let heavy = singles
                .iter()
                .copied()
                .max_by(|x, y| total(x).total_cmp(&total(y)).then(y.1.cmp(&x.1)))?;
            let rest: f64 = singles.iter().filter(|&&x| x != heavy).map(total).sum();
            let bumps = singles
                .iter()
                .all(|&x| x == heavy || tree.children[x.0].is_empty());
            (bumps && rest <= ornament * total(&heavy)).then_some(heavy)
        }
        _ => None,
    }?;
    (st.parent.get(&next.1) == st.chain.last()).then_some(next)
}

/// The walk's step at `cur`: the plain comparison of the subtrees of
/// `cur` when exactly one is unpaired (the seed's rule); else the chain of
/// short saddle-saddle arcs down from `cur` ([`SymmetryOptions::axis_merge`],
/// longest first), then the ornaments ([`SymmetryOptions::ornament`]),
/// plain then contracted; else the plain step, which ends the axis.
fn walk_step(tree: &Tree, cur: usize, opts: &SymmetryOptions) -> Step {
    let tol = opts.weight_tolerance;
    let mut plain = step_over(tree, &[cur], tol);
    plain.next = next_of(tree, &plain, 0.0);
    if plain.next.is_some() {
        return plain;
    }
    // The chain: one short arc to a saddle at a time, while unique.
    let mut chain = vec![cur];
    if opts.axis_merge > 0.0 {
        loop {
            let x = *chain.last().expect("non-empty chain");
            let short: Vec<usize> = tree.children[x]
                .iter()
                .filter(|&&(c, a)| {
                    !tree.children[c].is_empty() && tree.weight[a] <= opts.axis_merge
                })
                .map(|&(c, _)| c)
                .collect();
            match short[..] {
                [c] => chain.push(c),
                _ => break,
            }
        }
    }
    let chains: Vec<&[usize]> = (2..=chain.len()).rev().map(|l| &chain[..l]).collect();
    for &c in &chains {
        let mut st = step_over(tree, c, tol);
        st.next = next_of(tree, &st, 0.0);
        if st.next.is_some() {
            return st;
        }
    }
    for c in std::iter::once(&chain[..1]).chain(chains.iter().copied()) {
        let mut st = step_over(tree, c, tol);
        st.next = next_of(tree, &st, opts.ornament);
        if st.next.is_some() {
            return st;
        }
    }
    plain
}

/// How much symmetry a walk found: the nodes in symmetric classes first
/// (two per twin pair, one per member of a rotational class), then twin
/// pairs, then members of rotational classes, then the length of the axis.
///
/// Counting both kinds of class alike makes the choice of walk stable where
/// a few light tips sit on the edge of the gap rule ([`split_at_gaps`]):
/// odedstein_armadillo's snout and ears (weights 0.017, 0.030, 0.062
/// directly, 0.022, 0.029, 0.069 through the proxy) are one rotational
/// class on one path and a pair plus a single on the other. With twin pairs
/// first, the walk from the source lost to the walk from an ear on the
/// direct path only, and the skeletons' axes (2 nodes against 3), merged
/// saddles and roots differed.
fn score(s: &Symmetry) -> (usize, usize, usize, usize) {
    (
        2 * s.twin_nodes.len() + s.rotational.iter().map(|c| c.arcs.len()).sum::<usize>(),
        s.twin_nodes.len(),
        s.rotational.iter().map(|c| c.arcs.len()).sum(),
        s.axis_nodes.len(),
    )
}

/// [`detect_symmetry`] from `source`, or, when
/// [`SymmetryOptions::best_leaf`] is set, from the leaf (a node of one
/// arc) whose walk finds strictly more symmetry (its score: more nodes in
/// symmetric classes, then more twin pairs, then more rotational members,
/// then a longer axis; ties go to the source, then to
/// the smaller node id). Cost: one walk per leaf, O(L N log N).
///
/// ```
/// use reebrig::embed::symmetry::{detect_symmetry_from_best_leaf, SymmetryOptions};
/// // The quadruped of `detect_symmetry`'s example, walked from a hind foot (7):
/// let arcs = [(0, 1), (1, 2), (2, 3), (1, 4), (1, 5), (2, 6), (2, 7)];
/// let w = [0.2, 0.4, 0.3, 0.35, 0.35, 0.4, 0.4];
/// let s = detect_symmetry_from_best_leaf(8, &arcs, &w, 7, &SymmetryOptions::default());
/// assert_eq!(s.twin_nodes, vec![(4, 5), (6, 7)]);
/// ```
pub fn detect_symmetry_from_best_leaf(
    nodes: usize,
    arcs: &[(usize, usize)],
    weights: &[f64],
    source: usize,
    opts: &SymmetryOptions,
) -> Symmetry {
    let mut best = detect_symmetry(nodes, arcs, weights, source, opts);
    if !opts.best_leaf {
        return best;
    }
    let mut degree = vec![0usize; nodes];
    for &(a, b) in arcs {
        if a < nodes && b < nodes {
            degree[a] += 1;
            degree[b] += 1;
        }
    }
    // Ornaments only from the source: from a hand, the fingers would be
    // bumps and the walk would go on up the arm.
    let others = SymmetryOptions {
        ornament: 0.0,
        ..opts.clone()
    };
    for leaf in (0..nodes).filter(|&n| degree[n] == 1 && n != source) {
        let s = detect_symmetry(nodes, arcs, weights, leaf, &others);
        if score(&s) > score(&best) {
            best = s;
        }
    }
    best
}

/// Detects the symmetry axis from `root` of a graph given by its node count,
/// its arcs (as node pairs, any direction) and their normalized weights.
///
/// `root` is normally the source node (a leaf). Returns an empty axis when
/// `root` is out of range.
///
/// ```
/// use reebrig::embed::symmetry::{detect_symmetry, SymmetryOptions};
/// // head 0 - neck saddle 1 - pelvis saddle 2 - tail 3; arms 4, 5 at 1; legs 6, 7 at 2.
/// let arcs = [(0, 1), (1, 2), (2, 3), (1, 4), (1, 5), (2, 6), (2, 7)];
/// let w = [0.2, 0.4, 0.3, 0.35, 0.35, 0.4, 0.4];
/// let s = detect_symmetry(8, &arcs, &w, 0, &SymmetryOptions::default());
/// assert_eq!(s.axis_nodes, vec![0, 1, 2, 3]);
/// assert_eq!(s.twin_nodes, vec![(4, 5), (6, 7)]);
/// ```
pub fn detect_symmetry(
    nodes: usize,
    arcs: &[(usize, usize)],
    weights: &[f64],
    root: usize,
    opts: &SymmetryOptions,
) -> Symmetry {
    if root >= nodes {
        return Symmetry::default();
    }
    // Breadth-first spanning tree from the root.
    let mut adj = vec![Vec::new(); nodes];
    for (i, &(a, b)) in arcs.iter().enumerate() {
        adj[a].push((b, i));
        adj[b].push((a, i));
    }
    let mut children = vec![Vec::new(); nodes];
    let mut seen = vec![false; nodes];
    let mut order = vec![root];
    seen[root] = true;
    let mut head = 0;
    while head < order.len() {
        let n = order[head];
        head += 1;
        for &(m, a) in &adj[n] {
            if !seen[m] {
                seen[m] = true;
                children[n].push((m, a));
                order.push(m);
            }
        }
    }
    // AHU labels, bottom-up.
    let mut label = vec![0u32; nodes];
    let mut intern: BTreeMap<Vec<u32>, u32> = BTreeMap::new();
    for &n in order.iter().rev() {
        let mut key: Vec<u32> = children[n].iter().map(|&(c, _)| label[c]).collect();
        key.sort_unstable();
        let next = intern.len() as u32;
        label[n] = *intern.entry(key).or_insert(next);
    }
    let tree = Tree {
        children,
        label,
        weight: weights.to_vec(),
    };

    let mut sym = Symmetry {
        axis_nodes: vec![root],
        ..Symmetry::default()
    };
    let mut cur = root;
    // The root is a leaf: its single child starts the axis. A root with
    // several children is itself a branching node of the axis.
    loop {
        // Ornaments only at the first saddle from the root (a head's
        // neck: a hat, a nose, a pommel); further down they let walks
        // wander into any heavy subtree.
        let first = sym.axis_nodes.len() <= 2;
        let step = if first {
            walk_step(&tree, cur, opts)
        } else {
            walk_step(
                &tree,
                cur,
                &SymmetryOptions {
                    ornament: 0.0,
                    ..opts.clone()
                },
            )
        };
        let chain = &step.chain;
        for c in step.classes.iter().filter(|c| c.len() >= 2) {
            let mut arcs: Vec<usize> = c.iter().map(|x| x.1).collect();
            arcs.sort_unstable();
            // The node of the class: where its member deepest down the
            // chain hangs from (the only one without contraction).
            let node = c
                .iter()
                .filter_map(|x| step.parent.get(&x.1).copied())
                .max_by_key(|n| chain.iter().position(|m| m == n))
                .unwrap_or(cur);
            let class = SymmetryClass { node, arcs };
            if c.len() == 2 {
                tree.match_subtrees(c[0], c[1], &mut sym.twin_nodes, &mut sym.twin_arcs);
                sym.mirror.push(class);
            } else {
                sym.rotational.push(class);
            }
        }
        // The contracted chain joins the axis.
        for w in chain.windows(2) {
            let arc = tree.children[w[0]]
                .iter()
                .find(|x| x.0 == w[1])
                .map(|x| x.1)
                .expect("a chain follows tree arcs");
            sym.axis_arcs.push(arc);
            sym.axis_nodes.push(w[1]);
        }
        let Some((next, arc)) = step.next else {
            break;
        };
        sym.axis_arcs.push(arc);
        sym.axis_nodes.push(next);
        cur = next;
    }
    sym.twin_nodes.sort_unstable();
    sym.twin_arcs.sort_unstable();
    sym
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A graph's arcs and their weights.
    type Fixture = (&'static [(usize, usize)], &'static [f64]);

    /// [`detect_symmetry`] from node 0 with the default options.
    fn detect(nodes: usize, arcs: &[(usize, usize)], weights: &[f64]) -> Symmetry {
        detect_symmetry(nodes, arcs, weights, 0, &SymmetryOptions::default())
    }

    /// `s`, found on a graph whose nodes were renamed by `perm`, has the
    /// axis and the twin nodes of the original graph, renamed.
    fn assert_relabelled(s: &Symmetry, perm: &[usize], axis: &[usize], twins: &[(usize, usize)]) {
        let axis: Vec<usize> = axis.iter().map(|&n| perm[n]).collect();
        assert_eq!(s.axis_nodes, axis);
        let mut twins: Vec<(usize, usize)> = twins
            .iter()
            .map(|&(a, b)| (perm[a].min(perm[b]), perm[a].max(perm[b])))
            .collect();
        twins.sort_unstable();
        assert_eq!(s.twin_nodes, twins);
    }

    /// A quadruped graph: head 0, shoulders 1, pelvis 2, tail 3, front legs
    /// 4 and 5, hind legs 6 and 7.
    const QUADRUPED: Fixture = (
        &[(0, 1), (1, 2), (2, 3), (1, 4), (1, 5), (2, 6), (2, 7)],
        &[0.2, 0.4, 0.3, 0.35, 0.36, 0.4, 0.41],
    );

    #[test]
    fn quadruped_axis_and_twins() {
        let (arcs, w) = QUADRUPED;
        let s = detect(8, arcs, w);
        assert_eq!(s.axis_nodes, vec![0, 1, 2, 3]);
        assert_eq!(s.axis_arcs, vec![0, 1, 2]);
        assert_eq!(s.twin_nodes, vec![(4, 5), (6, 7)]);
        assert_eq!(s.mirror.len(), 2);
        assert!(s.rotational.is_empty());
    }

    #[test]
    fn relabelling_nodes_and_arcs_gives_the_same_symmetry() {
        let (arcs, w) = QUADRUPED;
        // Permute node ids and arc order.
        let perm = [5, 2, 7, 0, 1, 3, 6, 4];
        let mut pa: Vec<(usize, (usize, usize), f64)> = arcs
            .iter()
            .zip(w)
            .enumerate()
            .map(|(i, (&(a, b), &x))| (i, (perm[b], perm[a]), x))
            .collect();
        pa.reverse();
        let arcs2: Vec<(usize, usize)> = pa.iter().map(|x| x.1).collect();
        let w2: Vec<f64> = pa.iter().map(|x| x.2).collect();
        let s = detect_symmetry(8, &arcs2, &w2, perm[0], &SymmetryOptions::default());
        assert_relabelled(&s, &perm, &[0, 1, 2, 3], &[(4, 5), (6, 7)]);
    }

    #[test]
    fn weights_break_false_twins() {
        // A tail as light as a leg of the same shape is not its twin when the
        // weights differ beyond the tolerance: here a pelvis with a leg and
        // a much longer tail; the axis continues into neither (two singles).
        let arcs = vec![(0, 1), (1, 2), (1, 3)];
        let w = vec![0.3, 0.2, 0.6];
        let s = detect(4, &arcs, &w);
        assert!(s.twin_nodes.is_empty());
        assert_eq!(s.axis_nodes, vec![0, 1]);
        // With a huge tolerance they become twins.
        let s = detect_symmetry(
            4,
            &arcs,
            &w,
            0,
            &SymmetryOptions {
                weight_tolerance: 1.0,
                ..SymmetryOptions::default()
            },
        );
        assert_eq!(s.twin_nodes, vec![(2, 3)]);
    }

    #[test]
    fn a_neck_a_little_heavier_than_the_legs_is_not_their_triplet() {
        // Tail 0 -> pelvis 1 (hind legs 2, 3) -> chest 4 with front legs 5,
        // 6 and the neck-head 7, all within the tolerance of each other.
        let arcs = vec![(0, 1), (1, 2), (1, 3), (1, 4), (4, 5), (4, 6), (4, 7)];
        let w = vec![0.3, 0.35, 0.351, 0.4, 0.3, 0.301, 0.34];
        let s = detect(8, &arcs, &w);
        assert!(s.rotational.is_empty(), "{:?}", s.rotational);
        assert_eq!(s.twin_nodes, vec![(2, 3), (5, 6)]);
        assert_eq!(s.axis_nodes, vec![0, 1, 4, 7]);
        // Without the gap (a neck as heavy as the legs) the three are one
        // rotational class and the axis stops at the chest.
        let w = vec![0.3, 0.35, 0.351, 0.4, 0.3, 0.301, 0.302];
        let s = detect(8, &arcs, &w);
        assert_eq!(s.rotational.len(), 1);
        assert_eq!(s.axis_nodes, vec![0, 1, 4]);
    }

    /// A biped from the head, as alec_homer: head 0 - neck saddle 1 with
    /// the left arm 2; a short arc to saddle 3 with the right arm 4 and the
    /// torso to the crotch 5, legs 6 and 7.
    const BIPED_ARMS_APART: Fixture = (
        &[(0, 1), (1, 2), (1, 3), (3, 4), (3, 5), (5, 6), (5, 7)],
        &[0.57, 0.011, 0.013, 0.036, 0.19, 0.19, 0.217],
    );

    #[test]
    fn arms_at_two_close_saddles_are_twins() {
        let (arcs, w) = BIPED_ARMS_APART;
        let s = detect(8, arcs, w);
        assert_eq!(s.axis_nodes, vec![0, 1, 3, 5]);
        assert_eq!(s.axis_arcs, vec![0, 2, 4]);
        assert_eq!(s.twin_nodes, vec![(2, 4), (6, 7)]);
        // The arms' class sits at the deeper saddle; its arcs are 1 and 3.
        assert_eq!(
            s.mirror[0],
            SymmetryClass {
                node: 3,
                arcs: vec![1, 3]
            }
        );
        // Without contraction (nor bumps) the axis stops at the neck (two
        // singles).
        let off = SymmetryOptions {
            axis_merge: 0.0,
            ornament: 0.0,
            ..SymmetryOptions::default()
        };
        let s = detect_symmetry(8, arcs, w, 0, &off);
        assert_eq!(s.axis_nodes, vec![0, 1]);
        assert!(s.twin_nodes.is_empty());
        // An arc between the saddles heavier than axis_merge is not
        // contracted: the arms are no twins (the light left arm is passed
        // over as a bump at the first saddle, and the walk stops at 3).
        let mut heavy = w.to_vec();
        heavy[2] = 0.05;
        let s = detect(8, arcs, &heavy);
        assert_eq!(s.axis_nodes, vec![0, 1, 3]);
        assert!(s.twin_nodes.is_empty());
    }

    #[test]
    fn contraction_and_relabelling_commute() {
        let (arcs, w) = BIPED_ARMS_APART;
        let perm = [6, 3, 0, 7, 1, 5, 2, 4];
        let arcs2: Vec<(usize, usize)> = arcs.iter().map(|&(a, b)| (perm[b], perm[a])).collect();
        let s = detect_symmetry(8, &arcs2, w, perm[0], &SymmetryOptions::default());
        assert_relabelled(&s, &perm, &[0, 1, 3, 5], &[(2, 4), (6, 7)]);
    }

    #[test]
    fn a_bump_at_the_neck_is_passed_over_but_not_further_down() {
        // Head 0 - neck 1 with a bump 2 (0.07 of the body); shoulders 3
        // with arms 4, 5; crotch 6 with legs 7, 8.
        let arcs = vec![
            (0, 1),
            (1, 2),
            (1, 3),
            (3, 4),
            (3, 5),
            (3, 6),
            (6, 7),
            (6, 8),
        ];
        let w = vec![0.4, 0.07, 0.1, 0.16, 0.17, 0.18, 0.23, 0.25];
        let s = detect(9, &arcs, &w);
        assert_eq!(s.axis_nodes, vec![0, 1, 3, 6]);
        assert_eq!(s.twin_nodes, vec![(4, 5), (7, 8)]);
        let off = SymmetryOptions {
            ornament: 0.0,
            ..SymmetryOptions::default()
        };
        assert_eq!(
            detect_symmetry(9, &arcs, &w, 0, &off).axis_nodes,
            vec![0, 1]
        );
        // A bump as heavy as a third of the body is a limb: the axis stops.
        let mut big = w.clone();
        big[1] = 0.4;
        let s = detect(9, &arcs, &big);
        assert_eq!(s.axis_nodes, vec![0, 1]);
        // The same bump further down (not at the first saddle) stops the
        // walk there: head 0 - shoulders 1 with arms 4, 5 - belly 3 with
        // the bump 2 - crotch 6.
        let arcs = vec![
            (0, 1),
            (1, 4),
            (1, 5),
            (1, 3),
            (3, 2),
            (3, 6),
            (6, 7),
            (6, 8),
        ];
        let w = vec![0.4, 0.16, 0.17, 0.1, 0.07, 0.18, 0.23, 0.25];
        let s = detect(9, &arcs, &w);
        assert_eq!(s.axis_nodes, vec![0, 1, 3]);
    }

    /// odedstein_armadillo's first pass (from its left hand, 0), as the
    /// direct path and the proxy weigh it: saddle 3 with the ears 1 and 4
    /// and the snout 2, light and within the tolerance of each other, and
    /// the body down to saddle 5.
    fn armadillo(ears_and_snout: [f64; 3]) -> (Vec<(usize, usize)>, Vec<f64>) {
        let [e1, s, e4] = ears_and_snout;
        let arcs = vec![
            (0, 3),
            (1, 3),
            (2, 3),
            (3, 5),
            (3, 4),
            (5, 6),
            (5, 8),
            (6, 7),
            (6, 10),
            (6, 9),
            (10, 11),
            (10, 12),
        ];
        let w = vec![
            0.5868, e1, s, 0.0899, e4, 0.0504, 0.1757, 0.0391, 0.1971, 0.1796, 0.0651, 0.0758,
        ];
        (arcs, w)
    }

    #[test]
    fn the_best_walk_does_not_depend_on_how_light_tips_are_classed() {
        // Direct: the three light tips have no dominant gap (one rotational
        // class); proxy: ear 1 splits off (a pair of the snout and ear 4).
        let (arcs, direct) = armadillo([0.0618, 0.0171, 0.0298]);
        let (_, proxy) = armadillo([0.0687, 0.0223, 0.0285]);
        let opts = SymmetryOptions::default();
        let d = detect_symmetry_from_best_leaf(13, &arcs, &direct, 0, &opts);
        let p = detect_symmetry_from_best_leaf(13, &arcs, &proxy, 0, &opts);
        assert_eq!(d.rotational.len(), 1, "{d:?}");
        assert_eq!(p.mirror.len(), 1, "{p:?}");
        // The same walk, from the source, on both: the same axis.
        assert_eq!(d.axis_nodes, vec![0, 3, 5]);
        assert_eq!(p.axis_nodes, d.axis_nodes);
        // The walk from ear 1 pairs the other two tips too, but covers two
        // nodes against the source's three (direct) or ties and has the
        // shorter axis (proxy).
        let from_ear = detect_symmetry(
            13,
            &arcs,
            &direct,
            1,
            &SymmetryOptions {
                ornament: 0.0,
                ..opts.clone()
            },
        );
        assert_eq!(from_ear.twin_nodes, vec![(2, 4)]);
        assert!(score(&from_ear) < score(&d));
    }

    #[test]
    fn octopus_is_rotational() {
        // Head 0 -> body saddle 1 with 8 equal arms.
        let mut arcs = vec![(0, 1)];
        let mut w = vec![0.3];
        for k in 0..8 {
            arcs.push((1, 2 + k));
            w.push(0.5 + 0.001 * k as f64);
        }
        let s = detect(10, &arcs, &w);
        assert_eq!(s.rotational.len(), 1);
        assert_eq!(s.rotational[0].arcs.len(), 8);
        assert_eq!(s.axis_nodes, vec![0, 1]);
    }

    #[test]
    fn shape_matters_not_only_depth_and_degree() {
        // Two subtrees with the same depth and root degree but different
        // shapes: the seed's heuristic would call them equal; AHU does not.
        // Root 0 - 1; from 1: subtree A = 2 -> {4 -> {6, 7}, 5}, subtree B =
        // 3 -> {8 -> {10, 11}, 9 -> {12, 13}}.
        let arcs = vec![
            (0, 1),
            (1, 2),
            (1, 3),
            (2, 4),
            (2, 5),
            (4, 6),
            (4, 7),
            (3, 8),
            (3, 9),
            (8, 10),
            (8, 11),
            (9, 12),
            (9, 13),
        ];
        let w = vec![0.1; arcs.len()];
        let s = detect(14, &arcs, &w);
        assert!(s.mirror.iter().all(|c| c.node != 1));
        assert!(!s.twin_nodes.contains(&(2, 3)));
        // Two different subtrees: two singles, the axis stops at node 1.
        assert_eq!(s.axis_nodes, vec![0, 1]);
    }
}
