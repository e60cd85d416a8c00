//! The winding number of a closed surface by signed ray crossings.
//!
//! On a closed oriented surface (every edge in two faces of opposite
//! directions) the winding number at a point is an integer: the signed
//! count of the surface's crossings by any ray from it. The ray here goes
//! along `+x`; a grid over the `(y, z)` plane lists, per cell, the
//! triangles whose projected box meets it, so a query reads one cell.
//! Building it is one pass over the triangles (no tree, no moments): the
//! rig asks "inside?" a few hundred times of the conditioned mesh, where
//! the fast winding number's tree cost more than all the queries.
//!
//! Robustness: a ray through a projected edge or vertex counts each
//! crossing once. Every edge's side test is computed from its endpoints in
//! increasing vertex id (so two faces sharing it compute the same float
//! and opposite signs), and a zero is decided as if the point were moved
//! by `(eps, eps^2)` in `(y, z)` (simulation of simplicity): the moved
//! point is strictly inside exactly the triangles of one sheet.

/// The `(y, z)` grid of a closed surface's triangles.
#[derive(Clone, Debug)]
pub(crate) struct CrossingGrid {
    positions: Vec<[f64; 3]>,
    faces: Vec<[u32; 3]>,
    lo: [f64; 2],
    /// Cells per unit length along y and z.
    inv_cell: [f64; 2],
    dims: [usize; 2],
    /// Per cell (row-major, z fastest) its first entry in `entries`.
    start: Vec<u32>,
    /// Face indices, cell by cell.
    entries: Vec<u32>,
}

