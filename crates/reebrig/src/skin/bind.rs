//! Skin weights for a skeleton given by the user (an artist's, Mixamo's,
//! a game's standard humanoid, or reebrig's own moved by hand), on any real
//! mesh: [`bind`].
//!
//! **What.** From a triangle soup (#V by 3 positions, #F by 3 faces, as
//! read: every corner may be its own vertex, many pieces, open boundaries,
//! non-manifold edges) and a [`SkeletonRig`] (names, positions, parents):
//! one weight row per vertex as read, in the rig's joint indices.
//!
//! **Place in the pipeline.** Beside [`super::sweep`] (the weights of the
//! skeleton reebrig builds, which knows the Reeb graph's sweep): this one
//! knows nothing but the skeleton and the surface. `reebrig skin` runs it.
//!
//! **Method** (bone heat, Baran and Popovic 2007, "Automatic rigging and
//! animation of 3D characters", as Pinocchio and Blender do it):
//! 1. the domain: by default the watertight proxy of the asset as a whole
//!    ([`crate::proxy`], [`SkinOptions::resolution`] cells along the
//!    longest side), a closed manifold whatever the soup; or the soup
//!    welded and conditioned ([`BindDomain::Welded`]: on a triangle soup
//!    every corner is its own vertex and diffusion cannot cross edges);
//! 2. bones: by default a joint is a bone head, as in Blender and glTF: it
//!    owns the segments from it to its children, and a tip with no child
//!    (such as `*_end`) owns nothing; [`SkinOptions::tip_weights`] gives
//!    each tip its own point (RigNet's convention);
//! 3. seeds: each domain vertex binds to the nearest bone it *sees* (the
//!    segment to that bone's closest point crosses no triangle of the
//!    domain), else to its nearest bone; "nearest" by Blender's distance,
//!    the Euclidean one over `(cos + 1.001) / 2` with `cos` between the
//!    vertex normal and the direction from the bone (a bone the surface
//!    does not face counts farther); `H` uses that distance too;
//! 4. heat: `(L + M H) w_J = M H p_J` for every joint at once, one
//!    factorization and one blocked solve ([`super::heat`]);
//! 5. back to the vertices as read: each takes the weights of its closest
//!    domain point ([`crate::proxy::transfer_weights`]); a separate small
//!    piece of the soup (eyes, teeth, a buckle; bounding-box diagonal below
//!    [`SkinOptions::piece_fraction`] of the mesh's) follows one joint, the
//!    one with the largest weight summed over the piece;
//! 6. at most [`SkinOptions::max_influences`] per vertex, renormalized.
//!
//! **Conventions.** Rows are sorted by joint index, weights positive and
//! summing to 1; no row is ever empty. Positions are the mesh's, the
//! skeleton must be in the same frame and units.
//!
//! **Errors.** [`BindError`]: a mesh without faces or with bad indices or
//! coordinates, a joint far from the mesh or a skeleton much smaller than
//! it (other units), a skeleton mostly outside the surface.
//!
//! ```
//! use reebrig::io::rignet::SkeletonRig;
//! use reebrig::skin::bind::{SkinOptions, bind};
//! let m = reebrig::shapes::open_cylinder(0.2, 1.2, 16, 24);
//! let rig = SkeletonRig::try_new(
//!     vec!["hip".into(), "knee".into(), "foot".into()],
//!     vec![[0.0, 0.0, 0.05], [0.0, 0.0, 0.6], [0.0, 0.0, 1.15]],
//!     vec![None, Some(0), Some(1)],
//!     None,
//! ).unwrap();
//! let b = bind(m.positions(), m.faces(), &rig, &SkinOptions::default()).unwrap();
//! assert_eq!(b.weights.len(), m.num_vertices());
//! // The tip "foot" owns no bone: nobody follows it.
//! assert!(b.weights.iter().all(|r| !r.is_empty() && r.iter().all(|e| e.0 != 2)));
//! ```
//!
//! **Knobs and costs.** The proxy costs about `6 res^2` winding queries and
//! has about `res^2` vertices; the seeds one or two segment queries per
//! domain vertex; the heat one sparse factorization of the domain's
//! Laplacian and one blocked solve of #joints right-hand sides; the
//! transfer one closest-point query per vertex as read.
//!
//! | field | raise it when | lower it when |
//! |---|---|---|
//! | `resolution` | thin parts (fingers) share weights | speed matters more |
//! | `piece_fraction` | loose parts bend with two bones | parts that should bend are held rigid |

