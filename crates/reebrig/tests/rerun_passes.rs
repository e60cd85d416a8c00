//! The passes of the pipeline (`rig.rs`: the first pass, the rerun from the
//! head, the retry, the probe) on procedural shapes: a head that is a guess
//! (its thickness within 10 % of another end's) is not kept when the rerun
//! from it finds no class, so the rig is the first pass, the same as with
//! no template at all (issue 7: the direct and proxy paths break such
//! near-ties differently, libigl_octopus_low_surface's default skeletons
//! were 15.3 % apart for the generic ones' 2.5 %).

use reebrig::mesh::RawMesh;
use reebrig::morphology::{Class, Template};
use reebrig::proxy::ProxyPolicy;
use reebrig::rig::{RigOptions, rig};
use reebrig::shapes::{CreatureKind, CreatureParams, creature};

/// The hand (five fingers of near-equal thickness) and the 4-arm octopus
/// (four equal arms) have near-tied head candidates, on both paths. The
/// rig keeps the first pass: no rerun, a warning, and the very skeleton of
/// the pipeline without a template (which never reruns). Before the rule,
/// the rerun from the guessed head was kept and its skeleton differed.
#[test]
fn a_guessed_head_that_finds_no_class_keeps_the_first_pass() {
    for kind in [CreatureKind::Hand, CreatureKind::Octopus { arms: 4 }] {
        let c = creature(kind, &CreatureParams::default());
        let m = RawMesh::from(&c.mesh);
        for proxy in [ProxyPolicy::Never, ProxyPolicy::Always] {
            let opts = RigOptions {
                proxy,
                ..RigOptions::default()
            };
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
            let pos = |s: &reebrig::skeleton::Skeleton| -> Vec<[f64; 3]> {
                s.joints().iter().map(|j| j.position).collect()
            };
            assert_eq!(pos(g.skeleton()), pos(r.skeleton()), "{kind:?} {proxy:?}");
        }
    }
}

/// A confident head is still rerun from: the procedural quadruped's head
/// (confidence above 0.2 on both paths) becomes the source and classifies.
#[test]
fn a_confident_head_is_still_the_source_of_a_rerun() {
    let c = creature(CreatureKind::Quadruped, &CreatureParams::default());
    let m = RawMesh::from(&c.mesh);
    for proxy in [ProxyPolicy::Never, ProxyPolicy::Always] {
        let opts = RigOptions {
            proxy,
            ..RigOptions::default()
        };
        let r = rig(&m, &opts, &mut |_| {}).unwrap();
        assert!(r.morphology.head.confidence >= 0.1, "{proxy:?}");
        assert!(r.morphology.rerun, "{proxy:?}");
        assert_eq!(r.morphology.class, Class::Quadruped, "{proxy:?}");
        assert!(!r.warnings.iter().any(|w| w.contains("guess")), "{proxy:?}");
    }
}
