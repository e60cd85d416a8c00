use super::*;
use crate::io::rignet::parse_rig_text;

/// A rig from joints `(name, position, parent)` and optional weight rows.
fn rig(
    joints: &[(&str, [f64; 3], Option<u32>)],
    weights: Option<Vec<Vec<(u32, f64)>>>,
) -> SkeletonRig {
    SkeletonRig::try_new(
        joints.iter().map(|j| j.0.to_string()).collect(),
        joints.iter().map(|j| j.1).collect(),
        joints.iter().map(|j| j.2).collect(),
        weights,
    )
    .unwrap()
}

/// A rig of one bone, joints "a" (the root) and "b".
fn bone(a: [f64; 3], b: [f64; 3]) -> SkeletonRig {
    rig(&[("a", a, None), ("b", b, Some(0))], None)
}

/// The unit cube [0, 1]^3, outward oriented; corner `x + 2y + 4z`.
pub(crate) fn cube() -> RawMesh {
    let positions = (0..8)
        .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
        .collect();
    let faces = vec![
        [0, 2, 3],
        [0, 3, 1],
        [4, 5, 7],
        [4, 7, 6],
        [0, 1, 5],
        [0, 5, 4],
        [2, 6, 7],
        [2, 7, 3],
        [0, 4, 6],
        [0, 6, 2],
        [1, 3, 7],
        [1, 7, 5],
    ];
    RawMesh {
        positions,
        faces,
        non_triangle_faces: 0,
    }
}

