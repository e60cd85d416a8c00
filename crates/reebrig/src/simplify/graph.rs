//! The contour graph that simplification takes: node values and arcs from
//! the lower to the higher node, checked once at construction; arc weights
//! (seed 3.2).

use std::cmp::Ordering;

/// Why a graph could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GraphError {
    /// An arc names a node that does not exist.
    #[error("arc {arc} refers to node {node}, but the graph has {nodes} nodes")]
    NodeOutOfRange {
        /// The arc.
        arc: usize,
        /// The node index it holds.
        node: usize,
        /// Number of nodes.
        nodes: usize,
    },
    /// An arc does not go from a lower to a higher node.
    #[error("arc {arc} does not go from a lower to a higher node")]
    NotIncreasing {
        /// The arc.
        arc: usize,
    },
    /// A node value is not finite.
    #[error("node {node} has a non-finite value")]
    NonFinite {
        /// The node.
        node: usize,
    },
}

/// A contour graph: node values and arcs from lower to higher node.
/// Node order is the total order of the field (value, then index).
#[derive(Clone, Debug, PartialEq)]
pub struct Graph {
    values: Vec<f64>,
    arcs: Vec<(usize, usize)>,
}

impl Graph {
    /// Builds a graph from node values (#N) and arcs `(lower, upper)` (#A).
    ///
    /// # Errors
    /// [`GraphError`] naming the arc or node at fault.
    pub fn new(values: Vec<f64>, arcs: Vec<(usize, usize)>) -> Result<Self, GraphError> {
        if let Some(n) = values.iter().position(|v| !v.is_finite()) {
            return Err(GraphError::NonFinite { node: n });
        }
        for (i, &(a, b)) in arcs.iter().enumerate() {
            for n in [a, b] {
                if n >= values.len() {
                    return Err(GraphError::NodeOutOfRange {
                        arc: i,
                        node: n,
                        nodes: values.len(),
                    });
                }
            }
            if !node_less(&values, a, b) {
                return Err(GraphError::NotIncreasing { arc: i });
            }
        }
        Ok(Graph { values, arcs })
    }
    /// Node values, #N.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    /// Arcs `(lower, upper)`, #A.
    pub fn arcs(&self) -> &[(usize, usize)] {
        &self.arcs
    }
    /// Range of the values (max - min), 0 for an empty graph.
    pub fn range(&self) -> f64 {
        let lo = self.values.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = self
            .values
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        if hi > lo { hi - lo } else { 0.0 }
    }
    /// Normalized weight of each original arc (seed 3.2), #A.
    pub fn weights(&self) -> Vec<f64> {
        let r = self.range();
        self.arcs
            .iter()
            .map(|&(a, b)| normalized(&self.values, a, b, r))
            .collect()
    }
}

/// The total order of the nodes: by value, ties by index.
fn node_less(values: &[f64], a: usize, b: usize) -> bool {
    match values[a].total_cmp(&values[b]) {
        Ordering::Less => true,
        Ordering::Greater => false,
        Ordering::Equal => a < b,
    }
}

/// The weight of arc `a`-`b`: its value difference over `range` (0 when
/// the range is 0).
pub(super) fn normalized(values: &[f64], a: usize, b: usize, range: f64) -> f64 {
    if range > 0.0 {
        (values[a] - values[b]).abs() / range
    } else {
        0.0
    }
}

/// Per node, the number of arcs that reach it from below and that leave it
/// upwards (#N each).
pub(super) fn side_degrees(g: &Graph) -> (Vec<usize>, Vec<usize>) {
    let mut down = vec![0; g.values().len()];
    let mut up = vec![0; g.values().len()];
    for &(a, b) in g.arcs() {
        up[a] += 1;
        down[b] += 1;
    }
    (down, up)
}
