//! Subdivision (seed 4.3): extra joints along the simplified arcs, each at
//! the contour centroid of its level, and the chains of joints that become
//! the bones.
//!
//! [`Subdivide`] says how many joints an arc gets: `Gamma` splits each arc
//! into pieces of normalized weight at most gamma (at most 64 extra joints
//! per arc), `Joints` adds joints to the heaviest arcs (weight per piece)
//! until the skeleton has the target count, `Arcs` splits the named arcs in
//! two, `Auto` puts joints where the centroid curve bends (figure 4.13) and
//! bisects bones that leave the mesh. Twin arcs get the same joints (the
//! larger count; with `Auto` the richer chain, mirrored when the twins run
//! in opposite directions).

use super::joints::{Layout, Pj};
use super::place::{Ctx, EmbedOptions, Subdivide};
use super::symmetry::Symmetry;
use crate::mesh::vec3;
use crate::skeleton::JointOrigin;

/// Per simplified arc, its extra joints as fractions of the way from its
/// lower end level to its upper one, increasing.
pub(super) fn fractions(
    ctx: &Ctx<'_>,
    symmetry: &Symmetry,
    layout: &Layout,
    opts: &EmbedOptions,
    inside: Option<&dyn Fn([f64; 3]) -> bool>,
) -> Vec<Vec<f64>> {
    let extra = extra_counts(ctx, symmetry, layout, &opts.subdivide);
    let mut fractions: Vec<Vec<f64>> = extra
        .iter()
        .map(|&k| (1..=k).map(|i| i as f64 / (k + 1) as f64).collect())
        .collect();
    if opts.subdivide == Subdivide::Auto {
        for (arc, f) in fractions.iter_mut().enumerate() {
            *f = arc_auto_fractions(ctx, layout, arc, inside);
        }
        share_between_twins(ctx, symmetry, &mut fractions);
    }
    fractions
}

/// The number of extra joints per simplified arc, equal on twin arcs.
fn extra_counts(
    ctx: &Ctx<'_>,
    symmetry: &Symmetry,
    layout: &Layout,
    subdivide: &Subdivide,
) -> Vec<usize> {
    let s = ctx.s;
    let mut extra = vec![0usize; s.arcs.len()];
    match subdivide {
        Subdivide::None | Subdivide::Untemplated => {}
        Subdivide::Gamma(gamma) if *gamma > 0.0 => {
            for (arc, a) in s.arcs.iter().enumerate() {
                extra[arc] = ((a.weight / gamma).ceil() as usize)
                    .saturating_sub(1)
                    .min(64);
            }
        }
        Subdivide::Gamma(_) => {}
        Subdivide::Joints(target) => {
            let mut total = layout.joints.iter().filter(|j| j.alive).count();
            while total < *target {
                let best = (0..s.arcs.len()).max_by(|&x, &y| {
                    let wx = s.arcs[x].weight / (extra[x] + 1) as f64;
                    let wy = s.arcs[y].weight / (extra[y] + 1) as f64;
                    wx.total_cmp(&wy).then(y.cmp(&x))
                });
                let Some(b) = best else { break };
                extra[b] += 1;
                total += 1;
            }
        }
        Subdivide::Arcs(list) => {
            for &a in list {
                if a < extra.len() {
                    extra[a] += 1;
                }
            }
        }
        Subdivide::Auto => {}
    }
    for &(a1, a2) in &symmetry.twin_arcs {
        let m = extra[a1].max(extra[a2]);
        extra[a1] = m;
        extra[a2] = m;
    }
    extra
}

/// [`auto_fractions`] on simplified arc `arc`, between its end joints (the
/// joints its ends were merged into where there is no saddle neighbour).
fn arc_auto_fractions(
    ctx: &Ctx<'_>,
    layout: &Layout,
    arc: usize,
    inside: Option<&dyn Fn([f64; 3]) -> bool>,
) -> Vec<f64> {
    let joints = &layout.joints;
    let ends = |side: usize| {
        let n = if side == 0 {
            ctx.s.arcs[arc].from
        } else {
            ctx.s.arcs[arc].to
        };
        layout.end_joint[arc][side].map_or(joints[layout.resolve(n)].pos, |j| joints[j].pos)
    };
    let (p0, p1) = (ends(0), ends(1));
    let [l0, l1] = layout.end_level[arc];
    let point = |t: f64| ctx.at(arc, l0 + (l1 - l0) * t, vec3::lerp(p0, p1, t));
    auto_fractions(p0, p1, &point, inside)
}

