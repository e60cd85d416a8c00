//! The stages that depend on the source: features, field and Reeb graph.
//!
//! A [`Front`] is computed once per source a pass runs from (the user's or
//! automatic one, the head, a probed tip) and is what the later stages
//! (simplify on) read. The factored field problem depends only on the set
//! of constrained vertices, not on their values: [`Solvers`] keeps one per
//! set, so a pass with the same feature points and another source solves
//! again without factoring again.

use super::base::Base;
use super::tips::TIP_REACH_CELLS;
use super::{Features, RigError, RigOptions, Source, Stage, Timer};
use crate::field::ScalarField;
use crate::field::features::{
    BoundaryValues, FeatureSet, auto_features_on, auto_features_with_distance, snap_points,
    user_features,
};
use crate::field::harmonic::HarmonicSolver;
use crate::field::laplacian::{Laplacian, LaplacianKind};
use crate::field::update::{MAX_CHANGES, UpdatedSolver};
use crate::mesh::{ManifoldMesh, RawMesh, VertexId, vec3};
use crate::reeb::{ReebGraph, reeb_graph};
use crate::simplify::Graph;
use std::collections::HashMap;
use std::sync::Arc;

/// The features, field and Reeb graph of one source.
#[derive(Clone, Debug)]
pub(crate) struct Front {
    /// Feature points (ids of [`Base::mesh`]).
    pub features: FeatureSet,
    /// The source vertex of the main component.
    pub source: VertexId,
    /// The component the skeleton is built on.
    pub main_component: usize,
    /// On the proxy path: the asset's own feature point behind each proxy
    /// feature vertex ([`TIP_REACH_CELLS`]); empty on the direct path.
    pub tip_origin: HashMap<VertexId, [f64; 3]>,
    /// The harmonic field (#V of [`Base::mesh`]).
    pub field: ScalarField,
    /// The Reeb graph.
    pub graph: ReebGraph,
    /// The graph handed to simplification (node values and arcs).
    pub contour_graph: Graph,
    /// Seconds of the features, field and Reeb stages.
    pub timings: Vec<(Stage, f64)>,
}

/// Factored field problems, one per sorted set of constrained vertices,
/// and the problems solved through one of them ([`UpdatedSolver`]: a set
/// that differs from a factored one in a few vertices, as the rerun from
/// the head does).
#[derive(Debug, Default)]
pub(crate) struct Solvers {
    factored: Vec<(Vec<u32>, Arc<HarmonicSolver>)>,
    updated: Vec<(Vec<u32>, Arc<UpdatedSolver>)>,
    /// The Laplacian they were built from, with its kind.
    laplacian: Option<(LaplacianKind, Arc<Laplacian>)>,
}

impl Solvers {
    /// Forgets every factored problem (the mesh or the Laplacian changed).
    pub fn clear(&mut self) {
        self.factored.clear();
        self.updated.clear();
        self.laplacian = None;
    }

    /// The Laplacian of `kind` on `mesh`, built on first use.
    fn laplacian(&mut self, mesh: &ManifoldMesh, kind: LaplacianKind) -> Arc<Laplacian> {
        match &self.laplacian {
            Some((k, l)) if *k == kind => Arc::clone(l),
            _ => {
                let l = Arc::new(Laplacian::new(mesh, kind));
                self.laplacian = Some((kind, Arc::clone(&l)));
                l
            }
        }
    }

    /// A factored problem whose constrained set differs from `key` (sorted)
    /// in at most [`MAX_CHANGES`] vertices: the closest one.
    fn nearest(&self, key: &[u32]) -> Option<&Arc<HarmonicSolver>> {
        self.factored
            .iter()
            .map(|(k, s)| (sorted_difference(k, key), s))
            .filter(|(d, _)| *d <= MAX_CHANGES)
            .min_by_key(|(d, _)| *d)
            .map(|(_, s)| s)
    }
}

/// The size of the symmetric difference of two sorted lists.
fn sorted_difference(a: &[u32], b: &[u32]) -> usize {
    let (mut i, mut j, mut common) = (0, 0, 0);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => {
                common += 1;
                i += 1;
                j += 1;
            }
        }
    }
    a.len() + b.len() - 2 * common
}

