//! The body frame (seed 5.1): from the embedding's symmetry walk read from
//! the head, the pelvis B and the shoulders E (the axis nodes of the two
//! pairs of longest limbs: ears and small bumps pair up too), their limb
//! roots P1, P2 and A1, A2 (the joints on the limbs' arcs next to B and E),
//! the tail beyond B, and the measures [`super::classify()`] decides on.
//!
//! A class of three like arcs at one node (two legs and a tail) is split:
//! the legs are mirror images and the tail lies on their plane of
//! symmetry, so the odd one continues the axis.

use super::{MorphologyInput, joint_of_node, unit};
use crate::embed::symmetry::Symmetry;
use crate::mesh::vec3;
use crate::skeleton::JointOrigin;

/// Pelvis and shoulders on the axis, with their limb roots.
#[derive(Clone, Debug)]
pub(super) struct Frame {
    /// Joint of B (generic skeleton id).
    pub(super) b: usize,
    /// Joint of E (generic skeleton id).
    pub(super) e: usize,
    /// Simplified node of B.
    pub(super) nb: usize,
    /// Simplified node of E.
    pub(super) ne: usize,
    /// Limb roots at B (joint ids), with their first simplified arcs.
    pub(super) p: [(usize, usize); 2],
    /// Limb roots at E (joint ids), with their first simplified arcs.
    pub(super) a: [(usize, usize); 2],
    /// The node at the far end of the axis beyond B, if any.
    pub(super) tail: Option<usize>,
    /// `|N_P . dos|`.
    pub(super) dot_p: f64,
    /// `|N_A . dos|`.
    pub(super) dot_a: f64,
    /// The legs' mean direction (root to far end) dotted with `dos`.
    pub(super) legs_along: f64,
    /// The legs' mean length over `|B - E|`.
    pub(super) legs_length: f64,
    /// Mirror classes found by the walk (2 when the pairs were found by
    /// geometry, [`super::pairs`]).
    pub(super) pairs: usize,
    /// The axis arcs, from the head.
    pub(super) axis_arcs: Vec<usize>,
}

/// An axis node with a pair of limbs: the node, the two arcs, and the arc
/// that continues the axis when a class of three was split.
type PairAt = (usize, [usize; 2], Option<usize>);

/// The far end of a limb's arc hanging from the axis node `node`: the end
/// that is not `node`, else (two saddles of a contracted chain, see
/// [`crate::embed::symmetry::SymmetryOptions::axis_merge`]) the end off the
/// axis.
pub(super) fn limb_far(input: &MorphologyInput<'_>, node: usize, arc: usize) -> usize {
    let a = &input.simplified.arcs[arc];
    let axis = &input.embedded.symmetry.axis_nodes;
    if a.from == node || (a.to != node && axis.contains(&a.from)) {
        a.to
    } else {
        a.from
    }
}

/// The joint on a limb's arc next to the node it hangs from.
fn limb_root(input: &MorphologyInput<'_>, node: usize, arc: usize) -> Option<usize> {
    let e = input.embedded;
    let value = input.simplified.nodes[node].value;
    let level = |j: usize| match e.skeleton.joints()[j].origin {
        JointOrigin::ArcLevel { level, .. } => level,
        _ => f64::NAN,
    };
    (0..e.skeleton.len())
        .filter(|&j| e.joint_arc[j] == Some(arc) && level(j).is_finite())
        .min_by(|&x, &y| {
            (level(x) - value)
                .abs()
                .total_cmp(&(level(y) - value).abs())
                .then(x.cmp(&y))
        })
        .or_else(|| joint_of_node(e, limb_far(input, node, arc)))
}

/// The axis from the head: the embedded symmetry, reversed when the walk
/// started at the other end, or (when the head is on neither end: the walk
/// started at the tail and stopped at a saddle short of the head) when its
/// last node is nearer the head than its first.
pub(super) fn axis_from_head(
    input: &MorphologyInput<'_>,
    sym: &Symmetry,
    head: usize,
) -> (Vec<usize>, Vec<usize>) {
    let mut nodes = sym.axis_nodes.clone();
    let mut arcs = sym.axis_arcs.clone();
    let pos = |n: usize| input.position(n);
    let reverse = match (nodes.first(), nodes.last()) {
        (Some(&f), Some(&l)) if f != head && l == head => true,
        (Some(&f), Some(&l)) if f != head && l != head => {
            vec3::dist(pos(l), pos(head)) < vec3::dist(pos(f), pos(head))
        }
        _ => false,
    };
    if reverse {
        nodes.reverse();
        arcs.reverse();
    }
    (nodes, arcs)
}

