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
//! animation of 3D characters", formulated exactly as Blender's "With
//! Automatic Weights": `bone_heat.rs`):
//! 1. the domain: by default the soup welded exactly (vertices at equal
//!    positions become one, as Blender's Merge by Distance; on a triangle
//!    soup every corner is its own vertex and heat cannot cross edges); or
//!    the watertight proxy of the asset as a whole ([`BindDomain::Proxy`],
//!    [`SkinOptions::resolution`] cells along the longest side, weights
//!    transferred back by closest point); a large welded mesh is
//!    simplified first ([`SkinOptions::coarse`], [`super::coarse`]);
//! 2. bones: by default a joint is a bone head, as in Blender and glTF: it
//!    owns the segments from it to its children, and a tip with no child
//!    (such as `*_end`) owns nothing; [`SkinOptions::tip_weights`] gives
//!    each tip its own point (RigNet's convention); a joint with several
//!    children also owns the segment to the centroid of its cap (the
//!    surface whose closest skeleton point is the joint: a snout beyond a
//!    head whose children are ears), and a joint outside the surface (a
//!    control joint on the ground) owns none (`bind/bones.rs`);
//! 3. heat sources: each vertex is heated by its nearest bones (ties
//!    shared) if it sees them; "nearest" by Blender's facing distance;
//!    where a whole piece sees none (Blender fails there), by its nearest
//!    bones regardless;
//! 4. heat: `(K + M H) w_b = M H p_b` for every bone at once, one
//!    factorization and one blocked solve; weights thresholded per bone
//!    and summed per joint;
//! 5. back to the vertices as read (their welded vertex, through the
//!    coarse mesh's blend when it was simplified, or the closest proxy
//!    point); a separate small piece of the soup (eyes, teeth, a
//!    buckle; bounding-box diagonal below [`SkinOptions::piece_fraction`]
//!    of the mesh's) follows one joint, the one with the largest weight
//!    summed over the piece;
//! 6. at most [`SkinOptions::max_influences`] per vertex, renormalized.
//!
//! **Conventions.** Rows are sorted by joint index, weights positive and
//! summing to 1; no row is ever empty. Positions are the mesh's, the
//! skeleton must be in the same frame and units.
//!
//! **Errors.** [`BindError`]: a mesh without faces or with bad indices or
//! coordinates, a joint far from the mesh or a skeleton much smaller than
//! it (other units), a skeleton mostly outside the surface, a joint
//! outside it and far from it. [`fit_units`] brings a skeleton in other
//! units (m, cm, mm, inches, feet) to the mesh's.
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
//! has about `res^2` vertices; the sources #bones distances and one or two
//! segment queries per domain vertex; the heat one sparse factorization of
//! the domain's Laplacian and one blocked solve of #bones right-hand
//! sides; the proxy's transfer one closest-point query per vertex as read.
//!
//! | field | raise it when | lower it when |
//! |---|---|---|
//! | `resolution` | thin parts (fingers) share weights | speed matters more |
//! | `piece_fraction` | loose parts bend with two bones | parts that should bend are held rigid |

use super::bone_heat::{bone_heat, nearest_bones};
use super::coarse::{Coarse, CoarseOptions, coarse_target, coarsen_to};
use super::heat::{HeatError, HeatWeightOptions};
use crate::io::rignet::{SkeletonRig, WeightRow};
use crate::mesh::{ConditionError, RawMesh, bounding_box, check_input, vec3};
use crate::proxy::{Proxy, ProxyOptions, build_proxy, weights_near};
use crate::skeleton::{Joint, JointId, Skeleton};
use crate::spatial::Bvh;
use bones::bones;
use rayon::prelude::*;
use std::sync::{Arc, OnceLock};

/// How the weights are computed on the domain.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum BindMethod {
    /// Bone heat: smooth weights blending across the joints.
    Heat,
    /// Each vertex follows the nearest bone it sees, rigidly.
    Nearest,
}

/// The bones of a joint with several children.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum BranchBones {
    /// One to each child: the skeleton as drawn.
    All,
    /// One, to the child with the largest subtree (the spine goes on,
    /// the limbs branch off; ties: the first child).
    Largest,
    /// One, to the child most in line with the bone leading to the joint
    /// (the chain goes on, the branches leave it; at the root: the largest
    /// subtree). An artist's armature has one bone per joint, its tail on
    /// one child: on the 41 artist characters this choice brings the mean
    /// L1 from 0.370 (one bone to each child) to 0.317, the median from
    /// 0.268 to 0.210.
    Aligned,
    /// One, to the mean of the children.
    Mean,
}

