//! The entry point of the embedding, [`embed_skeleton`], with its options,
//! input and result: a short list of steps, each in its own module (see
//! [the module table](super)).

use super::symmetry::{Symmetry, SymmetryOptions, detect_symmetry_from_best_leaf};
use super::{axis, inside, joints, order, subdivide, tree};
use crate::simplify::{Graph, Simplified};
use crate::skeleton::{Skeleton, SkeletonError};

pub use super::inside::pull_skeleton_inside;

/// How to add joints along the arcs.
#[derive(Clone, Debug, PartialEq, Default)]
#[non_exhaustive]
pub enum Subdivide {
    /// No extra joint.
    #[default]
    None,
    /// Split every arc into pieces of normalized weight at most gamma.
    Gamma(f64),
    /// Add joints to the heaviest arcs until the skeleton has this many.
    Joints(usize),
    /// Split these simplified arcs in two (user choice).
    Arcs(Vec<usize>),
    /// Joints where the chain of contour centroids bends most (seed
    /// figure 4.13), then bisect each bone until it lies inside the mesh
    /// (with [`EmbedInput::inside`]), three rounds at most.
    Auto,
    /// [`Subdivide::Auto`] on the skeletons no template applies to, none
    /// on the others: the rig ([`crate::rig::rig`]) embeds again with `Auto`
    /// once the class is known to be other (a template's anatomy places a
    /// biped's or a quadruped's joints the same way in every pose; a
    /// spider's legs, a coiled snake and a bat's wings have nothing but
    /// their bends). [`embed_skeleton`] alone reads it as none.
    Untemplated,
}

/// How to choose the root joint.
#[derive(Clone, Debug, PartialEq, Default)]
#[non_exhaustive]
pub enum RootChoice {
    /// The joint on the symmetry axis nearest the centre of mass (any joint
    /// when there is no axis).
    #[default]
    Auto,
    /// The joint nearest this point.
    Near([f64; 3]),
}

/// Options of [`embed_skeleton`].
#[derive(Clone, Debug, PartialEq)]
pub struct EmbedOptions {
    /// Extremum offset into its arc, as a fraction of the arc's value span.
    /// Default: 0.05.
    pub sigma: f64,
    /// Saddle-neighbour offset, as a fraction of the arc's value span.
    /// Default: 0.02.
    pub epsilon: f64,
    /// Symmetry detection. Default: [`SymmetryOptions::default`].
    pub symmetry: SymmetryOptions,
    /// Merge the axis nodes as seed 4.2 does. Default: true.
    pub merge_axis: bool,
    /// Extra joints. Default: [`Subdivide::None`].
    pub subdivide: Subdivide,
    /// Root joint. Default: [`RootChoice::Auto`].
    pub root: RootChoice,
    /// Move a joint that lies outside the mesh along one of its bones
    /// until it is inside (needs [`EmbedInput::inside`]). Default:
    /// true.
    pub pull_inside: bool,
}

impl Default for EmbedOptions {
    fn default() -> Self {
        EmbedOptions {
            sigma: 0.05,
            epsilon: 0.02,
            symmetry: SymmetryOptions::default(),
            merge_axis: true,
            subdivide: Subdivide::None,
            root: RootChoice::Auto,
            pull_inside: true,
        }
    }
}

/// What [`embed_skeleton`] needs.
pub struct EmbedInput<'a> {
    /// The original contour graph.
    pub graph: &'a Graph,
    /// Its simplification.
    pub simplified: &'a Simplified,
    /// The original node of the source (where the symmetry walk starts).
    pub source: usize,
    /// Centroid of the contour of an original arc at a level (strictly
    /// inside the arc's value range); `None` when there is none.
    pub centroid: &'a dyn Fn(usize, f64) -> Option<[f64; 3]>,
    /// Position of the vertex of an original node.
    pub node_position: &'a dyn Fn(usize) -> [f64; 3],
    /// Inside test for automatic subdivision (winding number > 0.5).
    pub inside: Option<&'a dyn Fn([f64; 3]) -> bool>,
    /// Centre of mass of the shape (for the default root).
    pub center_of_mass: [f64; 3],
}

