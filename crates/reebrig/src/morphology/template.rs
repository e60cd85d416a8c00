//! The template skeletons (seed 5.2): from the body frame
//! ([`super::frame`]) and the generic skeleton, the animator's skeleton of
//! a quadruped or a biped, with semantic names and sides.
//!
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
//!   contour-centre line from E to the head tip, clavicles half way from E
//!   to each shoulder A_i, elbows and wrists (knees and ankles) at 50 % and
//!   85 % of each limb's arc, all at contour centres.
//! - **Sides**: up is `unit(H_B + H_E)` (quadruped) or `unit(E - B)`
//!   (biped), forward is `E - B` (quadruped) or, for a biped, the normal of
//!   B P1 P2 with its part along the spine removed, turned so that the leg
//!   tips lie in front of the knees (the middle of each leg's
//!   contour-centre line: feet point forward); left = up x forward (the
//!   character's own left). A limb's side is that of its root, so a pose
//!   that crosses the feet does not swap names.
//!
//! The steps of [`apply_template`]: the body's directions ([`body`]), the
//! limbs ([`template_limbs`]), the torso ([`quadruped_torso`] or
//! [`biped_torso`]), neck and head ([`neck_and_head`]), the names, twins
//! and sides of the rest ([`super::naming`]), the proportions
//! ([`super::reveret`]), and the new skeleton read out ([`finish`]).

use super::edit::{Edit, Ej};
use super::frame::{Frame, frame, limb_far};
use super::line::{Line, along, along_checked, centre_line, limb_line};
use super::{
    Class, MorphologyInput, MorphologyOptions, Reveret, joint_of_node, naming, reveret, unit,
};
use crate::embed::Embedded;
use crate::mesh::vec3;
use crate::skeleton::{Joint, JointId, JointOrigin, Side, Skeleton, SkeletonError};
use std::collections::BTreeMap;

/// The two sides in the order limb pairs are kept: (side, name suffix).
pub(super) const SIDES: [(Side, &str); 2] = [(Side::Left, ".L"), (Side::Right, ".R")];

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
    /// The character's up found by the template (a unit vector in the
    /// mesh's coordinates): from the pelvis to the shoulders for a biped,
    /// from the feet to the back for a quadruped.
    pub up: [f64; 3],
    /// Whether [`Templated::up`] is sure enough to turn the files written
    /// (near an axis; a quadruped's feet lowest along it).
    pub up_sure: bool,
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

/// The frame measured on the generic skeleton before any edit: where the
/// template's joints go and which side is which.
pub(super) struct Body<'i, 'a> {
    /// The stage's input.
    pub(super) input: &'i MorphologyInput<'a>,
    /// Pelvis, shoulders and limb roots.
    pub(super) f: Frame,
    /// Whether the quadruped template applies (else the biped's).
    pub(super) quad: bool,
    /// B, before the quadruped's pelvis moves to the back.
    pub(super) pb: [f64; 3],
    /// E.
    pub(super) pe: [f64; 3],
    /// `unit(B - E)`.
    pub(super) dos: [f64; 3],
    /// `unit(P1B + P2B)`: from the hips towards the back.
    pub(super) h_b: [f64; 3],
    /// `unit(A1E + A2E)`: from the shoulders towards the back.
    pub(super) h_e: [f64; 3],
    /// The character's up.
    pub(super) up: [f64; 3],
    /// The character's own left.
    pub(super) left: [f64; 3],
    /// Leg roots at B as (joint, arc), left then right.
    pub(super) legs: [(usize, usize); 2],
    /// Arm roots at E as (joint, arc), left then right.
    pub(super) arms: [(usize, usize); 2],
    /// Field level of B.
    pub(super) fb: f64,
    /// Field level of E.
    pub(super) fe: f64,
    /// The axis arcs, from the head.
    axis_arcs: Vec<usize>,
}

impl Body<'_, '_> {
    /// The first surface point hit from `o` along `d`.
    pub(super) fn cast(&self, o: [f64; 3], d: [f64; 3]) -> Option<[f64; 3]> {
        (self.input.cast)(o, d)
    }

    /// The contour centre of the axis at `level`, on the first axis arc
    /// whose span holds it.
    fn on_axis(&self, level: f64) -> Option<[f64; 3]> {
        self.axis_arcs.iter().find_map(|&k| {
            let (lo, hi) = self.input.span(k);
            (lo <= level && level <= hi)
                .then(|| self.input.contour_on(k, level).map(|c| c.0))
                .flatten()
        })
    }

