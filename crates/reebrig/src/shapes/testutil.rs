//! Brute-force geometric references for the shape tests (independent of
//! the code under test).

use crate::mesh::{ManifoldMesh, vec3};
use std::collections::HashMap;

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

/// Generalized winding number of a closed mesh around `p` (1 inside,
/// 0 outside for an outward mesh): sum of signed solid angles / 4 pi
/// (Van Oosterom and Strackee).
pub fn winding_number(m: &ManifoldMesh, p: [f64; 3]) -> f64 {
    let mut total = 0.0;
    for t in m.faces() {
        let [a, b, c] = t.map(|i| vec3::sub(m.positions()[i as usize], p));
        let (la, lb, lc) = (vec3::norm(a), vec3::norm(b), vec3::norm(c));
        let num = vec3::dot(a, vec3::cross(b, c));
        let den = la * lb * lc + vec3::dot(a, b) * lc + vec3::dot(b, c) * la + vec3::dot(c, a) * lb;
        total += 2.0 * num.atan2(den);
    }
    total / (4.0 * std::f64::consts::PI)
}

/// Distance from `p` to the triangle `abc` (Ericson, Real-Time Collision
/// Detection, 5.1.5).
pub fn point_triangle_distance(p: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    use vec3::{add, dist, dot, scale, sub};
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ap = sub(p, a);
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return dist(p, a);
    }
    let bp = sub(p, b);
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return dist(p, b);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return dist(p, add(a, scale(ab, v)));
    }
    let cp = sub(p, c);
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return dist(p, c);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return dist(p, add(a, scale(ac, w)));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return dist(p, add(b, scale(sub(c, b), w)));
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    dist(p, add(a, add(scale(ab, v), scale(ac, w))))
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
            point_triangle_distance(p, a, b, c)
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