/// Runs features, field and Reeb graph from `source`, factoring the field
/// problem only when `solvers` has none for its constrained vertices.
///
/// # Errors
/// [`RigError::VertexOutOfRange`] for a user vertex id not in the mesh,
/// [`RigError::Field`] and [`RigError::Reeb`].
pub(crate) fn build_front(
    raw: &RawMesh,
    base: &Base,
    opts: &RigOptions,
    source: &Source,
    solvers: &mut Solvers,
    progress: &mut dyn FnMut(Stage),
) -> Result<Front, RigError> {
    let mut timer = Timer::new();
    progress(Stage::Features);
    let Found {
        features,
        tip_origin,
        user_source,
        distance,
    } = features_stage(raw, base, opts, source)?;
    let mesh = base.mesh();
    // The main component: the user's source's, else the largest.
    let main_component = match user_source {
        Some(s) => mesh.component_of(s),
        None => largest_component(mesh),
    };
    let main_source = features
        .sources
        .iter()
        .copied()
        .find(|&s| mesh.component_of(s) == main_component)
        .unwrap_or(features.sources[0]);
    timer.lap(Stage::Features);

    progress(Stage::Field);
    let field = field_stage(base, opts, &features, distance.as_deref(), solvers)?;
    timer.lap(Stage::Field);

    progress(Stage::Reeb);
    let graph = reeb_graph(mesh, &field)?;
    let contour_graph = Graph::new(
        graph.nodes.iter().map(|n| n.value).collect(),
        graph
            .arcs
            .iter()
            .map(|a| (a.from.idx(), a.to.idx()))
            .collect(),
    )?;
    timer.lap(Stage::Reeb);

    Ok(Front {
        features,
        source: main_source,
        main_component,
        tip_origin,
        field,
        graph,
        contour_graph,
        timings: timer.into_timings(),
    })
}

/// The largest component of a mesh (the first among equals).
fn largest_component(mesh: &crate::mesh::ManifoldMesh) -> usize {
    (0..mesh.components().len())
        .max_by_key(|&c| (mesh.components()[c].vertices, std::cmp::Reverse(c)))
        .unwrap_or(0)
}

/// What the features stage finds.
struct Found {
    /// The feature points on [`Base::mesh`].
    features: FeatureSet,
    /// The tip origins (proxy path, see [`Front::tip_origin`]).
    tip_origin: HashMap<VertexId, [f64; 3]>,
    /// The user's source snapped to [`Base::mesh`].
    user_source: Option<VertexId>,
    /// The geodesic distances from the source when the search computed
    /// them ([`auto_features_with_distance`]).
    distance: Option<Vec<f64>>,
}

/// The features stage.
fn features_stage(
    raw: &RawMesh,
    base: &Base,
    opts: &RigOptions,
    source: &Source,
) -> Result<Found, RigError> {
    let mesh = base.mesh();
    let user_source = match source {
        Source::Auto => None,
        Source::Vertex(v) => Some(to_mesh_vertex(raw, base, *v)?),
        Source::Point(p) => Some(snap_points(mesh, &[*p], opts.snap_tolerance)?[0]),
    };
    let mut tip_origin = HashMap::new();
    let mut distance = None;
    let features = match &opts.features {
        Features::Auto if base.proxy.is_some() && !base.large => {
            proxy_auto_features(base, opts, source, user_source, &mut tip_origin)?
        }
        Features::Auto => {
            let (f, d) = auto_features_with_distance(
                mesh,
                base.graph(),
                user_source,
                &opts.feature_options,
            )?;
            distance = d;
            f
        }
        Features::Vertices(list) => {
            let vs = list
                .iter()
                .map(|&v| to_mesh_vertex(raw, base, v))
                .collect::<Result<Vec<_>, _>>()?;
            user_features(mesh, &vs, user_source)?
        }
        Features::Points(points) => {
            let vs = snap_points(mesh, points, opts.snap_tolerance)?;
            user_features(mesh, &vs, user_source)?
        }
    };
    Ok(Found {
        features,
        tip_origin,
        user_source,
        distance,
    })
}

/// A vertex id of the mesh as read, as a vertex of [`Base::mesh`]: its
/// conditioned vertex, or on the proxy the proxy vertex nearest it.
fn to_mesh_vertex(raw: &RawMesh, base: &Base, v: u32) -> Result<VertexId, RigError> {
    match base.raw_map.get(v as usize) {
        Some(&n) if n != u32::MAX && base.proxy.is_none() => Ok(VertexId(n)),
        Some(&n) if n != u32::MAX => {
            Ok(snap_points(base.mesh(), &[raw.positions[v as usize]], 1.0)?[0])
        }
        _ => Err(RigError::VertexOutOfRange {
            vertex: v,
            vertices: raw.positions.len(),
        }),
    }
}

