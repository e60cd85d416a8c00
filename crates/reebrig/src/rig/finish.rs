//! The stages after the head is known: morphology (class, template) and
//! skin weights, of the pass the rig keeps.

use super::base::Base;
use super::front::Front;
use super::shape::{Shape, with_morphology_input};
use super::transfer::{Sparse, root_joint, weights_as_read};
use super::{RigError, RigOptions, WeightMethod};
use crate::embed::Embedded;
use crate::io::rignet::SkeletonRig;
use crate::mesh::RawMesh;
use crate::morphology::{HeadChoice, HeadReport, Morphology, Templated};
use crate::proxy::Pieces;
use crate::reeb::Place;
use crate::skeleton::{JointId, Skeleton};
use crate::skin::add_weight;
use crate::skin::bind::{MeshCache, SkinOptions, bind_cached};
use crate::skin::heat::{HeatWeightOptions, heat_weights};
use crate::skin::sweep::{Located, SweepSkinInput, SweepSkinOptions, sweep_weights};
use std::sync::Mutex;

/// The morphology stage from a known head: the class, the template, and
/// the template's own joints (a clavicle, a knee, the pelvis) pulled
/// inside the mesh as read by the embedding's rule, before the rebind
/// reads their positions. `given` says the head came from an earlier pass
/// (it is this pass's source). Pushes the user's warnings to `warnings`.
///
/// # Errors
/// [`RigError::Morphology`] and [`RigError::Embed`] (bugs).
pub(crate) fn morphology_stage(
    base: &Base,
    front: &Front,
    shape: &Shape,
    head: HeadReport,
    given: bool,
    opts: &RigOptions,
    warnings: &mut Vec<String>,
) -> Result<(Morphology, Option<Templated>), RigError> {
    let mut mopts = opts.morphology.clone();
    if given {
        mopts.head = HeadChoice::Source;
    }
    let (morphology, mut templated) = with_morphology_input(base, front, shape, opts, |input| {
        crate::morphology::morphology(input, head, &mopts)
    })?;
    if let Some(t) = templated.as_mut().filter(|_| opts.embed.pull_inside) {
        let inside = |p: [f64; 3]| base.inside(p);
        let (sk, moved) = crate::embed::pull_skeleton_inside(&t.embedded.skeleton, &inside)?;
        t.embedded.skeleton = sk;
        if base.proxy.is_some() && moved > 0 {
            warnings.push(format!(
                "{moved} template joint(s) outside the mesh as read were moved to just inside it"
            ));
        }
    }
    Ok((morphology, templated))
}

/// The skin stage, one weight list per vertex as read, and a warning when
/// bone heat could not be used. [`WeightMethod::BoneHeat`]: the weights of
/// `reebrig skin` ([`bind`]) for the final skeleton on the mesh as read
/// (if they cannot be computed, the sweep-seeded heat below, with the
/// warning). The others: the sweep's binding (seed 6.1) on the mesh the
/// skeleton was built on, moved onto the template's joints, vertices of
/// other components on their nearest joint, then heat diffusion when asked;
/// returned for the mesh as read ([`weights_as_read`]). `embedded` is the
/// final skeleton (the template's when one applied).
///
/// # Errors
/// [`RigError::Skin`] (a bug).
pub(crate) fn skin_stage(
    raw: &RawMesh,
    base: &Base,
    front: &Front,
    shape: &Shape,
    templated: Option<&Templated>,
    embedded: &Embedded,
    opts: &RigOptions,
) -> Result<(Sparse, Option<String>), RigError> {
    let mut method = opts.weights;
    let mut warning = None;
    if method == WeightMethod::BoneHeat {
        match bone_heat_stage(raw, &embedded.skeleton, &base.skin_cache) {
            Ok(mut w) => {
                hold_rig_pieces(base, &mut w, opts.pieces, &embedded.skeleton);
                return Ok((w, None));
            }
            Err(e) => {
                method = WeightMethod::Heat;
                warning = Some(format!(
                    "bone heat failed ({e}): heat seeded by the sweep used instead"
                ));
            }
        }
    }
    let mesh = base.mesh();
    let located: Vec<Located> = front
        .graph
        .vertex_arc
        .iter()
        .map(|p| match *p {
            Place::Node(n) => Located::Node(n.idx()),
            Place::Arc(a) => Located::Arc(a.idx()),
        })
        .collect();
    let sweep_opts = SweepSkinOptions {
        smooth: method == WeightMethod::Blend,
        ..opts.skin.clone()
    };
    let mut weights = sweep_weights(
        &SweepSkinInput {
            graph: &front.contour_graph,
            simplified: &shape.simplified,
            embedded: &shape.embedded,
            located: &located,
            values: front.field.values(),
            positions: mesh.positions(),
        },
        &sweep_opts,
    );
    // The sweep binds to the generic joints; the template's rebind moves
    // each vertex onto the new joints of its bone.
    if let Some(t) = templated {
        t.rebind(&mut weights, mesh.positions());
    }
    // Vertices of components without a skeleton: the nearest joint.
    let sk = &embedded.skeleton;
    let comp = mesh.component_ids();
    for (v, w) in weights.iter_mut().enumerate() {
        if comp[v] as usize != front.main_component {
            *w = vec![(sk.nearest_joint(mesh.positions()[v]), 1.0)];
        }
    }
    if method == WeightMethod::Heat {
        let seed: Vec<JointId> = weights
            .iter()
            .map(|w| {
                w.iter()
                    .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))
                    .map(|x| x.0)
                    .unwrap_or(JointId(0))
            })
            .collect();
        weights = heat_weights(mesh, sk, &seed, &HeatWeightOptions::default())
            .map_err(|e| RigError::Skin(e.to_string()))?;
    }
    Ok((
        weights_as_read(raw, base, &weights, opts.pieces, sk),
        warning,
    ))
}

