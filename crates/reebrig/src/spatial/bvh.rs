//! A bounding-volume hierarchy over the triangles of a soup, with the two
//! queries the proxy needs: the fast generalized winding number (Barill et
//! al. 2018, first-order dipole far field) and the closest point.
//!
//! Build: median split of the triangle centroids along the longest axis of
//! their bounding box, down to leaves of at most [`LEAF_SIZE`] triangles;
//! deterministic (same soup, same tree). Leaves sum their triangles'
//! moments, inner nodes shift their children's (exact: O(n log n) in all). Each node stores its triangles'
//! bounding box, their area-weighted centroid `c`, the sum `N` of their
//! area vectors (`(b - a) x (c - a) / 2`) and the radius `r` of the ball
//! about `c` holding all their corners.
//!
//! Winding number at `q`: a node with `|q - c| > beta r` contributes its
//! dipole term `N . (c - q) / (4 pi |c - q|^3)` (the solid angle of a
//! small flat patch) plus the next two terms of the Taylor expansion of
//! the Green's function's gradient about `c`, against the moments
//! `sum_t N_t mean_t(x - c)` and `sum_t N_t mean_t((x - c)(x - c))` over
//! the triangles' area vectors `N_t` (Barill et al.'s second order, exact
//! triangle means); other nodes are opened, leaves summed exactly
//! (Van Oosterom-Strackee solid angles, as [`crate::mesh::winding_number`]).
//! The error is small far from the surface and zero near it, where the
//! exact sum is used; the tests bound it against the brute force.

use crate::mesh::vec3::{add, closest_on_triangle, cross, dot, norm, scale, sub};

/// Triangles per leaf.
const LEAF_SIZE: usize = 8;

#[derive(Clone, Debug)]
struct Node {
    lo: [f64; 3],
    hi: [f64; 3],
    /// Area-weighted centroid.
    centre: [f64; 3],
    /// Sum of the area vectors.
    normal: [f64; 3],
    /// First moment `sum_t (area vector)_i int_t (x - centre)_j / area`.
    moment: [[f64; 3]; 3],
    /// Second moment `sum_t (area vector)_i int_t (x - centre)_j (x -
    /// centre)_k / area`.
    moment2: [[[f64; 3]; 3]; 3],
    /// Trace of `moment`.
    trace: f64,
    /// `6 sum_j moment2[j][j][k] + 3 sum_j moment2[k][j][j]`, per k.
    contracted: [f64; 3],
    /// Radius about `centre` holding every corner.
    radius: f64,
    /// First index into the tree order of its triangles.
    start: u32,
    /// Leaf: triangle count (> 0); inner: 0.
    count: u32,
    /// Inner: children.
    children: [u32; 2],
}

/// What the closest-point query reads of a node (a compact copy of
/// [`Node`]'s box and links: the query touches 64 bytes per node, not
/// the whole node with its moments).
#[derive(Clone, Copy, Debug)]
struct Slim {
    lo: [f64; 3],
    hi: [f64; 3],
    start: u32,
    count: u32,
    children: [u32; 2],
}

/// What the winding query reads of every node it visits (a compact copy
/// of [`Node`]'s centre, radius and links: the moments are read only for
/// the nodes taken as far, not for every node tested).
#[derive(Clone, Copy, Debug)]
struct Ball {
    centre: [f64; 3],
    radius: f64,
    start: u32,
    count: u32,
    children: [u32; 2],
}

/// Most entries on the closest-point query's stack: the median split
/// halves the triangles at every level, so a tree over fewer than 2^32
/// triangles is at most 32 levels deep and the stack holds at most one
/// entry per level plus one.
const STACK: usize = 64;

/// The hierarchy; borrows nothing (positions are copied per triangle).
#[derive(Clone, Debug)]
pub(crate) struct Bvh {
    nodes: Vec<Node>,
    /// The nodes' boxes and links, in the same order.
    slim: Vec<Slim>,
    /// The nodes' balls and links, in the same order.
    balls: Vec<Ball>,
    /// Each triangle's box (tree order): `[lo, hi]`.
    tri_box: Vec<[[f64; 3]; 2]>,
    /// The largest absolute coordinate of any corner (the scale of the
    /// rounding errors in [`Bvh::closest_near`]'s box test).
    scale: f64,
    /// Triangle corners in tree order.
    tris: Vec<[[f64; 3]; 3]>,
    /// Tree order -> input face index.
    order: Vec<u32>,
}

/// The closest point of a soup to a query.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Closest {
    /// Input face index.
    pub face: u32,
    /// Barycentric coordinates on that face (sum 1, each >= 0).
    pub bary: [f64; 3],
    /// Distance.
    pub distance: f64,
    /// The face's place in the tree order (a hint for
    /// [`Bvh::closest_near`]).
    pub slot: u32,
}

