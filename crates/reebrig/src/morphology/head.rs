//! Finding the head (seed 5.1 walks the symmetry axis from it): from the
//! simplified graph and the embedding's symmetry options, the ends of the
//! symmetry axis and the thicker of them.
//!
//! The symmetry walk ([`crate::embed::symmetry`]) is tried from every tip of
//! the simplified graph; the walks that find the most mirror pairs (then
//! the longest axis) give the ends of the symmetry axis: their root and,
//! when it is a tip, their last axis node; when the walk stops at a saddle
//! (a neck and a chest bump leave it as two single branches), the unpaired
//! tips hanging from that saddle that are at least half as long as the
//! longest paired limb (short bumps leave the body where it is thick, so
//! their contours would win), unless two of them are as long as each other
//! (within a quarter: a pair of legs the weights did not pair, as the
//! source's own leg weighs most of the field). Between two ends (head and
//! tail), the head is the thicker: the mean contour length at 25, 50 and
//! 75 % of the tip's arc (measured on the shared quadrupeds: a tail is a
//! thin tube, a head is not). Confidence: `1 - thin / thick` (0: no idea);
//! 0.5 when only one end is a tip (nothing to compare).
//!
//! [`unpaired_tip`] guesses a tip on the axis from positions alone, for
//! the retry pass of [`crate::rig::rig`].

use super::{HeadCandidate, HeadChoice, HeadReport, MorphologyInput, MorphologyOptions};
use crate::embed::symmetry::{Symmetry, SymmetryOptions, detect_symmetry};
use crate::mesh::vec3;

/// One walk of the symmetry from a tip: its score and the far ends it
/// offers as ends of the axis.
struct Walk {
    /// (mirror pairs, axis nodes): the larger the better.
    score: (usize, usize),
    /// Far ends of the axis with the arc that reaches each: (node, arc).
    far: Vec<(usize, usize)>,
}

/// The tips that may root a walk: a head or a tail is a branch of the
/// body, so a bump a tenth as heavy as the heaviest tip's branch is none
/// (from a bump by its tail, tosca's dog's walk takes the bump for the head).
fn walk_roots(input: &MorphologyInput<'_>, deg: &[usize], w: &[f64]) -> Vec<usize> {
    let s = input.simplified;
    let mut tips: Vec<usize> = (0..s.nodes.len()).filter(|&n| deg[n] == 1).collect();
    let tip_weight = |n: usize| input.tip_arc(n).map_or(0.0, |a| w[a]);
    let heaviest = tips.iter().map(|&n| tip_weight(n)).fold(0.0, f64::max);
    tips.retain(|&n| tip_weight(n) >= 0.1 * heaviest);
    tips
}

/// The symmetry walked from each tip. As the embedding's walks from other
/// leaves, without ornaments; ornaments from the source only where no walk
/// without them finds a pair (a head with a bump at the neck, as the
/// probe's source; from a foot they would pass the other leg over).
fn walks(input: &MorphologyInput<'_>, tips: &[usize], w: &[f64]) -> Vec<Symmetry> {
    let s = input.simplified;
    let pairs: Vec<(usize, usize)> = s.arcs.iter().map(|a| (a.from, a.to)).collect();
    let others = SymmetryOptions {
        ornament: 0.0,
        ..input.symmetry.clone()
    };
    let plain: Vec<Symmetry> = tips
        .iter()
        .map(|&n| detect_symmetry(s.nodes.len(), &pairs, w, n, &others))
        .collect();
    let none_found = plain.iter().all(|sym| sym.mirror.is_empty());
    tips.iter()
        .zip(plain)
        .map(|(&n, plain)| {
            if none_found && n == input.source {
                detect_symmetry(s.nodes.len(), &pairs, w, n, input.symmetry)
            } else {
                plain
            }
        })
        .collect()
}

/// The far end of the walk from tip `n` when it is a tip, with the axis
/// arc that reaches it; where the walk stops at a saddle, the tips of
/// [`saddle_tips`].
fn far_ends(
    input: &MorphologyInput<'_>,
    deg: &[usize],
    w: &[f64],
    n: usize,
    sym: &Symmetry,
) -> Vec<(usize, usize)> {
    let (Some(&m), Some(&axis_arc)) = (sym.axis_nodes.last(), sym.axis_arcs.last()) else {
        return Vec::new();
    };
    if m == n {
        Vec::new()
    } else if deg[m] == 1 {
        vec![(m, axis_arc)]
    } else {
        saddle_tips(input, deg, w, m, axis_arc, sym)
    }
}

