//! Morphology on the procedural creatures (whose true skeleton and sides
//! are known): class, head, template names, left and right against the
//! ground truth, weights on the template joints, and the same names under
//! rotation, scale, re-indexing and a new pose. The last tests read the shared
//! quadrupeds and bipeds (`#[ignore]`d: they need the shared mesh collection).

use crate::common;

use reebrig::mesh::{RawMesh, vec3};
use reebrig::morphology::{Class, NameStyle};
use reebrig::pose::{Pose, deform_lbs};
use reebrig::rig::{Features, Rig, RigOptions, rig};
use reebrig::shapes::{Creature, CreatureParams, biped, quadruped};
use reebrig::skeleton::{JointId, Side, Skeleton};
use reebrig::skin::SkinWeights;
use std::collections::{BTreeMap, BTreeSet};

/// Rigs a triangle mesh given as positions and faces.
fn rig_mesh(positions: &[[f64; 3]], faces: &[[u32; 3]], opts: &RigOptions) -> Rig {
    let mesh = RawMesh {
        positions: positions.to_vec(),
        faces: faces.to_vec(),
        non_triangle_faces: 0,
    };
    rig(&mesh, opts, &mut |_| {}).unwrap()
}

/// Rigs a procedural creature's mesh.
fn rig_creature(c: &Creature, opts: &RigOptions) -> Rig {
    rig_mesh(c.mesh.positions(), c.mesh.faces(), opts)
}

fn tips(c: &Creature) -> Features {
    Features::Vertices(c.tip_vertices().iter().map(|v| v.0).collect())
}

fn names(sk: &Skeleton) -> BTreeSet<String> {
    sk.joints().iter().map(|j| j.name.clone()).collect()
}

fn position(sk: &Skeleton, name: &str) -> [f64; 3] {
    sk.joint(sk.find(name).unwrap_or_else(|| panic!("no joint {name}")))
        .position
}

/// The skeleton is a tree with the parent before the child, unique names,
/// twins that point at each other with opposite sides.
fn check_tree(sk: &Skeleton) {
    let again = Skeleton::new(sk.joints().to_vec()).expect("a valid skeleton");
    assert_eq!(again.len(), sk.len());
    assert_eq!(names(sk).len(), sk.len(), "names are unique");
    for (i, j) in sk.joints().iter().enumerate() {
        if let Some(t) = j.twin {
            assert_eq!(sk.joint(t).twin, Some(JointId(i as u32)));
            assert!(
                matches!(
                    (j.side, sk.joint(t).side),
                    (Side::Left, Side::Right) | (Side::Right, Side::Left)
                ),
                "twins {} and {} are on opposite sides",
                j.name,
                sk.joint(t).name
            );
        }
        if j.name.ends_with(".L") {
            assert_eq!(j.side, Side::Left, "{}", j.name);
        }
        if j.name.ends_with(".R") {
            assert_eq!(j.side, Side::Right, "{}", j.name);
        }
    }
}

/// Total weight per joint.
fn weight_per_joint(r: &Rig) -> Vec<f64> {
    let mut w = vec![0.0; r.skeleton().len()];
    for row in &r.weights {
        let s: f64 = row.iter().map(|x| x.1).sum();
        assert!((s - 1.0).abs() < 1e-9, "weights sum to {s}");
        for &(j, x) in row {
            assert!(x >= 0.0);
            w[j.idx()] += x;
        }
    }
    w
}

const QUADRUPED_NAMES: [&str; 30] = [
    "pelvis",
    "spine_1",
    "spine_2",
    "spine_3",
    "chest",
    "neck",
    "head",
    "head_end",
    "tail_1",
    "hip.L",
    "hip.R",
    "thigh.L",
    "thigh.R",
    "knee.L",
    "knee.R",
    "ankle.L",
    "ankle.R",
    "foot.L",
    "foot.R",
    "scapula.L",
    "scapula.R",
    "shoulder.L",
    "shoulder.R",
    "upper_arm.L",
    "upper_arm.R",
    "elbow.L",
    "elbow.R",
    "wrist.L",
    "wrist.R",
    "front_foot.L",
];

#[test]
fn procedural_quadruped_is_a_quadruped_with_the_seed_template() {
    check_quadruped(&quadruped(&CreatureParams::default()));
}

/// The demo creature (the same quadruped, meshed finer): its symmetry walk
/// stops at the chest, where the neck and a chest bump leave as two single
/// branches, and the head must still be found at the snout, not the tail.
#[test]
fn demo_creature_has_its_head_at_the_snout() {
    check_quadruped(&reebrig::shapes::demo());
}

