//! No fans where no template applies: a joint with more than
//! [`MAX_CHILDREN`] children keeps its [`MAX_CHILDREN`] longest branches and
//! loses the others that are short ones, whose vertices then follow it.
//!
//! A template folds the extras of its own fans
//! ([`crate::morphology`]'s fan fold); a skeleton no template applies to
//! keeps every branch the graph had. Where the pieces of an asset meet
//! (a belt with its buckles, pouches and straps at the hips, a mech's
//! plates at its chest), one joint gathers many small branches. At such a
//! joint, beyond the [`MAX_CHILDREN`] longest branches (a branch's length:
//! its longest chain of bones from the joint), those shorter than
//! [`SHORT_SHARE`] of the longest there go, when at least
//! [`MIN_SHORT`] of its branches are that short: a radial body whose limbs
//! are alike (a spider's eight legs, an octopus's arms) keeps them all, and
//! so does a hand with one short thumb beside four fingers and a wrist.
//! A branch whose mirror twin is among the longest stays with it: a fold
//! never leaves a limb on one side only.

use crate::embed::Embedded;
use crate::mesh::vec3;
use crate::skeleton::{JointId, Skeleton};

/// A joint keeps at most this many children when the others are short
/// (a hand has five fingers).
const MAX_CHILDREN: usize = 5;

/// At a fan, a branch beyond the [`MAX_CHILDREN`] longest goes when it is
/// shorter than this fraction of the longest branch there.
const SHORT_SHARE: f64 = 0.5;

/// A fan is several small things: a joint with fewer branches shorter than
/// [`SHORT_SHARE`] of its longest keeps them all.
const MIN_SHORT: usize = 2;

/// `embedded` without the short branches of its fans (see the module
/// doc), or `None` when it has no fan to fold.
pub(crate) fn fold_fans(embedded: &Embedded) -> Option<Embedded> {
    let joints = embedded.skeleton.joints();
    let n = joints.len();
    let children = children_of(joints);
    let dist = |a: usize, b: usize| vec3::dist(joints[a].position, joints[b].position);
    // Parents come before their children: backwards is bottom-up.
    let mut reach = vec![0.0f64; n];
    for x in (0..n).rev() {
        for &c in &children[x] {
            reach[x] = reach[x].max(dist(x, c) + reach[c]);
        }
    }
    let mut gone = vec![false; n];
    for x in 0..n {
        if gone[x] || children[x].len() <= MAX_CHILDREN {
            continue;
        }
        let branch = |c: usize| dist(x, c) + reach[c];
        // Longest first (ties by joint id: deterministic).
        let mut by_length = children[x].clone();
        by_length.sort_by(|&a, &b| branch(b).total_cmp(&branch(a)).then(a.cmp(&b)));
        let longest = branch(by_length[0]);
        // A branch whose mirror twin stays, stays (a bat keeps both feet).
        let kept_twin = |c: usize| {
            joints[c]
                .twin
                .is_some_and(|t| by_length[..MAX_CHILDREN].contains(&t.idx()))
        };
        let short: Vec<usize> = by_length[MAX_CHILDREN..]
            .iter()
            .copied()
            .filter(|&c| branch(c) < SHORT_SHARE * longest && !kept_twin(c))
            .collect();
        let all_short = by_length
            .iter()
            .filter(|&&c| branch(c) < SHORT_SHARE * longest)
            .count();
        if all_short < MIN_SHORT {
            continue;
        }
        for c in short {
            let mut stack = vec![c];
            while let Some(y) = stack.pop() {
                gone[y] = true;
                stack.extend(children[y].iter().copied());
            }
        }
    }
    without(embedded, &gone)
}

/// Each joint's children, by index, in joint order.
pub(super) fn children_of(joints: &[crate::skeleton::Joint]) -> Vec<Vec<usize>> {
    let mut children = vec![Vec::new(); joints.len()];
    for (i, j) in joints.iter().enumerate() {
        if let Some(p) = j.parent {
            children[p.idx()].push(i);
        }
    }
    children
}