/// Twin arcs: the richer chain of fractions for both (mirror images bend
/// alike), reversed when the twins run in opposite directions.
fn share_between_twins(ctx: &Ctx<'_>, symmetry: &Symmetry, fractions: &mut [Vec<f64>]) {
    for &(a1, a2) in &symmetry.twin_arcs {
        let same = same_direction(ctx, symmetry, a1, a2);
        let (rich, poor) = if fractions[a1].len() >= fractions[a2].len() {
            (a1, a2)
        } else {
            (a2, a1)
        };
        let mut f = fractions[rich].clone();
        if !same {
            f = f.iter().rev().map(|t| 1.0 - t).collect();
        }
        fractions[poor] = f;
    }
}

/// Whether twin arcs `a1` and `a2` run the same way, their lower ends
/// mirror images of each other: the same node, twin nodes, or both on the
/// axis (the mirror maps the axis onto itself; twin arcs may hang from two
/// saddles of a contracted chain).
pub(super) fn same_direction(ctx: &Ctx<'_>, symmetry: &Symmetry, a1: usize, a2: usize) -> bool {
    let (x1, x2) = (ctx.s.arcs[a1].from, ctx.s.arcs[a2].from);
    x1 == x2
        || symmetry.twin_nodes.contains(&(x1.min(x2), x1.max(x2)))
        || (symmetry.axis_nodes.contains(&x1) && symmetry.axis_nodes.contains(&x2))
}

/// The chain of joints along each simplified arc (in `order`), from its
/// lower node through its lower saddle neighbour, the extra joints at
/// `fractions` (placed here, each falling back on the joint before it),
/// its upper saddle neighbour, to its upper node; and the edges between
/// consecutive joints of the chains.
pub(super) fn arc_chains(
    ctx: &Ctx<'_>,
    order: &[usize],
    fractions: &[Vec<f64>],
    layout: &mut Layout,
) -> (Vec<(usize, usize)>, Vec<Vec<usize>>) {
    let mut edges: Vec<(usize, usize)> = Vec::new();
    let mut arc_chain: Vec<Vec<usize>> = vec![Vec::new(); ctx.s.arcs.len()];
    let joints = &mut layout.joints;
    for &arc in order {
        let a = &ctx.s.arcs[arc];
        let mut chain = vec![a.from];
        if let Some(j) = layout.end_joint[arc][0] {
            chain.push(j);
        }
        let [l0, l1] = layout.end_level[arc];
        for &t in &fractions[arc] {
            let level = l0 + (l1 - l0) * t;
            let prev = joints[*chain.last().expect("non-empty")].pos;
            let pos = ctx.at(arc, level, prev);
            joints.push(Pj {
                pos,
                origin: JointOrigin::ArcLevel { arc, level },
                node: None,
                arc: Some(arc),
                alive: true,
            });
            chain.push(joints.len() - 1);
        }
        if let Some(j) = layout.end_joint[arc][1] {
            chain.push(j);
        }
        chain.push(a.to);
        for w in chain.windows(2) {
            edges.push((w[0], w[1]));
        }
        arc_chain[arc] = chain;
    }
    (edges, arc_chain)
}

/// Samples of the centroid curve per arc for [`Subdivide::Auto`].
const BEND_SAMPLES: usize = 16;
/// No bend joint closer than this fraction of the arc to another joint (no
/// tiny bones where the centroids wander near a tip).
const MIN_SPACING: f64 = 0.125;
/// A bend gets a joint when the centroid curve strays from the chord by
/// more than this fraction of the chord's length (about 20 degrees).
const BEND_TOLERANCE: f64 = 0.1;

