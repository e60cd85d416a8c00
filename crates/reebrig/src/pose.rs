//! Posing a rig: per-joint rotations, world transforms, and the two
//! classic skinning deformers, linear blend skinning (LBS) and dual
//! quaternion skinning (DQS, Kavan et al. 2007).
//!
//! ## Conventions
//! - Quaternions are `[x, y, z, w]` (the glTF order), unit length.
//! - A [`Pose`] holds one **local** rotation per joint, applied about the
//!   joint's rest position; at rest every rotation is the identity (the
//!   rest pose of reebrig's skeletons has no rotation, see
//!   [`crate::export`]). The world rotation of a joint is its parent's
//!   world rotation times its own local rotation (top-down, root first);
//!   the world position of a joint is its parent's world position plus the
//!   parent's world rotation applied to the rest offset (child minus parent).
//! - The skinning transform of joint `j` maps a rest point `x` to
//!   `R_j (x - p_j) + w_j` (`p_j` rest position, `w_j` posed position,
//!   `R_j` world rotation). It is evaluated as
//!   `x + (R_j (x - p_j) - (x - p_j)) + (w_j - p_j)` so that the identity
//!   pose gives back the rest positions **exactly** (bit for bit).
//! - LBS blends the transformed points with the skin weights; DQS blends
//!   the unit dual quaternions (signs aligned with the first influence),
//!   renormalizes and applies the result: no candy-wrapper collapse under
//!   twists, less volume loss under bends.
//!
//! ## Errors
//! [`PoseError`] when the pose, weights, skeleton and positions disagree in
//! size, or an axis is zero or not finite.
//!
//! ```
//! use reebrig::pose::{Pose, deform_lbs};
//! use reebrig::skeleton::{Joint, JointId, JointOrigin, Side, Skeleton};
//! use reebrig::skin::SkinWeights;
//! let j = |name: &str, p: [f64; 3], parent: Option<u32>| Joint {
//!     name: name.into(), position: p, parent: parent.map(JointId),
//!     origin: JointOrigin::Template, twin: None, side: Side::Center,
//! };
//! let s = Skeleton::new(vec![j("a", [0.0; 3], None), j("b", [0.0, 1.0, 0.0], Some(0))]).unwrap();
//! let w = SkinWeights::rigid(&[JointId(1)], 2).unwrap();
//! let mut pose = Pose::rest(2);
//! pose.rotate(JointId(0), [0.0, 0.0, 1.0], 90.0).unwrap();
//! let out = deform_lbs(&[[0.0, 2.0, 0.0]], &w, &s, &pose).unwrap();
//! assert!((out[0][0] + 2.0).abs() < 1e-12 && out[0][1].abs() < 1e-12);
//! ```

use crate::mesh::vec3;
use crate::skeleton::{JointId, Skeleton};
use crate::skin::SkinWeights;

/// Why a pose cannot be applied.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PoseError {
    /// The pose does not have one rotation per joint.
    #[error("the pose has {pose} rotations but the skeleton has {joints} joints")]
    PoseSize {
        /// Rotations in the pose.
        pose: usize,
        /// Joints in the skeleton.
        joints: usize,
    },
    /// The weights do not have one row per vertex.
    #[error("{positions} positions but {weights} weight rows: give one row per vertex")]
    WeightsSize {
        /// Vertices.
        positions: usize,
        /// Weight rows.
        weights: usize,
    },
    /// The weights use a joint the skeleton does not have.
    #[error("the weights use joint {joint} but the skeleton has {joints} joints")]
    JointOutOfRange {
        /// The largest joint index used.
        joint: usize,
        /// Joints in the skeleton.
        joints: usize,
    },
    /// A joint index is out of range in [`Pose::rotate`].
    #[error("joint {joint} does not exist (the pose has {joints} joints)")]
    NoSuchJoint {
        /// The joint.
        joint: u32,
        /// Joints in the pose.
        joints: usize,
    },
    /// A rotation axis is zero or not finite, or the angle is not finite.
    #[error("rotation axis {axis:?} / angle {degrees} is zero or not finite")]
    BadRotation {
        /// The axis.
        axis: [f64; 3],
        /// The angle in degrees.
        degrees: f64,
    },
}

/// Quaternion helpers on `[x, y, z, w]`.
pub mod quat {
    /// The identity rotation.
    pub const IDENTITY: [f64; 4] = [0.0, 0.0, 0.0, 1.0];

