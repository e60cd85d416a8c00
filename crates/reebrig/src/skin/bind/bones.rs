//! The bones of a user's skeleton for bone heat: which segments each joint
//! owns (step 2 of [`super::bind`]'s method).
//!
//! - A joint owns the segments to its children; at a joint with several
//!   children, [`BranchBones`] picks which (by default one, along the
//!   chain).
//! - A joint with several children also owns the segment to the centroid
//!   of its *cap*, when it has one: the surface whose closest point on the
//!   skeleton (every segment from a joint to a child) is the joint itself.
//!   That is the part of the body beyond the joint that no segment reaches:
//!   the snout of a head whose only children are its ears, the chest in
//!   front of a spine joint whose children are the neck and the shoulders,
//!   the pelvis under a root whose children go up the spine and down the
//!   legs. An artist's armature has a bone there (its tail is on no child,
//!   so the joints do not show it); the surface does.
//! - A joint outside the surface (neither inside nor near it: a control
//!   bone at the origin or on the ground) owns no segment, unless no joint
//!   is inside: its segment would cross empty space to its child and pull
//!   the body around the child towards a bone that moves nothing.
//! - A tip (no child) owns nothing, or its own point with `tips`, and
//!   always when the skeleton has a single joint.

use super::BranchBones;
use crate::mesh::vec3;
use crate::skeleton::{JointId, Skeleton};
use crate::skin::bone_heat::{Bone, closest_on_segment};

/// Relative tolerance of "the closest point is the joint".
const CAP_EPSILON: f64 = 1e-9;

/// The bones of the skeleton `sk` over the surface vertices `positions`
/// (see the module doc); `near[j]`: joint `j` is inside or near the
/// surface (empty: every joint is).
pub(super) fn bones(
    sk: &Skeleton,
    tips: bool,
    branch: BranchBones,
    positions: &[[f64; 3]],
    near: &[bool],
) -> Vec<Bone> {
    let n = sk.len();
    let owns = |j: usize| near.get(j).is_none_or(|&b| b) || !near.iter().any(|&b| b);
    let caps = caps(sk, positions);
    // Subtree sizes: the skeleton is parent-first.
    let mut size = vec![1usize; n];
    for i in (0..n).rev() {
        if let Some(p) = sk.joints()[i].parent {
            size[p.idx()] += size[i];
        }
    }
    let mut out = Vec::new();
    for (i, j) in sk.joints().iter().enumerate() {
        let id = JointId(i as u32);
        let children = sk.children(id);
        if !owns(i) {
            continue;
        }
        let mut ends: Vec<[f64; 3]> = children.iter().map(|&c| sk.joint(c).position).collect();
        if children.len() > 1 {
            ends = branch_ends(sk, id, &children, &size, branch).unwrap_or(ends);
        }
        ends.extend(caps[i]);
        for b in ends {
            out.push(Bone {
                a: j.position,
                b,
                joint: id,
            });
        }
        if children.is_empty() && (tips || sk.len() == 1) {
            out.push(Bone {
                a: j.position,
                b: j.position,
                joint: id,
            });
        }
    }
    out
}

/// Per joint with several children, the centroid of its cap (`None`: no
/// cap): the vertices of `positions` whose closest point on the
/// skeleton's segments is the joint.
fn caps(sk: &Skeleton, positions: &[[f64; 3]]) -> Vec<Option<[f64; 3]>> {
    let n = sk.len();
    let segments: Vec<([f64; 3], [f64; 3])> = sk
        .joints()
        .iter()
        .filter_map(|j| j.parent.map(|p| (sk.joint(p).position, j.position)))
        .collect();
    let branching: Vec<usize> = (0..n)
        .filter(|&i| sk.children(JointId(i as u32)).len() > 1)
        .collect();
    let mut sum = vec![[0.0; 3]; n];
    let mut count = vec![0usize; n];
    // The segment that last showed a vertex out of every cap, tried first
    // (neighbouring vertices share it): most vertices need one segment.
    let mut hint = 0;
    for &x in positions {
        let Some(d) = branching
            .iter()
            .map(|&i| vec3::dist(x, sk.joints()[i].position))
            .min_by(f64::total_cmp)
        else {
            break;
        };
        let to = |s: usize| {
            let (a, b) = segments[s];
            vec3::dist(x, closest_on_segment(x, a, b))
        };
        // A segment closer than every branching joint: in no cap.
        let closer = |s: usize| to(s) * (1.0 + CAP_EPSILON) < d;
        if closer(hint) {
            continue;
        }
        match (0..segments.len()).find(|&s| closer(s)) {
            Some(s) => hint = s,
            None => {
                let least = (0..segments.len()).map(to).fold(f64::INFINITY, f64::min);
                for &j in &branching {
                    if vec3::dist(x, sk.joints()[j].position) <= least * (1.0 + CAP_EPSILON) {
                        sum[j] = vec3::add(sum[j], x);
                        count[j] += 1;
                    }
                }
            }
        }
    }
    (0..n)
        .map(|i| (count[i] > 0).then(|| vec3::scale(sum[i], 1.0 / count[i] as f64)))
        .collect()
}

/// The tail of the one bone of a branching joint `j` (children
/// `children`, subtree sizes `size`) by `branch`; `None`: one bone to each
/// child.
fn branch_ends(
    sk: &Skeleton,
    j: JointId,
    children: &[JointId],
    size: &[usize],
    branch: BranchBones,
) -> Option<Vec<[f64; 3]>> {
    let at = sk.joint(j).position;
    let mean = || {
        let s = children
            .iter()
            .fold([0.0; 3], |s, &c| vec3::add(s, sk.joint(c).position));
        vec![vec3::scale(s, 1.0 / children.len() as f64)]
    };
    // The child of the highest score; ties by name, whatever the order of
    // the joints.
    let best = |score: &dyn Fn(JointId) -> f64| {
        let name = |c: JointId| sk.joint(c).name.as_str();
        let c = children.iter().copied().fold(children[0], |b, c| {
            let (sc, sb) = (score(c), score(b));
            if sc > sb || (sc == sb && name(c) < name(b)) {
                c
            } else {
                b
            }
        });
        vec![sk.joint(c).position]
    };
    let largest = || best(&|c: JointId| size[c.idx()] as f64);
    let dir = sk
        .joint(j)
        .parent
        .map(|p| vec3::sub(at, sk.joint(p).position))
        .filter(|d| vec3::norm(*d) > 0.0);
    let aligned = || {
        let Some(d) = dir else {
            return largest();
        };
        best(&|c: JointId| {
            let e = vec3::sub(sk.joint(c).position, at);
            vec3::dot(d, e) / (vec3::norm(d) * vec3::norm(e)).max(f64::MIN_POSITIVE)
        })
    };
    match branch {
        BranchBones::All => None,
        BranchBones::Largest => Some(largest()),
        BranchBones::Mean => Some(mean()),
        BranchBones::Aligned => Some(aligned()),
    }
}
