//! Smooth weights by heat diffusion from the bones (Baran and Popović 2007,
//! "bone heat", as Pinocchio and Blender do), seeded by the sweep's rigid
//! segmentation instead of a visibility test.
//!
//! For each joint `J`, the weight `w_J` solves `(L + M H) w_J = M H p_J`
//! on the whole mesh: `L` the robust (clamped cotangent) Laplacian, `M` the
//! lumped mass, `H_v = c / d_v^2` with `d_v` the distance from vertex `v` to
//! the bone of its rigid joint, and `p_J(v) = 1` when the sweep bound `v` to
//! `J` ([`super::sweep`]). Seeding with the sweep rather than "the nearest
//! visible bone" means a vertex of one leg is never seeded by the other leg
//! however close they are. One factorization (the matrix does not depend on
//! `J`), one blocked solve for all joints. Negative values are clamped, the
//! weights normalized; [`crate::skin::SkinWeights::from_sparse`] keeps the
//! four largest.
//!
//! Cost: about one harmonic field (factor + a blocked solve of #joints
//! right-hand sides).

use crate::field::cholesky::{SpdFactor, lower_from_edges};
use crate::field::laplacian::{Laplacian, LaplacianKind};
use crate::mesh::ManifoldMesh;
use crate::skeleton::{JointId, Skeleton};

/// Options of [`heat_weights`].
#[derive(Clone, Debug, PartialEq)]
pub struct HeatWeightOptions {
    /// Heat constant `c` (Pinocchio uses 1). Default: 1.0.
    pub c: f64,
    /// Weights below this are dropped before normalizing. Default: 0.01.
    pub threshold: f64,
}

impl Default for HeatWeightOptions {
    fn default() -> Self {
        HeatWeightOptions {
            c: 1.0,
            threshold: 0.01,
        }
    }
}

/// Why heat weights could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum HeatError {
    /// The seed binding does not have one joint per vertex.
    #[error("{binding} seed joints for {vertices} vertices")]
    Length {
        /// Vertices of the mesh.
        vertices: usize,
        /// Seeds given.
        binding: usize,
    },
    /// The system could not be factored (a bug: it is positive definite).
    #[error(
        "internal error: the heat system could not be factored; this is a bug, please report it"
    )]
    Factor,
}

/// Distance from `x` to the bones leaving joint `j` (to its children), or
/// to the joint itself for a leaf.
fn bone_distance(sk: &Skeleton, children: &[Vec<usize>], j: usize, x: [f64; 3]) -> f64 {
    let a = sk.joints()[j].position;
    if children[j].is_empty() {
        return crate::mesh::vec3::dist(a, x);
    }
    children[j]
        .iter()
        .map(|&c| super::point_segment_distance(x, a, sk.joints()[c].position))
        .fold(f64::INFINITY, f64::min)
}

/// Heat-diffusion weights seeded by `rigid` (one joint per vertex, #V).
///
/// # Errors
/// [`HeatError`].
pub fn heat_weights(
    mesh: &ManifoldMesh,
    skeleton: &Skeleton,
    rigid: &[JointId],
    opts: &HeatWeightOptions,
) -> Result<Vec<Vec<(JointId, f64)>>, HeatError> {
    let n = mesh.num_vertices();
    if rigid.len() != n {
        return Err(HeatError::Length {
            vertices: n,
            binding: rigid.len(),
        });
    }
    let nj = skeleton.len();
    let mut children = vec![Vec::new(); nj];
    for (i, j) in skeleton.joints().iter().enumerate() {
        if let Some(p) = j.parent {
            children[p.idx()].push(i);
        }
    }
    let distance: Vec<f64> = (0..n)
        .map(|v| bone_distance(skeleton, &children, rigid[v].idx(), mesh.positions()[v]))
        .collect();
    heat_weights_at(mesh, nj, rigid, &distance, opts)
}