fn check_quadruped(c: &Creature) {
    let r = rig_creature(c, &RigOptions::default());
    let m = &r.morphology;
    assert_eq!(m.class, Class::Quadruped);
    assert_eq!(m.template, "quadruped");
    assert!(m.dot_pelvis.unwrap() > 0.8 && m.dot_shoulders.unwrap() > 0.8);
    // The head found is the snout (the true head end), not the tail.
    let diag = c.mesh.diagonal();
    let snout = c.skeleton.joints[c.skeleton.index_of("snout").unwrap()];
    let tail = c.skeleton.joints[c.skeleton.index_of("tail_tip").unwrap()];
    assert!(vec3::dist(m.head.position, snout) < vec3::dist(m.head.position, tail));
    assert!(vec3::dist(m.head.position, snout) < 0.1 * diag);
    let sk = r.skeleton();
    check_tree(sk);
    let have = names(sk);
    for n in QUADRUPED_NAMES {
        assert!(have.contains(n), "missing {n} in {have:?}");
    }
    assert_eq!(sk.joints()[0].name, "pelvis");
    // Left is the creature's own left (-z here): each named foot is
    // nearest the true foot of its side.
    for (ours, truth) in [
        ("foot.L", "back_left_foot"),
        ("foot.R", "back_right_foot"),
        ("front_foot.L", "front_left_foot"),
        ("front_foot.R", "front_right_foot"),
    ] {
        let p = position(sk, ours);
        let t = c.skeleton.joints[c.skeleton.index_of(truth).unwrap()];
        assert!(vec3::dist(p, t) < 0.08 * diag, "{ours} is not at {truth}");
    }
    // The pelvis moved towards the back, above the hips; the spine joints
    // lie between the pelvis and the chest.
    assert!(position(sk, "pelvis")[1] > position(sk, "thigh.L")[1]);
    let (pb, pe) = (position(sk, "pelvis"), position(sk, "chest"));
    for s in ["spine_1", "spine_2", "spine_3"] {
        let x = position(sk, s)[0];
        assert!(
            x > pb[0].min(pe[0]) && x < pb[0].max(pe[0]),
            "{s} off the spine"
        );
    }
    // Template joints carry weight (heat weights seeded by the rebinding).
    let w = weight_per_joint(&r);
    for n in ["hip.L", "spine_2", "knee.L", "elbow.R", "neck"] {
        assert!(w[sk.find(n).unwrap().idx()] > 1.0, "{n} moves no vertex");
    }
    // Neck and head are spread between the chest and the head's tip, not
    // bunched at the tip, where the field's contours shrink fast.
    let span = vec3::dist(position(sk, "chest"), position(sk, "head_end"));
    for (a, b) in [("chest", "neck"), ("neck", "head"), ("head", "head_end")] {
        let d = vec3::dist(position(sk, a), position(sk, b));
        assert!(d > 0.1 * span, "{a} to {b}: {d:.4} of {span:.4}");
    }
    let rv = m.reveret.as_ref().expect("proportions");
    assert!(rv.spine_length > 0.0 && rv.spine_tilt > 0.2 && rv.legs_height > 0.2);
}

/// The Reveret proportions against those of the creature's true skeleton,
/// measured the same way (module doc of `reebrig::morphology`): spine
/// length along the true pelvis, spine and chest joints; withers and croup
/// the back surface straight above the true chest and pelvis; heights above
/// the lowest point of the mesh (the creature stands on flat feet, +Y up).
#[test]
fn reveret_proportions_match_the_true_skeleton() {
    for c in [
        quadruped(&CreatureParams::default()),
        quadruped(&CreatureParams {
            limb_length: 1.4,
            ..CreatureParams::default()
        }),
    ] {
        let t = &c.skeleton;
        let at = |n: &str| t.joints[t.index_of(n).unwrap()];
        let (pelvis, spine, chest) = (at("pelvis"), at("spine"), at("chest"));
        let length = vec3::dist(pelvis, spine) + vec3::dist(spine, chest);
        let (m, f) = (c.mesh.positions(), c.mesh.faces());
        let up = [0.0, 1.0, 0.0];
        let ground = m.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
        let top = |p: [f64; 3]| reebrig::morphology::first_hit(m, f, p, up).unwrap()[1] - ground;
        let truth = (top(chest) / length, top(pelvis) / length);
        let r = rig_mesh(m, f, &RigOptions::default());
        assert_eq!(r.morphology.class, Class::Quadruped);
        let ours = r.morphology.reveret.clone().expect("proportions");
        for (name, o, t) in [
            ("spine tilt", ours.spine_tilt, truth.0),
            ("legs height", ours.legs_height, truth.1),
        ] {
            assert!(
                (o - t).abs() < 0.04 * t,
                "{name}: ours {o:.3}, true skeleton {t:.3}"
            );
        }
        assert!((ours.spine_length - length).abs() < 0.04 * length);
    }
}

