//! Skin weights from the sweep (seed chapter 6): every vertex is bound to
//! the bone of the arc and level it lies on, then, for smooth weights,
//! blended across each joint along the field.
//!
//! ## Method
//! - Rigid (seed 6.1, figure 6.1): a vertex on an original arc follows its
//!   fate through the simplification ([`Fate`]) to a simplified arc; along
//!   that arc the joints are ordered by level, and the vertex's value `f(v)`
//!   falls between two consecutive joints: the bone between them. The
//!   vertex is bound to the joint at the root side of that bone (in glTF a
//!   vertex follows the joint whose rotation moves the bone). Vertices of
//!   branches removed by alpha, or of contracted arcs, go to the joint of
//!   the node that absorbed them.
//! - Smooth: the rigid binding tears the surface at the joints (seed 6.2).
//!   Within a blend zone of half-width `blend` (a fraction of the bone's
//!   level span) on each side of a joint, the weight moves linearly from the
//!   bone on one side to the bone on the other, reaching 1/2 - 1/2 at the
//!   joint's level, so the weights are continuous in `f` across every joint.
//!   No blending beyond a tip, nor above the root.
//! - Vertices of mesh components without joints follow the nearest joint
//!   rigidly.
//!
//! Weights are returned sparse, per vertex, sorted by joint id; each is
//! >= 0 and they sum to 1.

use crate::embed::Embedded;
use crate::simplify::{Fate, Graph, Simplified};
use crate::skeleton::{JointId, JointOrigin, Skeleton};

/// Where a vertex lies in the original contour graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Located {
    /// On this original arc.
    Arc(usize),
    /// At this original node.
    Node(usize),
}

/// Options of [`sweep_weights`].
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSkinOptions {
    /// Blend across joints (smooth weights); false gives the rigid binding.
    /// Default: true.
    pub smooth: bool,
    /// Half-width of the blend zone on each side of a joint, as a fraction
    /// of the bone's level span, in (0, 0.5]. Default: 0.3.
    pub blend: f64,
}

impl Default for SweepSkinOptions {
    fn default() -> Self {
        SweepSkinOptions {
            smooth: true,
            blend: 0.3,
        }
    }
}

/// What [`sweep_weights`] needs.
pub struct SweepSkinInput<'a> {
    /// The original contour graph.
    pub graph: &'a Graph,
    /// Its simplification.
    pub simplified: &'a Simplified,
    /// The embedded skeleton.
    pub embedded: &'a Embedded,
    /// Per vertex, where it lies in the original graph (#V).
    pub located: &'a [Located],
    /// Per vertex, the field value (#V).
    pub values: &'a [f64],
    /// Per vertex, the position (#V).
    pub positions: &'a [[f64; 3]],
}

/// One bone along an arc: levels of its two ends and the joints there.
#[derive(Clone, Copy, Debug)]
struct Segment {
    /// Level at the root-side joint and at the far joint.
    l_root: f64,
    l_far: f64,
    /// The root-side joint (the vertex's rigid joint) and the far joint.
    root: usize,
    far: usize,
}

/// Where a vertex's weights come from.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Place {
    /// Along this simplified arc, by level.
    Arc(usize),
    /// All on this joint; `None`: on the nearest joint.
    Joint(Option<usize>),
}

/// The skeleton's bones laid along the simplified arcs, for the weights.
struct Bones {
    /// Number of joints.
    nj: usize,
    /// Per joint, its parent.
    parent: Vec<Option<usize>>,
    /// Per joint, whether it has a child.
    has_child: Vec<bool>,
    /// Per simplified node, its joint.
    node_joint: Vec<Option<usize>>,
    /// Per simplified arc, its joints by level: (level, joint).
    chains: Vec<Vec<(f64, usize)>>,
    /// Per simplified arc, the bones between consecutive joints of its chain.
    segments: Vec<Vec<Segment>>,
    /// Per original node, an incident original arc (`usize::MAX`: none).
    node_arc: Vec<usize>,
    /// Number of arcs at each simplified node.
    degree: Vec<usize>,
}