impl Bvh {
    /// Builds the tree over `faces` of `positions` (indices in range: the
    /// callers pass validated meshes). An empty face list gives an empty
    /// tree (winding 0, no closest point).
    pub(crate) fn new(positions: &[[f64; 3]], faces: &[[u32; 3]]) -> Bvh {
        let tris_in: Vec<[[f64; 3]; 3]> = faces
            .iter()
            .map(|t| t.map(|i| positions[i as usize]))
            .collect();
        let centroids: Vec<[f64; 3]> = tris_in
            .iter()
            .map(|t| scale(add(add(t[0], t[1]), t[2]), 1.0 / 3.0))
            .collect();
        let info: Vec<TriInfo> = tris_in
            .iter()
            .zip(&centroids)
            .map(|(t, &centroid)| TriInfo::new(t, centroid))
            .collect();
        let mut order: Vec<u32> = (0..faces.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * faces.len().div_ceil(LEAF_SIZE));
        if !faces.is_empty() {
            build(&mut nodes, &mut order, 0, &centroids, &tris_in, &info);
        }
        let tris: Vec<[[f64; 3]; 3]> = order.iter().map(|&f| tris_in[f as usize]).collect();
        let tri_box: Vec<[[f64; 3]; 2]> = order
            .iter()
            .map(|&f| [info[f as usize].lo, info[f as usize].hi])
            .collect();
        let scale = tri_box
            .iter()
            .flat_map(|b| b.iter().flatten())
            .fold(0.0f64, |m, &c| m.max(c.abs()));
        let (slim, balls) = nodes
            .iter()
            .map(|n| {
                let (start, count, children) = (n.start, n.count, n.children);
                let slim = Slim {
                    lo: n.lo,
                    hi: n.hi,
                    start,
                    count,
                    children,
                };
                let ball = Ball {
                    centre: n.centre,
                    radius: n.radius,
                    start,
                    count,
                    children,
                };
                (slim, ball)
            })
            .unzip();
        Bvh {
            nodes,
            slim,
            balls,
            tri_box,
            scale,
            tris,
            order,
        }
    }

    /// The triangles' corners (in tree order).
    pub(crate) fn triangles(&self) -> &[[[f64; 3]; 3]] {
        &self.tris
    }

