//! The joints of the simplified nodes (seed 4.1): an extremum at the
//! contour centroid a little into its arc, a saddle at the isobarycentre of
//! its neighbours `N_i`, one on each incident arc near the saddle.
//!
//! Levels are field values; an arc runs from its lower node (side 0) to its
//! upper node (side 1). A query without a contour at a level falls back on
//! the node's vertex.

use super::place::{Ctx, EmbedOptions};
use crate::mesh::vec3;
use crate::skeleton::JointOrigin;

/// A joint being placed, before the tree gives it a name and a parent.
#[derive(Clone, Debug)]
pub(super) struct Pj {
    /// Position.
    pub pos: [f64; 3],
    /// Where it comes from (a node, or a level on an arc).
    pub origin: JointOrigin,
    /// The simplified node it stands for, if any.
    pub node: Option<usize>,
    /// The simplified arc it lies on, if any.
    pub arc: Option<usize>,
    /// False once merged into another joint (see [`Layout::redirect`]).
    pub alive: bool,
}

/// The joints placed so far and how the arcs end in them.
pub(super) struct Layout {
    /// The joints: first one per simplified node (same index), then the
    /// saddle neighbours, then the subdivision joints.
    pub joints: Vec<Pj>,
    /// Per simplified arc, the saddle neighbour at its lower and at its
    /// upper end (`None` at an extremum).
    pub end_joint: Vec<[Option<usize>; 2]>,
    /// Per simplified arc, the levels of its lower and upper end joints.
    pub end_level: Vec<[f64; 2]>,
    /// Per joint, the joint it was merged into (itself when alive).
    pub redirect: Vec<usize>,
}

impl Layout {
    /// The joint that stands for `j` after the merges.
    pub fn resolve(&self, mut j: usize) -> usize {
        while self.redirect[j] != j {
            j = self.redirect[j];
        }
        j
    }
}

/// The joints of the nodes: one per simplified node, extrema moved into
/// their arcs, one saddle neighbour per arc end at a saddle (arcs in
/// `order`), saddles at the isobarycentre of their neighbours.
pub(super) fn place_node_joints(ctx: &Ctx<'_>, order: &[usize], opts: &EmbedOptions) -> Layout {
    let mut joints = node_joints(ctx);
    place_extrema(ctx, opts, &mut joints);
    let (end_joint, end_level) = saddle_neighbours(ctx, order, opts, &mut joints);
    place_saddles(ctx, &end_joint, &mut joints);
    let redirect = (0..joints.len()).collect();
    Layout {
        joints,
        end_joint,
        end_level,
        redirect,
    }
}

/// One joint per simplified node, at the vertex of its first member.
fn node_joints(ctx: &Ctx<'_>) -> Vec<Pj> {
    ctx.s
        .nodes
        .iter()
        .enumerate()
        .map(|(n, node)| Pj {
            pos: (ctx.node_position)(node.members[0]),
            origin: JointOrigin::Node { node: n },
            node: Some(n),
            arc: None,
            alive: true,
        })
        .collect()
}

/// The level of the joint at `side` of an arc spanning `lo..hi` whose node
/// there has `degree` arcs: `sigma` of the span into the arc at an
/// extremum, `epsilon` at a saddle.
fn end_level(lo: f64, hi: f64, side: usize, degree: usize, opts: &EmbedOptions) -> f64 {
    let frac = if degree == 1 {
        opts.sigma
    } else {
        opts.epsilon
    };
    if side == 0 {
        lo + frac * (hi - lo)
    } else {
        hi - frac * (hi - lo)
    }
}

/// Moves each extremum to the contour centroid of its arc at `sigma` of
/// the arc's span from it.
fn place_extrema(ctx: &Ctx<'_>, opts: &EmbedOptions, joints: &mut [Pj]) {
    for (n, &d) in ctx.degrees.iter().enumerate() {
        if d != 1 {
            continue;
        }
        let (arc, a) = ctx
            .s
            .arcs
            .iter()
            .enumerate()
            .find(|(_, a)| a.from == n || a.to == n)
            .expect("degree 1");
        let (lo, hi) = ctx.span(arc);
        let side = if a.from == n { 0 } else { 1 };
        let level = end_level(lo, hi, side, 1, opts);
        joints[n].pos = ctx.at(arc, level, joints[n].pos);
    }
}

/// The saddle neighbours `N_i`: per arc (in `order`) and per end at a
/// saddle, a joint at `epsilon` of the span into the arc. Returns the end
/// joints and the end levels of every arc.
fn saddle_neighbours(
    ctx: &Ctx<'_>,
    order: &[usize],
    opts: &EmbedOptions,
    joints: &mut Vec<Pj>,
) -> (Vec<[Option<usize>; 2]>, Vec<[f64; 2]>) {
    let s = ctx.s;
    let mut end_joint: Vec<[Option<usize>; 2]> = vec![[None, None]; s.arcs.len()];
    let mut end_levels: Vec<[f64; 2]> = vec![[0.0, 0.0]; s.arcs.len()];
    for &arc in order {
        let a = &s.arcs[arc];
        let (lo, hi) = ctx.span(arc);
        for (side, n) in [(0, a.from), (1, a.to)] {
            let lvl = end_level(lo, hi, side, ctx.degrees[n], opts);
            end_levels[arc][side] = lvl;
            if ctx.degrees[n] >= 2 {
                let fallback = joints[n].pos;
                let pos = ctx.at(arc, lvl, fallback);
                joints.push(Pj {
                    pos,
                    origin: JointOrigin::ArcLevel { arc, level: lvl },
                    node: None,
                    arc: Some(arc),
                    alive: true,
                });
                end_joint[arc][side] = Some(joints.len() - 1);
            }
        }
    }
    (end_joint, end_levels)
}

/// Moves each saddle to the isobarycentre of its neighbours `N_i`.
fn place_saddles(ctx: &Ctx<'_>, end_joint: &[[Option<usize>; 2]], joints: &mut [Pj]) {
    for (n, &d) in ctx.degrees.iter().enumerate() {
        if d < 2 {
            continue;
        }
        let mut sum = [0.0; 3];
        let mut k = 0.0;
        for (arc, a) in ctx.s.arcs.iter().enumerate() {
            for (side, m) in [(0, a.from), (1, a.to)] {
                if m == n
                    && let Some(j) = end_joint[arc][side]
                {
                    sum = vec3::add(sum, joints[j].pos);
                    k += 1.0;
                }
            }
        }
        if k > 0.0 {
            joints[n].pos = vec3::scale(sum, 1.0 / k);
        }
    }
}