use super::heat::{HeatError, HeatWeightOptions, heat_weights_at};
use crate::io::rignet::{SkeletonRig, WeightRow};
use crate::mesh::{
    ConditionError, ConditionOptions, RawMesh, bounding_box, check_input, condition, vec3,
};
use crate::proxy::{Proxy, ProxyOptions, build_proxy, weights_near};
use crate::skeleton::{Joint, JointId, Skeleton};
use crate::spatial::Bvh;
use rayon::prelude::*;

/// How the weights are computed on the domain.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum BindMethod {
    /// Bone heat: smooth weights blending across the joints.
    Heat,
    /// Each vertex follows the nearest bone it sees, rigidly.
    Nearest,
}

/// The surface the weights are computed on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum BindDomain {
    /// The watertight proxy of the asset (falls back to
    /// [`BindDomain::Welded`] when it has no volume: a flat sheet).
    Proxy,
    /// The soup welded and conditioned, at full resolution.
    Welded,
}

/// Options of [`bind`].
#[derive(Clone, Debug, PartialEq)]
pub struct SkinOptions {
    /// How the weights are computed. Default: [`BindMethod::Heat`].
    pub method: BindMethod,
    /// Where they are computed. Default: [`BindDomain::Proxy`].
    pub domain: BindDomain,
    /// Most joints per vertex (at least 1; the transfer keeps at most 4,
    /// glTF's `JOINTS_0`). Default: 4.
    pub max_influences: usize,
    /// Tips (joints without child) get a region of their own. Default:
    /// false (a joint is a bone head, as in Blender and glTF).
    pub tip_weights: bool,
    /// Proxy cells along the longest side of the bounding box. Default: 96.
    pub resolution: u32,
    /// Separate pieces of the soup whose bounding-box diagonal is below
    /// this fraction of the mesh's follow one joint. Default: 0.1.
    pub piece_fraction: f64,
    /// The heat solve's constant and threshold. Default: c 1 and threshold
    /// 0.05 (Blender's `WEIGHT_LIMIT_START`; on the 41 artist characters
    /// 0.05 against 0.01: precision 76 % against 68 %, L1 0.50 against 0.52).
    pub heat: HeatWeightOptions,
}

impl Default for SkinOptions {
    fn default() -> Self {
        SkinOptions {
            method: BindMethod::Heat,
            domain: BindDomain::Proxy,
            max_influences: 4,
            tip_weights: false,
            resolution: 96,
            piece_fraction: 0.1,
            heat: HeatWeightOptions {
                threshold: 0.05,
                ..HeatWeightOptions::default()
            },
        }
    }
}

/// Why no weights could be computed. Each variant says how to fix it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BindError {
    /// The mesh has no face, or a bad index or coordinate. Fix: repair or
    /// re-export the mesh.
    #[error("the mesh cannot be used: {0}")]
    Mesh(#[from] ConditionError),
    /// A joint lies far outside the mesh's bounding box. Fix: give the
    /// skeleton made for this mesh, in its frame and units.
    #[error(
        "joint '{joint}' is {distance:.4} from the mesh's bounding box (diagonal {diagonal:.4}): the skeleton is not over this mesh (other frame or units?)"
    )]
    JointFarFromMesh {
        /// The joint's name.
        joint: String,
        /// Its distance to the box.
        distance: f64,
        /// The mesh's bounding-box diagonal.
        diagonal: f64,
    },
    /// The skeleton is tiny against the mesh. Fix: scale it to the mesh's
    /// units (a skeleton in metres over a mesh in centimetres).
    #[error(
        "the skeleton spans {extent:.4} but the mesh {diagonal:.4}: the skeleton is in other units than the mesh"
    )]
    SkeletonTooSmall {
        /// The diagonal of the joints' bounding box.
        extent: f64,
        /// The mesh's bounding-box diagonal.
        diagonal: f64,
    },
    /// Most joints lie outside the surface. Fix: give the skeleton made
    /// for this mesh (joints inside the body).
    #[error(
        "only {inside} of the {joints} joints lie inside the mesh: the skeleton does not fit this mesh"
    )]
    SkeletonOutside {
        /// Joints inside.
        inside: usize,
        /// Joints in all.
        joints: usize,
    },
    /// The heat solve failed (a bug).
    #[error(transparent)]
    Heat(#[from] HeatError),
}

