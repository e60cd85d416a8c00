//! Open surfaces (with boundary loops) for the tests of the stages that
//! must handle boundaries: spheres with holes, a cylinder, a disk, a grid,
//! and a Möbius strip (as a raw soup).
//!
//! Orientation: the sphere with holes and the cylinder have outward
//! normals; the disk and the grid lie in z = 0 with normals towards +z.

use super::basic::icosphere;
use crate::mesh::{ManifoldMesh, RawMesh, vec3};
use std::f64::consts::TAU;

/// Cap centres of [`sphere_with_holes`]: a Fibonacci lattice of `k` unit
/// vectors (`k >= 1`).
fn fibonacci_points(k: u32) -> Vec<[f64; 3]> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..k)
        .map(|i| {
            let y = 1.0 - 2.0 * (i as f64 + 0.5) / k as f64;
            let r = (1.0 - y * y).max(0.0).sqrt();
            let phi = i as f64 * golden;
            [r * phi.cos(), y, r * phi.sin()]
        })
        .collect()
}

/// A unit sphere (radius 1, centre at the origin, outward normals) with
/// `holes` disjoint round holes: the faces touching the vertices of
/// `holes` spherical caps are removed, the caps centred on a Fibonacci
/// lattice with angular radius 0.35 times the smallest angle between two
/// centres (at most 0.5 rad). Genus 0, `holes` boundary loops, Euler
/// characteristic `2 - holes`. The icosphere is subdivided `subdivisions`
/// times, raised as needed (up to 7) so that the holes stay several edges
/// apart; `holes` is clamped to at most 200.
///
/// ```
/// let m = reebrig::shapes::sphere_with_holes(3, 3);
/// assert_eq!(m.boundary_loops().len(), 3);
/// assert_eq!(m.euler_characteristic(), -1);
/// assert_eq!(m.components()[0].genus, 0);
/// ```
pub fn sphere_with_holes(holes: u32, subdivisions: u32) -> ManifoldMesh {
    let holes = holes.min(200);
    if holes == 0 {
        return icosphere(1.0, subdivisions.min(7));
    }
    let centres = fibonacci_points(holes);
    let mut min_sep = std::f64::consts::PI;
    for i in 0..centres.len() {
        for j in 0..i {
            let c = vec3::dot(centres[i], centres[j]).clamp(-1.0, 1.0);
            min_sep = min_sep.min(c.acos());
        }
    }
    let rho = (0.35 * min_sep).min(0.5);
    // Icosahedron edge: 1.107 rad, halved by every subdivision.
    let mut s = subdivisions.min(7);
    while s < 7 && 1.107 / f64::from(1u32 << s) > 0.1 * min_sep {
        s += 1;
    }
    let sphere = icosphere(1.0, s);
    let n = sphere.num_vertices();
    let mut removed = vec![false; n];
    for c in &centres {
        let mut nearest = (f64::NEG_INFINITY, 0usize);
        let mut any = false;
        for (v, p) in sphere.positions().iter().enumerate() {
            let d = vec3::dot(*p, *c);
            if d > nearest.0 {
                nearest = (d, v);
            }
            if d.clamp(-1.0, 1.0).acos() < rho {
                removed[v] = true;
                any = true;
            }
        }
        if !any {
            removed[nearest.1] = true;
        }
    }
    // A kept vertex keeps the faces between two consecutive kept ring
    // neighbours; remove it when they form no fan (isolated) or several
    // (a bow tie), and repeat until stable.
    loop {
        let mut changed = false;
        for v in 0..n {
            if removed[v] {
                continue;
            }
            let ring: Vec<bool> = sphere
                .one_ring(crate::mesh::VertexId(v as u32))
                .map(|w| removed[w.idx()])
                .collect();
            let m = ring.len();
            let pair = |i: usize| !ring[i % m] && !ring[(i + 1) % m];
            let all = (0..m).all(pair);
            let fans = (0..m).filter(|&i| pair(i) && !pair(i + m - 1)).count();
            if !all && fans != 1 {
                removed[v] = true;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    let mut new_id = vec![u32::MAX; n];
    let mut positions = Vec::new();
    for v in 0..n {
        if !removed[v] {
            new_id[v] = positions.len() as u32;
            positions.push(sphere.positions()[v]);
        }
    }
    let faces: Vec<[u32; 3]> = sphere
        .faces()
        .iter()
        .filter(|t| t.iter().all(|&v| !removed[v as usize]))
        .map(|t| t.map(|v| new_id[v as usize]))
        .collect();
    ManifoldMesh::new(positions, faces).expect("a sphere minus disjoint caps is a manifold")
}

/// An open cylinder (a tube without caps) around the z axis: radius
/// `radius`, from z = 0 to z = `height`, `around` vertices per ring
/// (at least 3) and `along` quads along the axis (at least 1), each quad
/// split in two triangles; normals point away from the axis. Two boundary
/// loops, Euler characteristic 0, `around * (along + 1)` vertices.
///
/// ```
/// let m = reebrig::shapes::open_cylinder(0.5, 2.0, 16, 8);
/// assert_eq!(m.boundary_loops().len(), 2);
/// assert_eq!(m.euler_characteristic(), 0);
/// assert_eq!(m.num_vertices(), 16 * 9);
/// ```
pub fn open_cylinder(radius: f64, height: f64, around: u32, along: u32) -> ManifoldMesh {
    let around = around.max(3);
    let along = along.max(1);
    let mut p = Vec::with_capacity((around * (along + 1)) as usize);
    for j in 0..=along {
        let z = height * j as f64 / along as f64;
        for i in 0..around {
            let t = TAU * i as f64 / around as f64;
            p.push([radius * t.cos(), radius * t.sin(), z]);
        }
    }
    let id = |i: u32, j: u32| j * around + i % around;
    let f = super::basic::quad_faces(along, around, |j, i| {
        [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]
    });
    ManifoldMesh::new(p, f).expect("an open cylinder is a manifold")
}

/// A flat disk of radius `radius` in the plane z = 0, centred at the
/// origin, normals towards +z: a centre vertex and `rings` concentric rings
/// (at least 1), ring `i` with `6 i` vertices, so the triangles are nearly
/// equilateral. `1 + 3 rings (rings + 1)` vertices, one boundary loop,
/// Euler characteristic 1.
///
/// ```
/// let m = reebrig::shapes::disk(1.0, 4);
/// assert_eq!(m.num_vertices(), 1 + 3 * 4 * 5);
/// assert_eq!(m.boundary_loops().len(), 1);
/// assert_eq!(m.euler_characteristic(), 1);
/// ```
pub fn disk(radius: f64, rings: u32) -> ManifoldMesh {
    let rings = rings.max(1);
    let mut p = vec![[0.0, 0.0, 0.0]];
    let mut first = vec![0u32];
    for i in 1..=rings {
        first.push(p.len() as u32);
        let n = 6 * i;
        let r = radius * i as f64 / rings as f64;
        for k in 0..n {
            let t = TAU * k as f64 / n as f64;
            p.push([r * t.cos(), r * t.sin(), 0.0]);
        }
    }
    let mut f = Vec::new();
    for k in 0..6 {
        f.push([0, 1 + k, 1 + (k + 1) % 6]);
    }
    for i in 2..=rings {
        // Zip ring i - 1 (inner) and ring i (outer) by angle; both start at
        // angle 0. Angles compare exactly as fractions a / n_in, b / n_out.
        let (n_in, n_out) = (6 * (i - 1), 6 * i);
        let (fi, fo) = (first[(i - 1) as usize], first[i as usize]);
        let (mut a, mut b) = (0u32, 0u32);
        while a < n_in || b < n_out {
            let inner = |x: u32| fi + x % n_in;
            let outer = |x: u32| fo + x % n_out;
            if b < n_out && (a == n_in || (b + 1) * n_in <= (a + 1) * n_out) {
                f.push([inner(a), outer(b), outer(b + 1)]);
                b += 1;
            } else {
                f.push([inner(a), outer(b), inner(a + 1)]);
                a += 1;
            }
        }
    }
    ManifoldMesh::new(p, f).expect("a disk is a manifold")
}

/// A grid over the unit square [0, 1] x [0, 1] in the plane z = 0, normals
/// towards +z: `nx` by `ny` squares (each at least 1), each split in two
/// triangles along alternating diagonals (so the grid has no preferred
/// direction). `(nx + 1) (ny + 1)` vertices, vertex `(i, j)` at index
/// `j (nx + 1) + i`; one boundary loop, Euler characteristic 1.
///
/// ```
/// let m = reebrig::shapes::plane_grid(4, 3);
/// assert_eq!(m.num_vertices(), 20);
/// assert_eq!(m.num_faces(), 24);
/// assert_eq!(m.boundary_loops().len(), 1);
/// ```
pub fn plane_grid(nx: u32, ny: u32) -> ManifoldMesh {
    let nx = nx.max(1);
    let ny = ny.max(1);
    let mut p = Vec::with_capacity(((nx + 1) * (ny + 1)) as usize);
    for j in 0..=ny {
        for i in 0..=nx {
            p.push([i as f64 / nx as f64, j as f64 / ny as f64, 0.0]);
        }
    }
    let id = |i: u32, j: u32| j * (nx + 1) + i;
    let mut f = Vec::with_capacity((2 * nx * ny) as usize);
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if (i + j) % 2 == 0 {
                f.push([a, b, c]);
                f.push([a, c, d]);
            } else {
                f.push([a, b, d]);
                f.push([b, c, d]);
            }
        }
    }
    ManifoldMesh::new(p, f).expect("a grid is a manifold")
}

/// A Möbius strip as a triangle soup: a band of `n` quads (clamped to at
/// least 3) around the unit circle in z = 0, 0.6 wide, turning half a turn
/// about its centre line, its last quad glued to the first with the half
/// twist. One component, non-orientable, one boundary loop, chi = 0: the
/// one shape here that no [`ManifoldMesh`] can hold, hence the raw soup
/// (for the tests of orientation checks and cuts).
pub fn mobius_strip(n: u32) -> RawMesh {
    let n = n.max(3);
    let mut positions = Vec::new();
    for i in 0..n {
        let a = i as f64 / n as f64 * TAU;
        let h = a / 2.0;
        let (r, z) = (0.3 * h.cos(), 0.3 * h.sin());
        positions.push([(1.0 - r) * a.cos(), (1.0 - r) * a.sin(), -z]);
        positions.push([(1.0 + r) * a.cos(), (1.0 + r) * a.sin(), z]);
    }
    let mut faces = Vec::new();
    for i in 0..n {
        let (a, b) = (2 * i, 2 * i + 1);
        let (c, d) = if i + 1 == n {
            (1, 0)
        } else {
            (2 * i + 2, 2 * i + 3)
        };
        faces.push([a, c, d]);
        faces.push([a, d, b]);
    }
    RawMesh {
        positions,
        faces,
        non_triangle_faces: 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sum over faces of the normal's z component times area (twice).
    fn z_area(m: &ManifoldMesh) -> f64 {
        m.faces()
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| m.positions()[i as usize]);
                vec3::cross(vec3::sub(b, a), vec3::sub(c, a))[2] / 2.0
            })
            .sum()
    }

    #[test]
    fn spheres_with_holes_have_the_right_loops_and_euler() {
        for k in 0..=12u32 {
            let m = sphere_with_holes(k, 2);
            assert_eq!(m.boundary_loops().len(), k as usize, "k = {k}");
            assert_eq!(m.euler_characteristic(), 2 - k as i64, "k = {k}");
            assert_eq!(m.components().len(), 1, "k = {k}");
            assert_eq!(m.components()[0].genus, 0, "k = {k}");
            // Every vertex stays on the unit sphere, and faces point out.
            for p in m.positions() {
                assert!((vec3::norm(*p) - 1.0).abs() < 1e-12);
            }
            for t in m.faces() {
                let [a, b, c] = t.map(|i| m.positions()[i as usize]);
                let n = vec3::cross(vec3::sub(b, a), vec3::sub(c, a));
                assert!(vec3::dot(n, a) > 0.0);
            }
        }
    }

    #[test]
    fn holes_are_round_and_of_similar_size() {
        let m = sphere_with_holes(4, 3);
        let lens: Vec<usize> = m.boundary_loops().iter().map(|l| l.len()).collect();
        let (lo, hi) = (lens.iter().min().unwrap(), lens.iter().max().unwrap());
        assert!(*hi <= 2 * *lo, "{lens:?}");
    }

    #[test]
    fn cylinder_topology_and_orientation() {
        let m = open_cylinder(0.5, 2.0, 12, 5);
        assert_eq!(m.euler_characteristic(), 0);
        assert_eq!(m.boundary_loops().len(), 2);
        assert_eq!(m.components()[0].genus, 0);
        for t in m.faces() {
            let [a, b, c] = t.map(|i| m.positions()[i as usize]);
            let n = vec3::cross(vec3::sub(b, a), vec3::sub(c, a));
            let centre = vec3::scale(vec3::add(vec3::add(a, b), c), 1.0 / 3.0);
            assert!(n[0] * centre[0] + n[1] * centre[1] > 0.0);
        }
        for lp in m.boundary_loops() {
            assert_eq!(lp.len(), 12);
        }
    }

    #[test]
    fn disk_area_and_orientation() {
        for rings in 1..=6 {
            let m = disk(2.0, rings);
            assert_eq!(m.euler_characteristic(), 1);
            assert_eq!(m.boundary_loops().len(), 1);
            assert_eq!(m.boundary_loops()[0].len(), 6 * rings as usize);
            for t in m.faces() {
                let [a, b, c] = t.map(|i| m.positions()[i as usize]);
                assert!(vec3::cross(vec3::sub(b, a), vec3::sub(c, a))[2] > 0.0);
            }
            // Area of the inscribed polygon with 6 rings sides: below pi r^2.
            let n = 6.0 * rings as f64;
            let polygon = 0.5 * n * 4.0 * (TAU / n).sin();
            assert!((z_area(&m) - polygon).abs() < 1e-9, "rings {rings}");
        }
    }

    #[test]
    fn grid_area_and_orientation() {
        let m = plane_grid(7, 5);
        assert_eq!(m.euler_characteristic(), 1);
        assert_eq!(m.boundary_loops().len(), 1);
        assert_eq!(m.boundary_loops()[0].len(), 2 * (7 + 5));
        assert!((z_area(&m) - 1.0).abs() < 1e-12);
        for t in m.faces() {
            let [a, b, c] = t.map(|i| m.positions()[i as usize]);
            assert!(vec3::cross(vec3::sub(b, a), vec3::sub(c, a))[2] > 0.0);
        }
    }
}
