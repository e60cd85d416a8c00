//! No stub bones on a skeleton no template applies to.
//!
//! A joint with one child (a link of a chain) whose shorter bone is under
//! [`STUB_SHARE`] of its longer one carries no articulation an animator
//! could use: it is where the contour centroids wander near a tip (a
//! tooth's last 2 % beyond its saddle's neighbour), or a saddle's
//! neighbour a hair away from the saddle. Such a link goes, its child
//! hanging from its parent, when the straight bone that replaces the two
//! stays inside the mesh (at the points the bones-inside measure samples);
//! a limb that needs the joint to stay inside keeps it. Links are taken
//! root first, each against the bones left by the ones before. Twins go
//! together or stay together; forks, tips and the root always stay.

use super::fold::{children_of, without};
use crate::embed::Embedded;
use crate::mesh::vec3;

/// A link goes when its shorter bone is shorter than this share of its
/// longer one (and the straight bone is inside).
const STUB_SHARE: f64 = 0.15;

/// Points of a straight bone tested for being inside (as the evaluation's
/// bones-inside measure samples a bone).
const INSIDE_SAMPLES: [f64; 5] = [0.1, 0.3, 0.5, 0.7, 0.9];

/// `embedded` without its stub links (see the module doc), or `None` when
/// every link stays. `inside(p)`: whether `p` is inside the mesh.
pub(crate) fn drop_stubs(
    embedded: &Embedded,
    inside: &dyn Fn([f64; 3]) -> bool,
) -> Option<Embedded> {
    let joints = embedded.skeleton.joints();
    let n = joints.len();
    // A limb never keeps a joint its mirror twin lost, nor the other way:
    // a link whose twin stays is kept, and the sweep runs again with it
    // kept, so that every straight bone tested is one the skeleton ends
    // with. Each round keeps at least one more link, so the rounds end.
    let mut kept = vec![false; n];
    loop {
        let gone = sweep(embedded, &kept, inside);
        let mut again = false;
        for i in 0..n {
            if let Some(t) = joints[i].twin
                && gone[i] != gone[t.idx()]
            {
                kept[i] = true;
                kept[t.idx()] = true;
                again = true;
            }
        }
        if !again {
            return without(embedded, &gone);
        }
    }
}