    /// How far joint `j` lies to the left of `o`.
    pub(super) fn side_of(&self, ed: &Edit, j: usize, o: [f64; 3]) -> f64 {
        side_of(ed, j, o, self.left)
    }
}

/// The body's directions and its limb pairs ordered (left, right), on the
/// generic skeleton `ed` before any edit; the axis is the frame's.
fn body<'i, 'a>(input: &'i MorphologyInput<'a>, f: Frame, ed: &Edit, quad: bool) -> Body<'i, 'a> {
    let at = |j: usize| ed.joints[j].pos;
    let pb = at(f.b);
    let pe = at(f.e);
    let dos = unit(vec3::sub(pb, pe));
    let up_from =
        |o: [f64; 3], x: [f64; 3], y: [f64; 3]| unit(vec3::add(vec3::sub(o, x), vec3::sub(o, y)));
    let h_b = up_from(pb, at(f.p[0].0), at(f.p[1].0));
    let h_e = up_from(pe, at(f.a[0].0), at(f.a[1].0));
    let (up, forward) = if quad {
        (unit(vec3::add(h_b, h_e)), vec3::scale(dos, -1.0))
    } else {
        let up = vec3::scale(dos, -1.0);
        (up, biped_forward(input, &f, ed, up))
    };
    let left = unit(vec3::cross(up, forward));
    // Each limb pair as (left, right).
    let order = |pair: [(usize, usize); 2], o: [f64; 3]| {
        if side_of(ed, pair[0].0, o, left) >= side_of(ed, pair[1].0, o, left) {
            pair
        } else {
            [pair[1], pair[0]]
        }
    };
    Body {
        input,
        quad,
        pb,
        pe,
        dos,
        h_b,
        h_e,
        up,
        left,
        legs: order(f.p, pb),
        arms: order(f.a, pe),
        fb: ed.joints[f.b].level,
        fe: ed.joints[f.e].level,
        axis_arcs: f.axis_arcs.clone(),
        f,
    }
}

/// How far joint `j` lies from `o` along `left`.
fn side_of(ed: &Edit, j: usize, o: [f64; 3], left: [f64; 3]) -> f64 {
    vec3::dot(vec3::sub(ed.joints[j].pos, o), left)
}

/// A biped's forward: the pelvis triangle is nearly flat (B between the
/// hips), so its normal leans along the spine (|N_P . dos| up to 0.5 on the
/// shared bipeds): only its part across the spine is a facing. Its sign:
/// the feet point forward, from the middle of each leg's contour-centre
/// line to the leg's tip (splayed feet leave a cue from the hips to noise:
/// puppeteer_spiderman's toes are 0.009 ahead of its hips, 0.039 of its
/// ankles).
fn biped_forward(input: &MorphologyInput<'_>, f: &Frame, ed: &Edit, up: [f64; 3]) -> [f64; 3] {
    let at = |j: usize| ed.joints[j].pos;
    let pb = at(f.b);
    let n = unit(vec3::cross(
        vec3::sub(at(f.p[0].0), pb),
        vec3::sub(at(f.p[1].0), pb),
    ));
    let n = unit(vec3::sub(n, vec3::scale(up, vec3::dot(n, up))));
    let foot = |(root, arc): (usize, usize)| -> [f64; 3] {
        let far = limb_far(input, f.nb, arc);
        let tip = input.position(far);
        let Some(fj) = joint_of_node(input.embedded, far) else {
            return vec3::sub(tip, at(root));
        };
        let line = limb_centre_line(input, ed, root, arc, far, fj);
        vec3::sub(tip, along(&line, 0.5).0)
    };
    let cue: f64 = f.p.iter().map(|&l| vec3::dot(foot(l), n)).sum();
    if cue >= 0.0 { n } else { vec3::scale(n, -1.0) }
}

/// The contour-centre line of a limb's arc from its root joint to the
/// joint `fj` at its far node `far` (at the arc's end level when `fj` has
/// none).
fn limb_centre_line(
    input: &MorphologyInput<'_>,
    ed: &Edit,
    root: usize,
    arc: usize,
    far: usize,
    fj: usize,
) -> Line {
    let (lo, hi) = input.span(arc);
    let l_end = ed.joints[fj].level;
    let l_end = if l_end.is_finite() {
        l_end
    } else if far == input.simplified.arcs[arc].to {
        hi
    } else {
        lo
    };
    limb_line(
        input,
        arc,
        (ed.joints[root].pos, ed.joints[root].level),
        (ed.joints[fj].pos, l_end),
    )
}

/// One limb: hanging from axis node `node` (B or E, whose joint is
/// `centre`) by `arc`, rooted at joint `root`.
#[derive(Clone, Copy)]
struct Limb {
    node: usize,
    centre: usize,
    root: usize,
    arc: usize,
}