/// Computes per-vertex joint weights.
pub fn sweep_weights(
    input: &SweepSkinInput<'_>,
    opts: &SweepSkinOptions,
) -> Vec<Vec<(JointId, f64)>> {
    let bones = Bones::new(input);
    let sk = &input.embedded.skeleton;
    let h = opts.blend.clamp(1e-6, 0.5);
    (0..input.located.len())
        .map(|v| {
            let w = match bones.place(input, v) {
                Place::Joint(j) => {
                    vec![(bones.reachable_or_nearest(sk, j, input.positions[v]), 1.0)]
                }
                Place::Arc(k) if bones.segments[k].is_empty() => {
                    let j = bones.chains[k].first().map(|c| c.1);
                    vec![(bones.reachable_or_nearest(sk, j, input.positions[v]), 1.0)]
                }
                Place::Arc(k) => bones.arc_weights(k, input.values[v], opts.smooth, h),
            };
            normalized(w)
        })
        .collect()
}

/// Weights without zeros, sorted by joint, scaled to sum to 1.
fn normalized(mut w: Vec<(usize, f64)>) -> Vec<(JointId, f64)> {
    w.retain(|x| x.1 > 0.0);
    w.sort_by_key(|x| x.0);
    let total: f64 = w.iter().map(|x| x.1).sum();
    w.into_iter()
        .map(|(j, x)| (JointId(j as u32), x / total))
        .collect()
}

impl Bones {
    /// The joint tree, the chains of joints along each simplified arc and
    /// their bones, and an incident arc per original node.
    fn new(input: &SweepSkinInput<'_>) -> Self {
        let sk = &input.embedded.skeleton;
        let s = input.simplified;
        let nj = sk.len();
        let parent: Vec<Option<usize>> = sk
            .joints()
            .iter()
            .map(|j| j.parent.map(JointId::idx))
            .collect();
        let mut has_child = vec![false; nj];
        for p in parent.iter().flatten() {
            has_child[*p] = true;
        }
        let mut node_joint = vec![None; s.nodes.len()];
        for (j, n) in input.embedded.joint_node.iter().enumerate() {
            if let Some(n) = n {
                node_joint[*n] = Some(j);
            }
        }
        let chains: Vec<Vec<(f64, usize)>> = (0..s.arcs.len())
            .map(|k| arc_chain(input, &node_joint, k))
            .collect();
        let segments = chains.iter().map(|c| chain_segments(c, &parent)).collect();
        Bones {
            nj,
            parent,
            has_child,
            node_joint,
            chains,
            segments,
            node_arc: node_arcs(input.graph),
            degree: s.degrees(),
        }
    }

    /// Where vertex `v`'s weights come from: the simplified arc its
    /// original arc went to, or the joint of the node that absorbed it. A
    /// tip vertex belongs to its limb's last bone, like the vertices next
    /// to it; a vertex at a vanished node, to an arc at that node.
    fn place(&self, input: &SweepSkinInput<'_>, v: usize) -> Place {
        let s = input.simplified;
        let arc_of = |o: usize| match s.fate[o] {
            Fate::Arc(k) | Fate::AbsorbedByArc(k) => Place::Arc(k),
            Fate::AbsorbedByNode(n) | Fate::Contracted(n) => Place::Joint(self.node_joint[n]),
        };
        match input.located[v] {
            Located::Arc(o) => arc_of(o),
            Located::Node(n) if s.node_of[n].is_some_and(|m| self.degree[m] == 1) => {
                arc_of(self.node_arc[n])
            }
            Located::Node(n) => match s.node_of[n].and_then(|m| self.node_joint[m]) {
                Some(j) => Place::Joint(Some(j)),
                None if self.node_arc[n] != usize::MAX => arc_of(self.node_arc[n]),
                None => Place::Joint(None),
            },
        }
    }

