use super::*;
use crate::shapes::{CreatureParams, icosphere, quadruped};
use crate::skin::bone_heat::Bone;

/// The quadruped's own skeleton as a rig.
fn quadruped_rig() -> (crate::shapes::Creature, SkeletonRig) {
    let c = quadruped(&CreatureParams::default());
    let s = &c.skeleton;
    let rig = SkeletonRig::try_new(
        s.names.clone(),
        s.joints.clone(),
        s.parents.iter().map(|p| p.map(|p| p as u32)).collect(),
        None,
    )
    .unwrap();
    (c, rig)
}

/// Every row non-empty, positive, summing to 1, sorted by joint, at most `k`.
fn check_rows(rows: &[WeightRow], k: usize, joints: usize) {
    for (v, r) in rows.iter().enumerate() {
        assert!(!r.is_empty() && r.len() <= k, "vertex {v}: {r:?}");
        assert!(r.windows(2).all(|w| w[0].0 < w[1].0), "vertex {v}: {r:?}");
        assert!(r.iter().all(|e| e.1 > 0.0 && (e.0 as usize) < joints));
        let s: f64 = r.iter().map(|e| e.1).sum();
        assert!((s - 1.0).abs() < 1e-9, "vertex {v}: sum {s}");
    }
}

/// The triangle soup of a mesh: every corner its own vertex.
fn soup(positions: &[[f64; 3]], faces: &[[u32; 3]]) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let p: Vec<[f64; 3]> = faces
        .iter()
        .flat_map(|t| t.map(|v| positions[v as usize]))
        .collect();
    let f = (0..faces.len() as u32)
        .map(|i| [3 * i, 3 * i + 1, 3 * i + 2])
        .collect();
    (p, f)
}

#[test]
fn quadruped_legs_never_share_weights_and_tips_get_none() {
    let (c, rig) = quadruped_rig();
    let m = &c.mesh;
    for domain in [BindDomain::Proxy, BindDomain::Welded] {
        let opts = SkinOptions {
            domain,
            ..SkinOptions::default()
        };
        let b = bind(m.positions(), m.faces(), &rig, &opts).unwrap();
        check_rows(&b.weights, 4, rig.len());
        let tips = rig.child_counts();
        let foot_y = c.skeleton.joints[rig
            .names()
            .iter()
            .position(|n| n == "back_left_foot")
            .unwrap()][1];
        let mut blended = 0;
        for (v, row) in b.weights.iter().enumerate() {
            assert!(
                row.iter().all(|e| tips[e.0 as usize] > 0),
                "{domain:?}: a tip weighted"
            );
            let p = m.positions()[v];
            if p[1] > foot_y + 0.12 {
                continue;
            }
            // A lower leg: only joints of that leg.
            let end = if p[0] < 0.0 { "back" } else { "front" };
            let side = if p[2] < 0.0 { "left" } else { "right" };
            let prefix = format!("{end}_{side}_");
            for e in row {
                let name = &rig.names()[e.0 as usize];
                assert!(
                    name.starts_with(&prefix),
                    "{domain:?}: vertex {v} of {prefix} moves with {name}"
                );
            }
            blended += usize::from(row.len() > 1);
        }
        assert!(blended > 0, "{domain:?}: no blending at the knees");
    }
}

#[test]
fn tip_weights_give_the_tips_a_region() {
    let (c, rig) = quadruped_rig();
    let opts = SkinOptions {
        tip_weights: true,
        max_influences: 2,
        ..SkinOptions::default()
    };
    let b = bind(c.mesh.positions(), c.mesh.faces(), &rig, &opts).unwrap();
    check_rows(&b.weights, 2, rig.len());
    let tips = rig.child_counts();
    let on_tips = b
        .weights
        .iter()
        .filter(|r| r.iter().any(|e| tips[e.0 as usize] == 0))
        .count();
    assert!(on_tips > 0);
}

#[test]
fn a_triangle_soup_gets_the_weights_of_the_welded_mesh() {
    let (c, rig) = quadruped_rig();
    let m = &c.mesh;
    let (sp, sf) = soup(m.positions(), m.faces());
    for domain in [BindDomain::Proxy, BindDomain::Welded] {
        let opts = SkinOptions {
            domain,
            ..SkinOptions::default()
        };
        let welded = bind(m.positions(), m.faces(), &rig, &opts).unwrap();
        let soupy = bind(&sp, &sf, &rig, &opts).unwrap();
        for (f, t) in m.faces().iter().enumerate() {
            for (k, &tk) in t.iter().enumerate() {
                let a = &welded.weights[tk as usize];
                let b = &soupy.weights[3 * f + k];
                assert_eq!(a.len(), b.len(), "{domain:?}");
                if domain == BindDomain::Proxy {
                    // The same proxy: the same weights.
                    assert_eq!(a, b);
                    continue;
                }
                // The welded mesh is numbered otherwise: the same weights to
                // rounding, the joints the same but where two weights tie
                // at the cut of the 4 largest (twin limbs).
                let sorted = |r: &WeightRow| {
                    let mut w: Vec<f64> = r.iter().map(|e| e.1).collect();
                    w.sort_by(f64::total_cmp);
                    w
                };
                for (x, y) in sorted(a).iter().zip(&sorted(b)) {
                    assert!((x - y).abs() < 1e-6, "{a:?} {b:?}");
                }
                for e in a.iter().filter(|e| !b.iter().any(|f| f.0 == e.0)) {
                    let tied = b
                        .iter()
                        .any(|f| !a.iter().any(|g| g.0 == f.0) && (f.1 - e.1).abs() < 1e-6);
                    assert!(tied, "{a:?} {b:?}");
                }
            }
        }
    }
}

