//! Joint placement (seed 4.1, 4.2, 4.3): from a simplified contour graph and
//! a contour-centroid query to a [`Skeleton`].
//!
//! The geometry enters through one query, the centroid of the contour of an
//! original arc at a level ([`EmbedInput::centroid`]), so this stage can be
//! tested on synthetic graphs and reused with any contour source.
//!
//! ## Method
//! - Extremum (seed 4.1): the centroid of its arc's contour at
//!   `f(v) +- sigma * |f(v) - f(u)|`, into the arc.
//! - Saddle: a joint `N_i` on each incident arc at `f(v) +- epsilon * weight`,
//!   the saddle at the isobarycentre of the `N_i`.
//! - Axis merging (seed 4.2): for a saddle on the symmetry axis, the saddle
//!   and the `N_i` of the axis arcs merge into the axis `N_i` whose contour
//!   has the lower value (into the only one at the end of the axis).
//! - Subdivision (seed 4.3): extra joints at evenly spaced levels along an
//!   arc, each at its contour centroid: by a weight threshold gamma, to a
//!   target number of joints, on named arcs, or automatically: where the
//!   curve of contour centroids bends most (figure 4.13, by
//!   Douglas-Peucker), then bisecting until every bone lies inside the
//!   mesh. Twin arcs get the same joints.
//! - The tree: breadth-first from the root joint (default: the joint of the
//!   symmetry axis nearest the centre of mass), which also breaks the loops
//!   of genus > 0 graphs (the arc that closes a loop loses its last bone).
//!   Joints of other mesh components are left out and counted.
//! - Parallel arcs (beyond the seed: the two sides of a hole, genus > 0)
//!   are taken in geometric order, not in the mesh's vertex order, by the
//!   symmetry walk (which side is the axis), the axis merging and the tree
//!   (which side is cut): the same shape meshed twice (directly, through a
//!   volumetric proxy) forks and cuts alike.
//! - Inside (beyond the seed): a joint the inside test rejects moves along
//!   one of its bones (at most 90 % of the way) to just inside; a tip
//!   first tries the nearest inside point on small rings around itself
//!   (a thin curved limb leaves the straight bone at once).
//!
//! | option | default | effect |
//! |---|---|---|
//! | `sigma` | 0.05 | extremum joints further inside their limb when raised |
//! | `epsilon` | 0.02 | saddle neighbours further from the saddle when raised |
//! | `subdivide` | none | more joints along the limbs |
//! | `merge_axis` | true | fewer, more meaningful joints on the axis |
//! | `pull_inside` | true | joints outside the mesh move inside along a bone |

use super::symmetry::{Symmetry, SymmetryOptions, detect_symmetry_from_best_leaf};
use crate::mesh::vec3;
use crate::simplify::{Graph, Simplified};
use crate::skeleton::{Joint, JointId, JointOrigin, Side, Skeleton, SkeletonError};

/// How to add joints along the arcs.
#[derive(Clone, Debug, PartialEq, Default)]
pub enum Subdivide {
    /// No extra joint.
    #[default]
    None,
    /// Split every arc into pieces of normalized weight at most gamma.
    Gamma(f64),
    /// Add joints to the heaviest arcs until the skeleton has this many.
    Joints(usize),
    /// Split these simplified arcs in two (user choice).
    Arcs(Vec<usize>),
    /// Joints where the chain of contour centroids bends most (seed
    /// figure 4.13), then bisect each bone until it lies inside the mesh
    /// (with [`EmbedInput::inside`]), three rounds at most.
    Auto,
}

/// How to choose the root joint.
#[derive(Clone, Debug, PartialEq, Default)]
pub enum RootChoice {
    /// The joint on the symmetry axis nearest the centre of mass (any joint
    /// when there is no axis).
    #[default]
    Auto,
    /// The joint nearest this point.
    Near([f64; 3]),
}

/// Options of [`embed_skeleton`].
#[derive(Clone, Debug, PartialEq)]
pub struct EmbedOptions {
    /// Extremum offset into its arc, as a fraction of the arc's value span.
    /// Default: 0.05.
    pub sigma: f64,
    /// Saddle-neighbour offset, as a fraction of the arc's value span.
    /// Default: 0.02.
    pub epsilon: f64,
    /// Symmetry detection. Default: [`SymmetryOptions::default`].
    pub symmetry: SymmetryOptions,
    /// Merge the axis nodes as seed 4.2 does. Default: true.
    pub merge_axis: bool,
    /// Extra joints. Default: [`Subdivide::None`].
    pub subdivide: Subdivide,
    /// Root joint. Default: [`RootChoice::Auto`].
    pub root: RootChoice,
    /// Move a joint that lies outside the mesh along one of its bones
    /// until it is inside (needs [`EmbedInput::inside`]). Default:
    /// true.
    pub pull_inside: bool,
}

impl Default for EmbedOptions {
    fn default() -> Self {
        EmbedOptions {
            sigma: 0.05,
            epsilon: 0.02,
            symmetry: SymmetryOptions::default(),
            merge_axis: true,
            subdivide: Subdivide::None,
            root: RootChoice::Auto,
            pull_inside: true,
        }
    }
}

/// What [`embed_skeleton`] needs.
pub struct EmbedInput<'a> {
    /// The original contour graph.
    pub graph: &'a Graph,
    /// Its simplification.
    pub simplified: &'a Simplified,
    /// The original node of the source (where the symmetry walk starts).
    pub source: usize,
    /// Centroid of the contour of an original arc at a level (strictly
    /// inside the arc's value range); `None` when there is none.
    pub centroid: &'a dyn Fn(usize, f64) -> Option<[f64; 3]>,
    /// Position of the vertex of an original node.
    pub node_position: &'a dyn Fn(usize) -> [f64; 3],
    /// Inside test for automatic subdivision (winding number > 0.5).
    pub inside: Option<&'a dyn Fn([f64; 3]) -> bool>,
    /// Centre of mass of the shape (for the default root).
    pub center_of_mass: [f64; 3],
}