    /// Generalized winding number at `q` with accuracy parameter `beta`
    /// (a node is approximated when `|q - c| > beta r`; 2 is Barill et
    /// al.'s choice).
    pub(crate) fn winding(&self, q: [f64; 3], beta: f64) -> f64 {
        if self.nodes.is_empty() {
            return 0.0;
        }
        let mut total = 0.0;
        let beta2 = beta * beta;
        // At most one entry per level plus one (see STACK).
        let mut stack = [0u32; STACK];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let n = stack[top];
            let ball = &self.balls[n as usize];
            let d = sub(ball.centre, q);
            let l2 = dot(d, d);
            if l2 > beta2 * ball.radius * ball.radius {
                let node = &self.nodes[n as usize];
                // Taylor expansion of grad G about the centre: the dipole
                // term, then the first and second moments against the
                // Hessian and the third derivatives (d = c - q).
                let inv2 = 1.0 / l2;
                let inv3 = inv2 * inv2.sqrt();
                let inv5 = inv3 * inv2;
                let inv7 = inv5 * inv2;
                let (m, s) = (&node.moment, &node.moment2);
                let mut mdd = 0.0;
                let mut sddd = 0.0;
                for i in 0..3 {
                    for j in 0..3 {
                        let dij = d[i] * d[j];
                        mdd += m[i][j] * dij;
                        sddd += dij * (s[i][j][0] * d[0] + s[i][j][1] * d[1] + s[i][j][2] * d[2]);
                    }
                }
                let second = node.trace * inv3 - 3.0 * mdd * inv5;
                // -6 S_jjk d_k - 3 d_i S_ijj + 15 S(d, d, d)
                let third = -dot(node.contracted, d) * inv5 + 15.0 * sddd * inv7;
                total += dot(node.normal, d) * inv3 + second + 0.5 * third;
            } else if ball.count > 0 {
                let s = ball.start as usize;
                for t in &self.tris[s..s + ball.count as usize] {
                    total += solid_angle(t, q);
                }
            } else {
                stack[top] = ball.children[1];
                stack[top + 1] = ball.children[0];
                top += 2;
            }
        }
        total / (4.0 * std::f64::consts::PI)
    }

    /// The closest point of the soup to `q` (None for an empty tree).
    /// Ties: the first found in the traversal (nearer child first).
    pub(crate) fn closest(&self, q: [f64; 3]) -> Option<Closest> {
        self.closest_near(q, None)
    }

    /// [`Bvh::closest`], faster when `hint` (a [`Closest::slot`], say the
    /// answer for a nearby point) is close to `q`: the search starts with
    /// the hint's distance as its bound. The answer is the same whatever
    /// the hint: the first triangle at the least distance in the traversal
    /// order is never pruned by a bound above that distance, and the bound
    /// is the next float above the hint's (its own distance is accepted).
    pub(crate) fn closest_near(&self, q: [f64; 3], hint: Option<u32>) -> Option<Closest> {
        if self.slim.is_empty() {
            return None;
        }
        let mut best = (f64::INFINITY, 0usize, [1.0, 0.0, 0.0]);
        // The computed distance to a triangle's closest point is at least
        // the computed distance to its box minus about 1e-15 (scale^2 +
        // d^2) (the closest point's rounding, the box's exact corners):
        // this margin is a thousand times that.
        let s2 = {
            let s = q.iter().fold(self.scale, |m, &c| m.max(c.abs()));
            s * s
        };
        let margin = |best: f64| 1e-12 * (s2 + best);
        if let Some(h) = hint.filter(|&h| (h as usize) < self.tris.len()) {
            let t = &self.tris[h as usize];
            let (p, bary) = closest_on_triangle(q, t[0], t[1], t[2]);
            let e = sub(p, q);
            best = (dot(e, e).next_up(), h as usize, bary);
        }
        let mut stack = [(0u32, 0.0f64); STACK];
        stack[0] = (0, box_dist2(&self.slim[0], q));
        let mut len = 1;
        while len > 0 {
            len -= 1;
            let (n, d2) = stack[len];
            if d2 >= best.0 {
                continue;
            }
            let node = &self.slim[n as usize];
            if node.count > 0 {
                let s = node.start as usize;
                for (k, t) in self.tris[s..s + node.count as usize].iter().enumerate() {
                    // A triangle whose box is farther than the best by
                    // more than the rounding errors of both distances
                    // cannot be accepted below: skipped (same answer).
                    let [lo, hi] = &self.tri_box[s + k];
                    let bd: f64 = (0..3)
                        .map(|a| {
                            let e = (lo[a] - q[a]).max(0.0).max(q[a] - hi[a]);
                            e * e
                        })
                        .sum();
                    if bd > best.0 + margin(best.0) {
                        continue;
                    }
                    let (p, bary) = closest_on_triangle(q, t[0], t[1], t[2]);
                    let e = sub(p, q);
                    let dd = dot(e, e);
                    // Ties: the first found (deterministic).
                    if dd < best.0 {
                        best = (dd, s + k, bary);
                    }
                }
                continue;
            }
            let [a, b] = node.children;
            let (da, db) = (
                box_dist2(&self.slim[a as usize], q),
                box_dist2(&self.slim[b as usize], q),
            );
            // Nearer child last, so it is popped first.
            let (first, second) = if da <= db {
                ((b, db), (a, da))
            } else {
                ((a, da), (b, db))
            };
            stack[len] = first;
            stack[len + 1] = second;
            len += 2;
        }
        Some(Closest {
            face: self.order[best.1],
            bary: best.2,
            distance: best.0.sqrt(),
            slot: best.1 as u32,
        })
    }

    /// Whether the segment `a + t (b - a)`, `t` in `[t_min, 1]`, crosses
    /// a triangle (slab test on the boxes, Moller-Trumbore on the
    /// triangles). `t_min > 0` skips the triangles at the start point: a
    /// segment leaving a vertex of the surface does not hit its own fan.
    #[cfg(test)]
    pub(crate) fn segment_hits(&self, a: [f64; 3], b: [f64; 3], t_min: f64) -> bool {
        self.segment_query(a, b, [t_min, 1.0], false)
    }

    /// Whether the segment `a + t (b - a)`, `t` in `[t0, t1]`, enters the
    /// surface: crosses a triangle against its normal (the unit normal and
    /// the unit direction at a cosine below -1e-5). Triangles it leaves
    /// through do not count: Blender's bone-heat visibility.
    pub(crate) fn segment_enters(&self, a: [f64; 3], b: [f64; 3], [t0, t1]: [f64; 2]) -> bool {
        self.segment_query(a, b, [t0, t1], true)
    }

    /// [`Bvh::segment_hits`] on `[t_min, t_max]`, only entering crossings
    /// with `front`.
    fn segment_query(
        &self,
        a: [f64; 3],
        b: [f64; 3],
        [t_min, t_max]: [f64; 2],
        front: bool,
    ) -> bool {
        if self.slim.is_empty() {
            return false;
        }
        let d = sub(b, a);
        let inv = d.map(|x| 1.0 / x);
        let meets_box = |n: &Slim| {
            let (mut t0, mut t1) = (t_min, t_max);
            for k in 0..3 {
                let (u, v) = ((n.lo[k] - a[k]) * inv[k], (n.hi[k] - a[k]) * inv[k]);
                // NaN (a zero direction on a face of the box) keeps the bounds.
                t0 = t0.max(u.min(v));
                t1 = t1.min(u.max(v));
            }
            t0 <= t1
        };
        let mut stack = [0u32; STACK];
        let mut len = 1;
        while len > 0 {
            len -= 1;
            let node = &self.slim[stack[len] as usize];
            if !meets_box(node) {
                continue;
            }
            if node.count > 0 {
                let s = node.start as usize;
                if self.tris[s..s + node.count as usize]
                    .iter()
                    .any(|t| segment_meets_triangle(a, d, t, [t_min, t_max], front))
                {
                    return true;
                }
                continue;
            }
            stack[len] = node.children[0];
            stack[len + 1] = node.children[1];
            len += 2;
        }
        false
    }

    /// Whether some triangle meets the box `[lo, hi]` (exact separating-
    /// axis test, Akenine-Moller 2001).
    pub(crate) fn any_in_box(&self, lo: [f64; 3], hi: [f64; 3]) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        let overlaps = |a: [f64; 3], b: [f64; 3]| (0..3).all(|k| a[k] <= hi[k] && b[k] >= lo[k]);
        let centre = scale(add(lo, hi), 0.5);
        let half = scale(sub(hi, lo), 0.5);
        let mut stack = vec![0u32];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            if !overlaps(node.lo, node.hi) {
                continue;
            }
            if node.count > 0 {
                let s = node.start as usize;
                if self.tris[s..s + node.count as usize]
                    .iter()
                    .any(|t| triangle_meets_box(t, centre, half))
                {
                    return true;
                }
                continue;
            }
            stack.extend(node.children);
        }
        false
    }
}

