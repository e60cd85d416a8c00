//! Parts thinner than the grid, kept as sheets.
//!
//! A part much thinner than a cell (the elephant's ears: two layers of
//! triangles almost touching) has no sample inside it: the winding number
//! alone loses it, or leaves scattered samples whose holes are handles.
//! [`sheet_samples`] finds the triangles with no inside sample within
//! [`COVER`] cells of them (*thin* triangles), and makes inside every
//! sample whose cell (a cube of one cell edge centred on the sample)
//! meets a thin triangle: the union of those cells contains the triangle,
//! so the sheet has no holes. Where a sheet meets a thick part, the cells
//! of every triangle within [`JOIN`] cells of a thin one are added too,
//! so that the sheet joins the part's inside instead of floating a cell
//! away from it. Parts at least about three cells thick are untouched.

use crate::mesh::vec3;
use crate::spatial::triangle_meets_box;
use rayon::prelude::*;

/// A triangle is covered by an inside sample within this many cells.
const COVER: f64 = 1.5;

/// Cells of triangles within this many cells (26-steps) of a thin
/// triangle's cells are added too.
const JOIN: usize = 2;

/// The grid of samples: sample `(i, j, k)` at `centre + ((i, j, k) - (dims
/// - 1) / 2) * cell`.
pub(crate) struct Lattice {
    pub centre: [f64; 3],
    pub cell: f64,
    pub dims: [u32; 3],
}

impl Lattice {
    fn coord(&self, k: usize, i: usize) -> f64 {
        self.centre[k] + (i as f64 - (self.dims[k] - 1) as f64 / 2.0) * self.cell
    }
    fn point(&self, i: [usize; 3]) -> [f64; 3] {
        [0, 1, 2].map(|k| self.coord(k, i[k]))
    }
    fn index(&self, i: [usize; 3]) -> usize {
        let [nx, ny, _] = self.dims.map(|d| d as usize);
        i[0] + nx * (i[1] + ny * i[2])
    }
    /// Sample index ranges (per axis, inclusive) of the box `lo..hi` grown
    /// by `grow` cells, kept off the two outer layers (always outside).
    fn range(&self, t: &[[f64; 3]; 3], grow: f64) -> Option<[(usize, usize); 3]> {
        let mut r = [(0, 0); 3];
        for k in 0..3 {
            let lo = t[0][k].min(t[1][k]).min(t[2][k]) - grow * self.cell;
            let hi = t[0][k].max(t[1][k]).max(t[2][k]) + grow * self.cell;
            let half = (self.dims[k] - 1) as f64 / 2.0;
            let a = ((lo - self.centre[k]) / self.cell + half).ceil().max(1.0);
            let b = ((hi - self.centre[k]) / self.cell + half)
                .floor()
                .min(self.dims[k] as f64 - 3.0);
            if a.is_nan() || b.is_nan() || a > b {
                return None;
            }
            r[k] = (a as usize, b as usize);
        }
        Some(r)
    }
    fn each(r: [(usize, usize); 3], mut f: impl FnMut([usize; 3]) -> bool) -> bool {
        for k in r[2].0..=r[2].1 {
            for j in r[1].0..=r[1].1 {
                for i in r[0].0..=r[0].1 {
                    if f([i, j, k]) {
                        return true;
                    }
                }
            }
        }
        false
    }
}

/// The samples (outside now) to make inside so that the parts thinner
/// than the grid stay, as sheets (module doc); sorted.
pub(crate) fn sheet_samples(tris: &[[[f64; 3]; 3]], inside: &[bool], g: &Lattice) -> Vec<usize> {
    let half = [0.5 * g.cell; 3];
    let cells_of = |t: &[[f64; 3]; 3], keep: &dyn Fn(usize) -> bool| -> Vec<usize> {
        let mut out = Vec::new();
        if let Some(r) = g.range(t, 0.5) {
            Lattice::each(r, |i| {
                let s = g.index(i);
                if !inside[s] && keep(s) && triangle_meets_box(t, g.point(i), half) {
                    out.push(s);
                }
                false
            });
        }
        out
    };
    let thin: Vec<bool> = tris
        .par_iter()
        .map(|t| {
            let Some(r) = g.range(t, COVER) else {
                return true;
            };
            !Lattice::each(r, |i| {
                inside[g.index(i)] && {
                    let p = g.point(i);
                    let (q, _) = vec3::closest_on_triangle(p, t[0], t[1], t[2]);
                    vec3::dist(p, q) <= COVER * g.cell
                }
            })
        })
        .collect();
    if !thin.iter().any(|&x| x) {
        return Vec::new();
    }
    let all = |_: usize| true;
    let mut marked: Vec<usize> = tris
        .par_iter()
        .zip(&thin)
        .filter(|(_, th)| **th)
        .flat_map_iter(|(t, _)| cells_of(t, &all))
        .collect();
    marked.sort_unstable();
    marked.dedup();
    // The join zone: JOIN 26-steps around the thin triangles' cells.
    let near = zone(&marked, g.dims, JOIN).expect("marked is not empty");
    let in_zone = |s: usize| near[s];
    let joined: Vec<usize> = tris
        .par_iter()
        .zip(&thin)
        .filter(|(_, th)| !**th)
        .flat_map_iter(|(t, _)| cells_of(t, &in_zone))
        .collect();
    marked.extend(joined);
    marked.sort_unstable();
    marked.dedup();
    marked
}