/// A branching rig and a second one near it, for the invariants.
fn pair() -> (SkeletonRig, SkeletonRig) {
    let a = rig(
        &[
            ("r", [0.5, 0.2, 0.5], None),
            ("s", [0.5, 0.8, 0.5], Some(0)),
            ("l", [0.2, 0.9, 0.4], Some(1)),
            ("t", [0.8, 0.9, 0.6], Some(1)),
        ],
        None,
    );
    let b = rig(
        &[
            ("r", [0.45, 0.1, 0.5], None),
            ("s", [0.5, 0.7, 0.55], Some(0)),
            ("t", [0.9, 0.95, 0.5], Some(1)),
        ],
        None,
    );
    (a, b)
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

#[test]
fn parallel_bones_one_apart() {
    let a = bone([0.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
    let b = bone([1.0, 0.0, 0.0], [1.0, 1.0, 0.0]);
    let m = evaluate(&a, &b, None).unwrap();
    assert_eq!(m.length, 1.0);
    assert!(close(m.cd_j2j, 1.0));
    assert!(close(m.cd_j2b.unwrap(), 1.0));
    assert!(close(m.cd_b2b.unwrap(), 1.0));
    assert_eq!((m.joints_pred, m.joints_ref, m.max_children), (2, 2, 1));
    assert_eq!(m.bones_inside, None);
    assert_eq!(m.skin_l1, None);
}

#[test]
fn hand_computed_chamfers() {
    // PRED: one bone (0,0,0)-(0,2,0). REF: (0,0,0)-(0,1,0)-(1,1,0), whose
    // joints span a unit box.
    let a = bone([0.0, 0.0, 0.0], [0.0, 2.0, 0.0]);
    let b = rig(
        &[
            ("p", [0.0, 0.0, 0.0], None),
            ("q", [0.0, 1.0, 0.0], Some(0)),
            ("s", [1.0, 1.0, 0.0], Some(1)),
        ],
        None,
    );
    let m = evaluate(&a, &b, None).unwrap();
    // A -> B joints: 0, 1; B -> A joints: 0, 1, sqrt 2.
    let j2j = 0.5 * (0.5 + (1.0 + 2f64.sqrt()) / 3.0);
    assert!(close(m.cd_j2j, j2j), "{}", m.cd_j2j);
    // A joints -> B bones: 0, 1; B joints -> A's bone: 0, 0, 1.
    assert!(close(m.cd_j2b.unwrap(), 0.5 * (0.5 + 1.0 / 3.0)));
    assert_eq!(m.max_children, 1);
}

#[test]
fn bone_samples_every_half_percent() {
    let a = bone([0.0, 0.0, 0.0], [0.5, 0.0, 0.0]);
    let s = bone_samples(&a, 1.0);
    assert_eq!(s.len(), 101);
    assert_eq!(s[0], [0.0, 0.0, 0.0]);
    assert_eq!(s[100], [0.5, 0.0, 0.0]);
    assert!(close(s[1][0], 0.005));
    assert_eq!(bone_samples(&a, 10.0).len(), 11);
}

#[test]
fn bone_through_and_outside_a_cube() {
    let mesh = cube();
    // From the centre out along +x: 10 % (x = 0.7) inside, 30 % (1.1) and
    // beyond outside.
    let through = bone([0.5, 0.5, 0.5], [2.5, 0.5, 0.5]);
    assert!(close(bones_inside(&through, &mesh).unwrap(), 0.2));
    let inside = bone([0.2, 0.5, 0.5], [0.8, 0.5, 0.5]);
    assert_eq!(bones_inside(&inside, &mesh), Some(1.0));
    let outside = bone([2.0, 0.5, 0.5], [3.0, 0.5, 0.5]);
    assert_eq!(bones_inside(&outside, &mesh), Some(0.0));
    let m = evaluate(&through, &inside, Some(&mesh)).unwrap();
    assert_eq!(m.length, 1.0);
    assert!(close(m.bones_inside.unwrap(), 0.2));
}

#[test]
fn skin_precision_recall_l1_by_name() {
    let joints_ref = [
        ("a", [0.0, 0.0, 0.0], None),
        ("b", [0.0, 1.0, 0.0], Some(0)),
        ("c", [1.0, 1.0, 0.0], Some(1)),
    ];
    // Vertex 0: REF a/b halves, PRED all a: precision 1, recall 1/2, L1 1.
    // Vertex 1: REF c, PRED x (not in REF): 0, 0, L1 2. Vertex 2: REF
    // leaves it unweighted, not counted.
    let reference = rig(
        &joints_ref,
        Some(vec![vec![(0, 0.5), (1, 0.5)], vec![(2, 1.0)], vec![]]),
    );
    let pred = rig(
        &[
            ("x", [1.0, 1.0, 0.0], None),
            ("a", [0.0, 0.0, 0.0], Some(0)),
            ("b", [0.0, 1.0, 0.0], Some(1)),
        ],
        Some(vec![vec![(1, 2.0)], vec![(0, 1.0)], vec![(2, 1.0)]]),
    );
    let m = evaluate(&pred, &reference, None).unwrap();
    assert!(close(m.skin_precision.unwrap(), 0.5));
    assert!(close(m.skin_recall.unwrap(), 0.25));
    assert!(close(m.skin_l1.unwrap(), 1.5));
    // Weights on one side only: not computable.
    let bare = pred.clone().without_weights();
    assert_eq!(
        evaluate(&bare, &reference, None).unwrap().skin_precision,
        None
    );
}

#[test]
fn a_rig_against_itself_is_zero() {
    let (a, _) = pair();
    let weighted = rig(
        &[
            ("a", [0.0, 0.0, 0.0], None),
            ("b", [0.0, 1.0, 0.0], Some(0)),
        ],
        Some(vec![vec![(0, 0.3), (1, 0.7)], vec![(1, 1.0)]]),
    );
    for r in [&a, &weighted] {
        let m = evaluate(r, r, Some(&cube())).unwrap();
        assert_eq!((m.cd_j2j, m.cd_j2b, m.cd_b2b), (0.0, Some(0.0), Some(0.0)));
    }
    let m = evaluate(&weighted, &weighted, None).unwrap();
    assert_eq!(
        (m.skin_precision, m.skin_recall, m.skin_l1),
        (Some(1.0), Some(1.0), Some(0.0))
    );
}

#[test]
fn chamfers_are_symmetric() {
    let (a, b) = pair();
    let mesh = cube();
    let ab = evaluate(&a, &b, Some(&mesh)).unwrap();
    let ba = evaluate(&b, &a, Some(&mesh)).unwrap();
    assert!(close(ab.cd_j2j, ba.cd_j2j));
    assert!(close(ab.cd_j2b.unwrap(), ba.cd_j2b.unwrap()));
    assert!(close(ab.cd_b2b.unwrap(), ba.cd_b2b.unwrap()));
    assert!(ab.cd_j2j > 0.0 && ab.cd_b2b.unwrap() > 0.0);
    assert_eq!(
        (ab.joints_pred, ab.joints_ref),
        (ba.joints_ref, ba.joints_pred)
    );
    assert_eq!((ab.max_children, ba.max_children), (2, 1));
}

#[test]
fn scaling_everything_changes_nothing() {
    let (a, b) = pair();
    let mesh = cube();
    let s = 7.5;
    let scaled = |r: &SkeletonRig| {
        SkeletonRig::try_new(
            r.names().to_vec(),
            r.positions().iter().map(|p| p.map(|x| x * s)).collect(),
            r.parents().to_vec(),
            None,
        )
        .unwrap()
    };
    let big_mesh = RawMesh {
        positions: mesh.positions.iter().map(|p| p.map(|x| x * s)).collect(),
        ..mesh.clone()
    };
    let m = evaluate(&a, &b, Some(&mesh)).unwrap();
    let big = evaluate(&scaled(&a), &scaled(&b), Some(&big_mesh)).unwrap();
    let near = |x: f64, y: f64| (x - y).abs() < 1e-9;
    assert!(near(m.cd_j2j, big.cd_j2j));
    assert!(near(m.cd_j2b.unwrap(), big.cd_j2b.unwrap()));
    assert!(near(m.cd_b2b.unwrap(), big.cd_b2b.unwrap()));
    assert_eq!(m.bones_inside, big.bones_inside);
    assert_eq!(big.length, s);
}

#[test]
fn json_keys_are_rignets() {
    let text = "joints r 0 0 0\njoints t 0 1 0\nroot r\nhier r t\n";
    let a = parse_rig_text(text, None).unwrap();
    let v = serde_json::to_value(evaluate(&a, &a, None).unwrap()).unwrap();
    let mut keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    keys.sort_unstable();
    assert_eq!(
        keys,
        [
            "bones_inside",
            "cd_b2b",
            "cd_j2b",
            "cd_j2j",
            "joints_pred",
            "joints_ref",
            "max_children",
            "skin_deformation",
            "skin_l1",
            "skin_precision",
            "skin_recall"
        ]
    );
}

#[test]
fn one_joint_reference_without_mesh_is_an_error() {
    let one = rig(&[("r", [1.0, 2.0, 3.0], None)], None);
    assert!(matches!(
        evaluate(&one, &one, None),
        Err(EvalError::NoLength { .. })
    ));
    let m = evaluate(&one, &one, Some(&cube())).unwrap();
    assert_eq!((m.cd_j2j, m.cd_j2b, m.max_children), (0.0, None, 0));
}

/// The deformation error: 0 for equal weights, positive for others, the
/// same for equal inputs, none without a mesh.
#[test]
fn deformation_is_zero_for_equal_weights_only() {
    let text = "joints r 0 0 0\njoints k 0 1 0\njoints t 0 2 0\nroot r\nhier r k\nhier k t\n";
    let mesh = RawMesh {
        positions: vec![[0.1, 0.5, 0.0], [0.1, 1.5, 0.0], [-0.1, 1.9, 0.0]],
        faces: vec![[0, 1, 2]],
        non_triangle_faces: 0,
    };
    let with = |rows: &str| parse_rig_text(&format!("{text}{rows}"), Some(3)).unwrap();
    let a = with("skin 0 r 1\nskin 1 k 1\nskin 2 k 0.5 t 0.5\n");
    let b = with("skin 0 r 1\nskin 1 r 1\nskin 2 k 0.5 t 0.5\n");
    let same = evaluate(&a, &a, Some(&mesh))
        .unwrap()
        .skin_deformation
        .unwrap();
    assert!(same.abs() < 1e-12);
    let d = evaluate(&b, &a, Some(&mesh))
        .unwrap()
        .skin_deformation
        .unwrap();
    assert!(d > 1e-3, "{d}");
    assert_eq!(
        evaluate(&b, &a, Some(&mesh)).unwrap().skin_deformation,
        Some(d)
    );
    assert_eq!(evaluate(&b, &a, None).unwrap().skin_deformation, None);
}
