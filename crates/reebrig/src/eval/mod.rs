//! Rig evaluation: how far a predicted rig is from a reference rig (an
//! artist's), with RigNet's measures.
//!
//! **What.** [`evaluate`] compares two [`SkeletonRig`]s (PRED and REF),
//! optionally over the mesh they rig, and returns [`RigMetrics`]:
//!
//! | key | meaning |
//! |---|---|
//! | `cd_j2j` | joint to joint chamfer: mean distance from each joint of one rig to the nearest joint of the other, the two directions averaged |
//! | `cd_j2b` | joint to bone: the same to the nearest bone (exact point-to-segment distance) |
//! | `cd_b2b` | bone to bone: the same between points sampled along the bones, every bone at `ceil(length / 0.005) + 1` evenly spaced points, ends included (0.005 of the normalising length) |
//! | `joints_pred`, `joints_ref` | the joint counts |
//! | `bones_inside` | with a mesh: the fraction of PRED's bone points at 10, 30, 50, 70, 90 % of each bone whose generalized winding number is above 0.5 |
//! | `max_children` | the most children of one joint of PRED |
//! | `skin_precision`, `skin_recall` | with weights on both sides, over the vertices REF weights: per vertex, the joints with weight above 1e-4, PRED's matched to REF's by name; precision = shared / PRED's, recall = shared / REF's, averaged over the vertices |
//! | `skin_l1` | the mean L1 distance of the two normalised weight rows |
//! | `skin_deformation` | with a mesh and weights on both sides: the mean distance between the vertices posed with PRED's and REF's weights under 10 seeded random poses of REF's skeleton (every joint turned up to 45 degrees about a random axis, linear blend skinning; `eval/deform.rs`) |
//!
//! Distances are fractions of the normalising length (see
//! [`RigMetrics::length`]): the longest side of the mesh's bounding box, or
//! of REF's joints' without a mesh, as RigNet reports them on meshes
//! normalised to a unit box (multiply by 100 for the percentages quoted in
//! papers). A measure that cannot be computed (a rig without bones, no
//! mesh, no weights, no joint name in common) is `None` (`null` in JSON).
//!
//! **Place in the pipeline.** After everything: it reads rigs
//! ([`crate::io::rignet`]) and, for `bones_inside`, the mesh as read.
//!
//! **Method.** Xu et al. 2020, "RigNet: Neural Rigging for Articulated
//! Characters", section 6 (CD-J2J, CD-J2B, CD-B2B; skinning precision,
//! recall and L1); the winding number is Jacobson et al. 2013's, evaluated
//! by Barill et al. 2018's tree (the crate's `spatial` module). All distances are
//! brute force over the joints, bones and samples (a few thousand points).
//!
//! **Conventions.** Vertex rows of weights are matched by index (both rigs
//! must weight the same mesh); joints of the two rigs only by name, for the
//! skin measures.
//!
//! **Errors.** [`EvalError::NoLength`] when the normalising length is zero
//! (a reference of one joint, or all joints at one point, and no mesh).
//!
//! ```
//! use reebrig::io::rignet::parse_rig_text;
//! let a = parse_rig_text("joints r 0 0 0\njoints t 0 1 0\nroot r\nhier r t\n", None).unwrap();
//! let m = reebrig::eval::evaluate(&a, &a, None).unwrap();
//! assert_eq!((m.cd_j2j, m.cd_j2b, m.cd_b2b), (0.0, Some(0.0), Some(0.0)));
//! assert_eq!(m.max_children, 1);
//! ```

mod deform;
mod distance;
mod skin;

pub use deform::{MAX_DEGREES, POSES, SEED};
pub use distance::{bone_samples, bones_inside};

use crate::io::rignet::SkeletonRig;
use crate::mesh::RawMesh;
use serde::Serialize;

/// RigNet's measures between a predicted and a reference rig. Distances
/// are fractions of [`RigMetrics::length`]; the JSON keys are the field
/// names.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RigMetrics {
    /// Joint-to-joint chamfer distance (fraction of the length).
    pub cd_j2j: f64,
    /// Joint-to-bone chamfer distance; `None` when a rig has no bone.
    pub cd_j2b: Option<f64>,
    /// Bone-to-bone chamfer distance between bone samples; `None` when a
    /// rig has no bone.
    pub cd_b2b: Option<f64>,
    /// PRED's joint count.
    pub joints_pred: usize,
    /// REF's joint count.
    pub joints_ref: usize,
    /// Fraction of PRED's bone points inside the mesh (0..1); `None`
    /// without a mesh or without bones.
    pub bones_inside: Option<f64>,
    /// The most children of one joint of PRED.
    pub max_children: usize,
    /// Mean per-vertex skinning precision (0..1); `None` unless both rigs
    /// carry weights on at least one joint name in common.
    pub skin_precision: Option<f64>,
    /// Mean per-vertex skinning recall (0..1); `None` as precision.
    pub skin_recall: Option<f64>,
    /// Mean L1 distance of the normalised weight rows (0..2); `None` as
    /// precision.
    pub skin_l1: Option<f64>,
    /// Mean distance between the vertices posed with PRED's weights and
    /// with REF's under [`POSES`] random poses of REF's skeleton
    /// (fraction of the length); `None` without a mesh or without weights
    /// on both sides.
    pub skin_deformation: Option<f64>,
    /// The normalising length, in the rigs' units (not written to JSON).
    #[serde(skip)]
    pub length: f64,
}

/// Why two rigs cannot be compared.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EvalError {
    /// The normalising length is zero or not finite. Fix: give the mesh,
    /// or a reference with joints apart.
    #[error(
        "cannot normalise the distances: the longest side of the {what} is {length}; give the mesh (--mesh) or a reference rig with joints apart"
    )]
    NoLength {
        /// "mesh" or "reference joints".
        what: &'static str,
        /// The length found.
        length: f64,
    },
}

/// Compares PRED with REF (see the module doc for the measures). `mesh`,
/// the mesh as read, gives the normalising length and `bones_inside`.
///
/// # Errors
/// [`EvalError::NoLength`] when the normalising length is zero.
pub fn evaluate(
    pred: &SkeletonRig,
    reference: &SkeletonRig,
    mesh: Option<&RawMesh>,
) -> Result<RigMetrics, EvalError> {
    let (what, length) = match mesh {
        Some(m) => ("mesh", crate::mesh::longest_side(&m.positions)),
        None => (
            "reference joints",
            crate::mesh::longest_side(reference.positions()),
        ),
    };
    if !(length.is_finite() && length > 0.0) {
        return Err(EvalError::NoLength { what, length });
    }
    let skin = skin::skin_measures(pred, reference);
    Ok(RigMetrics {
        cd_j2j: distance::cd_j2j(pred, reference) / length,
        cd_j2b: distance::cd_j2b(pred, reference).map(|d| d / length),
        cd_b2b: distance::cd_b2b(pred, reference, length).map(|d| d / length),
        joints_pred: pred.len(),
        joints_ref: reference.len(),
        bones_inside: mesh.and_then(|m| bones_inside(pred, m)),
        max_children: pred.child_counts().into_iter().max().unwrap_or(0),
        skin_precision: skin.map(|s| s.precision),
        skin_recall: skin.map(|s| s.recall),
        skin_l1: skin.map(|s| s.l1),
        skin_deformation: mesh
            .and_then(|m| deform::deformation(pred, reference, &m.positions))
            .map(|d| d / length),
        length,
    })
}

#[cfg(test)]
pub(crate) mod tests;
