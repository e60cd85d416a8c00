//! The order in which the embedding takes the simplified arcs (beyond the
//! seed): parallel arcs, the two sides of a hole, by geometry rather than
//! by the mesh's vertex order; and the symmetry found in that order mapped
//! back to the graph's arc ids.

use super::symmetry::Symmetry;
use crate::simplify::Simplified;

/// The order in which [`embed_skeleton`](super::embed_skeleton) takes the simplified arcs: their
/// own, except that parallel arcs (the same two end nodes: the two sides
/// of a hole, a loop of the graph) are sorted by geometry within the places
/// they hold. Their index order comes from the mesh's vertex order, and it
/// decides which side the symmetry walk takes for the axis (the side the
/// fork merges into, seed 4.2) and which side the breadth-first tree keeps
/// whole (the other loses its last bone): on a symmetric shape the two
/// sides are twins, and by vertex order the mesh and its volumetric proxy
/// would take opposite sides and root the tree far apart. The sort key is
/// the coordinate along which the sides' mid-level centroids (`mid(arc)`)
/// spread most; ties by arc index. A graph without parallel arcs keeps its
/// order.
pub(super) fn arc_order(s: &Simplified, mid: &dyn Fn(usize) -> [f64; 3]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..s.arcs.len()).collect();
    let mut groups: std::collections::BTreeMap<(usize, usize), Vec<usize>> =
        std::collections::BTreeMap::new();
    for (i, a) in s.arcs.iter().enumerate() {
        groups.entry((a.from, a.to)).or_default().push(i);
    }
    for slots in groups.values().filter(|v| v.len() >= 2) {
        let points: Vec<[f64; 3]> = slots.iter().map(|&a| mid(a)).collect();
        let spread = |k: usize| {
            let (lo, hi) = points
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                    (l.min(p[k]), h.max(p[k]))
                });
            hi - lo
        };
        let k = (0..3)
            .max_by(|&x, &y| spread(x).total_cmp(&spread(y)).then(y.cmp(&x)))
            .unwrap_or(0);
        let mut sorted: Vec<(f64, usize)> =
            slots.iter().zip(&points).map(|(&a, p)| (p[k], a)).collect();
        sorted.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        for (&slot, &(_, arc)) in slots.iter().zip(&sorted) {
            order[slot] = arc;
        }
    }
    order
}

/// A symmetry found on the arcs listed in `order` (arc `k` there is arc
/// `order[k]` of the graph), in the graph's arc ids.
pub(super) fn relabel_arcs(mut sym: Symmetry, order: &[usize]) -> Symmetry {
    let id = |k: usize| order.get(k).copied().unwrap_or(k);
    for a in &mut sym.axis_arcs {
        *a = id(*a);
    }
    for class in sym.mirror.iter_mut().chain(sym.rotational.iter_mut()) {
        for a in &mut class.arcs {
            *a = id(*a);
        }
        class.arcs.sort_unstable();
    }
    for pair in &mut sym.twin_arcs {
        let (x, y) = (id(pair.0), id(pair.1));
        *pair = (x.min(y), x.max(y));
    }
    sym.twin_arcs.sort_unstable();
    sym
}
