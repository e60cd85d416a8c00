//! The whole pipeline on the procedural creatures, whose true skeleton is
//! known (`shapes`): one skeleton leaf per limb, joints inside the shape,
//! twins on the mirror-symmetric creatures, weights that are a partition of
//! unity, and the same skeleton under rotation and re-indexing.

use reebrig::mesh::{RawMesh, vec3, winding_number};
use reebrig::rig::{RigOptions, rig};
use reebrig::shapes::{CreatureParams, biped, hand, octopus, quadruped};
use reebrig::skin::SkinWeights;

/// Mean distance from points sampled every `step` along the true bones to
/// the nearest bone of `sk` (the other half of the chamfer distance).
fn true_to_ours(c: &reebrig::shapes::Creature, sk: &reebrig::skeleton::Skeleton, step: f64) -> f64 {
    let ours: Vec<([f64; 3], [f64; 3])> = sk
        .joints()
        .iter()
        .filter_map(|j| j.parent.map(|p| (sk.joint(p).position, j.position)))
        .collect();
    let (mut sum, mut n) = (0.0, 0usize);
    for [a, b] in c.skeleton.bones() {
        let (pa, pb) = (c.skeleton.joints[a], c.skeleton.joints[b]);
        let k = (vec3::dist(pa, pb) / step).ceil().max(1.0) as usize;
        for i in 0..=k {
            let q = vec3::lerp(pa, pb, i as f64 / k as f64);
            sum += ours
                .iter()
                .map(|&(x, y)| vec3::point_segment_distance(q, x, y))
                .fold(f64::INFINITY, f64::min);
            n += 1;
        }
    }
    sum / n as f64
}

#[test]
fn creatures_rig_with_one_leaf_per_limb_and_joints_inside() {
    let p = CreatureParams::default();
    for (name, c) in [
        ("quadruped", quadruped(&p)),
        ("biped", biped(&p)),
        ("hand", hand(&p)),
        ("octopus", octopus(6, &p)),
    ] {
        let r = rig(&RawMesh::from(&c.mesh), &RigOptions::default(), &mut |_| {}).unwrap();
        let sk = r.skeleton();
        let true_leaves = c.skeleton.leaves();
        let leaves = sk.leaves();
        // Every limb is found: a skeleton tip near each true tip.
        let diag = c.mesh.diagonal();
        for &t in &true_leaves {
            let tip = c.skeleton.joints[t];
            let d = leaves
                .iter()
                .map(|&l| vec3::dist(sk.joint(l).position, tip))
                .fold(f64::INFINITY, f64::min);
            assert!(
                d < 0.1 * diag,
                "{name}: no skeleton tip near true tip {}",
                c.skeleton.names[t]
            );
        }
        // At most one extra tip (the octopus's mantle gets one).
        assert!(
            leaves.len() <= true_leaves.len() + 1,
            "{name}: {} tips for {} limbs",
            leaves.len(),
            true_leaves.len()
        );
        let inside = sk
            .joints()
            .iter()
            .filter(|j| winding_number(c.mesh.positions(), c.mesh.faces(), j.position) > 0.5)
            .count();
        // No zero-length bone (an animator cannot rotate it).
        let extent = reebrig::mesh::bounding_box(
            &sk.joints().iter().map(|j| j.position).collect::<Vec<_>>(),
        )
        .map_or(0.0, |(lo, hi)| vec3::dist(lo, hi));
        for j in sk.joints() {
            if let Some(p) = j.parent {
                let l = vec3::dist(j.position, sk.joint(p).position);
                assert!(
                    l >= 1e-3 * extent,
                    "{name}: bone to {} is {l:e} long",
                    j.name
                );
            }
        }
        // Joints outside move along a bone, but a fork moves only a
        // quarter of a bone towards its parent (the biped's shoulder fork
        // stays outside): all but one.
        assert!(
            inside + 1 >= sk.len(),
            "{name}: only {inside} of {} joints inside",
            sk.len()
        );
        // Every joint is near a true bone and back (chamfer): 2 % of the
        // diagonal is the aim; 1.7-2.7 % measured each way, 3 % here as a
        // floor that must not regress.
        let mean: f64 = sk
            .joints()
            .iter()
            .map(|j| c.skeleton.distance_to_bones(j.position))
            .sum::<f64>()
            / sk.len() as f64;
        assert!(
            mean / diag < 0.03,
            "{name}: joints {:.3} of the diagonal from the true bones",
            mean / diag
        );
        // And back: the true bones to our bones.
        let back = true_to_ours(&c, sk, 0.005 * diag);
        println!(
            "{name}: joints to true bones {:.4}, true bones to ours {:.4}, chamfer {:.4} of the diagonal; {inside}/{} inside",
            mean / diag,
            back / diag,
            0.5 * (mean + back) / diag,
            sk.len()
        );
        assert!(
            back / diag < 0.03,
            "{name}: true bones {:.3} of the diagonal from ours",
            back / diag
        );
        let w = SkinWeights::from_sparse(&r.weights, sk.len()).unwrap();
        assert_eq!(w.indices().len(), c.mesh.num_vertices());
        for row in w.weights() {
            let s: f32 = row.iter().sum();
            assert!((s - 1.0).abs() < 1e-5 && row.iter().all(|&x| x >= 0.0));
        }
    }
}

