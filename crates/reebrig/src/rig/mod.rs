//! The whole pipeline in one call: a raw mesh in, a rig out.
//!
//! `mesh -> field -> reeb -> simplify -> embed -> morphology -> skin`, each stage from its
//! own module with its options gathered in [`RigOptions`]; the CLI, the
//! batch runner and future front ends (a Blender add-on, a web page, Python
//! bindings) call [`rig`] and read the [`Rig`] it returns, or call the
//! stages one by one.
//!
//! What is skinned is the mesh as read: [`Rig::weights`] has one entry per
//! vertex of the [`RawMesh`] given, in its order, so the exported file keeps
//! the artist's vertices and faces.
//!
//! Two paths ([`crate::proxy::choose_path`], reported in [`Rig::path`]):
//! - **direct** (a clean closed manifold within the vertex budget): the
//!   skeleton is built on the conditioned mesh, from the component of the
//!   source (the largest component unless the user's source says
//!   otherwise); vertices of other components follow their nearest joint.
//! - **proxy** (anything else under [`ProxyPolicy::Auto`], or always):
//!   the skeleton and the weights are computed on a closed volumetric
//!   proxy ([`crate::proxy`], [`Rig::proxy`]). Automatic feature points
//!   are found on the conditioned mesh (pieces left out) and snapped to
//!   the proxy (above [`ProxyOptions::vertex_budget`]: on the proxy
//!   itself, whose winding numbers then come from the soup clustered at
//!   half a proxy cell, see "Large meshes" below); joints that end up outside the mesh as read (tips on the
//!   proxy's surface) move along their bone to just inside it. The proxy
//!   blunts thin tips, so each tip joint is then moved by the vector from
//!   its proxy tip vertex to the asset's own feature point snapped there
//!   (when within 5 proxy cells, and only as far as it stays inside). Every
//!   vertex as read takes
//!   the weights of its closest proxy surface point; small separate
//!   pieces ([`RigOptions::piece_size`]) move rigidly with the weights at
//!   the proxy point closest to their centroid ([`Pieces::Attach`]) or
//!   with the root ([`Pieces::Ignore`], also left out of the proxy).
//!   Should the proxy fail under `Auto` (a flat sheet has no volume), the
//!   direct path is taken with a warning.
//!
//! Large meshes (issue 7): above the vertex budget, only what the output
//! needs is computed on the mesh as read: its conditioning (orientation,
//! components, pieces), the clustered soup the proxy samples, and the
//! transfer of the weights, a closest-point query per vertex on the
//! proxy's tree. `examples/large_rig.rs` times each stage of a
//! subdivided shared mesh; `benches/large.rs` measures the scaling.
//!
//! Timings of every stage are in [`Rig::timings`]; the library never prints.
//!
//! ```
//! use reebrig::rig::{rig, RigOptions};
//! let m = reebrig::shapes::icosphere(1.0, 3);
//! let (p, f) = m.into_parts();
//! let raw = reebrig::mesh::RawMesh { positions: p, faces: f, non_triangle_faces: 0 };
//! let r = rig(&raw, &RigOptions::default(), &mut |_| {}).unwrap();
//! assert!(r.skeleton().len() >= 2);
//! assert_eq!(r.weights.len(), raw.positions.len());
//! ```

use crate::embed::{EmbedError, EmbedInput, EmbedOptions, Embedded, embed_skeleton};
use crate::field::features::{
    BoundaryValues, FeatureOptions, FeatureSet, auto_features, snap_points, user_features,
};
use crate::field::harmonic::{HarmonicOptions, HarmonicSolver};
use crate::field::laplacian::Laplacian;
use crate::field::{FieldError, ScalarField};
use crate::mesh::{
    ConditionError, ConditionOptions, Conditioned, ManifoldMesh, RawMesh, VertexId, condition, vec3,
};
use crate::morphology::{HeadReport, Morphology, MorphologyInput, MorphologyOptions};
use crate::proxy::{
    PathKind, Pieces, Proxy, ProxyError, ProxyOptions, ProxyPolicy, RigPath, build_proxy_with,
    choose_path, weights_at, weights_near,
};
use crate::reeb::{ArcId, Place, ReebError, ReebGraph, contour, reeb_graph};
use crate::simplify::{Graph, GraphError, Simplified, SimplifyOptions, simplify_with};
use crate::skeleton::{JointId, Skeleton, SkeletonError};
use crate::skin::heat::{HeatWeightOptions, heat_weights};
use crate::skin::sweep::{Located, SweepSkinInput, SweepSkinOptions, sweep_weights};
use crate::spatial::Bvh;
use std::collections::HashMap;
use std::rc::Rc;
use std::time::Instant;

/// Which feature points pin the harmonic field.
#[derive(Clone, Debug, PartialEq, Default)]
pub enum Features {
    /// Found automatically.
    #[default]
    Auto,
    /// Vertex ids of the mesh as read (file order).
    Vertices(Vec<u32>),
    /// 3-D points, snapped to the nearest surface vertex.
    Points(Vec<[f64; 3]>),
}

/// Where the source (the root of the symmetry walk: the head) is.
#[derive(Clone, Debug, PartialEq, Default)]
pub enum Source {
    /// Chosen deterministically (farthest from the centroid vertex).
    #[default]
    Auto,
    /// A vertex id of the mesh as read.
    Vertex(u32),
    /// A 3-D point, snapped to the surface.
    Point([f64; 3]),
}

/// How the skin weights are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum WeightMethod {
    /// Each vertex follows the bone of its arc and level (seed 6.1).
    Rigid,
    /// The rigid binding blended linearly along f across each joint.
    Blend,
    /// Heat diffusion from the bones seeded by the rigid binding
    /// ([`crate::skin::heat`]).
    #[default]
    Heat,
}

