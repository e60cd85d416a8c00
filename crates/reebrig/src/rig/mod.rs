//! The whole pipeline: a raw mesh in, a rig out.
//!
//! The stages, in order, each from its own module with its options gathered
//! in [`RigOptions`]:
//!
//! | stage | computes | from | options | file |
//! |---|---|---|---|---|
//! | [`Stage::Condition`] | the conditioned mesh (weld, clean, orient), the map from the vertices as read | the mesh as read | [`RigOptions::condition`] | `base.rs` |
//! | [`Stage::Proxy`] | the closed volumetric proxy (proxy path only, [`crate::proxy`]) | the conditioned soup | [`RigOptions::proxy`], [`RigOptions::proxy_options`], [`RigOptions::pieces`], [`RigOptions::piece_size`] | `base.rs` |
//! | [`Stage::Features`] | the feature points and the source | the mesh the skeleton is built on | [`RigOptions::features`], [`RigOptions::feature_options`], [`RigOptions::source`], [`RigOptions::snap_tolerance`] | `front.rs` |
//! | [`Stage::Field`] | the harmonic field (seed chapter 2) | the feature points | [`RigOptions::boundary_values`], [`RigOptions::harmonic`] | `front.rs` |
//! | [`Stage::Reeb`] | the Reeb graph of the field | the field | none | `front.rs` |
//! | [`Stage::Simplify`] | alpha filtering, beta contraction (seed chapter 3) | the Reeb graph | [`RigOptions::simplify`] | `shape.rs` |
//! | [`Stage::Embed`] | the skeleton at contour centroids (seed chapter 4), tips moved to the asset's | the simplified graph | [`RigOptions::embed`] | `shape.rs`, `tips.rs` |
//! | [`Stage::Morphology`] | the head, the class, the template (seed chapter 5); the head decides whether the pipeline runs again from another source | the skeleton | [`RigOptions::morphology`] | `head.rs`, `finish.rs` |
//! | [`Stage::Skin`] | skin weights on the mesh as read (seed chapter 6) | the skeleton, the field | [`RigOptions::weights`], [`RigOptions::skin`] | `finish.rs`, `transfer.rs` |
//!
//! [`rig`] runs them all; a [`Rigger`] keeps each stage's result, so that a
//! caller can change the options of a late stage and run again from it
//! ([`Rigger::run_from`]) without solving the field again. The CLI and
//! other front ends (a web page, Python bindings) call either and read the
//! [`Rig`] returned.
//!
//! What is skinned is the mesh as read: [`Rig::weights`] has one entry per
//! vertex of the [`RawMesh`] given, in its order, so the exported file keeps
//! the artist's vertices and faces.
//!
//! Passes (`head.rs`, seed 5.1): the symmetry walk starts at the head, so
//! with an automatic source and a template the pipeline runs again from
//! features on with the head as source when the first pass's head is not
//! its source; at most four passes, the condition and proxy stages shared
//! by all. [`Rig::morphology`] says whether the rig is such a rerun.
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
//!   half a proxy cell, see "Large meshes" below); joints that end up
//!   outside the mesh as read (tips on the proxy's surface) move along
//!   their bone to just inside it. The proxy blunts thin tips, so each tip
//!   joint is then moved by the vector from its proxy tip vertex to the
//!   asset's own feature point snapped there (when within 5 proxy cells,
//!   and only as far as it stays inside). Every vertex as read takes the
//!   weights of its closest proxy surface point; small separate pieces
//!   ([`RigOptions::piece_size`]) move rigidly with the weights at the
//!   proxy point closest to their centroid ([`Pieces::Attach`]) or with
//!   the root ([`Pieces::Ignore`], also left out of the proxy). Should the
//!   proxy fail under `Auto` (a flat sheet has no volume), the direct path
//!   is taken with a warning.
//!
//! Large meshes: above the vertex budget, only what the output needs is
//! computed on the mesh as read: its conditioning (orientation,
//! components, pieces), the clustered soup the proxy samples, and the
//! transfer of the weights, a closest-point query per vertex on the
//! proxy's tree. `examples/large_rig.rs` times each stage of a
//! subdivided shared mesh; `benches/large.rs` measures the scaling.
//!
//! Errors: the first [`RigError`] of the first pass (a failing rerun keeps
//! the pass before it, with a warning). Timings of every stage are in
//! [`Rig::timings`]; the library never prints.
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

mod base;
mod finish;
mod fold;
mod front;
mod head;
pub mod named;
mod prune;
mod report;
mod rigger;
mod shape;
mod stubs;
mod tips;
mod transfer;

pub use rigger::Rigger;