    /// Hamilton product `a * b` (apply `b` first, then `a`).
    #[inline]
    pub fn mul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
        [
            a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
            a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
            a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
            a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2],
        ]
    }
    /// Conjugate (the inverse of a unit quaternion).
    #[inline]
    pub fn conj(q: [f64; 4]) -> [f64; 4] {
        [-q[0], -q[1], -q[2], q[3]]
    }
    /// Rotates `v` by the unit quaternion `q`. The identity returns `v`
    /// exactly.
    #[inline]
    pub fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
        let u = [q[0], q[1], q[2]];
        let t = super::vec3::scale(super::vec3::cross(u, v), 2.0);
        super::vec3::add(
            super::vec3::add(v, super::vec3::scale(t, q[3])),
            super::vec3::cross(u, t),
        )
    }
    /// The rotation by `radians` about `axis` (need not be unit); `None`
    /// for a zero or non-finite axis or angle.
    pub fn from_axis_angle(axis: [f64; 3], radians: f64) -> Option<[f64; 4]> {
        let n = super::vec3::norm(axis);
        if !(n.is_finite() && n > 0.0 && radians.is_finite()) {
            return None;
        }
        let (s, c) = (radians / 2.0).sin_cos();
        Some([axis[0] / n * s, axis[1] / n * s, axis[2] / n * s, c])
    }
    /// The 3 x 3 rotation matrix (row-major) of a unit quaternion.
    pub fn to_matrix(q: [f64; 4]) -> [[f64; 3]; 3] {
        let [x, y, z, w] = q;
        [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - z * w),
                2.0 * (x * z + y * w),
            ],
            [
                2.0 * (x * y + z * w),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - x * w),
            ],
            [
                2.0 * (x * z - y * w),
                2.0 * (y * z + x * w),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ]
    }
}

/// One local rotation per joint (see the module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct Pose {
    /// Local rotations, one per joint, `[x, y, z, w]` unit quaternions,
    /// in joint order.
    pub rotations: Vec<[f64; 4]>,
}

impl Pose {
    /// The rest pose of `num_joints` joints (all identity).
    pub fn rest(num_joints: usize) -> Self {
        Pose {
            rotations: vec![quat::IDENTITY; num_joints],
        }
    }

    /// Composes a rotation by `degrees` about `axis` (in the parent's
    /// frame, which at rest is the mesh frame) onto joint `joint`'s local
    /// rotation: the new rotation is applied after the old one.
    ///
    /// # Errors
    /// [`PoseError::NoSuchJoint`], [`PoseError::BadRotation`].
    pub fn rotate(
        &mut self,
        joint: JointId,
        axis: [f64; 3],
        degrees: f64,
    ) -> Result<(), PoseError> {
        let n = self.rotations.len();
        let slot = self
            .rotations
            .get_mut(joint.idx())
            .ok_or(PoseError::NoSuchJoint {
                joint: joint.0,
                joints: n,
            })?;
        let q = quat::from_axis_angle(axis, degrees.to_radians())
            .ok_or(PoseError::BadRotation { axis, degrees })?;
        *slot = quat::mul(q, *slot);
        Ok(())
    }
}

/// The skinning transform of one joint: `x -> R (x - center) + center +
/// displacement` (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointTransform {
    /// World rotation `R`, unit quaternion `[x, y, z, w]`.
    pub rotation: [f64; 4],
    /// The joint's rest position `p`.
    pub center: [f64; 3],
    /// Posed minus rest position of the joint, `w - p`.
    pub displacement: [f64; 3],
}

impl JointTransform {
    /// Applies the transform to a rest point (exact for the identity).
    #[inline]
    pub fn apply(&self, x: [f64; 3]) -> [f64; 3] {
        vec3::add(x, self.delta(x))
    }
    /// `apply(x) - x`, computed without cancellation at rest.
    #[inline]
    pub fn delta(&self, x: [f64; 3]) -> [f64; 3] {
        let e = vec3::sub(x, self.center);
        vec3::add(
            vec3::sub(quat::rotate(self.rotation, e), e),
            self.displacement,
        )
    }
    /// The translation `t` of the same transform written `x -> R x + t`.
    pub fn translation(&self) -> [f64; 3] {
        let c = self.center;
        vec3::add(
            vec3::sub(c, quat::rotate(self.rotation, c)),
            self.displacement,
        )
    }
}