#[test]
fn a_small_separate_piece_follows_one_joint() {
    let (c, rig) = quadruped_rig();
    let head = c.skeleton.joints[rig.names().iter().position(|n| n == "head").unwrap()];
    let (mut p, mut f) = c.mesh.clone().into_parts();
    let eye = icosphere(0.02, 2);
    let base = p.len() as u32;
    let first_eye = p.len();
    p.extend(
        eye.positions()
            .iter()
            .map(|q| vec3::add(*q, vec3::add(head, [0.05, 0.05, 0.06]))),
    );
    f.extend(eye.faces().iter().map(|t| t.map(|v| v + base)));
    let b = bind(&p, &f, &rig, &SkinOptions::default()).unwrap();
    assert_eq!(b.report.rigid_pieces, 1);
    let first = &b.weights[first_eye];
    assert_eq!(first.len(), 1);
    assert!(b.weights[first_eye..].iter().all(|r| r == first));
}

#[test]
fn joint_order_of_the_rig_is_kept() {
    let (c, rig) = quadruped_rig();
    // Reverse the joints: children before parents.
    let n = rig.len();
    let rev = |i: usize| n - 1 - i;
    let flipped = SkeletonRig::try_new(
        (0..n).map(|i| rig.names()[rev(i)].clone()).collect(),
        (0..n).map(|i| rig.positions()[rev(i)]).collect(),
        (0..n)
            .map(|i| rig.parents()[rev(i)].map(|p| rev(p as usize) as u32))
            .collect(),
        None,
    )
    .unwrap();
    let a = bind(
        c.mesh.positions(),
        c.mesh.faces(),
        &rig,
        &SkinOptions::default(),
    )
    .unwrap();
    let b = bind(
        c.mesh.positions(),
        c.mesh.faces(),
        &flipped,
        &SkinOptions::default(),
    )
    .unwrap();
    for (ra, rb) in a.weights.iter().zip(&b.weights) {
        let mut mapped: WeightRow = rb
            .iter()
            .map(|&(j, w)| (rev(j as usize) as u32, w))
            .collect();
        mapped.sort_by_key(|e| e.0);
        assert_eq!(ra.len(), mapped.len());
        for (x, y) in ra.iter().zip(&mapped) {
            assert!(x.0 == y.0 && (x.1 - y.1).abs() < 1e-9);
        }
    }
}

#[test]
fn a_skeleton_in_other_units_or_elsewhere_is_refused() {
    let (c, rig) = quadruped_rig();
    let moved = |f: &dyn Fn([f64; 3]) -> [f64; 3]| {
        SkeletonRig::try_new(
            rig.names().to_vec(),
            rig.positions().iter().map(|&p| f(p)).collect(),
            rig.parents().to_vec(),
            None,
        )
        .unwrap()
    };
    let run = |r: &SkeletonRig| {
        bind(
            c.mesh.positions(),
            c.mesh.faces(),
            r,
            &SkinOptions::default(),
        )
    };
    assert!(matches!(
        run(&moved(&|p| vec3::scale(p, 0.01))),
        Err(BindError::SkeletonTooSmall { .. })
    ));
    assert!(matches!(
        run(&moved(&|p| vec3::scale(p, 100.0))),
        Err(BindError::JointFarFromMesh { .. })
    ));
    assert!(matches!(
        run(&moved(&|p| vec3::add(p, [0.0, 0.0, 0.5]))),
        Err(BindError::SkeletonOutside { .. })
    ));
    let bad_face = [[0, 1, 999_999]];
    assert!(matches!(
        bind(c.mesh.positions(), &bad_face, &rig, &SkinOptions::default()),
        Err(BindError::Mesh(ConditionError::IndexOutOfRange {
            face: 0,
            ..
        }))
    ));
}