/// Automatic feature points on the proxy path: those of the conditioned
/// mesh (pieces left out), snapped to the proxy. The proxy's own surface
/// has small bumps that would add tips; this keeps the limbs those of the
/// asset. Each proxy feature vertex remembers the asset's own feature
/// point snapped to it (the nearest within the reach) in `tip_origin`: the
/// tips are moved by the difference after the embedding.
fn proxy_auto_features(
    base: &Base,
    opts: &RigOptions,
    source: &Source,
    user_source: Option<VertexId>,
    tip_origin: &mut HashMap<VertexId, [f64; 3]>,
) -> Result<FeatureSet, RigError> {
    let mesh = base.mesh();
    let cm = &base.conditioned.mesh;
    let tip_reach = TIP_REACH_CELLS * base.proxy.as_ref().map_or(0.0, |p| p.cell);
    // The source on the conditioned mesh too: the tips are local maxima of
    // the distance from it, as on the direct path.
    let cm_source = match source {
        Source::Auto => None,
        Source::Vertex(v) => base
            .raw_map
            .get(*v as usize)
            .filter(|&&n| n != u32::MAX)
            .map(|&n| VertexId(n)),
        Source::Point(p) => Some(snap_points(cm, &[*p], 1.0)?[0]),
    };
    let fs = auto_features_on(
        cm,
        base.conditioned_graph(),
        cm_source,
        &opts.feature_options,
    )?;
    let comp = cm.component_ids();
    let largest = largest_component(cm);
    let points: Vec<[f64; 3]> = fs
        .all()
        .into_iter()
        .filter(|v| !base.pieces[comp[v.idx()] as usize])
        .map(|v| cm.position(v))
        .collect();
    let mut vs = snap_points(mesh, &points, 1.0)?;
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
    let src = match user_source {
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
    Ok(user_features(mesh, &vs, src)?)
}

/// The field stage: the harmonic field pinned at the feature points, with
/// the factored problem of the same constrained vertices when there is one
/// (the same feature points with another one as the source change the
/// values, not the matrix).
fn field_stage(
    base: &Base,
    opts: &RigOptions,
    features: &FeatureSet,
    distance: Option<&[f64]>,
    solvers: &mut Solvers,
) -> Result<ScalarField, RigError> {
    let mesh = base.mesh();
    let constraints = match (opts.boundary_values, distance) {
        (BoundaryValues::Distance, Some(d)) => features.constraints_from(mesh, Some(d))?,
        (BoundaryValues::Distance, None) => {
            features.constraints_on(mesh, Some(base.graph()), opts.boundary_values)?
        }
        (BoundaryValues::Ones, _) => features.constraints_from(mesh, None)?,
    };
    let mut key: Vec<u32> = constraints.iter().map(|c| c.0.0).collect();
    key.sort_unstable();
    let value_of: HashMap<VertexId, f64> = constraints.iter().copied().collect();
    let values_for =
        |order: &[VertexId]| -> Vec<f64> { order.iter().map(|v| value_of[v]).collect() };
    let kind = opts.harmonic.laplacian;
    if !solvers.factored.iter().any(|(k, _)| *k == key) {
        // A set close to a factored one: solved through its factor, unless
        // the update fails (singular small system, residual above rounding).
        let found = solvers.updated.iter().find(|(k, _)| *k == key);
        let updated = match (found, solvers.nearest(&key).cloned()) {
            (Some((_, u)), _) => Some(Arc::clone(u)),
            (None, Some(near)) => {
                let l = solvers.laplacian(mesh, kind);
                let vs: Vec<VertexId> = constraints.iter().map(|c| c.0).collect();
                UpdatedSolver::new(&near, mesh, &l, &vs)?.map(|u| {
                    let u = Arc::new(u);
                    solvers.updated.push((key.clone(), Arc::clone(&u)));
                    u
                })
            }
            (None, None) => None,
        };
        if let Some(u) = updated {
            let l = solvers.laplacian(mesh, kind);
            if let Ok(f) = u.solve(mesh, &l, &values_for(u.constrained())) {
                return Ok(f);
            }
            solvers.updated.retain(|(k, _)| *k != key);
        }
    }
    let found = solvers.factored.iter().find(|(k, _)| *k == key);
    let solver = match found {
        Some((_, s)) => Arc::clone(s),
        None => {
            let l = solvers.laplacian(mesh, kind);
            let vs: Vec<VertexId> = constraints.iter().map(|c| c.0).collect();
            let s = Arc::new(HarmonicSolver::new(mesh, &l, &vs)?);
            solvers.factored.push((key, Arc::clone(&s)));
            s
        }
    };
    // Values in the solver's order (a reused one may list the vertices in
    // another order; the solution does not depend on it).
    Ok(solver.solve(&values_for(solver.constrained()))?)
}