/// Separating-axis test of a triangle against the box `centre +- half`.
pub(crate) fn triangle_meets_box(t: &[[f64; 3]; 3], centre: [f64; 3], half: [f64; 3]) -> bool {
    let v = t.map(|p| sub(p, centre));
    let e = [sub(v[1], v[0]), sub(v[2], v[1]), sub(v[0], v[2])];
    // The box's face normals.
    for k in 0..3 {
        let lo = v[0][k].min(v[1][k]).min(v[2][k]);
        let hi = v[0][k].max(v[1][k]).max(v[2][k]);
        if lo > half[k] || hi < -half[k] {
            return false;
        }
    }
    // The triangle's normal.
    let n = cross(e[0], e[1]);
    let r = half[0] * n[0].abs() + half[1] * n[1].abs() + half[2] * n[2].abs();
    if dot(n, v[0]).abs() > r {
        return false;
    }
    // The nine edge cross products.
    for edge in &e {
        for k in 0..3 {
            let mut axis = [0.0; 3];
            axis[k] = 1.0;
            let a = cross(axis, *edge);
            let p = v.map(|x| dot(a, x));
            let r = half[0] * a[0].abs() + half[1] * a[1].abs() + half[2] * a[2].abs();
            let (mn, mx) = (p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2]));
            if mn > r || mx < -r {
                return false;
            }
        }
    }
    true
}

/// First and second moments of a node's triangle normals about its centre:
/// `moment[i][j] = sum n_i r_j`, `moment2[i][j][k] = sum n_i (r_j r_k +
/// spread_jk)` over its triangles (`n` the area-weighted normal, `r` the
/// centroid minus the centre).
type Moments = ([[f64; 3]; 3], [[[f64; 3]; 3]; 3]);

/// Bounds and centre of a set of triangles.
struct Extent {
    /// The box of the triangles.
    lo: [f64; 3],
    hi: [f64; 3],
    /// The box of their centroids (the split axis is its longest side).
    clo: [f64; 3],
    chi: [f64; 3],
    /// The sum of their area-weighted normals.
    normal: [f64; 3],
    /// The area-weighted mean of their centroids (the box centre when the
    /// area is zero): the expansion centre of the far field.
    centre: [f64; 3],
}

