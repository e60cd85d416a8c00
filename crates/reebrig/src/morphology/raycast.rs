//! The first surface point a ray meets (Möller-Trumbore over every face):
//! the template casts rays from joints to find the back surface, and the
//! Reveret figures the top of the back. Brute force, as the stage casts a
//! few dozen rays per mesh.

use crate::mesh::vec3;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::morphology::unit;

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
}
