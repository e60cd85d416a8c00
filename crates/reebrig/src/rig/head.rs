//! The head decision: after a pass has found its head, whether the rig
//! keeps that pass or runs the pipeline again from another source.
//!
//! Seed 5.1: the symmetry walk starts at the head, so the field's source
//! must be there. With an automatic source and a template, a pass whose
//! head is not its source runs again with the head as source
//! ([`Rerun::WithHeadAsSource`]); a pass that finds no symmetry axis at
//! all probes once from the tip least like the others
//! ([`Rerun::Probe`]). The thickest end may be a hand or a foot (a biped's
//! source on a hand pairs no arms): a pass from the head that does not
//! classify is retried once from that tip ([`alternative_head`]). A head
//! barely thicker than another end is a guess ([`GUESSED_HEAD`]): its
//! rerun is kept only when it classifies.
//!
//! [`decide`] computes the decision as data; the rigger's pass sequence
//! ([`super::Rigger`]) matches it in one place, at most four passes.

use super::Source;
use super::base::Base;
use super::front::Front;
use super::shape::Shape;
use crate::morphology::{HeadReport, unpaired_tip};

/// Below this head confidence (the thickest end of the axis less than
/// about 10 % thicker than the next, `1 - second / first`), the head is a
/// guess: a rerun from it that does not classify is not kept, and the first
/// pass stays. The thickness is three contour lengths, and such near-ties
/// fall either way between the direct and the proxy path
/// (libigl_octopus_low_surface: 0.021 directly, 0.054 through the proxy,
/// with another arm on top); the lowest confidence of a kept rerun on the
/// shared meshes is 0.134 (o3dgc_octopus).
pub(crate) const GUESSED_HEAD: f64 = 0.1;

/// Which pass a decision is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum PassKind {
    /// The first pass, from the user's source or the automatic one.
    First,
    /// A probe from a tip guessed on the axis, after a first pass that
    /// found no axis.
    Probe,
    /// A pass from a head found by an earlier pass: its head is its
    /// source, nothing more is decided.
    FromHead,
}

/// What to do once a pass knows its head.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Rerun {
    /// Keep this pass.
    Keep,
    /// Keep this pass (its head is its source); when it does not classify,
    /// retry once from [`alternative_head`].
    KeepOrRetry,
    /// Run again with this head as source; keep the rerun when it
    /// classifies, else retry from [`alternative_head`], else keep the
    /// rerun unless the head is a guess ([`GUESSED_HEAD`]), else this pass.
    WithHeadAsSource(HeadReport),
    /// No symmetry axis: probe from this tip (a simplified node) and keep
    /// the probe unless it finds no axis either.
    Probe(usize),
    /// A probe that found no axis either: drop it, the first pass stays.
    Drop,
}

/// The decision for a pass of `kind` with `head`; `auto` when the source
/// was chosen automatically and a template may apply (the only case the
/// head moves the source).
pub(crate) fn decide(kind: PassKind, auto: bool, head: &HeadReport, shape: &Shape) -> Rerun {
    let elsewhere = head.how == "auto" && head.node != shape.source_simple;
    match kind {
        PassKind::FromHead => Rerun::Keep,
        _ if !auto => Rerun::Keep,
        _ if elsewhere => Rerun::WithHeadAsSource(head.clone()),
        PassKind::Probe if head.how == "none" => Rerun::Drop,
        PassKind::Probe => Rerun::Keep,
        PassKind::First if head.how == "auto" => Rerun::KeepOrRetry,
        PassKind::First if head.how == "none" => probe_tip(shape).map_or(Rerun::Keep, Rerun::Probe),
        PassKind::First => Rerun::Keep,
    }
}

/// The tip to probe from when there is no axis: the one least like the
/// others ([`unpaired_tip`]), other than the source.
fn probe_tip(shape: &Shape) -> Option<usize> {
    let skip = shape.tips.iter().position(|&n| n == shape.source_simple);
    unpaired_tip(&shape.tip_positions, shape.com, skip).map(|k| shape.tips[k])
}

/// Another head on the tips of `shape`, for when the rerun from `head`
/// does not classify: the tip least like the others other than `head`'s
/// and the source, with confidence 0. `None` when there is none.
pub(crate) fn alternative_head(head: &HeadReport, shape: &Shape) -> Option<HeadReport> {
    let skip = shape.tips.iter().position(|&n| n == head.node);
    let k = unpaired_tip(&shape.tip_positions, shape.com, skip)
        .filter(|&k| shape.tips[k] != shape.source_simple)?;
    Some(HeadReport {
        node: shape.tips[k],
        position: shape.tip_positions[k],
        confidence: 0.0,
        ..head.clone()
    })
}

/// The source of a pass from simplified node `node` of an earlier pass: on
/// the proxy path the graph's vertices are the proxy's, so the point
/// (snapped again by the next pass); else the vertex as read.
pub(crate) fn source_at(base: &Base, front: &Front, shape: &Shape, node: usize) -> Source {
    let v = front.graph.nodes[shape.simplified.nodes[node].members[0]].vertex;
    if base.proxy.is_some() {
        Source::Point(base.mesh().position(v))
    } else {
        Source::Vertex(base.conditioned.original_vertex[v.idx()])
    }
}