/// [`bind`] with its defaults for the skeleton `sk` on the mesh as read,
/// what depends on the mesh alone kept in `cache`: rows in `sk`'s joints.
fn bone_heat_stage(
    raw: &RawMesh,
    sk: &Skeleton,
    cache: &Mutex<MeshCache>,
) -> Result<Sparse, String> {
    let rig = SkeletonRig::from_skeleton(sk, None).map_err(|e| e.to_string())?;
    // A poisoned cache (a panic in an earlier bind) starts afresh.
    let mut cache = cache.lock().unwrap_or_else(|e| {
        let mut g = e.into_inner();
        *g = MeshCache::default();
        g
    });
    let opts = SkinOptions::default();
    let bound = bind_cached(&raw.positions, &raw.faces, &rig, &opts, &mut cache)
        .map_err(|e| e.to_string())?;
    // The rig lists the skeleton's joints in its order: rig index = joint id.
    Ok(bound
        .weights
        .into_iter()
        .map(|row| row.into_iter().map(|(j, w)| (JointId(j), w)).collect())
        .collect())
}

/// The rig's own separate pieces ([`Base::pieces`], the proxy path) move
/// rigidly as on the other paths: with [`Pieces::Attach`] every vertex of
/// a piece takes the mean of its bone-heat rows (the 4 largest,
/// renormalized), with [`Pieces::Ignore`] the root.
fn hold_rig_pieces(
    base: &Base,
    weights: &mut [Vec<(JointId, f64)>],
    policy: Pieces,
    sk: &Skeleton,
) {
    let comp = base.conditioned.mesh.component_ids();
    let piece_of = |r: usize| {
        let n = base.raw_map[r];
        (n != u32::MAX)
            .then(|| comp[n as usize] as usize)
            .filter(|&c| base.pieces.get(c).copied().unwrap_or(false))
    };
    let root = root_joint(sk);
    let mut sums: Vec<Vec<(JointId, f64)>> = vec![Vec::new(); base.pieces.len()];
    for (r, row) in weights.iter().enumerate() {
        if let Some(c) = piece_of(r) {
            for &(j, w) in row {
                add_weight(&mut sums[c], j, w);
            }
        }
    }
    for s in &mut sums {
        s.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        s.truncate(4);
        let total: f64 = s.iter().map(|e| e.1).sum();
        s.iter_mut().for_each(|e| e.1 /= total);
        s.sort_by_key(|e| e.0);
    }
    for (r, w) in weights.iter_mut().enumerate() {
        if let Some(c) = piece_of(r) {
            *w = match policy {
                Pieces::Ignore => vec![(root, 1.0)],
                _ => sums[c].clone(),
            };
        }
    }
}