#[test]
fn procedural_biped_is_a_biped_with_mixamo_names() {
    let c = biped(&CreatureParams::default());
    let mut opts = RigOptions {
        features: tips(&c),
        ..RigOptions::default()
    };
    opts.morphology.names = NameStyle::Mixamo;
    let r = rig_creature(&c, &opts);
    let m = &r.morphology;
    assert_eq!(m.class, Class::Biped);
    assert!(m.dot_pelvis.unwrap() < 0.3 && m.dot_shoulders.unwrap() < 0.3);
    let top = c.skeleton.joints[c.skeleton.index_of("head_top").unwrap()];
    assert!(vec3::dist(m.head.position, top) < 0.1 * c.mesh.diagonal());
    let sk = r.skeleton();
    check_tree(sk);
    for n in [
        "Hips",
        "Spine",
        "Spine1",
        "Spine2",
        "Neck",
        "Head",
        "HeadTop_End",
        "LeftShoulder",
        "LeftArm",
        "LeftForeArm",
        "LeftHand",
        "RightHand",
        "LeftUpLeg",
        "LeftLeg",
        "LeftFoot",
        "RightUpLeg",
        "RightLeg",
        "RightFoot",
    ] {
        assert!(sk.find(&format!("mixamorig:{n}")).is_some(), "missing {n}");
    }
    // Left is -z on the procedural biped; the knee is between hip and foot.
    for (ours, truth) in [
        ("mixamorig:LeftFoot", "left_ankle"),
        ("mixamorig:RightFoot", "right_ankle"),
        ("mixamorig:LeftHand", "left_wrist"),
    ] {
        let p = position(sk, ours);
        let t = c.skeleton.joints[c.skeleton.index_of(truth).unwrap()];
        assert!(
            vec3::dist(p, t) < 0.12 * c.mesh.diagonal(),
            "{ours} {p:?} is not at {truth} {t:?}"
        );
    }
    let (hip, knee, foot) = (
        position(sk, "mixamorig:LeftUpLeg"),
        position(sk, "mixamorig:LeftLeg"),
        position(sk, "mixamorig:LeftFoot"),
    );
    assert!(hip[1] > knee[1] && knee[1] > foot[1]);
    let w = weight_per_joint(&r);
    for n in [
        "mixamorig:Spine",
        "mixamorig:LeftLeg",
        "mixamorig:LeftShoulder",
    ] {
        assert!(w[sk.find(n).unwrap().idx()] > 1.0, "{n} moves no vertex");
    }
}

/// Rotated, scaled and re-indexed: the same class and names, and every
/// named joint where the transform puts it.
#[test]
fn names_are_stable_under_rotation_scale_and_reindexing() {
    let c = quadruped(&CreatureParams {
        resolution: 48,
        ..CreatureParams::default()
    });
    let base = rig_creature(&c, &RigOptions::default());
    // Rotation about a skew axis, scale 2.5, vertices in reverse order.
    let q = reebrig::pose::quat::from_axis_angle([0.3, 1.0, -0.4], 1.1).unwrap();
    let s = 2.5;
    let tf = |p: [f64; 3]| vec3::scale(reebrig::pose::quat::rotate(q, p), s);
    let n = c.mesh.num_vertices() as u32;
    let mut positions = vec![[0.0; 3]; n as usize];
    for (v, &p) in c.mesh.positions().iter().enumerate() {
        positions[(n - 1) as usize - v] = tf(p);
    }
    let faces: Vec<[u32; 3]> = c
        .mesh
        .faces()
        .iter()
        .map(|f| [n - 1 - f[1], n - 1 - f[2], n - 1 - f[0]])
        .collect();
    let moved = rig_mesh(&positions, &faces, &RigOptions::default());
    assert_eq!(moved.morphology.class, base.morphology.class);
    assert_eq!(names(moved.skeleton()), names(base.skeleton()));
    let diag = c.mesh.diagonal() * s;
    for j in base.skeleton().joints() {
        let p = position(moved.skeleton(), &j.name);
        assert!(
            vec3::dist(p, tf(j.position)) < 0.03 * diag,
            "{} moved by {:.3} of the diagonal",
            j.name,
            vec3::dist(p, tf(j.position)) / diag
        );
    }
}