/// What [`bind`] computed besides the weights.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct BindReport {
    /// The domain used: `proxy` or `welded`.
    pub domain: &'static str,
    /// Its vertices.
    pub domain_vertices: usize,
    /// The proxy's resolution (0 on the welded domain).
    pub resolution: u32,
    /// Domain vertices that see no bone (bound to the nearest one).
    pub unseen: usize,
    /// Joints inside the surface (winding number above 1/2).
    pub joints_inside: usize,
    /// Separate pieces of the soup held rigid.
    pub rigid_pieces: usize,
}

/// Weights and report of [`bind`].
#[derive(Clone, Debug, PartialEq)]
pub struct Bound {
    /// One row per vertex as read (#V): `(joint, weight)`, joints indices
    /// of the rig, sorted by joint, weights > 0 summing to 1.
    pub weights: Vec<WeightRow>,
    /// What was done.
    pub report: BindReport,
}

/// A bone: the segment `a`-`b` (a point for a tip), owned by `joint`
/// (an index of the parent-first skeleton).
#[derive(Clone, Copy, Debug)]
struct Bone {
    a: [f64; 3],
    b: [f64; 3],
    joint: JointId,
}

/// Segment queries start this fraction of the way from the vertex: the
/// vertex's own triangles are not a crossing.
const T_MIN: f64 = 1e-6;
/// Bones tried by distance, nearest first, before a vertex is unseen.
const TRIES: usize = 8;
/// Least fraction of the joints inside the surface.
const MIN_INSIDE: f64 = 0.25;
/// Largest distance of a joint to the mesh's box, over its diagonal.
const FAR: f64 = 0.5;
/// Least extent of a skeleton of several joints, over the mesh's diagonal.
const SMALL: f64 = 0.05;

/// Skin weights of `rig` on the soup `positions` (#V by 3) / `faces` (#F
/// by 3) (see the module doc).
///
/// # Errors
/// [`BindError`].
pub fn bind(
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    rig: &SkeletonRig,
    opts: &SkinOptions,
) -> Result<Bound, BindError> {
    let raw = RawMesh {
        positions: positions.to_vec(),
        faces: faces.to_vec(),
        non_triangle_faces: 0,
    };
    check_mesh(&raw)?;
    let Some(used) = used_box(&raw) else {
        return Err(ConditionError::NoFaces { faces_in: 0 }.into());
    };
    let diagonal = vec3::dist(used.0, used.1);
    check_extent(used, rig, diagonal)?;
    let (sk, rig_of) = parent_first(rig);
    let (domain, mut report) = build_domain(&raw, opts)?;
    report.joints_inside = sk
        .joints()
        .iter()
        .filter(|j| domain.tree.winding(j.position, 2.0) > 0.5)
        .count();
    if (report.joints_inside as f64) < MIN_INSIDE * sk.len() as f64 {
        return Err(BindError::SkeletonOutside {
            inside: report.joints_inside,
            joints: sk.len(),
        });
    }
    let bones = bones(&sk, opts.tip_weights);
    let normals = vertex_normals(&domain.mesh);
    let (seed, distance, unseen) = seeds(domain.mesh.positions(), &normals, &domain.tree, &bones);
    report.unseen = unseen;
    let domain_weights = match opts.method {
        BindMethod::Heat => heat_weights_at(&domain.mesh, sk.len(), &seed, &distance, &opts.heat)?,
        BindMethod::Nearest => seed.iter().map(|&j| vec![(j, 1.0)]).collect(),
    };
    let mut rows: Vec<Vec<(JointId, f64)>> = positions
        .par_iter()
        .map_init(
            || None,
            |hint, &p| weights_near(&domain, &domain_weights, p, hint),
        )
        .collect();
    report.rigid_pieces = hold_pieces(&raw, &mut rows, diagonal * opts.piece_fraction);
    let k = opts.max_influences.max(1);
    let weights = rows
        .into_iter()
        .map(|row| finish_row(row, k, &rig_of))
        .collect();
    Ok(Bound { weights, report })
}

/// Faces with indices in range, finite positions (conditioning's input
/// check), at least one face.
fn check_mesh(raw: &RawMesh) -> Result<(), BindError> {
    check_input(raw)?;
    if raw.faces.is_empty() {
        return Err(ConditionError::NoFaces { faces_in: 0 }.into());
    }
    Ok(())
}