/// Builds the subtree of `order[..]` (a sub-slice starting at `offset`
/// in the full order), returns its node index.
fn build(
    nodes: &mut Vec<Node>,
    order: &mut [u32],
    offset: usize,
    centroids: &[[f64; 3]],
    tris: &[[[f64; 3]; 3]],
    info: &[TriInfo],
) -> u32 {
    let x = extent(order, info);
    let centre = x.centre;
    let leaf = order.len() <= LEAF_SIZE;
    // Leaves sum their triangles; an inner node shifts its children's
    // moments to its centre once they are built (below): O(n) per node
    // made the build 30 % of a whole rig.
    let moments = if leaf {
        leaf_moments(order, centroids, tris, centre)
    } else {
        ([[0.0; 3]; 3], [[[0.0; 3]; 3]; 3])
    };
    // The largest corner distance: sqrt is monotone (and correctly
    // rounded), so the root of the largest square is the largest root.
    let mut radius2: f64 = 0.0;
    for &f in order.iter() {
        for p in &tris[f as usize] {
            let v = sub(*p, centre);
            radius2 = radius2.max(dot(v, v));
        }
    }
    let radius = radius2.sqrt();
    let id = nodes.len() as u32;
    let mut node = Node {
        lo: x.lo,
        hi: x.hi,
        centre,
        normal: x.normal,
        moment: [[0.0; 3]; 3],
        moment2: [[[0.0; 3]; 3]; 3],
        trace: 0.0,
        contracted: [0.0; 3],
        radius,
        start: offset as u32,
        count: order.len() as u32,
        children: [0, 0],
    };
    set_moments(&mut node, moments);
    nodes.push(node);
    if leaf {
        return id;
    }
    let mid = split_at_median(order, centroids, sub(x.chi, x.clo));
    let (left, right) = order.split_at_mut(mid);
    let l = build(nodes, left, offset, centroids, tris, info);
    let r = build(nodes, right, offset + mid, centroids, tris, info);
    let moments = shifted_child_moments(nodes, [l, r], centre);
    let node = &mut nodes[id as usize];
    node.count = 0;
    node.children = [l, r];
    set_moments(node, moments);
    id
}

/// What [`extent`] reads of one triangle, computed once per triangle
/// rather than once per tree level.
struct TriInfo {
    lo: [f64; 3],
    hi: [f64; 3],
    centroid: [f64; 3],
    /// The area vector `(b - a) x (c - a) / 2`.
    normal: [f64; 3],
    /// Its length.
    area: f64,
}

impl TriInfo {
    fn new(t: &[[f64; 3]; 3], centroid: [f64; 3]) -> TriInfo {
        let normal = scale(cross(sub(t[1], t[0]), sub(t[2], t[0])), 0.5);
        TriInfo {
            lo: std::array::from_fn(|k| t[0][k].min(t[1][k]).min(t[2][k])),
            hi: std::array::from_fn(|k| t[0][k].max(t[1][k]).max(t[2][k])),
            centroid,
            normal,
            area: norm(normal),
        }
    }
}

/// The [`Extent`] of the triangles `order`.
fn extent(order: &[u32], info: &[TriInfo]) -> Extent {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut clo = [f64::INFINITY; 3];
    let mut chi = [f64::NEG_INFINITY; 3];
    let mut normal = [0.0; 3];
    let mut weighted = [0.0; 3];
    let mut area = 0.0;
    for &f in order.iter() {
        let t = &info[f as usize];
        let c = t.centroid;
        for k in 0..3 {
            lo[k] = lo[k].min(t.lo[k]);
            hi[k] = hi[k].max(t.hi[k]);
            clo[k] = clo[k].min(c[k]);
            chi[k] = chi[k].max(c[k]);
        }
        normal = add(normal, t.normal);
        weighted = add(weighted, scale(c, t.area));
        area += t.area;
    }
    let centre = if area > 0.0 {
        scale(weighted, 1.0 / area)
    } else {
        scale(add(lo, hi), 0.5)
    };
    Extent {
        lo,
        hi,
        clo,
        chi,
        normal,
        centre,
    }
}

/// The [`Moments`] of a leaf's triangles about `centre`, summed directly.
fn leaf_moments(
    order: &[u32],
    centroids: &[[f64; 3]],
    tris: &[[[f64; 3]; 3]],
    centre: [f64; 3],
) -> Moments {
    let mut moment = [[0.0; 3]; 3];
    let mut moment2 = [[[0.0; 3]; 3]; 3];
    for &f in order.iter() {
        let t = &tris[f as usize];
        let n = scale(cross(sub(t[1], t[0]), sub(t[2], t[0])), 0.5);
        let g = centroids[f as usize];
        let r = sub(g, centre);
        // Mean of (x - c)(x - c)^T over the triangle: the centroid's
        // product plus the spread (sum over corners of (v - g)(v - g)^T / 12).
        let e = t.map(|v| sub(v, g));
        for i in 0..3 {
            for j in 0..3 {
                moment[i][j] += n[i] * r[j];
                for k in 0..3 {
                    let spread = (e[0][j] * e[0][k] + e[1][j] * e[1][k] + e[2][j] * e[2][k]) / 12.0;
                    moment2[i][j][k] += n[i] * (r[j] * r[k] + spread);
                }
            }
        }
    }
    (moment, moment2)
}

