//! The passes of the pipeline (`rig/head.rs`: the first pass, the rerun
//! from the head, the retry, the probe) on procedural shapes, and the
//! [`Rigger`] that keeps each stage's result across runs. A head that is a
//! guess (its thickness within 10 % of another end's) is not kept when the
//! rerun from it finds no class, so the rig is the first pass, the same as
//! with no template at all (the direct and proxy paths break such near-ties
//! differently).

use reebrig::mesh::RawMesh;
use reebrig::morphology::{Class, Template};
use reebrig::proxy::ProxyPolicy;
use reebrig::rig::{Rig, RigOptions, Rigger, Stage, rig};
use reebrig::shapes::{CreatureKind, CreatureParams, creature};

/// The joint positions of a skeleton.
fn positions(s: &reebrig::skeleton::Skeleton) -> Vec<[f64; 3]> {
    s.joints().iter().map(|j| j.position).collect()
}

/// The procedural creature of `kind` as read.
fn mesh_of(kind: CreatureKind) -> RawMesh {
    RawMesh::from(&creature(kind, &CreatureParams::default()).mesh)
}

/// Options with `proxy` as the path policy, the rest default.
fn with_proxy(proxy: ProxyPolicy) -> RigOptions {
    RigOptions {
        proxy,
        ..RigOptions::default()
    }
}

/// The hand (five fingers of near-equal thickness) and the 4-arm octopus
/// (four equal arms) have near-tied head candidates, on both paths. The
/// rig keeps the first pass: no rerun, a warning, and the very skeleton of
/// the pipeline without a template (which never reruns).
#[test]
fn a_guessed_head_that_finds_no_class_keeps_the_first_pass() {
    for kind in [CreatureKind::Hand, CreatureKind::Octopus { arms: 4 }] {
        let m = mesh_of(kind);
        for proxy in [ProxyPolicy::Never, ProxyPolicy::Always] {
            let opts = with_proxy(proxy);
            let r = rig(&m, &opts, &mut |_| {}).unwrap();
            let h = &r.morphology.head;
            // The premise: a near-tie among at least two ends, no class.
            assert!(
                h.how == "auto" && h.candidates.len() >= 2 && h.confidence < 0.1,
                "{kind:?} {proxy:?}: {h:?}"
            );
            assert_eq!(r.morphology.class, Class::Other, "{kind:?} {proxy:?}");
            assert!(!r.morphology.rerun, "{kind:?} {proxy:?}");
            assert!(
                r.warnings.iter().any(|w| w.contains("guess")),
                "{kind:?} {proxy:?}: {:?}",
                r.warnings
            );
            let mut generic = opts.clone();
            generic.morphology.template = Template::None;
            let g = rig(&m, &generic, &mut |_| {}).unwrap();
            assert_eq!(g.source, r.source, "{kind:?} {proxy:?}");
            assert_eq!(
                positions(g.skeleton()),
                positions(r.skeleton()),
                "{kind:?} {proxy:?}"
            );
        }
    }
}

/// A confident head is still rerun from: the procedural quadruped's head
/// (confidence above 0.2 on both paths) becomes the source and classifies.
#[test]
fn a_confident_head_is_still_the_source_of_a_rerun() {
    let m = mesh_of(CreatureKind::Quadruped);
    for proxy in [ProxyPolicy::Never, ProxyPolicy::Always] {
        let r = rig(&m, &with_proxy(proxy), &mut |_| {}).unwrap();
        assert!(r.morphology.head.confidence >= 0.1, "{proxy:?}");
        assert!(r.morphology.rerun, "{proxy:?}");
        assert_eq!(r.morphology.class, Class::Quadruped, "{proxy:?}");
        assert!(!r.warnings.iter().any(|w| w.contains("guess")), "{proxy:?}");
    }
}