/// Posed with its own rig (legs swung, neck bent): the same class and the
/// same names on each side.
#[test]
fn class_and_names_survive_a_new_pose() {
    for (kind, c) in [
        ("quadruped", quadruped(&CreatureParams::default())),
        ("biped", biped(&CreatureParams::default())),
    ] {
        let opts = RigOptions {
            features: tips(&c),
            ..RigOptions::default()
        };
        let rest = rig_creature(&c, &opts);
        let sk = rest.skeleton();
        let mut pose = Pose::rest(sk.len());
        let bends: &[(&str, [f64; 3], f64)] = if kind == "quadruped" {
            &[
                ("upper_arm.L", [0.0, 0.0, 1.0], 25.0),
                ("thigh.R", [0.0, 0.0, 1.0], -20.0),
                ("knee.L", [0.0, 0.0, 1.0], 30.0),
                ("neck", [0.0, 0.0, 1.0], -15.0),
            ]
        } else {
            &[
                ("shoulder.L", [1.0, 0.0, 0.0], 30.0),
                ("elbow.R", [0.0, 0.0, 1.0], 40.0),
                ("knee.L", [0.0, 0.0, 1.0], -30.0),
            ]
        };
        for &(name, axis, deg) in bends {
            let j = sk.find(name).unwrap_or_else(|| panic!("{kind}: no {name}"));
            pose.rotate(j, axis, deg).unwrap();
        }
        let w = SkinWeights::from_sparse(&rest.weights, sk.len()).unwrap();
        let posed = deform_lbs(c.mesh.positions(), &w, sk, &pose).unwrap();
        let again = rig_mesh(&posed, c.mesh.faces(), &opts);
        assert_eq!(again.morphology.class, rest.morphology.class, "{kind}");
        assert_eq!(names(again.skeleton()), names(sk), "{kind}");
        // Sides follow the limbs: each side's tip stays that side's.
        let sides: BTreeMap<String, Side> = sk
            .joints()
            .iter()
            .map(|j| (j.name.clone(), j.side))
            .collect();
        for j in again.skeleton().joints() {
            assert_eq!(Some(&j.side), sides.get(&j.name), "{kind}: {}", j.name);
        }
    }
}

#[test]
fn template_none_keeps_the_generic_skeleton_and_reports_the_class() {
    let c = quadruped(&CreatureParams {
        resolution: 48,
        ..CreatureParams::default()
    });
    let mut opts = RigOptions::default();
    opts.morphology.template = reebrig::morphology::Template::None;
    let r = rig_creature(&c, &opts);
    assert_eq!(r.morphology.template, "none");
    assert!(r.skeleton().find("pelvis").is_none());
    assert!(
        r.skeleton()
            .joints()
            .iter()
            .all(|j| j.origin != reebrig::skeleton::JointOrigin::Template)
    );
}

