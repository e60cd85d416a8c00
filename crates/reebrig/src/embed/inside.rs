//! Pulling joints inside the mesh (beyond the seed): contour centroids fall
//! outside where a level set is strongly curved (the flat sole of a foot,
//! an ear, a face; on the proxy path, a tip on the proxy's surface just
//! outside the asset's), and a template's joints placed on straight lines
//! between generic joints fall outside a round shoulder or a bent leg.
//!
//! A joint the inside test rejects moves along one of its bones (at most
//! 90 % of the way) to just inside; a tip first tries the nearest inside
//! point on small rings around itself (a thin curved limb leaves the
//! straight bone at once). The inside test is the caller's (the pipeline's
//! is a winding number > 0.5).

use crate::mesh::vec3;
use crate::skeleton::{Joint, JointOrigin, Side, Skeleton, SkeletonError};

/// The inside end of `[out, inn]` after 20 bisections of the segment
/// (`out` outside, `inn` inside): within 1e-6 of its length of the
/// boundary, still inside.
fn to_boundary(
    mut out: [f64; 3],
    mut inn: [f64; 3],
    inside: &dyn Fn([f64; 3]) -> bool,
) -> [f64; 3] {
    for _ in 0..20 {
        let mid = vec3::lerp(out, inn, 0.5);
        if inside(mid) {
            inn = mid;
        } else {
            out = mid;
        }
    }
    inn
}

/// Moves each joint that `inside` rejects along one of its bones to just
/// inside: towards its parent, else towards each child in joint order, the
/// first of 57 steps (of 1/64 of the bone: 90 % of it) that is inside,
/// then 20 bisections between it and the step before, plus 2 % of the bone
/// when that is still inside. A tip first looks around itself
/// ([`near_inside`]); a fork moves only towards its parent, at most 16
/// steps (a quarter of the bone). A joint with no such point stays. The
/// bone to a neighbour almost always enters the limb. Top-down, so a child
/// sees its parent's new place. Returns how many joints moved.
pub(super) fn pull_inside(joints: &mut [Joint], inside: &dyn Fn([f64; 3]) -> bool) -> usize {
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); joints.len()];
    for (j, joint) in joints.iter().enumerate() {
        if let Some(p) = joint.parent {
            children[p.idx()].push(j);
        }
    }
    let symmetric = joints.iter().any(|j| j.twin.is_some());
    let mut moved = 0;
    for j in 0..joints.len() {
        let here = joints[j].position;
        if inside(here) {
            continue;
        }
        // A fork (a saddle, where limbs meet: the morphology reads the
        // pelvis and the shoulders there) moves only towards its parent and
        // at most a quarter of the bone: pulled towards a child it would
        // leave the symmetry plane, and far along the spine it would no
        // longer stand for its saddle.
        // A template's branching joint (its pelvis) is a fork too.
        let fork = (matches!(joints[j].origin, JointOrigin::Node { .. })
            && !children[j].is_empty())
            || children[j].len() >= 2;
        let (steps, towards_children) = if fork { (16, false) } else { (57, true) };
        let neighbours: Vec<[f64; 3]> = joints[j]
            .parent
            .map(|p| joints[p.idx()].position)
            .into_iter()
            .chain(
                children[j]
                    .iter()
                    .filter(|_| towards_children)
                    .map(|&c| joints[c].position),
            )
            .collect();
        // A tip first looks around itself (a thin curved limb, a tusk or a
        // tail, leaves the straight bone to its parent at once and enters
        // it again only far down): the nearest of the rings of
        // `near_inside`, when one is inside.
        let near = match joints[j].parent {
            Some(p) if children[j].is_empty() => {
                near_inside(here, joints[p.idx()].position, inside)
            }
            _ => None,
        };
        let along = near.or_else(|| {
            neighbours.iter().find_map(|&q| {
                let k = (1..=steps).find(|&k| inside(vec3::lerp(here, q, k as f64 / 64.0)))?;
                let inn = to_boundary(
                    vec3::lerp(here, q, (k - 1) as f64 / 64.0),
                    vec3::lerp(here, q, k as f64 / 64.0),
                    inside,
                );
                let deeper = vec3::add(inn, vec3::scale(vec3::sub(q, here), 0.02));
                Some(if inside(deeper) { deeper } else { inn })
            })
        });
        // A joint no bone brings inside (a fork at the centre of a ring,
        // where the contour centroid falls in the hole; a template's knee
        // on the chord of a bent leg) looks around itself as a tip does,
        // within a quarter of the bone to its parent, preferring that
        // direction. A fork on the symmetry plane of a symmetric skeleton,
        // and a root, stay: the nearest inside would be on whichever side a
        // near-tie favours, off the plane (a sitting koala's hips), and a
        // search kept on the plane can run far along the spine.
        let on_plane = fork && symmetric && joints[j].side == Side::Center;
        let found = along.or_else(|| match joints[j].parent {
            Some(p) if !children[j].is_empty() && !on_plane => {
                near_inside(here, joints[p.idx()].position, inside)
            }
            _ => None,
        });
        if let Some(p) = found {
            joints[j].position = p;
            moved += 1;
        }
    }
    moved
}

