//! Bipeds and quadrupeds (seed chapter 5): the head, the class, the
//! animator's template skeleton, semantic joint names and the Reveret et al.
//! 2005 proportions.
//!
//! ## Method
//! - **Head** ([`find_head`]): the symmetry walk ([`crate::embed::symmetry`])
//!   is tried from every tip of the simplified graph; the walks that find
//!   the most mirror pairs (then the longest axis) give the ends of the
//!   symmetry axis: their root and, when it is a tip, their last axis
//!   node; when the walk stops at a saddle (a neck and a chest bump leave
//!   it as two single branches), the unpaired tips hanging from that
//!   saddle that are at least half as long as the longest paired limb
//!   (short bumps leave the body where it is thick, so their contours
//!   would win), unless two of them are as long as each other (within a
//!   quarter: a pair of legs the weights did not pair, as the source's own
//!   leg weighs most of the field). Between two ends (head and tail), the head is the
//!   thicker: the mean contour length at 25, 50 and 75 % of the tip's arc
//!   (measured on the shared quadrupeds, see the project notes: a tail is a
//!   thin tube, a head is not). Confidence: `1 - thin / thick` (0: no
//!   idea); 0.5 when only one end is a tip (nothing to compare). A user's
//!   head (`HeadChoice::Source`) is taken as is with confidence 1.
//! - **Field source on the head**: seed 5.1 walks the axis from the source,
//!   so when the automatic source is not the head, [`crate::rig::rig`] runs
//!   the pipeline again with the head as source (the cost is one more
//!   field..embed, reported in [`Morphology::first_pass_seconds`]). Even
//!   when the source is the tail (the walk from it finds the same axis) the
//!   rerun is kept: read from the tail, the classes came out the same on
//!   the shared meshes but the proportions moved (sumner cat spine tilt /
//!   legs height 0.94 / 0.94 with the rerun, 0.62 / 0.75 without). When
//!   the result is "other" (the thickest end may be a hand: briceno_pdance,
//!   puppeteer_spiderman, the knight), one more pass runs from the tip
//!   least like the others ([`unpaired_tip`]); it is kept, with confidence
//!   0, only when it classifies. A head of confidence below 0.1 is a
//!   guess too: when neither its rerun nor the retry classifies, the first
//!   pass is kept (with a warning), as a near-tie of thicknesses falls
//!   either way between the direct and the proxy path.
//! - **Class** ([`classify`], seed 5.1): along the axis from the head, the
//!   last node with a mirror pair of limbs is the pelvis B, the one before
//!   it the shoulders E; P1, P2 and A1, A2 are the limb roots (the joints
//!   on the limbs' arcs next to B and E). With `dos = (B - E)/|B - E|` and
//!   the unit normals N_P of B P1 P2 and N_A of E A1 A2: both `|N . dos|`
//!   above [`MorphologyOptions::threshold`] is a quadruped (when the legs
//!   are at least 0.1 of `|B - E|` long: not an octopus's bumps), both
//!   below a biped; anything else (or no B and E) "other". Beyond the
//!   seed, a biped's legs must also run down the spine (see `upright`: a
//!   hand's do not), and those legs with exactly two mirror classes make a
//!   biped even when the shoulder triangle is along the spine (arms in a T
//!   pose put E, A1, A2 nearly on a line: alec_homer 0.97, cragl_pjump
//!   0.99).
//! - **Quadruped template** (seed 5.2): `H_B = unit(P1B + P2B)`, D_B the
//!   surface point hit from B along H_B; B moves to `lerp(B, D_B, back)`.
//!   M_i (hips) from the middle of `[D_B P_i]` towards the surface along
//!   `dos` (half way), inserted on `B P_i`. `H_E = unit(A1E + A2E)`; D_i
//!   (shoulder blades) from A_i towards the surface along H_E (`back` of the
//!   way) on `E A_i`, N_i from the middle of `[A_i D_i]` towards the surface
//!   along `-dos` (half way) on `D_i A_i`. Spine C1, C2, C3 at
//!   `f(C1) = f(E) + (f(B) - f(E))/2`, `f(C2) = f(C1) + (f(B) - f(C1))/3`,
//!   `f(C3) = f(C1) + 2 (f(B) - f(C1))/3`, at their contour centres. Knees
//!   and ankles (elbows, wrists) at 50 % and 85 % of each limb's arc.
//! - **Biped template**: pelvis B (the root), spine at 1/3 and 2/3 of
//!   B..E, chest E, neck and head at 30 % and 55 % of the length of the
//!   contour-centre line from E to the head tip,
//!   clavicles half way from E to each shoulder A_i, elbows and wrists
//!   (knees and ankles) at 50 % and 85 % of each limb's arc, all at
//!   contour centres.
//! - **Sides**: up is `unit(H_B + H_E)` (quadruped) or `unit(E - B)` (biped),
//!   forward is `E - B` (quadruped) or, for a biped, the normal of B P1 P2
//!   with its part along the spine removed, turned so that the leg tips lie
//!   in front of the knees (the middle of each leg's contour-centre line:
//!   feet point forward; from the hips, the legs' drop along the leaning
//!   normal decided, and two of the seven shared bipeds faced backwards);
//!   left = up x forward (the character's own left). A limb's side is that of
//!   its root, so a pose that crosses the feet does not swap names.
//! - **Names**: `pelvis`, `spine_1..`, `chest`, `neck`, `head`, `head_end`,
//!   `tail_1..n`; per side `.L`/`.R`: quadruped `hip`, `thigh`, `knee`,
//!   `ankle`, `foot`, `scapula`, `shoulder`, `upper_arm`, `elbow`, `wrist`,
//!   `front_foot`; biped `hip`, `knee`, `ankle`, `toe_end`, `clavicle`,
//!   `shoulder`, `elbow`, `wrist`, `hand_end`; joints the template does not
//!   know get `extra_k` (with the side). [`NameStyle::Mixamo`] maps biped
//!   names onto `mixamorig:Hips`, `Spine`, `Spine1`, `Spine2`, `Neck`,
//!   `Head`, `HeadTop_End`, `LeftShoulder`, `LeftArm`, `LeftForeArm`,
//!   `LeftHand`, `LeftUpLeg`, `LeftLeg`, `LeftFoot`, `LeftToe_End` (and
//!   `Right...`); `LeftHand_End` is ours (Mixamo's hands end in fingers).
//! - **Reveret et al. 2005** (seed table 5.1), quadrupeds only. The feet:
//!   per limb, the lowest tip of the limb's subtree (along `unit(H_B +
//!   H_E)`). Up: the normal of the ground through the four feet (the cross
//!   product of its diagonals, turned towards B). Spine length: the
//!   distance from B (before it moves to the back) to E; the polyline
//!   through C1..C3 was 3-10 % longer, since contour centres wiggle with the
//!   mesh, and 3 % off the true skeleton's on the procedural quadruped
//!   (the chord: 2 %). Spine tilt:
//!   the height of the withers (the top of the back over E: the highest
//!   surface point straight above E or above the spine up to a quarter of
//!   its length from E towards B, along up) above the front feet; legs
//!   height: that of the croup (the same over B, towards E) above the hind
//!   feet; each divided by the spine length. (The seed: "la hauteur au
//!   garrot", "jusqu'au haut de sa croupe". Straight above B the sumner cat
//!   gave 1.15 / 1.14, with the top of the back 1.19 / 1.21; the artist's
//!   cat of seed table 5.1 is 1.17 / 1.23.) On the
//!   procedural quadruped these lie within 2.5 % of the same figures taken on
//!   its true skeleton (a test, at two leg lengths).
//! - **Skin**: template joints have no arc; [`Templated::rebind`] moves
//!   each vertex's weight from an old joint to the joint at the parent end
//!   of the nearest piece of the old bone it was bound to, so the sweep's
//!   binding (and the heat weights seeded by it) use the new joints.
//!
//! Conventions: positions in the mesh's coordinates; node and arc ids are
//! those of the simplified graph unless named "original". Template joints
//! have [`JointOrigin::Template`], no node and no arc; the root of a
//! templated skeleton is the pelvis.
//!
//! Errors: nothing here fails on a strange shape: without B and E the class
//! is "other" and the generic skeleton stays; a ray that misses the surface
//! leaves the joint where it started. Only a template that breaks the tree
//! (a bug) returns [`SkeletonError`].
//!
//! Known limits (measured on the shared meshes, see the project notes): the
//! class needs the embedding's symmetry walk to find the limb pairs, which
//! fails on tosca_michael0 (its hands have loops, so the arms' shapes
//! differ) and odedstein_armadillo (the ears pair, not the arms). A cue
//! tried and dropped (session 3): the surface area (or area over length) of
//! the body beyond each pair of legs; it moved the head to a foot or an ear
//! on the cow, the centaur and tosca's horse, because the walk's two
//! largest pairs are not always the legs, and where the graph's arcs cut the
//! body depends on the source.
//!
//! | option | default | effect |
//! |---|---|---|
//! | `template` | auto | which template is applied (auto: by class) |
//! | `names` | semantic | `mixamo` for bipeds |
//! | `threshold` | 0.5 | dot products above: quadruped, below: biped |
//! | `back` | 0.7 | fraction of the way from B (A_i) to the back surface for the pelvis (shoulder blades) |

