//! Skin weights: which joints move each vertex, and how much.
//!
//! - [`bind`]: weights for a skeleton given by the user, on any mesh
//!   (bone heat with visibility on a watertight proxy);
//! - [`sweep`]: the pipeline's weights, rigid binding by the sweep (seed
//!   6.1) and smooth blending across the joints (seed 6.2), returned sparse;
//! - [`SkinWeights`]: the checked dense type (at most 4 influences per
//!   vertex) that posing and export take, built from sparse weights by
//!   [`SkinWeights::from_sparse`];
//! - [`nearest_bone_weights`]: a rigid nearest-bone fallback for tests and
//!   demos.
//!
//! ## Conventions
//! - Per vertex, at most 4 influences (glTF `JOINTS_0`/`WEIGHTS_0`): #V by 4
//!   joint indices and #V by 4 weights.
//! - Every weight is `>= 0`, the 4 weights of a vertex sum to 1 (within
//!   [`SUM_TOLERANCE`]), they are sorted by weight descending (ties by joint
//!   index ascending), and an unused slot has weight 0 **and** joint index 0
//!   (the Khronos glTF validator warns `ACCESSOR_JOINTS_USED_ZERO_WEIGHT`
//!   otherwise). A joint appears at most once per vertex.
//! - Weights are `f32` (the file format's type); the largest weight of a
//!   vertex is set to `1 - (sum of the others)` so that the sum is 1 to
//!   within half an `f32` ulp.
//! - Joint `j` is the joint whose world transform moves the vertex: in the
//!   glTF convention a joint carries the bones that go from it to its
//!   children.
//!
//! ## Errors
//! [`SkinError`] names the vertex (and joint) at fault.
//!
//! ```
//! use reebrig::skeleton::JointId;
//! use reebrig::skin::SkinWeights;
//! let w = SkinWeights::from_sparse(
//!     &[vec![(JointId(1), 3.0), (JointId(0), 1.0)], vec![(JointId(0), 2.0)]],
//!     2,
//! )
//! .unwrap();
//! assert_eq!(w.indices()[0], [1, 0, 0, 0]);
//! assert_eq!(w.weights()[0], [0.75, 0.25, 0.0, 0.0]);
//! assert_eq!(w.weights()[1], [1.0, 0.0, 0.0, 0.0]);
//! ```

pub mod bind;
pub(crate) mod bone_heat;
pub mod coarse;
pub mod heat;
pub mod sweep;

use crate::skeleton::{JointId, Skeleton};

/// Largest accepted `|sum of a vertex's weights - 1|` in [`SkinWeights::new`].
pub const SUM_TOLERANCE: f32 = 1e-5;

/// Why a set of skin weights is not valid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SkinError {
    /// The per-vertex arrays do not have the same length.
    #[error(
        "{indices} joint-index rows but {weights} weight rows: give one row of each per vertex"
    )]
    LengthMismatch {
        /// Rows of joint indices.
        indices: usize,
        /// Rows of weights.
        weights: usize,
    },
    /// A vertex has no influence (all weights zero or none given).
    #[error("vertex {vertex} has no joint influence: every vertex needs a positive weight")]
    NoInfluence {
        /// The vertex.
        vertex: usize,
    },
    /// A weight is negative, NaN or infinite.
    #[error("vertex {vertex}: weight {weight} of joint {joint} is negative or not finite")]
    BadWeight {
        /// The vertex.
        vertex: usize,
        /// The joint.
        joint: u32,
        /// The weight.
        weight: f64,
    },
    /// A joint index is not a joint of the skeleton.
    #[error("vertex {vertex}: joint {joint} does not exist (the skeleton has {num_joints} joints)")]
    JointOutOfRange {
        /// The vertex.
        vertex: usize,
        /// The joint index.
        joint: u32,
        /// Joints of the skeleton.
        num_joints: usize,
    },
    /// The weights of a vertex do not sum to 1.
    #[error("vertex {vertex}: weights sum to {sum}, not 1")]
    NotNormalized {
        /// The vertex.
        vertex: usize,
        /// Their sum.
        sum: f32,
    },
    /// The weights of a vertex are not sorted by weight descending.
    #[error("vertex {vertex}: weights are not sorted by weight descending")]
    NotSorted {
        /// The vertex.
        vertex: usize,
    },
    /// A zero-weight slot has a non-zero joint index.
    #[error(
        "vertex {vertex}: slot {slot} has weight 0 but joint {joint}; unused slots must use joint 0"
    )]
    UnusedSlotJoint {
        /// The vertex.
        vertex: usize,
        /// The slot (0..4).
        slot: usize,
        /// Its joint index.
        joint: u32,
    },
    /// A joint appears twice among the used slots of a vertex.
    #[error("vertex {vertex}: joint {joint} appears twice")]
    DuplicateJoint {
        /// The vertex.
        vertex: usize,
        /// The joint.
        joint: u32,
    },
}