/// World skinning transforms of every joint for a pose, top-down (#J).
///
/// # Errors
/// [`PoseError::PoseSize`].
pub fn joint_transforms(
    skeleton: &Skeleton,
    pose: &Pose,
) -> Result<Vec<JointTransform>, PoseError> {
    if pose.rotations.len() != skeleton.len() {
        return Err(PoseError::PoseSize {
            pose: pose.rotations.len(),
            joints: skeleton.len(),
        });
    }
    let mut out: Vec<JointTransform> = Vec::with_capacity(skeleton.len());
    for (i, j) in skeleton.joints().iter().enumerate() {
        let local = pose.rotations[i];
        let t = match j.parent {
            None => JointTransform {
                rotation: local,
                center: j.position,
                displacement: [0.0; 3],
            },
            Some(p) => {
                let pt = out[p.idx()];
                let e = vec3::sub(j.position, skeleton.joint(p).position);
                JointTransform {
                    rotation: quat::mul(pt.rotation, local),
                    center: j.position,
                    displacement: vec3::add(
                        pt.displacement,
                        vec3::sub(quat::rotate(pt.rotation, e), e),
                    ),
                }
            }
        };
        out.push(t);
    }
    Ok(out)
}

fn check_sizes(
    positions: &[[f64; 3]],
    weights: &SkinWeights,
    skeleton: &Skeleton,
) -> Result<(), PoseError> {
    if positions.len() != weights.len() {
        return Err(PoseError::WeightsSize {
            positions: positions.len(),
            weights: weights.len(),
        });
    }
    if weights.joints_used() > skeleton.len() {
        return Err(PoseError::JointOutOfRange {
            joint: weights.joints_used() - 1,
            joints: skeleton.len(),
        });
    }
    Ok(())
}

/// Linear blend skinning: `x' = sum_k w_k S_k(x)` over the (up to 4)
/// influences of each vertex. `positions` is #V by 3 (rest pose); returns
/// #V by 3.
///
/// # Errors
/// [`PoseError`] on size mismatches.
pub fn deform_lbs(
    positions: &[[f64; 3]],
    weights: &SkinWeights,
    skeleton: &Skeleton,
    pose: &Pose,
) -> Result<Vec<[f64; 3]>, PoseError> {
    deform(positions, weights, skeleton, pose, Blend::Linear)
}

/// Dual quaternion skinning: blends the joints' unit dual quaternions with
/// the weights (signs aligned with the vertex's first influence),
/// normalizes by the real part and applies the rigid transform.
/// `positions` is #V by 3 (rest pose); returns #V by 3.
///
/// # Errors
/// [`PoseError`] on size mismatches.
pub fn deform_dqs(
    positions: &[[f64; 3]],
    weights: &SkinWeights,
    skeleton: &Skeleton,
    pose: &Pose,
) -> Result<Vec<[f64; 3]>, PoseError> {
    deform(positions, weights, skeleton, pose, Blend::DualQuaternion)
}

/// How the joints' transforms are blended at a vertex.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Blend {
    /// [`deform_lbs`].
    Linear,
    /// [`deform_dqs`].
    DualQuaternion,
}

/// The posed positions, after checking the sizes and computing the
/// joints' transforms once.
fn deform(
    positions: &[[f64; 3]],
    weights: &SkinWeights,
    skeleton: &Skeleton,
    pose: &Pose,
    blend: Blend,
) -> Result<Vec<[f64; 3]>, PoseError> {
    check_sizes(positions, weights, skeleton)?;
    let t = joint_transforms(skeleton, pose)?;
    Ok(match blend {
        Blend::Linear => linear_blend(positions, weights, &t),
        Blend::DualQuaternion => dual_quaternion_blend(positions, weights, &t),
    })
}

/// [`deform_lbs`] with the transforms `t` of the joints.
fn linear_blend(
    positions: &[[f64; 3]],
    weights: &SkinWeights,
    t: &[JointTransform],
) -> Vec<[f64; 3]> {
    positions
        .iter()
        .enumerate()
        .map(|(v, &x)| {
            let mut d = [0.0; 3];
            for (j, w) in weights.influences(v) {
                d = vec3::add(d, vec3::scale(t[j.idx()].delta(x), w as f64));
            }
            vec3::add(x, d)
        })
        .collect()
}