/// The surface the weights are computed on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum BindDomain {
    /// The watertight proxy of the asset (falls back to
    /// [`BindDomain::Welded`] when it has no volume: a flat sheet).
    Proxy,
    /// The soup with vertices at equal positions welded, at full
    /// resolution up to [`CoarseOptions::above`] welded vertices, simplified
    /// above.
    Welded,
}

/// Options of [`bind`].
#[derive(Clone, Debug, PartialEq)]
pub struct SkinOptions {
    /// How the weights are computed. Default: [`BindMethod::Heat`].
    pub method: BindMethod,
    /// Where they are computed. Default: [`BindDomain::Welded`].
    pub domain: BindDomain,
    /// Most joints per vertex (at least 1; the transfer keeps at most 4,
    /// glTF's `JOINTS_0`). Default: 4.
    pub max_influences: usize,
    /// Tips (joints without child) get a region of their own. Default:
    /// false (a joint is a bone head, as in Blender and glTF).
    pub tip_weights: bool,
    /// The bones of a joint with several children. Default:
    /// [`BranchBones::Aligned`].
    pub branch_bones: BranchBones,
    /// Proxy cells along the longest side of the bounding box. Default: 96.
    pub resolution: u32,
    /// Separate pieces of the soup whose bounding-box diagonal is below
    /// this fraction of the mesh's follow one joint (0: none). Default:
    /// 0.05 (on the 41 artist characters L1 0.317 as with none, 0.1: 0.323).
    pub piece_fraction: f64,
    /// The heat solve's constant and threshold. Default: c 1 and threshold
    /// 0.05, Blender's `C_WEIGHT` and `WEIGHT_LIMIT_START` (on the 41
    /// artist characters with one bone per child, L1 0.370 against 0.404
    /// for c 2, 0.391 for c 0.5, 0.381 for threshold 0.1).
    pub heat: HeatWeightOptions,
    /// When the welded domain is simplified, and how much. Default:
    /// [`CoarseOptions::default`] (above 20000 welded vertices, to about
    /// 6000).
    pub coarse: CoarseOptions,
}

impl Default for SkinOptions {
    fn default() -> Self {
        SkinOptions {
            method: BindMethod::Heat,
            domain: BindDomain::Welded,
            max_influences: 4,
            tip_weights: false,
            branch_bones: BranchBones::Aligned,
            resolution: 96,
            piece_fraction: 0.05,
            heat: HeatWeightOptions {
                threshold: 0.05,
                ..HeatWeightOptions::default()
            },
            coarse: CoarseOptions::default(),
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
        "joint '{joint}' is {distance:.4} from the mesh's bounding box (diagonal {diagonal:.4}): the skeleton is not over this mesh: give the skeleton made for it, in its frame and units"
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
        "the skeleton spans {extent:.4} but the mesh {diagonal:.4}: the skeleton is in other units than the mesh; scale it to the mesh's units"
    )]
    SkeletonTooSmall {
        /// The diagonal of the joints' bounding box.
        extent: f64,
        /// The mesh's bounding-box diagonal.
        diagonal: f64,
    },
    /// A joint outside the surface lies far from it (though near the
    /// mesh's box). Fix: move the joint into the body, or give the
    /// skeleton made for this mesh.
    #[error(
        "joint '{joint}' lies outside the mesh, {distance:.4} from its surface (diagonal {diagonal:.4}): move it into the body, or give the skeleton made for this mesh"
    )]
    JointFarFromSurface {
        /// The joint's name.
        joint: String,
        /// Its distance to the surface.
        distance: f64,
        /// The mesh's bounding-box diagonal.
        diagonal: f64,
    },
    /// Most joints lie outside the surface. Fix: give the skeleton made
    /// for this mesh (joints inside the body).
    #[error(
        "only {inside} of the {joints} joints lie inside the mesh or near its surface: the skeleton does not fit this mesh; give the skeleton made for it, in its frame and units"
    )]
    SkeletonOutside {
        /// Joints inside or near the surface.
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
    /// The domain used: `proxy`, `welded` or `coarse` (the welded mesh
    /// simplified).
    pub domain: &'static str,
    /// Its vertices.
    pub domain_vertices: usize,
    /// The proxy's resolution (0 on the welded domain).
    pub resolution: u32,
    /// Domain vertices whose nearest bone is hidden by the surface (no
    /// heat source there).
    pub unseen: usize,
    /// Connected pieces of the domain where no vertex sees its nearest
    /// bone (there every vertex takes its nearest bone, seen or not).
    pub blind_pieces: usize,
    /// Domain vertices whose weights all fell below the heat threshold
    /// (their raw weights kept).
    pub below_limit: usize,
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

/// Least fraction of the joints inside the surface or near it.
const MIN_INSIDE: f64 = 0.25;
/// A joint within this fraction of the mesh's diagonal from the surface
/// counts as inside (the joints of a thin, bony mesh lie between its
/// surfaces).
const NEAR: f64 = 0.02;
/// Largest distance of a joint to the mesh's box, over its diagonal.
const FAR: f64 = 0.5;
/// Largest distance of a joint outside the surface to it, over the mesh's
/// diagonal (a control joint on the ground lies close; on the 41 artist
/// characters every joint is within 0.17 of the surface).
const FAR_OUTSIDE: f64 = 0.25;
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
    bind_cached(positions, faces, rig, opts, &mut MeshCache::default())
}

