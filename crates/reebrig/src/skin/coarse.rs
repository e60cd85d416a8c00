//! A coarse domain for the bone heat of large meshes, and the way back:
//! `coarsen`.
//!
//! **What.** The welded mesh simplified by quadric edge collapses
//! (meshoptimizer's simplifier, through the `meshopt` crate) to about
//! [`CoarseOptions::vertices`] vertices, a subset of the welded ones; then
//! each welded vertex takes the weights of its own coarse vertex when it
//! was kept, else the barycentric blend of the closest of the coarse
//! triangles around the kept vertex nearest to it along the mesh's edges:
//! weights never jump between pieces (an eye never takes the weights of
//! the eyelid under it), nor between parts that merely touch.
//!
//! **Why.** The heat solve (the factorization, the blocked solve of
//! #bones right-hand sides), the visibility rays and the tree all grow at
//! least linearly with the vertices, while the weights are smooth on the
//! scale of a bone: on a 42k-vertex mesh the whole `reebrig skin` takes
//! about 0.2 s of CPU instead of 0.4 s (see `benches/skin.rs`).
//! Meshes up to [`CoarseOptions::above`] welded vertices (most game
//! characters) keep the exact full-resolution path.
//!
//! **Pieces.** A collapse never joins two connected pieces, but it may
//! remove a small one entirely: a piece left with fewer than
//! `MIN_PIECE_TRIANGLES` coarse triangles keeps all its own triangles.
//! A vertex in no triangle stays a coarse vertex.
//!
//! **Determinism.** The simplifier is deterministic; pieces, vertices and
//! faces are numbered in input order.

use super::bone_heat::{Rows, glued_pieces};
use crate::mesh::adjacency::Csr;
use crate::mesh::vec3;
use crate::skeleton::JointId;
use crate::spatial::Bvh;
use crate::union_find::UnionFind;

/// When and how much `coarsen` simplifies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoarseOptions {
    /// Welded meshes with more vertices than this are coarsened (0:
    /// never). Default: 20000 (about 0.1 s of the full path on one core;
    /// below it coarsening saves little).
    pub above: usize,
    /// Vertices aimed at on the coarse mesh. Default: 6000.
    pub vertices: usize,
    /// Largest deviation of the coarse surface from the fine one,
    /// relative to the mesh's longest side (the simplifier stops there even
    /// above [`CoarseOptions::vertices`]); `coarsen` lowers it to a
    /// quarter of the shortest bone. Default: 0.01.
    pub error: f64,
}

impl Default for CoarseOptions {
    fn default() -> Self {
        CoarseOptions {
            above: 20_000,
            vertices: 6_000,
            error: 0.01,
        }
    }
}

/// A piece left with fewer coarse triangles than this keeps its own.
pub(crate) const MIN_PIECE_TRIANGLES: usize = 4;

/// The deviation of the coarse surface stays below this share of the
/// shortest bone.
const SHORTEST_BONE_SHARE: f64 = 0.25;

/// Coarse edges are at most about this many times the shortest bone (a
/// bone inside one coarse triangle is heated from the wrong places: a
/// rig's foot bone a seventh of the coarse edge put weights on another
/// leg).
const BONE_EDGES: f64 = 2.0;

/// Steps of the walk towards the closest coarse face.
const WALK: usize = 8;

/// A coarse mesh is used only if it has at most this fraction of the
/// fine vertices (else the fine mesh is as cheap).
const WORTH: f64 = 0.8;

/// Where a fine vertex's weights come from.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Back {
    /// Its own coarse vertex.
    Vertex(u32),
    /// A coarse face, at these barycentric coordinates.
    Face(u32, [f64; 3]),
}

/// The coarse mesh and, per fine vertex, where its weights come from.
pub(crate) struct Coarse {
    /// Coarse positions (a subset of the fine ones).
    pub positions: Vec<[f64; 3]>,
    /// Coarse faces.
    pub faces: Vec<[u32; 3]>,
    /// The coarse faces' tree.
    pub tree: Bvh,
    back: Vec<Back>,
}