/// `embedded` without the joints `gone` says, each joint kept hanging from
/// its nearest kept ancestor (the root is never gone); `None` when nothing
/// goes.
pub(super) fn without(embedded: &Embedded, gone: &[bool]) -> Option<Embedded> {
    if !gone.contains(&true) {
        return None;
    }
    let joints = embedded.skeleton.joints();
    let n = joints.len();
    let mut new_id = vec![None; n];
    let kept: Vec<usize> = (0..n).filter(|&i| !gone[i]).collect();
    for (k, &i) in kept.iter().enumerate() {
        new_id[i] = Some(JointId(k as u32));
    }
    let kept_ancestor = |mut p: Option<JointId>| {
        while let Some(q) = p {
            if let Some(id) = new_id[q.idx()] {
                return Some(id);
            }
            p = joints[q.idx()].parent;
        }
        None
    };
    let folded: Vec<_> = kept
        .iter()
        .map(|&i| {
            let mut j = joints[i].clone();
            j.parent = kept_ancestor(j.parent);
            j.twin = j.twin.and_then(|t| new_id[t.idx()]);
            j
        })
        .collect();
    let skeleton = Skeleton::new(folded).ok()?;
    Some(Embedded {
        skeleton,
        symmetry: embedded.symmetry.clone(),
        joint_node: kept.iter().map(|&i| embedded.joint_node[i]).collect(),
        joint_arc: kept.iter().map(|&i| embedded.joint_arc[i]).collect(),
        dropped_joints: embedded.dropped_joints,
        pulled_inside: embedded.pulled_inside,
    })
}

/// An embedding of `joints` alone (no graph behind it), for tests.
#[cfg(test)]
pub(super) fn embedded_of(joints: Vec<crate::skeleton::Joint>) -> Embedded {
    let n = joints.len();
    Embedded {
        skeleton: Skeleton::new(joints).unwrap(),
        symmetry: crate::embed::symmetry::Symmetry::default(),
        joint_node: vec![None; n],
        joint_arc: vec![None; n],
        dropped_joints: 0,
        pulled_inside: 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::Joint;

    /// A root at the origin with one straight arm per length, each arm of
    /// two bones, spread around the z axis.
    fn star(lengths: &[f64]) -> Embedded {
        let mut joints = vec![Joint::new("root", [0.0; 3], None)];
        for (i, &len) in lengths.iter().enumerate() {
            let a = i as f64;
            let dir = [a.cos(), a.sin(), 0.0];
            let mid = joints.len();
            joints.push(Joint::new(
                format!("mid_{i}"),
                vec3::scale(dir, 0.5 * len),
                Some(JointId(0)),
            ));
            joints.push(Joint::new(
                format!("tip_{i}"),
                vec3::scale(dir, len),
                Some(JointId(mid as u32)),
            ));
        }
        embedded_of(joints)
    }

    /// The tips left after the fold.
    fn tips_left(lengths: &[f64]) -> Vec<String> {
        let e = star(lengths);
        let f = fold_fans(&e).unwrap_or(e);
        assert_eq!(f.joint_node.len(), f.skeleton.len());
        f.skeleton
            .joints()
            .iter()
            .filter(|j| j.name.starts_with("tip_"))
            .map(|j| j.name.clone())
            .collect()
    }

    #[test]
    fn short_branches_beyond_five_fold_and_alike_limbs_stay() {
        // Five long arms and three short ones: the short ones go, with
        // their middle joints.
        let fan = [1.0, 0.9, 0.95, 0.1, 0.8, 0.2, 0.85, 0.3];
        assert_eq!(
            tips_left(&fan),
            ["tip_0", "tip_1", "tip_2", "tip_4", "tip_6"]
        );
        assert_eq!(fold_fans(&star(&fan)).unwrap().skeleton.len(), 1 + 2 * 5);
        // Eight alike legs (a spider): nothing goes.
        assert!(fold_fans(&star(&[1.0, 0.9, 0.8, 0.95, 0.85, 0.9, 0.7, 0.75])).is_none());
        // A hand: a wrist, four fingers and one short thumb: nothing goes.
        assert!(fold_fans(&star(&[1.0, 0.6, 0.65, 0.55, 0.6, 0.2])).is_none());
        // Five children are no fan, however short.
        assert!(fold_fans(&star(&[1.0, 0.1, 0.1, 0.1, 0.1])).is_none());
        // A short branch among the five longest stays.
        assert_eq!(tips_left(&[1.0, 0.9, 0.2, 0.2, 0.2, 0.1, 0.1]).len(), 5);
        // A short branch whose twin is among the five longest stays.
        let mut e = star(&[1.0, 0.9, 0.8, 0.7, 0.2, 0.15, 0.1]);
        let mut joints = e.skeleton.joints().to_vec();
        // mid_4 (joint 9) and mid_5 (joint 11) are twins.
        joints[9].twin = Some(JointId(11));
        joints[11].twin = Some(JointId(9));
        e.skeleton = Skeleton::new(joints).unwrap();
        let f = fold_fans(&e).unwrap();
        let names: Vec<&str> = f
            .skeleton
            .joints()
            .iter()
            .map(|j| j.name.as_str())
            .collect();
        assert!(
            names.contains(&"tip_5") && !names.contains(&"tip_6"),
            "{names:?}"
        );
    }
}