impl CrossingGrid {
    /// The grid over `faces` of `positions` (indices in range; the
    /// surface closed and consistently oriented for [`Self::winding`]
    /// to be the winding number).
    pub(crate) fn new(positions: &[[f64; 3]], faces: &[[u32; 3]]) -> CrossingGrid {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for p in positions {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k + 1]);
                hi[k] = hi[k].max(p[k + 1]);
            }
        }
        let ext = [0, 1].map(|k| (hi[k] - lo[k]).max(0.0));
        // About one cell per face over the box, at least one per axis.
        let area = (ext[0] * ext[1]).max(f64::MIN_POSITIVE);
        let side = (area / faces.len().max(1) as f64).sqrt();
        let dims = [0, 1].map(|k| {
            let d = (ext[k] / side).ceil();
            if d.is_finite() {
                (d as usize).clamp(1, 4096)
            } else {
                1
            }
        });
        let inv_cell = [0, 1].map(|k| {
            if ext[k] > 0.0 {
                dims[k] as f64 / ext[k]
            } else {
                0.0
            }
        });
        let mut grid = CrossingGrid {
            positions: positions.to_vec(),
            faces: faces.to_vec(),
            lo,
            inv_cell,
            dims,
            start: vec![0; dims[0] * dims[1] + 1],
            entries: Vec::new(),
        };
        let ranges: Vec<[usize; 4]> = faces.iter().map(|t| grid.cell_range(t)).collect();
        for r in &ranges {
            for i in r[0]..=r[1] {
                for j in r[2]..=r[3] {
                    grid.start[i * dims[1] + j + 1] += 1;
                }
            }
        }
        for c in 1..grid.start.len() {
            grid.start[c] += grid.start[c - 1];
        }
        let mut fill = grid.start.clone();
        grid.entries = vec![0; grid.start[grid.start.len() - 1] as usize];
        for (f, r) in ranges.iter().enumerate() {
            for i in r[0]..=r[1] {
                for j in r[2]..=r[3] {
                    let c = i * dims[1] + j;
                    grid.entries[fill[c] as usize] = f as u32;
                    fill[c] += 1;
                }
            }
        }
        grid
    }

    /// The cell of a coordinate pair, clamped to the grid.
    fn cell(&self, y: f64, z: f64) -> [usize; 2] {
        let at = |v: f64, k: usize| {
            let c = ((v - self.lo[k]) * self.inv_cell[k]).floor();
            if c > 0.0 {
                (c as usize).min(self.dims[k] - 1)
            } else {
                0
            }
        };
        [at(y, 0), at(z, 1)]
    }

    /// The cells `[i0, i1, j0, j1]` a face's projected box meets.
    fn cell_range(&self, t: &[u32; 3]) -> [usize; 4] {
        let p = t.map(|v| self.positions[v as usize]);
        let (ylo, yhi) = (
            p[0][1].min(p[1][1]).min(p[2][1]),
            p[0][1].max(p[1][1]).max(p[2][1]),
        );
        let (zlo, zhi) = (
            p[0][2].min(p[1][2]).min(p[2][2]),
            p[0][2].max(p[1][2]).max(p[2][2]),
        );
        let a = self.cell(ylo, zlo);
        let b = self.cell(yhi, zhi);
        [a[0], b[0], a[1], b[1]]
    }

    /// The signed count of crossings of the ray `q + t (1, 0, 0)`, `t > 0`:
    /// the winding number at `q` of a closed, consistently oriented
    /// surface (1 inside an outward one, 0 outside).
    pub(crate) fn winding(&self, q: [f64; 3]) -> i64 {
        let [i, j] = self.cell(q[1], q[2]);
        let c = i * self.dims[1] + j;
        let mut w = 0;
        for &f in &self.entries[self.start[c] as usize..self.start[c + 1] as usize] {
            w += self.crossing(self.faces[f as usize], q);
        }
        w
    }

    /// +1 / -1 when the ray from `q` crosses face `t` (by the sign of its
    /// normal's x), 0 when it misses it.
    fn crossing(&self, t: [u32; 3], q: [f64; 3]) -> i64 {
        let e = [
            self.side(t[1], t[2], q),
            self.side(t[2], t[0], q),
            self.side(t[0], t[1], q),
        ];
        let positive = e.iter().all(|s| s.1);
        let negative = e.iter().all(|s| !s.1);
        if !positive && !negative {
            return 0;
        }
        // Barycentric weights of the projected point (e[k] is opposite
        // corner k); the crossing's x by the same weights.
        let sum = e[0].0 + e[1].0 + e[2].0;
        if sum == 0.0 {
            return 0;
        }
        let p = t.map(|v| self.positions[v as usize][0]);
        let x = (e[0].0 * p[0] + e[1].0 * p[1] + e[2].0 * p[2]) / sum;
        if x > q[0] {
            if positive { 1 } else { -1 }
        } else {
            0
        }
    }

    /// The side of `q` (projected to `(y, z)`) of the directed edge
    /// `a -> b`: its edge function and whether it is positive (`q` on
    /// the left), zeros decided by the perturbation of the module doc,
    /// computed from the endpoints in increasing id.
    fn side(&self, a: u32, b: u32, q: [f64; 3]) -> (f64, bool) {
        let (u, v, flip) = if a < b { (a, b, false) } else { (b, a, true) };
        let (pu, pv) = (self.positions[u as usize], self.positions[v as usize]);
        let (dy, dz) = (pv[1] - pu[1], pv[2] - pu[2]);
        let f = dy * (q[2] - pu[2]) - dz * (q[1] - pu[1]);
        // Moved by (eps, eps^2): f + dy eps^2 - dz eps.
        let pos = if f != 0.0 {
            f > 0.0
        } else if dz != 0.0 {
            dz < 0.0
        } else {
            dy > 0.0
        };
        if flip { (-f, !pos) } else { (f, pos) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::winding_number;
    use crate::shapes::icosphere;

    /// Points against the exact winding number (rounded) on closed
    /// meshes: a sphere, two overlapping spheres (winding 2 where they
    /// overlap), a sphere turned inside out; and points on the grid's
    /// lines and through vertices and edges (cube corners).
    #[test]
    fn signed_crossings_equal_the_exact_winding_number() {
        let s = icosphere(1.0, 2);
        let (p1, f1) = (s.positions().to_vec(), s.faces().to_vec());
        let mut p2 = p1.clone();
        let mut f2 = f1.clone();
        let k = p2.len() as u32;
        p2.extend(p1.iter().map(|p| [p[0] + 0.7, p[1] + 0.1, p[2]]));
        f2.extend(f1.iter().map(|t| t.map(|i| i + k)));
        let f3: Vec<[u32; 3]> = f1.iter().map(|t| [t[0], t[2], t[1]]).collect();
        let mut points = crate::spatial::bvh::tests::points(400, -1.6, 2.2, 7);
        // Through vertices and along edges of the sphere (projected).
        points.extend(p1.iter().take(40).map(|p| [p[0] - 3.0, p[1], p[2]]));
        points.extend(p1.iter().take(40).map(|p| [0.5 * p[0], p[1], p[2]]));
        for (pos, faces) in [(&p1, &f1), (&p2, &f2), (&p1, &f3)] {
            let g = CrossingGrid::new(pos, faces);
            for &q in &points {
                let exact = winding_number(pos, faces, q);
                if (exact - exact.round()).abs() > 1e-6 {
                    continue; // on the surface
                }
                assert_eq!(g.winding(q), exact.round() as i64, "{q:?}");
            }
        }
    }

    /// A cube split along its face diagonals, queried through its
    /// vertices, edges and diagonals (every tie of the side test).
    #[test]
    fn ties_on_edges_and_vertices_count_once() {
        let cube = crate::eval::tests::cube();
        let (pos, faces) = (cube.positions, cube.faces);
        let g = CrossingGrid::new(&pos, &faces);
        let mut sign = 0;
        for y in [0.0, 0.25, 0.5, 1.0] {
            for z in [0.0, 0.5, 0.75, 1.0] {
                let inside = g.winding([0.5, y, z]);
                let outside = g.winding([-0.5, y, z]);
                let beyond = g.winding([1.5, y, z]);
                assert_eq!((outside, beyond), (0, 0), "{y} {z}");
                if y > 0.0 && y < 1.0 && z > 0.0 && z < 1.0 {
                    assert_eq!(inside.abs(), 1, "{y} {z}");
                    sign = inside;
                }
            }
        }
        // The faces are outward (normals out): +1 inside.
        assert_eq!(sign, 1);
    }
}
