//! Limb pairs by geometry, where the symmetry walk found fewer than two:
//! the axis from the head to the pelvis and the two pairs of limbs on it,
//! read from the positions of the simplified graph's nodes.
//!
//! The walk ([`crate::embed::symmetry`]) pairs subtrees of exactly the
//! same shape and weights. On the characters artists make it often finds
//! one pair or none: a hand has four fingers on one side and five on the
//! other, clothes and pieces welded into the proxy add loops to the torso
//! and move the saddles where the arms leave it, so the two arms' arcs
//! differ in weight (on the artist-rigged set 10 of 14 bipeds had no
//! frame). Here two limbs are a pair when they look alike in space:
//! - the graph is read as a tree from the head (breadth first; the arcs
//!   that close loops are left out);
//! - each subtree hanging from a node reaches as far as its leaf farthest
//!   from that node; two subtrees of one node pair when their reaches
//!   agree within [`REACH_TOLERANCE`] and their far leaves lie at the same
//!   distance from the head within [`HEAD_TOLERANCE`] (mirror images of
//!   each other across a plane through the head); or, whatever their
//!   reaches, when those distances agree within [`TWIN_TOLERANCE`] (the
//!   node is a saddle off the plane of symmetry, so its reaches to two
//!   mirror hands differ: mech_george's 4.06 and 2.20, 3.17 and 3.17 from
//!   the head);
//! - the frame is the two nodes, one below the other from the head, whose
//!   pairs reach farthest (the shorter pair's reach is maximised): the
//!   shoulders nearer the head, the pelvis further; the axis runs from the
//!   head through both and on into the longest other subtree of the
//!   pelvis (a tail).
//!
//! A shape with rotational symmetry (an octopus's arms) is read here only
//! when the limbs that pair are far longer than its rotational classes
//! ([`super::frame`]): any two of an octopus's arms would pair.

use super::MorphologyInput;
use crate::mesh::vec3;

/// Two subtrees pair when their reaches differ by at most this fraction
/// of the longer.
const REACH_TOLERANCE: f64 = 0.25;

/// Two subtrees pair when their far leaves' distances from the head
/// differ by at most this fraction of the longer.
const HEAD_TOLERANCE: f64 = 0.2;

/// Two subtrees pair whatever their reaches when their far leaves'
/// distances from the head differ by at most this fraction of the longer
/// (at 0.05 a stegosaurus's back plates and female_dress's skirt pair).
const TWIN_TOLERANCE: f64 = 0.02;

/// An axis node with a pair of limbs (their first arcs) and no odd arc,
/// as [`super::frame`] reads them.
pub(super) type Pair = (usize, [usize; 2], Option<usize>);

/// The graph as a tree from the head.
struct Tree {
    /// Per node: its parent node and the arc to it.
    parent: Vec<Option<(usize, usize)>>,
    /// Per node: (child, arc).
    children: Vec<Vec<(usize, usize)>>,
}

impl Tree {
    fn new(input: &MorphologyInput<'_>, head: usize) -> Tree {
        let s = input.simplified;
        let n = s.nodes.len();
        let mut adj = vec![Vec::new(); n];
        for (i, a) in s.arcs.iter().enumerate() {
            if a.from < n && a.to < n && a.from != a.to {
                adj[a.from].push((a.to, i));
                adj[a.to].push((a.from, i));
            }
        }
        let mut parent = vec![None; n];
        let mut children = vec![Vec::new(); n];
        let mut seen = vec![false; n];
        let mut queue = std::collections::VecDeque::from([head]);
        seen[head] = true;
        while let Some(x) = queue.pop_front() {
            for &(y, arc) in &adj[x] {
                if !seen[y] {
                    seen[y] = true;
                    parent[y] = Some((x, arc));
                    children[x].push((y, arc));
                    queue.push_back(y);
                }
            }
        }
        Tree { parent, children }
    }

    /// The leaves of the subtree of `n` (itself when it has no child).
    fn leaves(&self, n: usize, out: &mut Vec<usize>) {
        if self.children[n].is_empty() {
            out.push(n);
        }
        for &(c, _) in &self.children[n] {
            self.leaves(c, out);
        }
    }

    /// Whether `a` lies on the path from the root to `b` (or is `b`).
    fn is_ancestor(&self, a: usize, mut b: usize) -> bool {
        loop {
            if a == b {
                return true;
            }
            match self.parent[b] {
                Some((p, _)) => b = p,
                None => return false,
            }
        }
    }

    /// The nodes and arcs from the root down to `n`.
    fn path_to(&self, mut n: usize) -> (Vec<usize>, Vec<usize>) {
        let (mut nodes, mut arcs) = (vec![n], Vec::new());
        while let Some((p, arc)) = self.parent[n] {
            nodes.push(p);
            arcs.push(arc);
            n = p;
        }
        nodes.reverse();
        arcs.reverse();
        (nodes, arcs)
    }
}

/// Where node `n` sits inside the body: its joint (a contour centre; the
/// node's own vertex is on the surface, a saddle's often to one side),
/// else its vertex.
fn centre(input: &MorphologyInput<'_>, n: usize) -> [f64; 3] {
    super::joint_of_node(input.embedded, n).map_or_else(
        || input.position(n),
        |j| input.embedded.skeleton.joints()[j].position,
    )
}

/// A subtree hanging from a node: its first arc, its child node, its far
/// leaf and its reach.
#[derive(Clone, Copy)]
struct Branch {
    arc: usize,
    child: usize,
    far: usize,
    reach: f64,
}

