//! Contour-centre polylines (position, level) and the point at a fraction
//! of their length. The field is far from linear along a limb or the neck
//! (with the head as source it crowds towards the tip), so the templates
//! put joints at fractions of the length of the line through the contour
//! centres, not at fractions of the field.

use super::MorphologyInput;
use crate::mesh::vec3;

/// A polyline of (position, level) points.
pub(super) type Line = Vec<([f64; 3], f64)>;

/// The polyline from `start` to `end` (position, level) through the points
/// `sample` gives at 31 levels evenly between theirs (a level it has no
/// point for is left out).
pub(super) fn centre_line(
    start: ([f64; 3], f64),
    end: ([f64; 3], f64),
    sample: impl Fn(f64) -> Option<[f64; 3]>,
) -> Line {
    let mut line = vec![start];
    for k in 1..32 {
        let level = start.1 + (end.1 - start.1) * k as f64 / 32.0;
        if let Some(c) = sample(level) {
            line.push((c, level));
        }
    }
    line.push(end);
    line
}

/// The contour-centre polyline of a limb's arc from `start` to `end`.
pub(super) fn limb_line(
    input: &MorphologyInput<'_>,
    arc: usize,
    start: ([f64; 3], f64),
    end: ([f64; 3], f64),
) -> Line {
    centre_line(start, end, |level| {
        input.contour_on(arc, level).map(|c| c.0)
    })
}

/// The length of the line up to each of its points (0 at the first).
fn cumulative(line: &[([f64; 3], f64)]) -> Vec<f64> {
    let mut cum = vec![0.0];
    for w in line.windows(2) {
        cum.push(cum.last().copied().unwrap_or(0.0) + vec3::dist(w[0].0, w[1].0));
    }
    cum
}

/// The point at length `goal` on segment `k - 1 .. k` of the line.
fn on_segment(line: &[([f64; 3], f64)], cum: &[f64], goal: f64, k: usize) -> ([f64; 3], f64) {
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

/// The point (position, level) at fraction `t` of a polyline's length
/// (at least two points); on the first segment when the length is not a
/// number.
pub(super) fn along(line: &[([f64; 3], f64)], t: f64) -> ([f64; 3], f64) {
    let cum = cumulative(line);
    let goal = t * cum.last().copied().unwrap_or(0.0);
    let k = cum
        .iter()
        .position(|&c| c >= goal)
        .unwrap_or(0)
        .max(1)
        .min(line.len() - 1);
    on_segment(line, &cum, goal, k)
}

/// As [`along`], but `None` when no point of the line is that far along
/// (a length that is not a number).
pub(super) fn along_checked(line: &[([f64; 3], f64)], t: f64) -> Option<([f64; 3], f64)> {
    let cum = cumulative(line);
    let goal = t * *cum.last()?;
    let k = cum.iter().position(|&c| c >= goal)?.max(1);
    Some(on_segment(line, &cum, goal, k))
}