/// Per-vertex skin weights, at most 4 influences each (see the module doc
/// for the invariants, which every constructor checks).
#[derive(Clone, Debug, PartialEq)]
pub struct SkinWeights {
    indices: Vec<[u32; 4]>,
    weights: Vec<[f32; 4]>,
}

impl SkinWeights {
    /// Checks dense rows (#V by 4 joint indices, #V by 4 weights) against
    /// the invariants of the module doc and wraps them.
    ///
    /// # Errors
    /// The first [`SkinError`] found, naming the vertex.
    pub fn new(
        indices: Vec<[u32; 4]>,
        weights: Vec<[f32; 4]>,
        num_joints: usize,
    ) -> Result<Self, SkinError> {
        if indices.len() != weights.len() {
            return Err(SkinError::LengthMismatch {
                indices: indices.len(),
                weights: weights.len(),
            });
        }
        for (v, (ix, w)) in indices.iter().zip(&weights).enumerate() {
            check_row(v, ix, w, num_joints)?;
        }
        Ok(SkinWeights { indices, weights })
    }

    /// Builds weights from sparse per-vertex lists `(joint, weight)`: merges
    /// repeated joints, drops zero weights, keeps the 4 largest (ties by
    /// joint index ascending) and renormalizes them to sum to 1.
    ///
    /// `sparse` is #V lists; weights need not be normalized.
    ///
    /// # Errors
    /// [`SkinError::BadWeight`] (negative or not finite),
    /// [`SkinError::JointOutOfRange`], [`SkinError::NoInfluence`], naming
    /// the vertex.
    pub fn from_sparse(
        sparse: &[Vec<(JointId, f64)>],
        num_joints: usize,
    ) -> Result<Self, SkinError> {
        let mut indices = Vec::with_capacity(sparse.len());
        let mut weights = Vec::with_capacity(sparse.len());
        let mut row: Vec<(u32, f64)> = Vec::new();
        for (v, list) in sparse.iter().enumerate() {
            row.clear();
            for &(j, w) in list {
                if !(w.is_finite() && w >= 0.0) {
                    return Err(SkinError::BadWeight {
                        vertex: v,
                        joint: j.0,
                        weight: w,
                    });
                }
                if j.idx() >= num_joints {
                    return Err(SkinError::JointOutOfRange {
                        vertex: v,
                        joint: j.0,
                        num_joints,
                    });
                }
                if w > 0.0 {
                    add_weight(&mut row, j.0, w);
                }
            }
            if row.is_empty() {
                return Err(SkinError::NoInfluence { vertex: v });
            }
            row.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
            row.truncate(4);
            let total: f64 = row.iter().map(|e| e.1).sum();
            let mut ix = [0u32; 4];
            let mut wt = [0f32; 4];
            for (k, &(j, w)) in row.iter().enumerate() {
                ix[k] = j;
                wt[k] = (w / total) as f32;
            }
            // Drop slots that rounded to zero in f32, then make the sum exact
            // by giving the rounding error to the largest weight; that can
            // break a tie by one ulp, so sort the slots again.
            for k in 1..4 {
                if wt[k] == 0.0 {
                    ix[k] = 0;
                }
            }
            let rest: f64 = wt[1..].iter().map(|&w| w as f64).sum();
            wt[0] = (1.0 - rest) as f32;
            let mut slots: [(u32, f32); 4] = std::array::from_fn(|k| (ix[k], wt[k]));
            slots.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
            let (ix, wt) = (slots.map(|s| s.0), slots.map(|s| s.1));
            indices.push(ix);
            weights.push(wt);
        }
        // The full check, against any bug above.
        SkinWeights::new(indices, weights, num_joints)
    }

