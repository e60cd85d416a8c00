//! Bipeds and quadrupeds (seed chapter 5): from the generic embedded
//! skeleton and the graphs it came from, the head, the class, the animator's
//! template skeleton with semantic joint names, and the Reveret et al. 2005
//! proportions.
//!
//! Place in the pipeline: after [`crate::embed`] (it reads the embedding's
//! symmetry walk and skeleton), before [`crate::skin`] (which binds the
//! templated skeleton through [`Templated::rebind`]). [`crate::rig::rig`]
//! calls [`find_head`], may rerun the earlier stages with the head as the
//! field's source, then calls [`morphology`].
//!
//! ## Contents
//! | module | computes |
//! |---|---|
//! | `head` | [`find_head`]: the ends of the symmetry axis and the thicker one; [`unpaired_tip`] |
//! | `pairs` | limb pairs by geometry where the symmetry walk found fewer than two |
//! | `frame` | the body frame: pelvis B, shoulders E, their limb roots, the tail (seed 5.1) |
//! | `classify` | [`classify()`]: biped, quadruped or other (seed 5.1) |
//! | `template` | [`apply_template`]: the quadruped and biped templates (seed 5.2), [`Templated`] |
//! | `edit` | the generic skeleton as an editable graph of bones the templates subdivide |
//! | `line` | contour-centre polylines and points at a fraction of their length |
//! | `naming` | semantic names, sides, twins, Mixamo names |
//! | `reveret` | the Reveret et al. 2005 proportions (seed table 5.1) |
//! | `raycast` | [`first_hit`]: the surface point a ray meets first |
//!
//! ## Method
//! - **Head** ([`find_head`]): the symmetry walk ([`crate::embed::symmetry`])
//!   is tried from every tip; the walks with the most mirror pairs (then
//!   the longest axis) give the ends of the axis, and the head is the
//!   thicker end (mean contour length along its arc: a tail is a thin
//!   tube, a head is not). A user's head (`HeadChoice::Source`) is taken as
//!   is with confidence 1.
//! - **Field source on the head**: seed 5.1 walks the axis from the source,
//!   so when the automatic source is not the head, [`crate::rig::rig`] runs
//!   the pipeline again with the head as source (the cost is one more
//!   field..embed, reported in [`Morphology::first_pass_seconds`]). Even
//!   when the source is the tail (the walk from it finds the same axis) the
//!   rerun is kept: read from the tail, the classes are the same on the
//!   shared meshes but the proportions move (sumner cat spine tilt /
//!   legs height 0.94 / 0.94 with the rerun, 0.62 / 0.75 without). When
//!   the result is "other" (the thickest end may be a hand: briceno_pdance,
//!   puppeteer_spiderman, the knight), one more pass runs from the tip
//!   least like the others ([`unpaired_tip`]); it is kept, with confidence
//!   0, only when it classifies. A head of confidence below 0.1 is a
//!   guess too: when neither its rerun nor the retry classifies, the first
//!   pass is kept (with a warning), as a near-tie of thicknesses falls
//!   either way between the direct and the proxy path.
//! - **Class** ([`classify()`], seed 5.1): the pelvis B and the shoulders E
//!   are the axis nodes of the two pairs of longest limbs; the normals of
//!   the limb-root triangles against the spine `dos = unit(B - E)` tell a
//!   quadruped (both across) from a biped (both along, with legs down the
//!   spine).
//! - **Templates** ([`apply_template`], seed 5.2): the quadruped's pelvis
//!   and shoulder blades move towards the back surface, hips and shoulders
//!   are cast between them and the limbs; a biped gets clavicles and two
//!   spine joints; both get knees and ankles (elbows and wrists), neck and
//!   head at fractions of contour-centre lines.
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
//! - **Reveret et al. 2005** (seed table 5.1), quadrupeds only: spine
//!   length, spine tilt (withers over the front feet) and legs height
//!   (croup over the hind feet), each over the spine length.
//! - **Skin**: template joints have no arc; [`Templated::rebind`] moves
//!   each vertex's weight from an old joint to the joint at the parent end
//!   of the nearest piece of the old bone it was bound to, so the sweep's
//!   binding (and the heat weights seeded by it) use the new joints.
//!
//! Conventions: positions in the mesh's coordinates; node and arc ids are
//! those of the simplified graph unless named "original". Template joints
//! have [`JointOrigin::Template`](crate::skeleton::JointOrigin::Template), no node and no arc; the root of a
//! templated skeleton is the pelvis.
//!
//! Errors: nothing here fails on a strange shape: without B and E the class
//! is "other" and the generic skeleton stays; a ray that misses the surface
//! leaves the joint where it started. Only a template that breaks the tree
//! (a bug) returns [`SkeletonError`].
//!
//! Limb pairs: the embedding's symmetry walk's mirror classes; where it
//! finds fewer than two (and no rotational class), the pairs are read from
//! the nodes' positions (`pairs.rs`: the walk needs subtrees of exactly the
//! same shape, which hands with loops and clothed characters do not have).
//! Known limits: a head found on a foot (adventurer of the artist-rigged
//! set) gives no frame; odedstein_armadillo's ears pair, not its arms.
//!
//! | option | default | effect |
//! |---|---|---|
//! | `template` | auto | which template is applied (auto: by class) |
//! | `names` | semantic | `mixamo` for bipeds |
//! | `threshold` | 0.5 | dot products above: quadruped, below: biped |
//! | `back` | 0.7 | fraction of the way from B (A_i) to the back surface for the pelvis (shoulder blades) |