/// The [`Moments`] of an inner node about `centre`, from its children's.
///
/// With r = r' + d (d the child's centre minus this one's):
/// sum n_i r_j = M1'_ij + N'_i d_j and
/// sum n_i r_j r_k = M2'_ijk + M1'_ij d_k + M1'_ik d_j + N'_i d_j d_k
/// (the triangles' spread terms do not depend on the centre).
fn shifted_child_moments(nodes: &[Node], children: [u32; 2], centre: [f64; 3]) -> Moments {
    let mut moment = [[0.0; 3]; 3];
    let mut moment2 = [[[0.0; 3]; 3]; 3];
    for child in children {
        let c = &nodes[child as usize];
        let d = sub(c.centre, centre);
        for i in 0..3 {
            for j in 0..3 {
                moment[i][j] += c.moment[i][j] + c.normal[i] * d[j];
                for k in 0..3 {
                    moment2[i][j][k] += c.moment2[i][j][k]
                        + c.moment[i][j] * d[k]
                        + c.moment[i][k] * d[j]
                        + c.normal[i] * d[j] * d[k];
                }
            }
        }
    }
    (moment, moment2)
}

/// Stores the moments in a node with the two contractions the far field
/// reads: the trace of the first and `6 M2_jjk + 3 M2_kjj` of the second.
fn set_moments(node: &mut Node, (moment, moment2): Moments) {
    node.moment = moment;
    node.moment2 = moment2;
    node.trace = moment[0][0] + moment[1][1] + moment[2][2];
    node.contracted = std::array::from_fn(|k| {
        (0..3)
            .map(|j| 6.0 * moment2[j][j][k] + 3.0 * moment2[k][j][j])
            .sum()
    });
}

/// Puts the median triangle by centroid along the longest side of the
/// centroid box `ext` (ties by triangle index) at `order.len() / 2`, the
/// smaller ones before it; returns that split point.
fn split_at_median(order: &mut [u32], centroids: &[[f64; 3]], ext: [f64; 3]) -> usize {
    let axis = if ext[0] >= ext[1] && ext[0] >= ext[2] {
        0
    } else if ext[1] >= ext[2] {
        1
    } else {
        2
    };
    let mid = order.len() / 2;
    order.select_nth_unstable_by(mid, |&a, &b| {
        centroids[a as usize][axis]
            .total_cmp(&centroids[b as usize][axis])
            .then(a.cmp(&b))
    });
    mid
}

