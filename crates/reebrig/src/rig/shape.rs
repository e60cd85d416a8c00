//! The simplify and embed stages of one pass, and the geometry the
//! morphology stage asks of them.
//!
//! From a [`Front`] (field and Reeb graph of one source): the simplified
//! graph (seed chapter 3; automatic alpha keeps the branch of every feature
//! point), the embedded skeleton (seed chapter 4), and the tips of the
//! simplified graph the head decision reads ([`super::head`]).

use super::base::Base;
use super::front::Front;
use super::prune;
use super::tips::{TIP_REACH_CELLS, move_tips_to_asset};
use super::{RigError, RigOptions, Stage, Timer};
use crate::embed::{EmbedInput, Embedded, embed_skeleton};
use crate::field::ScalarField;
use crate::mesh::{ManifoldMesh, vec3};
use crate::morphology::MorphologyInput;
use crate::reeb::{ArcId, ReebGraph, contour};
use crate::simplify::{Simplified, simplify_with};

/// The simplified graph and the embedded skeleton of one pass.
#[derive(Clone, Debug)]
pub(crate) struct Shape {
    /// The simplified graph.
    pub simplified: Simplified,
    /// The simplified node of the source.
    pub source_simple: usize,
    /// The embedded skeleton (before the template).
    pub embedded: Embedded,
    /// Volume centroid of the main component.
    pub com: [f64; 3],
    /// The tips (degree-1 nodes) of the simplified graph, in node order.
    pub tips: Vec<usize>,
    /// The position of each tip's first member vertex.
    pub tip_positions: Vec<[f64; 3]>,
    /// Warnings of the embedding.
    pub warnings: Vec<String>,
    /// Seconds of the simplify and embed stages.
    pub timings: Vec<(Stage, f64)>,
}

/// The position of a Reeb graph node's vertex.
fn node_position(base: &Base, front: &Front, n: usize) -> [f64; 3] {
    base.mesh().position(front.graph.nodes[n].vertex)
}

/// The Reeb graph node of the front's source (the first node otherwise).
fn source_node(front: &Front) -> usize {
    front
        .graph
        .nodes
        .iter()
        .position(|n| n.vertex == front.source)
        .unwrap_or(0)
}

/// Runs simplify and embed on one front.
///
/// # Errors
/// [`RigError::Embed`].
pub(crate) fn build_shape(
    base: &Base,
    front: &Front,
    opts: &RigOptions,
    progress: &mut dyn FnMut(Stage),
) -> Result<Shape, RigError> {
    let mut timer = Timer::new();
    progress(Stage::Simplify);
    let source_node = source_node(front);
    let simplified = simplify_stage(base.mesh(), front, source_node, opts);
    timer.lap(Stage::Simplify);

    progress(Stage::Embed);
    let com = center_of_mass(base.mesh(), front.main_component);
    let (embedded, warnings) = embed_stage(base, front, &simplified, source_node, com, opts)?;
    let source_simple = simplified.node_of[source_node].unwrap_or(0);
    let degrees = simplified.degrees();
    let tips: Vec<usize> = (0..simplified.nodes.len())
        .filter(|&n| degrees[n] == 1)
        .collect();
    let tip_positions = tips
        .iter()
        .map(|&n| node_position(base, front, simplified.nodes[n].members[0]))
        .collect();
    timer.lap(Stage::Embed);

    Ok(Shape {
        simplified,
        source_simple,
        embedded,
        com,
        tips,
        tip_positions,
        warnings,
        timings: timer.into_timings(),
    })
}

/// `shape`'s skeleton embedded again with `opts` on its simplified graph
/// (kept as it is): the rig's second embedding of a skeleton no template
/// applies to ([`crate::embed::Subdivide::Untemplated`]). Returns the
/// embedded skeleton and the embedding's seconds.
///
/// # Errors
/// [`RigError::Embed`].
pub(crate) fn embed_again(
    base: &Base,
    front: &Front,
    shape: &Shape,
    opts: &RigOptions,
) -> Result<(Embedded, f64), RigError> {
    let t = std::time::Instant::now();
    let source_node = source_node(front);
    let (embedded, _) = embed_stage(base, front, &shape.simplified, source_node, shape.com, opts)?;
    Ok((embedded, t.elapsed().as_secs_f64()))
}

/// The simplify stage. Automatic alpha with a harmonic field keeps the
/// branch of every feature point (the limbs asked for) and removes every
/// other extremum (seed 3.3.1: "on pourrait ne garder que les arêtes
/// correspondant aux extrema choisis"); spatial beta measures a chain by
/// [`spatial_shortness`]. With automatic alpha, the tip branches that are
/// accessories ([`super::prune`]) lose their feature point and are
/// simplified away.
fn simplify_stage(
    mesh: &ManifoldMesh,
    front: &Front,
    source_node: usize,
    opts: &RigOptions,
) -> Simplified {
    let graph = &front.graph;
    let mut sopts = opts.simplify.clone();
    let auto = sopts.alpha.is_none();
    if auto {
        sopts.alpha = Some(1.0);
        sopts.keep = graph
            .nodes
            .iter()
            .enumerate()
            .filter(|(_, n)| front.features.contains(n.vertex))
            .map(|(i, _)| i)
            .collect();
    }
    let shortness = |chain: &[usize]| spatial_shortness(mesh, &front.field, graph, chain);
    let mut simplified = simplify_with(&front.contour_graph, &sopts, Some(&shortness));
    for _ in 0..prune::MAX_ROUNDS {
        if !auto {
            break;
        }
        let drop =
            prune::accessory_tips(mesh, front, &simplified, source_node, opts.accessory_length);
        if drop.is_empty() {
            break;
        }
        sopts.keep.retain(|k| !drop.contains(k));
        simplified = simplify_with(&front.contour_graph, &sopts, Some(&shortness));
    }
    simplified
}