impl Coarse {
    /// The weights of fine vertex `v` from the coarse `rows`: its coarse
    /// vertex's row, or the rows of the corners of its face blended
    /// (joints sorted, zero weights dropped, not normalized).
    pub(crate) fn row(&self, v: usize, rows: &Rows) -> Vec<(JointId, f64)> {
        match self.back[v] {
            Back::Vertex(i) => rows[i as usize].clone(),
            Back::Face(f, bary) => {
                let mut out: Vec<(JointId, f64)> = Vec::new();
                for (k, &c) in self.faces[f as usize].iter().enumerate() {
                    for &(j, w) in &rows[c as usize] {
                        super::add_weight(&mut out, j, w * bary[k]);
                    }
                }
                out.retain(|e| e.1 > 0.0);
                out.sort_by_key(|e| e.0);
                out
            }
        }
    }
}

/// The coarse domain of the welded mesh `positions` / `faces` (see the
/// module doc), `None` when it has at most `opts.above` vertices or when
/// simplifying would not remove at least a fifth of them. The surface
/// deviates by at most `opts.error` of the longest side and a quarter of
/// `shortest` (the shortest bone), and the coarse edges are kept within
/// [`BONE_EDGES`] times `shortest` (more vertices than asked when needed;
/// the fine path when that is most of them). [`coarse_target`] then
/// [`coarsen_to`] (what `bind` calls, keeping the domain by target).
#[cfg(test)]
pub(crate) fn coarsen(
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    opts: &CoarseOptions,
    shortest: f64,
) -> Option<Coarse> {
    let target = coarse_target(positions, faces, opts, shortest)?;
    coarsen_to(positions, faces, target)
}

/// What [`coarsen`] aims at: `(vertices, deviation)`, `None` for the fine
/// path. Two skeletons with the same target get the same coarse domain.
pub(crate) fn coarse_target(
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    opts: &CoarseOptions,
    shortest: f64,
) -> Option<(usize, f64)> {
    let n = positions.len();
    if opts.above == 0 || n <= opts.above || faces.is_empty() {
        return None;
    }
    let side = crate::mesh::longest_side(positions);
    let relative = if opts.error.is_finite() {
        opts.error.max(0.0)
    } else {
        0.0
    };
    let error = down_to_step((relative * side).min(SHORTEST_BONE_SHARE * shortest));
    // Vertices for equilateral triangles of side BONE_EDGES * shortest
    // (2 A / (sqrt 3 h^2)), if more than asked.
    let area: f64 = faces
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| positions[v as usize]);
            0.5 * vec3::norm(vec3::cross(vec3::sub(b, a), vec3::sub(c, a)))
        })
        .sum();
    let h = BONE_EDGES * shortest;
    let needed = 2.0 * area / (3f64.sqrt() * h * h);
    if needed >= WORTH * n as f64 {
        return None;
    }
    Some((opts.vertices.max(up_to_step(needed).ceil() as usize), error))
}

/// Steps per octave of the coarse targets: the deviation and the
/// vertices asked of the simplifier are rounded to these steps (the
/// deviation down, the vertices up: the bounds still hold), so that two
/// skeletons of nearly the same shortest bone (a slider moved in the
/// studio) ask for the same coarse domain and the rigger's [`super::bind::MeshCache`]
/// keeps it.
const STEPS_PER_OCTAVE: f64 = 4.0;

/// The largest step `2^(k / STEPS_PER_OCTAVE)` at most `x` (`x` itself
/// when not positive and finite).
fn down_to_step(x: f64) -> f64 {
    if !(x > 0.0 && x.is_finite()) {
        return x;
    }
    let k = (x.log2() * STEPS_PER_OCTAVE).floor();
    (k / STEPS_PER_OCTAVE).exp2().min(x)
}