    /// Rigid weights: vertex `v` bound 100 % to `main_joint[v]`
    /// (`main_joint` is #V).
    ///
    /// # Errors
    /// [`SkinError::JointOutOfRange`] naming the first vertex whose joint is
    /// `>= num_joints`.
    pub fn rigid(main_joint: &[JointId], num_joints: usize) -> Result<Self, SkinError> {
        let sparse: Vec<Vec<(JointId, f64)>> = main_joint.iter().map(|&j| vec![(j, 1.0)]).collect();
        SkinWeights::from_sparse(&sparse, num_joints)
    }

    /// Joint indices, #V by 4.
    pub fn indices(&self) -> &[[u32; 4]] {
        &self.indices
    }
    /// Weights, #V by 4 (see the module doc for the invariants).
    pub fn weights(&self) -> &[[f32; 4]] {
        &self.weights
    }
    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.indices.len()
    }
    /// True when there is no vertex.
    pub fn is_empty(&self) -> bool {
        self.indices.is_empty()
    }
    /// The used `(joint, weight)` slots of vertex `v`, largest first.
    pub fn influences(&self, v: usize) -> impl Iterator<Item = (JointId, f32)> + '_ {
        self.indices[v]
            .iter()
            .zip(&self.weights[v])
            .filter(|(_, w)| **w > 0.0)
            .map(|(&j, &w)| (JointId(j), w))
    }
    /// The joint with the largest weight of vertex `v` (figure 6.1).
    pub fn main_joint(&self, v: usize) -> JointId {
        JointId(self.indices[v][0])
    }
    /// The largest joint index used plus one (0 when empty).
    pub fn joints_used(&self) -> usize {
        self.indices
            .iter()
            .flat_map(|r| r.iter())
            .map(|&j| j as usize + 1)
            .max()
            .unwrap_or(0)
    }
}

fn check_row(v: usize, ix: &[u32; 4], w: &[f32; 4], num_joints: usize) -> Result<(), SkinError> {
    let mut sum = 0f64;
    for k in 0..4 {
        if !(w[k].is_finite() && w[k] >= 0.0) {
            return Err(SkinError::BadWeight {
                vertex: v,
                joint: ix[k],
                weight: w[k] as f64,
            });
        }
        if ix[k] as usize >= num_joints {
            return Err(SkinError::JointOutOfRange {
                vertex: v,
                joint: ix[k],
                num_joints,
            });
        }
        if w[k] == 0.0 && ix[k] != 0 {
            return Err(SkinError::UnusedSlotJoint {
                vertex: v,
                slot: k,
                joint: ix[k],
            });
        }
        if k > 0 && w[k] > w[k - 1] {
            return Err(SkinError::NotSorted { vertex: v });
        }
        if w[k] > 0.0 && (0..k).any(|m| w[m] > 0.0 && ix[m] == ix[k]) {
            return Err(SkinError::DuplicateJoint {
                vertex: v,
                joint: ix[k],
            });
        }
        sum += w[k] as f64;
    }
    if w[0] == 0.0 {
        return Err(SkinError::NoInfluence { vertex: v });
    }
    if (sum - 1.0).abs() > SUM_TOLERANCE as f64 {
        return Err(SkinError::NotNormalized {
            vertex: v,
            sum: sum as f32,
        });
    }
    Ok(())
}