/// Asserts that two rigs have the same skeleton, weights, source, class and
/// warnings.
fn assert_same_rig(a: &Rig, b: &Rig, what: &str) {
    assert_eq!(a.source, b.source, "{what}: source");
    assert_eq!(positions(a.skeleton()), positions(b.skeleton()), "{what}");
    assert_eq!(a.weights, b.weights, "{what}: weights");
    assert_eq!(a.morphology.class, b.morphology.class, "{what}: class");
    assert_eq!(a.morphology.rerun, b.morphology.rerun, "{what}: rerun");
    assert_eq!(a.simplified, b.simplified, "{what}: simplified graph");
    assert_eq!(a.warnings, b.warnings, "{what}: warnings");
}

/// A rigger's run is the full rig, and running it again from simplify with
/// the same options gives the same rig without a new field: the quadruped
/// reruns from its head, so both passes' fields are kept and read again.
#[test]
fn a_rigger_run_again_from_simplify_is_the_full_rig() {
    let m = mesh_of(CreatureKind::Quadruped);
    for proxy in [ProxyPolicy::Never, ProxyPolicy::Always] {
        let opts = with_proxy(proxy);
        let full = rig(&m, &opts, &mut |_| {}).unwrap();
        assert!(full.morphology.rerun, "{proxy:?}: the premise, a rerun");
        let mut rigger = Rigger::new(&m, &opts, &mut |_| {}).unwrap();
        let first = rigger.run(&mut |_| {}).unwrap();
        assert_same_rig(&first, &full, "run");
        let fields = rigger.computed(Stage::Field);
        assert_eq!(fields, 2, "{proxy:?}: the first pass and the rerun");
        let again = rigger
            .run_from(Stage::Simplify, &opts, &mut |_| {})
            .unwrap();
        assert_same_rig(&again, &full, "run_from(Simplify)");
        assert_eq!(rigger.computed(Stage::Field), fields, "{proxy:?}");
        assert_eq!(rigger.computed(Stage::Features), fields, "{proxy:?}");
        assert_eq!(rigger.computed(Stage::Condition), 1, "{proxy:?}");
        assert_eq!(rigger.computed(Stage::Simplify), 4, "{proxy:?}");
    }
}

/// New simplification options (a slider moved in a front end): the rigger
/// gives what a full rig with them gives, from the field it kept. The
/// hand's knuckle saddles merge into one fork at the default betas and stay
/// apart with no contraction; without a template there is one pass, so one
/// field.
#[test]
fn a_rigger_with_new_betas_is_the_full_rig_with_them() {
    let m = mesh_of(CreatureKind::Hand);
    let mut opts = RigOptions::default();
    opts.morphology.template = Template::None;
    let mut moved = opts.clone();
    moved.simplify.beta = 0.0;
    moved.simplify.spatial_beta = 0.0;
    let full = rig(&m, &moved, &mut |_| {}).unwrap();
    let mut rigger = Rigger::new(&m, &opts, &mut |_| {}).unwrap();
    let before = rigger.run(&mut |_| {}).unwrap();
    assert_ne!(before.simplified, full.simplified, "the premise");
    let again = rigger
        .run_from(Stage::Simplify, &moved, &mut |_| {})
        .unwrap();
    assert_same_rig(&again, &full, "new betas");
    assert_eq!(rigger.computed(Stage::Field), 1);
    assert_eq!(rigger.computed(Stage::Simplify), 2);
}

/// Options of an earlier stage than the one asked for are not ignored:
/// run_from(Skin) with new feature options computes the features again.
#[test]
fn a_rigger_runs_again_from_the_first_stage_whose_options_changed() {
    let m = mesh_of(CreatureKind::Quadruped);
    let opts = RigOptions::default();
    let mut rigger = Rigger::new(&m, &opts, &mut |_| {}).unwrap();
    rigger.run(&mut |_| {}).unwrap();
    let features = rigger.computed(Stage::Features);
    let mut moved = opts.clone();
    moved.snap_tolerance = 0.1;
    assert_eq!(moved.first_difference(&opts), Some(Stage::Features));
    let again = rigger.run_from(Stage::Skin, &moved, &mut |_| {}).unwrap();
    assert!(rigger.computed(Stage::Features) > features);
    assert_eq!(rigger.computed(Stage::Condition), 1);
    let full = rig(&m, &moved, &mut |_| {}).unwrap();
    assert_same_rig(&again, &full, "new snap tolerance");
}