    /// Joint `j` when it is one of the skeleton's, else the joint nearest
    /// `p`.
    fn reachable_or_nearest(&self, sk: &Skeleton, j: Option<usize>, p: [f64; 3]) -> usize {
        j.filter(|&j| j < self.nj)
            .unwrap_or_else(|| sk.nearest_joint(p).idx())
    }

    /// The weights at level `t` on simplified arc `k` (which has bones):
    /// the root-side joint of the bone whose level interval holds `t`
    /// (clamped), blended, when `smooth`, with the parent within `h` of the
    /// bone's root end or with the far joint within `h` of its far end.
    fn arc_weights(&self, k: usize, t: f64, smooth: bool, h: f64) -> Vec<(usize, f64)> {
        let segs = &self.segments[k];
        let chain = &self.chains[k];
        let i = chain
            .windows(2)
            .position(|w| t <= w[1].0)
            .unwrap_or(segs.len() - 1)
            .min(segs.len() - 1);
        let sg = segs[i];
        let span = sg.l_far - sg.l_root;
        let sp = if span.abs() > 0.0 {
            ((t - sg.l_root) / span).clamp(0.0, 1.0)
        } else {
            0.5
        };
        let mut w = vec![(sg.root, 1.0)];
        if smooth {
            if sp < h
                && let Some(p) = self.parent[sg.root]
            {
                let x = 0.5 * (1.0 - sp / h);
                w = vec![(sg.root, 1.0 - x), (p, x)];
            } else if sp > 1.0 - h && self.has_child[sg.far] {
                let x = 0.5 * (1.0 - (1.0 - sp) / h);
                w = vec![(sg.root, 1.0 - x), (sg.far, x)];
            }
        }
        w
    }
}

/// The joints along simplified arc `k` by level (ties by joint): its lower
/// node's joint, its arc joints, its upper node's joint, each once.
fn arc_chain(
    input: &SweepSkinInput<'_>,
    node_joint: &[Option<usize>],
    k: usize,
) -> Vec<(f64, usize)> {
    let (g, a) = (input.graph, &input.simplified.arcs[k]);
    let sk = &input.embedded.skeleton;
    let c = &a.chain;
    let lo = g.values()[g.arcs()[c[0]].0];
    let hi = g.values()[g.arcs()[*c.last().expect("chain")].1];
    let mut chain = Vec::new();
    if let Some(j) = node_joint[a.from] {
        chain.push((lo, j));
    }
    for (j, arc) in input.embedded.joint_arc.iter().enumerate() {
        if *arc == Some(k)
            && let JointOrigin::ArcLevel { level, .. } = sk.joints()[j].origin
        {
            chain.push((level, j));
        }
    }
    if let Some(j) = node_joint[a.to] {
        chain.push((hi, j));
    }
    chain.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    chain.dedup_by_key(|x| x.1);
    chain
}

/// The bones between consecutive joints of a chain, each with its end
/// nearer the root first.
fn chain_segments(chain: &[(f64, usize)], parent: &[Option<usize>]) -> Vec<Segment> {
    chain
        .windows(2)
        .map(|w| {
            let ((la, ja), (lb, jb)) = (w[0], w[1]);
            if parent[ja] == Some(jb) {
                Segment {
                    l_root: lb,
                    l_far: la,
                    root: jb,
                    far: ja,
                }
            } else {
                Segment {
                    l_root: la,
                    l_far: lb,
                    root: ja,
                    far: jb,
                }
            }
        })
        .collect()
}