/// [`bind`], with what depends on the mesh alone taken from `cache` when
/// it holds it (and kept there): `cache` must have seen no other mesh.
/// The weights are those of [`bind`].
///
/// # Errors
/// As [`bind`].
pub(crate) fn bind_cached(
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    rig: &SkeletonRig,
    opts: &SkinOptions,
    cache: &mut MeshCache,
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
    // The shortest bone between joints, which a coarse domain must resolve
    // (the caps come later: they need the domain).
    let shortest = bones(&sk, opts.tip_weights, opts.branch_bones, &[], &[])
        .iter()
        .map(|b| vec3::dist(b.a, b.b))
        .filter(|&l| l > 0.0)
        .fold(f64::INFINITY, f64::min);
    let (domain, mut report) = build_domain(&raw, opts, shortest, cache);
    let (dp, df, tree) = domain.surface();
    let near = check_inside(&sk, tree, diagonal, &mut report)?;
    let bones = bones(&sk, opts.tip_weights, opts.branch_bones, dp, &near);
    let (domain_weights, heat) = match opts.method {
        BindMethod::Heat => bone_heat(dp, df, tree, &bones, diagonal, &opts.heat)?,
        BindMethod::Nearest => nearest_bones(dp, df, tree, &bones),
    };
    report.unseen = heat.unseen;
    report.blind_pieces = heat.blind_pieces;
    report.below_limit = heat.below_limit;
    let mut rows: Vec<Vec<(JointId, f64)>> = match &domain {
        Domain::Proxy(p) => positions
            .par_iter()
            .map_init(
                || None,
                |hint, &x| weights_near(p, &domain_weights, x, hint),
            )
            .collect(),
        Domain::Welded(w, _) => {
            w.of.iter()
                .map(|&i| domain_weights[i as usize].clone())
                .collect()
        }
        Domain::Coarse(c, w) => {
            w.of.par_iter()
                .map(|&i| c.row(i as usize, &domain_weights))
                .collect()
        }
    };
    let pieces = match &domain {
        Domain::Proxy(_) => &soup_pieces(&raw, &weld_vertices(&raw).1),
        Domain::Welded(w, _) | Domain::Coarse(_, w) => {
            w.pieces.get_or_init(|| soup_pieces(&raw, &w.of))
        }
    };
    report.rigid_pieces = hold_pieces(&raw, pieces, &mut rows, diagonal * opts.piece_fraction);
    let k = opts.max_influences.max(1);
    let weights = rows
        .into_iter()
        .map(|row| finish_row(row, k, &rig_of, rig.names()))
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

/// The surface the weights are computed on.
enum Domain {
    /// The watertight proxy (weights transferred by closest point).
    Proxy(Box<Proxy>),
    /// The soup with vertices at equal positions welded, and its tree.
    Welded(Arc<Welded>, Arc<Bvh>),
    /// The welded soup simplified, and the weld (per vertex as read its
    /// welded vertex).
    Coarse(Arc<Coarse>, Arc<Welded>),
}

/// A soup welded exactly: vertices at equal positions are one.
struct Welded {
    positions: Vec<[f64; 3]>,
    /// Faces with three distinct welded corners.
    faces: Vec<[u32; 3]>,
    /// Per vertex as read, its welded vertex.
    of: Vec<u32>,
    /// Per vertex as read, its piece ([`soup_pieces`]), on first use.
    pieces: OnceLock<Vec<u32>>,
}

impl Domain {
    /// Positions, faces and tree of the surface.
    fn surface(&self) -> (&[[f64; 3]], &[[u32; 3]], &Bvh) {
        match self {
            Domain::Proxy(p) => (p.mesh.positions(), p.mesh.faces(), &p.tree),
            Domain::Welded(w, tree) => (&w.positions, &w.faces, tree),
            Domain::Coarse(c, _) => (&c.positions, &c.faces, &c.tree),
        }
    }
}

/// A coarse target ([`coarse_target`]) as a key: vertices and the bits of
/// the deviation.
type TargetKey = (usize, u64);

/// What [`bind`] computes from the mesh alone on the welded domain: the
/// weld, its pieces, the full-resolution tree and the coarse domains by
/// target. The rigger keeps one per mesh, so that a new skeleton on the
/// same mesh (a slider moved in the studio) does not weld and simplify
/// again.
#[derive(Default)]
pub(crate) struct MeshCache {
    welded: Option<Arc<Welded>>,
    tree: Option<Arc<Bvh>>,
    /// Per coarse target, the coarse domain (`None`: not worth it).
    coarse: Vec<(TargetKey, Option<Arc<Coarse>>)>,
}

impl MeshCache {
    /// How many coarse domains it holds (one per target met).
    #[cfg(test)]
    pub(crate) fn coarse_domains(&self) -> usize {
        self.coarse.len()
    }
}

impl std::fmt::Debug for MeshCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MeshCache")
            .field("welded", &self.welded.as_ref().map(|w| w.positions.len()))
            .field("tree", &self.tree.is_some())
            .field("coarse", &self.coarse.len())
            .finish()
    }
}