/// The subtrees hanging from node `n`, each with its leaf farthest from
/// `n` (ties: the smaller node id) and that distance; `at` holds the
/// nodes' centres.
fn branches(tree: &Tree, at: &[[f64; 3]], n: usize) -> Vec<Branch> {
    tree.children[n]
        .iter()
        .map(|&(child, arc)| {
            let mut leaves = Vec::new();
            tree.leaves(child, &mut leaves);
            let d = |m: usize| vec3::dist(at[n], at[m]);
            let far = leaves
                .into_iter()
                .max_by(|&x, &y| d(x).total_cmp(&d(y)).then(y.cmp(&x)))
                .unwrap_or(child);
            Branch {
                arc,
                child,
                far,
                reach: d(far),
            }
        })
        .collect()
}

/// The best pair of limbs at node `n`: the two branches that pair (see the
/// module doc) whose shorter reach is the longest.
fn best_pair(tree: &Tree, at: &[[f64; 3]], head: usize, n: usize) -> Option<(f64, [Branch; 2])> {
    let branches = branches(tree, at, n);
    let alike = |x: f64, y: f64, tol: f64| (x - y).abs() <= tol * x.max(y);
    let mut best: Option<(f64, [Branch; 2])> = None;
    for (i, x) in branches.iter().enumerate() {
        for y in &branches[i + 1..] {
            let (hx, hy) = (
                vec3::dist(at[head], at[x.far]),
                vec3::dist(at[head], at[y.far]),
            );
            let score = x.reach.min(y.reach);
            let mirrored = (alike(x.reach, y.reach, REACH_TOLERANCE)
                && alike(hx, hy, HEAD_TOLERANCE))
                || alike(hx, hy, TWIN_TOLERANCE);
            if score > 0.0 && mirrored && best.is_none_or(|b| score > b.0) {
                best = Some((score, [*x, *y]));
            }
        }
    }
    best
}

/// The axis from `head` (nodes, arcs) and the two limb pairs on it,
/// shoulders first; `None` when no two nodes, one below the other, have a
/// pair each.
pub(super) fn pairs_by_geometry(
    input: &MorphologyInput<'_>,
    head: usize,
) -> Option<(Vec<usize>, Vec<usize>, Vec<Pair>)> {
    if head >= input.simplified.nodes.len() {
        return None;
    }
    let tree = Tree::new(input, head);
    let at: Vec<[f64; 3]> = (0..input.simplified.nodes.len())
        .map(|n| centre(input, n))
        .collect();
    let best: Vec<(usize, f64, [Branch; 2])> = (0..at.len())
        .filter_map(|n| best_pair(&tree, &at, head, n).map(|(s, b)| (n, s, b)))
        .collect();
    // Shoulders `e` above pelvis `b`, off both of the shoulders' limbs.
    let mut frame: Option<(f64, usize, usize)> = None;
    for (i, &(ne, se, le)) in best.iter().enumerate() {
        for (j, &(nb, sb, _)) in best.iter().enumerate() {
            let below = ne != nb
                && tree.is_ancestor(ne, nb)
                && le.iter().all(|l| !tree.is_ancestor(l.child, nb));
            let score = se.min(sb);
            if below && frame.is_none_or(|f| score > f.0) {
                frame = Some((score, i, j));
            }
        }
    }
    let (_, i, j) = frame?;
    let (ne, _, le) = best[i];
    let (nb, _, lb) = best[j];
    let (mut nodes, mut arcs) = tree.path_to(nb);
    // The tail: the farthest-reaching other subtree of the pelvis.
    let tail = branches(&tree, &at, nb)
        .into_iter()
        .filter(|b| b.arc != lb[0].arc && b.arc != lb[1].arc)
        .max_by(|x, y| x.reach.total_cmp(&y.reach).then(y.far.cmp(&x.far)))
        .map(|b| b.far);
    if let Some(t) = tail {
        let (tn, ta) = tree.path_to(t);
        let from = tn.iter().position(|&x| x == nb).unwrap_or(tn.len());
        nodes.extend(tn.iter().skip(from + 1));
        arcs.extend(ta.iter().skip(from));
    }
    let pair =
        |n: usize, l: [Branch; 2]| (n, [l[0].arc.min(l[1].arc), l[0].arc.max(l[1].arc)], None);
    Some((nodes, arcs, vec![pair(ne, le), pair(nb, lb)]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Head 0 above a saddle 1 off the plane x = 0, with two leaves 2 and
    /// 3 hanging from it at `left` and `right`.
    fn saddle_with(left: [f64; 3], right: [f64; 3]) -> (Tree, Vec<[f64; 3]>) {
        let tree = Tree {
            parent: vec![None, Some((0, 0)), Some((1, 1)), Some((1, 2))],
            children: vec![vec![(1, 0)], vec![(2, 1), (3, 2)], Vec::new(), Vec::new()],
        };
        (tree, vec![[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], left, right])
    }

    #[test]
    fn mirror_leaves_pair_from_a_saddle_off_the_plane() {
        // Mirror hands across x = 0 (the head's plane): from the saddle at
        // x = 1 their reaches are 4 and 2 (the reach test fails), from the
        // head both are sqrt(10).
        let (tree, at) = saddle_with([-3.0, 0.0, 0.0], [3.0, 0.0, 0.0]);
        let (score, pair) = best_pair(&tree, &at, 0, 1).expect("the hands pair");
        assert!((score - 2.0).abs() < 1e-12, "{score}");
        assert_eq!([pair[0].far, pair[1].far], [2, 3]);
        // One leaf moved so that its distance from the head is 10 % longer:
        // no mirror image, and the reaches differ.
        let (tree, at) = saddle_with([-3.0, 0.0, 0.0], [3.3, 0.0, 1.0]);
        assert!(best_pair(&tree, &at, 0, 1).is_none());
    }
}