mod classify;
mod edit;
mod fans;
mod frame;
mod head;
mod line;
mod naming;
mod pairs;
mod raycast;
mod reveret;
mod template;

pub use classify::classify;
pub use head::{find_head, find_head_or_framed, framed_head, unpaired_tip};
pub use raycast::first_hit;
pub use template::{Templated, apply_template};

use crate::embed::Embedded;
use crate::embed::symmetry::SymmetryOptions;
use crate::mesh::vec3;
use crate::simplify::{Graph, Simplified};
use crate::skeleton::SkeletonError;
use serde::Serialize;

/// Which template to apply.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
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
#[non_exhaustive]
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
#[non_exhaustive]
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
#[non_exhaustive]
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
    /// The character's up found by the template (unit, in the mesh's
    /// coordinates), `None` without a template.
    pub up: Option<[f64; 3]>,
    /// [`Morphology::up`] snapped to the nearest axis (`"+y"`, `"-z"`,
    /// ...) when it is sure (within about 25 degrees of the axis; a
    /// quadruped's feet the lowest joints along it): the up axis `--up
    /// auto` turns to +Y. `None`: the mesh is taken as +Y up.
    pub up_axis: Option<&'static str>,
}

/// The axis nearest a direction, as `"+x"`, `"-x"`, `"+y"`, `"-y"`, `"+z"`
/// or `"-z"` (ties to the earlier axis).
pub fn nearest_axis(d: [f64; 3]) -> &'static str {
    const NAMES: [[&str; 2]; 3] = [["+x", "-x"], ["+y", "-y"], ["+z", "-z"]];
    let k = (0..3)
        .max_by(|&a, &b| d[a].abs().total_cmp(&d[b].abs()).then(b.cmp(&a)))
        .unwrap_or(1);
    NAMES[k][usize::from(d[k] < 0.0)]
}

/// `a / |a|`, or `a` itself when it is zero.
fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = vec3::norm(a);
    if n > 0.0 { vec3::scale(a, 1.0 / n) } else { a }
}

/// The generic joint embedded at simplified node `n`, if any.
fn joint_of_node(e: &Embedded, n: usize) -> Option<usize> {
    e.joint_node.iter().position(|&x| x == Some(n))
}

impl MorphologyInput<'_> {
    /// Position of the vertex of simplified node `n` (its first member).
    fn position(&self, n: usize) -> [f64; 3] {
        (self.node_position)(self.simplified.nodes[n].members[0])
    }

    /// Value span of a simplified arc (lower, upper).
    fn span(&self, arc: usize) -> (f64, f64) {
        let g = self.graph;
        let c = &self.simplified.arcs[arc].chain;
        (
            g.values()[g.arcs()[c[0]].0],
            g.values()[g.arcs()[*c.last().expect("non-empty chain")].1],
        )
    }

    /// Contour of a simplified arc at a level (through the original arc of
    /// its chain that spans the level, else the first).
    fn contour_on(&self, arc: usize, level: f64) -> Option<([f64; 3], f64)> {
        let g = self.graph;
        let chain = &self.simplified.arcs[arc].chain;
        let o = chain
            .iter()
            .copied()
            .find(|&o| {
                let (a, b) = g.arcs()[o];
                g.values()[a] <= level && level <= g.values()[b]
            })
            .unwrap_or(chain[0]);
        (self.contour)(o, level)
    }

    /// The simplified arc at a degree-1 node.
    fn tip_arc(&self, n: usize) -> Option<usize> {
        self.simplified
            .arcs
            .iter()
            .position(|a| a.from == n || a.to == n)
    }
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
            up: templated.as_ref().map(|t| t.up),
            up_axis: templated
                .as_ref()
                .filter(|t| t.up_sure)
                .map(|t| nearest_axis(t.up)),
        },
        templated,
    ))
}