/// Why the embedding failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EmbedError {
    /// The simplified graph has no node.
    #[error("the graph is empty: nothing to embed")]
    Empty,
    /// The source node did not survive simplification.
    #[error("the source node {0} is not in the simplified graph; lower alpha")]
    SourceRemoved(usize),
    /// The joints do not form a valid skeleton (a bug).
    #[error("internal error while building the skeleton: {0}; this is a bug, please report it")]
    Internal(#[from] SkeletonError),
}

/// The embedded skeleton.
#[derive(Clone, Debug, PartialEq)]
pub struct Embedded {
    /// The skeleton.
    pub skeleton: Skeleton,
    /// The symmetry of the simplified graph (simplified node and arc ids).
    pub symmetry: Symmetry,
    /// Per joint, the simplified node it stands for, if any.
    pub joint_node: Vec<Option<usize>>,
    /// Per joint, the simplified arc it lies on, if any.
    pub joint_arc: Vec<Option<usize>>,
    /// Joints left out because they belong to another component.
    pub dropped_joints: usize,
    /// Joints moved along a bone to get inside the mesh
    /// ([`EmbedOptions::pull_inside`]).
    pub pulled_inside: usize,
}

/// What every step reads: the graphs, the contour query and the degrees
/// of the simplified nodes.
pub(super) struct Ctx<'a> {
    /// The original contour graph.
    pub g: &'a Graph,
    /// Its simplification.
    pub s: &'a Simplified,
    /// [`EmbedInput::centroid`].
    centroid: &'a dyn Fn(usize, f64) -> Option<[f64; 3]>,
    /// [`EmbedInput::node_position`].
    pub node_position: &'a dyn Fn(usize) -> [f64; 3],
    /// Number of arcs at each simplified node.
    pub degrees: Vec<usize>,
}

impl<'a> Ctx<'a> {
    fn new(input: &EmbedInput<'a>) -> Self {
        Ctx {
            g: input.graph,
            s: input.simplified,
            centroid: input.centroid,
            node_position: input.node_position,
            degrees: input.simplified.degrees(),
        }
    }

    /// Levels of a simplified arc: the value span of its chain.
    pub fn span(&self, arc: usize) -> (f64, f64) {
        let (g, c) = (self.g, &self.s.arcs[arc].chain);
        let lo = g.values()[g.arcs()[c[0]].0];
        let hi = g.values()[g.arcs()[*c.last().expect("non-empty chain")].1];
        (lo, hi)
    }

    /// The contour centroid of simplified arc `arc` at `level` (on the
    /// original arc of its chain that holds the level), `fallback` when the
    /// query has none.
    pub fn at(&self, arc: usize, level: f64, fallback: [f64; 3]) -> [f64; 3] {
        let o = chain_arc(self.g, &self.s.arcs[arc].chain, level);
        (self.centroid)(o, level).unwrap_or(fallback)
    }
}

/// The original arc of a chain whose range holds `level`, or the closest.
fn chain_arc(g: &Graph, chain: &[usize], level: f64) -> usize {
    for &o in chain {
        let (a, b) = g.arcs()[o];
        if g.values()[a] <= level && level <= g.values()[b] {
            return o;
        }
    }
    chain[0]
}

