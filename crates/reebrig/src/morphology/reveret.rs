//! The Reveret et al. 2005 proportions (seed table 5.1), quadrupeds only:
//! from the body frame of the template ([`super::template`]) and rays cast
//! to the surface, the spine length, the spine tilt and the legs height.
//!
//! The feet: per limb, the lowest tip of the limb's subtree (along
//! `unit(H_B + H_E)`). Up: the normal of the ground through the four feet
//! (the cross product of its diagonals, turned towards B). Spine length:
//! the distance from B (before it moves to the back) to E; the polyline
//! through C1..C3 is 3-10 % longer, since contour centres wiggle with the
//! mesh, and 3 % off the true skeleton's on the procedural quadruped (the
//! chord: 2 %). Spine tilt: the height of the withers (the top of the back
//! over E: the highest surface point straight above E or above the spine
//! up to a quarter of its length from E towards B, along up) above the
//! front feet; legs height: that of the croup (the same over B, towards E)
//! above the hind feet; each divided by the spine length. (The seed: "la
//! hauteur au garrot", "jusqu'au haut de sa croupe". Straight above B the
//! sumner cat gives 1.15 / 1.14, with the top of the back 1.19 / 1.21; the
//! artist's cat of seed table 5.1 is 1.17 / 1.23.) On the procedural
//! quadruped these lie within 2.5 % of the same figures taken on its true
//! skeleton (a test, at two leg lengths).

use super::frame::limb_far;
use super::template::Body;
use super::{MorphologyInput, Reveret, unit};
use crate::mesh::vec3;

/// The proportions of a quadruped's body; `None` when a limb has no foot
/// or the spine has no length.
pub(super) fn reveret(body: &Body<'_, '_>) -> Option<Reveret> {
    let (input, f) = (body.input, &body.f);
    let (pb, pe) = (body.pb, body.pe);
    let foot = |node: usize, arc: usize| limb_foot(input, node, arc, body.up);
    // Left then right, so that the two diagonals cross.
    let hind = [foot(f.nb, body.legs[0].1)?, foot(f.nb, body.legs[1].1)?];
    let front = [foot(f.ne, body.arms[0].1)?, foot(f.ne, body.arms[1].1)?];
    let up = ground_up(hind, front, pb, body.up);
    let height = |x: [f64; 3], feet: &[[f64; 3]; 2]| {
        vec3::dot(x, up) - 0.5 * (vec3::dot(feet[0], up) + vec3::dot(feet[1], up))
    };
    let spine_length = vec3::dist(pb, pe);
    // The top of the back at the withers (the croup): the highest of the
    // surface points straight above E (B) and above points up to a quarter
    // of the spine from it towards B (E), on the back (the neck and a
    // raised tail are beyond).
    let top = |o: [f64; 3], towards: [f64; 3]| {
        let along = unit(vec3::sub(towards, o));
        (0..=4)
            .map(|k| vec3::add(o, vec3::scale(along, k as f64 / 16.0 * spine_length)))
            .filter_map(|p| body.cast(p, up))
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
}

/// The normal of the ground through the four feet (left then right: the
/// cross product of the diagonals), turned towards `pb`; `up` when the
/// normal is level with it.
fn ground_up(hind: [[f64; 3]; 2], front: [[f64; 3]; 2], pb: [f64; 3], up: [f64; 3]) -> [f64; 3] {
    let ground_up = unit(vec3::cross(
        vec3::sub(front[0], hind[1]),
        vec3::sub(front[1], hind[0]),
    ));
    let centre = vec3::scale(
        vec3::add(vec3::add(hind[0], hind[1]), vec3::add(front[0], front[1])),
        0.25,
    );
    match vec3::dot(ground_up, vec3::sub(pb, centre)) {
        d if d > 0.0 => ground_up,
        d if d < 0.0 => vec3::scale(ground_up, -1.0),
        _ => up,
    }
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
    let pos = |n: usize| input.position(n);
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