use crate::embed::{EmbedError, EmbedOptions, Embedded, Subdivide};
use crate::field::features::{BoundaryValues, FeatureOptions, FeatureSet};
use crate::field::harmonic::HarmonicOptions;
use crate::field::{FieldError, ScalarField};
use crate::mesh::{ConditionError, ConditionOptions, Conditioned, ManifoldMesh, RawMesh, VertexId};
use crate::morphology::{Morphology, MorphologyOptions};
use crate::proxy::{Pieces, Proxy, ProxyError, ProxyOptions, ProxyPolicy, RigPath};
use crate::reeb::{ReebError, ReebGraph};
use crate::simplify::{Graph, GraphError, Simplified, SimplifyOptions};
use crate::skeleton::{JointId, Skeleton, SkeletonError};
use crate::skin::sweep::SweepSkinOptions;
use std::time::Instant;
/// Which feature points pin the harmonic field.
#[derive(Clone, Debug, PartialEq, Default)]
#[non_exhaustive]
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
#[non_exhaustive]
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
#[non_exhaustive]
pub enum WeightMethod {
    /// Each vertex follows the bone of its arc and level (seed 6.1).
    Rigid,
    /// The rigid binding blended linearly along f across each joint.
    Blend,
    /// Heat diffusion from the bones seeded by the rigid binding
    /// ([`crate::skin::heat`]).
    Heat,
    /// Bone heat on the rig's own skeleton, as `reebrig skin` computes it
    /// for a given skeleton ([`crate::skin::bind`]): Blender's formulation,
    /// one bone per branching joint, on the mesh as read (welded; large
    /// meshes simplified for the solve).
    #[default]
    #[serde(rename = "bone-heat")]
    BoneHeat,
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
    /// Embedding. Default: [`EmbedOptions::default`] with
    /// [`Subdivide::Untemplated`]: joints where the limbs bend on the
    /// skeletons no template applies to (on the 41 artist-rigged
    /// characters, bones inside 89.3 -> 92.8 % and CD-J2B 4.22 -> 3.89 %
    /// for the same joint counts within 2x; docs/decisions.md).
    pub embed: EmbedOptions,
    /// How the weights are computed. Default: [`WeightMethod::BoneHeat`]
    /// (the weights of `reebrig skin` on the rig's own skeleton).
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
    /// Accessories never make branches: with automatic alpha, a tip branch
    /// shorter than this fraction of the bounding-box diagonal (a hat's
    /// brim, an armour plate, a strap's end, a bump), or a small one beyond
    /// the five longest at its junction (a fan), loses its feature point
    /// and is simplified away; its vertices follow the bone it hangs from
    /// (`rig/prune.rs`). 0 keeps every branch. Default: 0.003 (on the 41
    /// artist-rigged characters: the joint count more than 2x off the
    /// artist's on 8 instead of 11; docs/decisions.md has the figures).
    pub accessory_length: f64,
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
            embed: EmbedOptions {
                subdivide: Subdivide::Untemplated,
                ..EmbedOptions::default()
            },
            weights: WeightMethod::default(),
            skin: SweepSkinOptions::default(),
            snap_tolerance: 0.05,
            proxy: ProxyPolicy::Auto,
            proxy_options: ProxyOptions::default(),
            pieces: Pieces::Attach,
            piece_size: 0.1,
            morphology: MorphologyOptions::default(),
            accessory_length: 0.003,
        }
    }
}

/// The stages, in order (the order of the derived `Ord`), as reported to
/// the progress callback.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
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
    /// Every stage, in order.
    pub const ALL: [Stage; 9] = [
        Stage::Condition,
        Stage::Proxy,
        Stage::Features,
        Stage::Field,
        Stage::Reeb,
        Stage::Simplify,
        Stage::Embed,
        Stage::Morphology,
        Stage::Skin,
    ];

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
#[non_exhaustive]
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

/// Runs the pipeline. `progress` is called at the start of each stage.
///
/// # Errors
/// The first [`RigError`] of any stage.
pub fn rig(
    raw: &RawMesh,
    opts: &RigOptions,
    progress: &mut dyn FnMut(Stage),
) -> Result<Rig, RigError> {
    Rigger::new(raw, opts, progress)?.into_rig(progress)
}

impl RigOptions {
    /// The first stage whose options differ between `self` and `other`
    /// (`None` when they are equal): the first stage a rerun with `other`
    /// must compute again ([`Rigger::run_from`]).
    pub fn first_difference(&self, other: &RigOptions) -> Option<Stage> {
        let RigOptions {
            condition,
            features,
            feature_options,
            source,
            boundary_values,
            harmonic,
            simplify,
            embed,
            weights,
            skin,
            snap_tolerance,
            proxy,
            proxy_options,
            pieces,
            piece_size,
            morphology,
            accessory_length,
        } = self;
        let changed = [
            (Stage::Condition, *condition != other.condition),
            (
                Stage::Proxy,
                *proxy != other.proxy
                    || *proxy_options != other.proxy_options
                    || *pieces != other.pieces
                    || *piece_size != other.piece_size,
            ),
            (
                Stage::Features,
                *features != other.features
                    || *feature_options != other.feature_options
                    || *source != other.source
                    || *snap_tolerance != other.snap_tolerance,
            ),
            (
                Stage::Field,
                *boundary_values != other.boundary_values || *harmonic != other.harmonic,
            ),
            (
                Stage::Simplify,
                *simplify != other.simplify || *accessory_length != other.accessory_length,
            ),
            (Stage::Embed, *embed != other.embed),
            (Stage::Morphology, *morphology != other.morphology),
            (
                Stage::Skin,
                *weights != other.weights || *skin != other.skin,
            ),
        ];
        changed.iter().find(|c| c.1).map(|c| c.0)
    }
}

/// Seconds per stage, lap by lap.
struct Timer {
    clock: Instant,
    timings: Vec<(Stage, f64)>,
}

impl Timer {
    /// A timer started now.
    fn new() -> Self {
        Timer {
            clock: Instant::now(),
            timings: Vec::new(),
        }
    }
    /// Records the seconds since the last lap as `stage`'s.
    fn lap(&mut self, stage: Stage) {
        self.timings
            .push((stage, self.clock.elapsed().as_secs_f64()));
        self.clock = Instant::now();
    }
    /// The laps recorded.
    fn into_timings(self) -> Vec<(Stage, f64)> {
        self.timings
    }
}