/// The skeleton with its joints outside the mesh moved inside, by the
/// rule of [`EmbedOptions::pull_inside`](super::EmbedOptions::pull_inside) (along a bone, or around
/// itself); for joints placed after the embedding, as a template's
/// (a clavicle or a knee on the straight line between two generic
/// joints falls outside a round shoulder or a bent leg). Returns the new
/// skeleton and how many joints moved.
///
/// # Errors
/// Only if the skeleton's own joints were inconsistent (a bug).
pub fn pull_skeleton_inside(
    skeleton: &Skeleton,
    inside: &dyn Fn([f64; 3]) -> bool,
) -> Result<(Skeleton, usize), SkeletonError> {
    let mut joints = skeleton.joints().to_vec();
    let moved = pull_inside(&mut joints, inside);
    Ok((Skeleton::new(joints)?, moved))
}

/// For a tip outside the mesh: a point just inside it near `here`. The
/// 26 directions of a 3x3x3 lattice are tried at distances 1/64, 2/64,
/// 4/64, 8/64 and 16/64 of the bone to `parent`; at the first distance
/// where some are inside, the one closest in angle to the parent's
/// direction (ties: the first in lattice order), then 20 bisections
/// towards `here` and 2 % of the bone further in when that is still
/// inside. `None` when none is inside (the bone search follows).
fn near_inside(
    here: [f64; 3],
    parent: [f64; 3],
    inside: &dyn Fn([f64; 3]) -> bool,
) -> Option<[f64; 3]> {
    let bone = vec3::sub(parent, here);
    let len = vec3::norm(bone);
    if len <= 0.0 {
        return None;
    }
    let up = vec3::scale(bone, 1.0 / len);
    let mut dirs: Vec<[f64; 3]> = Vec::with_capacity(26);
    for x in -1..=1 {
        for y in -1..=1 {
            for z in -1..=1 {
                if (x, y, z) != (0, 0, 0) {
                    let d = [x as f64, y as f64, z as f64];
                    dirs.push(vec3::scale(d, 1.0 / vec3::norm(d)));
                }
            }
        }
    }
    for k in [1.0, 2.0, 4.0, 8.0, 16.0] {
        let r = len * k / 64.0;
        let best = dirs
            .iter()
            .map(|&d| vec3::add(here, vec3::scale(d, r)))
            .enumerate()
            .filter(|&(_, p)| inside(p))
            .max_by(|a, b| {
                let c = |p: [f64; 3]| vec3::dot(vec3::sub(p, here), up);
                c(a.1).total_cmp(&c(b.1)).then(b.0.cmp(&a.0))
            });
        if let Some((_, p)) = best {
            let inn = to_boundary(here, p, inside);
            let step = vec3::scale(vec3::sub(p, here), 0.02 * len / r);
            let deeper = vec3::add(inn, step);
            return Some(if inside(deeper) { deeper } else { inn });
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::JointId;

    /// A tip just outside the end of a thin curved limb (a tusk: a tube of
    /// radius 0.05 around a quarter circle of radius 1), whose straight
    /// bone to its parent at the limb's base leaves the tube at once: it
    /// moves to just inside the tube's end, not far down the bone; a tip
    /// already inside stays; the bone search still serves when nothing is
    /// near (a tip far from the tube).
    #[test]
    fn an_outside_tip_of_a_curved_limb_stays_at_its_end() {
        let tube = |p: [f64; 3]| {
            let a = p[1].atan2(p[0]);
            let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
            let on = (0.0..=std::f64::consts::FRAC_PI_2).contains(&a);
            on && (r - 1.0).powi(2) + p[2] * p[2] < 0.05 * 0.05
        };
        let base = [1.0, 0.0, 0.0];
        let end = [0.0, 1.0, 0.0];
        assert!(tube(base) && !tube(vec3::lerp(end, base, 0.1)));
        // Just outside the end, in the tube's direction (x < 0).
        let tip = [-0.01, 1.0, 0.0];
        let mk = |tip: [f64; 3]| {
            vec![
                Joint::new("base", base, None),
                Joint::new("tip", tip, Some(JointId(0))),
            ]
        };
        let mut joints = mk(tip);
        assert_eq!(pull_inside(&mut joints, &tube), 1);
        let p = joints[1].position;
        assert!(tube(p), "{p:?}");
        assert!(vec3::dist(p, tip) < 0.05, "moved {}", vec3::dist(p, tip));
        // Inside already: unchanged.
        let mut joints = mk([0.0, 1.0, 0.01]);
        assert_eq!(pull_inside(&mut joints, &tube), 0);
        assert_eq!(joints[1].position, [0.0, 1.0, 0.01]);
        // Far from the tube (further than a quarter of the bone): the bone search
        // brings it in next to the base.
        let far = [1.0, 0.0, 0.3];
        let mut joints = mk(far);
        assert_eq!(pull_inside(&mut joints, &tube), 1);
        assert!(tube(joints[1].position));
        assert!(vec3::dist(joints[1].position, base) < 0.1);
    }

    /// A fork at the centre of a ring (a genus shape's node placed at the
    /// centroid of a contour that circles the hole), whose bone to its
    /// parent runs along the ring's axis and never enters it: it moves to
    /// the ring, within a quarter of that bone. The same fork on the
    /// symmetry plane of a symmetric skeleton (its two children twins)
    /// stays, rather than leave the plane for one side.
    #[test]
    fn a_fork_in_a_ring_hole_moves_to_the_ring_unless_on_the_symmetry_plane() {
        let ring = |p: [f64; 3]| {
            let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
            let tube = (r - 0.5).powi(2) + p[2] * p[2] < 0.1 * 0.1;
            tube || vec3::dist(p, [0.0, 0.0, 2.0]) < 0.2
        };
        let mk = |twins: bool| {
            let mut j = vec![
                Joint::new("top", [0.0, 0.0, 2.0], None),
                Joint::new("hub", [0.0, 0.0, 0.0], Some(JointId(0))),
                Joint::new("a", [0.5, 0.0, 0.0], Some(JointId(1))),
                Joint::new("b", [-0.5, 0.0, 0.0], Some(JointId(1))),
            ];
            j[1].origin = JointOrigin::Node { node: 1 };
            if twins {
                (j[2].side, j[3].side) = (Side::Left, Side::Right);
                (j[2].twin, j[3].twin) = (Some(JointId(3)), Some(JointId(2)));
            }
            j
        };
        let mut joints = mk(false);
        assert!(!ring(joints[1].position));
        assert_eq!(pull_inside(&mut joints, &ring), 1);
        let p = joints[1].position;
        assert!(ring(p), "{p:?}");
        assert!(vec3::norm(p) <= 0.5 + 1e-9, "moved {}", vec3::norm(p));
        let mut joints = mk(true);
        assert_eq!(pull_inside(&mut joints, &ring), 0);
        assert_eq!(joints[1].position, [0.0, 0.0, 0.0]);
    }
}
