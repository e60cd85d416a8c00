//! Test helpers shared by the embedding's and the skinning's tests.

use super::EmbedInput;
use crate::simplify::{Graph, Simplified};

/// An [`EmbedInput`] from node 0 as the source, with the given contour
/// query, node positions, inside test and centre of mass.
pub(crate) fn input<'a>(
    graph: &'a Graph,
    simplified: &'a Simplified,
    centroid: &'a dyn Fn(usize, f64) -> Option<[f64; 3]>,
    node_position: &'a dyn Fn(usize) -> [f64; 3],
    inside: Option<&'a dyn Fn([f64; 3]) -> bool>,
    center_of_mass: [f64; 3],
) -> EmbedInput<'a> {
    EmbedInput {
        graph,
        simplified,
        source: 0,
        centroid,
        node_position,
        inside,
        center_of_mass,
    }
}
