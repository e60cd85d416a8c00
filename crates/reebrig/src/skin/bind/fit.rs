//! A skeleton in other units than its mesh, brought to the mesh's:
//! [`fit_units`].
//!
//! A change of units scales positions about the origin by a known factor
//! (metres, centimetres, millimetres, inches, feet), so the fit tries
//! those factors and keeps the one that puts the most joints inside the
//! surface or near it; of those that tie, 1 (no change), else the largest (a skeleton shrunk
//! too much may still lie inside a thick body; one too large does not).
//! A fitted skeleton of several joints spans at least 0.4 of the mesh's
//! diagonal (a skeleton merely beside the mesh would shrink inside it).
//! The skeleton must still pass [`super::bind`]'s checks afterwards.

use super::{MIN_INSIDE, NEAR, check_extent};
use crate::io::rignet::SkeletonRig;
use crate::mesh::{bounding_box, vec3};
use crate::spatial::Bvh;

/// Least extent of a fitted skeleton of several joints, over the mesh's
/// diagonal (on the 41 artist characters: 0.6 to 1.07).
const MIN_EXTENT: f64 = 0.4;

/// Unit factors tried: powers of ten (m, cm, mm) and inches and feet
/// against metric units, both ways.
const FACTORS: [f64; 15] = [
    1.0,
    10.0,
    0.1,
    100.0,
    0.01,
    1000.0,
    0.001,
    2.54,
    1.0 / 2.54,
    25.4,
    1.0 / 25.4,
    0.0254,
    1.0 / 0.0254,
    0.3048,
    1.0 / 0.3048,
];

/// The unit factor that best fits `rig` into the mesh `positions` /
/// `faces` (see the module doc) and the rig scaled by it (weights kept);
/// `None` when no factor puts a quarter of the joints inside or near the
/// surface with the skeleton neither tiny against the mesh nor far from
/// its box, or the mesh has no face.
pub fn fit_units(
    rig: &SkeletonRig,
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
) -> Option<(f64, SkeletonRig)> {
    let used: Vec<[f64; 3]> = faces
        .iter()
        .flat_map(|t| t.map(|v| positions.get(v as usize).copied()))
        .collect::<Option<Vec<_>>>()?;
    let (lo, hi) = bounding_box(&used)?;
    let diagonal = vec3::dist(lo, hi);
    let tree = Bvh::new(positions, faces);
    let near = |p: [f64; 3]| {
        tree.winding(p, 2.0) > 0.5
            || tree
                .closest(p)
                .is_some_and(|c| c.distance < NEAR * diagonal)
    };
    let scaled = |f: f64| {
        SkeletonRig::try_new(
            rig.names().to_vec(),
            rig.positions().iter().map(|&p| vec3::scale(p, f)).collect(),
            rig.parents().to_vec(),
            rig.weights().map(<[_]>::to_vec),
        )
        .ok()
    };
    let mut best: Option<(f64, usize, SkeletonRig)> = None;
    for f in FACTORS {
        // No joint far from the mesh's box, a skeleton of several joints
        // spanning a good part of the mesh (a skeleton merely beside the
        // mesh shrinks inside it).
        let Some(r) = scaled(f).filter(|r| {
            let extent = bounding_box(r.positions()).map_or(0.0, |(a, b)| vec3::dist(a, b));
            check_extent((lo, hi), r, diagonal).is_ok()
                && (r.len() == 1 || extent >= MIN_EXTENT * diagonal)
        }) else {
            continue;
        };
        let s = r.positions().iter().filter(|&&p| near(p)).count();
        // Ties: 1 (the units already fit), else the largest factor.
        let better = best
            .as_ref()
            .is_none_or(|b| s > b.1 || (s == b.1 && b.0 != 1.0 && f > b.0));
        if better {
            best = Some((f, s, r));
        }
    }
    best.filter(|b| b.1 as f64 >= MIN_INSIDE * rig.len() as f64)
        .map(|b| (b.0, b.2))
}