/// The bounding box of the vertices used by a face.
fn used_box(raw: &RawMesh) -> Option<([f64; 3], [f64; 3])> {
    let used: Vec<[f64; 3]> = raw
        .faces
        .iter()
        .flat_map(|t| t.map(|v| raw.positions[v as usize]))
        .collect();
    bounding_box(&used)
}

/// Every joint near the mesh's box `(lo, hi)` (of diagonal `diagonal`); a
/// skeleton of several joints not tiny against the mesh (other units).
fn check_extent(
    (lo, hi): ([f64; 3], [f64; 3]),
    rig: &SkeletonRig,
    diagonal: f64,
) -> Result<(), BindError> {
    for (name, p) in rig.names().iter().zip(rig.positions()) {
        let d = (0..3)
            .map(|k| (lo[k] - p[k]).max(0.0).max(p[k] - hi[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        if d > FAR * diagonal {
            return Err(BindError::JointFarFromMesh {
                joint: name.clone(),
                distance: d,
                diagonal,
            });
        }
    }
    let extent = bounding_box(rig.positions()).map_or(0.0, |(a, b)| vec3::dist(a, b));
    if rig.len() > 1 && extent < SMALL * diagonal {
        return Err(BindError::SkeletonTooSmall { extent, diagonal });
    }
    Ok(())
}

/// The rig as a parent-first [`Skeleton`] (the root, then breadth-first,
/// children in index order; the rig's own order when it is parent-first)
/// and, per skeleton joint, its index in the rig.
pub fn parent_first(rig: &SkeletonRig) -> (Skeleton, Vec<u32>) {
    let n = rig.len();
    let mut children = vec![Vec::new(); n];
    for (j, p) in rig.parents().iter().enumerate() {
        if let Some(p) = p {
            children[*p as usize].push(j as u32);
        }
    }
    let already = rig.root() == 0
        && rig
            .parents()
            .iter()
            .enumerate()
            .all(|(j, p)| p.is_none_or(|p| (p as usize) < j));
    let order: Vec<u32> = if already {
        (0..n as u32).collect()
    } else {
        let mut order = vec![rig.root()];
        let mut i = 0;
        while i < order.len() {
            order.extend_from_slice(&children[order[i] as usize]);
            i += 1;
        }
        order
    };
    let mut sk_of = vec![0u32; n];
    for (s, &r) in order.iter().enumerate() {
        sk_of[r as usize] = s as u32;
    }
    let joints = order
        .iter()
        .map(|&r| {
            let r = r as usize;
            let parent = rig.parents()[r].map(|p| JointId(sk_of[p as usize]));
            Joint::new(rig.names()[r].clone(), rig.positions()[r], parent)
        })
        .collect();
    let sk = Skeleton::new(joints)
        .expect("a checked rig in parent-first order is a skeleton (this is a bug)");
    (sk, order)
}

/// The parent-first skeleton of `rig` ([`parent_first`]) and the checked
/// 4-influence weights of `rows` (#V rows in the rig's joint indices, as
/// [`Bound::weights`]) over it: what the exporters take.
///
/// # Errors
/// [`super::SkinError`] naming the vertex (an empty row, a bad weight, a
/// joint out of range).
pub fn export_skin(
    rig: &SkeletonRig,
    rows: &[WeightRow],
) -> Result<(Skeleton, super::SkinWeights), super::SkinError> {
    let (sk, rig_of) = parent_first(rig);
    let mut sk_of = vec![0u32; rig.len()];
    for (s, &r) in rig_of.iter().enumerate() {
        sk_of[r as usize] = s as u32;
    }
    let sparse: Vec<Vec<(JointId, f64)>> = rows
        .iter()
        .map(|row| {
            row.iter()
                .map(|&(j, w)| {
                    (
                        JointId(sk_of.get(j as usize).copied().unwrap_or(u32::MAX)),
                        w,
                    )
                })
                .collect()
        })
        .collect();
    let weights = super::SkinWeights::from_sparse(&sparse, sk.len())?;
    Ok((sk, weights))
}

/// The domain (a closed proxy, or the welded soup, with its tree: the
/// [`Proxy`] type serves both) and the start of the report.
fn build_domain(raw: &RawMesh, opts: &SkinOptions) -> Result<(Proxy, BindReport), BindError> {
    if opts.domain == BindDomain::Proxy {
        let po = ProxyOptions {
            resolution: opts.resolution,
            vertex_budget: 0,
            ..ProxyOptions::default()
        };
        if let Ok(p) = build_proxy(&raw.positions, &raw.faces, &po) {
            let report = BindReport {
                domain: "proxy",
                domain_vertices: p.mesh.num_vertices(),
                resolution: p.resolution,
                ..BindReport::default()
            };
            return Ok((p, report));
        }
    }
    let c = condition(raw, &ConditionOptions::default())?;
    let tree = Bvh::new(c.mesh.positions(), c.mesh.faces());
    let report = BindReport {
        domain: "welded",
        domain_vertices: c.mesh.num_vertices(),
        ..BindReport::default()
    };
    let domain = Proxy {
        mesh: c.mesh,
        cell: 0.0,
        resolution: 0,
        dims: [0; 3],
        samples_evaluated: 0,
        parts_dropped: 0,
        repaired: 0,
        tunnels_closed: 0,
        sheet_samples: 0,
        tree,
    };
    Ok((domain, report))
}

/// The bones of the skeleton: each joint owns the segments to its
/// children; a tip its own point with `tips` (and always when the skeleton
/// has a single joint).
fn bones(sk: &Skeleton, tips: bool) -> Vec<Bone> {
    let mut out = Vec::new();
    for (i, j) in sk.joints().iter().enumerate() {
        let id = JointId(i as u32);
        let children = sk.children(id);
        for c in &children {
            out.push(Bone {
                a: j.position,
                b: sk.joint(*c).position,
                joint: id,
            });
        }
        if children.is_empty() && (tips || sk.len() == 1) {
            out.push(Bone {
                a: j.position,
                b: j.position,
                joint: id,
            });
        }
    }
    out
}

/// The closest point of segment `a`-`b` to `x`.
fn closest_on_segment(x: [f64; 3], a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    let ab = vec3::sub(b, a);
    let l2 = vec3::dot(ab, ab);
    let t = if l2 > 0.0 {
        (vec3::dot(vec3::sub(x, a), ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    vec3::add(a, vec3::scale(ab, t))
}

/// Unit vertex normals (#V): the sum of the faces' area vectors around
/// each vertex, normalized (zero for a vertex without area).
fn vertex_normals(mesh: &crate::mesh::ManifoldMesh) -> Vec<[f64; 3]> {
    let p = mesh.positions();
    let mut acc = vec![[0.0; 3]; p.len()];
    for f in mesh.faces() {
        let [a, b, c] = f.map(|i| p[i as usize]);
        let area2 = vec3::cross(vec3::sub(b, a), vec3::sub(c, a));
        for &i in f {
            acc[i as usize] = vec3::add(acc[i as usize], area2);
        }
    }
    acc.into_iter()
        .map(|n| {
            let l = vec3::norm(n);
            if l > 0.0 { vec3::scale(n, 1.0 / l) } else { n }
        })
        .collect()
}

/// Blender's distance of a vertex to a bone point (`armature` bone heat,
/// `heat_source_distance`): the Euclidean distance over `(cos + 1.001) /
/// 2`, `cos` between the vertex normal and the direction from the bone to
/// the vertex: a bone behind the surface, not under it, counts farther.
fn facing_distance(x: [f64; 3], normal: [f64; 3], q: [f64; 3]) -> f64 {
    let d = vec3::sub(x, q);
    let l = vec3::norm(d);
    if l == 0.0 {
        return 0.0;
    }
    let cosine = vec3::dot(d, normal) / l;
    l / (0.5 * (cosine + 1.001))
}

/// Per vertex, the joint of the nearest bone it sees (by
/// [`facing_distance`]; else of the nearest bone) and that distance, and
/// how many vertices saw no bone.
fn seeds(
    points: &[[f64; 3]],
    normals: &[[f64; 3]],
    tree: &Bvh,
    bones: &[Bone],
) -> (Vec<JointId>, Vec<f64>, usize) {
    let found: Vec<(JointId, f64, bool)> = points
        .par_iter()
        .zip(normals)
        .map(|(&x, &nx)| {
            let mut by_distance: Vec<(f64, usize)> = bones
                .iter()
                .enumerate()
                .map(|(i, b)| (facing_distance(x, nx, closest_on_segment(x, b.a, b.b)), i))
                .collect();
            by_distance.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            for &(d, i) in by_distance.iter().take(TRIES) {
                let q = closest_on_segment(x, bones[i].a, bones[i].b);
                if !tree.segment_hits(x, q, T_MIN) {
                    return (bones[i].joint, d, true);
                }
            }
            let (d, i) = by_distance[0];
            (bones[i].joint, d, false)
        })
        .collect();
    let unseen = found.iter().filter(|f| !f.2).count();
    (
        found.iter().map(|f| f.0).collect(),
        found.iter().map(|f| f.1).collect(),
        unseen,
    )
}

/// Holds every small separate piece of the soup (vertices welded at equal
/// positions, glued by faces; box diagonal below `size`, not the largest
/// piece) on one joint: the largest summed weight over its vertices.
/// Returns the number of pieces held.
fn hold_pieces(raw: &RawMesh, rows: &mut [Vec<(JointId, f64)>], size: f64) -> usize {
    let comp = soup_pieces(raw);
    let nc = comp.iter().map(|&c| c as usize + 1).max().unwrap_or(0);
    let mut lo = vec![[f64::INFINITY; 3]; nc];
    let mut hi = vec![[f64::NEG_INFINITY; 3]; nc];
    let mut count = vec![0usize; nc];
    for (v, &c) in comp.iter().enumerate() {
        let c = c as usize;
        count[c] += 1;
        for k in 0..3 {
            lo[c][k] = lo[c][k].min(raw.positions[v][k]);
            hi[c][k] = hi[c][k].max(raw.positions[v][k]);
        }
    }
    let largest = (0..nc).max_by_key(|&c| (count[c], std::cmp::Reverse(c)));
    let small: Vec<bool> = (0..nc)
        .map(|c| Some(c) != largest && count[c] > 0 && vec3::dist(lo[c], hi[c]) < size)
        .collect();
    let mut totals: Vec<Vec<(JointId, f64)>> = vec![Vec::new(); nc];
    for (v, &c) in comp.iter().enumerate() {
        if small[c as usize] {
            for &(j, w) in &rows[v] {
                let t = &mut totals[c as usize];
                match t.iter_mut().find(|e| e.0 == j) {
                    Some(e) => e.1 += w,
                    None => t.push((j, w)),
                }
            }
        }
    }
    let main: Vec<Option<JointId>> = totals
        .iter()
        .map(|t| {
            t.iter()
                .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))
                .map(|e| e.0)
        })
        .collect();
    for (v, &c) in comp.iter().enumerate() {
        if let Some(j) = main[c as usize] {
            rows[v] = vec![(j, 1.0)];
        }
    }
    main.iter().filter(|m| m.is_some()).count()
}

/// The piece of every vertex as read: vertices at equal positions are one,
/// faces glue their corners (numbered in order of first vertex).
fn soup_pieces(raw: &RawMesh) -> Vec<u32> {
    let n = raw.positions.len();
    let mut uf = crate::union_find::UnionFind::new(n);
    let mut first: std::collections::HashMap<[u64; 3], u32> = std::collections::HashMap::new();
    for (v, p) in raw.positions.iter().enumerate() {
        let key = p.map(|c| (c + 0.0).to_bits());
        let r = *first.entry(key).or_insert(v as u32);
        uf.union(r, v as u32);
    }
    for t in &raw.faces {
        uf.union(t[0], t[1]);
        uf.union(t[0], t[2]);
    }
    let mut id = vec![u32::MAX; n];
    let mut next = 0;
    (0..n as u32)
        .map(|v| {
            let r = uf.find(v) as usize;
            if id[r] == u32::MAX {
                id[r] = next;
                next += 1;
            }
            id[r]
        })
        .collect()
}

/// The `k` largest weights of a row (ties by joint), renormalized, in the
/// rig's joint indices, sorted by joint.
fn finish_row(mut row: Vec<(JointId, f64)>, k: usize, rig_of: &[u32]) -> WeightRow {
    row.retain(|e| e.1 > 0.0 && e.1.is_finite());
    if row.is_empty() {
        row.push((JointId(0), 1.0));
    }
    row.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    row.truncate(k);
    let total: f64 = row.iter().map(|e| e.1).sum();
    let mut out: WeightRow = row
        .iter()
        .map(|&(j, w)| (rig_of[j.idx()], w / total))
        .collect();
    out.sort_by_key(|e| e.0);
    out
}

#[cfg(test)]
mod tests;
