//! The joint tree: bones too short to be bones merged away, the root
//! chosen, the joints taken breadth-first from it (which also breaks the
//! loops of genus > 0 graphs: the arc that closes a loop loses its last
//! bone), named by role and paired with their twins.
//!
//! Joints of other mesh components than the root's are not reached and
//! are left out. Names: `tip_k` (extremum), `fork_k` (saddle), `joint_k`
//! (on an arc), numbered in tree order.

use super::joints::{Layout, Pj};
use super::place::{Ctx, EmbedError, RootChoice};
use super::subdivide::same_direction;
use super::symmetry::Symmetry;
use crate::mesh::vec3;
use crate::skeleton::{Joint, JointId, Side};

/// Merges the contour joint of each bone shorter than 1e-3 of the
/// skeleton's extent (two saddle neighbours of a very short arc, or a
/// contour query that fell back on the previous joint) into the joint at
/// the other end; a bone between two node joints stays.
pub(super) fn merge_short_bones(layout: &mut Layout, edges: &[(usize, usize)]) {
    let alive_pos: Vec<[f64; 3]> = layout
        .joints
        .iter()
        .filter(|j| j.alive)
        .map(|j| j.pos)
        .collect();
    let extent = crate::mesh::bounding_box(&alive_pos).map_or(0.0, |(lo, hi)| vec3::dist(lo, hi));
    for &(x, y) in edges {
        let (x, y) = (layout.resolve(x), layout.resolve(y));
        let joints = &layout.joints;
        if x == y || vec3::dist(joints[x].pos, joints[y].pos) >= 1e-3 * extent {
            continue;
        }
        let (victim, keep) = if joints[y].node.is_none() {
            (y, x)
        } else if joints[x].node.is_none() {
            (x, y)
        } else {
            continue;
        };
        layout.redirect[victim] = keep;
        layout.joints[victim].alive = false;
    }
}

/// Per joint, its neighbours through `edges` after the merges, sorted.
pub(super) fn adjacency(layout: &Layout, edges: &[(usize, usize)]) -> Vec<Vec<usize>> {
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); layout.joints.len()];
    for &(x, y) in edges {
        let (x, y) = (layout.resolve(x), layout.resolve(y));
        if x != y && !adj[x].contains(&y) {
            adj[x].push(y);
            adj[y].push(x);
        }
    }
    for a in &mut adj {
        a.sort_unstable();
    }
    adj
}

/// The joints of the largest connected part of the alive joints (most
/// joints; ties: the part of the lowest joint index), #joints.
pub(super) fn largest_part(layout: &Layout, adj: &[Vec<usize>]) -> Vec<bool> {
    let n = layout.joints.len();
    let mut best: Vec<bool> = vec![false; n];
    let mut best_size = 0;
    let mut seen = vec![false; n];
    for start in 0..n {
        if seen[start] || !layout.joints[start].alive {
            continue;
        }
        let order = breadth_first(start, adj).order;
        for &j in &order {
            seen[j] = true;
        }
        if order.len() > best_size {
            best_size = order.len();
            best = vec![false; n];
            for &j in &order {
                best[j] = true;
            }
        }
    }
    best
}

/// The root joint: the alive joint nearest the target (the centre of mass,
/// or the given point), among the joints of the symmetry axis for
/// [`RootChoice::Auto`] when there are any; ties by joint index. Only the
/// joints `connected` marks ([`largest_part`]) are candidates;
/// a joint past the end of `connected` is one.
pub(super) fn choose_root(
    layout: &Layout,
    symmetry: &Symmetry,
    choice: &RootChoice,
    center_of_mass: [f64; 3],
    connected: &[bool],
) -> Result<usize, EmbedError> {
    let joints = &layout.joints;
    let alive = |j: usize| joints[j].alive && connected.get(j).copied().unwrap_or(true);
    let on_axis = |j: &Pj| -> bool {
        j.node.is_some_and(|n| symmetry.axis_nodes.contains(&n))
            || j.arc.is_some_and(|a| symmetry.axis_arcs.contains(&a))
    };
    let target = match choice {
        RootChoice::Auto => center_of_mass,
        RootChoice::Near(p) => *p,
    };
    let candidates: Vec<usize> = (0..joints.len())
        .filter(|&j| alive(j) && (matches!(choice, RootChoice::Near(_)) || on_axis(&joints[j])))
        .collect();
    let pool: Vec<usize> = if candidates.is_empty() {
        (0..joints.len()).filter(|&j| alive(j)).collect()
    } else {
        candidates
    };
    pool.iter()
        .copied()
        .min_by(|&x, &y| {
            vec3::dist(joints[x].pos, target)
                .total_cmp(&vec3::dist(joints[y].pos, target))
                .then(x.cmp(&y))
        })
        .ok_or(EmbedError::Empty)
}