/// The smallest step `2^(k / STEPS_PER_OCTAVE)` at least `x` (`x` itself
/// when not positive and finite).
fn up_to_step(x: f64) -> f64 {
    if !(x > 0.0 && x.is_finite()) {
        return x;
    }
    let k = (x.log2() * STEPS_PER_OCTAVE).ceil();
    (k / STEPS_PER_OCTAVE).exp2().max(x)
}

/// The coarse domain at a [`coarse_target`], `None` when simplifying
/// leaves most of the vertices.
pub(crate) fn coarsen_to(
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    (vertices, error): (usize, f64),
) -> Option<Coarse> {
    let n = positions.len();
    let simplified = simplify(positions, faces, vertices, error);
    let piece = glued_pieces(UnionFind::new(n), faces);
    let np = piece.iter().map(|&p| p as usize + 1).max().unwrap_or(0);
    let mut count = vec![0usize; np];
    for t in &simplified {
        count[piece[t[0] as usize] as usize] += 1;
    }
    let own: Vec<bool> = count.iter().map(|&c| c < MIN_PIECE_TRIANGLES).collect();
    let fine_faces: Vec<[u32; 3]> = simplified
        .iter()
        .filter(|t| !own[piece[t[0] as usize] as usize])
        .chain(faces.iter().filter(|t| own[piece[t[0] as usize] as usize]))
        .copied()
        .collect();
    let mut keep: Vec<bool> = piece.iter().map(|&p| own[p as usize]).collect();
    for t in &fine_faces {
        for &v in t {
            keep[v as usize] = true;
        }
    }
    let mut index = vec![u32::MAX; n];
    let mut coarse_positions = Vec::new();
    for v in (0..n).filter(|&v| keep[v]) {
        index[v] = coarse_positions.len() as u32;
        coarse_positions.push(positions[v]);
    }
    if coarse_positions.len() as f64 > WORTH * n as f64 {
        return None;
    }
    let coarse_faces: Vec<[u32; 3]> = fine_faces
        .iter()
        .map(|t| t.map(|v| index[v as usize]))
        .collect();
    let tree = Bvh::new(&coarse_positions, &coarse_faces);
    let back = way_back(
        positions,
        faces,
        &index,
        &coarse_positions,
        &coarse_faces,
        &tree,
    );
    Some(Coarse {
        positions: coarse_positions,
        faces: coarse_faces,
        tree,
        back,
    })
}

/// The simplifier's faces (fine vertex indices), aiming at `vertices`
/// vertices (twice as many triangles) within the deviation `error`
/// (absolute).
fn simplify(
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    vertices: usize,
    error: f64,
) -> Vec<[u32; 3]> {
    let p32: Vec<[f32; 3]> = positions.iter().map(|p| p.map(|c| c as f32)).collect();
    let indices: Vec<u32> = faces.iter().flatten().copied().collect();
    let target = (6 * vertices).min(indices.len());
    let out = meshopt::simplify_decoder(
        &indices,
        &p32,
        target,
        error.max(0.0) as f32,
        meshopt::SimplifyOptions::ErrorAbsolute,
        None,
    );
    out.chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
        .collect()
}