/// **Fallback** rigid weights, used by tests and the demo until the real
/// skinning of seed chapter 6 lands: each vertex is bound 100 % to the
/// joint that carries the bone segment nearest to it (the bone from joint
/// `p` to its child `c` is carried by `p`). Ties go to the first bone in
/// [`Skeleton::bones`] order; a one-joint skeleton binds everything to the
/// root. It ignores the surface (a vertex may bind across a gap between two
/// limbs) and tears at the joints, the artefact of seed 6.2.
///
/// `positions` is #V by 3 in the skeleton's coordinates. Cost #V x #bones.
pub fn nearest_bone_weights(positions: &[[f64; 3]], skeleton: &Skeleton) -> SkinWeights {
    let bones = skeleton.bones();
    let main: Vec<JointId> = positions
        .iter()
        .map(|&x| {
            let mut best = (f64::INFINITY, JointId(0));
            for &(p, c) in &bones {
                let d = point_segment_distance(
                    x,
                    skeleton.joint(p).position,
                    skeleton.joint(c).position,
                );
                if d < best.0 {
                    best = (d, p);
                }
            }
            best.1
        })
        .collect();
    SkinWeights::rigid(&main, skeleton.len()).expect("joints of the skeleton are in range")
}

pub use crate::mesh::vec3::point_segment_distance;

