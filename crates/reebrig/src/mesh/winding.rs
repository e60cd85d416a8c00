//! Generalized winding number of a triangle soup (Jacobson et al. 2013):
//! the sum of the signed solid angles of the triangles seen from a point,
//! over 4 pi. 1 inside a closed outward-oriented surface, 0 outside, and a
//! smooth, robust inside/outside measure (about 0.5 on the surface, graceful
//! across holes and overlaps) for the soups real assets are made of.
//!
//! This is the exact O(F)-per-query version, used to check that joints lie
//! inside a mesh; a grid of queries over a large mesh needs a hierarchical
//! evaluation.

use super::vec3::{cross, dot, norm, sub};

/// Winding number of the triangles `faces` over `positions` at `point`.
///
/// ```
/// let m = reebrig::shapes::icosphere(1.0, 2);
/// let w = reebrig::mesh::winding_number(m.positions(), m.faces(), [0.1, 0.2, 0.0]);
/// assert!((w - 1.0).abs() < 1e-9);
/// let w = reebrig::mesh::winding_number(m.positions(), m.faces(), [2.0, 0.0, 0.0]);
/// assert!(w.abs() < 1e-9);
/// ```
pub fn winding_number(positions: &[[f64; 3]], faces: &[[u32; 3]], point: [f64; 3]) -> f64 {
    let mut total = 0.0;
    for t in faces {
        let a = sub(positions[t[0] as usize], point);
        let b = sub(positions[t[1] as usize], point);
        let c = sub(positions[t[2] as usize], point);
        let (la, lb, lc) = (norm(a), norm(b), norm(c));
        let num = dot(a, cross(b, c));
        let den = la * lb * lc + dot(a, b) * lc + dot(b, c) * la + dot(c, a) * lb;
        total += 2.0 * num.atan2(den);
    }
    total / (4.0 * std::f64::consts::PI)
}

/// Winding numbers at many points, in parallel, #points.
pub fn winding_numbers(
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    points: &[[f64; 3]],
) -> Vec<f64> {
    use rayon::prelude::*;
    points
        .par_iter()
        .map(|&p| winding_number(positions, faces, p))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes::{icosphere, torus};

    #[test]
    fn inside_outside_of_closed_shapes() {
        let t = torus(1.0, 0.3, 32, 16);
        let (p, f) = (t.positions(), t.faces());
        assert!((winding_number(p, f, [1.0, 0.0, 0.0]) - 1.0).abs() < 1e-9);
        assert!(winding_number(p, f, [0.0, 0.0, 0.0]).abs() < 1e-9);
        assert!(winding_number(p, f, [0.0, 0.0, 5.0]).abs() < 1e-9);
    }

    #[test]
    fn flipped_faces_give_minus_one_and_half_sphere_is_half() {
        let s = icosphere(1.0, 3);
        let flipped: Vec<[u32; 3]> = s.faces().iter().map(|t| [t[0], t[2], t[1]]).collect();
        assert!((winding_number(s.positions(), &flipped, [0.0; 3]) + 1.0).abs() < 1e-9);
        // Keep the upper hemisphere only: the centre sees about half.
        let upper: Vec<[u32; 3]> = s
            .faces()
            .iter()
            .copied()
            .filter(|t| t.iter().all(|&i| s.positions()[i as usize][2] >= -1e-9))
            .collect();
        let w = winding_number(s.positions(), &upper, [0.0; 3]);
        assert!((w - 0.5).abs() < 0.05, "{w}");
        let many = winding_numbers(s.positions(), s.faces(), &[[0.0; 3], [3.0, 0.0, 0.0]]);
        assert!((many[0] - 1.0).abs() < 1e-9 && many[1].abs() < 1e-9);
    }
}