/// Names and subdivides one limb: the root and the far joint named, the
/// joints at 50 % (and 85 %, when the limb ends in a tip) of its
/// contour-centre line inserted, and the limb's subtree put on `side`.
/// Returns the inserted joints and the far joint.
fn template_limb(
    input: &MorphologyInput<'_>,
    ed: &mut Edit,
    limb: Limb,
    (side, suffix): (Side, &str),
    names: &[&str],
) -> (Vec<usize>, Option<usize>) {
    let (s, e) = (input.simplified, input.embedded);
    let Limb { root, arc, .. } = limb;
    // The far node of the arc: a tip or a further saddle.
    let a = &s.arcs[arc];
    let far = limb_far(input, limb.node, arc);
    let far_joint = joint_of_node(e, far);
    let mut made = Vec::new();
    ed.joints[root].name = Some(format!("{}{suffix}", names[0]));
    if let Some(fj) = far_joint {
        let tip = s.degrees()[far] == 1;
        ed.joints[fj].name = Some(format!("{}{suffix}", names[if tip { 3 } else { 2 }]));
        let fractions: &[(f64, usize)] = if tip {
            &[(0.5, 1), (0.85, 2)]
        } else {
            &[(0.5, 1)]
        };
        let line = limb_centre_line(input, ed, root, arc, far, fj);
        for &(t, nk) in fractions {
            let (pos, level) = along(&line, t);
            let j = Ej::template(pos, level, &format!("{}{suffix}", names[nk]), side);
            if let Some(id) = ed.insert_on_path(root, fj, j) {
                made.push(id);
            }
        }
    }
    // The joint the limb hangs from: B or E, or another saddle of a
    // contracted chain (an arm at the neck); the limb's side stops there,
    // not only at the centre.
    let near = if far == a.from { a.to } else { a.from };
    let attach = joint_of_node(e, near).unwrap_or(limb.centre);
    for x in ed.subtree(root, attach) {
        ed.joints[x].side = side;
    }
    (made, far_joint)
}

