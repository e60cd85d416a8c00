//! The weights back on the mesh as read: one weight list per vertex of the
//! [`RawMesh`] given, in its order, from the weights of the mesh the
//! skeleton was built on.
//!
//! Direct path: each vertex as read takes the weights of its conditioned
//! vertex; one the conditioning dropped, at no conditioned position, follows
//! its nearest joint. Proxy path: each vertex as read takes the weights of
//! its closest proxy surface point; the vertices of a small separate piece
//! move rigidly, with the weights at the proxy point closest to the piece's
//! centroid ([`Pieces::Attach`]) or with the root ([`Pieces::Ignore`]).

use super::base::Base;
use crate::mesh::{RawMesh, vec3};
use crate::proxy::{Pieces, Proxy, weights_at, weights_near};
use crate::skeleton::{JointId, Skeleton};

/// Sparse weights, one list per vertex.
pub(crate) type Sparse = Vec<Vec<(JointId, f64)>>;

/// The skeleton's root (joint 0 if it had none), which the pieces follow
/// under [`Pieces::Ignore`].
pub(crate) fn root_joint(sk: &Skeleton) -> JointId {
    sk.joints()
        .iter()
        .position(|j| j.parent.is_none())
        .map_or(JointId(0), |j| JointId(j as u32))
}

/// The weights of every vertex of `raw` from `weights` (one list per vertex
/// of [`Base::mesh`]).
pub(crate) fn weights_as_read(
    raw: &RawMesh,
    base: &Base,
    weights: &[Vec<(JointId, f64)>],
    policy: Pieces,
    sk: &Skeleton,
) -> Sparse {
    match &base.proxy {
        None => base
            .raw_map
            .iter()
            .enumerate()
            .map(|(r, &n)| {
                if n != u32::MAX {
                    weights[n as usize].clone()
                } else {
                    vec![(sk.nearest_joint(raw.positions[r]), 1.0)]
                }
            })
            .collect(),
        Some(p) => transfer_from_proxy(raw, base, p, weights, policy, sk),
    }
}

/// Proxy path: the weights of every vertex as read (see the module doc).
fn transfer_from_proxy(
    raw: &RawMesh,
    base: &Base,
    proxy: &Proxy,
    proxy_weights: &[Vec<(JointId, f64)>],
    policy: Pieces,
    sk: &Skeleton,
) -> Sparse {
    use rayon::prelude::*;
    let comp = base.conditioned.mesh.component_ids();
    let piece_weights = piece_weights(base, proxy, proxy_weights, policy, sk);
    // Each vertex's closest proxy point is searched from the previous
    // one's (a hint: the answer does not depend on it, so neither on the
    // thread count).
    (0..raw.positions.len())
        .into_par_iter()
        .map_init(
            || None,
            |hint, r| {
                let n = base.raw_map[r];
                if n != u32::MAX
                    && let Some(w) = &piece_weights[comp[n as usize] as usize]
                {
                    return w.clone();
                }
                weights_near(proxy, proxy_weights, raw.positions[r], hint)
            },
        )
        .collect()
}

/// One weight list per component of the conditioned mesh that is a piece:
/// the weights at its centroid, or the root; `None` for the others.
fn piece_weights(
    base: &Base,
    proxy: &Proxy,
    proxy_weights: &[Vec<(JointId, f64)>],
    policy: Pieces,
    sk: &Skeleton,
) -> Vec<Option<Vec<(JointId, f64)>>> {
    let (cm, pieces) = (&base.conditioned.mesh, &base.pieces);
    let comp = cm.component_ids();
    let root = root_joint(sk);
    let mut sum = vec![[0.0; 3]; pieces.len()];
    let mut count = vec![0.0; pieces.len()];
    for (v, p) in cm.positions().iter().enumerate() {
        let c = comp[v] as usize;
        sum[c] = vec3::add(sum[c], *p);
        count[c] += 1.0;
    }
    (0..pieces.len())
        .map(|c| {
            pieces[c].then(|| match policy {
                Pieces::Attach => {
                    weights_at(proxy, proxy_weights, vec3::scale(sum[c], 1.0 / count[c]))
                }
                Pieces::Ignore => vec![(root, 1.0)],
            })
        })
        .collect()
}