/// The shared quadrupeds and bipeds: the class found on the ones where it
/// is right today (a floor that must not regress), and a valid named tree
/// whenever a template applied.
#[test]
#[ignore = "needs ../shared/meshes or $REEBRIG_SHARED_MESHES: .ci/run runs it in release"]
fn shared_quadrupeds_and_bipeds_classify() {
    let dir = common::require_shared_meshes();
    let expect = [
        ("tosca_cat0.off", Class::Quadruped),
        ("tosca_horse0.off", Class::Quadruped),
        ("tosca_wolf0.off", Class::Quadruped),
        ("sumner_horse_cragl.obj", Class::Quadruped),
        ("sumner_cat_reference.obj", Class::Quadruped),
        ("sumner_elephant_cragl.obj", Class::Quadruped),
        ("odedstein_koala_lowres.obj", Class::Quadruped),
        ("alec_cow.obj", Class::Quadruped),
        ("libigl_horse_quad.obj", Class::Quadruped),
        ("vlasic_samba.obj", Class::Biped),
        ("alec_homer.obj", Class::Biped),
        ("cragl_pjump.obj", Class::Biped),
        // Not magicarticulate_pig: with the spatial beta its ears and
        // snout hang from one saddle, the walks pair an ear with the snout,
        // and it comes out "other" (two alike unpaired hind feet are no
        // head).
    ];
    for (file, class) in expect {
        let path = dir.join(file);
        let Ok(mesh) = reebrig::io::read_mesh(&path) else {
            eprintln!("{file}: not readable, skipped");
            continue;
        };
        let r = rig(&mesh, &RigOptions::default(), &mut |_| {}).unwrap();
        assert_eq!(r.morphology.class, class, "{file}");
        check_tree(r.skeleton());
        assert!(r.skeleton().find("pelvis").is_some(), "{file}");
        // The head is at an end of the shape, above the middle of the feet.
        assert!(r.morphology.head.confidence > 0.0, "{file}");
        if class == Class::Quadruped {
            // The template reads the axis from the head: the chest and the
            // front feet are on the head's side, the pelvis and the hind
            // feet on the other (the cow's walk starts at its tail and stops
            // short of the head).
            let sk = r.skeleton();
            let head = r.morphology.head.position;
            let d = |n: &str| vec3::dist(position(sk, n), head);
            assert!(d("chest") < d("pelvis"), "{file}: chest and pelvis swapped");
            // The head is no foot: it is not among the four lowest tips
            // (the files' own up axis: +Z for tosca, +Y for the others;
            // the elephant's trunk reaches the floor, but not its feet'
            // level).
            let up = if file.starts_with("tosca") { 2 } else { 1 };
            let mut low: Vec<f64> = sk
                .leaves()
                .iter()
                .map(|&l| sk.joint(l).position[up])
                .collect();
            low.sort_by(f64::total_cmp);
            assert!(
                low.len() > 4 && head[up] > low[3],
                "{file}: the head is as low as a foot"
            );
            for side in ["L", "R"] {
                let (front, hind) = (format!("front_foot.{side}"), format!("foot.{side}"));
                assert!(d(&front) < d(&hind), "{file}: {front} is behind {hind}");
            }
            // No weight crosses between legs: a vertex bound
            // mostly to the lower part of one leg has no weight on the lower
            // part of another.
            let lower = |name: &str| -> Option<usize> {
                let (base, side) = name.rsplit_once('.')?;
                let front = match base {
                    "knee" | "ankle" | "foot" => 0,
                    "elbow" | "wrist" | "front_foot" => 2,
                    _ => return None,
                };
                Some(front + usize::from(side == "R"))
            };
            let leg: Vec<Option<usize>> = sk.joints().iter().map(|j| lower(&j.name)).collect();
            let mut checked = 0;
            for (v, row) in r.weights.iter().enumerate() {
                let Some(&(main, _)) = row.iter().max_by(|a, b| a.1.total_cmp(&b.1)) else {
                    continue;
                };
                let Some(l) = leg[main.idx()] else { continue };
                checked += 1;
                for &(j, w) in row {
                    if let Some(k) = leg[j.idx()] {
                        assert!(
                            k == l || w == 0.0,
                            "{file}: vertex {v} of {} has weight {w} on {}",
                            sk.joint(main).name,
                            sk.joint(j).name
                        );
                    }
                }
            }
            assert!(checked > 0, "{file}: no vertex on a lower leg");
        }
    }
}

/// Left and right of the shared bipeds against their feet: a foot lies in
/// front of its knee (its lowest vertices, those nearer that knee than the
/// other, against the knee, across the spine), so the two feet give the
/// facing and the character's left is `up x forward`; `knee.L` must be on
/// it. Checked by eye on pictures of the seven (the face, the toes): the
/// feet's cue is right on all of them (tosca_michael0 and briceno_pdance
/// face backwards when the legs' drop from the hips decides the sign of
/// the pelvis triangle's normal, which leans along the spine).
#[test]
#[ignore = "needs ../shared/meshes or $REEBRIG_SHARED_MESHES: .ci/run runs it in release"]
fn shared_bipeds_take_left_and_right_from_their_facing() {
    let dir = common::require_shared_meshes();
    for file in [
        "vlasic_samba.obj",
        "alec_homer.obj",
        "cragl_pjump.obj",
        "briceno_pdance.obj",
        "libigl_decimated-knight.off",
        "tosca_michael0.off",
        "puppeteer_spiderman.obj",
    ] {
        let Ok(mesh) = reebrig::io::read_mesh(&dir.join(file)) else {
            eprintln!("{file}: not readable, skipped");
            continue;
        };
        let r = rig(&mesh, &RigOptions::default(), &mut |_| {}).unwrap();
        assert_eq!(r.morphology.class, Class::Biped, "{file}");
        let sk = r.skeleton();
        let up = vec3::sub(position(sk, "head"), position(sk, "pelvis"));
        let up = vec3::scale(up, 1.0 / vec3::norm(up));
        let height = |p: [f64; 3]| vec3::dot(p, up);
        let (lo, hi) = mesh
            .positions
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &p| {
                (a.min(height(p)), b.max(height(p)))
            });
        let (kl, kr) = (position(sk, "knee.L"), position(sk, "knee.R"));
        let mut forward = [0.0; 3];
        for (knee, other) in [(kl, kr), (kr, kl)] {
            let foot: Vec<[f64; 3]> = mesh
                .positions
                .iter()
                .copied()
                .filter(|&p| {
                    height(p) < lo + 0.05 * (hi - lo) && vec3::dist(p, knee) < vec3::dist(p, other)
                })
                .collect();
            assert!(!foot.is_empty(), "{file}: no foot");
            let c = foot.iter().fold([0.0; 3], |a, &p| vec3::add(a, p));
            let d = vec3::sub(vec3::scale(c, 1.0 / foot.len() as f64), knee);
            forward = vec3::add(forward, vec3::sub(d, vec3::scale(up, vec3::dot(d, up))));
        }
        let left = vec3::cross(up, forward);
        assert!(
            vec3::dot(vec3::sub(kl, kr), left) > 0.0,
            "{file}: knee.L is on the character's right"
        );
    }
}