/// A rotational class of three arcs at node `n` (two legs and a tail of
/// like weights): the odd one is the arc whose far end is nearest the
/// bisecting plane of the other two (relative to their distance). Returns
/// the pair and the odd arc.
fn split_three(input: &MorphologyInput<'_>, n: usize, arcs: &[usize]) -> ([usize; 2], usize) {
    let s = input.simplified;
    let far = |k: usize| {
        let a = &s.arcs[arcs[k]];
        input.position(if a.from == n { a.to } else { a.from })
    };
    let off_plane = |o: usize| {
        let (i, j) = match o {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        };
        let across = vec3::sub(far(i), far(j));
        let len = vec3::norm(across).max(f64::MIN_POSITIVE);
        let mid = vec3::scale(vec3::add(far(i), far(j)), 0.5);
        vec3::dot(vec3::sub(far(o), mid), across).abs() / (len * len)
    };
    let odd = (0..3)
        .min_by(|&x, &y| off_plane(x).total_cmp(&off_plane(y)).then(x.cmp(&y)))
        .unwrap_or(0);
    let pair: Vec<usize> = (0..3).filter(|&k| k != odd).map(|k| arcs[k]).collect();
    ([pair[0], pair[1]], arcs[odd])
}

/// The axis nodes (in order from the head) with a pair of limbs: a mirror
/// class of two, or a rotational class of three split by [`split_three`].
fn limb_pairs(input: &MorphologyInput<'_>, sym: &Symmetry, nodes: &[usize]) -> Vec<PairAt> {
    let mut with_pair = Vec::new();
    for &n in nodes {
        if let Some(c) = sym.mirror.iter().find(|c| c.node == n && c.arcs.len() == 2) {
            with_pair.push((n, [c.arcs[0], c.arcs[1]], None));
        } else if let Some(c) = sym
            .rotational
            .iter()
            .find(|c| c.node == n && c.arcs.len() == 3)
        {
            let (pair, odd) = split_three(input, n, &c.arcs);
            with_pair.push((n, pair, Some(odd)));
        }
    }
    with_pair
}

/// Where the walk found fewer than two pairs, its rotational classes are
/// a face's or a helmet's details, not an octopus's arms (any two of which
/// would pair by geometry), when the limbs paired by geometry are this many
/// times longer than the longest class's shortest arm (mech_george from its
/// head: a class of five, 0.11 long, under arms 4 times that).
const ORNAMENTS: f64 = 4.0;

/// The longest of the rotational classes' shortest arms (from the class's
/// node to the far end of the arm's arc); `None` without a class.
fn turned_size(input: &MorphologyInput<'_>, sym: &Symmetry) -> Option<f64> {
    sym.rotational
        .iter()
        .map(|c| {
            c.arcs
                .iter()
                .map(|&k| limb_len(input, c.node, k))
                .fold(f64::INFINITY, f64::min)
        })
        .reduce(f64::max)
}

/// Whether a frame paired by geometry of size `paired` ([`frame_size`])
/// may stand where the walk's rotational classes have arms of
/// `turned` ([`turned_size`]): always without a class, else only when it
/// is more than [`ORNAMENTS`] times longer.
fn limbs_beyond_turns(paired: Option<f64>, turned: Option<f64>) -> bool {
    match turned {
        None => true,
        Some(t) => paired.is_some_and(|s| s > ORNAMENTS * t),
    }
}

/// The size of the frame [`legs_and_arms`] picks in `with_pair`: the
/// shorter limb of its shorter pair. `None` with fewer than two pairs.
fn frame_size(input: &MorphologyInput<'_>, with_pair: &[PairAt]) -> Option<f64> {
    let (i, j) = legs_and_arms(input, with_pair)?;
    Some(pair_size(input, &with_pair[i]).min(pair_size(input, &with_pair[j])))
}

/// The shorter of a pair's two limbs.
fn pair_size(input: &MorphologyInput<'_>, x: &PairAt) -> f64 {
    limb_len(input, x.0, x.1[0]).min(limb_len(input, x.0, x.1[1]))
}

/// A limb's length: from `node` to the far end of its arc `arc`.
fn limb_len(input: &MorphologyInput<'_>, node: usize, arc: usize) -> f64 {
    let m = limb_far(input, node, arc);
    vec3::dist(input.position(node), input.position(m))
}

/// The indices in `with_pair` of E and B: the two pairs of longest limbs
/// (the shorter of each pair, from the node to the far end of the limb's
/// arc), E the nearer the head. `None` with fewer than two pairs.
fn legs_and_arms(input: &MorphologyInput<'_>, with_pair: &[PairAt]) -> Option<(usize, usize)> {
    let size = |x: &PairAt| pair_size(input, x);
    let mut by_size: Vec<usize> = (0..with_pair.len()).collect();
    by_size.sort_by(|&x, &y| {
        size(&with_pair[y])
            .total_cmp(&size(&with_pair[x]))
            .then(x.cmp(&y))
    });
    if by_size.len() < 2 {
        return None;
    }
    Some((by_size[0].min(by_size[1]), by_size[0].max(by_size[1])))
}