/// The exact weld of a soup (what Blender's Merge by Distance does at
/// distance 0): vertices at bit-equal positions (`-0 = 0`) become one,
/// numbered in order of first appearance; faces left with two equal
/// corners are dropped. Positions, faces, per vertex as read its welded
/// vertex.
fn weld(raw: &RawMesh) -> (Vec<[f64; 3]>, Vec<[u32; 3]>, Vec<u32>) {
    let (positions, of) = weld_vertices(raw);
    let faces: Vec<[u32; 3]> = raw
        .faces
        .iter()
        .map(|t| t.map(|i| of[i as usize]))
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
        .collect();
    (positions, faces, of)
}

/// The vertices of [`weld`]: the distinct positions in order of first
/// appearance, and per vertex as read its welded vertex.
fn weld_vertices(raw: &RawMesh) -> (Vec<[f64; 3]>, Vec<u32>) {
    let mut first: std::collections::HashMap<[u64; 3], u32> = std::collections::HashMap::new();
    let mut positions = Vec::new();
    let of: Vec<u32> = raw
        .positions
        .iter()
        .map(|p| {
            *first
                .entry(p.map(|c| (c + 0.0).to_bits()))
                .or_insert_with(|| {
                    positions.push(*p);
                    positions.len() as u32 - 1
                })
        })
        .collect();
    (positions, of)
}

/// The domain and the start of the report: the proxy when asked and it has
/// a volume, else the welded soup, simplified when large (`shortest`: the
/// shortest bone, see [`coarsen`]).
fn build_domain(
    raw: &RawMesh,
    opts: &SkinOptions,
    shortest: f64,
    cache: &mut MeshCache,
) -> (Domain, BindReport) {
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
            return (Domain::Proxy(Box::new(p)), report);
        }
    }
    let w = Arc::clone(cache.welded.get_or_insert_with(|| {
        let (positions, faces, of) = weld(raw);
        Arc::new(Welded {
            positions,
            faces,
            of,
            pieces: OnceLock::new(),
        })
    }));
    let coarse = coarse_target(&w.positions, &w.faces, &opts.coarse, shortest).and_then(|t| {
        let key = (t.0, t.1.to_bits());
        if let Some((_, c)) = cache.coarse.iter().find(|(k, _)| *k == key) {
            return c.clone();
        }
        let c = coarsen_to(&w.positions, &w.faces, t).map(Arc::new);
        cache.coarse.push((key, c.clone()));
        c
    });
    if let Some(c) = coarse {
        let report = BindReport {
            domain: "coarse",
            domain_vertices: c.positions.len(),
            ..BindReport::default()
        };
        return (Domain::Coarse(c, w), report);
    }
    let tree = Arc::clone(
        cache
            .tree
            .get_or_insert_with(|| Arc::new(Bvh::new(&w.positions, &w.faces))),
    );
    let report = BindReport {
        domain: "welded",
        domain_vertices: w.positions.len(),
        ..BindReport::default()
    };
    (Domain::Welded(w, tree), report)
}