/// Both templates' limbs: named chains with knee and ankle (elbow and
/// wrist). Returns the twin pairs they make: the inserted joints side by
/// side (when both limbs got as many), the roots and the far joints (the
/// embedding may have missed them when the weights differ).
fn template_limbs(body: &Body<'_, '_>, ed: &mut Edit) -> Vec<(usize, usize)> {
    let f = &body.f;
    let limb_names: [&[&str]; 2] = if body.quad {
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
    let pairs = [(body.legs, f.nb, f.b), (body.arms, f.ne, f.e)];
    for ((pair, node, centre), names) in pairs.into_iter().zip(limb_names) {
        let mut made: [Vec<usize>; 2] = [Vec::new(), Vec::new()];
        let mut fars: [Option<usize>; 2] = [None, None];
        for (i, &(root, arc)) in pair.iter().enumerate() {
            let limb = Limb {
                node,
                centre,
                root,
                arc,
            };
            (made[i], fars[i]) = template_limb(body.input, ed, limb, SIDES[i], names);
        }
        if made[0].len() == made[1].len() {
            twin_pairs.extend(made[0].iter().copied().zip(made[1].iter().copied()));
        }
        twin_pairs.push((pair[0].0, pair[1].0));
        if let [Some(x), Some(y)] = fars {
            twin_pairs.push((x, y));
        }
    }
    twin_pairs
}

/// The quadruped's torso: the pelvis moved towards the back, hips M_i,
/// shoulder blades D_i and shoulders N_i (twins pushed on `twin_pairs`),
/// and spine C1..C3; returns the spine joints.
fn quadruped_torso(
    body: &Body<'_, '_>,
    ed: &mut Edit,
    opts: &MorphologyOptions,
    twin_pairs: &mut Vec<(usize, usize)>,
) -> Vec<usize> {
    let (b, ej) = (body.f.b, body.f.e);
    let (pb, pe, dos, fb, fe) = (body.pb, body.pe, body.dos, body.fb, body.fe);
    // D_B: the back surface above B along H_B.
    let d_b = body.cast(pb, body.h_b).unwrap_or(pb);
    ed.joints[b].pos = vec3::lerp(pb, d_b, opts.back);
    let mut hips = Vec::new();
    for (i, &(side, suffix)) in SIDES.iter().enumerate() {
        let (p, _) = body.legs[i];
        let mid = vec3::lerp(d_b, ed.joints[p].pos, 0.5);
        let hit = body.cast(mid, dos).unwrap_or(mid);
        let j = Ej::template(vec3::lerp(mid, hit, 0.5), fb, &format!("hip{suffix}"), side);
        hips.push(ed.insert(b, p, j));
    }
    twin_pairs.push((hips[0], hips[1]));
    let mut blades = Vec::new();
    let mut shoulders = Vec::new();
    for (i, &(side, suffix)) in SIDES.iter().enumerate() {
        let (a, _) = body.arms[i];
        let pa = ed.joints[a].pos;
        let surface = body.cast(pa, body.h_e).unwrap_or(pa);
        let d = vec3::lerp(pa, surface, opts.back);
        let di = ed.insert(
            ej,
            a,
            Ej::template(d, fe, &format!("scapula{suffix}"), side),
        );
        let mid = vec3::lerp(pa, d, 0.5);
        let hit = body.cast(mid, vec3::scale(dos, -1.0)).unwrap_or(mid);
        let pos = vec3::lerp(mid, hit, 0.5);
        let jn = Ej::template(pos, fe, &format!("shoulder{suffix}"), side);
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
    let mut spine = Vec::new();
    for (l, name) in levels {
        let pos = body
            .on_axis(l)
            .unwrap_or_else(|| vec3::lerp(pe, pb, (l - fe) / (fb - fe)));
        if let Some(id) = ed.insert_on_path(ej, b, Ej::template(pos, l, name, Side::Center)) {
            spine.push(id);
        }
    }
    spine
}

/// The biped's torso: clavicles half way from E to each shoulder (twins
/// pushed on `twin_pairs`) and spine joints at 1/3 and 2/3 of B..E;
/// returns the spine joints.
fn biped_torso(
    body: &Body<'_, '_>,
    ed: &mut Edit,
    twin_pairs: &mut Vec<(usize, usize)>,
) -> Vec<usize> {
    let (b, ej) = (body.f.b, body.f.e);
    let (pb, pe, fb, fe) = (body.pb, body.pe, body.fb, body.fe);
    let mut clav = Vec::new();
    for (i, &(side, suffix)) in SIDES.iter().enumerate() {
        let (a, _) = body.arms[i];
        let pos = vec3::lerp(pe, ed.joints[a].pos, 0.5);
        let j = Ej::template(pos, fe, &format!("clavicle{suffix}"), side);
        // On the bone from the joint the arm hangs from (E, or the neck
        // saddle of a contracted chain).
        let parent = ed
            .neighbours(a)
            .into_iter()
            .find(|&x| ed.path(x, ej).len() < ed.path(a, ej).len())
            .unwrap_or(ej);
        clav.push(ed.insert(parent, a, j));
    }
    twin_pairs.push((clav[0], clav[1]));
    let mut spine = Vec::new();
    for (t, name) in [(1.0 / 3.0, "spine_1"), (2.0 / 3.0, "spine_2")] {
        let l = fb + t * (fe - fb);
        let pos = body.on_axis(l).unwrap_or_else(|| vec3::lerp(pb, pe, t));
        if let Some(id) = ed.insert_on_path(b, ej, Ej::template(pos, l, name, Side::Center)) {
            spine.push(id);
        }
    }
    spine
}

/// Neck and head between E and the head tip `hj`, at fractions of the
/// length of the axis's contour-centre line from E to the tip (quadruped
/// 50 % and 80 %, biped 30 % and 55 %), as the limbs: with the head as
/// source the field crowds towards the tip (at 60 % of f a biped's head
/// joint sits on the crown, alec_homer 0.99 of 1.0 in height, and a cat's
/// on its head_end). The tip becomes `head_end`.
fn neck_and_head(body: &Body<'_, '_>, ed: &mut Edit, hj: usize) {
    let (ej, pe, fe) = (body.f.e, body.pe, body.fe);
    let fh = ed.joints[hj].level;
    let (tn, th) = if body.quad { (0.5, 0.8) } else { (0.3, 0.55) };
    let line = centre_line((pe, fe), (ed.joints[hj].pos, fh), |l| body.on_axis(l));
    for (t, name) in [(tn, "neck"), (th, "head")] {
        let (pos, l) = along_checked(&line, t).unwrap_or_else(|| {
            let l = fe + t * (fh - fe);
            (
                body.on_axis(l)
                    .unwrap_or_else(|| vec3::lerp(pe, ed.joints[hj].pos, t)),
                l,
            )
        });
        ed.insert_on_path(ej, hj, Ej::template(pos, l, name, Side::Center));
    }
    ed.joints[hj].name = Some("head_end".into());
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
    let mut ed = Edit::new(input);
    let body = body(input, f, &ed, class == Class::Quadruped);
    let (b, ej) = (body.f.b, body.f.e);
    let mut twin_pairs = template_limbs(&body, &mut ed);
    let spine = if body.quad {
        quadruped_torso(&body, &mut ed, opts, &mut twin_pairs)
    } else {
        biped_torso(&body, &mut ed, &mut twin_pairs)
    };
    ed.joints[b].name = Some("pelvis".into());
    ed.joints[ej].name = Some("chest".into());
    if let Some(hj) = joint_of_node(input.embedded, head) {
        neck_and_head(&body, &mut ed, hj);
        naming::name_neck(&mut ed, ej, hj);
    }
    naming::name_spine(&mut ed, b, ej, spine.len());
    naming::name_tail(input, &mut ed, &body.f);
    naming::set_twins(&mut ed, twin_pairs);
    naming::side_other_twins(&body, &mut ed);
    // The template's joints, before the rest are named `extra_k`.
    let known: Vec<bool> = ed.joints.iter().map(|j| j.name.is_some()).collect();
    naming::name_extras(&mut ed);
    let reveret = if body.quad {
        reveret::reveret(&body)
    } else {
        None
    };
    let (up, up_sure) = (body.up, up_is_sure(&body, &ed));
    let mut templated = finish(input, ed, &known, b, opts, class)?;
    templated.up = up;
    templated.up_sure = up_sure;
    Ok(Some((templated, reveret)))
}

/// Whether the body's up can turn the files written (`--up auto`): within
/// about 25 degrees of an axis and, for a quadruped, with its four feet
/// among the skeleton's lowest joints along it (the lowest fifth). On the
/// artist-rigged and shared meshes a biped's up (pelvis to shoulders) was
/// always right; a quadruped's (feet to back) was across the body on a
/// sitting cat, an eagle in flight and a stegosaurus.
fn up_is_sure(body: &Body<'_, '_>, ed: &Edit) -> bool {
    let up = body.up;
    if up.iter().map(|c| c.abs()).fold(0.0, f64::max) < 0.9 {
        return false;
    }
    if !body.quad {
        return true;
    }
    let h = |p: [f64; 3]| vec3::dot(p, up);
    let (lo, hi) = ed
        .joints
        .iter()
        .map(|j| h(j.pos))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    let hind = body.legs.iter().map(|&(_, arc)| (body.f.nb, arc));
    let front = body.arms.iter().map(|&(_, arc)| (body.f.ne, arc));
    hind.chain(front).all(|(node, arc)| {
        let foot = body.input.position(limb_far(body.input, node, arc));
        h(foot) <= lo + 0.2 * (hi - lo)
    })
}

/// The new skeleton, breadth-first from the pelvis `root`: its joints,
/// their nodes and arcs (those of the old joints), and for the rebinding
/// the old-to-new ids and the old bones as chains of new joints; `known`
/// says which joints are the template's (the others' short branches at a
/// fan fold into it, `fans.rs`).
fn finish(
    input: &MorphologyInput<'_>,
    ed: Edit,
    known: &[bool],
    root: usize,
    opts: &MorphologyOptions,
    class: Class,
) -> Result<Templated, SkeletonError> {
    let n = ed.joints.len();
    let (order, parent) = ed.breadth_first(root, None);
    // Short extra branches of fans fold into the fan's joint: their old
    // joints and bones map onto it, so the rebind gives it their weights.
    let fold = super::fans::fold_fans(&ed, known, &order, &parent);
    let order: Vec<usize> = order.into_iter().filter(|&x| fold[x].is_none()).collect();
    let mut new_id = vec![usize::MAX; n];
    for (i, &x) in order.iter().enumerate() {
        new_id[x] = i;
    }
    for x in 0..n {
        if let Some(f) = fold[x] {
            new_id[x] = new_id[f];
        }
    }
    let old = &input.embedded;
    let mut names = naming::UniqueNames::default();
    let mixamo = opts.names == super::NameStyle::Mixamo && class == Class::Biped;
    let mut joints = Vec::with_capacity(order.len());
    for &x in &order {
        let j = &ed.joints[x];
        joints.push(Joint {
            name: names.name(j.name.as_deref(), x, mixamo),
            position: j.pos,
            parent: (parent[x] != usize::MAX).then(|| JointId(new_id[parent[x]] as u32)),
            origin: match j.old {
                Some(o) => old.skeleton.joints()[o].origin.clone(),
                None => JointOrigin::Template,
            },
            twin: j
                .twin
                .filter(|&t| new_id[t] != usize::MAX && fold[t].is_none())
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
        up: [0.0, 1.0, 0.0],
        up_sure: false,
    })
}
