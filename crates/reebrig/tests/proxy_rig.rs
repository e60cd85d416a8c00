//! The proxy path of the pipeline on procedural shapes: the same
//! skeleton through the proxy as directly on a clean creature, no weight
//! crossing between legs, open and multi-component soups rigged through
//! one proxy with every vertex as read skinned, the piece policies.

use reebrig::mesh::RawMesh;
use reebrig::proxy::{PathKind, Pieces, ProxyOptions, ProxyPolicy};
use reebrig::rig::{Rig, RigOptions, rig};
use reebrig::shapes::{CreatureParams, icosphere, quadruped, sphere_with_holes};
use reebrig::skeleton::{JointId, Skeleton};
use reebrig::skin::SkinWeights;

fn with(policy: ProxyPolicy) -> RigOptions {
    RigOptions {
        proxy: policy,
        ..RigOptions::default()
    }
}

/// Both skeletons have the same branching structure and each branching
/// joint is within `tol` of one of the other with the same child count.
fn same_skeleton(a: &Skeleton, b: &Skeleton, tol: f64) -> Result<(), String> {
    let worst = a.branching_distance(b)?;
    if worst > tol {
        return Err(format!(
            "a branching joint has no partner within {tol}: {worst}"
        ));
    }
    Ok(())
}

fn check_weights(r: &Rig, vertices: usize) {
    assert_eq!(r.weights.len(), vertices);
    let w = SkinWeights::from_sparse(&r.weights, r.skeleton().len()).unwrap();
    assert_eq!(w.len(), vertices);
    for list in &r.weights {
        assert!(list.len() <= 4 && !list.is_empty());
        let s: f64 = list.iter().map(|e| e.1).sum();
        assert!((s - 1.0).abs() < 1e-9 && list.iter().all(|e| e.1 >= 0.0));
    }
}

#[test]
fn quadruped_through_the_proxy_matches_direct_and_no_weight_crosses_legs() {
    let c = quadruped(&CreatureParams::default());
    let m = RawMesh::from(&c.mesh);
    // The generic skeletons: the test compares the skeleton's topology;
    // a template then re-places joints from each path's own contours.
    let generic = |mut o: RigOptions| {
        o.morphology.template = reebrig::morphology::Template::None;
        o
    };
    let direct = rig(&m, &generic(RigOptions::default()), &mut |_| {}).unwrap();
    assert_eq!(direct.path.kind, PathKind::Direct, "{}", direct.path.reason);
    assert!(direct.proxy.is_none());
    let via = rig(&m, &generic(with(ProxyPolicy::Always)), &mut |_| {}).unwrap();
    assert_eq!(via.path.kind, PathKind::Proxy);
    assert!(via.proxy.as_ref().unwrap().mesh.is_closed());
    assert!(via.timings.iter().any(|t| t.0.name() == "proxy"));
    let diag = c.mesh.diagonal();
    same_skeleton(direct.skeleton(), via.skeleton(), 0.02 * diag).unwrap();
    check_weights(&via, m.positions.len());

    no_weight_crosses_legs(&c, &m, &[&direct, &via], 0.0);
}

/// Legs from the true skeleton: a vertex is on the lower leg L when its
/// nearest true bone is L's knee/elbow -> foot; a joint of the rig
/// belongs to leg L when its nearest true bone is one of L's bones. Every
/// leg has a joint, and no lower-leg vertex has a weight above `most` on
/// another leg.
fn no_weight_crosses_legs(c: &reebrig::shapes::Creature, m: &RawMesh, rigs: &[&Rig], most: f64) {
    let ts = &c.skeleton;
    let legs = ["front_left_", "front_right_", "back_left_", "back_right_"];
    let seg = |p: [f64; 3], b: [usize; 2]| {
        reebrig::skin::point_segment_distance(p, ts.joints[b[0]], ts.joints[b[1]])
    };
    let nearest_bone = |p: [f64; 3]| {
        ts.bones()
            .into_iter()
            .min_by(|&a, &b| seg(p, a).total_cmp(&seg(p, b)))
            .unwrap()
    };
    let leg_of_bone = |b: [usize; 2]| {
        legs.iter()
            .position(|l| ts.names[b[1]].starts_with(l) && ts.names[b[0]].starts_with(l))
    };
    for r in rigs {
        let sk = r.skeleton();
        let joint_leg: Vec<Option<usize>> = sk
            .joints()
            .iter()
            .map(|j| leg_of_bone(nearest_bone(j.position)))
            .collect();
        for (l, name) in legs.iter().enumerate() {
            assert!(joint_leg.contains(&Some(l)), "no joint on leg {name}");
        }
        let mut checked = 0;
        for (v, p) in m.positions.iter().enumerate() {
            let b = nearest_bone(*p);
            let Some(l) = leg_of_bone(b) else { continue };
            if !ts.names[b[1]].ends_with("foot") {
                continue;
            }
            checked += 1;
            for &(j, w) in &r.weights[v] {
                if let Some(k) = joint_leg[j.idx()] {
                    assert!(
                        k == l || w <= most,
                        "path {}: vertex {v} of {} has weight {w} on joint {} of {}",
                        r.path.kind.name(),
                        legs[l],
                        sk.joint(j).name,
                        legs[k]
                    );
                }
            }
        }
        assert!(checked > 100);
    }
}