/// Where the walk stops at saddle `m` (a neck and a chest bump leave as two
/// singles; a biped's pelvis): the unpaired tips hanging from it that are
/// at least half as long as the longest paired limb (and a quarter of its
/// weight: a tip that is far in space but barely rises in the field is a
/// flap); short bumps leave the body where it is thick and are not heads.
/// Two such tips as long as each other (within a quarter) are a pair of
/// legs the weights did not pair (the source's own leg weighs most of the
/// field: magicarticulate_pig's hind feet, 0.53 and 0.08), not a head or a
/// tail, which is alone at its end.
fn saddle_tips(
    input: &MorphologyInput<'_>,
    deg: &[usize],
    w: &[f64],
    m: usize,
    axis_arc: usize,
    sym: &Symmetry,
) -> Vec<(usize, usize)> {
    let s = input.simplified;
    let reach = |node: usize, arc: usize| {
        let a = &s.arcs[arc];
        let o = if a.from == node { a.to } else { a.from };
        (o, vec3::dist(input.position(node), input.position(o)))
    };
    let limb = sym
        .mirror
        .iter()
        .flat_map(|c| c.arcs.iter().map(|&a| reach(c.node, a).1))
        .fold(0.0, f64::max);
    let limb_weight = sym
        .mirror
        .iter()
        .flat_map(|c| c.arcs.iter().map(|&a| w[a]))
        .fold(0.0, f64::max);
    let paired: Vec<usize> = sym
        .mirror
        .iter()
        .chain(&sym.rotational)
        .flat_map(|c| c.arcs.iter().copied())
        .collect();
    let mut tips_here: Vec<(usize, usize, f64)> = Vec::new();
    for (k, a) in s.arcs.iter().enumerate() {
        if (a.from == m || a.to == m) && k != axis_arc && !paired.contains(&k) {
            let (o, len) = reach(m, k);
            if deg[o] == 1 && len >= 0.5 * limb && w[k] >= 0.25 * limb_weight {
                tips_here.push((o, k, len));
            }
        }
    }
    let alike = |x: &(usize, usize, f64)| {
        tips_here
            .iter()
            .any(|y| y.1 != x.1 && (x.2 - y.2).abs() <= 0.25 * x.2.max(y.2))
    };
    tips_here
        .iter()
        .filter(|x| !alike(x))
        .map(|&(o, k, _)| (o, k))
        .collect()
}

/// Both ends of the axes of the best-scoring walks, each once, sorted:
/// (node, arc); and the best walk's mirror pairs.
fn best_ends(
    input: &MorphologyInput<'_>,
    tips: &[usize],
    walks: &[Walk],
) -> (Vec<(usize, usize)>, usize) {
    let mut best = (0usize, 0usize);
    let mut ends = Vec::new();
    for (&n, walk) in tips.iter().zip(walks) {
        if walk.score > best {
            best = walk.score;
            ends.clear();
        }
        if walk.score == best {
            let root = input.tip_arc(n).map(|a| (n, a));
            for m in root.into_iter().chain(walk.far.iter().copied()) {
                if !ends.iter().any(|e: &(usize, usize)| e.0 == m.0) {
                    ends.push(m);
                }
            }
        }
    }
    ends.sort_unstable();
    (ends, best.0)
}

/// The symmetry from each tip, scored by (mirror pairs, axis length): the
/// ends of the best axes, as (node, arc), and the best walk's mirror pairs.
fn best_axes(input: &MorphologyInput<'_>) -> (Vec<(usize, usize)>, usize) {
    let s = input.simplified;
    let deg = s.degrees();
    let w: Vec<f64> = s.arcs.iter().map(|a| a.weight).collect();
    let tips = walk_roots(input, &deg, &w);
    let scored: Vec<Walk> = tips
        .iter()
        .zip(walks(input, &tips, &w))
        .map(|(&n, sym)| Walk {
            far: far_ends(input, &deg, &w, n, &sym),
            score: (sym.mirror.len(), sym.axis_nodes.len()),
        })
        .collect();
    best_ends(input, &tips, &scored)
}