/// Adds `w` to joint `j`'s entry of a sparse weight row (a new entry when
/// the row has none for `j`).
pub(crate) fn add_weight<J: PartialEq>(row: &mut Vec<(J, f64)>, j: J, w: f64) {
    match row.iter_mut().find(|e| e.0 == j) {
        Some(e) => e.1 += w,
        None => row.push((j, w)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::Joint;

    #[test]
    fn from_sparse_keeps_four_largest_and_normalizes() {
        let w = SkinWeights::from_sparse(
            &[vec![
                (JointId(5), 1.0),
                (JointId(1), 5.0),
                (JointId(2), 4.0),
                (JointId(3), 3.0),
                (JointId(4), 2.0),
                (JointId(1), 1.0), // merged with the other joint 1: 6
            ]],
            6,
        )
        .unwrap();
        assert_eq!(w.indices()[0], [1, 2, 3, 4]);
        let s: f32 = w.weights()[0].iter().sum();
        assert!((s - 1.0).abs() < 1e-6);
        // 6 : 4 : 3 : 2 out of 15.
        assert!((w.weights()[0][0] - 6.0 / 15.0).abs() < 1e-6);
        assert!((w.weights()[0][3] - 2.0 / 15.0).abs() < 1e-6);
    }

    #[test]
    fn unused_slots_are_joint_zero_weight_zero() {
        let w = SkinWeights::from_sparse(&[vec![(JointId(3), 1.0), (JointId(2), 0.0)]], 4).unwrap();
        assert_eq!(w.indices()[0], [3, 0, 0, 0]);
        assert_eq!(w.weights()[0], [1.0, 0.0, 0.0, 0.0]);
        assert_eq!(w.influences(0).count(), 1);
        assert_eq!(w.main_joint(0), JointId(3));
    }

    #[test]
    fn errors_name_the_vertex() {
        let ok = vec![(JointId(0), 1.0)];
        assert_eq!(
            SkinWeights::from_sparse(&[ok.clone(), vec![]], 1),
            Err(SkinError::NoInfluence { vertex: 1 })
        );
        assert!(matches!(
            SkinWeights::from_sparse(&[ok.clone(), ok.clone(), vec![(JointId(0), -1.0)]], 1),
            Err(SkinError::BadWeight { vertex: 2, .. })
        ));
        assert!(matches!(
            SkinWeights::from_sparse(&[vec![(JointId(0), f64::NAN)]], 1),
            Err(SkinError::BadWeight { vertex: 0, .. })
        ));
        assert_eq!(
            SkinWeights::from_sparse(&[ok.clone(), vec![(JointId(7), 1.0)]], 2),
            Err(SkinError::JointOutOfRange {
                vertex: 1,
                joint: 7,
                num_joints: 2
            })
        );
        assert_eq!(
            SkinWeights::new(vec![[1, 2, 0, 0]], vec![[0.5, 0.5, 0.0, 0.0]], 3).map(|_| ()),
            Ok(())
        );
        assert_eq!(
            SkinWeights::new(vec![[1, 2, 0, 0]], vec![[0.3, 0.7, 0.0, 0.0]], 3),
            Err(SkinError::NotSorted { vertex: 0 })
        );
        assert_eq!(
            SkinWeights::new(vec![[1, 2, 0, 0]], vec![[1.0, 0.0, 0.0, 0.0]], 3),
            Err(SkinError::UnusedSlotJoint {
                vertex: 0,
                slot: 1,
                joint: 2
            })
        );
        assert!(matches!(
            SkinWeights::new(vec![[1, 2, 0, 0]], vec![[0.5, 0.4, 0.0, 0.0]], 3),
            Err(SkinError::NotNormalized { vertex: 0, .. })
        ));
        assert_eq!(
            SkinWeights::new(vec![[1, 1, 0, 0]], vec![[0.5, 0.5, 0.0, 0.0]], 3),
            Err(SkinError::DuplicateJoint {
                vertex: 0,
                joint: 1
            })
        );
        assert_eq!(
            SkinWeights::new(vec![[0; 4]; 2], vec![[1.0, 0.0, 0.0, 0.0]], 3),
            Err(SkinError::LengthMismatch {
                indices: 2,
                weights: 1
            })
        );
    }

    #[test]
    fn many_random_rows_sum_to_one_in_f32() {
        // A deterministic pseudo-random generator (xorshift).
        let mut s = 0x9e3779b97f4a7c15u64;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let sparse: Vec<Vec<(JointId, f64)>> = (0..2000)
            .map(|_| {
                (0..1 + (next() * 7.0) as usize)
                    .map(|_| (JointId((next() * 9.0) as u32), next() * 10.0 + 1e-9))
                    .collect()
            })
            .collect();
        let w = SkinWeights::from_sparse(&sparse, 9).unwrap();
        for (v, row) in w.weights().iter().enumerate() {
            let s: f64 = row.iter().map(|&x| x as f64).sum();
            assert!((s - 1.0).abs() < 1.2e-7, "vertex {v}: sum {s}");
        }
    }

    /// Regression (found by `reebrig demo-rig` on the octopus): tied
    /// weights whose f32 rounding made the first slot one ulp smaller than
    /// the second, which `new` refused as NotSorted.
    #[test]
    fn tied_and_integer_weights_stay_sorted() {
        let mut sparse: Vec<Vec<(JointId, f64)>> = Vec::new();
        for n in 1..=6u32 {
            sparse.push((0..n).map(|j| (JointId(j), 1.0)).collect());
            sparse.push((0..n).rev().map(|j| (JointId(j), 0.1)).collect());
        }
        let mut s = 7u64;
        for _ in 0..5000 {
            let row = (0..4)
                .map(|_| {
                    s = s
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    (JointId(((s >> 33) % 7) as u32), ((s >> 40) % 5) as f64)
                })
                .collect::<Vec<_>>();
            if row.iter().any(|r| r.1 > 0.0) {
                sparse.push(row);
            }
        }
        let w = SkinWeights::from_sparse(&sparse, 7).unwrap();
        for (v, row) in w.weights().iter().enumerate() {
            let s: f64 = row.iter().map(|&x| x as f64).sum();
            assert!((s - 1.0).abs() < 1.2e-7, "vertex {v}: sum {s}");
            assert!(row.windows(2).all(|p| p[0] >= p[1]), "vertex {v}: {row:?}");
        }
        // Three equal weights: a third each, up to the exact-sum fix.
        let third = &w.weights()[4];
        assert!(third[..3].iter().all(|&x| (x - 1.0 / 3.0).abs() < 1e-7));
    }

    #[test]
    fn nearest_bone_binds_to_the_carrying_joint() {
        let j =
            |name: &str, p: [f64; 3], parent: Option<u32>| Joint::new(name, p, parent.map(JointId));
        // An L: root at the origin, elbow at y = 1, hand at x = 1, y = 1.
        let s = Skeleton::new(vec![
            j("root", [0.0; 3], None),
            j("elbow", [0.0, 1.0, 0.0], Some(0)),
            j("hand", [1.0, 1.0, 0.0], Some(1)),
        ])
        .unwrap();
        let w = nearest_bone_weights(&[[0.1, 0.3, 0.0], [0.7, 1.1, 0.0], [5.0, 1.0, 0.0]], &s);
        assert_eq!(w.main_joint(0), JointId(0));
        assert_eq!(w.main_joint(1), JointId(1));
        assert_eq!(w.main_joint(2), JointId(1));
        assert!(
            (point_segment_distance([5.0, 1.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]) - 4.0).abs()
                < 1e-12
        );
    }
}
