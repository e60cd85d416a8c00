//! The deformation error between two weight sets of one mesh: the mean
//! distance between the vertices posed with PRED's weights and with REF's,
//! under random poses of REF's skeleton.
//!
//! Poses: [`POSES`] poses from a fixed seed (splitmix64, [`SEED`]); in
//! each, every joint of REF turns by an angle uniform in
//! `[-MAX_DEGREES, MAX_DEGREES]` about an axis uniform on the sphere
//! (local rotations composed down the tree, [`crate::pose`]). Vertices
//! move by linear blend skinning with each rig's normalised rows (all
//! their joints, not only 4); PRED's joints are matched to REF's by name,
//! and a PRED joint without a namesake stays at rest. The mean is over
//! the poses and the vertices REF weights.

use crate::io::rignet::SkeletonRig;
use crate::mesh::vec3;
use crate::pose::{JointTransform, Pose, joint_transforms, quat};
use std::collections::HashMap;

/// Random poses averaged.
pub const POSES: usize = 10;
/// The seed of the poses.
pub const SEED: u64 = 0x5EED_2007;
/// The largest rotation of a joint in a pose, degrees.
pub const MAX_DEGREES: f64 = 45.0;

/// Uniform numbers in `[0, 1)` (splitmix64).
struct Rand(u64);

impl Rand {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The poses (in the joint order of the parent-first skeleton of `n` joints).
fn poses(n: usize) -> Vec<Pose> {
    let mut r = Rand(SEED);
    (0..POSES)
        .map(|_| Pose {
            rotations: (0..n)
                .map(|_| {
                    let z = 2.0 * r.next() - 1.0;
                    let phi = 2.0 * std::f64::consts::PI * r.next();
                    let s = (1.0 - z * z).max(0.0).sqrt();
                    let axis = [s * phi.cos(), s * phi.sin(), z];
                    let angle = (2.0 * r.next() - 1.0) * MAX_DEGREES.to_radians();
                    quat::from_axis_angle(axis, angle).unwrap_or(quat::IDENTITY)
                })
                .collect(),
        })
        .collect()
}

/// Linear blend of `row` (`(transform index, weight)`, normalised here;
/// `None` indices stay at rest) at `x`.
fn blend(x: [f64; 3], row: &[(Option<usize>, f64)], t: &[JointTransform]) -> [f64; 3] {
    let total: f64 = row.iter().map(|e| e.1).sum();
    let mut d = [0.0; 3];
    for &(j, w) in row {
        if let Some(j) = j {
            d = vec3::add(d, vec3::scale(t[j].delta(x), w / total));
        }
    }
    vec3::add(x, d)
}

/// The mean deformation distance (in the mesh's units) over the poses and
/// the vertices REF weights; `None` without weights on both sides or
/// without such a vertex.
pub(super) fn deformation(
    pred: &SkeletonRig,
    reference: &SkeletonRig,
    positions: &[[f64; 3]],
) -> Option<f64> {
    let (pw, rw) = (pred.weights()?, reference.weights()?);
    let (sk, rig_of) = crate::skin::bind::parent_first(&reference.clone().without_weights());
    let mut sk_of = vec![0usize; rig_of.len()];
    for (s, &r) in rig_of.iter().enumerate() {
        sk_of[r as usize] = s;
    }
    let by_name: HashMap<&str, usize> = reference
        .names()
        .iter()
        .enumerate()
        .map(|(j, n)| (n.as_str(), sk_of[j]))
        .collect();
    let pred_to: Vec<Option<usize>> = pred
        .names()
        .iter()
        .map(|n| by_name.get(n.as_str()).copied())
        .collect();
    let transforms: Vec<Vec<JointTransform>> = poses(sk.len())
        .iter()
        .map(|p| joint_transforms(&sk, p).expect("one rotation per joint"))
        .collect();
    let (mut sum, mut count) = (0.0, 0usize);
    for (v, rrow) in rw.iter().enumerate() {
        let x = positions.get(v)?;
        if rrow.iter().map(|e| e.1).sum::<f64>() <= 0.0 {
            continue;
        }
        let r: Vec<(Option<usize>, f64)> = rrow
            .iter()
            .map(|&(j, w)| (Some(sk_of[j as usize]), w))
            .collect();
        let p: Vec<(Option<usize>, f64)> = pw
            .get(v)
            .map(|row| row.iter().map(|&(j, w)| (pred_to[j as usize], w)).collect())
            .unwrap_or_default();
        for t in &transforms {
            let xr = blend(*x, &r, t);
            // An unweighted PRED vertex stays at rest.
            let xp = if p.iter().map(|e| e.1).sum::<f64>() > 0.0 {
                blend(*x, &p, t)
            } else {
                *x
            };
            sum += vec3::dist(xr, xp);
            count += 1;
        }
    }
    (count > 0).then(|| sum / count as f64)
}