/// The embed stage: joints at contour centroids, pulled inside the mesh as
/// read, tips moved to the asset's on the proxy path
/// ([`move_tips_to_asset`]); with the warnings the user should read.
fn embed_stage(
    base: &Base,
    front: &Front,
    simplified: &Simplified,
    source_node: usize,
    com: [f64; 3],
    opts: &RigOptions,
) -> Result<(Embedded, Vec<String>), RigError> {
    let mesh = base.mesh();
    let graph = &front.graph;
    let centroid = |arc: usize, level: f64| -> Option<[f64; 3]> {
        contour(mesh, &front.field, graph, ArcId(arc as u32), level)
            .ok()
            .filter(|c| c.length > 0.0)
            .map(|c| c.centroid)
    };
    let node_position = |n: usize| node_position(base, front, n);
    let inside = |p: [f64; 3]| base.inside(p);
    let input = EmbedInput {
        graph: &front.contour_graph,
        simplified,
        source: source_node,
        centroid: &centroid,
        node_position: &node_position,
        inside: Some(&inside),
        center_of_mass: com,
    };
    let mut embedded = embed_skeleton(&input, &opts.embed)?;
    if !front.tip_origin.is_empty() {
        let reach = TIP_REACH_CELLS * base.proxy.as_ref().map_or(0.0, |p| p.cell);
        move_tips_to_asset(
            &mut embedded,
            simplified,
            graph,
            mesh,
            &front.tip_origin,
            reach,
            &inside,
        );
    }
    let mut warnings = Vec::new();
    if base.proxy.is_some() && embedded.pulled_inside > 0 {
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
    Ok((embedded, warnings))
}

/// Calls `f` with the morphology stage's view of one pass: its graphs, its
/// skeleton, contours of its field and rays cast at the mesh.
pub(crate) fn with_morphology_input<R>(
    base: &Base,
    front: &Front,
    shape: &Shape,
    opts: &RigOptions,
    f: impl FnOnce(&MorphologyInput<'_>) -> R,
) -> R {
    let mesh = base.mesh();
    let contour_at = |arc: usize, level: f64| {
        contour(mesh, &front.field, &front.graph, ArcId(arc as u32), level)
            .ok()
            .filter(|c| c.length > 0.0)
            .map(|c| (c.centroid, c.length))
    };
    let node_position = |n: usize| node_position(base, front, n);
    let cast = |o: [f64; 3], d: [f64; 3]| {
        crate::morphology::first_hit(mesh.positions(), mesh.faces(), o, d)
    };
    f(&MorphologyInput {
        graph: &front.contour_graph,
        simplified: &shape.simplified,
        embedded: &shape.embedded,
        source: shape.source_simple,
        contour: &contour_at,
        node_position: &node_position,
        cast: &cast,
        symmetry: &opts.embed.symmetry,
    })
}

/// The spatial shortness of a saddle-saddle chain of Reeb arcs (for
/// [`crate::simplify::SimplifyOptions::spatial_beta`]): the length of the
/// curve of its contour centroids, sampled at [`SHORTNESS_LEVELS`] of its
/// value span, over the mean radius of those contours (each contour's
/// length over 2 pi, the radius of a round section of that perimeter).
/// `None` when a contour is missing.
fn spatial_shortness(
    mesh: &ManifoldMesh,
    field: &ScalarField,
    graph: &ReebGraph,
    chain: &[usize],
) -> Option<f64> {
    let mut points = Vec::with_capacity(SHORTNESS_LEVELS.len());
    let mut radius = 0.0;
    for t in SHORTNESS_LEVELS {
        let (centroid, r) = chain_contour(mesh, field, graph, chain, t)?;
        points.push(centroid);
        radius += r;
    }
    radius /= SHORTNESS_LEVELS.len() as f64;
    let length: f64 = points.windows(2).map(|w| vec3::dist(w[0], w[1])).sum();
    (radius > 0.0).then(|| length / radius)
}

/// The contour of a chain of Reeb arcs (from its lower to its upper end)
/// at fraction `t` of its value span, on the arc of the chain that holds
/// that level: its centroid and its radius (length over 2 pi, the radius
/// of a round section of that perimeter). `None` when the chain is empty
/// or flat, or the contour is missing.
pub(super) fn chain_contour(
    mesh: &ManifoldMesh,
    field: &ScalarField,
    graph: &ReebGraph,
    chain: &[usize],
    t: f64,
) -> Option<([f64; 3], f64)> {
    let (first, last) = (*chain.first()?, *chain.last()?);
    let lo = graph.node(graph.arcs[first].from).value;
    let hi = graph.node(graph.arcs[last].to).value;
    if hi <= lo {
        return None;
    }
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
    Some((c.centroid, c.length / (2.0 * std::f64::consts::PI)))
}

/// Where a saddle-saddle chain is sampled for [`spatial_shortness`], as
/// fractions of its value span: its two ends (just inside, as the
/// embedding's saddle neighbours at epsilon 0.02) and three levels between.
const SHORTNESS_LEVELS: [f64; 5] = [0.02, 0.25, 0.5, 0.75, 0.98];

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