use crate::embed::Embedded;
use crate::embed::symmetry::{Symmetry, SymmetryOptions, detect_symmetry};
use crate::mesh::vec3;
use crate::simplify::{Graph, Simplified};
use crate::skeleton::{Joint, JointId, JointOrigin, Side, Skeleton, SkeletonError};
use serde::Serialize;
use std::collections::BTreeMap;

/// Which template to apply.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Template {
    /// The class's template (none for "other").
    #[default]
    Auto,
    /// The quadruped template whatever the class (needs B and E).
    Quadruped,
    /// The biped template whatever the class (needs B and E).
    Biped,
    /// Keep the generic skeleton (the class is still reported).
    None,
}

/// Joint naming.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum NameStyle {
    /// `pelvis`, `spine_1`, `hip.L`, ...
    #[default]
    Semantic,
    /// `mixamorig:Hips`, ... for bipeds (quadrupeds keep semantic names).
    Mixamo,
}

/// Who says where the head is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum HeadChoice {
    /// Found among the ends of the symmetry axis.
    #[default]
    Auto,
    /// The field's source is the head (the user said so: `--head`).
    Source,
}

/// Options of the morphology stage.
#[derive(Clone, Debug, PartialEq)]
pub struct MorphologyOptions {
    /// Template. Default: [`Template::Auto`].
    pub template: Template,
    /// Names. Default: [`NameStyle::Semantic`].
    pub names: NameStyle,
    /// Head. Default: [`HeadChoice::Auto`].
    pub head: HeadChoice,
    /// Dot-product threshold between biped (below) and quadruped (above).
    /// Default: 0.5.
    pub threshold: f64,
    /// How far towards the back surface the pelvis and the shoulder blades
    /// move (0: not at all, 1: onto the surface). Default: 0.7.
    pub back: f64,
}

impl Default for MorphologyOptions {
    fn default() -> Self {
        MorphologyOptions {
            template: Template::Auto,
            names: NameStyle::Semantic,
            head: HeadChoice::Auto,
            threshold: 0.5,
            back: 0.7,
        }
    }
}

/// The class of a character.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Class {
    /// Limb triangles perpendicular to the spine.
    Biped,
    /// Limb triangles parallel to the spine.
    Quadruped,
    /// Neither, or no pelvis and shoulders on the axis.
    Other,
}

/// What the geometry queries of the morphology stage need.
pub struct MorphologyInput<'a> {
    /// The original contour graph.
    pub graph: &'a Graph,
    /// Its simplification.
    pub simplified: &'a Simplified,
    /// The generic embedded skeleton.
    pub embedded: &'a Embedded,
    /// The simplified node of the field's source.
    pub source: usize,
    /// Contour of an original arc at a level: (centroid, length).
    pub contour: &'a dyn Fn(usize, f64) -> Option<([f64; 3], f64)>,
    /// Position of the vertex of an original node.
    pub node_position: &'a dyn Fn(usize) -> [f64; 3],
    /// First surface point hit from a point along a direction.
    pub cast: &'a dyn Fn([f64; 3], [f64; 3]) -> Option<[f64; 3]>,
    /// Symmetry options (those of the embedding).
    pub symmetry: &'a SymmetryOptions,
}

/// One candidate end of the symmetry axis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HeadCandidate {
    /// Simplified node (a tip).
    pub node: usize,
    /// Mean contour length at 25, 50, 75 % of its arc.
    pub thickness: f64,
    /// Normalized weight of its arc (branch length).
    pub branch: f64,
}

/// Which head was used and how sure the choice was.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HeadReport {
    /// Simplified node of the head tip.
    pub node: usize,
    /// Position of the head tip's vertex.
    pub position: [f64; 3],
    /// "user", "auto" or "none" (no symmetry axis: the source is kept).
    pub how: &'static str,
    /// 0 (a guess) to 1 (certain); 0.5 when only one end of the axis is a
    /// tip, so nothing was compared.
    pub confidence: f64,
    /// The ends of the axis that were compared.
    pub candidates: Vec<HeadCandidate>,
    /// Mirror pairs found by the best walk.
    pub mirror_pairs: usize,
}

/// The Reveret et al. 2005 proportions (seed table 5.1).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Reveret {
    /// Spine length (mesh units).
    pub spine_length: f64,
    /// Height at the withers / spine length.
    pub spine_tilt: f64,
    /// Height of the croup above the hind feet / spine length.
    pub legs_height: f64,
}

/// The morphology report (the `morphology` key of the rig JSON).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Morphology {
    /// The class.
    pub class: Class,
    /// `|N_P . dos|` (pelvis triangle), when B and E were found.
    pub dot_pelvis: Option<f64>,
    /// `|N_A . dos|` (shoulder triangle).
    pub dot_shoulders: Option<f64>,
    /// The head.
    pub head: HeadReport,
    /// The template applied ("quadruped", "biped" or "none").
    pub template: &'static str,
    /// The proportions, when B and E were found and the biped template is
    /// not applied (Reveret's parameters are a quadruped's).
    pub reveret: Option<Reveret>,
    /// Whether the pipeline ran again with the head as source.
    pub rerun: bool,
    /// Seconds of the first pass thrown away by the rerun (0 without).
    pub first_pass_seconds: f64,
}

fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = vec3::norm(a);
    if n > 0.0 { vec3::scale(a, 1.0 / n) } else { a }
}

/// Value span of a simplified arc (lower, upper).
fn span(g: &Graph, s: &Simplified, arc: usize) -> (f64, f64) {
    let c = &s.arcs[arc].chain;
    (
        g.values()[g.arcs()[c[0]].0],
        g.values()[g.arcs()[*c.last().expect("non-empty chain")].1],
    )
}

/// Contour of a simplified arc at a level (through its chain).
fn contour_on(input: &MorphologyInput<'_>, arc: usize, level: f64) -> Option<([f64; 3], f64)> {
    let g = input.graph;
    let chain = &input.simplified.arcs[arc].chain;
    let o = chain
        .iter()
        .copied()
        .find(|&o| {
            let (a, b) = g.arcs()[o];
            g.values()[a] <= level && level <= g.values()[b]
        })
        .unwrap_or(chain[0]);
    (input.contour)(o, level)
}

/// The simplified arc at a degree-1 node.
fn tip_arc(s: &Simplified, n: usize) -> Option<usize> {
    s.arcs.iter().position(|a| a.from == n || a.to == n)
}

