//! The proxy path on the shared collection: on the clean closed meshes (closed,
//! edge-manifold, one component in MANIFEST.tsv), rigging through the
//! proxy (`ProxyPolicy::Always`) and directly must give skeletons of the
//! same branching structure (root, forks and tips with their child
//! counts; joints inside a bone only subdivide it) with those joints
//! within 2 % of the bounding-box diagonal of each other. Prints one line
//! per mesh. Ignored: it needs the collection (`common`) and takes minutes
//! in a debug build (`.ci/run` runs it in release, 40 s). The second test:
//! on the quadruped-category meshes whose skeleton has four named legs
//! (template), by either path, no vertex of a lower leg (its largest weight
//! on a knee or elbow subtree) has any weight on another leg.

use crate::common;

use reebrig::embed::Subdivide;
use reebrig::proxy::ProxyPolicy;
use reebrig::rig::{RigOptions, rig};
use reebrig::skeleton::Skeleton;

/// None when both skeletons agree; else what differs.
fn compare(a: &Skeleton, b: &Skeleton, tol: f64) -> Option<String> {
    match a.branching_distance(b) {
        Err(e) => Some(e),
        Ok(worst) => (worst > tol).then(|| {
            format!(
                "a joint {:.1} % of the diagonal away",
                100.0 * worst / (tol / 0.02)
            )
        }),
    }
}

#[test]
#[ignore = "minutes in debug, needs ../shared/meshes: .ci/run runs it in release"]
fn proxy_and_direct_skeletons_agree_on_clean_closed_meshes() {
    let dir = common::require_shared_meshes();
    // (with the default options, with no extra joints) agreeing; meshes.
    let (mut agree, mut plain, mut total) = (0, 0, 0);
    for row in common::manifest(&dir) {
        if row["closed"] != "yes" || row["edge_manifold"] != "yes" || row["components"] != "1" {
            continue;
        }
        let file = &row["file"];
        let raw = reebrig::io::read_mesh(&dir.join(file)).expect("readable");
        let tol = |r: &reebrig::rig::Rig| 0.02 * r.conditioned.mesh.diagonal();
        total += 1;
        for (sub, count) in [(None, &mut agree), (Some(Subdivide::None), &mut plain)] {
            let opts = |p| {
                let mut o = RigOptions {
                    proxy: p,
                    ..RigOptions::default()
                };
                if let Some(s) = sub.clone() {
                    o.embed.subdivide = s;
                }
                o
            };
            let direct = rig(&raw, &opts(ProxyPolicy::Never), &mut |_| {}).expect("direct rig");
            let via = rig(&raw, &opts(ProxyPolicy::Always), &mut |_| {}).expect("proxy rig");
            let what = if sub.is_some() {
                "no extra joints"
            } else {
                "defaults"
            };
            match compare(direct.skeleton(), via.skeleton(), tol(&direct)) {
                None => {
                    *count += 1;
                    eprintln!("{file} ({what}): same skeleton");
                }
                Some(why) => eprintln!("{file} ({what}): differs: {why}"),
            }
        }
    }
    eprintln!("{agree} of {total} clean closed meshes agree, {plain} with no extra joints");
    assert!(total > 0);
    // With no extra joints, the graph and its forks:
    // 18 of 26 agree at 128 cells (`FLOOR_PERCENT`). The others:
    // pdance (the proxy webs two fingers), pjump (genus 1 vs 0: the proxy
    // closes a handle thinner than a cell), pig (genus
    // 4, its face's ornament loops split differently), centaur (the rerun
    // from the human head: fingertips 4+3 vs 3+2), octopus_low (2.5 %: an
    // arm tip the proxy blunts), cow (8.5 %: the proxy joins the tail to
    // the rump) and spot (3.6 %: a fork on a fat body where the contour's
    // centre moves 3 diagonals per unit of field; the direct path itself
    // moves it on the mesh split 1 -> 4), hand_closed (accessory pruning
    // keeps one more short finger bump on the proxy: 6 vs 7 children at
    // the palm). A floor that must not regress;
    // the aim is all of them.
    assert!(plain * 100 >= total * FLOOR_PERCENT, "{plain} of {total}");
    // With the defaults, the skeletons no template applies to also get
    // joints where their limbs bend (`Subdivide::Untemplated`), and the
    // bends of the proxy's smoother surface differ: 16 of 26 agree
    // (3holes: a joint 2.7 % away; armadillo: a bend's joint at a fork).
    assert!(
        agree * 100 >= total * DEFAULT_FLOOR_PERCENT,
        "{agree} of {total}"
    );
}