/// Both pairs of legs detected as twins. The front legs
/// hang from the chest beside the neck, whose weight is within the
/// symmetry tolerance of theirs: the class of three must split into the
/// twin legs and the neck.
#[test]
fn quadruped_legs_are_twins() {
    let c = quadruped(&CreatureParams::default());
    let r = rig(&RawMesh::from(&c.mesh), &RigOptions::default(), &mut |_| {}).unwrap();
    let sk = r.skeleton();
    let twin_tips = sk
        .leaves()
        .iter()
        .filter(|&&l| sk.joint(l).twin.is_some())
        .count();
    assert_eq!(twin_tips, 4, "the four feet should be two twin pairs");
    // Twins mirror each other across z = 0 (the creature's symmetry plane).
    let diag = c.mesh.diagonal();
    for (i, j) in sk.joints().iter().enumerate() {
        if let Some(t) = j.twin {
            let q = sk.joint(t).position;
            let mirrored = [q[0], q[1], -q[2]];
            assert!(
                vec3::dist(j.position, mirrored) < 0.05 * diag,
                "joint {i} and its twin are not mirror images"
            );
        }
    }
}

#[test]
fn quadruped_has_at_least_one_twin_pair_of_feet() {
    let c = quadruped(&CreatureParams::default());
    let r = rig(&RawMesh::from(&c.mesh), &RigOptions::default(), &mut |_| {}).unwrap();
    let sk = r.skeleton();
    let twin_tips: Vec<_> = sk
        .leaves()
        .into_iter()
        .filter(|&l| sk.joint(l).twin.is_some())
        .collect();
    assert!(twin_tips.len() >= 2, "no pair of feet found as twins");
    for &l in &twin_tips {
        let t = sk.joint(l).twin.unwrap();
        assert!(twin_tips.contains(&t), "a tip's twin must be a tip");
    }
}

#[test]
fn rotating_and_reindexing_gives_the_same_skeleton() {
    let c = quadruped(&CreatureParams::default());
    let base = rig(&RawMesh::from(&c.mesh), &RigOptions::default(), &mut |_| {}).unwrap();
    // Rotate 30 degrees about y and reverse the vertex order.
    let (s, co) = (0.5f64, 0.75f64.sqrt());
    let rot = |p: [f64; 3]| [co * p[0] + s * p[2], p[1], -s * p[0] + co * p[2]];
    let n = c.mesh.num_vertices() as u32;
    let mut positions = vec![[0.0; 3]; n as usize];
    for (i, p) in c.mesh.positions().iter().enumerate() {
        positions[(n - 1 - i as u32) as usize] = rot(*p);
    }
    let faces: Vec<[u32; 3]> = c
        .mesh
        .faces()
        .iter()
        .rev()
        .map(|t| t.map(|v| n - 1 - v))
        .collect();
    let moved = RawMesh {
        positions,
        faces,
        non_triangle_faces: 0,
    };
    let r = rig(&moved, &RigOptions::default(), &mut |_| {}).unwrap();
    assert_eq!(r.skeleton().len(), base.skeleton().len());
    assert_eq!(r.skeleton().leaves().len(), base.skeleton().leaves().len());
    // Every joint moved with the mesh (up to the order of joints).
    let diag = c.mesh.diagonal();
    for j in base.skeleton().joints() {
        let want = rot(j.position);
        let best = r
            .skeleton()
            .joints()
            .iter()
            .map(|k| vec3::dist(k.position, want))
            .fold(f64::INFINITY, f64::min);
        assert!(best < 1e-6 * diag, "joint {} moved by {best}", j.name);
    }
}