/// Options of every stage.
#[derive(Clone, Debug, PartialEq)]
pub struct RigOptions {
    /// Conditioning. Default: [`ConditionOptions::default`].
    pub condition: ConditionOptions,
    /// Feature points. Default: automatic.
    pub features: Features,
    /// Automatic feature detection. Default: [`FeatureOptions::default`].
    pub feature_options: FeatureOptions,
    /// Source. Default: automatic.
    pub source: Source,
    /// Values at the feature points. Default: geodesic distance (seed 2.3.3).
    pub boundary_values: BoundaryValues,
    /// Harmonic solve. Default: [`HarmonicOptions::default`] (robust Laplacian).
    pub harmonic: HarmonicOptions,
    /// Graph simplification. Default: automatic alpha, beta 0.01 (merges
    /// the two saddles where a pair of legs joins the body, so that the
    /// legs come out as twins, figure 3.3), spatial beta 1 (also merges
    /// two saddles whose arc is shorter in space than the radius of its
    /// contours: one junction however the field orders it, so that the
    /// proxy and the direct path fork alike; 13 -> 17 of the 26 clean
    /// shared meshes agree. The cost: the procedural hand's knuckles merge
    /// into one fork, its chamfer to the true skeleton 0.021 -> 0.026 of
    /// the diagonal. Below 1 the hand keeps its knuckles but
    /// magicarticulate_pig no longer classifies as a quadruped). Automatic
    /// alpha here keeps the branch of every feature point and removes every
    /// other extremum (there are none with the robust Laplacian).
    pub simplify: SimplifyOptions,
    /// Embedding. Default: [`EmbedOptions::default`].
    pub embed: EmbedOptions,
    /// How the weights are computed. Default: heat diffusion (the
    /// smallest tears under test bends, see `examples/pose_stretch.rs`).
    pub weights: WeightMethod,
    /// Blend zone of [`WeightMethod::Blend`]. Default: smooth, 0.3.
    pub skin: SweepSkinOptions,
    /// Snapping tolerance for user points, relative to the diagonal.
    /// Default: 0.05.
    pub snap_tolerance: f64,
    /// When the skeleton is built on a volumetric proxy. Default: auto.
    pub proxy: ProxyPolicy,
    /// The proxy's grid and budget. Default: [`ProxyOptions::default`].
    pub proxy_options: ProxyOptions,
    /// Small separate pieces on the proxy path. Default: attach.
    pub pieces: Pieces,
    /// A component of the conditioned mesh (other than the largest) whose
    /// bounding-box diagonal is below this fraction of the whole mesh's is
    /// a piece. Default: 0.1.
    pub piece_size: f64,
    /// Head, class, template, names ([`crate::morphology`]).
    /// Default: [`MorphologyOptions::default`] (template by class).
    pub morphology: MorphologyOptions,
}

impl Default for RigOptions {
    fn default() -> Self {
        RigOptions {
            condition: ConditionOptions::default(),
            features: Features::Auto,
            feature_options: FeatureOptions::default(),
            source: Source::Auto,
            boundary_values: BoundaryValues::Distance,
            harmonic: HarmonicOptions::default(),
            simplify: SimplifyOptions {
                beta: 0.01,
                spatial_beta: 1.0,
                ..SimplifyOptions::default()
            },
            embed: EmbedOptions::default(),
            weights: WeightMethod::default(),
            skin: SweepSkinOptions::default(),
            snap_tolerance: 0.05,
            proxy: ProxyPolicy::Auto,
            proxy_options: ProxyOptions::default(),
            pieces: Pieces::Attach,
            piece_size: 0.1,
            morphology: MorphologyOptions::default(),
        }
    }
}

/// The stages, in order, as reported to the progress callback.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// Weld, clean, orient.
    Condition,
    /// The volumetric proxy (proxy path only).
    Proxy,
    /// Feature points.
    Features,
    /// Harmonic field.
    Field,
    /// Reeb graph.
    Reeb,
    /// Alpha / beta simplification.
    Simplify,
    /// Joint placement.
    Embed,
    /// Head, class and template ([`crate::morphology`]).
    Morphology,
    /// Skin weights.
    Skin,
}

impl Stage {
    /// The stage's name as used in reports and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Condition => "condition",
            Stage::Proxy => "proxy",
            Stage::Features => "features",
            Stage::Field => "field",
            Stage::Reeb => "reeb",
            Stage::Simplify => "simplify",
            Stage::Embed => "embed",
            Stage::Morphology => "morphology",
            Stage::Skin => "skin",
        }
    }
}

