//! Closed parametric shapes: the icosphere and the torus of revolution, and
//! the capsule rig built on the icosphere.

use crate::mesh::{ManifoldMesh, vec3};
use crate::skeleton::{Joint, JointId, Skeleton};
use std::collections::HashMap;

/// A capsule rig for demos and benchmarks: an icosphere of `radius` whose
/// upper half (y > 0) is moved up by `length`, with a three-joint chain
/// `root` (y = 0), `middle` (y = length / 2), `top` (y = length) on the y
/// axis. Returns positions, faces (outward) and the skeleton.
///
/// ```
/// let (p, f, s) = reebrig::shapes::capsule_rig(0.2, 1.2, 1);
/// assert_eq!((p.len(), f.len(), s.len()), (42, 80, 3));
/// ```
pub fn capsule_rig(
    radius: f64,
    length: f64,
    subdivisions: u32,
) -> (Vec<[f64; 3]>, Vec<[u32; 3]>, Skeleton) {
    let (p, faces) = icosphere(radius, subdivisions).into_parts();
    let positions = p
        .iter()
        .map(|q| [q[0], if q[1] > 0.0 { q[1] + length } else { q[1] }, q[2]])
        .collect();
    let j = |name: &str, y: f64, parent: Option<u32>| {
        Joint::new(name, [0.0, y, 0.0], parent.map(JointId))
    };
    let skeleton = Skeleton::new(vec![
        j("root", 0.0, None),
        j("middle", length / 2.0, Some(0)),
        j("top", length, Some(1)),
    ])
    .expect("a valid chain");
    (positions, faces, skeleton)
}

/// An icosphere of the given radius centred at the origin: an icosahedron
/// subdivided `subdivisions` times (each step splits every triangle in four),
/// its vertices pushed onto the sphere. 12 vertices at 0, 10 * 4^s + 2 after s
/// steps.
///
/// ```
/// let m = reebrig::shapes::icosphere(2.0, 1);
/// assert_eq!(m.num_vertices(), 42);
/// assert_eq!(m.genus(), Some(0));
/// ```
pub fn icosphere(radius: f64, subdivisions: u32) -> ManifoldMesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut p: Vec<[f64; 3]> = vec![
        [-1., t, 0.],
        [1., t, 0.],
        [-1., -t, 0.],
        [1., -t, 0.],
        [0., -1., t],
        [0., 1., t],
        [0., -1., -t],
        [0., 1., -t],
        [t, 0., -1.],
        [t, 0., 1.],
        [-t, 0., -1.],
        [-t, 0., 1.],
    ];
    let mut f: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut nf = Vec::with_capacity(f.len() * 4);
        let mut midpoint = |a: u32, b: u32, p: &mut Vec<[f64; 3]>| -> u32 {
            let key = (a.min(b), a.max(b));
            *mid.entry(key).or_insert_with(|| {
                p.push(vec3::lerp(p[a as usize], p[b as usize], 0.5));
                (p.len() - 1) as u32
            })
        };
        for &[a, b, c] in &f {
            let ab = midpoint(a, b, &mut p);
            let bc = midpoint(b, c, &mut p);
            let ca = midpoint(c, a, &mut p);
            nf.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        f = nf;
    }
    for q in &mut p {
        *q = vec3::scale(*q, radius / vec3::norm(*q));
    }
    ManifoldMesh::new(p, f).expect("icosphere is a closed manifold")
}

/// A torus of revolution around the z axis: tube centre at distance `major`
/// from the axis, tube radius `minor`, `n_major` by `n_minor` quads split in
/// two triangles. Genus 1.
///
/// ```
/// let m = reebrig::shapes::torus(1.0, 0.3, 24, 12);
/// assert_eq!(m.genus(), Some(1));
/// ```
pub fn torus(major: f64, minor: f64, n_major: u32, n_minor: u32) -> ManifoldMesh {
    let n_major = n_major.max(3);
    let n_minor = n_minor.max(3);
    let mut p = Vec::with_capacity((n_major * n_minor) as usize);
    for i in 0..n_major {
        let u = i as f64 / n_major as f64 * std::f64::consts::TAU;
        for j in 0..n_minor {
            let v = j as f64 / n_minor as f64 * std::f64::consts::TAU;
            let r = major + minor * v.cos();
            p.push([r * u.cos(), r * u.sin(), minor * v.sin()]);
        }
    }
    let id = |i: u32, j: u32| (i % n_major) * n_minor + (j % n_minor);
    let f = quad_faces(n_major, n_minor, |i, j| {
        [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]
    });
    ManifoldMesh::new(p, f).expect("torus is a closed manifold")
}

/// Appends to the soup `positions`, `faces` a copy of `mesh` scaled by
/// `scale` about the origin and moved by `offset` (its vertices after the
/// soup's, its faces renumbered): overlapping or separate parts in one
/// soup, for the tests of the proxy and of the piece handling.
///
/// ```
/// let ball = reebrig::shapes::icosphere(1.0, 1);
/// let (mut p, mut f) = (ball.positions().to_vec(), ball.faces().to_vec());
/// reebrig::shapes::append_copy(&mut p, &mut f, &ball, 0.5, [3.0, 0.0, 0.0]);
/// assert_eq!(p.len(), 2 * ball.num_vertices());
/// assert_eq!(f.len(), 2 * ball.faces().len());
/// ```
pub fn append_copy(
    positions: &mut Vec<[f64; 3]>,
    faces: &mut Vec<[u32; 3]>,
    mesh: &ManifoldMesh,
    scale: f64,
    offset: [f64; 3],
) {
    let n = positions.len() as u32;
    positions.extend(mesh.positions().iter().map(|q| {
        [
            q[0] * scale + offset[0],
            q[1] * scale + offset[1],
            q[2] * scale + offset[2],
        ]
    }));
    faces.extend(mesh.faces().iter().map(|t| t.map(|i| i + n)));
}

/// The triangles `abc`, `acd` of each quad `[a, b, c, d] = quad(o, i)` of
/// a grid, for `o in 0..n_outer` (slowest) and `i in 0..n_inner`.
pub(super) fn quad_faces(
    n_outer: u32,
    n_inner: u32,
    quad: impl Fn(u32, u32) -> [u32; 4],
) -> Vec<[u32; 3]> {
    let mut f = Vec::with_capacity((2 * n_outer * n_inner) as usize);
    for o in 0..n_outer {
        for i in 0..n_inner {
            let [a, b, c, d] = quad(o, i);
            f.push([a, b, c]);
            f.push([a, c, d]);
        }
    }
    f
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes::testutil::volume;

    #[test]
    fn icosphere_is_outward_and_converges_to_the_ball() {
        for s in 0..4 {
            let m = icosphere(1.0, s);
            assert_eq!(m.num_vertices(), 10 * 4usize.pow(s) + 2);
            assert_eq!(m.euler_characteristic(), 2);
            assert!(volume(&m) > 0.0);
        }
        let v = volume(&icosphere(1.0, 4));
        assert!((v - 4.0 / 3.0 * std::f64::consts::PI).abs() < 0.02);
    }

    #[test]
    fn torus_volume_and_genus() {
        let m = torus(1.0, 0.25, 64, 32);
        assert_eq!(m.genus(), Some(1));
        assert_eq!(m.components().len(), 1);
        let exact = 2.0 * std::f64::consts::PI.powi(2) * 1.0 * 0.25f64.powi(2);
        let v = volume(&m);
        assert!(
            v > 0.0 && (v - exact).abs() / exact < 0.02,
            "{v} vs {exact}"
        );
    }
}