/// Why the embedding failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EmbedError {
    /// The simplified graph has no node.
    #[error("the graph is empty: nothing to embed")]
    Empty,
    /// The source node did not survive simplification.
    #[error("the source node {0} is not in the simplified graph; lower alpha")]
    SourceRemoved(usize),
    /// The joints do not form a valid skeleton (a bug).
    #[error("internal error while building the skeleton: {0}; this is a bug, please report it")]
    Internal(#[from] SkeletonError),
}

/// The embedded skeleton.
#[derive(Clone, Debug, PartialEq)]
pub struct Embedded {
    /// The skeleton.
    pub skeleton: Skeleton,
    /// The symmetry of the simplified graph (simplified node and arc ids).
    pub symmetry: Symmetry,
    /// Per joint, the simplified node it stands for, if any.
    pub joint_node: Vec<Option<usize>>,
    /// Per joint, the simplified arc it lies on, if any.
    pub joint_arc: Vec<Option<usize>>,
    /// Joints left out because they belong to another component.
    pub dropped_joints: usize,
    /// Joints moved along a bone to get inside the mesh
    /// ([`EmbedOptions::pull_inside`]).
    pub pulled_inside: usize,
}

/// The inside end of `[out, inn]` after 20 bisections of the segment
/// (`out` outside, `inn` inside): within 1e-6 of its length of the
/// boundary, still inside.
fn to_boundary(
    mut out: [f64; 3],
    mut inn: [f64; 3],
    inside: &dyn Fn([f64; 3]) -> bool,
) -> [f64; 3] {
    for _ in 0..20 {
        let mid = vec3::lerp(out, inn, 0.5);
        if inside(mid) {
            inn = mid;
        } else {
            out = mid;
        }
    }
    inn
}

/// Moves each joint that `inside` rejects along one of its bones to just
/// inside (a tip first around itself, [`near_inside`]; a fork only
/// towards its parent, at most a quarter of the way): towards its parent, else towards each child in joint order, the
/// first of 57 steps over 90 % of the bone that is inside, then
/// 20 bisections between it and the step before, plus 2 % of the bone
/// when that is still inside. A joint with no such point stays. Contour
/// centroids fall outside where a level set is strongly curved (the flat
/// sole of a foot, an ear, a face; on the proxy path, a tip on the proxy's
/// surface just outside the asset's); the bone to a neighbour almost
/// always enters the limb. Top-down, so a child sees its parent's new
/// place. Returns how many joints moved.
fn pull_inside(joints: &mut [Joint], inside: &dyn Fn([f64; 3]) -> bool) -> usize {
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); joints.len()];
    for (j, joint) in joints.iter().enumerate() {
        if let Some(p) = joint.parent {
            children[p.idx()].push(j);
        }
    }
    let symmetric = joints.iter().any(|j| j.twin.is_some());
    let mut moved = 0;
    for j in 0..joints.len() {
        let here = joints[j].position;
        if inside(here) {
            continue;
        }
        // A fork (a saddle, where limbs meet: the morphology reads the
        // pelvis and the shoulders there) moves only towards its parent and
        // at most a quarter of the bone: pulled towards a child it would
        // leave the symmetry plane, and far along the spine it would no
        // longer stand for its saddle.
        // A template's branching joint (its pelvis) is a fork too.
        let fork = (matches!(joints[j].origin, JointOrigin::Node { .. })
            && !children[j].is_empty())
            || children[j].len() >= 2;
        let (steps, towards_children) = if fork { (16, false) } else { (57, true) };
        let neighbours: Vec<[f64; 3]> = joints[j]
            .parent
            .map(|p| joints[p.idx()].position)
            .into_iter()
            .chain(
                children[j]
                    .iter()
                    .filter(|_| towards_children)
                    .map(|&c| joints[c].position),
            )
            .collect();
        // A tip first looks around itself (a thin curved limb, a tusk or a
        // tail, leaves the straight bone to its parent at once and enters
        // it again only far down): the nearest of the rings of
        // `near_inside`, when one is inside.
        let near = match joints[j].parent {
            Some(p) if children[j].is_empty() => {
                near_inside(here, joints[p.idx()].position, inside)
            }
            _ => None,
        };
        let along = near.or_else(|| {
            neighbours.iter().find_map(|&q| {
                let k = (1..=steps).find(|&k| inside(vec3::lerp(here, q, k as f64 / 64.0)))?;
                let inn = to_boundary(
                    vec3::lerp(here, q, (k - 1) as f64 / 64.0),
                    vec3::lerp(here, q, k as f64 / 64.0),
                    inside,
                );
                let deeper = vec3::add(inn, vec3::scale(vec3::sub(q, here), 0.02));
                Some(if inside(deeper) { deeper } else { inn })
            })
        });
        // A joint no bone brings inside (a fork at the centre of a ring,
        // where the contour centroid falls in the hole; a template's knee
        // on the chord of a bent leg) looks around itself as a tip does,
        // within a quarter of the bone to its parent, preferring that
        // direction. A fork on the symmetry
        // plane of a symmetric skeleton, and a root, stay: the nearest
        // inside would be on whichever side a near-tie favours, off the
        // plane (a sitting koala's hips; restricted to the plane, it moved
        // far along the spine on one path and not on the other).
        let on_plane = fork && symmetric && joints[j].side == Side::Center;
        let found = along.or_else(|| match joints[j].parent {
            Some(p) if !children[j].is_empty() && !on_plane => {
                near_inside(here, joints[p.idx()].position, inside)
            }
            _ => None,
        });
        if let Some(p) = found {
            joints[j].position = p;
            moved += 1;
        }
    }
    moved
}