/// [`deform_dqs`] with the transforms `t` of the joints.
fn dual_quaternion_blend(
    positions: &[[f64; 3]],
    weights: &SkinWeights,
    t: &[JointTransform],
) -> Vec<[f64; 3]> {
    // Dual quaternion (real, dual) of x -> R x + tr: dual = 0.5 (tr, 0) * real.
    let dq: Vec<([f64; 4], [f64; 4])> = t
        .iter()
        .map(|jt| {
            let tr = jt.translation();
            let d = quat::mul([tr[0], tr[1], tr[2], 0.0], jt.rotation);
            (
                jt.rotation,
                [d[0] * 0.5, d[1] * 0.5, d[2] * 0.5, d[3] * 0.5],
            )
        })
        .collect();
    positions
        .iter()
        .enumerate()
        .map(|(v, &x)| {
            let mut real = [0.0; 4];
            let mut dual = [0.0; 4];
            let pivot = dq[weights.main_joint(v).idx()].0;
            for (j, w) in weights.influences(v) {
                let (r, d) = dq[j.idx()];
                let dot = r[0] * pivot[0] + r[1] * pivot[1] + r[2] * pivot[2] + r[3] * pivot[3];
                let s = if dot < 0.0 { -(w as f64) } else { w as f64 };
                for k in 0..4 {
                    real[k] += s * r[k];
                    dual[k] += s * d[k];
                }
            }
            let n = (real[0] * real[0] + real[1] * real[1] + real[2] * real[2] + real[3] * real[3])
                .sqrt();
            for k in 0..4 {
                real[k] /= n;
                dual[k] /= n;
            }
            // Translation 2 * dual * conj(real) (vector part); the scalar
            // part of the blended dual quaternion's non-orthogonality is
            // dropped, as in Kavan et al.
            let tq = quat::mul(dual, quat::conj(real));
            vec3::add(
                quat::rotate(real, x),
                [2.0 * tq[0], 2.0 * tq[1], 2.0 * tq[2]],
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::Joint;

    fn joint(name: &str, p: [f64; 3], parent: Option<u32>) -> Joint {
        Joint::new(name, p, parent.map(JointId))
    }

    /// A chain along +y: root (0,0,0), mid (0,1,0), tip (0,2,0).
    fn chain() -> Skeleton {
        Skeleton::new(vec![
            joint("root", [0.0, 0.0, 0.0], None),
            joint("mid", [0.0, 1.0, 0.0], Some(0)),
            joint("tip", [0.0, 2.0, 0.0], Some(1)),
        ])
        .unwrap()
    }

    /// A closed cylinder along +y, radius r, y in [0, 2]: `rings` rings of
    /// `n` vertices plus two cap centres. Outward oriented.
    fn cylinder(r: f64, n: u32, rings: u32) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let mut p = Vec::new();
        for i in 0..rings {
            let y = 2.0 * i as f64 / (rings - 1) as f64;
            for k in 0..n {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                p.push([r * a.cos(), y, r * a.sin()]);
            }
        }
        let bottom = p.len() as u32;
        p.push([0.0, 0.0, 0.0]);
        let top = p.len() as u32;
        p.push([0.0, 2.0, 0.0]);
        let mut f = Vec::new();
        for i in 0..rings - 1 {
            for k in 0..n {
                let a = i * n + k;
                let b = i * n + (k + 1) % n;
                let c = a + n;
                let d = b + n;
                f.push([a, c, b]);
                f.push([b, c, d]);
            }
        }
        for k in 0..n {
            f.push([bottom, k, (k + 1) % n]);
            let o = (rings - 1) * n;
            f.push([top, o + (k + 1) % n, o + k]);
        }
        (p, f)
    }

    fn volume(p: &[[f64; 3]], f: &[[u32; 3]]) -> f64 {
        f.iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| p[i as usize]);
                vec3::dot(a, vec3::cross(b, c)) / 6.0
            })
            .sum()
    }

    /// Weights blending root -> mid smoothly over y in [0.5, 1.5] (0.5 / 0.5
    /// at the joint y = 1).
    fn blend_weights(p: &[[f64; 3]]) -> SkinWeights {
        let sparse: Vec<Vec<(JointId, f64)>> = p
            .iter()
            .map(|x| {
                let t = ((x[1] - 0.5) / 1.0).clamp(0.0, 1.0);
                let s = t * t * (3.0 - 2.0 * t);
                vec![(JointId(0), 1.0 - s), (JointId(1), s)]
            })
            .collect();
        SkinWeights::from_sparse(&sparse, 3).unwrap()
    }

    fn ring_radius(p: &[[f64; 3]], rest: &[[f64; 3]], y: f64) -> f64 {
        let ring: Vec<usize> = (0..rest.len())
            .filter(|&i| {
                (rest[i][1] - y).abs() < 1e-9 && (rest[i][0].abs() + rest[i][2].abs()) > 0.0
            })
            .collect();
        assert!(ring.len() > 8, "no ring at y = {y}");
        ring.iter()
            .map(|&i| (p[i][0] * p[i][0] + p[i][2] * p[i][2]).sqrt())
            .sum::<f64>()
            / ring.len() as f64
    }

    #[test]
    fn identity_pose_gives_rest_positions_exactly() {
        let s = chain();
        let (p, _) = cylinder(0.3, 16, 9);
        let p: Vec<[f64; 3]> = p
            .iter()
            .map(|x| [x[0] + 0.123, x[1] * 1.7 - 0.31, x[2] + 7.77])
            .collect();
        let w = blend_weights(&p);
        let rest = Pose::rest(3);
        assert_eq!(deform_lbs(&p, &w, &s, &rest).unwrap(), p);
        assert_eq!(deform_dqs(&p, &w, &s, &rest).unwrap(), p);
    }

    /// Independent reference: 4 x 4 matrices, M_j = M_parent T(e_j) R_j,
    /// skinning matrix M_j T(-p_j).
    fn reference_skinning(s: &Skeleton, pose: &Pose) -> Vec<[[f64; 4]; 4]> {
        let mul = |a: &[[f64; 4]; 4], b: &[[f64; 4]; 4]| {
            let mut c = [[0.0; 4]; 4];
            for i in 0..4 {
                for j in 0..4 {
                    c[i][j] = (0..4).map(|k| a[i][k] * b[k][j]).sum();
                }
            }
            c
        };
        let tr = |t: [f64; 3]| {
            let mut m = [[0.0; 4]; 4];
            for (i, row) in m.iter_mut().enumerate() {
                row[i] = 1.0;
            }
            m[0][3] = t[0];
            m[1][3] = t[1];
            m[2][3] = t[2];
            m
        };
        let rot = |q: [f64; 4]| {
            let r = quat::to_matrix(q);
            let mut m = tr([0.0; 3]);
            for i in 0..3 {
                for j in 0..3 {
                    m[i][j] = r[i][j];
                }
            }
            m
        };
        let mut world: Vec<[[f64; 4]; 4]> = Vec::new();
        for (i, j) in s.joints().iter().enumerate() {
            let m = match j.parent {
                None => mul(&tr(j.position), &rot(pose.rotations[i])),
                Some(p) => {
                    let e = vec3::sub(j.position, s.joint(p).position);
                    mul(&mul(&world[p.idx()], &tr(e)), &rot(pose.rotations[i]))
                }
            };
            world.push(m);
        }
        world
            .iter()
            .zip(s.joints())
            .map(|(m, j)| mul(m, &tr(vec3::scale(j.position, -1.0))))
            .collect()
    }

    #[test]
    fn a_vertex_bound_to_one_joint_moves_rigidly_with_it() {
        let s = Skeleton::new(vec![
            joint("root", [0.2, -0.1, 0.3], None),
            joint("a", [0.5, 1.0, 0.0], Some(0)),
            joint("b", [0.5, 2.0, 0.4], Some(1)),
            joint("c", [-0.7, 1.0, 0.0], Some(0)),
        ])
        .unwrap();
        let mut pose = Pose::rest(4);
        pose.rotate(JointId(0), [0.0, 1.0, 0.0], 30.0).unwrap();
        pose.rotate(JointId(1), [1.0, 0.0, 1.0], 50.0).unwrap();
        pose.rotate(JointId(2), [0.3, -1.0, 0.2], -70.0).unwrap();
        pose.rotate(JointId(3), [0.0, 0.0, 1.0], 120.0).unwrap();
        let pts: Vec<[f64; 3]> = (0..40)
            .map(|i| {
                let t = i as f64;
                [
                    (t * 0.37).sin(),
                    (t * 0.11).cos() * 2.0,
                    (t * 0.73).sin() - 0.2,
                ]
            })
            .collect();
        let m = reference_skinning(&s, &pose);
        for j in 0..4u32 {
            let w = SkinWeights::rigid(&vec![JointId(j); pts.len()], 4).unwrap();
            for out in [
                deform_lbs(&pts, &w, &s, &pose).unwrap(),
                deform_dqs(&pts, &w, &s, &pose).unwrap(),
            ] {
                for (x, y) in pts.iter().zip(&out) {
                    let r = &m[j as usize];
                    let e: Vec<f64> = (0..3)
                        .map(|i| r[i][0] * x[0] + r[i][1] * x[1] + r[i][2] * x[2] + r[i][3])
                        .collect();
                    for k in 0..3 {
                        assert!((e[k] - y[k]).abs() < 1e-12, "joint {j}: {e:?} vs {y:?}");
                    }
                }
                // Distances preserved.
                assert!((vec3::dist(pts[3], pts[17]) - vec3::dist(out[3], out[17])).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn candy_wrapper_lbs_collapses_dqs_does_not() {
        let s = chain();
        let r = 0.25;
        let (p, _) = cylinder(r, 32, 21);
        let w = blend_weights(&p);
        // 90 degrees of twist about the bone: LBS radius r cos(45) at the joint.
        let mut pose = Pose::rest(3);
        pose.rotate(JointId(1), [0.0, 1.0, 0.0], 90.0).unwrap();
        let lbs = deform_lbs(&p, &w, &s, &pose).unwrap();
        let dqs = deform_dqs(&p, &w, &s, &pose).unwrap();
        let (rl, rd) = (ring_radius(&lbs, &p, 1.0), ring_radius(&dqs, &p, 1.0));
        assert!(
            (rl - r * std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-3 * r,
            "LBS {rl}"
        );
        assert!((rd - r).abs() < 1e-9, "DQS {rd}");
        // 180 degrees: weights (0.5, 0.5) average x and -x: the axis.
        let mut pose = Pose::rest(3);
        pose.rotate(JointId(1), [0.0, 1.0, 0.0], 180.0).unwrap();
        let lbs = deform_lbs(&p, &w, &s, &pose).unwrap();
        let dqs = deform_dqs(&p, &w, &s, &pose).unwrap();
        assert!(ring_radius(&lbs, &p, 1.0) < 1e-6 * r);
        assert!((ring_radius(&dqs, &p, 1.0) - r).abs() < 1e-9);
    }

    #[test]
    fn dqs_keeps_volume_better_than_lbs_under_a_bend() {
        let s = chain();
        let (p, f) = cylinder(0.25, 32, 41);
        let w = blend_weights(&p);
        let v0 = volume(&p, &f);
        assert!((v0 - std::f64::consts::PI * 0.0625 * 2.0).abs() < 0.02 * v0);
        let mut pose = Pose::rest(3);
        pose.rotate(JointId(1), [0.0, 0.0, 1.0], 90.0).unwrap();
        let vl = volume(&deform_lbs(&p, &w, &s, &pose).unwrap(), &f);
        let vd = volume(&deform_dqs(&p, &w, &s, &pose).unwrap(), &f);
        assert!(
            (vd - v0).abs() < (vl - v0).abs(),
            "rest {v0} lbs {vl} dqs {vd}"
        );
        assert!(vl < v0, "LBS loses volume at a bend: {vl} vs {v0}");
    }

    #[test]
    fn size_errors() {
        let s = chain();
        let w = SkinWeights::rigid(&[JointId(2)], 3).unwrap();
        assert_eq!(
            deform_lbs(&[[0.0; 3]; 2], &w, &s, &Pose::rest(3)),
            Err(PoseError::WeightsSize {
                positions: 2,
                weights: 1
            })
        );
        assert_eq!(
            deform_dqs(&[[0.0; 3]], &w, &s, &Pose::rest(2)),
            Err(PoseError::PoseSize { pose: 2, joints: 3 })
        );
        let small = Skeleton::new(vec![joint("a", [0.0; 3], None)]).unwrap();
        assert!(matches!(
            deform_lbs(&[[0.0; 3]], &w, &small, &Pose::rest(1)),
            Err(PoseError::JointOutOfRange {
                joint: 2,
                joints: 1
            })
        ));
        let mut pose = Pose::rest(3);
        assert!(pose.rotate(JointId(3), [1.0, 0.0, 0.0], 1.0).is_err());
        assert!(pose.rotate(JointId(0), [0.0; 3], 1.0).is_err());
        assert!(pose.rotate(JointId(0), [1.0, 0.0, 0.0], f64::NAN).is_err());
    }
}
