//! Semantic names, twins and sides for the joints of a templated skeleton,
//! and Mixamo's names for a biped's (see the module doc of
//! [`super`] for the list). The template names the joints it places; the
//! steps here name what is left on the axis (more neck, head, spine and
//! tail joints), make the template's mirror pairs twins, give every other
//! twin pair its sides, and call the rest `extra_k` with their side.

use super::edit::Edit;
use super::frame::Frame;
use super::template::Body;
use super::{MorphologyInput, joint_of_node};
use crate::skeleton::Side;
use std::collections::{BTreeMap, HashSet};

/// Unnamed joints between E and the head tip `hj`: `neck_k` before the
/// head joint, `head_k` after it.
pub(super) fn name_neck(ed: &mut Edit, ej: usize, hj: usize) {
    let path = ed.path(ej, hj);
    let mut k = 0;
    let mut after_head = false;
    for &x in &path[1..path.len().saturating_sub(1)] {
        if ed.joints[x].name.as_deref() == Some("head") {
            after_head = true;
        } else if ed.joints[x].name.is_none() {
            k += 1;
            ed.joints[x].name = Some(format!("{}_{k}", if after_head { "head" } else { "neck" }));
        }
    }
}

/// Unnamed joints between B and E: more spine joints, numbered after the
/// template's `placed` ones.
pub(super) fn name_spine(ed: &mut Edit, b: usize, ej: usize, placed: usize) {
    let path = ed.path(b, ej);
    let mut k = placed;
    for &x in &path[1..path.len().saturating_sub(1)] {
        if ed.joints[x].name.is_none() {
            k += 1;
            ed.joints[x].name = Some(format!("spine_{k}"));
        }
    }
}

/// The axis beyond B: `tail_1..n`.
pub(super) fn name_tail(input: &MorphologyInput<'_>, ed: &mut Edit, f: &Frame) {
    if let Some(tail_node) = f.tail
        && let Some(tail_joint) = joint_of_node(input.embedded, tail_node)
    {
        let path = ed.path(f.b, tail_joint);
        for (k, &x) in path[1..].iter().enumerate() {
            ed.joints[x].name = Some(format!("tail_{}", k + 1));
        }
    }
}

/// Makes each pair twins, in order; former partners lose their twin, so
/// that twins stay mutual.
pub(super) fn set_twins(ed: &mut Edit, twin_pairs: Vec<(usize, usize)>) {
    for (x, y) in twin_pairs {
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
}

/// The sides of the generic skeleton's other mirror twins still in the
/// centre: the one further left of E is left (ties: the smaller id).
pub(super) fn side_other_twins(body: &Body<'_, '_>, ed: &mut Edit) {
    let o = body.pe;
    for (i, j) in body.input.embedded.skeleton.joints().iter().enumerate() {
        if let Some(t) = j.twin
            && ed.joints[i].side == Side::Center
        {
            let (si, st) = (body.side_of(ed, i, o), body.side_of(ed, t.idx(), o));
            ed.joints[i].side = if si > st || (si == st && i < t.idx()) {
                Side::Left
            } else {
                Side::Right
            };
        }
    }
}

/// Generic names for the rest, with the side: `extra_k.L`, `extra_k.R`,
/// `extra_k`, counted per side.
pub(super) fn name_extras(ed: &mut Edit) {
    let mut counts: BTreeMap<&'static str, usize> = BTreeMap::new();
    for j in &mut ed.joints {
        if j.name.is_none() {
            let suffix = match j.side {
                Side::Left => ".L",
                Side::Right => ".R",
                Side::Center => "",
            };
            let c = counts.entry(suffix).or_insert(0);
            *c += 1;
            j.name = Some(format!("extra_{c}{suffix}"));
        }
    }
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

/// The names given so far in a skeleton, to keep them unique.
#[derive(Default)]
pub(super) struct UniqueNames {
    used: HashSet<String>,
}

impl UniqueNames {
    /// The final name of editable joint `x` named `name` (`joint_x` when
    /// unnamed), in Mixamo's style when `mixamo`, with `_2`, `_3`, ...
    /// appended when it was given before.
    pub(super) fn name(&mut self, name: Option<&str>, x: usize, mixamo_style: bool) -> String {
        let mut name = name.map_or_else(|| format!("joint_{x}"), str::to_string);
        if mixamo_style {
            name = mixamo(&name);
        }
        let base = name.clone();
        let mut c = 1;
        while !self.used.insert(name.clone()) {
            c += 1;
            name = format!("{base}_{c}");
        }
        name
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn repeated_names_get_a_number() {
        let mut names = UniqueNames::default();
        assert_eq!(names.name(Some("knee.L"), 0, false), "knee.L");
        assert_eq!(names.name(Some("knee.L"), 1, false), "knee.L_2");
        assert_eq!(names.name(None, 7, false), "joint_7");
        assert_eq!(names.name(Some("pelvis"), 2, true), "mixamorig:Hips");
    }
}
