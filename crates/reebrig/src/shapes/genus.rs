//! Closed orientable surfaces of any genus: `g` tori fused in a row.

use super::implicit::{Model, Prim, mesh_implicit};
use crate::mesh::ManifoldMesh;

/// Major radius of each torus of [`genus_surface`].
const MAJOR: f64 = 1.0;
/// Tube radius of each torus of [`genus_surface`].
const MINOR: f64 = 0.4;

/// A closed, outward-oriented, connected surface of genus `genus`: a
/// "pretzel" of `genus` tori (major radius 1, tube radius 0.4, axis z)
/// whose centres lie 2 apart on the x axis, centred at the origin and fused
/// by a smooth union; genus 0 is a ball of radius 1.4. Meshed by surface
/// nets with `resolution` cells along the longest side (x), raised to at
/// least `16 * genus + 16` so that every hole and tube stays several cells
/// wide. Sizes: 1160 vertices for genus 0 at resolution 16, 2928 for
/// genus 1 at 32, 6936 for genus 5 at 96 (vertices grow as the square of
/// `resolution`).
///
/// ```
/// let m = reebrig::shapes::genus_surface(3, 64);
/// assert_eq!(m.genus(), Some(3));
/// assert!(m.is_closed());
/// assert_eq!(m.components().len(), 1);
/// ```
pub fn genus_surface(genus: u32, resolution: u32) -> ManifoldMesh {
    let resolution = resolution.max(16 * genus + 16);
    mesh_implicit(&model(genus), resolution).mesh
}

/// The implicit solid of [`genus_surface`].
fn model(genus: u32) -> Model {
    let prims = if genus == 0 {
        vec![Prim::Ball {
            c: [0.0; 3],
            r: MAJOR + MINOR,
        }]
    } else {
        let mid = (genus - 1) as f64 / 2.0;
        (0..genus)
            .map(|i| Prim::Torus {
                c: [(i as f64 - mid) * 2.0 * MAJOR, 0.0, 0.0],
                major: MAJOR,
                minor: MINOR,
            })
            .collect()
    };
    Model {
        prims,
        blend: 0.15,
        mirror_z: true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes::testutil::{solid_volume, volume};

    #[test]
    fn genus_zero_to_five_are_closed_connected_outward() {
        for g in 0..=5u32 {
            let m = genus_surface(g, 0);
            assert!(m.is_closed(), "genus {g}");
            assert_eq!(m.components().len(), 1, "genus {g}");
            assert_eq!(m.genus(), Some(g as i64), "genus {g}");
            // No degenerate triangle (cotangent weights need positive areas).
            for t in m.faces() {
                let [a, b, c] = t.map(|i| m.positions()[i as usize]);
                let n = crate::mesh::vec3::cross(
                    crate::mesh::vec3::sub(b, a),
                    crate::mesh::vec3::sub(c, a),
                );
                assert!(crate::mesh::vec3::norm(n) > 1e-6, "genus {g}: sliver {t:?}");
            }
            // Against a voxel count of the implicit solid on a finer grid.
            let v = volume(&m);
            let e = g.max(1) as f64 - 1.0 + 1.5;
            let ez = if g == 0 { 1.5 } else { 0.5 };
            let reference = solid_volume(|p| model(g).eval(p), [-e, -1.5, -ez], [e, 1.5, ez], 0.04);
            if g == 0 {
                let ball = 4.0 / 3.0 * std::f64::consts::PI * 1.4f64.powi(3);
                assert!((reference - ball).abs() < 0.01 * ball);
            }
            assert!(
                (v - reference).abs() < 0.03 * reference,
                "genus {g}: volume {v} vs {reference}"
            );
        }
    }

    #[test]
    fn finer_resolution_keeps_the_genus() {
        for g in [1u32, 2, 4] {
            let m = genus_surface(g, 24 * g + 40);
            assert_eq!(m.genus(), Some(g as i64));
        }
    }

    #[test]
    fn deterministic() {
        let a = genus_surface(2, 50);
        let b = genus_surface(2, 50);
        assert_eq!(a.positions(), b.positions());
        assert_eq!(a.faces(), b.faces());
    }
}