/// The samples within `steps` 26-steps of `marked`; `None` when `marked`
/// is empty.
pub(crate) fn zone(marked: &[usize], dims: [u32; 3], steps: usize) -> Option<Vec<bool>> {
    if marked.is_empty() {
        return None;
    }
    let [nx, ny, nz] = dims.map(|d| d as usize);
    let mut near = vec![false; nx * ny * nz];
    let j = steps as i64;
    for &s in marked {
        let c = [s % nx, (s / nx) % ny, s / (nx * ny)].map(|x| x as i64);
        for dk in -j..=j {
            for dj in -j..=j {
                for di in -j..=j {
                    let (i, jj, k) = (c[0] + di, c[1] + dj, c[2] + dk);
                    if i >= 0
                        && jj >= 0
                        && k >= 0
                        && (i as usize) < nx
                        && (jj as usize) < ny
                        && (k as usize) < nz
                    {
                        near[i as usize + nx * (jj as usize + ny * k as usize)] = true;
                    }
                }
            }
        }
    }
    Some(near)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lattice(n: u32) -> Lattice {
        Lattice {
            centre: [0.0; 3],
            cell: 1.0,
            dims: [n; 3],
        }
    }

    #[test]
    fn a_sheet_with_nothing_inside_becomes_a_hole_free_layer() {
        // A slanted square (two triangles), no inside sample: every
        // 6-path from one side of the plane to the other meets a marked
        // sample.
        let g = lattice(20);
        let (a, b, c, d) = (
            [-5.0, -5.0, -2.3],
            [5.0, -5.0, 1.1],
            [5.0, 5.0, 2.9],
            [-5.0, 5.0, -0.5],
        );
        let tris = [[a, b, c], [a, c, d]];
        let inside = vec![false; 8000];
        let marked = sheet_samples(&tris, &inside, &g);
        assert!(!marked.is_empty());
        let mut set = vec![false; 8000];
        for &s in &marked {
            set[s] = true;
        }
        // The plane z = f(x, y) through the corners, near enough: for
        // each column (i, j) over the square's middle, going up in k
        // crosses the sheet: some sample of the column must be marked.
        for i in 7..13 {
            for j in 7..13 {
                let hit = (0..20).any(|k| set[g.index([i, j, k])]);
                assert!(hit, "column {i},{j} passes through the sheet");
            }
        }
        // And only samples near it: within a cell (the cube's half
        // diagonal) of the triangles.
        for &s in &marked {
            let p = g.point([s % 20, (s / 20) % 20, s / 400]);
            let dmin = tris
                .iter()
                .map(|t| vec3::dist(p, vec3::closest_on_triangle(p, t[0], t[1], t[2]).0))
                .fold(f64::INFINITY, f64::min);
            assert!(dmin <= 0.87, "{dmin}");
        }
    }

    #[test]
    fn covered_triangles_add_nothing() {
        // A triangle with inside samples right behind it is thick.
        let g = lattice(12);
        let tris = [[[-2.0, -2.0, 0.2], [2.0, -2.0, 0.2], [0.0, 2.0, 0.2]]];
        let mut inside = vec![false; 1728];
        for i in 3..9 {
            for j in 3..9 {
                for k in 2..6 {
                    inside[g.index([i, j, k])] = true;
                }
            }
        }
        assert!(sheet_samples(&tris, &inside, &g).is_empty());
    }
}