/// The procedural biped posed with its own rig in a T pose (arms raised to
/// the horizontal: the shoulder triangle of seed 5.1 flattens) and with
/// the arms down and a leg forward: still a biped, with the same names and
/// sides.
#[test]
fn biped_class_and_names_hold_across_poses() {
    let c = biped(&CreatureParams::default());
    let opts = RigOptions {
        features: tips(&c),
        ..RigOptions::default()
    };
    let rest = rig_creature(&c, &opts);
    assert_eq!(rest.morphology.class, Class::Biped);
    let sk = rest.skeleton();
    // The head joint sits in the head, between the true neck and the crown
    // (not on the crown with the head tip).
    let truth = |n: &str| c.skeleton.joints[c.skeleton.index_of(n).unwrap()];
    let head = position(sk, "head");
    assert!(
        truth("neck")[1] < head[1] && head[1] < truth("head_top")[1] - 0.02,
        "head at {head:?}"
    );
    let sides: BTreeMap<String, Side> = sk
        .joints()
        .iter()
        .map(|j| (j.name.clone(), j.side))
        .collect();
    let w = SkinWeights::from_sparse(&rest.weights, sk.len()).unwrap();
    // Left is -z, the biped faces +x: about +x, a positive angle raises
    // the left arm and lowers the right one.
    type Bends<'a> = &'a [(&'a str, [f64; 3], f64)];
    let poses: [(&str, Bends); 2] = [
        (
            "T pose",
            &[
                ("shoulder.L", [1.0, 0.0, 0.0], 35.0),
                ("shoulder.R", [1.0, 0.0, 0.0], -35.0),
            ],
        ),
        (
            "arms down, step",
            &[
                ("shoulder.L", [1.0, 0.0, 0.0], -30.0),
                ("shoulder.R", [1.0, 0.0, 0.0], 30.0),
                ("hip.L", [0.0, 0.0, 1.0], 25.0),
                ("knee.R", [0.0, 0.0, 1.0], -20.0),
            ],
        ),
    ];
    for (what, bends) in poses {
        let mut pose = Pose::rest(sk.len());
        for &(name, axis, deg) in bends {
            let j = sk.find(name).unwrap_or_else(|| panic!("{what}: no {name}"));
            pose.rotate(j, axis, deg).unwrap();
        }
        let posed = deform_lbs(c.mesh.positions(), &w, sk, &pose).unwrap();
        let again = rig_mesh(&posed, c.mesh.faces(), &opts);
        assert_eq!(again.morphology.class, Class::Biped, "{what}");
        assert_eq!(names(again.skeleton()), names(sk), "{what}");
        for j in again.skeleton().joints() {
            assert_eq!(Some(&j.side), sides.get(&j.name), "{what}: {}", j.name);
        }
        // The left hand is still on the -z side of the pelvis.
        let (hand, pelvis) = (
            position(again.skeleton(), "hand_end.L"),
            position(again.skeleton(), "pelvis"),
        );
        assert!(hand[2] < pelvis[2], "{what}: hand_end.L at {hand:?}");
    }
}

/// The procedural quadruped posed with its own rig, found from scratch
/// (automatic tips, automatic head), as a user would rig a posed asset:
/// a gallop (both front legs forward, both hind legs back, as
/// magicarticulate_dog runs), a walking stride (diagonal legs swung
/// opposite ways), the head lowered and the tail raised. Each keeps the
/// class and the names, and the head found is the posed snout.
#[test]
fn quadruped_found_from_scratch_keeps_class_names_and_head_across_poses() {
    let c = quadruped(&CreatureParams::default());
    let opts = RigOptions::default();
    let rest = rig_creature(&c, &opts);
    assert_eq!(rest.morphology.class, Class::Quadruped);
    let sk = rest.skeleton();
    let z = [0.0, 0.0, 1.0];
    type Bends = Vec<(&'static str, f64)>;
    let poses: [(&str, Bends); 4] = [
        (
            "gallop",
            vec![
                ("upper_arm.L", 50.0),
                ("upper_arm.R", 45.0),
                ("thigh.L", -45.0),
                ("thigh.R", -40.0),
            ],
        ),
        (
            "stride",
            vec![
                ("upper_arm.L", 35.0),
                ("upper_arm.R", -30.0),
                ("thigh.L", -30.0),
                ("thigh.R", 30.0),
            ],
        ),
        ("head lowered", vec![("neck", -35.0)]),
        ("tail raised", vec![("tail_1", 60.0)]),
    ];
    let w = SkinWeights::from_sparse(&rest.weights, sk.len()).unwrap();
    // The posed snout: the vertex nearest the true snout, moved by the pose.
    let snout = c.skeleton.joints[c.skeleton.index_of("snout").unwrap()];
    let tip = (0..c.mesh.positions().len())
        .min_by(|&a, &b| {
            vec3::dist(c.mesh.positions()[a], snout)
                .total_cmp(&vec3::dist(c.mesh.positions()[b], snout))
        })
        .unwrap();
    let diag = c.mesh.diagonal();
    for (what, bends) in poses {
        let mut pose = Pose::rest(sk.len());
        for (name, deg) in bends {
            let j = sk.find(name).unwrap_or_else(|| panic!("no {name}"));
            pose.rotate(j, z, deg).unwrap();
        }
        let posed = deform_lbs(c.mesh.positions(), &w, sk, &pose).unwrap();
        let again = rig_mesh(&posed, c.mesh.faces(), &opts);
        let m = &again.morphology;
        assert_eq!(m.class, Class::Quadruped, "{what}");
        assert_eq!(names(again.skeleton()), names(sk), "{what}");
        let d = vec3::dist(m.head.position, posed[tip]);
        assert!(d < 0.1 * diag, "{what}: head {d:.3} from the snout");
    }
}

/// Where the symmetry walk pairs nothing (a negative weight tolerance
/// makes every two subtrees unequal, as the unequal hands and the loops
/// of clothed artist characters do), the limb pairs come from geometry:
/// the procedural biped and quadruped keep their class and template, and
/// the biped's head is still at the top of its head.
#[test]
fn without_symmetry_pairs_the_frame_comes_from_geometry() {
    for (c, class) in [
        (biped(&CreatureParams::default()), Class::Biped),
        (quadruped(&CreatureParams::default()), Class::Quadruped),
    ] {
        let mut opts = RigOptions {
            features: tips(&c),
            ..RigOptions::default()
        };
        opts.embed.symmetry.weight_tolerance = -1.0;
        let r = rig_creature(&c, &opts);
        assert!(r.embedded.symmetry.mirror.is_empty(), "the walk paired");
        let m = &r.morphology;
        assert_eq!(m.class, class);
        assert_ne!(m.template, "none", "{class:?}");
        check_tree(r.skeleton());
        if class == Class::Biped {
            for name in ["hip.L", "hip.R", "shoulder.L", "shoulder.R", "head"] {
                position(r.skeleton(), name);
            }
        }
    }
}

/// Where no walk pairs anything from any tip (a negative weight tolerance,
/// as an armoured knight's unequal arms), with everything automatic (tips,
/// source, head): the head comes from the tips from which the limbs pair
/// by geometry, so the procedural biped and quadruped are still found,
/// with the head at the head: the biped's above its shoulders, the
/// quadruped's at its snout's end of the body.
#[test]
fn without_any_walk_pair_the_head_comes_from_geometry() {
    for (c, class, head_end) in [
        (biped(&CreatureParams::default()), Class::Biped, "head_top"),
        (
            quadruped(&CreatureParams::default()),
            Class::Quadruped,
            "snout",
        ),
    ] {
        let mut opts = RigOptions::default();
        opts.embed.symmetry.weight_tolerance = -1.0;
        let r = rig_creature(&c, &opts);
        let m = &r.morphology;
        assert_eq!(m.head.mirror_pairs, 0, "{class:?}: the walk paired");
        assert_eq!(m.class, class);
        assert_eq!(m.head.how, "auto", "{class:?}");
        let truth = |n: &str| c.skeleton.joints[c.skeleton.index_of(n).unwrap()];
        let end = truth(head_end);
        // The head is nearer the true head's end than any foot is.
        let d = vec3::dist(m.head.position, end);
        for foot in c
            .skeleton
            .names
            .iter()
            .filter(|n| n.contains("foot") || n.contains("toe"))
        {
            assert!(
                d < vec3::dist(truth(foot), end),
                "{class:?}: head {d:.3} from {head_end}"
            );
        }
    }
}

/// `--up auto`: the procedural biped and quadruped (+Y up) turned so that
/// their up is +Z, -X or -Y give that axis as `up_axis`, and the files'
/// frame of the default named options turns it back to +Y.
#[test]
fn the_up_axis_is_found_whichever_way_the_character_stands() {
    use reebrig::rig::named::NamedOptions;
    type Turn = fn([f64; 3]) -> [f64; 3];
    let turns: [(&str, Turn); 4] = [
        ("+y", |p| p),
        ("+z", |[x, y, z]| [x, -z, y]),
        ("-x", |[x, y, z]| [-y, x, z]),
        ("-y", |[x, y, z]| [x, -y, -z]),
    ];
    for c in [
        biped(&CreatureParams::default()),
        quadruped(&CreatureParams::default()),
    ] {
        for (axis, turn) in turns {
            let positions: Vec<[f64; 3]> = c.mesh.positions().iter().map(|&p| turn(p)).collect();
            let opts = RigOptions {
                features: tips(&c),
                ..RigOptions::default()
            };
            let r = rig_mesh(&positions, c.mesh.faces(), &opts);
            let m = &r.morphology;
            assert_eq!(m.up_axis, Some(axis), "{:?} turned to {axis}", m.class);
            let export = NamedOptions::default().export_for(m);
            let up = turn([0.0, 1.0, 0.0]);
            let back = match export.transform {
                Some(t) => std::array::from_fn(|i| (0..3).map(|k| t[i][k] * up[k]).sum::<f64>()),
                None => up,
            };
            assert_eq!(back, [0.0, 1.0, 0.0], "{axis}");
        }
    }
}

/// The class follows from the shape, not from the way it lies: the
/// procedural biped (legs long, the case a quadruped's triangles may
/// mislead), quadruped and hand, stood +Z up and lying on their side, get
/// the class they get +Y up, and the biped and quadruped theirs.
#[test]
fn the_class_is_the_same_standing_or_lying_down() {
    type Turn = fn([f64; 3]) -> [f64; 3];
    let turns: [Turn; 3] = [
        |[x, y, z]| [x, -z, y],
        |[x, y, z]| [-y, x, z],
        |[x, y, z]| [z, x, y],
    ];
    let long = CreatureParams {
        resolution: 48,
        limb_length: 1.5,
        ..CreatureParams::default()
    };
    let short = CreatureParams {
        resolution: 48,
        ..CreatureParams::default()
    };
    let cases = [
        (biped(&long), Some(Class::Biped)),
        (quadruped(&short), Some(Class::Quadruped)),
        (reebrig::shapes::hand(&short), None),
    ];
    for (c, want) in cases {
        let opts = RigOptions {
            features: tips(&c),
            ..RigOptions::default()
        };
        let base = rig_creature(&c, &opts).morphology.class;
        if let Some(w) = want {
            assert_eq!(base, w);
        }
        for turn in turns {
            let positions: Vec<[f64; 3]> = c.mesh.positions().iter().map(|&p| turn(p)).collect();
            let r = rig_mesh(&positions, c.mesh.faces(), &opts);
            assert_eq!(
                r.morphology.class,
                base,
                "turned: {:?}",
                turn([0.0, 1.0, 0.0])
            );
        }
    }
}

/// The default `Subdivide::Untemplated`: a skeleton no template applies to
/// (the procedural octopus; the biped with `--template none`) is the one
/// `Subdivide::Auto` gives, a templated one (the biped) the one without
/// extra joints.
#[test]
fn extra_joints_only_where_no_template_applies() {
    use reebrig::embed::Subdivide;
    use reebrig::morphology::Template;
    use reebrig::shapes::octopus;
    let joints = |c: &Creature, template: Template, sub: Option<Subdivide>| {
        let mut opts = RigOptions::default();
        opts.morphology.template = template;
        if let Some(s) = sub {
            opts.embed.subdivide = s;
        }
        let r = rig_creature(c, &opts);
        let sk = r.skeleton();
        let joints: Vec<(String, Option<JointId>, [f64; 3])> = sk
            .joints()
            .iter()
            .map(|j| (j.name.clone(), j.parent, j.position))
            .collect();
        (r.morphology.template, joints)
    };
    let body = biped(&CreatureParams::default());
    let arms = octopus(6, &CreatureParams::default());
    let cases = [
        (&arms, Template::Auto, Subdivide::Auto, "none"),
        (&body, Template::None, Subdivide::Auto, "none"),
        (&body, Template::Auto, Subdivide::None, "biped"),
    ];
    for (c, template, same_as, kind) in cases {
        let (t, default) = joints(c, template, None);
        assert_eq!(t, kind);
        assert_eq!(
            default,
            joints(c, template, Some(same_as.clone())).1,
            "{kind} {same_as:?}"
        );
    }
    // The two choices differ on the untemplated biped: the test can fail.
    let (_, none) = joints(&body, Template::None, Some(Subdivide::None));
    assert_ne!(none, joints(&body, Template::None, None).1);
}