/// The links that go, root first, each tested against the bones the ones
/// before it left; the links `kept` always stay.
fn sweep(embedded: &Embedded, kept: &[bool], inside: &dyn Fn([f64; 3]) -> bool) -> Vec<bool> {
    let joints = embedded.skeleton.joints();
    let n = joints.len();
    let children = children_of(joints);
    let pos = |i: usize| joints[i].position;
    let mut gone = vec![false; n];
    // The kept joint each joint hangs from (parents come first).
    let mut up: Vec<Option<usize>> = vec![None; n];
    for i in 0..n {
        let Some(p) = joints[i].parent.map(|p| p.idx()) else {
            continue;
        };
        let p = if gone[p] { up[p] } else { Some(p) };
        up[i] = p;
        let (Some(p), [c], false) = (p, children[i].as_slice(), kept[i]) else {
            continue;
        };
        let (a, b) = (pos(p), pos(*c));
        let (l0, l1) = (vec3::dist(a, pos(i)), vec3::dist(pos(i), b));
        let stub = l0.min(l1) < STUB_SHARE * l0.max(l1);
        if stub && INSIDE_SAMPLES.iter().all(|&t| inside(vec3::lerp(a, b, t))) {
            gone[i] = true;
        }
    }
    gone
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rig::fold::embedded_of as embedded;
    use crate::skeleton::{Joint, JointId};

    /// A chain of joints from the origin through `points`, each the child
    /// of the one before.
    fn chain(points: &[[f64; 3]]) -> Embedded {
        let mut joints = vec![Joint::new("root", [0.0; 3], None)];
        for (i, &p) in points.iter().enumerate() {
            joints.push(Joint::new(format!("j{i}"), p, Some(JointId(i as u32))));
        }
        embedded(joints)
    }

    fn names(e: &Embedded) -> Vec<String> {
        e.skeleton.joints().iter().map(|j| j.name.clone()).collect()
    }

    #[test]
    fn a_stub_at_the_tip_goes_and_even_bones_stay() {
        let all = |_: [f64; 3]| true;
        // A limb of bones 0.5, 0.45 and a 0.02 stub at its tip: the link
        // before the stub goes, the tip hangs from the elbow.
        let limb = chain(&[[0.5, 0.0, 0.0], [0.95, 0.1, 0.0], [0.97, 0.1, 0.0]]);
        let s = drop_stubs(&limb, &all).unwrap();
        assert_eq!(names(&s), ["root", "j0", "j2"]);
        assert_eq!(s.skeleton.joints()[2].parent, Some(JointId(1)));
        // A straight limb of three even bones keeps its joints (an arm's
        // elbow and wrist, however straight).
        let even = chain(&[[0.3, 0.0, 0.0], [0.6, 0.0, 0.0], [0.9, 0.0, 0.0]]);
        assert!(drop_stubs(&even, &all).is_none());
        // A stub whose straight bone would leave the mesh stays.
        let notch = |p: [f64; 3]| p[0] < 0.6 || p[0] > 0.7;
        assert!(drop_stubs(&limb, &notch).is_none());
        // A saddle's neighbour a hair from the saddle (its first bone 0.01
        // of a 1.0 limb) goes too.
        let near = chain(&[[0.01, 0.0, 0.0], [1.0, 0.2, 0.0]]);
        assert_eq!(names(&drop_stubs(&near, &all).unwrap()), ["root", "j1"]);
    }

    /// Joints from `(name, position, parent)`, the root first, with the
    /// joints of `twins` mirror twins of each other.
    fn tree(spec: &[(&str, [f64; 3], Option<u32>)], twins: Option<(usize, usize)>) -> Embedded {
        let mut joints: Vec<Joint> = spec
            .iter()
            .map(|&(name, p, parent)| Joint::new(name, p, parent.map(JointId)))
            .collect();
        if let Some((a, b)) = twins {
            joints[a].twin = Some(JointId(b as u32));
            joints[b].twin = Some(JointId(a as u32));
        }
        embedded(joints)
    }

    #[test]
    fn twins_lose_their_stubs_together() {
        // Two arms from the root, mirror twins: the left one with a stub
        // at its tip, the right one even: both keep their links.
        let arms = [
            ("root", [0.0; 3], None),
            ("l_mid", [0.9, 0.0, 0.0], Some(0)),
            ("l_tip", [0.95, 0.0, 0.0], Some(1)),
            ("r_mid", [-0.5, 0.0, 0.0], Some(0)),
            ("r_tip", [-1.0, 0.0, 0.0], Some(3)),
        ];
        let all = |_: [f64; 3]| true;
        assert!(drop_stubs(&tree(&arms, Some((1, 3))), &all).is_none());
        // Without the twins, the left stub goes.
        let s = drop_stubs(&tree(&arms, None), &all).unwrap();
        assert_eq!(names(&s), ["root", "l_tip", "r_mid", "r_tip"]);
    }

    #[test]
    fn a_link_kept_for_its_twin_is_the_parent_later_links_are_tested_against() {
        // The left arm's first link is a stub (0.015 off the root, off the
        // x axis), its twin on the right is not: it stays for its twin.
        // Its child l2 is a stub too; its straight bone from the root would
        // be inside (on the x axis), but from l1, where it hangs once l1
        // stays, it leaves the mesh: l2 stays.
        let arms = [
            ("root", [0.0; 3], None),
            ("l1", [0.0, 0.015, 0.0], Some(0)),
            ("l2", [0.12, 0.0, 0.0], Some(1)),
            ("l3", [1.0, 0.0, 0.0], Some(2)),
            ("r1", [-0.5, 0.0, 0.0], Some(0)),
            ("r2", [-1.0, 0.0, 0.0], Some(4)),
        ];
        let on_axis = |p: [f64; 3]| p[1].abs() < 1e-9;
        assert!(drop_stubs(&tree(&arms, Some((1, 4))), &on_axis).is_none());
        // Without the twins, l1 and l2 both go (their bones from the root
        // are on the axis).
        let s = drop_stubs(&tree(&arms, None), &on_axis).unwrap();
        assert_eq!(names(&s), ["root", "l3", "r1", "r2"]);
    }
}