/// Builds the skeleton from a simplified graph.
///
/// # Errors
/// [`EmbedError`] when the graph is empty or the source was simplified away.
pub fn embed_skeleton(input: &EmbedInput<'_>, opts: &EmbedOptions) -> Result<Embedded, EmbedError> {
    let source = simplified_source(input)?;
    let ctx = Ctx::new(input);
    let order = order::arc_order(ctx.s, &|arc| {
        let (lo, hi) = ctx.span(arc);
        ctx.at(arc, 0.5 * (lo + hi), [0.0; 3])
    });
    let symmetry = symmetry_in_order(&ctx, &order, source, &opts.symmetry);
    let mut layout = joints::place_node_joints(&ctx, &order, opts);
    if opts.merge_axis {
        axis::merge_axis(&ctx, &symmetry, &mut layout);
    }
    let fractions = subdivide::fractions(&ctx, &symmetry, &layout, opts, input.inside);
    let (edges, arc_chain) = subdivide::arc_chains(&ctx, &order, &fractions, &mut layout);
    layout
        .redirect
        .extend(layout.redirect.len()..layout.joints.len());
    tree::merge_short_bones(&mut layout, &edges);
    // The skeleton is its largest connected part: the root is chosen among
    // its joints, never on a floating piece (a source snapped onto a small
    // component of a proxy must not leave the body out).
    let adj = tree::adjacency(&layout, &edges);
    let connected = tree::largest_part(&layout, &adj);
    let root = tree::choose_root(
        &layout,
        &symmetry,
        &opts.root,
        input.center_of_mass,
        &connected,
    )?;
    let bfs = tree::breadth_first(root, &adj);
    let mut out = tree::named_joints(&ctx, &layout, &bfs);
    let twins = tree::twin_pairs(&ctx, &symmetry, &layout, &arc_chain);
    tree::set_twins(&mut out, &twins, &bfs.new_id);
    let pulled_inside = match input.inside {
        Some(test) if opts.pull_inside => inside::pull_inside(&mut out, test),
        _ => 0,
    };
    let alive = layout.joints.iter().filter(|j| j.alive).count();
    Ok(Embedded {
        pulled_inside,
        skeleton: Skeleton::new(out)?,
        symmetry,
        joint_node: bfs.order.iter().map(|&j| layout.joints[j].node).collect(),
        joint_arc: bfs.order.iter().map(|&j| layout.joints[j].arc).collect(),
        dropped_joints: alive - bfs.order.len(),
    })
}

/// The simplified node of [`EmbedInput::source`].
fn simplified_source(input: &EmbedInput<'_>) -> Result<usize, EmbedError> {
    let s = input.simplified;
    if s.nodes.is_empty() {
        return Err(EmbedError::Empty);
    }
    s.node_of
        .get(input.source)
        .copied()
        .flatten()
        .ok_or(EmbedError::SourceRemoved(input.source))
}