/// Open and multi-component soups take the proxy (a coarse grid: what is
/// checked is the path and the pieces, not the proxy's detail).
#[test]
fn open_and_multi_component_soups_rig_through_one_proxy() {
    let coarse = RigOptions {
        proxy_options: ProxyOptions {
            resolution: 64,
            ..ProxyOptions::default()
        },
        ..RigOptions::default()
    };
    // A sphere with holes: open, so auto takes the proxy.
    let s = sphere_with_holes(3, 3);
    let m = RawMesh::from(&s);
    let r = rig(&m, &coarse, &mut |_| {}).unwrap();
    assert_eq!(r.path.kind, PathKind::Proxy);
    assert!(r.path.reason.contains("boundary"), "{}", r.path.reason);
    assert!(r.warnings.iter().any(|w| w.contains("proxy path")));
    check_weights(&r, m.positions.len());

    // Two overlapping balls and a small separate one: one soup.
    let a = icosphere(1.0, 3);
    let mut p = a.positions().to_vec();
    let mut f = a.faces().to_vec();
    for (s, o) in [(0.7, [1.3, 0.0, 0.0]), (0.1, [0.0, 1.5, 0.0])] {
        let n = p.len() as u32;
        p.extend(
            a.positions()
                .iter()
                .map(|q| [q[0] * s + o[0], q[1] * s + o[1], q[2] * s + o[2]]),
        );
        f.extend(a.faces().iter().map(|t| t.map(|i| i + n)));
    }
    let soup = RawMesh {
        positions: p,
        faces: f,
        non_triangle_faces: 0,
    };
    let small: Vec<usize> = (2 * a.num_vertices()..3 * a.num_vertices()).collect();
    let r = rig(&soup, &coarse, &mut |_| {}).unwrap();
    assert_eq!(r.path.kind, PathKind::Proxy);
    assert!(r.path.reason.contains("3 components"), "{}", r.path.reason);
    let proxy = r.proxy.as_ref().unwrap();
    assert_eq!(proxy.mesh.components().len(), 1);
    check_weights(&r, soup.positions.len());
    // Attached piece: moves rigidly (one weight list for all its vertices).
    for &v in &small {
        assert_eq!(r.weights[v], r.weights[small[0]]);
    }
    // Ignored piece: bound to the root, and not in the proxy.
    let opts = RigOptions {
        pieces: Pieces::Ignore,
        ..coarse
    };
    let ri = rig(&soup, &opts, &mut |_| {}).unwrap();
    let root = ri
        .skeleton()
        .joints()
        .iter()
        .position(|j| j.parent.is_none())
        .unwrap();
    for &v in &small {
        assert_eq!(ri.weights[v], vec![(JointId(root as u32), 1.0)]);
    }
    check_weights(&ri, soup.positions.len());
}

#[test]
#[ignore = "slow in debug: .ci/run runs it in release"]
fn never_keeps_the_direct_path_and_flat_sheets_fall_back() {
    let s = sphere_with_holes(3, 2);
    let r = rig(&RawMesh::from(&s), &with(ProxyPolicy::Never), &mut |_| {}).unwrap();
    assert_eq!(r.path.kind, PathKind::Direct);
    assert!(r.proxy.is_none());
    // A flat disk has no volume: auto falls back with a warning, always
    // is an error.
    let d = reebrig::shapes::disk(1.0, 6);
    let r = rig(&RawMesh::from(&d), &RigOptions::default(), &mut |_| {}).unwrap();
    assert_eq!(r.path.kind, PathKind::Direct);
    assert!(r.warnings.iter().any(|w| w.contains("falling back")));
    let e = rig(&RawMesh::from(&d), &with(ProxyPolicy::Always), &mut |_| {}).unwrap_err();
    assert!(e.to_string().contains("no volume"), "{e}");
}