/// A branching joint owns one bone with `Aligned`: to the child that goes
/// on its chain, at the root to the largest subtree; one to each child
/// with `All`; tips own none.
#[test]
fn a_branching_joint_owns_the_bone_of_its_chain() {
    let sk = Skeleton::new(vec![
        Joint::new("root", [0.0, 0.0, 0.0], None),
        Joint::new("spine", [0.0, 1.0, 0.0], Some(JointId(0))),
        Joint::new("tail", [0.0, -1.0, 0.0], Some(JointId(0))),
        Joint::new("neck", [0.0, 2.0, 0.1], Some(JointId(1))),
        Joint::new("arm", [1.0, 1.2, 0.0], Some(JointId(1))),
    ])
    .unwrap();
    let of = |bones: &[Bone], j: u32| -> Vec<[f64; 3]> {
        bones
            .iter()
            .filter(|b| b.joint == JointId(j))
            .map(|b| b.b)
            .collect()
    };
    let aligned = bones(&sk, false, BranchBones::Aligned, &[], &[]);
    assert_eq!(of(&aligned, 0), vec![[0.0, 1.0, 0.0]]);
    assert_eq!(of(&aligned, 1), vec![[0.0, 2.0, 0.1]]);
    assert!(of(&aligned, 2).is_empty() && of(&aligned, 3).is_empty());
    let all = bones(&sk, false, BranchBones::All, &[], &[]);
    assert_eq!(of(&all, 0).len(), 2);
    assert_eq!(of(&all, 1).len(), 2);
    let mean = bones(&sk, false, BranchBones::Mean, &[], &[]);
    let m = of(&mean, 1);
    assert!(
        m.len() == 1 && vec3::dist(m[0], [0.5, 1.6, 0.05]) < 1e-12,
        "{m:?}"
    );
    assert_eq!(
        of(&bones(&sk, false, BranchBones::Largest, &[], &[]), 1).len(),
        1
    );
}

/// A head whose children are two ears (up, to the sides and back) owns, besides
/// its chain's bone, the segment to the centroid of the vertices beyond it
/// that no segment reaches (the snout); the vertices between the ears,
/// whose closest point is on an ear's segment, are not part of it; a
/// joint with one child has no cap.
#[test]
fn a_branching_joint_owns_its_cap() {
    let sk = Skeleton::new(vec![
        Joint::new("neck", [0.0, 1.0, -1.0], None),
        Joint::new("head", [0.0, 1.0, 0.0], Some(JointId(0))),
        Joint::new("ear.l", [0.5, 1.5, -0.2], Some(JointId(1))),
        Joint::new("ear.r", [-0.5, 1.5, -0.2], Some(JointId(1))),
    ])
    .unwrap();
    // Snout: in front of the head (closest skeleton point: the head joint).
    let snout = [[0.0, 1.0, 1.0], [0.0, 1.2, 2.0], [0.0, 0.8, 3.0]];
    // Above the head between the ears, closest to the ear segments; on
    // the neck.
    let other = [[0.0, 1.6, 0.0], [0.3, 1.2, 0.0], [0.0, 1.0, -0.5]];
    let positions: Vec<[f64; 3]> = snout.iter().chain(&other).copied().collect();
    let b = bones(&sk, false, BranchBones::Aligned, &positions, &[]);
    let head: Vec<[f64; 3]> = b
        .iter()
        .filter(|b| b.joint == JointId(1))
        .map(|b| b.b)
        .collect();
    assert_eq!(head.len(), 2, "{head:?}");
    // The chain's bone (the ears tie against the neck's direction: the
    // first name wins) and the cap's.
    assert_eq!(head[0], [0.5, 1.5, -0.2]);
    assert!(vec3::dist(head[1], [0.0, 1.0, 2.0]) < 1e-12, "{head:?}");
    // The neck has one child: its only bone goes to the head.
    let neck: Vec<_> = b.iter().filter(|b| b.joint == JointId(0)).collect();
    assert_eq!(neck.len(), 1);
    assert_eq!(neck[0].b, [0.0, 1.0, 0.0]);
    // Without the snout, no cap.
    let b = bones(&sk, false, BranchBones::Aligned, &other, &[]);
    assert_eq!(b.iter().filter(|b| b.joint == JointId(1)).count(), 1);
}

/// A root joint below the feet (a control bone on the ground, outside the
/// surface) owns no bone: no vertex follows it; the rest is weighted as
/// without it.
#[test]
fn a_joint_outside_the_surface_owns_no_bone() {
    let m = crate::shapes::open_cylinder(0.2, 1.2, 16, 24);
    let inner = [[0.0, 0.0, 0.05], [0.0, 0.0, 0.6], [0.0, 0.0, 1.15]];
    let with_ground = SkeletonRig::try_new(
        vec!["ground".into(), "hip".into(), "knee".into(), "foot".into()],
        std::iter::once([0.0, 0.0, -0.2]).chain(inner).collect(),
        vec![None, Some(0), Some(1), Some(2)],
        None,
    )
    .unwrap();
    let opts = SkinOptions::default();
    let b = bind(m.positions(), m.faces(), &with_ground, &opts).unwrap();
    check_rows(&b.weights, 4, 4);
    assert!(b.weights.iter().all(|r| r.iter().all(|e| e.0 != 0)));
    let alone = SkeletonRig::try_new(
        vec!["hip".into(), "knee".into(), "foot".into()],
        inner.to_vec(),
        vec![None, Some(0), Some(1)],
        None,
    )
    .unwrap();
    let a = bind(m.positions(), m.faces(), &alone, &opts).unwrap();
    for (x, y) in b.weights.iter().zip(&a.weights) {
        assert_eq!(x.len(), y.len());
        for (p, q) in x.iter().zip(y) {
            assert!(p.0 == q.0 + 1 && (p.1 - q.1).abs() < 1e-9, "{x:?} {y:?}");
        }
    }
}
