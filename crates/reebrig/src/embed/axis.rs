//! Axis merging (seed 4.2): at a saddle on the symmetry axis, the saddle
//! and the neighbours `N_i` on the axis arcs are one joint, the `N_i`
//! whose contour has the lower value (the only one at the end of the
//! axis), which then stands for the saddle node.

use super::joints::{Layout, Pj};
use super::place::Ctx;
use super::symmetry::Symmetry;
use crate::skeleton::JointOrigin;

/// Merges, at each saddle of the axis, the saddle joint and its axis
/// neighbours into the neighbour of lowest level (ties: the lower joint
/// index); the others are redirected to it and no longer alive.
pub(super) fn merge_axis(ctx: &Ctx<'_>, symmetry: &Symmetry, layout: &mut Layout) {
    for (i, &n) in symmetry.axis_nodes.iter().enumerate() {
        if ctx.degrees[n] < 2 {
            continue;
        }
        let mut axis_n: Vec<usize> = Vec::new();
        for &arc in [i.checked_sub(1), Some(i)]
            .iter()
            .flatten()
            .filter_map(|&k| symmetry.axis_arcs.get(k))
        {
            let a = &ctx.s.arcs[arc];
            let side = if a.from == n { 0 } else { 1 };
            if let Some(j) = layout.end_joint[arc][side] {
                axis_n.push(j);
            }
        }
        let joints = &mut layout.joints;
        let target = axis_n.iter().copied().min_by(|&x, &y| {
            level_of(&joints[x])
                .total_cmp(&level_of(&joints[y]))
                .then(x.cmp(&y))
        });
        if let Some(t) = target {
            for j in axis_n.iter().copied().chain(std::iter::once(n)) {
                if j != t {
                    layout.redirect[j] = t;
                    joints[j].alive = false;
                }
            }
            joints[t].node = Some(n);
            joints[t].origin = JointOrigin::Node { node: n };
        }
    }
}

/// The level of a joint on an arc; infinity for a node joint.
fn level_of(j: &Pj) -> f64 {
    match j.origin {
        JointOrigin::ArcLevel { level, .. } => level,
        _ => f64::INFINITY,
    }
}