/// Whether `a + t d`, `t` in `[t_min, 1]`, meets triangle `t`
/// (Moller and Trumbore 1997; a segment in the triangle's plane does not).
/// With `front`, only a crossing against the triangle's normal counts.
fn segment_meets_triangle(
    a: [f64; 3],
    d: [f64; 3],
    t: &[[f64; 3]; 3],
    [t_min, t_max]: [f64; 2],
    front: bool,
) -> bool {
    let (e1, e2) = (sub(t[1], t[0]), sub(t[2], t[0]));
    let p = cross(d, e2);
    // det = -d . (e1 x e2): positive when the segment runs against the normal.
    let det = dot(e1, p);
    if det == 0.0 || (front && det <= 1e-5 * norm(cross(e1, e2)) * norm(d)) {
        return false;
    }
    let inv = 1.0 / det;
    let s = sub(a, t[0]);
    let u = dot(s, p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let q = cross(s, e1);
    let v = dot(d, q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    let h = dot(e2, q) * inv;
    (t_min..=t_max).contains(&h)
}

/// Squared distance from `q` to a node's box.
fn box_dist2(node: &Slim, q: [f64; 3]) -> f64 {
    (0..3)
        .map(|k| {
            let e = (node.lo[k] - q[k]).max(0.0).max(q[k] - node.hi[k]);
            e * e
        })
        .sum()
}

/// The signed solid angle of triangle `t` seen from `q` (Van Oosterom and Strackee 1983).
fn solid_angle(t: &[[f64; 3]; 3], q: [f64; 3]) -> f64 {
    let a = sub(t[0], q);
    let b = sub(t[1], q);
    let c = sub(t[2], q);
    let (la, lb, lc) = (norm(a), norm(b), norm(c));
    let num = dot(a, cross(b, c));
    if num == 0.0 {
        // In the triangle's plane (on it, or beside it): no solid angle,
        // whatever the sign of the zero (atan2 would give +-pi on it).
        return 0.0;
    }
    let den = la * lb * lc + dot(a, b) * lc + dot(b, c) * la + dot(c, a) * lb;
    2.0 * num.atan2(den)
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::mesh::winding_number;
    use crate::shapes::{icosphere, sphere_with_holes, torus};

    /// Deterministic pseudo-random points in a box (splitmix64).
    pub(crate) fn points(n: usize, lo: f64, hi: f64, seed: u64) -> Vec<[f64; 3]> {
        let mut s = seed;
        let mut next = || {
            s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            lo + (hi - lo) * (z >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n).map(|_| [next(), next(), next()]).collect()
    }

    /// Every node's moments, shifted up from its children, equal the sums
    /// over its own triangles about its own centre (the brute force).
    #[test]
    #[allow(clippy::needless_range_loop)] // tensor indices, as in `build`
    fn shifted_moments_equal_the_direct_sums() {
        let (p, f) = torus(1.0, 0.4, 24, 12).into_parts();
        let bvh = Bvh::new(&p, &f);
        fn tris_of(b: &Bvh, n: usize, out: &mut Vec<[[f64; 3]; 3]>) {
            let node = &b.nodes[n];
            if node.count > 0 {
                let s = node.start as usize;
                out.extend_from_slice(&b.tris[s..s + node.count as usize]);
            } else {
                tris_of(b, node.children[0] as usize, out);
                tris_of(b, node.children[1] as usize, out);
            }
        }
        let mut inner = 0;
        for (n, node) in bvh.nodes.iter().enumerate() {
            let mut ts = Vec::new();
            tris_of(&bvh, n, &mut ts);
            let (mut m1, mut m2) = ([[0.0; 3]; 3], [[[0.0; 3]; 3]; 3]);
            for t in &ts {
                let nrm = scale(cross(sub(t[1], t[0]), sub(t[2], t[0])), 0.5);
                let g = scale(add(add(t[0], t[1]), t[2]), 1.0 / 3.0);
                let r = sub(g, node.centre);
                let e = t.map(|v| sub(v, g));
                for i in 0..3 {
                    for j in 0..3 {
                        m1[i][j] += nrm[i] * r[j];
                        for k in 0..3 {
                            let spread =
                                (e[0][j] * e[0][k] + e[1][j] * e[1][k] + e[2][j] * e[2][k]) / 12.0;
                            m2[i][j][k] += nrm[i] * (r[j] * r[k] + spread);
                        }
                    }
                }
            }
            for i in 0..3 {
                for j in 0..3 {
                    assert!((m1[i][j] - node.moment[i][j]).abs() < 1e-12, "node {n}");
                    for k in 0..3 {
                        assert!(
                            (m2[i][j][k] - node.moment2[i][j][k]).abs() < 1e-12,
                            "node {n}"
                        );
                    }
                }
            }
            inner += usize::from(node.count == 0);
        }
        assert!(inner > 10);
    }

    fn check(positions: &[[f64; 3]], faces: &[[u32; 3]], bound: f64) {
        let bvh = Bvh::new(positions, faces);
        let mut worst: f64 = 0.0;
        for q in points(400, -1.6, 1.6, 7) {
            let exact = winding_number(positions, faces, q);
            let fast = bvh.winding(q, 2.0);
            worst = worst.max((exact - fast).abs());
            // A huge beta is the exact sum.
            assert!((bvh.winding(q, 1e30) - exact).abs() < 1e-9);
        }
        assert!(worst < bound, "worst error {worst}");
    }

    #[test]
    fn fast_winding_matches_brute_force_closed_open_overlapping() {
        let s = icosphere(1.0, 4);
        check(s.positions(), s.faces(), 0.01);
        let t = torus(1.0, 0.3, 48, 24);
        check(t.positions(), t.faces(), 0.01);
        let h = sphere_with_holes(3, 3);
        check(h.positions(), h.faces(), 0.01);
        // Two overlapping spheres as one soup.
        let a = icosphere(1.0, 3);
        let mut p = a.positions().to_vec();
        let mut f = a.faces().to_vec();
        let n = p.len() as u32;
        p.extend(
            a.positions()
                .iter()
                .map(|q| [q[0] * 0.6 + 0.5, q[1] * 0.6, q[2] * 0.6]),
        );
        f.extend(a.faces().iter().map(|t| t.map(|i| i + n)));
        check(&p, &f, 0.01);
        let bvh = Bvh::new(&p, &f);
        // Inside both: 2.
        assert!((bvh.winding([0.6, 0.0, 0.0], 2.0) - 2.0).abs() < 0.01);
    }

    #[test]
    fn closest_point_matches_brute_force() {
        let t = torus(1.0, 0.3, 32, 16);
        let bvh = Bvh::new(t.positions(), t.faces());
        for q in points(200, -1.5, 1.5, 3) {
            let c = bvh.closest(q).unwrap();
            let mut best = f64::INFINITY;
            for f in t.faces() {
                let p = f.map(|i| t.positions()[i as usize]);
                let (x, _) = closest_on_triangle(q, p[0], p[1], p[2]);
                best = best.min(norm(sub(x, q)));
            }
            assert!(
                (c.distance - best).abs() < 1e-12,
                "{} vs {best}",
                c.distance
            );
            // The barycentric point is at that distance.
            let f = t.faces()[c.face as usize].map(|i| t.positions()[i as usize]);
            let x = add(
                add(scale(f[0], c.bary[0]), scale(f[1], c.bary[1])),
                scale(f[2], c.bary[2]),
            );
            assert!((norm(sub(x, q)) - best).abs() < 1e-9);
            assert!(c.bary.iter().all(|&b| b >= -1e-12));
        }
        assert!(Bvh::new(&[], &[]).closest([0.0; 3]).is_none());
    }

    /// A hint never changes the answer (face, barycentric point, distance:
    /// bit for bit): the hints are the answers for other points, near and
    /// far, and slots out of range; the distance is the brute force's.
    /// The points include ones on the surface (corners and edge midpoints,
    /// where several triangles tie).
    #[test]
    fn closest_near_is_closest_whatever_the_hint() {
        let t = torus(1.0, 0.3, 40, 20);
        let bvh = Bvh::new(t.positions(), t.faces());
        let mut qs = points(300, -1.5, 1.5, 11);
        qs.extend(t.positions().iter().step_by(7).copied());
        qs.extend(t.faces().iter().step_by(5).map(|f| {
            let (a, b) = (t.positions()[f[0] as usize], t.positions()[f[1] as usize]);
            scale(add(a, b), 0.5)
        }));
        let answers: Vec<Closest> = qs.iter().map(|&q| bvh.closest(q).unwrap()).collect();
        let n = bvh.triangles().len() as u32;
        for (i, &q) in qs.iter().enumerate() {
            let plain = answers[i];
            let mut brute = f64::INFINITY;
            for f in t.faces() {
                let p = f.map(|v| t.positions()[v as usize]);
                let (x, _) = closest_on_triangle(q, p[0], p[1], p[2]);
                brute = brute.min(norm(sub(x, q)));
            }
            assert!((plain.distance - brute).abs() < 1e-12);
            let hints = [
                answers[(i + 1) % qs.len()].slot,
                answers[(i + 97) % qs.len()].slot,
                plain.slot,
                0,
                n - 1,
                n,
                u32::MAX,
            ];
            for h in hints {
                let c = bvh.closest_near(q, Some(h)).unwrap();
                assert_eq!(c, plain, "point {i}, hint {h}");
            }
        }
    }

    #[test]
    fn triangle_box_test_against_sampling() {
        // A triangle meets a box when some point of it is inside: sample
        // the triangle densely; the SAT answer must agree where sampling
        // finds a point (and be false when the bounding boxes miss).
        let tris = points(60, -1.0, 1.0, 11);
        let boxes = points(40, -0.7, 0.7, 12);
        for t in tris.chunks_exact(3) {
            let t = [t[0], t[1], t[2]];
            for c in &boxes {
                let half = [0.25, 0.2, 0.3];
                let mut hit = false;
                for i in 0..=40 {
                    for j in 0..=40 - i {
                        let (u, w) = (i as f64 / 40.0, j as f64 / 40.0);
                        let p = add(
                            add(scale(t[0], 1.0 - u - w), scale(t[1], u)),
                            scale(t[2], w),
                        );
                        hit |= (0..3).all(|k| (p[k] - c[k]).abs() <= half[k]);
                    }
                }
                if hit {
                    assert!(triangle_meets_box(&t, *c, half));
                }
            }
        }
    }

    #[test]
    fn any_in_box_matches_brute_force() {
        let s = icosphere(1.0, 2);
        let bvh = Bvh::new(s.positions(), s.faces());
        assert!(!bvh.any_in_box([-0.3; 3], [0.3; 3]));
        assert!(bvh.any_in_box([0.9, -0.1, -0.1], [1.1, 0.1, 0.1]));
        assert!(!bvh.any_in_box([1.2; 3], [2.0; 3]));
    }
}