/// Per fine vertex, its coarse vertex (`index`, `u32::MAX` where
/// dropped), or the closest point of the coarse faces around the kept
/// vertex nearest to it along the fine edges (a breadth-first search from
/// every kept vertex at once: it never leaves the vertex's piece, nor
/// jumps to a part that merely lies close, such as a touching leg).
fn way_back(
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    index: &[u32],
    coarse_positions: &[[f64; 3]],
    coarse_faces: &[[u32; 3]],
    tree: &Bvh,
) -> Vec<Back> {
    let n = positions.len();
    // Each face's sides both ways (an edge of two faces twice: harmless).
    let next = Csr::by_key(
        n,
        faces
            .iter()
            .flat_map(|t| (0..6).map(move |k| (t[k % 3], t[(k + 1 + k / 3) % 3]))),
    );
    let cf = coarse_faces.iter().enumerate();
    let ring = Csr::by_key(
        coarse_positions.len(),
        cf.flat_map(|(f, t)| t.map(|c| (c, f as u32))),
    );
    let mut near = index.to_vec();
    let mut queue: Vec<u32> = (0..n as u32)
        .filter(|&v| index[v as usize] != u32::MAX)
        .collect();
    let mut head = 0;
    while head < queue.len() {
        let v = queue[head] as usize;
        head += 1;
        for &u in next.bucket(v) {
            if near[u as usize] == u32::MAX {
                near[u as usize] = near[v];
                queue.push(u);
            }
        }
    }
    (0..n)
        .map(|v| {
            if index[v] != u32::MAX {
                return Back::Vertex(index[v]);
            }
            let x = positions[v];
            let k = near[v] as usize;
            let ring_of = |c: usize| ring.bucket(c);
            let at = |f: u32| {
                let t = coarse_faces[f as usize].map(|c| coarse_positions[c as usize]);
                let (y, bary) = vec3::closest_on_triangle(x, t[0], t[1], t[2]);
                (vec3::dist(x, y), f, bary)
            };
            let mut best = (k < coarse_positions.len())
                .then(|| ring_of(k))
                .into_iter()
                .flatten()
                .map(|&f| at(f))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            // While the closest point is on the face's border, a face
            // around its corners may be closer: walk there.
            for _ in 0..WALK {
                let Some((d, f, bary)) = best else { break };
                if bary.iter().all(|&b| b > 0.0) {
                    break;
                }
                // The faces around the corners of the border point.
                let around = coarse_faces[f as usize]
                    .iter()
                    .zip(bary)
                    .filter(|e| e.1 > 0.0)
                    .flat_map(|(&c, _)| ring_of(c as usize))
                    .map(|&g| at(g))
                    .min_by(|a, b| a.0.total_cmp(&b.0));
                match around {
                    Some(b) if b.0 < d => best = Some(b),
                    _ => break,
                }
            }
            match best {
                Some((_, f, bary)) => Back::Face(f, bary),
                // Not reached (every piece keeps vertices with faces): the
                // closest coarse face.
                None => tree
                    .closest(x)
                    .map_or(Back::Vertex(0), |c| Back::Face(c.face, c.bary)),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::JointId;

    /// A closed icosphere of `sub` subdivisions.
    fn sphere(sub: u32, r: f64, centre: [f64; 3]) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let m = crate::shapes::icosphere(r, sub);
        let p = m
            .positions()
            .iter()
            .map(|q| [q[0] + centre[0], q[1] + centre[1], q[2] + centre[2]])
            .collect();
        (p, m.faces().to_vec())
    }

    fn two_spheres() -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let (mut p, mut f) = sphere(5, 1.0, [0.0; 3]);
        let (q, g) = sphere(4, 0.3, [1.35, 0.0, 0.0]);
        let o = p.len() as u32;
        p.extend(q);
        f.extend(g.iter().map(|t| t.map(|v| v + o)));
        (p, f)
    }

    #[test]
    fn small_meshes_keep_the_fine_path() {
        let (p, f) = sphere(3, 1.0, [0.0; 3]);
        let opts = CoarseOptions {
            above: p.len(),
            ..CoarseOptions::default()
        };
        assert!(coarsen(&p, &f, &opts, f64::INFINITY).is_none());
        let never = CoarseOptions {
            above: 0,
            ..CoarseOptions::default()
        };
        assert!(coarsen(&p, &f, &never, f64::INFINITY).is_none());
    }

    /// The 10242-vertex sphere and its coarse mesh of about `vertices`.
    fn coarse_sphere(vertices: usize) -> (Vec<[f64; 3]>, Coarse) {
        let (p, f) = sphere(5, 1.0, [0.0; 3]);
        let opts = CoarseOptions {
            above: 100,
            vertices,
            error: 0.01,
        };
        let c = coarsen(&p, &f, &opts, f64::INFINITY).expect("coarsened");
        (p, c)
    }

    #[test]
    fn the_coarse_mesh_is_a_smaller_subset_close_to_the_fine_one() {
        let (p, c) = coarse_sphere(500);
        assert!(c.positions.len() < p.len() / 4, "{}", c.positions.len());
        assert!(c.positions.len() > 100, "{}", c.positions.len());
        for q in &c.positions {
            assert!(p.contains(q));
        }
        // Every fine vertex is near the coarse surface (the error bound, 1 %
        // of the extent 2, with some slack for the closest-point blend).
        for (v, x) in p.iter().enumerate() {
            let y = match c.back[v] {
                Back::Vertex(i) => c.positions[i as usize],
                Back::Face(face, b) => {
                    let t = c.faces[face as usize].map(|i| c.positions[i as usize]);
                    std::array::from_fn(|k| (0..3).map(|m| b[m] * t[m][k]).sum())
                }
            };
            assert!(crate::mesh::vec3::dist(*x, y) < 0.05, "vertex {v}");
        }
    }

    #[test]
    fn weights_never_cross_pieces() {
        // A big sphere heated by joint 0, a small one beside it by joint 1:
        // every fine vertex keeps only its own piece's joint.
        let (p, f) = two_spheres();
        let big = sphere(5, 1.0, [0.0; 3]).0.len();
        let opts = CoarseOptions {
            above: 100,
            vertices: 300,
            error: 0.05,
        };
        let c = coarsen(&p, &f, &opts, f64::INFINITY).expect("coarsened");
        let rows: Rows = c
            .positions
            .iter()
            .map(|q| {
                let j = if crate::mesh::vec3::dist(*q, [1.35, 0.0, 0.0]) < 0.31 {
                    1
                } else {
                    0
                };
                vec![(JointId(j), 1.0)]
            })
            .collect();
        for v in 0..p.len() {
            let r = c.row(v, &rows);
            let want = JointId(u32::from(v >= big));
            assert_eq!(r.len(), 1, "vertex {v}: {r:?}");
            assert_eq!(r[0].0, want, "vertex {v}");
            assert!((r[0].1 - 1.0).abs() < 1e-9, "vertex {v}: {r:?}");
        }
    }

    #[test]
    fn a_blend_of_rows_is_barycentric() {
        // Linear weights on the coarse vertices come back linear at the
        // fine ones (up to the distance to the coarse surface).
        let (p, c) = coarse_sphere(800);
        let w = |q: [f64; 3]| 0.5 + 0.4 * q[2];
        let rows: Rows = c
            .positions
            .iter()
            .map(|&q| vec![(JointId(0), w(q)), (JointId(1), 1.0 - w(q))])
            .collect();
        for (v, x) in p.iter().enumerate() {
            let r = c.row(v, &rows);
            assert_eq!(r.len(), 2);
            assert!((r[0].1 + r[1].1 - 1.0).abs() < 1e-9);
            assert!((r[0].1 - w(*x)).abs() < 0.02, "vertex {v}: {r:?}");
        }
    }

    /// Bind's options with the coarse domain above 100 vertices, to 300.
    fn coarse_300() -> crate::skin::bind::SkinOptions {
        crate::skin::bind::SkinOptions {
            coarse: CoarseOptions {
                above: 100,
                vertices: 300,
                error: 0.01,
            },
            ..Default::default()
        }
    }

    #[test]
    fn bind_on_the_coarse_domain_stays_close_to_the_full_one() {
        use crate::io::rignet::SkeletonRig;
        use crate::skin::bind::{SkinOptions, bind};
        let m = crate::shapes::open_cylinder(0.2, 1.2, 32, 96);
        let rig = SkeletonRig::try_new(
            vec!["hip".into(), "knee".into(), "foot".into()],
            vec![[0.0, 0.0, 0.05], [0.0, 0.0, 0.6], [0.0, 0.0, 1.15]],
            vec![None, Some(0), Some(1)],
            None,
        )
        .unwrap();
        let full = SkinOptions {
            coarse: CoarseOptions {
                above: 0,
                ..CoarseOptions::default()
            },
            ..SkinOptions::default()
        };
        let coarse = coarse_300();
        let (p, f) = (m.positions(), m.faces());
        let a = bind(p, f, &rig, &full).unwrap();
        let b = bind(p, f, &rig, &coarse).unwrap();
        assert_eq!(a.report.domain, "welded");
        assert_eq!(b.report.domain, "coarse");
        assert!(b.report.domain_vertices < p.len() / 4);
        let mut l1 = 0.0;
        for (x, y) in a.weights.iter().zip(&b.weights) {
            assert!(!y.is_empty());
            assert!((y.iter().map(|e| e.1).sum::<f64>() - 1.0).abs() < 1e-9);
            let w = |r: &[(u32, f64)], j: u32| r.iter().find(|e| e.0 == j).map_or(0.0, |e| e.1);
            l1 += (0..3).map(|j| (w(x, j) - w(y, j)).abs()).sum::<f64>();
        }
        // Ten times fewer vertices: about 0.1 (the 42k elephant with seven
        // times fewer measures 0.06); a transfer from the wrong places
        // would be several times that.
        let mean = l1 / p.len() as f64;
        assert!(mean < 0.15, "mean L1 {mean}");
    }

    #[test]
    fn targets_round_to_steps_that_keep_the_bounds() {
        let step = 2f64.powf(1.0 / STEPS_PER_OCTAVE);
        let mut x = 1e-3;
        while x < 1e4 {
            let (d, u) = (down_to_step(x), up_to_step(x));
            assert!(d <= x && d * step * (1.0 + 1e-12) > x, "down {x} -> {d}");
            assert!(u >= x && u < x * step * (1.0 + 1e-12), "up {x} -> {u}");
            x *= 1.013;
        }
        // A skeleton whose shortest bone barely changed asks the same.
        let same = (0..1000)
            .filter(|&i| {
                let x = 0.01 * 1.003f64.powi(i);
                down_to_step(x) == down_to_step(x * 1.001) && up_to_step(x) == up_to_step(x * 1.001)
            })
            .count();
        assert!(same > 980, "{same}");
        for v in [0.0, -1.0, f64::INFINITY, f64::NAN] {
            assert!(down_to_step(v) == v || v.is_nan() && down_to_step(v).is_nan());
            assert!(up_to_step(v) == v || v.is_nan() && up_to_step(v).is_nan());
        }
    }

    #[test]
    fn a_kept_coarse_domain_gives_the_weights_of_a_fresh_one() {
        use crate::io::rignet::SkeletonRig;
        use crate::skin::bind::{MeshCache, bind, bind_cached};
        let m = crate::shapes::open_cylinder(0.2, 1.2, 32, 96);
        let rig = |knee: f64| {
            SkeletonRig::try_new(
                vec!["hip".into(), "knee".into(), "foot".into()],
                vec![[0.0, 0.0, 0.05], [0.0, 0.0, knee], [0.0, 0.0, 1.15]],
                vec![None, Some(0), Some(1)],
                None,
            )
            .unwrap()
        };
        let opts = coarse_300();
        let (p, f) = (m.positions(), m.faces());
        let mut cache = MeshCache::default();
        // The knee moved: the same shortest bone (the hip's, then the
        // foot's), and one of a different length.
        for knee in [0.6, 0.6, 0.62, 0.9, 0.6] {
            let kept = bind_cached(p, f, &rig(knee), &opts, &mut cache).unwrap();
            let fresh = bind(p, f, &rig(knee), &opts).unwrap();
            assert_eq!(kept, fresh, "knee at {knee}");
            assert_eq!(kept.report.domain, "coarse");
        }
        // Five skeletons, at most three lengths of the shortest bone.
        assert!((1..=3).contains(&cache.coarse_domains()));
    }
}