/// The symmetry from each tip, scored by (mirror pairs, axis length).
fn best_axes(input: &MorphologyInput<'_>) -> (Vec<(usize, usize)>, usize) {
    let s = input.simplified;
    let deg = s.degrees();
    let pairs: Vec<(usize, usize)> = s.arcs.iter().map(|a| (a.from, a.to)).collect();
    let w: Vec<f64> = s.arcs.iter().map(|a| a.weight).collect();
    let mut tips: Vec<usize> = (0..s.nodes.len()).filter(|&n| deg[n] == 1).collect();
    // A head or a tail is a branch of the body: a bump a tenth as heavy as
    // the heaviest tip's branch is no walk root (tosca's dog walked from a
    // bump by its tail and took it for the head).
    let tip_weight = |n: usize| tip_arc(s, n).map_or(0.0, |a| w[a]);
    let heaviest = tips.iter().map(|&n| tip_weight(n)).fold(0.0, f64::max);
    tips.retain(|&n| tip_weight(n) >= 0.1 * heaviest);
    let pos = |n: usize| (input.node_position)(s.nodes[n].members[0]);
    // As the embedding's walks from other leaves: no ornaments.
    let others = SymmetryOptions {
        ornament: 0.0,
        ..input.symmetry.clone()
    };
    // Ornaments from the source only where no walk without them finds a
    // pair (a head with a bump at the neck, as the probe's source; from a
    // foot they would pass the other leg over).
    let plain: Vec<Symmetry> = tips
        .iter()
        .map(|&n| detect_symmetry(s.nodes.len(), &pairs, &w, n, &others))
        .collect();
    let none_found = plain.iter().all(|sym| sym.mirror.is_empty());
    let mut far_end = Vec::with_capacity(tips.len());
    let scores: Vec<(usize, usize)> = tips
        .iter()
        .zip(plain)
        .map(|(&n, plain)| {
            let sym = if none_found && n == input.source {
                detect_symmetry(s.nodes.len(), &pairs, &w, n, input.symmetry)
            } else {
                plain
            };
            // The far end when it is a tip, with the axis arc that reaches
            // it. Where the walk stops at a saddle (a neck and a chest bump
            // leave as two singles; a biped's pelvis), the unpaired tips
            // hanging from it that are at least half as long as the
            // longest paired limb (and a quarter of its weight: a tip that
            // is far in space but barely rises in the field is a flap):
            // short bumps leave the body where it is thick and are not
            // heads.
            let mut far = Vec::new();
            if let (Some(&m), Some(&axis_arc)) = (sym.axis_nodes.last(), sym.axis_arcs.last()) {
                if m != n && deg[m] == 1 {
                    far.push((m, axis_arc));
                } else if m != n {
                    let reach = |node: usize, arc: usize| {
                        let a = &s.arcs[arc];
                        let o = if a.from == node { a.to } else { a.from };
                        (o, vec3::dist(pos(node), pos(o)))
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
                    // Two such tips as long as each other (within a
                    // quarter) are a pair of legs the weights did not pair
                    // (the source's own leg weighs most of the field:
                    // magicarticulate_pig's hind feet, 0.53 and 0.08), not
                    // a head or a tail, which is alone at its end.
                    let alike = |x: &(usize, usize, f64)| {
                        tips_here
                            .iter()
                            .any(|y| y.1 != x.1 && (x.2 - y.2).abs() <= 0.25 * x.2.max(y.2))
                    };
                    far.extend(
                        tips_here
                            .iter()
                            .filter(|x| !alike(x))
                            .map(|&(o, k, _)| (o, k)),
                    );
                }
            }
            far_end.push(far);
            (sym.mirror.len(), sym.axis_nodes.len())
        })
        .collect();
    let mut best = (0usize, 0usize);
    let mut ends = Vec::new();
    for (k, (&n, &score)) in tips.iter().zip(&scores).enumerate() {
        if score > best {
            best = score;
            ends.clear();
        }
        if score == best {
            // Both ends of the walk's axis.
            let root = tip_arc(s, n).map(|a| (n, a));
            for m in root.into_iter().chain(far_end[k].iter().copied()) {
                if !ends.iter().any(|e: &(usize, usize)| e.0 == m.0) {
                    ends.push(m);
                }
            }
        }
    }
    ends.sort_unstable();
    (ends, best.0)
}

/// Finds the head among the ends of the symmetry axis (see the module doc).
pub fn find_head(input: &MorphologyInput<'_>, opts: &MorphologyOptions) -> HeadReport {
    let s = input.simplified;
    let pos = |n: usize| (input.node_position)(s.nodes[n].members[0]);
    let candidate = |n: usize, arc: Option<usize>| -> HeadCandidate {
        let Some(arc) = arc.or_else(|| tip_arc(s, n)) else {
            return HeadCandidate {
                node: n,
                thickness: 0.0,
                branch: 0.0,
            };
        };
        let (lo, hi) = span(input.graph, s, arc);
        let from_tip = |t: f64| {
            if s.arcs[arc].from == n {
                lo + t * (hi - lo)
            } else {
                hi - t * (hi - lo)
            }
        };
        let lens: Vec<f64> = [0.25, 0.5, 0.75]
            .iter()
            .filter_map(|&t| contour_on(input, arc, from_tip(t)).map(|c| c.1))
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
    };
    let (ends, mirror_pairs) = best_axes(input);
    if opts.head == HeadChoice::Source {
        return HeadReport {
            node: input.source,
            position: pos(input.source),
            how: "user",
            confidence: 1.0,
            candidates: vec![candidate(input.source, None)],
            mirror_pairs,
        };
    }
    if mirror_pairs == 0 || ends.is_empty() {
        return HeadReport {
            node: input.source,
            position: pos(input.source),
            how: "none",
            confidence: 0.0,
            candidates: Vec::new(),
            mirror_pairs,
        };
    }
    let mut candidates: Vec<HeadCandidate> = ends
        .into_iter()
        .map(|(n, a)| candidate(n, Some(a)))
        .collect();
    // Thickest first; ties: the source, then the smaller node.
    candidates.sort_by(|a, b| {
        b.thickness
            .total_cmp(&a.thickness)
            .then((b.node == input.source).cmp(&(a.node == input.source)))
            .then(a.node.cmp(&b.node))
    });
    let confidence = match candidates.get(1) {
        // Nothing was compared: the walk's other end is a saddle (tosca's
        // dog walked from its tail and stopped at the chest).
        None => 0.5,
        Some(second) if candidates[0].thickness > 0.0 => {
            1.0 - second.thickness / candidates[0].thickness
        }
        Some(_) => 0.0,
    };
    let node = candidates[0].node;
    HeadReport {
        node,
        position: pos(node),
        how: "auto",
        confidence,
        candidates,
        mirror_pairs,
    }
}

/// Pelvis and shoulders on the axis, with their limb roots.
#[derive(Clone, Debug)]
struct Frame {
    /// Joints of B and E (generic skeleton ids).
    b: usize,
    e: usize,
    /// Simplified nodes of B and E.
    nb: usize,
    ne: usize,
    /// Limb roots at B and E (joint ids), with their first simplified arcs.
    p: [(usize, usize); 2],
    a: [(usize, usize); 2],
    /// The node at the far end of the axis beyond B, if any.
    tail: Option<usize>,
    /// `|N_P . dos|` and `|N_A . dos|`.
    dot_p: f64,
    dot_a: f64,
    /// The legs' mean direction (root to far end) dotted with `dos`.
    legs_along: f64,
    /// The legs' mean length over `|B - E|`.
    legs_length: f64,
    /// Mirror classes found by the walk.
    pairs: usize,
}

fn joint_of_node(e: &Embedded, n: usize) -> Option<usize> {
    e.joint_node.iter().position(|&x| x == Some(n))
}

/// The far end of a limb's arc hanging from the axis node `node`: the end
/// that is not `node`, else (two saddles of a contracted chain, see
/// [`SymmetryOptions::axis_merge`]) the end off the axis.
fn limb_far(input: &MorphologyInput<'_>, node: usize, arc: usize) -> usize {
    let a = &input.simplified.arcs[arc];
    let axis = &input.embedded.symmetry.axis_nodes;
    if a.from == node || (a.to != node && axis.contains(&a.from)) {
        a.to
    } else {
        a.from
    }
}

/// The contour-centre polyline of a limb's arc from `start` to `end`
/// (position, level), sampled at 32 levels: the field is far from linear
/// along a limb, so joints go at fractions of this line's length.
fn limb_line(
    input: &MorphologyInput<'_>,
    arc: usize,
    start: ([f64; 3], f64),
    end: ([f64; 3], f64),
) -> Vec<([f64; 3], f64)> {
    let mut line = vec![start];
    for k in 1..32 {
        let level = start.1 + (end.1 - start.1) * k as f64 / 32.0;
        if let Some(c) = contour_on(input, arc, level) {
            line.push((c.0, level));
        }
    }
    line.push(end);
    line
}

/// The point (position, level) at fraction `t` of a polyline's length.
fn along(line: &[([f64; 3], f64)], t: f64) -> ([f64; 3], f64) {
    let mut cum = vec![0.0];
    for w in line.windows(2) {
        cum.push(cum.last().copied().unwrap_or(0.0) + vec3::dist(w[0].0, w[1].0));
    }
    let goal = t * cum.last().copied().unwrap_or(0.0);
    let k = cum
        .iter()
        .position(|&c| c >= goal)
        .unwrap_or(0)
        .max(1)
        .min(line.len() - 1);
    let seg = cum[k] - cum[k - 1];
    let u = if seg > 0.0 {
        (goal - cum[k - 1]) / seg
    } else {
        0.0
    };
    (
        vec3::lerp(line[k - 1].0, line[k].0, u),
        line[k - 1].1 + u * (line[k].1 - line[k - 1].1),
    )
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
fn axis_from_head(
    input: &MorphologyInput<'_>,
    sym: &Symmetry,
    head: usize,
) -> (Vec<usize>, Vec<usize>) {
    let mut nodes = sym.axis_nodes.clone();
    let mut arcs = sym.axis_arcs.clone();
    let pos = |n: usize| (input.node_position)(input.simplified.nodes[n].members[0]);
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

fn frame(input: &MorphologyInput<'_>, head: usize) -> Option<Frame> {
    let e = input.embedded;
    let sym = &e.symmetry;
    let (nodes, _) = axis_from_head(input, sym, head);
    let s = input.simplified;
    // Per axis node with a pair of limbs: (node, the two arcs, the arc
    // that continues the axis when a class of three was split).
    let mut with_pair: Vec<(usize, [usize; 2], Option<usize>)> = Vec::new();
    for &n in &nodes {
        if let Some(c) = sym.mirror.iter().find(|c| c.node == n && c.arcs.len() == 2) {
            with_pair.push((n, [c.arcs[0], c.arcs[1]], None));
        } else if let Some(c) = sym
            .rotational
            .iter()
            .find(|c| c.node == n && c.arcs.len() == 3)
        {
            // Two legs and a tail of like weights: the legs are mirror
            // images and the tail lies on their plane of symmetry, so the
            // odd one is the arc whose far end is nearest the bisecting
            // plane of the other two (relative to their distance); the
            // third continues the axis.
            let far = |k: usize| {
                let a = &s.arcs[c.arcs[k]];
                let m = if a.from == n { a.to } else { a.from };
                (input.node_position)(s.nodes[m].members[0])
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
            let pair: Vec<usize> = (0..3).filter(|&k| k != odd).map(|k| c.arcs[k]).collect();
            with_pair.push((n, [pair[0], pair[1]], Some(c.arcs[odd])));
        }
    }
    // The two pairs of longest limbs (the shorter of each pair, from the
    // node to the far end of the limb's arc) are the legs: ears and small
    // bumps pair up too.
    let far_len = |n: usize, k: usize| {
        let m = limb_far(input, n, k);
        vec3::dist(
            (input.node_position)(s.nodes[n].members[0]),
            (input.node_position)(s.nodes[m].members[0]),
        )
    };
    let size =
        |x: &(usize, [usize; 2], Option<usize>)| far_len(x.0, x.1[0]).min(far_len(x.0, x.1[1]));
    let mut by_size: Vec<usize> = (0..with_pair.len()).collect();
    by_size.sort_by(|&x, &y| {
        size(&with_pair[y])
            .total_cmp(&size(&with_pair[x]))
            .then(x.cmp(&y))
    });
    if by_size.len() < 2 {
        return None;
    }
    let (i_e, i_b) = (by_size[0].min(by_size[1]), by_size[0].max(by_size[1]));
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
    let tail = match odd {
        Some(k) => {
            let arc = &s.arcs[k];
            Some(if arc.from == nb { arc.to } else { arc.from })
        }
        None => nodes
            .last()
            .copied()
            .filter(|&t| t != nb && nodes.iter().position(|&x| x == nb) < Some(nodes.len() - 1)),
    };
    let at = |j: usize| e.skeleton.joints()[j].position;
    let dos = unit(vec3::sub(at(b), at(ej)));
    let normal = |o: usize, x: usize, y: usize| {
        unit(vec3::cross(
            vec3::sub(at(x), at(o)),
            vec3::sub(at(y), at(o)),
        ))
    };
    // The legs' cue for bipeds: their mean direction (root to far end)
    // along the spine, and their length over the spine's.
    let far_at = |k: usize| (input.node_position)(s.nodes[limb_far(input, nb, k)].members[0]);
    let (d0, d1) = (
        vec3::sub(far_at(p[0].1), at(p[0].0)),
        vec3::sub(far_at(p[1].1), at(p[1].0)),
    );
    let legs_along = vec3::dot(unit(vec3::add(d0, d1)), dos);
    let spine = vec3::dist(at(b), at(ej));
    let legs_length = if spine > 0.0 {
        0.5 * (vec3::norm(d0) + vec3::norm(d1)) / spine
    } else {
        0.0
    };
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
        pairs: sym.mirror.len(),
    })
}

/// The legs of a biped: their mean direction (root to far end) runs down
/// the spine (`>= 0.8` along `dos`: a quadruped's legs are across it,
/// 0.06-0.45 on the shared quadrupeds; a hand's "legs" point back, -0.62)
/// and they are at least half as long as the spine (a penguin's feet are
/// not). [`classify`] asks it of every biped; it also decides alone, with
/// exactly the two mirror classes of the arms and the legs (a scorpion's
/// many pairs are not a biped), when the seed's shoulder triangle
/// misleads: arms in a T pose leave E, A1 and A2 nearly on one line, so
/// its normal follows the chest's shape (alec_homer 0.97, cragl_pjump
/// 0.99), and a wide stance tilts the pelvis's (briceno_pdance 0.52).
fn upright(f: &Frame) -> bool {
    f.legs_along >= 0.8 && f.legs_length >= 0.5
}

/// The class and the two dot products (pelvis, shoulders), the axis walked
/// from `head` (a simplified node).
pub fn classify(
    input: &MorphologyInput<'_>,
    head: usize,
    opts: &MorphologyOptions,
) -> (Class, Option<(f64, f64)>) {
    match frame(input, head) {
        None => (Class::Other, None),
        Some(f) => (classify_frame(&f, opts), Some((f.dot_p, f.dot_a))),
    }
}

/// The class of a frame (see [`classify`]).
fn classify_frame(f: &Frame, opts: &MorphologyOptions) -> Class {
    let t = opts.threshold;
    if f.dot_p > t && f.dot_a > t && f.legs_length >= 0.1 {
        Class::Quadruped
    } else if upright(f) && ((f.dot_p < t && f.dot_a < t) || f.pairs == 2) {
        Class::Biped
    } else {
        Class::Other
    }
}

/// An editable joint.
#[derive(Clone, Debug)]
struct Ej {
    pos: [f64; 3],
    level: f64,
    old: Option<usize>,
    name: Option<String>,
    side: Side,
    twin: Option<usize>,
}

/// The generic skeleton as an undirected graph whose edges are the old
/// bones, each a chain of editable joints (template joints subdivide them).
struct Edit {
    joints: Vec<Ej>,
    /// Per old bone (parent, child): its chain from parent to child.
    chains: Vec<((usize, usize), Vec<usize>)>,
}

impl Edit {
    fn new(input: &MorphologyInput<'_>) -> Edit {
        let sk = &input.embedded.skeleton;
        let joints = sk
            .joints()
            .iter()
            .enumerate()
            .map(|(i, j)| Ej {
                pos: j.position,
                level: match j.origin {
                    JointOrigin::ArcLevel { level, .. } => level,
                    JointOrigin::Node { node } => input.simplified.nodes[node].value,
                    JointOrigin::Template => f64::NAN,
                },
                old: Some(i),
                name: None,
                side: Side::Center,
                twin: j.twin.map(JointId::idx),
            })
            .collect();
        let chains = sk
            .bones()
            .into_iter()
            .map(|(p, c)| ((p.idx(), c.idx()), vec![p.idx(), c.idx()]))
            .collect();
        Edit { joints, chains }
    }

    fn neighbours(&self, x: usize) -> Vec<usize> {
        let mut out = Vec::new();
        for (_, c) in &self.chains {
            for w in c.windows(2) {
                if w[0] == x {
                    out.push(w[1]);
                } else if w[1] == x {
                    out.push(w[0]);
                }
            }
        }
        out.sort_unstable();
        out
    }

    /// The path from x to y (both included), or empty.
    fn path(&self, x: usize, y: usize) -> Vec<usize> {
        let mut prev = vec![usize::MAX; self.joints.len()];
        let mut queue = std::collections::VecDeque::from([x]);
        prev[x] = x;
        while let Some(u) = queue.pop_front() {
            if u == y {
                break;
            }
            for v in self.neighbours(u) {
                if prev[v] == usize::MAX {
                    prev[v] = u;
                    queue.push_back(v);
                }
            }
        }
        if prev[y] == usize::MAX {
            return Vec::new();
        }
        let mut p = vec![y];
        while *p.last().expect("non-empty") != x {
            p.push(prev[*p.last().expect("non-empty")]);
        }
        p.reverse();
        p
    }

    /// Inserts a joint between two adjacent joints.
    fn insert(&mut self, x: usize, y: usize, j: Ej) -> usize {
        let id = self.joints.len();
        self.joints.push(j);
        for (_, c) in &mut self.chains {
            if let Some(k) = c
                .windows(2)
                .position(|w| (w[0] == x && w[1] == y) || (w[0] == y && w[1] == x))
            {
                c.insert(k + 1, id);
                return id;
            }
        }
        id
    }

    /// Inserts a joint at `level` on the path from x to y, between the two
    /// path joints whose levels bracket it (the first pair when none does).
    fn insert_on_path(&mut self, x: usize, y: usize, j: Ej) -> Option<usize> {
        let p = self.path(x, y);
        if p.len() < 2 {
            return None;
        }
        let l = j.level;
        let k = p
            .windows(2)
            .position(|w| {
                let (a, b) = (self.joints[w[0]].level, self.joints[w[1]].level);
                (a.min(b) <= l && l <= a.max(b)) || a.is_nan() || b.is_nan()
            })
            .unwrap_or(0);
        Some(self.insert(p[k], p[k + 1], j))
    }

    /// Joints reachable from `start` without passing `stop`.
    fn subtree(&self, start: usize, stop: usize) -> Vec<usize> {
        let mut seen = vec![false; self.joints.len()];
        seen[stop] = true;
        seen[start] = true;
        let mut out = vec![start];
        let mut k = 0;
        while k < out.len() {
            for v in self.neighbours(out[k]) {
                if !seen[v] {
                    seen[v] = true;
                    out.push(v);
                }
            }
            k += 1;
        }
        out
    }
}

/// A template applied to the generic skeleton.
#[derive(Clone, Debug, PartialEq)]
pub struct Templated {
    /// The new embedding (template joints have no node and no arc).
    pub embedded: Embedded,
    /// Old joint id -> new joint id.
    pub old_to_new: Vec<JointId>,
    /// Per old joint, the old bones leaving it (or the bone to its parent
    /// for a leaf), each as the chain of new joints from old joint outwards.
    bones_of: Vec<Vec<Vec<usize>>>,
}

impl Templated {
    /// Moves weights given on the generic skeleton's joints onto the new
    /// skeleton (see the module doc); `positions` has one entry per row.
    pub fn rebind(&self, weights: &mut [Vec<(JointId, f64)>], positions: &[[f64; 3]]) {
        let sk = &self.embedded.skeleton;
        let at = |j: usize| sk.joints()[j].position;
        for (row, &p) in weights.iter_mut().zip(positions) {
            let mut out: BTreeMap<JointId, f64> = BTreeMap::new();
            for &(j, w) in row.iter() {
                let nj = self.old_to_new.get(j.idx()).copied().unwrap_or(j);
                let mut best = (f64::INFINITY, nj);
                for chain in self.bones_of.get(j.idx()).into_iter().flatten() {
                    for pair in chain.windows(2) {
                        let d = crate::skin::point_segment_distance(p, at(pair[0]), at(pair[1]));
                        let (x, y) = (JointId(pair[0] as u32), JointId(pair[1] as u32));
                        let parent_end = if sk.joint(y).parent == Some(x) { x } else { y };
                        if d < best.0 {
                            best = (d, parent_end);
                        }
                    }
                }
                *out.entry(best.1).or_insert(0.0) += w;
            }
            *row = out.into_iter().collect();
        }
    }
}

/// Applies the template of `class` (see the module doc) to the generic
/// skeleton; `None` when B and E are not found.
///
/// # Errors
/// [`SkeletonError`] if the result is not a valid tree (a bug).
pub fn apply_template(
    input: &MorphologyInput<'_>,
    head: usize,
    class: Class,
    opts: &MorphologyOptions,
) -> Result<Option<(Templated, Option<Reveret>)>, SkeletonError> {
    let Some(f) = frame(input, head) else {
        return Ok(None);
    };
    let e = input.embedded;
    let s = input.simplified;
    let mut ed = Edit::new(input);
    let at = |ed: &Edit, j: usize| ed.joints[j].pos;
    let (b, ej) = (f.b, f.e);
    let head_joint = joint_of_node(e, head);
    let quad = class == Class::Quadruped;
    let pb = at(&ed, b);
    let pe = at(&ed, ej);
    let dos = unit(vec3::sub(pb, pe));
    let up_from =
        |o: [f64; 3], x: [f64; 3], y: [f64; 3]| unit(vec3::add(vec3::sub(o, x), vec3::sub(o, y)));
    let h_b = up_from(pb, at(&ed, f.p[0].0), at(&ed, f.p[1].0));
    let h_e = up_from(pe, at(&ed, f.a[0].0), at(&ed, f.a[1].0));
    let cast = |o: [f64; 3], d: [f64; 3]| (input.cast)(o, d);
    let tj = |pos: [f64; 3], level: f64, name: &str| Ej {
        pos,
        level,
        old: None,
        name: Some(name.to_string()),
        side: Side::Center,
        twin: None,
    };
    // Orientation: up, forward, left.
    let tip_pos = |limb: (usize, usize)| -> [f64; 3] {
        // The far end of the limb's first arc, as a mesh vertex.
        let n = limb_far(input, if f.p.contains(&limb) { f.nb } else { f.ne }, limb.1);
        (input.node_position)(s.nodes[n].members[0])
    };
    let (up, forward) = if quad {
        let up = unit(vec3::add(h_b, h_e));
        let fwd = vec3::scale(dos, -1.0);
        (up, fwd)
    } else {
        let up = vec3::scale(dos, -1.0);
        // The pelvis triangle is nearly flat (B between the hips), so its
        // normal leans along the spine (|N_P . dos| up to 0.5 on the shared
        // bipeds): only its part across the spine is a facing. Its sign:
        // the feet point forward, from the ankle (85 % of the leg's
        // contour-centre line, where the template puts it) to the leg's
        // tip. From the hip instead, the legs' drop along the spine
        // decided the sign (tosca_michael0 and briceno_pdance faced
        // backwards), and splayed feet (puppeteer_spiderman's toes are
        // 0.009 ahead of its hips, 0.039 of its ankles) left it to noise.
        let n = unit(vec3::cross(
            vec3::sub(at(&ed, f.p[0].0), pb),
            vec3::sub(at(&ed, f.p[1].0), pb),
        ));
        let n = unit(vec3::sub(n, vec3::scale(up, vec3::dot(n, up))));
        let foot = |(root, arc): (usize, usize)| -> [f64; 3] {
            let far = limb_far(input, f.nb, arc);
            let tip = tip_pos((root, arc));
            let Some(fj) = joint_of_node(e, far) else {
                return vec3::sub(tip, at(&ed, root));
            };
            let (lo, hi) = span(input.graph, s, arc);
            let l_end = ed.joints[fj].level;
            let l_end = if l_end.is_finite() {
                l_end
            } else if far == s.arcs[arc].to {
                hi
            } else {
                lo
            };
            let line = limb_line(
                input,
                arc,
                (at(&ed, root), ed.joints[root].level),
                (at(&ed, fj), l_end),
            );
            vec3::sub(tip, along(&line, 0.5).0)
        };
        let cue: f64 = f.p.iter().map(|&l| vec3::dot(foot(l), n)).sum();
        (up, if cue >= 0.0 { n } else { vec3::scale(n, -1.0) })
    };
    let left = unit(vec3::cross(up, forward));
    let side_of = |ed: &Edit, j: usize, o: [f64; 3]| vec3::dot(vec3::sub(at(ed, j), o), left);
    // Order each limb pair as (left, right).
    let order = |ed: &Edit, pair: [(usize, usize); 2], o: [f64; 3]| {
        if side_of(ed, pair[0].0, o) >= side_of(ed, pair[1].0, o) {
            pair
        } else {
            [pair[1], pair[0]]
        }
    };
    let legs = order(&ed, f.p, pb);
    let arms = order(&ed, f.a, pe);
    let sides = [(Side::Left, ".L"), (Side::Right, ".R")];
    let (fb, fe) = (ed.joints[b].level, ed.joints[ej].level);
    // D_B: the back surface above B along H_B.
    let d_b = cast(pb, h_b).unwrap_or(pb);

    // Limbs (both templates): named chain, knee/ankle or elbow/wrist.
    let limb_names: [&[&str]; 2] = if quad {
        [
            &["thigh", "knee", "ankle", "foot"],
            &["upper_arm", "elbow", "wrist", "front_foot"],
        ]
    } else {
        [
            &["hip", "knee", "ankle", "toe_end"],
            &["shoulder", "elbow", "wrist", "hand_end"],
        ]
    };
    let mut twin_pairs: Vec<(usize, usize)> = Vec::new();
    for (k, (pair, centre)) in [(legs, b), (arms, ej)].into_iter().enumerate() {
        let names = limb_names[k];
        let mut made: [Vec<usize>; 2] = [Vec::new(), Vec::new()];
        let mut fars: [Option<usize>; 2] = [None, None];
        for (i, &(root, arc)) in pair.iter().enumerate() {
            let (side, suffix) = sides[i];
            // The far node of the arc: a tip or a further saddle.
            let a = &s.arcs[arc];
            let far = limb_far(input, if k == 0 { f.nb } else { f.ne }, arc);
            let far_joint = joint_of_node(e, far);
            fars[i] = far_joint;
            let (lo, hi) = span(input.graph, s, arc);
            let l_root = ed.joints[root].level;
            let l_far = if far == a.to { hi } else { lo };
            ed.joints[root].name = Some(format!("{}{suffix}", names[0]));
            if let Some(fj) = far_joint {
                let tip = s.degrees()[far] == 1;
                ed.joints[fj].name = Some(if tip {
                    format!("{}{suffix}", names[3])
                } else {
                    format!("{}{suffix}", names[2])
                });
                let fractions: &[(f64, usize)] = if tip {
                    &[(0.5, 1), (0.85, 2)]
                } else {
                    &[(0.5, 1)]
                };
                let l_end = ed.joints[fj].level;
                let l_end = if l_end.is_finite() { l_end } else { l_far };
                let line = limb_line(input, arc, (at(&ed, root), l_root), (at(&ed, fj), l_end));
                for &(t, nk) in fractions {
                    let (pos, level) = along(&line, t);
                    let mut j = tj(pos, level, &format!("{}{suffix}", names[nk]));
                    j.side = side;
                    if let Some(id) = ed.insert_on_path(root, fj, j) {
                        made[i].push(id);
                    }
                }
            }
            // The joint the limb hangs from: B or E, or another saddle of
            // a contracted chain (an arm at the neck); the limb's side
            // stops there, not only at the centre.
            let near = if far == a.from { a.to } else { a.from };
            let attach = joint_of_node(e, near).unwrap_or(centre);
            for x in ed.subtree(root, attach) {
                ed.joints[x].side = side;
            }
        }
        if made[0].len() == made[1].len() {
            twin_pairs.extend(made[0].iter().copied().zip(made[1].iter().copied()));
        }
        // The limb roots and ends are twins too (the embedding may have
        // missed them when the weights differ).
        twin_pairs.push((pair[0].0, pair[1].0));
        if let [Some(x), Some(y)] = fars {
            twin_pairs.push((x, y));
        }
    }

    let mut spine_new: Vec<usize> = Vec::new();
    let axis_arcs = axis_from_head(input, &e.symmetry, head).1;
    let on_axis = |level: f64| -> Option<[f64; 3]> {
        axis_arcs.iter().find_map(|&k| {
            let (lo, hi) = span(input.graph, s, k);
            (lo <= level && level <= hi)
                .then(|| contour_on(input, k, level).map(|c| c.0))
                .flatten()
        })
    };
    if quad {
        // Pelvis to the back, hips M_i.
        ed.joints[b].pos = vec3::lerp(pb, d_b, opts.back);
        let mut hips = Vec::new();
        for (i, &(side, suffix)) in sides.iter().enumerate() {
            let (p, _) = legs[i];
            let mid = vec3::lerp(d_b, at(&ed, p), 0.5);
            let hit = cast(mid, dos).unwrap_or(mid);
            let mut j = tj(vec3::lerp(mid, hit, 0.5), fb, &format!("hip{suffix}"));
            j.side = side;
            hips.push(ed.insert(b, p, j));
        }
        twin_pairs.push((hips[0], hips[1]));
        // Shoulder blades D_i and shoulders N_i.
        let mut blades = Vec::new();
        let mut shoulders = Vec::new();
        for (i, &(side, suffix)) in sides.iter().enumerate() {
            let (a, _) = arms[i];
            let pa = at(&ed, a);
            let surface = cast(pa, h_e).unwrap_or(pa);
            let d = vec3::lerp(pa, surface, opts.back);
            let mut jd = tj(d, fe, &format!("scapula{suffix}"));
            jd.side = side;
            let di = ed.insert(ej, a, jd);
            let mid = vec3::lerp(pa, d, 0.5);
            let hit = cast(mid, vec3::scale(dos, -1.0)).unwrap_or(mid);
            let mut jn = tj(vec3::lerp(mid, hit, 0.5), fe, &format!("shoulder{suffix}"));
            jn.side = side;
            shoulders.push(ed.insert(di, a, jn));
            blades.push(di);
        }
        twin_pairs.push((blades[0], blades[1]));
        twin_pairs.push((shoulders[0], shoulders[1]));
        // Spine C1, C2, C3 (named from the pelvis: spine_1 = C3).
        let c1 = fe + 0.5 * (fb - fe);
        let levels = [
            (c1 + 2.0 * (fb - c1) / 3.0, "spine_1"),
            (c1 + (fb - c1) / 3.0, "spine_2"),
            (c1, "spine_3"),
        ];
        for (l, name) in levels {
            let pos = on_axis(l).unwrap_or_else(|| vec3::lerp(pe, pb, (l - fe) / (fb - fe)));
            if let Some(id) = ed.insert_on_path(ej, b, tj(pos, l, name)) {
                spine_new.push(id);
            }
        }
    } else {
        // Clavicles half way from E to each shoulder.
        let mut clav = Vec::new();
        for (i, &(side, suffix)) in sides.iter().enumerate() {
            let (a, _) = arms[i];
            let mut j = tj(
                vec3::lerp(pe, at(&ed, a), 0.5),
                fe,
                &format!("clavicle{suffix}"),
            );
            j.side = side;
            // On the bone from the joint the arm hangs from (E, or the
            // neck saddle of a contracted chain).
            let parent = ed
                .neighbours(a)
                .into_iter()
                .find(|&x| ed.path(x, ej).len() < ed.path(a, ej).len())
                .unwrap_or(ej);
            clav.push(ed.insert(parent, a, j));
        }
        twin_pairs.push((clav[0], clav[1]));
        for (t, name) in [(1.0 / 3.0, "spine_1"), (2.0 / 3.0, "spine_2")] {
            let l = fb + t * (fe - fb);
            let pos = on_axis(l).unwrap_or_else(|| vec3::lerp(pb, pe, t));
            if let Some(id) = ed.insert_on_path(b, ej, tj(pos, l, name)) {
                spine_new.push(id);
            }
        }
    }
    ed.joints[b].name = Some("pelvis".into());
    ed.joints[ej].name = Some("chest".into());
    // Neck and head between E and the head tip.
    if let Some(hj) = head_joint {
        let fh = ed.joints[hj].level;
        let (tn, th) = if quad { (0.5, 0.8) } else { (0.3, 0.55) };
        // At fractions of the length of the contour-centre line from E to
        // the head tip, as the limbs: with the head as source the field
        // crowds towards the tip (at 60 % of f a biped's head joint sat on
        // the crown, alec_homer 0.99 of 1.0 in height; a cat's head joint
        // on its head_end).
        let mut line: Vec<([f64; 3], f64)> = vec![(pe, fe)];
        for k in 1..32 {
            let l = fe + (fh - fe) * k as f64 / 32.0;
            if let Some(c) = on_axis(l) {
                line.push((c, l));
            }
        }
        line.push((at(&ed, hj), fh));
        let cum: Vec<f64> = line
            .iter()
            .scan((0.0, None::<[f64; 3]>), |st, &(p, _)| {
                st.0 += st.1.map_or(0.0, |q| vec3::dist(p, q));
                st.1 = Some(p);
                Some(st.0)
            })
            .collect();
        let along = |t: f64| -> Option<([f64; 3], f64)> {
            let total = *cum.last()?;
            let goal = t * total;
            let k = cum.iter().position(|&c| c >= goal)?.max(1);
            let seg = cum[k] - cum[k - 1];
            let u = if seg > 0.0 {
                (goal - cum[k - 1]) / seg
            } else {
                0.0
            };
            Some((
                vec3::lerp(line[k - 1].0, line[k].0, u),
                line[k - 1].1 + u * (line[k].1 - line[k - 1].1),
            ))
        };
        for (t, name) in [(tn, "neck"), (th, "head")] {
            let (pos, l) = along(t).unwrap_or_else(|| {
                let l = fe + t * (fh - fe);
                (
                    on_axis(l).unwrap_or_else(|| vec3::lerp(pe, at(&ed, hj), t)),
                    l,
                )
            });
            ed.insert_on_path(ej, hj, tj(pos, l, name));
        }
        ed.joints[hj].name = Some("head_end".into());
        // Other joints between E and the head tip.
        let path = ed.path(ej, hj);
        let mut k = 0;
        let mut after_head = false;
        for &x in &path[1..path.len().saturating_sub(1)] {
            if ed.joints[x].name.as_deref() == Some("head") {
                after_head = true;
            } else if ed.joints[x].name.is_none() {
                k += 1;
                ed.joints[x].name =
                    Some(format!("{}_{k}", if after_head { "head" } else { "neck" }));
            }
        }
    }
    // Unnamed joints between B and E: more spine joints.
    let path = ed.path(b, ej);
    let mut k = spine_new.len();
    for &x in &path[1..path.len().saturating_sub(1)] {
        if ed.joints[x].name.is_none() {
            k += 1;
            ed.joints[x].name = Some(format!("spine_{k}"));
        }
    }
    // Tail: the axis beyond B.
    if let Some(tail_node) = f.tail
        && let Some(tj_) = joint_of_node(e, tail_node)
    {
        let path = ed.path(b, tj_);
        for (k, &x) in path[1..].iter().enumerate() {
            ed.joints[x].name = Some(format!("tail_{}", k + 1));
        }
    }
    // Twins from the template; sides of every other mirror pair.
    for (x, y) in twin_pairs {
        // Former partners lose their twin, so that twins stay mutual.
        for (a, b) in [(x, y), (y, x)] {
            if let Some(z) = ed.joints[a].twin
                && z != b
                && ed.joints[z].twin == Some(a)
            {
                ed.joints[z].twin = None;
            }
        }
        ed.joints[x].twin = Some(y);
        ed.joints[y].twin = Some(x);
    }
    let sk = &e.skeleton;
    for (i, j) in sk.joints().iter().enumerate() {
        if let Some(t) = j.twin
            && ed.joints[i].side == Side::Center
        {
            let o = pe;
            let (si, st) = (side_of(&ed, i, o), side_of(&ed, t.idx(), o));
            ed.joints[i].side = if si > st || (si == st && i < t.idx()) {
                Side::Left
            } else {
                Side::Right
            };
        }
    }
    // Generic names for the rest, with the side.
    let mut counts: BTreeMap<&'static str, usize> = BTreeMap::new();
    for x in 0..ed.joints.len() {
        if ed.joints[x].name.is_none() {
            let (base, suffix) = match ed.joints[x].side {
                Side::Left => ("extra", ".L"),
                Side::Right => ("extra", ".R"),
                Side::Center => ("extra", ""),
            };
            let c = counts.entry(suffix).or_insert(0);
            *c += 1;
            ed.joints[x].name = Some(format!("{base}_{c}{suffix}"));
        }
    }

    // Reveret figures (see the module doc).
    let reveret = quad
        .then(|| {
            let foot = |node: usize, arc: usize| limb_foot(input, node, arc, up);
            // Left then right, so that the two diagonals cross.
            let hind = [foot(f.nb, legs[0].1)?, foot(f.nb, legs[1].1)?];
            let front = [foot(f.ne, arms[0].1)?, foot(f.ne, arms[1].1)?];
            let ground_up = unit(vec3::cross(
                vec3::sub(front[0], hind[1]),
                vec3::sub(front[1], hind[0]),
            ));
            let centre = vec3::scale(
                vec3::add(vec3::add(hind[0], hind[1]), vec3::add(front[0], front[1])),
                0.25,
            );
            let up = match vec3::dot(ground_up, vec3::sub(pb, centre)) {
                d if d > 0.0 => ground_up,
                d if d < 0.0 => vec3::scale(ground_up, -1.0),
                _ => up,
            };
            let height = |x: [f64; 3], feet: &[[f64; 3]; 2]| {
                vec3::dot(x, up) - 0.5 * (vec3::dot(feet[0], up) + vec3::dot(feet[1], up))
            };
            let spine_length = vec3::dist(pb, pe);
            // The top of the back at the withers (the croup): the highest
            // of the surface points straight above E (B) and above points
            // up to a quarter of the spine from it towards B (E), on the
            // back (the neck and a raised tail are beyond).
            let top = |o: [f64; 3], towards: [f64; 3]| {
                let along = unit(vec3::sub(towards, o));
                (0..=4)
                    .map(|k| vec3::add(o, vec3::scale(along, k as f64 / 16.0 * spine_length)))
                    .filter_map(|p| cast(p, up))
                    .max_by(|x, y| vec3::dot(*x, up).total_cmp(&vec3::dot(*y, up)))
                    .unwrap_or(o)
            };
            let withers = top(pe, pb);
            let croup = top(pb, pe);
            (spine_length > 0.0).then(|| Reveret {
                spine_length,
                spine_tilt: height(withers, &front) / spine_length,
                legs_height: height(croup, &hind) / spine_length,
            })
        })
        .flatten();

    Ok(Some((finish(input, ed, b, opts, class)?, reveret)))
}

/// The foot of a limb hanging from the axis node `node` by `arc`: of the
/// tips beyond the arc's far end ([`limb_far`]), the lowest along `up` (a
/// tail that hangs from a leg's arc is not its foot).
fn limb_foot(
    input: &MorphologyInput<'_>,
    node: usize,
    arc: usize,
    up: [f64; 3],
) -> Option<[f64; 3]> {
    let s = input.simplified;
    let deg = s.degrees();
    let pos = |n: usize| (input.node_position)(s.nodes[n].members[0]);
    let a = &s.arcs[arc];
    let start = limb_far(input, node, arc);
    // Neither back through the arc nor through the node (on a contracted
    // chain the arc's near end is another axis node).
    let mut seen = vec![false; s.nodes.len()];
    seen[node] = true;
    seen[if start == a.to { a.from } else { a.to }] = true;
    seen[start] = true;
    let mut stack = vec![start];
    let mut best: Option<(f64, [f64; 3])> = None;
    while let Some(n) = stack.pop() {
        if deg[n] == 1 {
            let p = pos(n);
            let d = -vec3::dot(p, up);
            if best.is_none_or(|(x, _)| d > x) {
                best = Some((d, p));
            }
        }
        for x in &s.arcs {
            let m = if x.from == n {
                x.to
            } else if x.to == n {
                x.from
            } else {
                continue;
            };
            if !seen[m] {
                seen[m] = true;
                stack.push(m);
            }
        }
    }
    best.map(|b| b.1)
}

/// Mixamo's name for a semantic biped name.
fn mixamo(name: &str) -> String {
    let (base, side) = match name.rsplit_once('.') {
        Some((b, "L")) => (b, "Left"),
        Some((b, "R")) => (b, "Right"),
        _ => (name, ""),
    };
    let m = match base {
        "pelvis" => "Hips".to_string(),
        "spine_1" => "Spine".into(),
        "spine_2" => "Spine1".into(),
        "chest" => "Spine2".into(),
        "neck" => "Neck".into(),
        "head" => "Head".into(),
        "head_end" => "HeadTop_End".into(),
        "clavicle" => format!("{side}Shoulder"),
        "shoulder" => format!("{side}Arm"),
        "elbow" => format!("{side}ForeArm"),
        "wrist" => format!("{side}Hand"),
        "hand_end" => format!("{side}Hand_End"),
        "hip" => format!("{side}UpLeg"),
        "knee" => format!("{side}Leg"),
        "ankle" => format!("{side}Foot"),
        "toe_end" => format!("{side}Toe_End"),
        _ => format!("{side}{base}"),
    };
    format!("mixamorig:{m}")
}

/// Breadth-first from the pelvis: the new skeleton.
fn finish(
    input: &MorphologyInput<'_>,
    ed: Edit,
    root: usize,
    opts: &MorphologyOptions,
    class: Class,
) -> Result<Templated, SkeletonError> {
    let n = ed.joints.len();
    let mut order = vec![root];
    let mut parent = vec![usize::MAX; n];
    let mut seen = vec![false; n];
    seen[root] = true;
    let mut k = 0;
    while k < order.len() {
        for v in ed.neighbours(order[k]) {
            if !seen[v] {
                seen[v] = true;
                parent[v] = order[k];
                order.push(v);
            }
        }
        k += 1;
    }
    let mut new_id = vec![usize::MAX; n];
    for (i, &x) in order.iter().enumerate() {
        new_id[x] = i;
    }
    let old = &input.embedded;
    let mut used = std::collections::HashSet::new();
    let mut joints = Vec::with_capacity(order.len());
    for &x in &order {
        let j = &ed.joints[x];
        let mut name = j.name.clone().unwrap_or_else(|| format!("joint_{x}"));
        if opts.names == NameStyle::Mixamo && class == Class::Biped {
            name = mixamo(&name);
        }
        let base = name.clone();
        let mut c = 1;
        while !used.insert(name.clone()) {
            c += 1;
            name = format!("{base}_{c}");
        }
        joints.push(Joint {
            name,
            position: j.pos,
            parent: (parent[x] != usize::MAX).then(|| JointId(new_id[parent[x]] as u32)),
            origin: match j.old {
                Some(o) => old.skeleton.joints()[o].origin.clone(),
                None => JointOrigin::Template,
            },
            twin: j
                .twin
                .filter(|&t| new_id[t] != usize::MAX)
                .map(|t| JointId(new_id[t] as u32)),
            side: j.side,
        });
    }
    let skeleton = Skeleton::new(joints)?;
    let joint_node = order
        .iter()
        .map(|&x| ed.joints[x].old.and_then(|o| old.joint_node[o]))
        .collect();
    let joint_arc = order
        .iter()
        .map(|&x| ed.joints[x].old.and_then(|o| old.joint_arc[o]))
        .collect();
    let old_n = old.skeleton.len();
    let old_to_new: Vec<JointId> = (0..old_n).map(|o| JointId(new_id[o] as u32)).collect();
    // Old bones of each old joint, as chains of new ids from that joint.
    let mut bones_of: Vec<Vec<Vec<usize>>> = vec![Vec::new(); old_n];
    for ((p, c), chain) in &ed.chains {
        let ids: Vec<usize> = chain.iter().map(|&x| new_id[x]).collect();
        bones_of[*p].push(ids.clone());
        if old.skeleton.children(JointId(*c as u32)).is_empty() {
            bones_of[*c].push(ids.into_iter().rev().collect());
        }
    }
    Ok(Templated {
        embedded: Embedded {
            skeleton,
            symmetry: old.symmetry.clone(),
            joint_node,
            joint_arc,
            dropped_joints: old.dropped_joints,
            pulled_inside: old.pulled_inside,
        },
        old_to_new,
        bones_of,
    })
}

/// The whole stage: head, class, template, proportions. `head` is the
/// head found by [`find_head`] (on this input).
///
/// # Errors
/// [`SkeletonError`] if the template breaks the tree (a bug).
pub fn morphology(
    input: &MorphologyInput<'_>,
    head: HeadReport,
    opts: &MorphologyOptions,
) -> Result<(Morphology, Option<Templated>), SkeletonError> {
    let (class, dots) = classify(input, head.node, opts);
    let which = match opts.template {
        Template::Auto => class,
        Template::Quadruped => Class::Quadruped,
        Template::Biped => Class::Biped,
        Template::None => Class::Other,
    };
    let (templated, reveret) = if which == Class::Other {
        // Proportions without the template: measured on a quadruped frame.
        match apply_template(input, head.node, Class::Quadruped, opts)? {
            Some((_, r)) => (None, r),
            None => (None, None),
        }
    } else {
        match apply_template(input, head.node, which, opts)? {
            Some((t, r)) => (Some(t), r),
            None => (None, None),
        }
    };
    Ok((
        Morphology {
            class,
            dot_pelvis: dots.map(|d| d.0),
            dot_shoulders: dots.map(|d| d.1),
            head,
            template: match (&templated, which) {
                (Some(_), Class::Quadruped) => "quadruped",
                (Some(_), Class::Biped) => "biped",
                _ => "none",
            },
            reveret,
            rerun: false,
            first_pass_seconds: 0.0,
        },
        templated,
    ))
}

/// The first surface point hit by the ray from `origin` along `dir`
/// (Möller-Trumbore over every face; `None` when it leaves the mesh
/// without a hit).
pub fn first_hit(
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    origin: [f64; 3],
    dir: [f64; 3],
) -> Option<[f64; 3]> {
    let mut best = f64::INFINITY;
    for f in faces {
        let [a, b, c] = f.map(|i| positions[i as usize]);
        let e1 = vec3::sub(b, a);
        let e2 = vec3::sub(c, a);
        let p = vec3::cross(dir, e2);
        let det = vec3::dot(e1, p);
        if det.abs() < 1e-300 {
            continue;
        }
        let inv = 1.0 / det;
        let s = vec3::sub(origin, a);
        let u = vec3::dot(s, p) * inv;
        if !(0.0..=1.0).contains(&u) {
            continue;
        }
        let q = vec3::cross(s, e1);
        let v = vec3::dot(dir, q) * inv;
        if v < 0.0 || u + v > 1.0 {
            continue;
        }
        let t = vec3::dot(e2, q) * inv;
        if t > 1e-12 && t < best {
            best = t;
        }
    }
    best.is_finite()
        .then(|| vec3::add(origin, vec3::scale(dir, best)))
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
    fn rays_from_the_centre_hit_the_sphere_once_at_radius_one() {
        let m = crate::shapes::icosphere(1.0, 3);
        // Level-3 icosphere: every face lies within 0.5 % of the unit sphere.
        for k in 0..40 {
            let t = k as f64 * 0.7;
            let dir = unit([t.cos() * (1.3 * t).sin(), (1.3 * t).cos(), t.sin()]);
            let hit = first_hit(m.positions(), m.faces(), [0.0; 3], dir).expect("a hit");
            let r = vec3::norm(hit);
            assert!((0.99..=1.0 + 1e-9).contains(&r), "hit at radius {r}");
            assert!(vec3::dot(unit(hit), dir) > 1.0 - 1e-9, "hit off the ray");
        }
        // From outside, looking away: nothing.
        assert!(first_hit(m.positions(), m.faces(), [3.0, 0.0, 0.0], [1.0, 0.0, 0.0]).is_none());
    }

    #[test]
    fn upright_needs_long_legs_down_the_spine_and_two_pairs() {
        let f = |legs_along: f64, legs_length: f64, pairs: usize| Frame {
            b: 0,
            e: 1,
            nb: 0,
            ne: 1,
            p: [(2, 0), (3, 1)],
            a: [(4, 2), (5, 3)],
            tail: None,
            dot_p: 0.1,
            dot_a: 0.97,
            legs_along,
            legs_length,
            pairs,
        };
        // alec_homer (T pose): legs 0.89 along, 0.56 of the spine.
        let class = |f: &Frame| classify_frame(f, &MorphologyOptions::default());
        assert_eq!(class(&f(0.89, 0.56, 2)), Class::Biped);
        // A quadruped's legs run across the spine.
        assert_eq!(class(&f(0.3, 0.8, 2)), Class::Other);
        // Short feet (a penguin), or many pairs (a scorpion).
        assert_eq!(class(&f(0.95, 0.3, 2)), Class::Other);
        assert_eq!(class(&f(0.96, 1.7, 3)), Class::Other);
        // Legs pointing back at the shoulders are not legs, even when both
        // triangles say biped (a hand).
        let mut hand = f(-0.62, 1.9, 2);
        hand.dot_a = 0.06;
        assert_eq!(class(&hand), Class::Other);
        hand.legs_along = 0.9;
        assert_eq!(class(&hand), Class::Biped);
        // Both triangles across the spine: a quadruped, unless the "legs"
        // are bumps.
        let mut quad = f(0.2, 0.5, 2);
        (quad.dot_p, quad.dot_a) = (0.9, 0.9);
        assert_eq!(class(&quad), Class::Quadruped);
        quad.legs_length = 0.01;
        assert_eq!(class(&quad), Class::Other);
    }

    #[test]
    fn mixamo_names_cover_both_sides() {
        assert_eq!(mixamo("pelvis"), "mixamorig:Hips");
        assert_eq!(mixamo("hip.L"), "mixamorig:LeftUpLeg");
        assert_eq!(mixamo("knee.R"), "mixamorig:RightLeg");
        assert_eq!(mixamo("clavicle.L"), "mixamorig:LeftShoulder");
        assert_eq!(mixamo("shoulder.R"), "mixamorig:RightArm");
        assert_eq!(mixamo("extra_2.L"), "mixamorig:Leftextra_2");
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