/// [`Subdivide::Auto`] on one arc from `p0` (fraction 0) to `p1`
/// (fraction 1), `point(t)` being the contour centroid at fraction `t`:
/// joints where the curve of [`BEND_SAMPLES`] centroids bends most
/// (figure 4.13), by Douglas-Peucker: the sample farthest from the chord
/// gets a joint when it is farther than [`BEND_TOLERANCE`] of the chord,
/// and both halves are treated the same way. Then, with an inside test,
/// each bone whose quarter points are not all inside is halved, three
/// rounds at most. With an inside test, a new joint must itself be inside
/// (a centroid of a strongly curved contour is not).
fn auto_fractions(
    p0: [f64; 3],
    p1: [f64; 3],
    point: &dyn Fn(f64) -> [f64; 3],
    inside: Option<&dyn Fn([f64; 3]) -> bool>,
) -> Vec<f64> {
    let samples: Vec<(f64, [f64; 3])> = (1..BEND_SAMPLES)
        .map(|i| {
            let t = i as f64 / BEND_SAMPLES as f64;
            (t, point(t))
        })
        .collect();
    let mut keep: Vec<(f64, [f64; 3])> = Vec::new();
    let mut todo = vec![((0.0, p0), (1.0, p1))];
    while let Some(((ta, pa), (tb, pb))) = todo.pop() {
        let chord = vec3::dist(pa, pb);
        let far = samples
            .iter()
            .filter(|(t, _)| *t >= ta + MIN_SPACING - 1e-12 && *t <= tb - MIN_SPACING + 1e-12)
            .map(|&(t, q)| (t, q, vec3::point_segment_distance(q, pa, pb)))
            .max_by(|x, y| x.2.total_cmp(&y.2).then(y.0.total_cmp(&x.0)));
        if let Some((t, q, d)) = far
            && d > BEND_TOLERANCE * chord
            && d > 0.0
            && inside.is_none_or(|f| f(q))
        {
            keep.push((t, q));
            todo.push(((ta, pa), (t, q)));
            todo.push(((t, q), (tb, pb)));
        }
    }
    keep.sort_by(|x, y| x.0.total_cmp(&y.0));
    if let Some(inside) = inside {
        for _ in 0..3 {
            let mut chain = vec![(0.0, p0)];
            chain.extend(keep.iter().copied());
            chain.push((1.0, p1));
            let mut added = Vec::new();
            for w in chain.windows(2) {
                let ok = [0.25, 0.5, 0.75]
                    .iter()
                    .all(|&t| inside(vec3::lerp(w[0].1, w[1].1, t)));
                let t = 0.5 * (w[0].0 + w[1].0);
                if !ok && t - w[0].0 >= 0.5 * MIN_SPACING {
                    let q = point(t);
                    if inside(q) {
                        added.push((t, q));
                    }
                }
            }
            if added.is_empty() {
                break;
            }
            keep.extend(added);
            keep.sort_by(|x, y| x.0.total_cmp(&y.0));
        }
    }
    keep.into_iter().map(|x| x.0).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn automatic_subdivision_puts_a_joint_at_the_bend() {
        // An L: from (0,0,0) up to (0,1,0) at t = 0.5, then to (1,1,0).
        let l = |t: f64| {
            if t <= 0.5 {
                [0.0, 2.0 * t, 0.0]
            } else {
                [2.0 * t - 1.0, 1.0, 0.0]
            }
        };
        let f = auto_fractions(l(0.0), l(1.0), &l, None);
        assert_eq!(f, vec![0.5]);
        // A straight limb gets no joint.
        let straight = |t: f64| [t, 0.0, 0.0];
        assert!(auto_fractions([0.0; 3], [1.0, 0.0, 0.0], &straight, None).is_empty());
        // A bend whose centroid is outside is not a joint.
        let outside = |p: [f64; 3]| p[1] < 0.9;
        let f = auto_fractions(l(0.0), l(1.0), &l, Some(&outside));
        assert!(f.iter().all(|&t| outside(l(t))), "{f:?}");
        // An arched limb (a bulge of 0.25 over a chord of 1) gets a joint
        // near its top, and every joint is inside the band 0 <= y < 0.3.
        let arch = |t: f64| [t, 0.25 * (std::f64::consts::PI * t).sin(), 0.0];
        let band = |p: [f64; 3]| p[1] > -0.01 && p[1] < 0.3;
        let f = auto_fractions(arch(0.0), arch(1.0), &arch, Some(&band));
        assert!(!f.is_empty());
        for t in f {
            assert!(band(arch(t)));
        }
    }
}
