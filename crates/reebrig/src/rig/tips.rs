//! Tips moved to the asset: on the proxy path, each tip joint keeps its
//! offset from the asset's own tip, not from the proxy's.
//!
//! The proxy blunts and shifts thin tips; the contours place a tip joint
//! relative to the proxy's tip vertex. The features stage remembers, for
//! each proxy feature vertex, the asset's feature point snapped to it
//! ([`super::front::Front::tip_origin`]); after the embedding, the tip
//! joint moves by the vector between the two.

use crate::embed::Embedded;
use crate::mesh::{ManifoldMesh, VertexId, vec3};
use crate::reeb::ReebGraph;
use crate::simplify::Simplified;
use crate::skeleton::Skeleton;
use std::collections::HashMap;

/// On the proxy path, how far (in proxy cells) the asset's own feature
/// point may be from the proxy vertex it was snapped to and still move
/// that tip's joint ([`move_tips_to_asset`]). The proxy blunts and shifts
/// thin tips: libigl_octopus_low_surface's arm tips are up to 4.8 cells
/// (2.8 % of the diagonal) from their proxy vertices at resolution 128,
/// and its worst tip joint went from 2.5 % to 1.5 % of the diagonal from
/// the direct path's with this reach (2 cells leave that tip, 4.7 cells
/// off, where it was). Farther than this, the snap found another part.
pub(crate) const TIP_REACH_CELLS: f64 = 5.0;

/// On the proxy path, moves each tip joint (a leaf standing for a
/// feature vertex of the proxy) by the vector from that proxy vertex to
/// the asset's own feature point it was snapped from ([`TIP_REACH_CELLS`]).
/// A moved joint outside the mesh as read is pulled inside as every joint
/// is ([`crate::embed::pull_skeleton_inside`]); when that takes it farther
/// than `reach` (down its bone), or cannot bring it inside, it stays where
/// the proxy put it.
pub(crate) fn move_tips_to_asset(
    embedded: &mut Embedded,
    simplified: &Simplified,
    graph: &ReebGraph,
    mesh: &ManifoldMesh,
    tip_origin: &HashMap<VertexId, [f64; 3]>,
    reach: f64,
    inside: &dyn Fn([f64; 3]) -> bool,
) {
    let before = embedded.skeleton.joints().to_vec();
    let mut joints = before.clone();
    let mut shifted = Vec::new();
    for j in embedded.skeleton.leaves() {
        let Some(n) = embedded.joint_node[j.idx()] else {
            continue;
        };
        let v = graph.nodes[simplified.nodes[n].members[0]].vertex;
        if let Some(&p) = tip_origin.get(&v) {
            let to = vec3::add(joints[j.idx()].position, vec3::sub(p, mesh.position(v)));
            joints[j.idx()].position = to;
            shifted.push((j.idx(), to));
        }
    }
    if shifted.is_empty() {
        return;
    }
    // Positions only: the names, parents and order are unchanged.
    let Ok(sk) = Skeleton::new(joints) else {
        return;
    };
    let Ok((pulled, _)) = crate::embed::pull_skeleton_inside(&sk, inside) else {
        return;
    };
    let mut joints = before;
    for (j, to) in shifted {
        // Kept only inside: the pull leaves a joint it cannot bring in
        // where it was, outside.
        let p = pulled.joints()[j].position;
        if inside(p) && vec3::dist(p, to) <= reach {
            joints[j].position = p;
        }
    }
    if let Ok(sk) = Skeleton::new(joints) {
        embedded.skeleton = sk;
    }
}
