//! The class of a character (seed 5.1): biped, quadruped or other, from the
//! body frame ([`super::frame`]).
//!
//! With `dos = (B - E)/|B - E|` and the unit normals N_P of B P1 P2 and N_A
//! of E A1 A2: both `|N . dos|` above [`MorphologyOptions::threshold`] is a
//! quadruped (when the legs are at least 0.1 of `|B - E|` long: not an
//! octopus's bumps), both below a biped; anything else (or no B and E)
//! "other". Beyond the seed, a biped's legs must also run down the spine
//! ([`upright`]: a hand's do not), and those legs with exactly two mirror
//! classes make a biped even when the shoulder triangle is along the spine
//! (arms in a T pose put E, A1, A2 nearly on a line: alec_homer 0.97,
//! cragl_pjump 0.99).

use super::frame::{Frame, frame};
use super::{Class, MorphologyInput, MorphologyOptions};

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

#[cfg(test)]
mod tests {
    use super::*;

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
            axis_arcs: Vec::new(),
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
}
