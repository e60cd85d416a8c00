//! Brute-force geometric references for the shape tests (independent of
//! the code under test).

use crate::mesh::{ManifoldMesh, vec3};
use std::collections::HashMap;

/// The corners of the unit square in z = 0, counter-clockwise from the
/// origin: the start of the small hand-made meshes in the unit tests.
pub fn unit_square() -> Vec<[f64; 3]> {
    vec![[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]]
}

/// Signed volume: positive when the faces point outwards.
pub fn volume(m: &ManifoldMesh) -> f64 {
    m.faces()
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| m.positions()[i as usize]);
            vec3::dot(a, vec3::cross(b, c)) / 6.0
        })
        .sum()
}

/// Length of the longest edge.
pub fn longest_edge(m: &ManifoldMesh) -> f64 {
    let pos = m.positions();
    m.edges()
        .iter()
        .map(|&[a, b]| vec3::dist(pos[a as usize], pos[b as usize]))
        .fold(0.0, f64::max)
}

/// Distance from `p` to the surface (brute force over the faces that can
/// be nearest: those with a corner within the nearest corner's distance
/// plus `longest`, the longest edge of the mesh).
pub fn distance_to_surface(m: &ManifoldMesh, p: [f64; 3], longest: f64) -> f64 {
    let pos = m.positions();
    let d: Vec<f64> = pos.iter().map(|&q| vec3::dist(p, q)).collect();
    let nearest = d.iter().copied().fold(f64::INFINITY, f64::min);
    m.faces()
        .iter()
        .filter(|t| t.iter().any(|&v| d[v as usize] <= nearest + longest))
        .map(|t| {
            let [a, b, c] = t.map(|i| pos[i as usize]);
            vec3::dist(p, vec3::closest_on_triangle(p, a, b, c).0)
        })
        .fold(f64::INFINITY, f64::min)
}

/// A hash grid over points for nearest-neighbour queries within a radius.
pub struct PointHash<'a> {
    points: &'a [[f64; 3]],
    cell: f64,
    bins: HashMap<[i64; 3], Vec<usize>>,
}

impl<'a> PointHash<'a> {
    pub fn new(points: &'a [[f64; 3]], cell: f64) -> Self {
        let mut bins: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
        for (i, p) in points.iter().enumerate() {
            bins.entry(p.map(|c| (c / cell).floor() as i64))
                .or_default()
                .push(i);
        }
        PointHash { points, cell, bins }
    }

    /// Distance to the nearest stored point, if one lies within `cell`.
    pub fn nearest_within_cell(&self, q: [f64; 3]) -> Option<f64> {
        let b = q.map(|c| (c / self.cell).floor() as i64);
        let mut best: Option<f64> = None;
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    if let Some(ids) = self.bins.get(&[b[0] + dx, b[1] + dy, b[2] + dz]) {
                        for &i in ids {
                            let d = vec3::dist(self.points[i], q);
                            if d <= self.cell && best.is_none_or(|x| d < x) {
                                best = Some(d);
                            }
                        }
                    }
                }
            }
        }
        best
    }
}

/// Counts the vertices farther than `tol` from the zero set of `f`, by a
/// certificate: a vertex passes when points within `tol` of it (itself,
/// and steps of `tol / 4 .. tol` along the numerical gradient and the six
/// axis directions) take both signs, so a zero lies on the segment
/// joining two of them, inside the ball of radius `tol`.
pub fn vertices_off_zero_set(m: &ManifoldMesh, f: impl Fn([f64; 3]) -> f64, tol: f64) -> usize {
    let e = tol * 1e-3;
    m.positions()
        .iter()
        .filter(|&&p| {
            let g = [0, 1, 2].map(|k| {
                let mut a = p;
                let mut b = p;
                a[k] -= e;
                b[k] += e;
                f(b) - f(a)
            });
            let n = vec3::norm(g).max(1e-300);
            let mut dirs = vec![vec3::scale(g, 1.0 / n), vec3::scale(g, -1.0 / n)];
            for k in 0..3 {
                let mut d = [0.0; 3];
                d[k] = 1.0;
                dirs.push(d);
                d[k] = -1.0;
                dirs.push(d);
            }
            let (mut lo, mut hi) = (f(p), f(p));
            for d in dirs {
                for t in [0.25, 0.5, 0.75, 1.0] {
                    let v = f(vec3::add(p, vec3::scale(d, t * tol)));
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
            }
            !(lo < 0.0 && hi > 0.0)
        })
        .count()
}

/// Volume of `{f < 0}` inside the box `[lo, hi]` by counting the centres
/// of cubes of side `h` (a reference independent of any mesher).
pub fn solid_volume(f: impl Fn([f64; 3]) -> f64, lo: [f64; 3], hi: [f64; 3], h: f64) -> f64 {
    let n = [0, 1, 2].map(|k| ((hi[k] - lo[k]) / h).ceil() as usize);
    let mut count = 0usize;
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                let p = [
                    lo[0] + (i as f64 + 0.5) * h,
                    lo[1] + (j as f64 + 0.5) * h,
                    lo[2] + (k as f64 + 0.5) * h,
                ];
                if f(p) < 0.0 {
                    count += 1;
                }
            }
        }
    }
    count as f64 * h * h * h
}