/// Why the pipeline failed.
#[derive(Debug, thiserror::Error)]
pub enum RigError {
    /// Conditioning failed.
    #[error("conditioning: {0}")]
    Condition(#[from] ConditionError),
    /// The proxy could not be built (with `--proxy always`).
    #[error("proxy: {0}")]
    Proxy(#[from] ProxyError),
    /// Feature points or the field failed.
    #[error("field: {0}")]
    Field(#[from] FieldError),
    /// The Reeb graph failed.
    #[error("Reeb graph: {0}")]
    Reeb(#[from] ReebError),
    /// The graph handed to simplification was malformed (a bug).
    #[error("internal error in the contour graph: {0}; this is a bug, please report it")]
    Graph(#[from] GraphError),
    /// Embedding failed.
    #[error("skeleton: {0}")]
    Embed(#[from] EmbedError),
    /// The template broke the skeleton (a bug).
    #[error("internal error in the template skeleton: {0}; this is a bug, please report it")]
    Morphology(#[from] SkeletonError),
    /// A broken invariant of the pipeline (a bug).
    #[error("internal error: {0}; this is a bug, please report it")]
    Internal(&'static str),
    /// Skin weights could not be computed (a bug).
    #[error("internal error in the skin weights: {0}; this is a bug, please report it")]
    Skin(String),
    /// A user vertex id is not in the mesh as read.
    #[error(
        "vertex {vertex} given as a feature or source is not in the mesh (it has {vertices} vertices)"
    )]
    VertexOutOfRange {
        /// The id given.
        vertex: u32,
        /// Vertices of the mesh as read.
        vertices: usize,
    },
}

/// The result of [`rig`]: every intermediate, for inspection and export.
#[derive(Debug)]
pub struct Rig {
    /// The conditioned mesh as read.
    pub conditioned: Conditioned,
    /// The path taken and why.
    pub path: RigPath,
    /// The proxy the skeleton was built on (proxy path only).
    pub proxy: Option<Proxy>,
    /// Feature points (ids of [`Rig::mesh`]).
    pub features: FeatureSet,
    /// The source vertex of the main component (id of [`Rig::mesh`]).
    pub source: VertexId,
    /// The component of [`Rig::mesh`] the skeleton was built on.
    pub main_component: usize,
    /// The harmonic field (#V of [`Rig::mesh`]).
    pub field: ScalarField,
    /// The Reeb graph.
    pub graph: ReebGraph,
    /// The graph handed to simplification (node values and arcs).
    pub contour_graph: Graph,
    /// The simplified graph.
    pub simplified: Simplified,
    /// The embedded skeleton (after the template, when one applied).
    pub embedded: Embedded,
    /// Head, class, dot products, template and proportions.
    pub morphology: Morphology,
    /// Sparse skin weights per vertex of the mesh AS READ (#V raw), each
    /// list summing to 1, sorted by joint.
    pub weights: Vec<Vec<(JointId, f64)>>,
    /// Seconds per stage, in order.
    pub timings: Vec<(Stage, f64)>,
    /// Seconds per stage of the first pass when the pipeline ran again
    /// with the head as source (its conditioning and proxy are reused,
    /// so they appear here and as about 0 in [`Rig::timings`]); empty
    /// when there was one pass.
    pub first_pass_timings: Vec<(Stage, f64)>,
    /// Things the user should know (none is an error).
    pub warnings: Vec<String>,
}

impl Rig {
    /// The skeleton.
    pub fn skeleton(&self) -> &Skeleton {
        &self.embedded.skeleton
    }
    /// The mesh the skeleton was built on: the proxy on the proxy path,
    /// else the conditioned mesh. Features, field and graph index it.
    pub fn mesh(&self) -> &ManifoldMesh {
        match &self.proxy {
            Some(p) => &p.mesh,
            None => &self.conditioned.mesh,
        }
    }
    /// Total seconds.
    pub fn total_seconds(&self) -> f64 {
        self.timings.iter().map(|t| t.1).sum()
    }
}

/// The spatial shortness of a saddle-saddle chain of Reeb arcs (for
/// [`SimplifyOptions::spatial_beta`]): the length of the curve of its
/// contour centroids, sampled at [`SHORTNESS_LEVELS`] of its value span,
/// over the mean radius of those contours (each contour's length over
/// 2 pi, the radius of a round section of that perimeter). `None` when a
/// contour is missing.
fn spatial_shortness(
    mesh: &ManifoldMesh,
    field: &ScalarField,
    graph: &ReebGraph,
    chain: &[usize],
) -> Option<f64> {
    let (first, last) = (*chain.first()?, *chain.last()?);
    let lo = graph.node(graph.arcs[first].from).value;
    let hi = graph.node(graph.arcs[last].to).value;
    if hi <= lo {
        return None;
    }
    let mut points = Vec::with_capacity(SHORTNESS_LEVELS.len());
    let mut radius = 0.0;
    for t in SHORTNESS_LEVELS {
        let level = lo + t * (hi - lo);
        let arc = chain
            .iter()
            .copied()
            .find(|&o| {
                let a = &graph.arcs[o];
                graph.node(a.from).value <= level && level < graph.node(a.to).value
            })
            .unwrap_or(first);
        let c = contour(mesh, field, graph, ArcId(arc as u32), level)
            .ok()
            .filter(|c| c.length > 0.0)?;
        points.push(c.centroid);
        radius += c.length / (2.0 * std::f64::consts::PI);
    }
    radius /= SHORTNESS_LEVELS.len() as f64;
    let length: f64 = points.windows(2).map(|w| vec3::dist(w[0], w[1])).sum();
    (radius > 0.0).then(|| length / radius)
}

/// Where a saddle-saddle chain is sampled for [`spatial_shortness`], as
/// fractions of its value span: its two ends (just inside, as the
/// embedding's saddle neighbours at epsilon 0.02) and three levels between.
const SHORTNESS_LEVELS: [f64; 5] = [0.02, 0.25, 0.5, 0.75, 0.98];

/// Below this head confidence (the thickest end of the axis less than
/// about 10 % thicker than the next, `1 - second / first`), the head is a
/// guess: a rerun from it that does not classify is not kept, and the first
/// pass stays. The thickness is three contour lengths, and such near-ties
/// fall either way between the direct and the proxy path
/// (libigl_octopus_low_surface: 0.021 directly, 0.054 through the proxy,
/// with another arm on top); the lowest confidence of a kept rerun on the
/// shared meshes is 0.134 (o3dgc_octopus).
const GUESSED_HEAD: f64 = 0.1;

/// On the proxy path, how far (in proxy cells) the asset's own feature
/// point may be from the proxy vertex it was snapped to and still move
/// that tip's joint ([`move_tips_to_asset`]). The proxy blunts and shifts
/// thin tips: libigl_octopus_low_surface's arm tips are up to 4.8 cells
/// (2.8 % of the diagonal) from their proxy vertices at resolution 128,
/// and its worst tip joint went from 2.5 % to 1.5 % of the diagonal from
/// the direct path's with this reach (2 cells leave that tip, 4.7 cells
/// off, where it was). Farther than this, the snap found another part.
const TIP_REACH_CELLS: f64 = 5.0;

/// On the proxy path, moves each tip joint (a leaf standing for a
/// feature vertex of the proxy) by the vector from that proxy vertex to
/// the asset's own feature point it was snapped from ([`TIP_REACH_CELLS`]):
/// the contours place the tip joint relative to the proxy's tip, which
/// the proxy blunts or shifts, and the joint keeps that offset from the
/// asset's tip. A moved joint outside the mesh as read is pulled inside
/// as every joint is ([`crate::embed::pull_skeleton_inside`]); when that
/// takes it farther than `reach` (down its bone), or cannot bring it
/// inside, it stays where the proxy put it.
fn move_tips_to_asset(
    embedded: &mut Embedded,
    simplified: &Simplified,
    graph: &ReebGraph,
    mesh: &ManifoldMesh,
    tip_origin: &HashMap<VertexId, [f64; 3]>,
    reach: f64,
    inside: &dyn Fn([f64; 3]) -> bool,
) {
    let before = embedded.skeleton.joints().to_vec();
    let mut joints = before.clone();
    let mut shifted = Vec::new();
    for j in embedded.skeleton.leaves() {
        let Some(n) = embedded.joint_node[j.idx()] else {
            continue;
        };
        let v = graph.nodes[simplified.nodes[n].members[0]].vertex;
        if let Some(&p) = tip_origin.get(&v) {
            let to = vec3::add(joints[j.idx()].position, vec3::sub(p, mesh.position(v)));
            joints[j.idx()].position = to;
            shifted.push((j.idx(), to));
        }
    }
    if shifted.is_empty() {
        return;
    }
    // Positions only: the names, parents and order are unchanged.
    let Ok(sk) = Skeleton::new(joints) else {
        return;
    };
    let Ok((pulled, _)) = crate::embed::pull_skeleton_inside(&sk, inside) else {
        return;
    };
    let mut joints = before;
    for (j, to) in shifted {
        // Kept only inside: the pull leaves a joint it cannot bring in
        // where it was, outside.
        let p = pulled.joints()[j].position;
        if inside(p) && vec3::dist(p, to) <= reach {
            joints[j].position = p;
        }
    }
    if let Ok(sk) = Skeleton::new(joints) {
        embedded.skeleton = sk;
    }
}

/// Raw vertex -> conditioned vertex (`u32::MAX` when it has none).
fn raw_to_conditioned(raw: &RawMesh, c: &Conditioned) -> Vec<u32> {
    let mut map = vec![u32::MAX; raw.positions.len()];
    for (new, &old) in c.original_vertex.iter().enumerate() {
        if (old as usize) < map.len() && map[old as usize] == u32::MAX {
            map[old as usize] = new as u32;
        }
    }
    // Vertices the conditioning dropped (unused, or welded away) find a
    // conditioned vertex at their position; most meshes have none.
    if !map.contains(&u32::MAX) {
        return map;
    }
    let key = |p: [f64; 3]| p.map(f64::to_bits);
    let mut by_pos: HashMap<[u64; 3], u32> = HashMap::new();
    for (new, p) in c.mesh.positions().iter().enumerate() {
        by_pos.entry(key(*p)).or_insert(new as u32);
    }
    for (r, m) in map.iter_mut().enumerate() {
        if *m == u32::MAX
            && let Some(&n) = by_pos.get(&key(raw.positions[r]))
        {
            *m = n;
        }
    }
    map
}

/// Volume centroid of a component (area centroid when it is open or flat).
fn center_of_mass(mesh: &ManifoldMesh, component: usize) -> [f64; 3] {
    let comp = mesh.component_ids();
    let mut vol = 0.0;
    let mut cv = [0.0; 3];
    let mut area = 0.0;
    let mut ca = [0.0; 3];
    for t in mesh.faces() {
        if comp[t[0] as usize] as usize != component {
            continue;
        }
        let [a, b, c] = t.map(|i| mesh.positions()[i as usize]);
        let v = vec3::dot(a, vec3::cross(b, c)) / 6.0;
        let g = vec3::scale(vec3::add(vec3::add(a, b), c), 0.25);
        vol += v;
        cv = vec3::add(cv, vec3::scale(g, v));
        let ar = 0.5 * vec3::norm(vec3::cross(vec3::sub(b, a), vec3::sub(c, a)));
        area += ar;
        ca = vec3::add(ca, vec3::scale(vec3::add(vec3::add(a, b), c), ar / 3.0));
    }
    if mesh.components()[component].is_closed() && vol.abs() > 1e-12 * area.powf(1.5) {
        vec3::scale(cv, 1.0 / vol)
    } else if area > 0.0 {
        vec3::scale(ca, 1.0 / area)
    } else {
        [0.0; 3]
    }
}

/// Per component of `mesh`: whether it is a small separate piece (not
/// the largest, bounding-box diagonal below `size` times the mesh's).
fn find_pieces(mesh: &ManifoldMesh, size: f64) -> Vec<bool> {
    let nc = mesh.components().len();
    let comp = mesh.component_ids();
    let mut lo = vec![[f64::INFINITY; 3]; nc];
    let mut hi = vec![[f64::NEG_INFINITY; 3]; nc];
    let mut count = vec![0usize; nc];
    for (v, p) in mesh.positions().iter().enumerate() {
        let c = comp[v] as usize;
        count[c] += 1;
        for k in 0..3 {
            lo[c][k] = lo[c][k].min(p[k]);
            hi[c][k] = hi[c][k].max(p[k]);
        }
    }
    let largest = (0..nc)
        .max_by_key(|&c| (count[c], std::cmp::Reverse(c)))
        .unwrap_or(0);
    let limit = size * mesh.diagonal();
    (0..nc)
        .map(|c| c != largest && count[c] > 0 && vec3::dist(lo[c], hi[c]) < limit)
        .collect()
}

/// Proxy path: the weights of every vertex as read (see the module doc).
#[allow(clippy::too_many_arguments)]
fn transfer_to_raw(
    raw: &RawMesh,
    raw_map: &[u32],
    cm: &ManifoldMesh,
    pieces: &[bool],
    proxy: &Proxy,
    proxy_weights: &[Vec<(JointId, f64)>],
    policy: Pieces,
    sk: &Skeleton,
) -> Vec<Vec<(JointId, f64)>> {
    use rayon::prelude::*;
    let comp = cm.component_ids();
    // One weight list per piece: at its centroid, or the root.
    let root = sk
        .joints()
        .iter()
        .position(|j| j.parent.is_none())
        .map(|j| JointId(j as u32))
        .unwrap_or(JointId(0));
    let mut sum = vec![[0.0; 3]; pieces.len()];
    let mut count = vec![0.0; pieces.len()];
    for (v, p) in cm.positions().iter().enumerate() {
        let c = comp[v] as usize;
        sum[c] = vec3::add(sum[c], *p);
        count[c] += 1.0;
    }
    let piece_weights: Vec<Option<Vec<(JointId, f64)>>> = (0..pieces.len())
        .map(|c| {
            pieces[c].then(|| match policy {
                Pieces::Attach => {
                    weights_at(proxy, proxy_weights, vec3::scale(sum[c], 1.0 / count[c]))
                }
                Pieces::Ignore => vec![(root, 1.0)],
            })
        })
        .collect();
    // Each vertex's closest proxy point is searched from the previous
    // one's (a hint: the answer does not depend on it, so neither on the
    // thread count).
    (0..raw.positions.len())
        .into_par_iter()
        .map_init(
            || None,
            |hint, r| {
                let n = raw_map[r];
                if n != u32::MAX
                    && let Some(w) = &piece_weights[comp[n as usize] as usize]
                {
                    return w.clone();
                }
                weights_near(proxy, proxy_weights, raw.positions[r], hint)
            },
        )
        .collect()
}

/// Runs the pipeline. `progress` is called at the start of each stage.
///
/// # Errors
/// The first [`RigError`] of any stage.
pub fn rig(
    raw: &RawMesh,
    opts: &RigOptions,
    progress: &mut dyn FnMut(Stage),
) -> Result<Rig, RigError> {
    rig_pass(raw, opts, progress, None)?.ok_or(RigError::Internal("the first pass gave no rig"))
}

/// What an earlier pass passes on to a rerun.
struct Pass {
    /// The head found, when this pass runs with it as source; `None` for a
    /// probe (a tip guessed on the axis: [`crate::morphology::unpaired_tip`]).
    head: Option<HeadReport>,
    /// Seconds spent by the earlier passes.
    spent: f64,
    /// The earlier pass's proxy and the tree of the soup it was built from
    /// (they do not depend on the source).
    proxy: Option<(Proxy, Bvh)>,
    /// The earlier pass's tree of the conditioned mesh (direct path).
    tree: Option<Bvh>,
    /// The earlier pass's conditioned mesh and raw -> conditioned map
    /// (they do not depend on the source either).
    conditioned: Option<(Conditioned, Vec<u32>)>,
    /// The earlier pass's factored field problem, keyed by its constrained
    /// vertices (sorted): the same feature points with another one as the
    /// source change the values, not the matrix.
    solver: Option<(Vec<u32>, Rc<HarmonicSolver>)>,
    /// Seconds per stage of the pass that conditioned the mesh.
    timings: Vec<(Stage, f64)>,
}

/// One pass. A probe (`first` without a head) returns `None` when it finds
/// no symmetry axis either.
fn rig_pass(
    raw: &RawMesh,
    opts: &RigOptions,
    progress: &mut dyn FnMut(Stage),
    mut first: Option<Pass>,
) -> Result<Option<Rig>, RigError> {
    let pass_start = Instant::now();
    let first_timings = first.as_ref().map(|f| f.timings.clone());
    let mut timings = Vec::new();
    let mut warnings = Vec::new();
    let mut clock = Instant::now();
    let mut lap = |stage: Stage, timings: &mut Vec<(Stage, f64)>| {
        timings.push((stage, clock.elapsed().as_secs_f64()));
        clock = Instant::now();
    };

    progress(Stage::Condition);
    let (conditioned, raw_map) = match first.as_mut().and_then(|f| f.conditioned.take()) {
        Some(c) => c,
        None => {
            let conditioned = condition(raw, &opts.condition)?;
            let raw_map = raw_to_conditioned(raw, &conditioned);
            (conditioned, raw_map)
        }
    };
    lap(Stage::Condition, &mut timings);

    let mut path = choose_path(&conditioned, opts.proxy, opts.proxy_options.vertex_budget);
    let pieces = find_pieces(&conditioned.mesh, opts.piece_size);
    // Above the vertex budget (issue 7, large meshes): the proxy's soup is
    // clustered and the feature points are searched on the proxy.
    let large = path.kind == PathKind::Proxy
        && opts.proxy_options.vertex_budget > 0
        && conditioned.mesh.num_vertices() > opts.proxy_options.vertex_budget;
    let mut proxy = None;
    let mut soup_tree = None;
    if path.kind == PathKind::Proxy {
        progress(Stage::Proxy);
        let cm = &conditioned.mesh;
        let comp = cm.component_ids();
        let reused = first.as_mut().and_then(|f| f.proxy.take());
        let (built, tree) = match reused {
            Some((p, tree)) => (Ok(p), tree),
            None => {
                let faces: Vec<[u32; 3]> = match opts.pieces {
                    Pieces::Attach => cm.faces().to_vec(),
                    Pieces::Ignore => cm
                        .faces()
                        .iter()
                        .copied()
                        .filter(|t| !pieces[comp[t[0] as usize] as usize])
                        .collect(),
                };
                // Above the budget, the winding numbers are those of the
                // soup clustered at a fraction of the proxy's cell.
                let clustered = large.then(|| {
                    let cell = crate::proxy::cluster::cell_for(
                        cm.positions(),
                        &faces,
                        opts.proxy_options.resolution,
                    );
                    crate::proxy::cluster::cluster(cm.positions(), &faces, cell)
                });
                let (positions, faces) = match &clustered {
                    Some(c) => (&c.positions[..], &c.faces[..]),
                    None => (cm.positions(), &faces[..]),
                };
                let tree = Bvh::new(positions, faces);
                let b = build_proxy_with(&tree, positions, faces, &opts.proxy_options);
                (b, tree)
            }
        };
        match built {
            Ok(p) => {
                warnings.push(format!(
                    "proxy path ({}): skeleton built on a {}-vertex proxy (resolution {})",
                    path.reason,
                    p.mesh.num_vertices(),
                    p.resolution
                ));
                proxy = Some(p);
                soup_tree = Some(tree);
            }
            Err(e) if opts.proxy == ProxyPolicy::Auto => {
                warnings.push(format!("{e}; falling back to the direct path"));
                path = RigPath {
                    kind: PathKind::Direct,
                    reason: format!("{} (proxy failed: {e})", path.reason),
                };
            }
            Err(e) => return Err(e.into()),
        }
        lap(Stage::Proxy, &mut timings);
    }
    let mesh: &ManifoldMesh = match &proxy {
        Some(p) => &p.mesh,
        None => &conditioned.mesh,
    };

    progress(Stage::Features);
    let to_new = |v: u32| -> Result<VertexId, RigError> {
        match raw_map.get(v as usize) {
            Some(&n) if n != u32::MAX && proxy.is_none() => Ok(VertexId(n)),
            // On the proxy: the proxy vertex nearest the vertex as read.
            Some(&n) if n != u32::MAX => {
                Ok(snap_points(mesh, &[raw.positions[v as usize]], 1.0)?[0])
            }
            _ => Err(RigError::VertexOutOfRange {
                vertex: v,
                vertices: raw.positions.len(),
            }),
        }
    };
    let source = match &opts.source {
        Source::Auto => None,
        Source::Vertex(v) => Some(to_new(*v)?),
        Source::Point(p) => Some(snap_points(mesh, &[*p], opts.snap_tolerance)?[0]),
    };
    // On the proxy path: the asset's feature point behind each proxy
    // feature vertex (see [`TIP_REACH_CELLS`]).
    let mut tip_origin: HashMap<VertexId, [f64; 3]> = HashMap::new();
    let tip_reach = TIP_REACH_CELLS * proxy.as_ref().map_or(0.0, |p| p.cell);
    let features = match &opts.features {
        // On the proxy: the automatic feature points of the conditioned
        // mesh (pieces left out), snapped to the proxy. The proxy's own
        // surface has small bumps that would add tips, and this keeps the
        // limbs those of the asset.
        Features::Auto if proxy.is_some() && !large => {
            let cm = &conditioned.mesh;
            // The source on the conditioned mesh too: the tips are local
            // maxima of the distance from it, as on the direct path.
            let cm_source = match &opts.source {
                Source::Auto => None,
                Source::Vertex(v) => raw_map
                    .get(*v as usize)
                    .filter(|&&n| n != u32::MAX)
                    .map(|&n| VertexId(n)),
                Source::Point(p) => Some(snap_points(cm, &[*p], 1.0)?[0]),
            };
            let fs = auto_features(cm, cm_source, &opts.feature_options)?;
            let comp = cm.component_ids();
            let largest = (0..cm.components().len())
                .max_by_key(|&c| (cm.components()[c].vertices, std::cmp::Reverse(c)))
                .unwrap_or(0);
            let points: Vec<[f64; 3]> = fs
                .all()
                .into_iter()
                .filter(|v| !pieces[comp[v.idx()] as usize])
                .map(|v| cm.position(v))
                .collect();
            let mut vs = snap_points(mesh, &points, 1.0)?;
            // Each proxy feature vertex remembers the asset's own feature
            // point snapped to it (the nearest, within the reach): the tips
            // are moved by the difference after the embedding.
            for (&v, &p) in vs.iter().zip(&points) {
                let d = vec3::dist(mesh.position(v), p);
                if d <= tip_reach
                    && tip_origin
                        .get(&v)
                        .is_none_or(|&q| d < vec3::dist(mesh.position(v), q))
                {
                    tip_origin.insert(v, p);
                }
            }
            let mut seen = std::collections::HashSet::new();
            vs.retain(|v| seen.insert(*v));
            let src = match source {
                Some(s) => Some(s),
                None => match fs
                    .sources
                    .iter()
                    .find(|&&v| comp[v.idx()] as usize == largest)
                {
                    Some(&v) => Some(snap_points(mesh, &[cm.position(v)], 1.0)?[0]),
                    None => None,
                },
            };
            user_features(mesh, &vs, src)?
        }
        Features::Auto => auto_features(mesh, source, &opts.feature_options)?,
        Features::Vertices(list) => {
            let vs = list
                .iter()
                .map(|&v| to_new(v))
                .collect::<Result<Vec<_>, _>>()?;
            user_features(mesh, &vs, source)?
        }
        Features::Points(points) => {
            let vs = snap_points(mesh, points, opts.snap_tolerance)?;
            user_features(mesh, &vs, source)?
        }
    };
    // The main component: the user's source's, else the largest.
    let main_component = match source {
        Some(s) => mesh.component_of(s),
        None => (0..mesh.components().len())
            .max_by_key(|&c| (mesh.components()[c].vertices, std::cmp::Reverse(c)))
            .unwrap_or(0),
    };
    let main_source = features
        .sources
        .iter()
        .copied()
        .find(|&s| mesh.component_of(s) == main_component)
        .unwrap_or(features.sources[0]);
    lap(Stage::Features, &mut timings);

    progress(Stage::Field);
    let constraints = features.constraints(mesh, opts.boundary_values)?;
    let mut key: Vec<u32> = constraints.iter().map(|c| c.0.0).collect();
    key.sort_unstable();
    let reused = first
        .as_mut()
        .and_then(|f| f.solver.take())
        .filter(|(k, _)| *k == key);
    let solver = match reused {
        Some((_, s)) => s,
        None => {
            let l = Laplacian::new(mesh, opts.harmonic.laplacian);
            let vs: Vec<VertexId> = constraints.iter().map(|c| c.0).collect();
            Rc::new(HarmonicSolver::new(mesh, &l, &vs)?)
        }
    };
    // Values in the solver's order (a reused one may list the vertices in
    // another order).
    let value_of: HashMap<VertexId, f64> = constraints.iter().copied().collect();
    let values: Vec<f64> = solver.constrained().iter().map(|v| value_of[v]).collect();
    let field = solver.solve(&values)?;
    lap(Stage::Field, &mut timings);

    progress(Stage::Reeb);
    let graph = reeb_graph(mesh, &field)?;
    lap(Stage::Reeb, &mut timings);

    progress(Stage::Simplify);
    let contour_graph = Graph::new(
        graph.nodes.iter().map(|n| n.value).collect(),
        graph
            .arcs
            .iter()
            .map(|a| (a.from.idx(), a.to.idx()))
            .collect(),
    )?;
    // Automatic alpha with a harmonic field: keep the branch of every
    // feature point (the limbs asked for) and remove every other extremum
    // (seed 3.3.1: "on pourrait ne garder que les arêtes correspondant aux
    // extrema choisis").
    let mut sopts = opts.simplify.clone();
    if sopts.alpha.is_none() {
        sopts.alpha = Some(1.0);
        sopts.keep = graph
            .nodes
            .iter()
            .enumerate()
            .filter(|(_, n)| features.contains(n.vertex))
            .map(|(i, _)| i)
            .collect();
    }
    let shortness = |chain: &[usize]| spatial_shortness(mesh, &field, &graph, chain);
    let simplified = simplify_with(&contour_graph, &sopts, Some(&shortness));
    lap(Stage::Simplify, &mut timings);

    progress(Stage::Embed);
    let source_node = graph
        .nodes
        .iter()
        .position(|n| n.vertex == main_source)
        .unwrap_or(0);
    let centroid = |arc: usize, level: f64| -> Option<[f64; 3]> {
        contour(mesh, &field, &graph, ArcId(arc as u32), level)
            .ok()
            .filter(|c| c.length > 0.0)
            .map(|c| c.centroid)
    };
    let node_position = |n: usize| mesh.position(graph.nodes[n].vertex);
    let com = center_of_mass(mesh, main_component);
    // Inside the mesh as read (the original soup on the proxy path), by the
    // fast winding number: the embedding asks it a few hundred times.
    let own_tree: Option<Bvh> = match &soup_tree {
        Some(_) => None,
        None => Some(
            first
                .as_mut()
                .and_then(|f| f.tree.take())
                .unwrap_or_else(|| Bvh::new(mesh.positions(), mesh.faces())),
        ),
    };
    let tree = soup_tree
        .as_ref()
        .or(own_tree.as_ref())
        .expect("one of the two trees is built");
    let inside = |p: [f64; 3]| tree.winding(p, 2.0) > 0.5;
    let input = EmbedInput {
        graph: &contour_graph,
        simplified: &simplified,
        source: source_node,
        centroid: &centroid,
        node_position: &node_position,
        inside: Some(&inside),
        center_of_mass: com,
    };
    let mut embedded = embed_skeleton(&input, &opts.embed)?;
    if !tip_origin.is_empty() {
        move_tips_to_asset(
            &mut embedded,
            &simplified,
            &graph,
            mesh,
            &tip_origin,
            tip_reach,
            &inside,
        );
    }
    if proxy.is_some() && embedded.pulled_inside > 0 {
        warnings.push(format!(
            "{} joint(s) outside the mesh as read were moved along a bone to just inside it",
            embedded.pulled_inside
        ));
    }
    if embedded.dropped_joints > 0 {
        warnings.push(format!(
            "{} joints of {} other mesh component(s) were left out; their vertices follow the nearest joint",
            embedded.dropped_joints,
            mesh.components().len() - 1
        ));
    }
    if graph.loops() > 0 {
        warnings.push(format!(
            "the contour graph has {} loop(s) (genus or holes); each was cut to make the skeleton a tree",
            graph.loops()
        ));
    }
    lap(Stage::Embed, &mut timings);

    progress(Stage::Morphology);
    let source_simple = simplified.node_of[source_node].unwrap_or(0);
    let contour_at = |arc: usize, level: f64| {
        contour(mesh, &field, &graph, ArcId(arc as u32), level)
            .ok()
            .filter(|c| c.length > 0.0)
            .map(|c| (c.centroid, c.length))
    };
    let cast = |o: [f64; 3], d: [f64; 3]| {
        crate::morphology::first_hit(mesh.positions(), mesh.faces(), o, d)
    };
    let minput = MorphologyInput {
        graph: &contour_graph,
        simplified: &simplified,
        embedded: &embedded,
        source: source_simple,
        contour: &contour_at,
        node_position: &node_position,
        cast: &cast,
        symmetry: &opts.embed.symmetry,
    };
    let mut mopts = opts.morphology.clone();
    let head = match first.as_ref().and_then(|p| p.head.as_ref()) {
        Some(h) => {
            mopts.head = crate::morphology::HeadChoice::Source;
            let mut h = h.clone();
            h.node = source_simple;
            h
        }
        None => crate::morphology::find_head(&minput, &mopts),
    };
    // Seed 5.1: the symmetry walk starts at the head, so the field's
    // source must be there: run again with the head as source. Without
    // any axis, probe once from a tip guessed on it.
    let auto = (opts.source == Source::Auto || first.is_some())
        && opts.morphology.template != crate::morphology::Template::None;
    let before = first.as_ref().map_or(0.0, |p| p.spent);
    let spent_so_far = || before + pass_start.elapsed().as_secs_f64();
    let source_of = |node: usize| {
        let v = graph.nodes[simplified.nodes[node].members[0]].vertex;
        let mut o = opts.clone();
        // On the proxy path the graph's vertices are the proxy's: give the
        // head as a point (snapped again on the next pass).
        o.source = if proxy.is_some() {
            Source::Point(mesh.position(v))
        } else {
            Source::Vertex(conditioned.original_vertex[v.idx()])
        };
        o
    };
    // The thickest end may be a hand or a foot (a biped's source on a
    // hand pairs no arms): when the class is "other", try once more from
    // the tip least like the others, and keep it only when it classifies.
    // The tips of the simplified graph and their positions.
    let tips_at = || -> (Vec<usize>, Vec<[f64; 3]>) {
        let degrees = simplified.degrees();
        let tips: Vec<usize> = (0..simplified.nodes.len())
            .filter(|&n| degrees[n] == 1)
            .collect();
        let pos = tips
            .iter()
            .map(|&n| node_position(simplified.nodes[n].members[0]))
            .collect();
        (tips, pos)
    };
    // What this pass hands on to another: everything that does not
    // depend on the source.
    let pass_on = |head: Option<HeadReport>| Pass {
        head,
        spent: spent_so_far(),
        proxy: proxy.clone().zip(soup_tree.clone()),
        tree: own_tree.clone(),
        conditioned: Some((conditioned.clone(), raw_map.clone())),
        solver: Some((key.clone(), Rc::clone(&solver))),
        timings: first_timings.clone().unwrap_or_else(|| timings.clone()),
    };
    let head_seen = head.clone();
    let retry = |progress: &mut dyn FnMut(Stage)| -> Option<Rig> {
        let (tips, pos) = tips_at();
        let skip = tips.iter().position(|&n| n == head_seen.node);
        let alt = crate::morphology::unpaired_tip(&pos, com, skip)
            .map(|k| tips[k])
            .filter(|&n| n != source_simple)?;
        let mut h = head_seen.clone();
        h.node = alt;
        h.position = node_position(simplified.nodes[alt].members[0]);
        h.confidence = 0.0;
        match rig_pass(raw, &source_of(alt), progress, Some(pass_on(Some(h)))) {
            Ok(Some(r)) if r.morphology.class != crate::morphology::Class::Other => Some(r),
            _ => None,
        }
    };
    let mut wasted: f64 = 0.0;
    if auto && first.as_ref().is_none_or(|p| p.head.is_none()) {
        if head.how == "auto" && head.node != source_simple {
            let t = Instant::now();
            // A failing rerun keeps this pass (and says so).
            let pass = pass_on(Some(head.clone()));
            match rig_pass(raw, &source_of(head.node), progress, Some(pass)) {
                Ok(Some(r)) if r.morphology.class != crate::morphology::Class::Other => {
                    return Ok(Some(r));
                }
                // A head barely thicker than another end is a guess: the
                // rerun from it is kept, like the retry's, only when it
                // classifies; else this pass (from the automatic source)
                // stays, which does not depend on how a near-tie fell.
                Ok(Some(r)) => match retry(progress) {
                    Some(x) => return Ok(Some(x)),
                    None if head.confidence >= GUESSED_HEAD => return Ok(Some(r)),
                    None => warnings.push(format!(
                        "the head is a guess (confidence {:.2}) and the pipeline from it found no class; the first source was kept",
                        head.confidence
                    )),
                },
                Ok(None) => {}
                Err(e) => warnings.push(format!(
                    "the pipeline with the head as source failed ({e}); the first source was kept"
                )),
            }
            wasted = t.elapsed().as_secs_f64();
        }
        if head.how == "none" && first.is_some() {
            return Ok(None);
        }
        if head.how == "none" {
            let (tips, pos) = tips_at();
            let skip = tips.iter().position(|&n| n == source_simple);
            if let Some(k) = crate::morphology::unpaired_tip(&pos, com, skip) {
                let t = Instant::now();
                if let Ok(Some(r)) =
                    rig_pass(raw, &source_of(tips[k]), progress, Some(pass_on(None)))
                {
                    return Ok(Some(r));
                }
                wasted = t.elapsed().as_secs_f64();
            }
        }
    }
    let head_is_source = head.how == "auto" && head.node == source_simple;
    let (mut morphology, mut templated) = crate::morphology::morphology(&minput, head, &mopts)?;
    // The template's own joints (a clavicle, a knee, the pelvis) are
    // placed after the embedding pulled its joints inside: pulled here by
    // the same rule, before the rebind reads their positions.
    if let Some(t) = templated.as_mut().filter(|_| opts.embed.pull_inside) {
        let (sk, moved) = crate::embed::pull_skeleton_inside(&t.embedded.skeleton, &inside)?;
        t.embedded.skeleton = sk;
        if proxy.is_some() && moved > 0 {
            warnings.push(format!(
                "{moved} template joint(s) outside the mesh as read were moved to just inside it"
            ));
        }
    }
    if auto
        && first.is_none()
        && head_is_source
        && morphology.class == crate::morphology::Class::Other
        && let Some(r) = retry(progress)
    {
        return Ok(Some(r));
    }
    if let Some(p) = &first {
        morphology.rerun = true;
        morphology.first_pass_seconds = p.spent;
    } else if wasted > 0.0 {
        morphology.first_pass_seconds = wasted;
    }
    lap(Stage::Morphology, &mut timings);

    progress(Stage::Skin);
    let located: Vec<Located> = graph
        .vertex_arc
        .iter()
        .map(|p| match *p {
            Place::Node(n) => Located::Node(n.idx()),
            Place::Arc(a) => Located::Arc(a.idx()),
        })
        .collect();
    let mut sweep_opts = opts.skin.clone();
    sweep_opts.smooth = opts.weights == WeightMethod::Blend;
    let mut conditioned_weights = sweep_weights(
        &SweepSkinInput {
            graph: &contour_graph,
            simplified: &simplified,
            embedded: &embedded,
            located: &located,
            values: field.values(),
            positions: mesh.positions(),
        },
        &sweep_opts,
    );
    // The sweep binds to the generic joints; the template's rebind moves
    // each vertex onto the new joints of its bone.
    let embedded = match templated {
        Some(t) => {
            t.rebind(&mut conditioned_weights, mesh.positions());
            t.embedded
        }
        None => embedded,
    };
    // Vertices of components without a skeleton: the nearest joint.
    let sk = &embedded.skeleton;
    let nearest = |p: [f64; 3]| sk.nearest_joint(p);
    let comp = mesh.component_ids();
    for (v, w) in conditioned_weights.iter_mut().enumerate() {
        if comp[v] as usize != main_component {
            *w = vec![(nearest(mesh.positions()[v]), 1.0)];
        }
    }
    if opts.weights == WeightMethod::Heat {
        let seed: Vec<JointId> = conditioned_weights
            .iter()
            .map(|w| {
                w.iter()
                    .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))
                    .map(|x| x.0)
                    .unwrap_or(JointId(0))
            })
            .collect();
        conditioned_weights = heat_weights(mesh, sk, &seed, &HeatWeightOptions::default())
            .map_err(|e| RigError::Skin(e.to_string()))?;
    }
    let weights = match &proxy {
        None => raw_map
            .iter()
            .enumerate()
            .map(|(r, &n)| {
                if n != u32::MAX {
                    conditioned_weights[n as usize].clone()
                } else {
                    vec![(nearest(raw.positions[r]), 1.0)]
                }
            })
            .collect(),
        Some(p) => transfer_to_raw(
            raw,
            &raw_map,
            &conditioned.mesh,
            &pieces,
            p,
            &conditioned_weights,
            opts.pieces,
            sk,
        ),
    };
    lap(Stage::Skin, &mut timings);

    Ok(Some(Rig {
        conditioned,
        path,
        proxy,
        features,
        source: main_source,
        main_component,
        field,
        graph,
        contour_graph,
        simplified,
        embedded,
        morphology,
        weights,
        timings,
        first_pass_timings: first_timings.unwrap_or_default(),
        warnings,
    }))
}
