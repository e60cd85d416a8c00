//! Tips through the proxy: the proxy blunts thin limbs (a tip
//! loses cells at a coarse grid), and the rig's tip joints on the proxy
//! path keep their offset from the asset's own tips, not the proxy's.

use reebrig::mesh::{RawMesh, vec3};
use reebrig::proxy::{PathKind, ProxyOptions, ProxyPolicy};
use reebrig::rig::{RigOptions, rig};
use reebrig::shapes::{CreatureParams, octopus};
use reebrig::skeleton::Skeleton;

/// The largest distance from a leaf of either skeleton to the nearest
/// leaf of the other.
fn tip_spread(a: &Skeleton, b: &Skeleton) -> f64 {
    let tips = |s: &Skeleton| -> Vec<[f64; 3]> {
        s.leaves().iter().map(|&j| s.joint(j).position).collect()
    };
    let (ta, tb) = (tips(a), tips(b));
    let mut worst: f64 = 0.0;
    for (x, y) in [(&ta, &tb), (&tb, &ta)] {
        for p in x {
            let d = y
                .iter()
                .map(|q| vec3::dist(*p, *q))
                .fold(f64::INFINITY, f64::min);
            worst = worst.max(d);
        }
    }
    worst
}

/// A thin-armed octopus through a coarse proxy (40 cells along its
/// longest side, where its arm tips are blunted): every tip joint of
/// either path is within 0.8 % of the diagonal of one of the other's.
/// Measured: 0.49 % with the tips moved to the asset's, 1.41 % with
/// the tips where the proxy's contours put them.
#[test]
fn thin_tips_through_a_coarse_proxy_match_the_direct_tips() {
    let c = octopus(
        8,
        &CreatureParams {
            limb_thickness: 0.75,
            ..CreatureParams::default()
        },
    );
    let raw = RawMesh::from(&c.mesh);
    let direct = rig(&raw, &RigOptions::default(), &mut |_| {}).unwrap();
    let via = rig(
        &raw,
        &RigOptions {
            proxy: ProxyPolicy::Always,
            proxy_options: ProxyOptions {
                resolution: 40,
                ..ProxyOptions::default()
            },
            ..RigOptions::default()
        },
        &mut |_| {},
    )
    .unwrap();
    assert_eq!(via.path.kind, PathKind::Proxy);
    let diag = c.mesh.diagonal();
    let (nd, nv) = (
        direct.skeleton().leaves().len(),
        via.skeleton().leaves().len(),
    );
    assert_eq!(nd, nv, "leaves");
    let spread = tip_spread(direct.skeleton(), via.skeleton()) / diag;
    assert!(spread <= 0.008, "tip spread {spread} of the diagonal");
}