/// The breadth-first tree from the root.
pub(super) struct Bfs {
    /// Joints in tree order (the root first): the skeleton's joints.
    pub order: Vec<usize>,
    /// Per joint, its parent (`usize::MAX` for the root and the joints
    /// not reached).
    pub parent: Vec<usize>,
    /// Per joint, its index in `order` (`usize::MAX` when not reached).
    pub new_id: Vec<usize>,
}

/// Breadth-first from `root` over `adj`, neighbours in their sorted order.
pub(super) fn breadth_first(root: usize, adj: &[Vec<usize>]) -> Bfs {
    let mut order = vec![root];
    let mut parent = vec![usize::MAX; adj.len()];
    let mut seen = vec![false; adj.len()];
    seen[root] = true;
    let mut head = 0;
    while head < order.len() {
        let x = order[head];
        head += 1;
        for &y in &adj[x] {
            if !seen[y] {
                seen[y] = true;
                parent[y] = x;
                order.push(y);
            }
        }
    }
    let mut new_id = vec![usize::MAX; adj.len()];
    for (i, &j) in order.iter().enumerate() {
        new_id[j] = i;
    }
    Bfs {
        order,
        parent,
        new_id,
    }
}

/// The skeleton's joints in tree order, named by role (tip, fork, joint)
/// and numbered per role in that order; no twins yet, all on the centre.
pub(super) fn named_joints(ctx: &Ctx<'_>, layout: &Layout, bfs: &Bfs) -> Vec<Joint> {
    let mut counts = [0usize; 3];
    let mut out = Vec::with_capacity(bfs.order.len());
    for &j in &bfs.order {
        let pj = &layout.joints[j];
        let role = match pj.node {
            Some(n) if ctx.degrees[n] == 1 => 0,
            Some(_) => 1,
            None => 2,
        };
        let name = format!("{}_{}", ["tip", "fork", "joint"][role], counts[role]);
        counts[role] += 1;
        let parent = bfs.parent[j];
        out.push(Joint {
            name,
            position: pj.pos,
            parent: (parent != usize::MAX).then(|| JointId(bfs.new_id[parent] as u32)),
            origin: pj.origin.clone(),
            twin: None,
            side: Side::Center,
        });
    }
    out
}

/// Twin joints (in joint ids before the tree): the joints of twin nodes,
/// and the joints at the same rank along twin arcs of equal length (read
/// in the same direction); joints of axis nodes are nobody's twins (twin
/// arcs from two saddles of a contracted chain start at two axis joints).
pub(super) fn twin_pairs(
    ctx: &Ctx<'_>,
    symmetry: &Symmetry,
    layout: &Layout,
    arc_chain: &[Vec<usize>],
) -> Vec<(usize, usize)> {
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    for &(n1, n2) in &symmetry.twin_nodes {
        pairs.push((layout.resolve(n1), layout.resolve(n2)));
    }
    let axis_joint = |j: usize| {
        layout.joints[j]
            .node
            .is_some_and(|n| symmetry.axis_nodes.contains(&n))
    };
    for &(a1, a2) in &symmetry.twin_arcs {
        let c1: Vec<usize> = arc_chain[a1].iter().map(|&j| layout.resolve(j)).collect();
        let mut c2: Vec<usize> = arc_chain[a2].iter().map(|&j| layout.resolve(j)).collect();
        if !same_direction(ctx, symmetry, a1, a2) {
            c2.reverse();
        }
        if c1.len() == c2.len() {
            for (&j1, &j2) in c1.iter().zip(&c2) {
                if j1 != j2 && !axis_joint(j1) && !axis_joint(j2) {
                    pairs.push((j1, j2));
                }
            }
        }
    }
    pairs
}

/// Marks each pair of reached twin joints as each other's twin.
pub(super) fn set_twins(out: &mut [Joint], pairs: &[(usize, usize)], new_id: &[usize]) {
    for &(j1, j2) in pairs {
        let (i1, i2) = (new_id[j1], new_id[j2]);
        if i1 != usize::MAX && i2 != usize::MAX && i1 != i2 {
            out[i1].twin = Some(JointId(i2 as u32));
            out[i2].twin = Some(JointId(i1 as u32));
        }
    }
}
