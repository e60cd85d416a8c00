//! The chamfer distances between two skeletons (joints, bones, bone
//! samples) and the bones-inside fraction.

use crate::io::rignet::SkeletonRig;
use crate::mesh::RawMesh;
use crate::mesh::vec3::{dist, lerp, point_segment_distance};

/// Sample spacing along bones, as a fraction of the normalising length
/// (RigNet's CD-B2B).
const SAMPLE_SPACING: f64 = 0.005;

/// Where along each bone `bones_inside` tests (fractions from the head).
const INSIDE_AT: [f64; 5] = [0.1, 0.3, 0.5, 0.7, 0.9];

/// Mean over the points `a` of the distance to the nearest of `b`
/// (`dist_to_b(p)`); 0 for no point.
fn mean_nearest(a: &[[f64; 3]], dist_to_b: impl Fn([f64; 3]) -> f64) -> f64 {
    if a.is_empty() {
        return 0.0;
    }
    a.iter().map(|&p| dist_to_b(p)).sum::<f64>() / a.len() as f64
}

/// Distance from `p` to the nearest of `points` (infinite for none).
fn nearest_point(points: &[[f64; 3]], p: [f64; 3]) -> f64 {
    points
        .iter()
        .map(|&q| dist(p, q))
        .fold(f64::INFINITY, f64::min)
}

/// The bones of a rig as segments.
fn segments(rig: &SkeletonRig) -> Vec<([f64; 3], [f64; 3])> {
    let at = rig.positions();
    rig.bones()
        .into_iter()
        .map(|(p, c)| (at[p as usize], at[c as usize]))
        .collect()
}

/// Distance from `p` to the nearest segment (infinite for none).
fn nearest_segment(segments: &[([f64; 3], [f64; 3])], p: [f64; 3]) -> f64 {
    segments
        .iter()
        .map(|&(a, b)| point_segment_distance(p, a, b))
        .fold(f64::INFINITY, f64::min)
}

/// CD-J2J in the rigs' units.
pub(super) fn cd_j2j(a: &SkeletonRig, b: &SkeletonRig) -> f64 {
    let (pa, pb) = (a.positions(), b.positions());
    0.5 * (mean_nearest(pa, |p| nearest_point(pb, p)) + mean_nearest(pb, |p| nearest_point(pa, p)))
}

/// CD-J2B in the rigs' units; `None` when a rig has no bone.
pub(super) fn cd_j2b(a: &SkeletonRig, b: &SkeletonRig) -> Option<f64> {
    let (sa, sb) = (segments(a), segments(b));
    if sa.is_empty() || sb.is_empty() {
        return None;
    }
    let ab = mean_nearest(a.positions(), |p| nearest_segment(&sb, p));
    let ba = mean_nearest(b.positions(), |p| nearest_segment(&sa, p));
    Some(0.5 * (ab + ba))
}

/// CD-B2B in the rigs' units, samples spaced for the normalising `length`;
/// `None` when a rig has no bone.
pub(super) fn cd_b2b(a: &SkeletonRig, b: &SkeletonRig, length: f64) -> Option<f64> {
    let (qa, qb) = (bone_samples(a, length), bone_samples(b, length));
    if qa.is_empty() || qb.is_empty() {
        return None;
    }
    let ab = mean_nearest(&qa, |p| nearest_point(&qb, p));
    let ba = mean_nearest(&qb, |p| nearest_point(&qa, p));
    Some(0.5 * (ab + ba))
}

/// Points along every bone of `rig`, bone after bone in joint order: a bone
/// of length `l` gets `ceil(l / (0.005 length)) + 1` evenly spaced points,
/// both ends included (one point for a bone of length 0).
pub fn bone_samples(rig: &SkeletonRig, length: f64) -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    for (a, b) in segments(rig) {
        // The small slack keeps a bone whose length is a whole number of
        // spacings at that number whatever the rounding (and the units).
        let steps = dist(a, b) / length / SAMPLE_SPACING;
        let n = (steps - 1e-9).ceil().max(0.0) as usize + 1;
        if n == 1 {
            out.push(a);
            continue;
        }
        out.extend((0..n).map(|i| lerp(a, b, i as f64 / (n - 1) as f64)));
    }
    out
}

/// The fraction of `rig`'s bone points (at 10, 30, 50, 70 and 90 % of each
/// bone) where the generalized winding number of `mesh` is above 0.5;
/// `None` for a rig without bones or an empty mesh.
pub fn bones_inside(rig: &SkeletonRig, mesh: &RawMesh) -> Option<f64> {
    let bones = segments(rig);
    if bones.is_empty() || mesh.faces.is_empty() {
        return None;
    }
    let tree = crate::spatial::Bvh::new(&mesh.positions, &mesh.faces);
    let inside = bones
        .iter()
        .flat_map(|&(a, b)| INSIDE_AT.map(|t| lerp(a, b, t)))
        .filter(|&q| tree.winding(q, 2.0) > 0.5)
        .count();
    Some(inside as f64 / (bones.len() * INSIDE_AT.len()) as f64)
}