/// The symmetry of the simplified graph walked with its arcs in `order`
/// (the walk takes parallel arcs in the order it sees them), reported in
/// the graph's own arc ids.
fn symmetry_in_order(
    ctx: &Ctx<'_>,
    order: &[usize],
    source: usize,
    opts: &SymmetryOptions,
) -> Symmetry {
    let s = ctx.s;
    let pairs: Vec<(usize, usize)> = order
        .iter()
        .map(|&a| (s.arcs[a].from, s.arcs[a].to))
        .collect();
    let weights: Vec<f64> = order.iter().map(|&a| s.arcs[a].weight).collect();
    let found = detect_symmetry_from_best_leaf(s.nodes.len(), &pairs, &weights, source, opts);
    order::relabel_arcs(found, order)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::embed::testutil::input;
    use crate::mesh::vec3;
    use crate::simplify::simplify_ab;
    use crate::skeleton::JointId;

    /// A synthetic "star" creature in the plane: head at the origin (value
    /// 0), a body saddle at (1, 0, 0) (value 1) where two legs split towards
    /// (2, +-1, 0) (value 2). Contours are points on the straight segments.
    struct Star {
        graph: Graph,
        ends: Vec<([f64; 3], [f64; 3])>,
        pos: Vec<[f64; 3]>,
    }

    fn star() -> Star {
        let pos = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [2.0, 1.0, 0.0],
            [2.0, -1.0, 0.0],
        ];
        let graph = Graph::new(vec![0.0, 1.0, 2.0, 2.0], vec![(0, 1), (1, 2), (1, 3)]).unwrap();
        let ends = graph
            .arcs()
            .iter()
            .map(|&(a, b)| (pos[a], pos[b]))
            .collect();
        Star { graph, ends, pos }
    }

    fn run(st: &Star, opts: &EmbedOptions) -> Embedded {
        run_with(st, opts, None)
    }

    fn run_with(
        st: &Star,
        opts: &EmbedOptions,
        inside: Option<&dyn Fn([f64; 3]) -> bool>,
    ) -> Embedded {
        let s = simplify_ab(&st.graph, 0.0, 0.0);
        let centroid = |arc: usize, level: f64| {
            let (a, b) = st.ends[arc];
            let (va, vb) = st.graph.arcs()[arc];
            let (fa, fb) = (st.graph.values()[va], st.graph.values()[vb]);
            Some(vec3::lerp(a, b, (level - fa) / (fb - fa)))
        };
        let node_position = |n: usize| st.pos[n];
        let input = input(
            &st.graph,
            &s,
            &centroid,
            &node_position,
            inside,
            [1.0, 0.0, 0.0],
        );
        embed_skeleton(&input, opts).unwrap()
    }

    #[test]
    fn star_joints_sit_on_the_segments_and_legs_are_twins() {
        let st = star();
        let e = run(&st, &EmbedOptions::default());
        let sk = &e.skeleton;
        // Tips: head at 5 % of the first arc, legs at 95 % of theirs.
        let tips: Vec<[f64; 3]> = sk
            .joints()
            .iter()
            .filter(|j| j.name.starts_with("tip"))
            .map(|j| j.position)
            .collect();
        assert_eq!(tips.len(), 3);
        assert!(tips.iter().any(|p| vec3::dist(*p, [0.05, 0.0, 0.0]) < 1e-9));
        assert!(
            tips.iter()
                .any(|p| vec3::dist(*p, [1.95, 0.95, 0.0]) < 1e-9)
        );
        // Symmetry: the two legs are twins, the axis is head -> saddle.
        assert_eq!(e.symmetry.twin_nodes.len(), 1);
        let twins: Vec<_> = sk.joints().iter().filter(|j| j.twin.is_some()).collect();
        assert!(twins.len() >= 2);
        for (i, j) in sk.joints().iter().enumerate() {
            if let Some(t) = j.twin {
                assert_eq!(sk.joint(t).twin, Some(JointId(i as u32)));
                // Mirror images across y = 0.
                let p = sk.joint(t).position;
                assert!((p[0] - j.position[0]).abs() < 1e-9 && (p[1] + j.position[1]).abs() < 1e-9);
            }
        }
        // Axis merging: the saddle merged into an axis neighbour: 3 tips +
        // 1 fork (merged) + 2 leg roots = 6 joints.
        assert_eq!(sk.len(), 6);
        assert_eq!(e.dropped_joints, 0);
    }

    #[test]
    fn subdivision_adds_joints_and_keeps_twins_equal() {
        let st = star();
        let base = run(&st, &EmbedOptions::default()).skeleton.len();
        let g = run(
            &st,
            &EmbedOptions {
                subdivide: Subdivide::Gamma(0.2),
                ..EmbedOptions::default()
            },
        );
        assert!(g.skeleton.len() > base);
        let n = run(
            &st,
            &EmbedOptions {
                subdivide: Subdivide::Joints(12),
                ..EmbedOptions::default()
            },
        );
        // Twin arcs get equal counts, so the target may be passed by one.
        assert!(
            (12..=13).contains(&n.skeleton.len()),
            "{}",
            n.skeleton.len()
        );
        // Every joint lies on one of the three segments.
        for j in n.skeleton.joints() {
            let p = j.position;
            let on_axis = p[1].abs() < 1e-9 && (0.0..=1.0 + 1e-9).contains(&p[0]);
            let on_leg = (p[0] >= 1.0 - 1e-9) && ((p[1].abs() - (p[0] - 1.0)).abs() < 1e-9);
            assert!(on_axis || on_leg, "{p:?}");
        }
    }

    #[test]
    fn joints_outside_are_pulled_along_a_bone() {
        // "Inside" is the slab x <= 1.9: the leg tips at x = 1.95 are out.
        let st = star();
        let inside = |p: [f64; 3]| p[0] <= 1.9;
        let e = run_with(&st, &EmbedOptions::default(), Some(&inside));
        assert_eq!(e.pulled_inside, 2);
        for (i, j) in e.skeleton.joints().iter().enumerate() {
            assert!(inside(j.position), "joint {i} at {:?}", j.position);
            // Still on its bone: the leg segments y = +-(x - 1).
            if j.position[0] > 1.0 {
                assert!((j.position[1].abs() - (j.position[0] - 1.0)).abs() < 1e-9);
            }
        }
        // Switched off, the tips stay where the contours put them.
        let off = EmbedOptions {
            pull_inside: false,
            ..EmbedOptions::default()
        };
        let e = run_with(&st, &off, Some(&inside));
        assert_eq!(e.pulled_inside, 0);
        assert!(e.skeleton.joints().iter().any(|j| !inside(j.position)));
    }

    #[test]
    fn root_is_on_the_axis_near_the_centre() {
        let st = star();
        let e = run(&st, &EmbedOptions::default());
        let root = &e.skeleton.joints()[0];
        assert!(root.parent.is_none());
        assert!(root.position[1].abs() < 1e-9);
        let e = run(
            &st,
            &EmbedOptions {
                root: RootChoice::Near([2.0, 1.0, 0.0]),
                ..EmbedOptions::default()
            },
        );
        assert!(vec3::dist(e.skeleton.joints()[0].position, [1.95, 0.95, 0.0]) < 1e-9);
    }

    /// A ring: source 0 (value 0), split 1 at (1, 0, 0), two sides bowing
    /// to y = +-1 (the sides of a hole), join 2 at (2, 0, 0), tip 3 at
    /// (3, 0, 0); `plus_first` lists the y = +1 side first. Contours are
    /// points on the polylines.
    fn ring(plus_first: bool, opts: &EmbedOptions) -> Embedded {
        let pos = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [3.0, 0.0, 0.0],
        ];
        let sides = if plus_first { [1.0, -1.0] } else { [-1.0, 1.0] };
        let graph = Graph::new(
            vec![0.0, 1.0, 2.0, 3.0],
            vec![(0, 1), (1, 2), (1, 2), (2, 3)],
        )
        .unwrap();
        let bow = [0.0, sides[0], sides[1], 0.0];
        let s = simplify_ab(&graph, 0.0, 0.0);
        assert_eq!(s.arcs.len(), 4, "the loop is kept");
        let centroid = |arc: usize, level: f64| {
            let (a, b) = graph.arcs()[arc];
            let t = (level - graph.values()[a]) / (graph.values()[b] - graph.values()[a]);
            let mid = vec3::add(vec3::lerp(pos[a], pos[b], 0.5), [0.0, bow[arc], 0.0]);
            Some(if t < 0.5 {
                vec3::lerp(pos[a], mid, 2.0 * t)
            } else {
                vec3::lerp(mid, pos[b], 2.0 * t - 1.0)
            })
        };
        let node_position = |n: usize| pos[n];
        let input = input(&graph, &s, &centroid, &node_position, None, [1.5, 0.0, 0.0]);
        embed_skeleton(&input, opts).unwrap()
    }

    /// Metamorphic: the two sides of a hole listed in either order (the
    /// mesh's vertex order decides it) give the same skeleton: the fork
    /// merged on the axis and the side the tree cuts follow the geometry.
    #[test]
    fn the_sides_of_a_hole_in_either_order_give_the_same_skeleton() {
        for opts in [
            EmbedOptions::default(),
            EmbedOptions {
                merge_axis: false,
                ..EmbedOptions::default()
            },
        ] {
            let (a, b) = (ring(true, &opts), ring(false, &opts));
            let key = |e: &Embedded| {
                let mut v: Vec<([i64; 3], usize)> = e
                    .skeleton
                    .branching()
                    .iter()
                    .map(|(p, c)| (p.map(|x| (x * 1e9).round() as i64), *c))
                    .collect();
                v.sort_unstable();
                v
            };
            assert_eq!(a.skeleton.len(), b.skeleton.len());
            assert_eq!(key(&a), key(&b));
            // The loop is cut: the bone left out leaves a leaf or two off
            // the axis, all on one side.
            let cut: Vec<f64> = a
                .skeleton
                .branching()
                .iter()
                .filter(|(p, c)| *c == 0 && p[1].abs() > 1e-6)
                .map(|(p, _)| p[1].signum())
                .collect();
            assert!(!cut.is_empty(), "{:?}", a.skeleton.branching());
            assert!(cut.iter().all(|&y| y == cut[0]));
        }
    }
}
