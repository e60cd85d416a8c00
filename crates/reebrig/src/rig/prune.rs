//! Accessories never make branches: the tip branches of the simplified
//! graph that are small against the body are given back to the body.
//!
//! A feature point is a local maximum of the geodesic distance from the
//! source; on game assets most of them sit on things that carry no
//! articulation: a hat's brim, a strap's end, an armour plate, the spikes
//! of a back, an eye or a buckle welded into the proxy. Two rules, from the
//! geometry only, take their feature point away (automatic alpha then
//! removes the branch: its vertices join the arc it hung from and move
//! with that bone, rigidly, as the body around it):
//! - small: a tip branch whose length (the curve of its contour centroids
//!   from just above its junction to its tip vertex) is below
//!   [`super::RigOptions::accessory_length`] of the mesh's bounding-box diagonal
//!   (default 0.003: on the 41 artist-rigged characters most junk branches
//!   are 0.001-0.01 long, a rat's legs 0.02-0.026; 0.01 and 0.008 already
//!   cost a tip of tosca_horse0 and its head; 0.005 takes the bones
//!   inside from 88.9 to 87.3 % (the thin bat, snake and spider lose real
//!   tips), 0.003 to 88.1 % for nearly the same joint counts);
//! - fan: at one junction, beyond the [`MAX_TIPS`] longest tip branches,
//!   those shorter than [`FAN_SHARE`] of the longest there and than
//!   [`FAN_LIMIT`] of the diagonal, when at least [`MIN_FAN_SHORT`] tips
//!   there are that short (a stegosaurus's row of plates beside its legs;
//!   a hand keeps its five fingers, an octopus its mantle top among its
//!   arms).
//!
//! The longest tip branch is never removed, nor the source's, so that a
//! skeleton keeps its main axis, nor the longest at a junction whose only
//! other arc is the limb it ends (toes at a foot: the leg stays); the
//! rules run again on the graph without the removed branches until
//! nothing changes (at most [`MAX_ROUNDS`] rounds, each one
//! simplification).

use super::front::Front;
use super::shape::chain_contour;
use crate::mesh::{ManifoldMesh, vec3};
use crate::simplify::Simplified;
use std::collections::HashMap;

/// Rounds of pruning at most (each one re-simplifies the graph).
pub(crate) const MAX_ROUNDS: usize = 4;

/// Levels (fractions of an arc's span) at which a tip branch's centroid
/// curve is sampled, from the junction to the tip.
const BRANCH_LEVELS: [f64; 6] = [0.02, 0.2, 0.4, 0.6, 0.8, 0.98];

/// Tip branches kept at one junction at most, unless as long as the main
/// ones: a joint with more than five children is a fan (a hand has five).
const MAX_TIPS: usize = 5;

/// A tip branch beyond [`MAX_TIPS`] at its junction is dropped when it is
/// shorter than this fraction of the longest one there.
const FAN_SHARE: f64 = 0.5;

/// A fan is several small things: a junction with fewer tip branches
/// shorter than [`FAN_SHARE`] of its longest keeps them all (an octopus's
/// mantle top among its arms is one).
const MIN_FAN_SHORT: usize = 2;

/// A fan's branches are small things: a tip branch longer than this
/// fraction of the bounding-box diagonal is a limb and never dropped as
/// part of a fan, however many limbs meet there (without it the spider of
/// the artist-rigged set is called a biped).
const FAN_LIMIT: f64 = 0.05;

/// The original graph nodes (Reeb graph node ids) of the tips of `s` whose
/// branch is an accessory (see the module doc): shorter than `ratio` of the
/// mesh's diagonal, or crowding a fan; the branch holding the source's
/// node `source` (a Reeb graph id) is never one.
pub(crate) fn accessory_tips(
    mesh: &ManifoldMesh,
    front: &Front,
    s: &Simplified,
    source: usize,
    ratio: f64,
) -> Vec<usize> {
    if ratio <= 0.0 {
        return Vec::new();
    }
    let degrees = s.degrees();
    // (tip's Reeb node, junction, branch length) of every tip branch.
    let mut branches: Vec<(usize, usize, f64)> = Vec::new();
    for (ai, a) in s.arcs.iter().enumerate() {
        let (tip, junction) = if degrees[a.to] == 1 && degrees[a.from] >= 3 {
            (a.to, a.from)
        } else if degrees[a.from] == 1 && degrees[a.to] >= 3 {
            (a.from, a.to)
        } else {
            continue;
        };
        let tip_node = s.nodes[tip].members[0];
        if s.nodes[tip].members.contains(&source) {
            continue;
        }
        let Some(length) = branch_length(mesh, front, s, ai, tip_node) else {
            continue;
        };
        branches.push((tip_node, junction, length));
    }
    // Longest first (ties by node id: deterministic).
    branches.sort_by(|x, y| y.2.total_cmp(&x.2).then(x.0.cmp(&y.0)));
    let limit = ratio * mesh.diagonal();
    let fan_limit = FAN_LIMIT * mesh.diagonal();
    let mut tips_at: HashMap<usize, usize> = HashMap::new();
    for b in &branches {
        *tips_at.entry(b.1).or_insert(0) += 1;
    }
    // The junction's longest tip branch (the first seen, longest first) and
    // how many of its tips are shorter than FAN_SHARE of it.
    let mut longest_at: HashMap<usize, f64> = HashMap::new();
    let mut short_at: HashMap<usize, usize> = HashMap::new();
    for &(_, junction, length) in &branches {
        let longest = *longest_at.entry(junction).or_insert(length);
        if length < FAN_SHARE * longest {
            *short_at.entry(junction).or_insert(0) += 1;
        }
    }
    let mut kept_at: HashMap<usize, (usize, f64)> = HashMap::new();
    let mut drop = Vec::new();
    for (i, &(tip, junction, length)) in branches.iter().enumerate() {
        let (count, longest) = kept_at.entry(junction).or_insert((0, length));
        let fan = *count >= MAX_TIPS
            && length < FAN_SHARE * *longest
            && length < fan_limit
            && short_at.get(&junction).copied().unwrap_or(0) >= MIN_FAN_SHORT;
        // The end of a limb (one other arc: the limb itself, as toes at a
        // foot) keeps its longest tip, or the whole limb would go.
        let limb_end = degrees[junction] - tips_at[&junction] <= 1 && *count == 0;
        if i > 0 && !limb_end && (length < limit || fan) {
            drop.push(tip);
        } else {
            *count += 1;
        }
    }
    drop
}

/// The length of tip branch `ai`: its centroid curve from the junction
/// to the tip vertex. `None` when a contour is missing.
fn branch_length(
    mesh: &ManifoldMesh,
    front: &Front,
    s: &Simplified,
    ai: usize,
    tip_node: usize,
) -> Option<f64> {
    let tip_up = s.arcs[ai].to == s.node_of[tip_node]?;
    let mut points = Vec::with_capacity(BRANCH_LEVELS.len() + 1);
    for t in BRANCH_LEVELS {
        let t = if tip_up { t } else { 1.0 - t };
        points.push(chain_contour(mesh, &front.field, &front.graph, &s.arcs[ai].chain, t)?.0);
    }
    points.push(mesh.position(front.graph.nodes[tip_node].vertex));
    Some(points.windows(2).map(|w| vec3::dist(w[0], w[1])).sum())
}