/// The tips from which the graph, read as a tree, has two pairs of limbs
/// by geometry ([`super::pairs::pairs_by_geometry`]): from the head, and
/// from a tail, the arms and the legs pair; from a foot or a hand the
/// other limbs mostly do not (their far ends are at unlike distances from
/// it). None on a shape with rotational symmetry (any two of an octopus's
/// arms pair).
fn framed_tips(input: &MorphologyInput<'_>) -> Vec<usize> {
    if !input.embedded.symmetry.rotational.is_empty() {
        return Vec::new();
    }
    let s = input.simplified;
    let deg = s.degrees();
    let w: Vec<f64> = s.arcs.iter().map(|a| a.weight).collect();
    walk_roots(input, &deg, &w)
        .into_iter()
        .filter(|&n| super::pairs::pairs_by_geometry(input, n).is_some())
        .collect()
}

/// The ends to choose the head from: the walks' `ends`; where the walks
/// pair nothing (the walk pairs subtrees of exactly equal shape and
/// weights; clothes, armour and loops in the torso make the two arms
/// differ), the [`framed_tips`].
fn with_frames(input: &MorphologyInput<'_>, ends: Vec<(usize, usize)>) -> Vec<(usize, usize)> {
    if !ends.is_empty() {
        return ends;
    }
    framed_tips(input)
        .into_iter()
        .filter_map(|n| input.tip_arc(n).map(|a| (n, a)))
        .collect()
}

/// The thickest of the tips from which the limbs pair by geometry
/// ([`find_head_or_framed`]), other than `skip` and the source: its
/// simplified node, position and confidence (`1 - second / first` of the
/// two thickest, as [`find_head`]; 0.5 when it is the only one). The
/// retry when the pass from the head found first does not classify (a
/// walk that pairs a hand with a foot ends on a boot).
pub fn framed_head(input: &MorphologyInput<'_>, skip: &[usize]) -> Option<(usize, [f64; 3], f64)> {
    let mut c: Vec<HeadCandidate> = framed_tips(input)
        .into_iter()
        .filter(|&n| !skip.contains(&n) && n != input.source)
        .map(|n| candidate(input, n, None))
        .collect();
    c.sort_by(|a, b| {
        b.thickness
            .total_cmp(&a.thickness)
            .then(a.node.cmp(&b.node))
    });
    let first = c.first()?;
    Some((first.node, input.position(first.node), confidence(&c)))
}

/// How sure the thickest of `sorted` (thickest first) is the head:
/// `1 - second / first` of the two thickest (0: no idea); 0.5 when there
/// is only one, so nothing was compared (tosca's dog's walk from its tail
/// stops at the chest); 0 when the thickest has no thickness.
fn confidence(sorted: &[HeadCandidate]) -> f64 {
    match sorted {
        [] => 0.0,
        [_] => 0.5,
        [first, second, ..] if first.thickness > 0.0 => 1.0 - second.thickness / first.thickness,
        _ => 0.0,
    }
}

/// Tip `n` as a candidate head: the mean contour length at 25, 50 and 75 %
/// of its arc (`arc`, else the arc at the tip) from the tip.
fn candidate(input: &MorphologyInput<'_>, n: usize, arc: Option<usize>) -> HeadCandidate {
    let s = input.simplified;
    let Some(arc) = arc.or_else(|| input.tip_arc(n)) else {
        return HeadCandidate {
            node: n,
            thickness: 0.0,
            branch: 0.0,
        };
    };
    let (lo, hi) = input.span(arc);
    let from_tip = |t: f64| {
        if s.arcs[arc].from == n {
            lo + t * (hi - lo)
        } else {
            hi - t * (hi - lo)
        }
    };
    let lens: Vec<f64> = [0.25, 0.5, 0.75]
        .iter()
        .filter_map(|&t| input.contour_on(arc, from_tip(t)).map(|c| c.1))
        .collect();
    HeadCandidate {
        node: n,
        thickness: if lens.is_empty() {
            0.0
        } else {
            lens.iter().sum::<f64>() / lens.len() as f64
        },
        branch: s.arcs[arc].weight,
    }
}

/// Finds the head among the ends of the symmetry axis (see the module doc).
pub fn find_head(input: &MorphologyInput<'_>, opts: &MorphologyOptions) -> HeadReport {
    head_from(input, opts, false)
}

/// [`find_head`], and where no walk pairs anything, a head among the tips
/// from which the limbs pair by geometry (`with_frames`). The rig
/// asks it of a probe, the pass from a tip guessed on the axis after a
/// first pass that found none: the first pass's walks start from a field
/// whose source may be on a foot, and a probe's walk that pairs limbs is
/// the stronger evidence (tosca_horse0's probe pairs three).
pub fn find_head_or_framed(input: &MorphologyInput<'_>, opts: &MorphologyOptions) -> HeadReport {
    head_from(input, opts, true)
}