/// Per original node, its first incident original arc (`usize::MAX` for
/// an isolated node).
fn node_arcs(g: &Graph) -> Vec<usize> {
    let mut node_arc = vec![usize::MAX; g.values().len()];
    for (o, &(a, b)) in g.arcs().iter().enumerate() {
        for n in [a, b] {
            if node_arc[n] == usize::MAX {
                node_arc[n] = o;
            }
        }
    }
    node_arc
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::embed::testutil::input;
    use crate::embed::{EmbedOptions, Subdivide, embed_skeleton};
    use crate::simplify::simplify_ab;

    /// A straight "worm" along x: one arc from value 0 to 1, vertices
    /// sampled along it, 3 extra joints.
    type Weights = Vec<Vec<(JointId, f64)>>;

    fn worm(smooth: bool) -> (Embedded, Weights, Vec<f64>) {
        let graph = Graph::new(vec![0.0, 1.0], vec![(0, 1)]).unwrap();
        let s = simplify_ab(&graph, 0.0, 0.0);
        let centroid = |_: usize, level: f64| Some([level, 0.0, 0.0]);
        let node_position = |n: usize| [n as f64, 0.0, 0.0];
        let input = input(&graph, &s, &centroid, &node_position, None, [0.0; 3]);
        let e = embed_skeleton(
            &input,
            &EmbedOptions {
                subdivide: Subdivide::Joints(5),
                ..EmbedOptions::default()
            },
        )
        .unwrap();
        let values: Vec<f64> = (0..=100).map(|i| i as f64 / 100.0).collect();
        let positions: Vec<[f64; 3]> = values.iter().map(|&t| [t, 0.1, 0.0]).collect();
        let located: Vec<Located> = values
            .iter()
            .enumerate()
            .map(|(i, _)| match i {
                0 => Located::Node(0),
                100 => Located::Node(1),
                _ => Located::Arc(0),
            })
            .collect();
        let w = sweep_weights(
            &SweepSkinInput {
                graph: &graph,
                simplified: &s,
                embedded: &e,
                located: &located,
                values: &values,
                positions: &positions,
            },
            &SweepSkinOptions {
                smooth,
                ..SweepSkinOptions::default()
            },
        );
        (e, w, values)
    }

    #[test]
    fn weights_are_a_partition_of_unity() {
        for smooth in [false, true] {
            let (e, w, _) = worm(smooth);
            for wv in &w {
                let sum: f64 = wv.iter().map(|x| x.1).sum();
                assert!((sum - 1.0).abs() < 1e-12);
                assert!(
                    wv.iter()
                        .all(|x| x.1 >= 0.0 && x.0.idx() < e.skeleton.len())
                );
                assert!(wv.len() <= 2);
            }
        }
    }

    #[test]
    fn rigid_binding_follows_the_bone_under_each_vertex() {
        let (e, w, values) = worm(false);
        let sk = &e.skeleton;
        for (v, wv) in w.iter().enumerate() {
            assert_eq!(wv.len(), 1);
            let j = wv[0].0;
            // The vertex lies between its joint and one of the joint's
            // children (or beyond a tip's parent).
            let x = values[v];
            let pj = sk.joint(j).position[0];
            let ok = sk.children(j).iter().any(|&c| {
                let pc = sk.joint(c).position[0];
                (pj.min(pc) - 0.051..=pj.max(pc) + 0.051).contains(&x)
            });
            assert!(ok, "vertex at {x} bound to joint at {pj}");
        }
    }

    #[test]
    fn smooth_weights_are_continuous_along_f() {
        let (e, w, _) = worm(true);
        // Dense weight vectors; consecutive samples differ little.
        let dense: Vec<Vec<f64>> = w
            .iter()
            .map(|wv| {
                let mut d = vec![0.0; e.skeleton.len()];
                for &(j, x) in wv {
                    d[j.idx()] = x;
                }
                d
            })
            .collect();
        let mut worst: f64 = 0.0;
        for p in dense.windows(2) {
            let jump: f64 = p[0].iter().zip(&p[1]).map(|(a, b)| (a - b).abs()).sum();
            worst = worst.max(jump);
        }
        // Rigid weights jump by 2 at each joint; smooth ones by much less.
        assert!(worst < 0.6, "largest jump {worst}");
        let (_, wr, _) = worm(false);
        let rigid_jumps = wr.windows(2).filter(|p| p[0][0].0 != p[1][0].0).count();
        assert!(rigid_jumps >= 3);
    }
}