/// Percentage of clean closed meshes that must agree (18 of 26 = 69 %
/// measured).
const FLOOR_PERCENT: usize = 69;

/// Percentage that must agree with the default options (16 of 26 = 61 %
/// measured).
const DEFAULT_FLOOR_PERCENT: usize = 61;

/// A leg: its root's name, its joints, the joints of its lower part.
type Leg = (String, Vec<bool>, Vec<bool>);

/// The four legs of a skeleton the quadruped template named: per leg, its
/// joints (the subtree of `thigh.*` or `upper_arm.*`) and its lower part
/// (the subtree of its `knee.*` or `elbow.*`). `None` unless there are
/// exactly four.
fn named_legs(sk: &Skeleton) -> Option<Vec<Leg>> {
    let subtree = |root: usize| {
        let mut inside = vec![false; sk.len()];
        inside[root] = true;
        // Parents come before children in a skeleton's order is not
        // promised: iterate to a fixed point.
        loop {
            let mut changed = false;
            for (i, j) in sk.joints().iter().enumerate() {
                if let Some(p) = j.parent
                    && inside[p.idx()]
                    && !inside[i]
                {
                    inside[i] = true;
                    changed = true;
                }
            }
            if !changed {
                return inside;
            }
        }
    };
    let mut legs = Vec::new();
    for (i, j) in sk.joints().iter().enumerate() {
        let lower = if j.name.starts_with("thigh") {
            "knee"
        } else if j.name.starts_with("upper_arm") {
            "elbow"
        } else {
            continue;
        };
        let all = subtree(i);
        let knee = (0..sk.len()).find(|&k| all[k] && sk.joints()[k].name.starts_with(lower))?;
        legs.push((j.name.clone(), all, subtree(knee)));
    }
    (legs.len() == 4).then_some(legs)
}

#[test]
#[ignore = "a minute in debug, needs ../shared/meshes: .ci/run runs it in release"]
fn no_weight_crosses_between_the_legs_of_the_shared_quadrupeds() {
    let dir = common::require_shared_meshes();
    let mut tested = 0;
    let mut crossing_total = 0;
    for row in common::manifest(&dir) {
        if row["category"] != "quadruped" {
            continue;
        }
        let file = &row["file"];
        let raw = reebrig::io::read_mesh(&dir.join(file)).expect("readable");
        for policy in [ProxyPolicy::Auto, ProxyPolicy::Always] {
            let opts = RigOptions {
                proxy: policy,
                ..RigOptions::default()
            };
            let r = rig(&raw, &opts, &mut |_| {}).expect("rig");
            let sk = r.skeleton();
            let Some(legs) = named_legs(sk) else {
                eprintln!(
                    "{} ({}): no four named legs (class {:?}): skipped",
                    file,
                    r.path.kind.name(),
                    r.morphology.class
                );
                continue;
            };
            // A vertex of a lower leg: its largest weight is on a joint of
            // that leg's lower part. It must have no weight on another leg.
            let (mut checked, mut crossing) = (0, 0);
            for w in &r.weights {
                let Some(&(top, _)) = w.iter().max_by(|a, b| a.1.total_cmp(&b.1)) else {
                    continue;
                };
                let Some(l) = legs.iter().position(|leg| leg.2[top.idx()]) else {
                    continue;
                };
                checked += 1;
                let crosses = w.iter().any(|&(j, x)| {
                    x > 0.0
                        && legs
                            .iter()
                            .enumerate()
                            .any(|(k, leg)| k != l && leg.1[j.idx()])
                });
                crossing += crosses as usize;
            }
            eprintln!(
                "{} ({}): {checked} lower-leg vertices, {crossing} with weight on another leg",
                file,
                r.path.kind.name()
            );
            assert!(checked > 0, "{}: no lower-leg vertex", file);
            tested += 1;
            crossing_total += crossing;
        }
    }
    eprintln!("{tested} quadruped rigs with four named legs, {crossing_total} crossing vertices");
    assert!(tested > 0);
    assert_eq!(crossing_total, 0);
}