/// Counts the joints inside the surface (winding above 1/2) into the
/// report; refuses a skeleton with too few joints inside or near it.
/// Returns, per joint, whether it is inside or near the surface.
fn check_inside(
    sk: &Skeleton,
    tree: &Bvh,
    diagonal: f64,
    report: &mut BindReport,
) -> Result<Vec<bool>, BindError> {
    // Per joint, its distance to the surface if it lies outside (0 inside).
    let outside: Vec<f64> = sk
        .joints()
        .iter()
        .map(|j| {
            if tree.winding(j.position, 2.0) > 0.5 {
                0.0
            } else {
                tree.closest(j.position)
                    .map_or(f64::INFINITY, |c| c.distance)
            }
        })
        .collect();
    report.joints_inside = outside.iter().filter(|&&d| d == 0.0).count();
    let near: Vec<bool> = outside.iter().map(|&d| d < NEAR * diagonal).collect();
    let count = near.iter().filter(|&&b| b).count();
    if (count as f64) < MIN_INSIDE * sk.len() as f64 {
        return Err(BindError::SkeletonOutside {
            inside: count,
            joints: sk.len(),
        });
    }
    if let Some((j, &distance)) = outside
        .iter()
        .enumerate()
        .find(|e| *e.1 > FAR_OUTSIDE * diagonal)
    {
        return Err(BindError::JointFarFromSurface {
            joint: sk.joints()[j].name.clone(),
            distance,
            diagonal,
        });
    }
    Ok(near)
}

/// Holds every small separate piece of the soup (vertices welded at equal
/// positions, glued by faces; box diagonal below `size`, not the largest
/// piece) on one joint: the largest summed weight over its vertices.
/// `comp`: the piece of every vertex as read ([`soup_pieces`]). Returns
/// the number of pieces held.
fn hold_pieces(raw: &RawMesh, comp: &[u32], rows: &mut [Vec<(JointId, f64)>], size: f64) -> usize {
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
                super::add_weight(&mut totals[c as usize], j, w);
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

/// The piece of every vertex as read: the vertices of one welded vertex
/// (`of`, [`weld`]'s map) are one, faces glue their corners (numbered in
/// order of first vertex).
fn soup_pieces(raw: &RawMesh, of: &[u32]) -> Vec<u32> {
    let n = raw.positions.len();
    let mut uf = crate::union_find::UnionFind::new(n);
    let mut first = vec![u32::MAX; n];
    for (v, &w) in of.iter().enumerate() {
        if first[w as usize] == u32::MAX {
            first[w as usize] = v as u32;
        } else {
            uf.union(first[w as usize], v as u32);
        }
    }
    super::bone_heat::glued_pieces(uf, &raw.faces)
}

/// The `k` largest weights of a row (ties by joint name, whatever the
/// order of the joints), renormalized, in the rig's joint indices
/// (`rig_of`, names `names`), sorted by joint.
fn finish_row(
    mut row: Vec<(JointId, f64)>,
    k: usize,
    rig_of: &[u32],
    names: &[String],
) -> WeightRow {
    row.retain(|e| e.1 > 0.0 && e.1.is_finite());
    if row.is_empty() {
        row.push((JointId(0), 1.0));
    }
    let name = |j: JointId| &names[rig_of[j.idx()] as usize];
    row.sort_by(|a, b| b.1.total_cmp(&a.1).then_with(|| name(a.0).cmp(name(b.0))));
    row.truncate(k);
    let total: f64 = row.iter().map(|e| e.1).sum();
    let mut out: WeightRow = row
        .iter()
        .map(|&(j, w)| (rig_of[j.idx()], w / total))
        .collect();
    out.sort_by_key(|e| e.0);
    out
}

mod bones;
mod fit;
pub use fit::fit_units;

#[cfg(test)]
mod tests;