/// The skeleton with its joints outside the mesh moved inside, by the
/// rule of [`EmbedOptions::pull_inside`] (along a bone, or around
/// itself); for joints placed after the embedding, as a template's
/// (a clavicle or a knee on the straight line between two generic
/// joints falls outside a round shoulder or a bent leg). Returns the new
/// skeleton and how many joints moved.
///
/// # Errors
/// Only if the skeleton's own joints were inconsistent (a bug).
pub fn pull_skeleton_inside(
    skeleton: &Skeleton,
    inside: &dyn Fn([f64; 3]) -> bool,
) -> Result<(Skeleton, usize), SkeletonError> {
    let mut joints = skeleton.joints().to_vec();
    let moved = pull_inside(&mut joints, inside);
    Ok((Skeleton::new(joints)?, moved))
}

/// For a tip outside the mesh: a point just inside it near `here`. The
/// 26 directions of a 3x3x3 lattice are tried at distances 1/64, 2/64,
/// 4/64, 8/64 and 16/64 of the bone to `parent`; at the first distance
/// where some are inside, the one closest in angle to the parent's
/// direction (ties: the first in lattice order), then 20 bisections
/// towards `here` and 2 % of the bone further in when that is still
/// inside. `None` when none is inside (the bone search follows).
fn near_inside(
    here: [f64; 3],
    parent: [f64; 3],
    inside: &dyn Fn([f64; 3]) -> bool,
) -> Option<[f64; 3]> {
    let bone = vec3::sub(parent, here);
    let len = vec3::norm(bone);
    if len <= 0.0 {
        return None;
    }
    let up = vec3::scale(bone, 1.0 / len);
    let mut dirs: Vec<[f64; 3]> = Vec::with_capacity(26);
    for x in -1..=1 {
        for y in -1..=1 {
            for z in -1..=1 {
                if (x, y, z) != (0, 0, 0) {
                    let d = [x as f64, y as f64, z as f64];
                    dirs.push(vec3::scale(d, 1.0 / vec3::norm(d)));
                }
            }
        }
    }
    for k in [1.0, 2.0, 4.0, 8.0, 16.0] {
        let r = len * k / 64.0;
        let best = dirs
            .iter()
            .map(|&d| vec3::add(here, vec3::scale(d, r)))
            .enumerate()
            .filter(|&(_, p)| inside(p))
            .max_by(|a, b| {
                let c = |p: [f64; 3]| vec3::dot(vec3::sub(p, here), up);
                c(a.1).total_cmp(&c(b.1)).then(b.0.cmp(&a.0))
            });
        if let Some((_, p)) = best {
            let inn = to_boundary(here, p, inside);
            let step = vec3::scale(vec3::sub(p, here), 0.02 * len / r);
            let deeper = vec3::add(inn, step);
            return Some(if inside(deeper) { deeper } else { inn });
        }
    }
    None
}

#[derive(Clone, Debug)]
struct Pj {
    pos: [f64; 3],
    origin: JointOrigin,
    node: Option<usize>,
    arc: Option<usize>,
    alive: bool,
}

/// Levels of a simplified arc: the value span of its chain.
fn span(g: &Graph, s: &Simplified, arc: usize) -> (f64, f64) {
    let c = &s.arcs[arc].chain;
    let lo = g.values()[g.arcs()[c[0]].0];
    let hi = g.values()[g.arcs()[*c.last().expect("non-empty chain")].1];
    (lo, hi)
}

/// The original arc of a chain whose range holds `level`, or the closest.
fn chain_arc(g: &Graph, chain: &[usize], level: f64) -> usize {
    for &o in chain {
        let (a, b) = g.arcs()[o];
        if g.values()[a] <= level && level <= g.values()[b] {
            return o;
        }
    }
    chain[0]
}