/// The node beyond B on the axis: the odd arc's far end when B's class of
/// three was split, else the axis's last node when B is not last.
fn tail_of(
    input: &MorphologyInput<'_>,
    nodes: &[usize],
    nb: usize,
    odd: Option<usize>,
) -> Option<usize> {
    match odd {
        Some(k) => {
            let arc = &input.simplified.arcs[k];
            Some(if arc.from == nb { arc.to } else { arc.from })
        }
        None => nodes
            .last()
            .copied()
            .filter(|&t| t != nb && nodes.iter().position(|&x| x == nb) < Some(nodes.len() - 1)),
    }
}

/// The pelvis, shoulders, limb roots and tail, read along the axis from
/// `head`, with the class's measures; `None` without two pairs of limbs.
pub(super) fn frame(input: &MorphologyInput<'_>, head: usize) -> Option<Frame> {
    let e = input.embedded;
    let sym = &e.symmetry;
    let (mut nodes, mut axis_arcs) = axis_from_head(input, sym, head);
    let mut with_pair = limb_pairs(input, sym, &nodes);
    let mut pairs = sym.mirror.len();
    if with_pair.len() < 2 {
        let g = super::pairs::pairs_by_geometry(input, head)?;
        if !limbs_beyond_turns(frame_size(input, &g.2), turned_size(input, sym)) {
            return None;
        }
        (nodes, axis_arcs, with_pair) = g;
        pairs = 2;
    }
    let (i_e, i_b) = legs_and_arms(input, &with_pair)?;
    let (nb, cb, odd) = with_pair[i_b];
    let (ne, ce, _) = with_pair[i_e];
    let b = joint_of_node(e, nb)?;
    let ej = joint_of_node(e, ne)?;
    let p = [
        (limb_root(input, nb, cb[0])?, cb[0]),
        (limb_root(input, nb, cb[1])?, cb[1]),
    ];
    let a = [
        (limb_root(input, ne, ce[0])?, ce[0]),
        (limb_root(input, ne, ce[1])?, ce[1]),
    ];
    let tail = tail_of(input, &nodes, nb, odd);
    let at = |j: usize| e.skeleton.joints()[j].position;
    let dos = unit(vec3::sub(at(b), at(ej)));
    let normal = |o: usize, x: usize, y: usize| {
        unit(vec3::cross(
            vec3::sub(at(x), at(o)),
            vec3::sub(at(y), at(o)),
        ))
    };
    let (legs_along, legs_length) = legs_cue(input, nb, p, at(b), at(ej));
    let dot_p = vec3::dot(normal(b, p[0].0, p[1].0), dos).abs();
    let dot_a = vec3::dot(normal(ej, a[0].0, a[1].0), dos).abs();
    Some(Frame {
        b,
        e: ej,
        nb,
        ne,
        tail,
        p,
        a,
        dot_p,
        dot_a,
        legs_along,
        legs_length,
        pairs,
        axis_arcs,
    })
}

/// The legs' cue for bipeds: their mean direction (root to far end) along
/// the spine `unit(pb - pe)`, and their mean length over the spine's.
fn legs_cue(
    input: &MorphologyInput<'_>,
    nb: usize,
    p: [(usize, usize); 2],
    pb: [f64; 3],
    pe: [f64; 3],
) -> (f64, f64) {
    let at = |j: usize| input.embedded.skeleton.joints()[j].position;
    let dos = unit(vec3::sub(pb, pe));
    let far_at = |k: usize| input.position(limb_far(input, nb, k));
    let (d0, d1) = (
        vec3::sub(far_at(p[0].1), at(p[0].0)),
        vec3::sub(far_at(p[1].1), at(p[1].0)),
    );
    let legs_along = vec3::dot(unit(vec3::add(d0, d1)), dos);
    let spine = vec3::dist(pb, pe);
    let legs_length = if spine > 0.0 {
        0.5 * (vec3::norm(d0) + vec3::norm(d1)) / spine
    } else {
        0.0
    };
    (legs_along, legs_length)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_face_s_turns_give_way_to_limbs_four_times_longer() {
        // No rotational class: the pairs by geometry stand.
        assert!(limbs_beyond_turns(Some(0.1), None));
        assert!(limbs_beyond_turns(None, None));
        // An octopus: its arms pair by geometry as long as its classes.
        assert!(!limbs_beyond_turns(Some(1.0), Some(1.0)));
        assert!(!limbs_beyond_turns(Some(3.9), Some(1.0)));
        assert!(!limbs_beyond_turns(None, Some(0.1)));
        // A helmet's details under arms and legs (mech_george: 0.11 under
        // limbs about 4x longer).
        assert!(limbs_beyond_turns(Some(4.1), Some(1.0)));
    }
}