/// [`find_head`], or with `framed` [`find_head_or_framed`].
fn head_from(input: &MorphologyInput<'_>, opts: &MorphologyOptions, framed: bool) -> HeadReport {
    let (ends, mirror_pairs) = best_axes(input);
    let source = input.source;
    if opts.head == HeadChoice::Source {
        return HeadReport {
            node: source,
            position: input.position(source),
            how: "user",
            confidence: 1.0,
            candidates: vec![candidate(input, source, None)],
            mirror_pairs,
        };
    }
    // A walk that pairs nothing has no axis: its ends are no candidates.
    let walked = if mirror_pairs == 0 { Vec::new() } else { ends };
    let ends = if framed {
        with_frames(input, walked)
    } else {
        walked
    };
    if ends.is_empty() {
        return HeadReport {
            node: source,
            position: input.position(source),
            how: "none",
            confidence: 0.0,
            candidates: Vec::new(),
            mirror_pairs,
        };
    }
    let mut candidates: Vec<HeadCandidate> = ends
        .into_iter()
        .map(|(n, a)| candidate(input, n, Some(a)))
        .collect();
    // Thickest first; ties: the source, then the smaller node.
    candidates.sort_by(|a, b| {
        b.thickness
            .total_cmp(&a.thickness)
            .then((b.node == source).cmp(&(a.node == source)))
            .then(a.node.cmp(&b.node))
    });
    let node = candidates[0].node;
    HeadReport {
        node,
        position: input.position(node),
        how: "auto",
        confidence: confidence(&candidates),
        candidates,
        mirror_pairs,
    }
}

/// A guess of a tip on the symmetry axis when no walk found one (the field's
/// source on a limb makes the graph lopsided): mirror twins lie at equal
/// distances from the centre of mass, the head and the tail have no such
/// partner. Returns the index in `tips` of the tip whose relative distance
/// to its nearest partner is the largest, skipping `skip`.
///
/// ```
/// use reebrig::morphology::unpaired_tip;
/// // Two hands and two feet in mirror pairs, the head alone.
/// let tips = [[1.0, 0.5, 0.0], [-1.0, 0.5, 0.0], [0.3, -1.0, 0.0], [-0.3, -1.0, 0.0], [0.0, 1.3, 0.0]];
/// assert_eq!(unpaired_tip(&tips, [0.0; 3], None), Some(4));
/// ```
pub fn unpaired_tip(tips: &[[f64; 3]], centre: [f64; 3], skip: Option<usize>) -> Option<usize> {
    let d: Vec<f64> = tips.iter().map(|&t| vec3::dist(t, centre)).collect();
    let alone = |i: usize| {
        (0..tips.len())
            .filter(|&j| j != i)
            .map(|j| (d[i] - d[j]).abs() / d[i].max(d[j]).max(f64::MIN_POSITIVE))
            .fold(f64::INFINITY, f64::min)
    };
    (0..tips.len())
        .filter(|&i| Some(i) != skip)
        .max_by(|&x, &y| alone(x).total_cmp(&alone(y)).then(y.cmp(&x)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn confidence_compares_the_two_thickest() {
        let c = |thickness: f64| HeadCandidate {
            node: 0,
            thickness,
            branch: 1.0,
        };
        assert_eq!(confidence(&[]), 0.0);
        assert_eq!(confidence(&[c(2.0)]), 0.5);
        assert!((confidence(&[c(4.0), c(1.0), c(0.5)]) - 0.75).abs() < 1e-12);
        assert_eq!(confidence(&[c(3.0), c(3.0)]), 0.0);
        assert_eq!(confidence(&[c(0.0), c(0.0)]), 0.0);
    }

    #[test]
    fn unpaired_tip_skips_the_source_and_finds_the_odd_one() {
        // A quadruped's tips: two pairs of feet, the head and the tail.
        let tips = [
            [1.0, -1.0, 0.3],
            [1.0, -1.0, -0.3],
            [-1.0, -1.0, 0.3],
            [-1.0, -1.0, -0.3],
            [2.0, 0.5, 0.0],
            [-1.2, 0.2, 0.0],
        ];
        let first = unpaired_tip(&tips, [0.0; 3], None).unwrap();
        assert!(first >= 4, "{first}");
        let second = unpaired_tip(&tips, [0.0; 3], Some(first)).unwrap();
        assert!(second >= 4 && second != first);
    }
}