/// Metamorphic: each procedural creature rigged directly and
/// through its proxy, with the default pipeline (spatial beta, template
/// by class), gives the same branching: same child counts, every
/// branching joint within 2 % of the diagonal of one of the other's.
/// Not for every octopus: with 3, 4 or 5 arms the forks agree (the
/// spatial beta keeps them one fork of 6 children rather than forks of 2,
/// 3 and 3) but one joint is 20-30 % of the diagonal away; with 6 arms the
/// proxy's pass finds one feature point fewer.
#[test]
#[ignore = "slow in debug: .ci/run runs it in release"]
fn every_creature_forks_alike_through_the_proxy() {
    use reebrig::shapes::{CreatureKind, creature};
    for kind in [
        CreatureKind::Quadruped,
        CreatureKind::Biped,
        CreatureKind::Hand,
        CreatureKind::Octopus { arms: 7 },
        CreatureKind::Octopus { arms: 8 },
    ] {
        let c = creature(kind, &CreatureParams::default());
        let m = RawMesh::from(&c.mesh);
        let direct = rig(&m, &RigOptions::default(), &mut |_| {}).unwrap();
        let via = rig(&m, &with(ProxyPolicy::Always), &mut |_| {}).unwrap();
        assert_eq!(via.path.kind, PathKind::Proxy);
        let tol = 0.02 * c.mesh.diagonal();
        same_skeleton(direct.skeleton(), via.skeleton(), tol)
            .unwrap_or_else(|e| panic!("{kind:?}: {e}"));
        // Every true tip has a tip of the rig (the octopus's mantle top is
        // one more).
        assert!(
            direct.skeleton().leaves().len() >= c.skeleton.leaves().len(),
            "{kind:?}"
        );
    }
    // The octopuses of 4 and 5 arms: at least the same child counts.
    let counts = |s: &Skeleton| {
        let mut d: Vec<usize> = s.branching().iter().map(|b| b.1).collect();
        d.sort_unstable();
        d
    };
    for arms in [4, 5] {
        let c = creature(CreatureKind::Octopus { arms }, &CreatureParams::default());
        let m = RawMesh::from(&c.mesh);
        let direct = rig(&m, &RigOptions::default(), &mut |_| {}).unwrap();
        let via = rig(&m, &with(ProxyPolicy::Always), &mut |_| {}).unwrap();
        assert_eq!(
            counts(direct.skeleton()),
            counts(via.skeleton()),
            "{arms} arms"
        );
    }
}

/// Above the vertex budget (large meshes) the proxy samples the
/// clustered soup and the features are searched on the proxy: the
/// quadruped split twice (about 69k vertices) with a budget of 20 000
/// (its proxy at the default resolution has about 17k) takes that path
/// and still has its four legs and the skeleton of the direct path.
/// No weight crosses between its legs: the proxy of the clustered soup
/// joins the front legs somewhere, and the transfer drops blended weights
/// below 0.01 (the heat weights' threshold), which would cross there.
#[test]
#[ignore = "slow in debug: .ci/run runs it in release"]
fn above_the_budget_the_quadruped_keeps_its_legs() {
    let c = quadruped(&CreatureParams::default());
    let (mut p, f) = c.mesh.clone().into_parts();
    let once = reebrig::shapes::subdivide(&mut p, &f);
    let faces = reebrig::shapes::subdivide(&mut p, &once);
    let m = RawMesh {
        positions: p,
        faces,
        non_triangle_faces: 0,
    };
    let mut o = RigOptions::default();
    o.morphology.template = reebrig::morphology::Template::None;
    let direct = rig(&m, &o, &mut |_| {}).unwrap();
    assert_eq!(direct.path.kind, PathKind::Direct, "{}", direct.path.reason);
    o.proxy_options.vertex_budget = 10_000;
    let large = rig(&m, &o, &mut |_| {}).unwrap();
    assert_eq!(large.path.kind, PathKind::Proxy);
    assert!(
        large.path.reason.contains("budget"),
        "{}",
        large.path.reason
    );
    let proxy = large.proxy.as_ref().unwrap();
    assert!(proxy.mesh.num_vertices() <= 10_000);
    check_weights(&large, m.positions.len());
    let diag = c.mesh.diagonal();
    same_skeleton(direct.skeleton(), large.skeleton(), 0.02 * diag).unwrap();
    no_weight_crosses_legs(&c, &m, &[&large], 0.0);

    // User feature points index the mesh as read (the split keeps the
    // quadruped's vertices first): each becomes a tip of the skeleton.
    let tips = c.tip_vertices();
    o.features = reebrig::rig::Features::Vertices(tips.iter().map(|v| v.0).collect());
    o.source = reebrig::rig::Source::Vertex(tips[0].0);
    let given = rig(&m, &o, &mut |_| {}).unwrap();
    assert!(given.path.reason.contains("budget"));
    check_weights(&given, m.positions.len());
    let sk = given.skeleton();
    for v in &tips {
        let p = m.positions[v.idx()];
        let near = sk
            .joints()
            .iter()
            .map(|j| reebrig::mesh::vec3::dist(j.position, p))
            .fold(f64::INFINITY, f64::min);
        assert!(
            near < 0.05 * diag,
            "tip vertex {} has no joint near it",
            v.0
        );
    }
}