/// Builds the skeleton from a simplified graph.
///
/// # Errors
/// [`EmbedError`] when the graph is empty or the source was simplified away.
pub fn embed_skeleton(input: &EmbedInput<'_>, opts: &EmbedOptions) -> Result<Embedded, EmbedError> {
    let g = input.graph;
    let s = input.simplified;
    if s.nodes.is_empty() {
        return Err(EmbedError::Empty);
    }
    let source = s
        .node_of
        .get(input.source)
        .copied()
        .flatten()
        .ok_or(EmbedError::SourceRemoved(input.source))?;
    let degrees = s.degrees();
    let weights: Vec<f64> = s.arcs.iter().map(|a| a.weight).collect();
    let pairs: Vec<(usize, usize)> = s.arcs.iter().map(|a| (a.from, a.to)).collect();
    let at = |arc: usize, level: f64, fallback: [f64; 3]| -> [f64; 3] {
        let o = chain_arc(g, &s.arcs[arc].chain, level);
        (input.centroid)(o, level).unwrap_or(fallback)
    };
    // Arcs in the order the symmetry walk, the joints and the tree see
    // them: parallel arcs (the sides of a hole) by geometry.
    let order = arc_order(s, &|arc| {
        let (lo, hi) = span(g, s, arc);
        at(arc, 0.5 * (lo + hi), [0.0; 3])
    });
    let symmetry = {
        let pairs: Vec<(usize, usize)> = order.iter().map(|&a| pairs[a]).collect();
        let weights: Vec<f64> = order.iter().map(|&a| weights[a]).collect();
        let found =
            detect_symmetry_from_best_leaf(s.nodes.len(), &pairs, &weights, source, &opts.symmetry);
        relabel_arcs(found, &order)
    };

    // Joints of the nodes (saddles placed later).
    let mut joints: Vec<Pj> = s
        .nodes
        .iter()
        .enumerate()
        .map(|(n, node)| Pj {
            pos: (input.node_position)(node.members[0]),
            origin: JointOrigin::Node { node: n },
            node: Some(n),
            arc: None,
            alive: true,
        })
        .collect();
    // Extrema.
    for (n, &d) in degrees.iter().enumerate() {
        if d != 1 {
            continue;
        }
        let (arc, a) = s
            .arcs
            .iter()
            .enumerate()
            .find(|(_, a)| a.from == n || a.to == n)
            .expect("degree 1");
        let (lo, hi) = span(g, s, arc);
        let level = if a.from == n {
            lo + opts.sigma * (hi - lo)
        } else {
            hi - opts.sigma * (hi - lo)
        };
        joints[n].pos = at(arc, level, joints[n].pos);
    }
    // Saddle neighbours N_i: per arc, (joint at its lower end, joint at its upper end).
    let mut end_joint: Vec<[Option<usize>; 2]> = vec![[None, None]; s.arcs.len()];
    let mut end_level: Vec<[f64; 2]> = vec![[0.0, 0.0]; s.arcs.len()];
    for &arc in &order {
        let a = &s.arcs[arc];
        let (lo, hi) = span(g, s, arc);
        end_level[arc] = [lo, hi];
        for (side, n) in [(0, a.from), (1, a.to)] {
            let lvl = if side == 0 {
                lo + if degrees[n] == 1 {
                    opts.sigma
                } else {
                    opts.epsilon
                } * (hi - lo)
            } else {
                hi - if degrees[n] == 1 {
                    opts.sigma
                } else {
                    opts.epsilon
                } * (hi - lo)
            };
            end_level[arc][side] = lvl;
            if degrees[n] >= 2 {
                let fallback = joints[n].pos;
                let pos = at(arc, lvl, fallback);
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
    // Saddles at the isobarycentre of their N_i.
    for (n, &d) in degrees.iter().enumerate() {
        if d < 2 {
            continue;
        }
        let mut sum = [0.0; 3];
        let mut k = 0.0;
        for (arc, a) in s.arcs.iter().enumerate() {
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

    // Axis merging (seed 4.2).
    let mut redirect: Vec<usize> = (0..joints.len()).collect();
    if opts.merge_axis {
        for (i, &n) in symmetry.axis_nodes.iter().enumerate() {
            if degrees[n] < 2 {
                continue;
            }
            let mut axis_n: Vec<usize> = Vec::new();
            for &arc in [i.checked_sub(1), Some(i)]
                .iter()
                .flatten()
                .filter_map(|&k| symmetry.axis_arcs.get(k))
            {
                let a = &s.arcs[arc];
                let side = if a.from == n { 0 } else { 1 };
                if let Some(j) = end_joint[arc][side] {
                    axis_n.push(j);
                }
            }
            let target = axis_n.iter().copied().min_by(|&x, &y| {
                level_of(&joints[x])
                    .total_cmp(&level_of(&joints[y]))
                    .then(x.cmp(&y))
            });
            if let Some(t) = target {
                for j in axis_n.iter().copied().chain(std::iter::once(n)) {
                    if j != t {
                        redirect[j] = t;
                        joints[j].alive = false;
                    }
                }
                // The merged joint stands for the saddle node.
                joints[t].node = Some(n);
                joints[t].origin = JointOrigin::Node { node: n };
            }
        }
    }
    // Subdivision counts per arc.
    let mut extra = vec![0usize; s.arcs.len()];
    match &opts.subdivide {
        Subdivide::None => {}
        Subdivide::Gamma(gamma) if *gamma > 0.0 => {
            for (arc, a) in s.arcs.iter().enumerate() {
                extra[arc] = ((a.weight / gamma).ceil() as usize)
                    .saturating_sub(1)
                    .min(64);
            }
        }
        Subdivide::Gamma(_) => {}
        Subdivide::Joints(target) => {
            let mut total = joints.iter().filter(|j| j.alive).count();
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
    // Extra joints per arc as fractions of the way from its lower end
    // level to its upper one, increasing.
    let mut fractions: Vec<Vec<f64>> = extra
        .iter()
        .map(|&k| (1..=k).map(|i| i as f64 / (k + 1) as f64).collect())
        .collect();
    if opts.subdivide == Subdivide::Auto {
        for (arc, f) in fractions.iter_mut().enumerate() {
            let ends = |side: usize| {
                let n = if side == 0 {
                    s.arcs[arc].from
                } else {
                    s.arcs[arc].to
                };
                end_joint[arc][side]
                    .map_or(joints[resolve_now(&redirect, n)].pos, |j| joints[j].pos)
            };
            let (p0, p1) = (ends(0), ends(1));
            let [l0, l1] = end_level[arc];
            let point = |t: f64| at(arc, l0 + (l1 - l0) * t, vec3::lerp(p0, p1, t));
            *f = auto_fractions(p0, p1, &point, input.inside);
        }
        // Twin arcs: the richer chain for both (mirror images bend alike).
        for &(a1, a2) in &symmetry.twin_arcs {
            let (x1, x2) = (s.arcs[a1].from, s.arcs[a2].from);
            // Both from axis nodes: the mirror maps the axis onto itself (twin
            // arcs may hang from two saddles of a contracted chain).
            let same = x1 == x2
                || symmetry.twin_nodes.contains(&(x1.min(x2), x1.max(x2)))
                || (symmetry.axis_nodes.contains(&x1) && symmetry.axis_nodes.contains(&x2));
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

    // Chains of joints along each arc, and the edges between joints.
    let mut edges: Vec<(usize, usize)> = Vec::new();
    let mut arc_chain: Vec<Vec<usize>> = vec![Vec::new(); s.arcs.len()];
    for &arc in &order {
        let a = &s.arcs[arc];
        let mut chain = vec![a.from];
        if let Some(j) = end_joint[arc][0] {
            chain.push(j);
        }
        let [l0, l1] = end_level[arc];
        for &t in &fractions[arc] {
            let level = l0 + (l1 - l0) * t;
            let prev = joints[*chain.last().expect("non-empty")].pos;
            let pos = at(arc, level, prev);
            joints.push(Pj {
                pos,
                origin: JointOrigin::ArcLevel { arc, level },
                node: None,
                arc: Some(arc),
                alive: true,
            });
            chain.push(joints.len() - 1);
        }
        if let Some(j) = end_joint[arc][1] {
            chain.push(j);
        }
        chain.push(a.to);
        for w in chain.windows(2) {
            edges.push((w[0], w[1]));
        }
        arc_chain[arc] = chain;
    }

    redirect.extend(redirect.len()..joints.len());
    // A bone shorter than 1e-3 of the skeleton's extent (two saddle
    // neighbours of a very short arc, or a contour query that fell back on
    // the previous joint) is no bone: its contour joint merges into the
    // joint at the other end.
    let alive_pos: Vec<[f64; 3]> = joints.iter().filter(|j| j.alive).map(|j| j.pos).collect();
    let extent = crate::mesh::bounding_box(&alive_pos).map_or(0.0, |(lo, hi)| vec3::dist(lo, hi));
    for &(x, y) in &edges {
        let (x, y) = (resolve_now(&redirect, x), resolve_now(&redirect, y));
        if x == y || vec3::dist(joints[x].pos, joints[y].pos) >= 1e-3 * extent {
            continue;
        }
        let (victim, keep) = if joints[y].node.is_none() {
            (y, x)
        } else if joints[x].node.is_none() {
            (x, y)
        } else {
            continue;
        };
        redirect[victim] = keep;
        joints[victim].alive = false;
    }
    let resolve = |j: usize| resolve_now(&redirect, j);
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); joints.len()];
    for &(x, y) in &edges {
        let (x, y) = (resolve(x), resolve(y));
        if x != y && !adj[x].contains(&y) {
            adj[x].push(y);
            adj[y].push(x);
        }
    }
    for a in &mut adj {
        a.sort_unstable();
    }

    // Root.
    let on_axis = |j: &Pj| -> bool {
        j.node.is_some_and(|n| symmetry.axis_nodes.contains(&n))
            || j.arc.is_some_and(|a| symmetry.axis_arcs.contains(&a))
    };
    let target = match opts.root {
        RootChoice::Auto => input.center_of_mass,
        RootChoice::Near(p) => p,
    };
    let candidates: Vec<usize> = (0..joints.len())
        .filter(|&j| {
            joints[j].alive && (matches!(opts.root, RootChoice::Near(_)) || on_axis(&joints[j]))
        })
        .collect();
    let pool: Vec<usize> = if candidates.is_empty() {
        (0..joints.len()).filter(|&j| joints[j].alive).collect()
    } else {
        candidates
    };
    let root = pool
        .iter()
        .copied()
        .min_by(|&x, &y| {
            vec3::dist(joints[x].pos, target)
                .total_cmp(&vec3::dist(joints[y].pos, target))
                .then(x.cmp(&y))
        })
        .ok_or(EmbedError::Empty)?;

    // Breadth-first tree.
    let mut order = vec![root];
    let mut parent = vec![usize::MAX; joints.len()];
    let mut seen = vec![false; joints.len()];
    seen[root] = true;
    let mut head = 0;
    while head < order.len() {
        let x = order[head];
        head += 1;
        for &y in &adj[x] {
            if !seen[y] {
                seen[y] = true;
                parent[y] = x;
                order.push(y);
            }
        }
    }
    let alive = joints.iter().filter(|j| j.alive).count();
    let dropped_joints = alive - order.len();
    let mut new_id = vec![usize::MAX; joints.len()];
    for (i, &j) in order.iter().enumerate() {
        new_id[j] = i;
    }
    // Names by role, numbered in tree order.
    let mut counts = [0usize; 3];
    let mut out = Vec::with_capacity(order.len());
    for &j in &order {
        let pj = &joints[j];
        let role = match pj.node {
            Some(n) if degrees[n] == 1 => 0,
            Some(_) => 1,
            None => 2,
        };
        let name = format!("{}_{}", ["tip", "fork", "joint"][role], counts[role]);
        counts[role] += 1;
        out.push(Joint {
            name,
            position: pj.pos,
            parent: (parent[j] != usize::MAX).then(|| JointId(new_id[parent[j]] as u32)),
            origin: pj.origin.clone(),
            twin: None,
            side: Side::Center,
        });
    }
    // Twins: joints of twin nodes, and joints at the same rank along twin arcs.
    let mut twin_pairs: Vec<(usize, usize)> = Vec::new();
    for &(n1, n2) in &symmetry.twin_nodes {
        twin_pairs.push((resolve(n1), resolve(n2)));
    }
    for &(a1, a2) in &symmetry.twin_arcs {
        let c1: Vec<usize> = arc_chain[a1].iter().map(|&j| resolve(j)).collect();
        let mut c2: Vec<usize> = arc_chain[a2].iter().map(|&j| resolve(j)).collect();
        let (x1, x2) = (s.arcs[a1].from, s.arcs[a2].from);
        // Both from axis nodes: the mirror maps the axis onto itself (twin
        // arcs may hang from two saddles of a contracted chain).
        let same = x1 == x2
            || symmetry.twin_nodes.contains(&(x1.min(x2), x1.max(x2)))
            || (symmetry.axis_nodes.contains(&x1) && symmetry.axis_nodes.contains(&x2));
        if !same {
            c2.reverse();
        }
        // Joints of axis nodes are nobody's twins (twin arcs from two
        // saddles of a contracted chain start at two axis joints).
        let axis_joint = |j: usize| {
            joints[j]
                .node
                .is_some_and(|n| symmetry.axis_nodes.contains(&n))
        };
        if c1.len() == c2.len() {
            for (&j1, &j2) in c1.iter().zip(&c2) {
                if j1 != j2 && !axis_joint(j1) && !axis_joint(j2) {
                    twin_pairs.push((j1, j2));
                }
            }
        }
    }
    for (j1, j2) in twin_pairs {
        let (i1, i2) = (new_id[j1], new_id[j2]);
        if i1 != usize::MAX && i2 != usize::MAX && i1 != i2 {
            out[i1].twin = Some(JointId(i2 as u32));
            out[i2].twin = Some(JointId(i1 as u32));
        }
    }
    let pulled_inside = match input.inside {
        Some(inside) if opts.pull_inside => pull_inside(&mut out, inside),
        _ => 0,
    };
    let joint_node = order.iter().map(|&j| joints[j].node).collect();
    let joint_arc = order.iter().map(|&j| joints[j].arc).collect();
    Ok(Embedded {
        pulled_inside,
        skeleton: Skeleton::new(out)?,
        symmetry,
        joint_node,
        joint_arc,
        dropped_joints,
    })
}

/// The order in which [`embed_skeleton`] takes the simplified arcs: their
/// own, except that parallel arcs (the same two end nodes: the two sides
/// of a hole, a loop of the graph) are sorted by geometry within the places
/// they hold. Their index order comes from the mesh's vertex order, and it
/// decides which side the symmetry walk takes for the axis (the side the
/// fork merges into, seed 4.2) and which side the breadth-first tree keeps
/// whole (the other loses its last bone): on a symmetric shape the two
/// sides are twins, so the mesh and its volumetric proxy chose opposite
/// sides (libigl_3holes' root 22 % of the diagonal apart). The sort key is
/// the coordinate along which the sides' mid-level centroids (`mid(arc)`)
/// spread most; ties by arc index. A graph without parallel arcs keeps its
/// order.
fn arc_order(s: &Simplified, mid: &dyn Fn(usize) -> [f64; 3]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..s.arcs.len()).collect();
    let mut groups: std::collections::BTreeMap<(usize, usize), Vec<usize>> =
        std::collections::BTreeMap::new();
    for (i, a) in s.arcs.iter().enumerate() {
        groups.entry((a.from, a.to)).or_default().push(i);
    }
    for slots in groups.values().filter(|v| v.len() >= 2) {
        let points: Vec<[f64; 3]> = slots.iter().map(|&a| mid(a)).collect();
        let spread = |k: usize| {
            let (lo, hi) = points
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                    (l.min(p[k]), h.max(p[k]))
                });
            hi - lo
        };
        let k = (0..3)
            .max_by(|&x, &y| spread(x).total_cmp(&spread(y)).then(y.cmp(&x)))
            .unwrap_or(0);
        let mut sorted: Vec<(f64, usize)> =
            slots.iter().zip(&points).map(|(&a, p)| (p[k], a)).collect();
        sorted.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        for (&slot, &(_, arc)) in slots.iter().zip(&sorted) {
            order[slot] = arc;
        }
    }
    order
}

/// A symmetry found on the arcs listed in `order` (arc `k` there is arc
/// `order[k]` of the graph), in the graph's arc ids.
fn relabel_arcs(mut sym: Symmetry, order: &[usize]) -> Symmetry {
    let id = |k: usize| order.get(k).copied().unwrap_or(k);
    for a in &mut sym.axis_arcs {
        *a = id(*a);
    }
    for class in sym.mirror.iter_mut().chain(sym.rotational.iter_mut()) {
        for a in &mut class.arcs {
            *a = id(*a);
        }
        class.arcs.sort_unstable();
    }
    for pair in &mut sym.twin_arcs {
        let (x, y) = (id(pair.0), id(pair.1));
        *pair = (x.min(y), x.max(y));
    }
    sym.twin_arcs.sort_unstable();
    sym
}

fn level_of(j: &Pj) -> f64 {
    match j.origin {
        JointOrigin::ArcLevel { level, .. } => level,
        _ => f64::INFINITY,
    }
}

/// Follows `redirect` (axis merging) to the joint that stands for `j`.
fn resolve_now(redirect: &[usize], mut j: usize) -> usize {
    while redirect[j] != j {
        j = redirect[j];
    }
    j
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
    use crate::simplify::{SimplifyOptions, simplify};

    /// A synthetic "star" creature in the plane: head at the origin (value
    /// 0), a body saddle at (1, 0, 0) (value 1) where two legs split towards
    /// (2, +-1, 0) (value 2). Contours are points on the straight segments.
    struct Star {
        graph: Graph,
        ends: Vec<([f64; 3], [f64; 3])>,
        pos: Vec<[f64; 3]>,
    }

    fn star() -> Star {
        let pos = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [2.0, 1.0, 0.0],
            [2.0, -1.0, 0.0],
        ];
        let graph = Graph::new(vec![0.0, 1.0, 2.0, 2.0], vec![(0, 1), (1, 2), (1, 3)]).unwrap();
        let ends = graph
            .arcs()
            .iter()
            .map(|&(a, b)| (pos[a], pos[b]))
            .collect();
        Star { graph, ends, pos }
    }

    fn run(st: &Star, opts: &EmbedOptions) -> Embedded {
        run_with(st, opts, None)
    }

    fn run_with(
        st: &Star,
        opts: &EmbedOptions,
        inside: Option<&dyn Fn([f64; 3]) -> bool>,
    ) -> Embedded {
        let s = simplify(
            &st.graph,
            &SimplifyOptions {
                alpha: Some(0.0),
                beta: 0.0,
                ..SimplifyOptions::default()
            },
        );
        let centroid = |arc: usize, level: f64| {
            let (a, b) = st.ends[arc];
            let (va, vb) = st.graph.arcs()[arc];
            let (fa, fb) = (st.graph.values()[va], st.graph.values()[vb]);
            Some(vec3::lerp(a, b, (level - fa) / (fb - fa)))
        };
        let node_position = |n: usize| st.pos[n];
        let input = EmbedInput {
            graph: &st.graph,
            simplified: &s,
            source: 0,
            centroid: &centroid,
            node_position: &node_position,
            inside,
            center_of_mass: [1.0, 0.0, 0.0],
        };
        embed_skeleton(&input, opts).unwrap()
    }

    #[test]
    fn star_joints_sit_on_the_segments_and_legs_are_twins() {
        let st = star();
        let e = run(&st, &EmbedOptions::default());
        let sk = &e.skeleton;
        // Tips: head at 5 % of the first arc, legs at 95 % of theirs.
        let tips: Vec<[f64; 3]> = sk
            .joints()
            .iter()
            .filter(|j| j.name.starts_with("tip"))
            .map(|j| j.position)
            .collect();
        assert_eq!(tips.len(), 3);
        assert!(tips.iter().any(|p| vec3::dist(*p, [0.05, 0.0, 0.0]) < 1e-9));
        assert!(
            tips.iter()
                .any(|p| vec3::dist(*p, [1.95, 0.95, 0.0]) < 1e-9)
        );
        // Symmetry: the two legs are twins, the axis is head -> saddle.
        assert_eq!(e.symmetry.twin_nodes.len(), 1);
        let twins: Vec<_> = sk.joints().iter().filter(|j| j.twin.is_some()).collect();
        assert!(twins.len() >= 2);
        for (i, j) in sk.joints().iter().enumerate() {
            if let Some(t) = j.twin {
                assert_eq!(sk.joint(t).twin, Some(JointId(i as u32)));
                // Mirror images across y = 0.
                let p = sk.joint(t).position;
                assert!((p[0] - j.position[0]).abs() < 1e-9 && (p[1] + j.position[1]).abs() < 1e-9);
            }
        }
        // Axis merging: the saddle merged into an axis neighbour: 3 tips +
        // 1 fork (merged) + 2 leg roots = 6 joints.
        assert_eq!(sk.len(), 6);
        assert_eq!(e.dropped_joints, 0);
    }

    #[test]
    fn subdivision_adds_joints_and_keeps_twins_equal() {
        let st = star();
        let base = run(&st, &EmbedOptions::default()).skeleton.len();
        let g = run(
            &st,
            &EmbedOptions {
                subdivide: Subdivide::Gamma(0.2),
                ..EmbedOptions::default()
            },
        );
        assert!(g.skeleton.len() > base);
        let n = run(
            &st,
            &EmbedOptions {
                subdivide: Subdivide::Joints(12),
                ..EmbedOptions::default()
            },
        );
        // Twin arcs get equal counts, so the target may be passed by one.
        assert!(
            (12..=13).contains(&n.skeleton.len()),
            "{}",
            n.skeleton.len()
        );
        // Every joint lies on one of the three segments.
        for j in n.skeleton.joints() {
            let p = j.position;
            let on_axis = p[1].abs() < 1e-9 && (0.0..=1.0 + 1e-9).contains(&p[0]);
            let on_leg = (p[0] >= 1.0 - 1e-9) && ((p[1].abs() - (p[0] - 1.0)).abs() < 1e-9);
            assert!(on_axis || on_leg, "{p:?}");
        }
    }

    #[test]
    fn joints_outside_are_pulled_along_a_bone() {
        // "Inside" is the slab x <= 1.9: the leg tips at x = 1.95 are out.
        let st = star();
        let inside = |p: [f64; 3]| p[0] <= 1.9;
        let e = run_with(&st, &EmbedOptions::default(), Some(&inside));
        assert_eq!(e.pulled_inside, 2);
        for (i, j) in e.skeleton.joints().iter().enumerate() {
            assert!(inside(j.position), "joint {i} at {:?}", j.position);
            // Still on its bone: the leg segments y = +-(x - 1).
            if j.position[0] > 1.0 {
                assert!((j.position[1].abs() - (j.position[0] - 1.0)).abs() < 1e-9);
            }
        }
        // Switched off, the tips stay where the contours put them.
        let off = EmbedOptions {
            pull_inside: false,
            ..EmbedOptions::default()
        };
        let e = run_with(&st, &off, Some(&inside));
        assert_eq!(e.pulled_inside, 0);
        assert!(e.skeleton.joints().iter().any(|j| !inside(j.position)));
    }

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

    #[test]
    fn root_is_on_the_axis_near_the_centre() {
        let st = star();
        let e = run(&st, &EmbedOptions::default());
        let root = &e.skeleton.joints()[0];
        assert!(root.parent.is_none());
        assert!(root.position[1].abs() < 1e-9);
        let e = run(
            &st,
            &EmbedOptions {
                root: RootChoice::Near([2.0, 1.0, 0.0]),
                ..EmbedOptions::default()
            },
        );
        assert!(vec3::dist(e.skeleton.joints()[0].position, [1.95, 0.95, 0.0]) < 1e-9);
    }

    /// A tip just outside the end of a thin curved limb (a tusk: a tube of
    /// radius 0.05 around a quarter circle of radius 1), whose straight
    /// bone to its parent at the limb's base leaves the tube at once: it
    /// moves to just inside the tube's end, not far down the bone; a tip
    /// already inside stays; the bone search still serves when nothing is
    /// near (a tip far from the tube).
    #[test]
    fn an_outside_tip_of_a_curved_limb_stays_at_its_end() {
        let tube = |p: [f64; 3]| {
            let a = p[1].atan2(p[0]);
            let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
            let on = (0.0..=std::f64::consts::FRAC_PI_2).contains(&a);
            on && (r - 1.0).powi(2) + p[2] * p[2] < 0.05 * 0.05
        };
        let base = [1.0, 0.0, 0.0];
        let end = [0.0, 1.0, 0.0];
        assert!(tube(base) && !tube(vec3::lerp(end, base, 0.1)));
        // Just outside the end, in the tube's direction (x < 0).
        let tip = [-0.01, 1.0, 0.0];
        let mk = |tip: [f64; 3]| {
            vec![
                Joint::new("base", base, None),
                Joint::new("tip", tip, Some(JointId(0))),
            ]
        };
        let mut joints = mk(tip);
        assert_eq!(pull_inside(&mut joints, &tube), 1);
        let p = joints[1].position;
        assert!(tube(p), "{p:?}");
        assert!(vec3::dist(p, tip) < 0.05, "moved {}", vec3::dist(p, tip));
        // Inside already: unchanged.
        let mut joints = mk([0.0, 1.0, 0.01]);
        assert_eq!(pull_inside(&mut joints, &tube), 0);
        assert_eq!(joints[1].position, [0.0, 1.0, 0.01]);
        // Far from the tube (further than a quarter of the bone): the bone search
        // brings it in next to the base.
        let far = [1.0, 0.0, 0.3];
        let mut joints = mk(far);
        assert_eq!(pull_inside(&mut joints, &tube), 1);
        assert!(tube(joints[1].position));
        assert!(vec3::dist(joints[1].position, base) < 0.1);
    }

    /// A fork at the centre of a ring (a genus shape's node placed at the
    /// centroid of a contour that circles the hole), whose bone to its
    /// parent runs along the ring's axis and never enters it: it moves to
    /// the ring, within a quarter of that bone. The same fork on the
    /// symmetry plane of a symmetric skeleton (its two children twins)
    /// stays, rather than leave the plane for one side.
    #[test]
    fn a_fork_in_a_ring_hole_moves_to_the_ring_unless_on_the_symmetry_plane() {
        let ring = |p: [f64; 3]| {
            let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
            let tube = (r - 0.5).powi(2) + p[2] * p[2] < 0.1 * 0.1;
            tube || vec3::dist(p, [0.0, 0.0, 2.0]) < 0.2
        };
        let mk = |twins: bool| {
            let mut j = vec![
                Joint::new("top", [0.0, 0.0, 2.0], None),
                Joint::new("hub", [0.0, 0.0, 0.0], Some(JointId(0))),
                Joint::new("a", [0.5, 0.0, 0.0], Some(JointId(1))),
                Joint::new("b", [-0.5, 0.0, 0.0], Some(JointId(1))),
            ];
            j[1].origin = JointOrigin::Node { node: 1 };
            if twins {
                (j[2].side, j[3].side) = (Side::Left, Side::Right);
                (j[2].twin, j[3].twin) = (Some(JointId(3)), Some(JointId(2)));
            }
            j
        };
        let mut joints = mk(false);
        assert!(!ring(joints[1].position));
        assert_eq!(pull_inside(&mut joints, &ring), 1);
        let p = joints[1].position;
        assert!(ring(p), "{p:?}");
        assert!(vec3::norm(p) <= 0.5 + 1e-9, "moved {}", vec3::norm(p));
        let mut joints = mk(true);
        assert_eq!(pull_inside(&mut joints, &ring), 0);
        assert_eq!(joints[1].position, [0.0, 0.0, 0.0]);
    }

    /// A ring: source 0 (value 0), split 1 at (1, 0, 0), two sides bowing
    /// to y = +-1 (the sides of a hole), join 2 at (2, 0, 0), tip 3 at
    /// (3, 0, 0); `plus_first` lists the y = +1 side first. Contours are
    /// points on the polylines.
    fn ring(plus_first: bool, opts: &EmbedOptions) -> Embedded {
        let pos = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [3.0, 0.0, 0.0],
        ];
        let sides = if plus_first { [1.0, -1.0] } else { [-1.0, 1.0] };
        let graph = Graph::new(
            vec![0.0, 1.0, 2.0, 3.0],
            vec![(0, 1), (1, 2), (1, 2), (2, 3)],
        )
        .unwrap();
        let bow = [0.0, sides[0], sides[1], 0.0];
        let s = simplify(
            &graph,
            &SimplifyOptions {
                alpha: Some(0.0),
                beta: 0.0,
                ..SimplifyOptions::default()
            },
        );
        assert_eq!(s.arcs.len(), 4, "the loop is kept");
        let centroid = |arc: usize, level: f64| {
            let (a, b) = graph.arcs()[arc];
            let t = (level - graph.values()[a]) / (graph.values()[b] - graph.values()[a]);
            let mid = vec3::add(vec3::lerp(pos[a], pos[b], 0.5), [0.0, bow[arc], 0.0]);
            Some(if t < 0.5 {
                vec3::lerp(pos[a], mid, 2.0 * t)
            } else {
                vec3::lerp(mid, pos[b], 2.0 * t - 1.0)
            })
        };
        let node_position = |n: usize| pos[n];
        let input = EmbedInput {
            graph: &graph,
            simplified: &s,
            source: 0,
            centroid: &centroid,
            node_position: &node_position,
            inside: None,
            center_of_mass: [1.5, 0.0, 0.0],
        };
        embed_skeleton(&input, opts).unwrap()
    }

    /// Metamorphic: the two sides of a hole listed in either order (the
    /// mesh's vertex order decides it) give the same skeleton: the fork
    /// merged on the axis and the side the tree cuts follow the geometry.
    #[test]
    fn the_sides_of_a_hole_in_either_order_give_the_same_skeleton() {
        for opts in [
            EmbedOptions::default(),
            EmbedOptions {
                merge_axis: false,
                ..EmbedOptions::default()
            },
        ] {
            let (a, b) = (ring(true, &opts), ring(false, &opts));
            let key = |e: &Embedded| {
                let mut v: Vec<([i64; 3], usize)> = e
                    .skeleton
                    .branching()
                    .iter()
                    .map(|(p, c)| (p.map(|x| (x * 1e9).round() as i64), *c))
                    .collect();
                v.sort_unstable();
                v
            };
            assert_eq!(a.skeleton.len(), b.skeleton.len());
            assert_eq!(key(&a), key(&b));
            // The loop is cut: the bone left out leaves a leaf or two off
            // the axis, all on one side.
            let cut: Vec<f64> = a
                .skeleton
                .branching()
                .iter()
                .filter(|(p, c)| *c == 0 && p[1].abs() > 1e-6)
                .map(|(p, _)| p[1].signum())
                .collect();
            assert!(!cut.is_empty(), "{:?}", a.skeleton.branching());
            assert!(cut.iter().all(|&y| y == cut[0]));
        }
    }
}