/// [`heat_weights`] with the distance `d_v` of each vertex to its seed's
/// bones given (#V; for instance a distance that also weighs the normal),
/// for a skeleton of `nj` joints.
///
/// # Errors
/// [`HeatError`].
pub fn heat_weights_at(
    mesh: &ManifoldMesh,
    nj: usize,
    rigid: &[JointId],
    distance: &[f64],
    opts: &HeatWeightOptions,
) -> Result<Vec<Vec<(JointId, f64)>>, HeatError> {
    let n = mesh.num_vertices();
    if rigid.len() != n || distance.len() != n {
        return Err(HeatError::Length {
            vertices: n,
            binding: rigid.len().min(distance.len()),
        });
    }
    let lap = Laplacian::new(mesh, LaplacianKind::ClampedCotan);
    let floor = 1e-3 * mesh.diagonal().max(f64::MIN_POSITIVE);
    let h: Vec<f64> = distance
        .iter()
        .map(|d| opts.c / d.max(floor).powi(2))
        .collect();
    let diag: Vec<f64> = (0..n)
        .map(|v| lap.diagonal[v] + lap.mass[v] * h[v])
        .collect();
    let off: Vec<f64> = lap.weights.iter().map(|w| -w).collect();
    let index: Vec<u32> = (0..n as u32).collect();
    let a = lower_from_edges(mesh.edges(), &off, &diag, &index, n);
    let factor = SpdFactor::new(&a).map_err(|_| HeatError::Factor)?;
    // The joints that seed something, one right-hand side each.
    let mut used: Vec<usize> = rigid.iter().map(|j| j.idx()).collect();
    used.sort_unstable();
    used.dedup();
    let k = used.len();
    let mut col = vec![usize::MAX; nj];
    for (c, &j) in used.iter().enumerate() {
        col[j] = c;
    }
    let mut b = vec![0.0; n * k];
    for v in 0..n {
        b[col[rigid[v].idx()] * n + v] = lap.mass[v] * h[v];
    }
    factor.solve_in_place(&mut b, k);
    Ok((0..n)
        .map(|v| {
            let mut w: Vec<(JointId, f64)> = used
                .iter()
                .enumerate()
                .map(|(c, &j)| (JointId(j as u32), b[c * n + v].max(0.0)))
                .filter(|x| x.1 >= opts.threshold)
                .collect();
            let total: f64 = w.iter().map(|x| x.1).sum();
            if total <= 0.0 || !total.is_finite() {
                return vec![(rigid[v], 1.0)];
            }
            for x in &mut w {
                x.1 /= total;
            }
            w
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::Joint;

    /// A tube along z with a 3-joint chain; the rigid seed splits it at
    /// z = 0.6.
    #[test]
    fn heat_weights_blend_across_the_joint_and_sum_to_one() {
        let mesh = crate::shapes::open_cylinder(0.2, 1.2, 24, 36);
        let sk = Skeleton::new(vec![
            Joint::new("root", [0.0, 0.0, 0.0], None),
            Joint::new("middle", [0.0, 0.0, 0.6], Some(JointId(0))),
            Joint::new("top", [0.0, 0.0, 1.2], Some(JointId(1))),
        ])
        .unwrap();
        let rigid: Vec<JointId> = mesh
            .positions()
            .iter()
            .map(|q| JointId(if q[2] < 0.6 { 0 } else { 1 }))
            .collect();
        let w = heat_weights(&mesh, &sk, &rigid, &HeatWeightOptions::default()).unwrap();
        let mut blended_near_joint = 0;
        for (v, wv) in w.iter().enumerate() {
            let s: f64 = wv.iter().map(|x| x.1).sum();
            assert!((s - 1.0).abs() < 1e-9 && wv.iter().all(|x| x.1 >= 0.0));
            let y = mesh.positions()[v][2];
            // Far from the joint the seed dominates.
            if (y - 0.6).abs() > 0.4 {
                let main = wv.iter().max_by(|a, b| a.1.total_cmp(&b.1)).unwrap().0;
                assert_eq!(main, rigid[v], "vertex at y = {y}");
            }
            if (y - 0.6).abs() < 0.05 && wv.len() == 2 {
                blended_near_joint += 1;
            }
        }
        assert!(blended_near_joint > 0, "no blending at the joint");
        assert!(heat_weights(&mesh, &sk, &rigid[1..], &HeatWeightOptions::default()).is_err());
    }
}