/// With automatic subdivision (joints where the centroid curve bends,
/// bones inside): the chamfer distance between our skeleton and the true
/// one under 2 % of the diagonal (the hand: 2.6 %; its fingers branch from
/// a chain of knuckle saddles, not from one palm joint, and the pipeline's
/// spatial beta merges those saddles into one fork: 0.0208 without it,
/// 0.0255 with it),
/// every joint inside, and no more than twice the true joint count.
#[test]
fn automatic_subdivision_brings_the_chamfer_under_two_percent() {
    let p = CreatureParams::default();
    let mut opts = RigOptions::default();
    opts.embed.subdivide = reebrig::embed::Subdivide::Auto;
    for (name, c, aim) in [
        ("quadruped", quadruped(&p), 0.02),
        ("biped", biped(&p), 0.02),
        ("hand", hand(&p), 0.026),
        ("octopus", octopus(6, &p), 0.02),
    ] {
        let r = rig(&RawMesh::from(&c.mesh), &opts, &mut |_| {}).unwrap();
        let sk = r.skeleton();
        let diag = c.mesh.diagonal();
        let there: f64 = sk
            .joints()
            .iter()
            .map(|j| c.skeleton.distance_to_bones(j.position))
            .sum::<f64>()
            / sk.len() as f64;
        let back = true_to_ours(&c, sk, 0.005 * diag);
        let chamfer = 0.5 * (there + back) / diag;
        println!("{name}: {} joints, chamfer {chamfer:.4}", sk.len());
        assert!(
            chamfer < aim,
            "{name}: chamfer {chamfer:.4} of the diagonal"
        );
        assert!(
            sk.len() <= 2 * c.skeleton.len(),
            "{name}: {} joints",
            sk.len()
        );
        // Every joint inside but the forks (see above).
        for j in sk.joints() {
            let fork = matches!(j.origin, reebrig::skeleton::JointOrigin::Node { .. })
                && !sk.children(sk.find(&j.name).unwrap()).is_empty();
            assert!(
                fork || winding_number(c.mesh.positions(), c.mesh.faces(), j.position) > 0.5,
                "{name}: joint {} outside",
                j.name
            );
        }
    }
}

/// The direct path's skeleton does not depend on the triangulation: each
/// creature rigged as built and again split 1 -> 4 (`shapes::subdivide`:
/// the same surface, four times the faces) has the same branching (sorted
/// child counts) and every branching joint within 2 % of the diagonal of
/// its partner, the same class and the same number of leaves (the SELF
/// comparison of `examples/proxy_agreement.rs`, on shapes whose limbs are
/// well above every threshold).
#[test]
fn splitting_every_triangle_gives_the_same_skeleton() {
    let p = CreatureParams::default();
    let opts = RigOptions {
        proxy: reebrig::proxy::ProxyPolicy::Never,
        ..RigOptions::default()
    };
    for c in [quadruped(&p), biped(&p), hand(&p), octopus(6, &p)] {
        let coarse = RawMesh::from(&c.mesh);
        let mut fine = coarse.clone();
        fine.faces = reebrig::shapes::subdivide(&mut fine.positions, &coarse.faces);
        let a = rig(&coarse, &opts, &mut |_| {}).unwrap();
        let b = rig(&fine, &opts, &mut |_| {}).unwrap();
        let diag = c.mesh.diagonal();
        let w = a
            .skeleton()
            .branching_distance(b.skeleton())
            .unwrap_or_else(|e| panic!("{:?}: {e}", a.morphology.class));
        assert!(
            w <= 0.02 * diag,
            "{:?}: a branching joint moved by {:.1} % of the diagonal",
            a.morphology.class,
            100.0 * w / diag
        );
        assert_eq!(a.morphology.class, b.morphology.class);
        assert_eq!(a.skeleton().leaves().len(), b.skeleton().leaves().len());
    }
}
