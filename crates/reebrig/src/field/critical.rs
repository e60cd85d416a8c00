//! Critical points of a field from the link of each vertex (seed 2.1.2).
//!
//! Under the total order of a [`ScalarField`], the link of a vertex splits
//! into maximal runs of lower and of upper neighbours. For an interior
//! vertex (the link is a cycle): no lower neighbour = minimum, no upper
//! neighbour = maximum, one run of each = regular, `k >= 2` runs of each =
//! saddle of multiplicity `k - 1`. For a boundary vertex the link is a path:
//! `L` lower runs and `U` upper runs; `L = 0` = minimum, `U = 0` =
//! maximum, `L = U = 1` = regular, anything else a boundary saddle.
//!
//! Banchoff's formula: the index of a vertex is `1 - L` for a boundary
//! vertex and for an interior non-maximum, `1` for an interior maximum;
//! the indices sum to the Euler characteristic V - E + F
//! ([`euler_from_critical`]). On a closed surface this is
//! #min + #max - sum of saddle multiplicities.

use super::ScalarField;
use crate::mesh::{ManifoldMesh, VertexId};

/// What a vertex is for a field.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum CriticalKind {
    /// All neighbours are higher.
    Minimum,
    /// All neighbours are lower.
    Maximum,
    /// One run of lower and one of upper neighbours.
    Regular,
    /// Several runs: contours split or merge here.
    Saddle,
}

impl CriticalKind {
    /// The kind of a vertex whose link has `lower` runs of lower
    /// neighbours and `upper` runs of upper ones (after merging the runs
    /// that wrap around a closed link): no lower run is a minimum, no upper
    /// one a maximum, one of each regular, more a saddle.
    pub(crate) fn from_runs(lower: u32, upper: u32) -> CriticalKind {
        match (lower, upper) {
            (0, _) => CriticalKind::Minimum,
            (_, 0) => CriticalKind::Maximum,
            (1, 1) => CriticalKind::Regular,
            _ => CriticalKind::Saddle,
        }
    }
}

/// The classification of one vertex.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Critical {
    /// The kind.
    pub kind: CriticalKind,
    /// Runs of lower neighbours in the link (L).
    pub lower_runs: u32,
    /// Runs of upper neighbours in the link (U).
    pub upper_runs: u32,
    /// True when the link is a path (boundary vertex).
    pub boundary: bool,
}

impl Critical {
    /// Multiplicity of a saddle: `k - 1` for an interior saddle with `k` runs
    /// of each kind; for a boundary saddle `max(L, U) - 1`. 0 otherwise.
    pub fn multiplicity(&self) -> u32 {
        match self.kind {
            CriticalKind::Saddle => self.lower_runs.max(self.upper_runs).saturating_sub(1),
            _ => 0,
        }
    }

    /// Banchoff index (lower-star Euler characteristic) of the vertex.
    pub fn index(&self) -> i64 {
        if !self.boundary && self.kind == CriticalKind::Maximum {
            1
        } else {
            1 - self.lower_runs as i64
        }
    }
}

/// Classifies one vertex from its link under the total order of `f`.
pub fn classify(mesh: &ManifoldMesh, f: &ScalarField, v: VertexId) -> Critical {
    let boundary = mesh.is_boundary(v);
    let rv = f.rank(v);
    let mut lower_runs = 0u32;
    let mut upper_runs = 0u32;
    let mut first: Option<bool> = None;
    let mut prev: Option<bool> = None;
    for w in mesh.one_ring(v) {
        let lower = f.rank(w) < rv;
        if prev != Some(lower) {
            if lower {
                lower_runs += 1;
            } else {
                upper_runs += 1;
            }
        }
        if first.is_none() {
            first = Some(lower);
        }
        prev = Some(lower);
    }
    // A cycle: a run that wraps around was counted twice.
    if !boundary && first == prev && lower_runs + upper_runs > 1 {
        if first == Some(true) {
            lower_runs -= 1;
        } else {
            upper_runs -= 1;
        }
    }
    let kind = CriticalKind::from_runs(lower_runs, upper_runs);
    Critical {
        kind,
        lower_runs,
        upper_runs,
        boundary,
    }
}

/// Classifies every vertex, #V.
pub fn classify_all(mesh: &ManifoldMesh, f: &ScalarField) -> Vec<Critical> {
    (0..mesh.num_vertices() as u32)
        .map(|v| classify(mesh, f, VertexId(v)))
        .collect()
}

/// Counts of critical points.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct CriticalCounts {
    /// Minima.
    pub minima: usize,
    /// Maxima.
    pub maxima: usize,
    /// Saddles (each counted once, whatever its multiplicity).
    pub saddles: usize,
    /// Sum of saddle multiplicities.
    pub saddle_multiplicity: usize,
}

/// Counts the critical points of a classification.
pub fn count(critical: &[Critical]) -> CriticalCounts {
    let mut c = CriticalCounts::default();
    for k in critical {
        match k.kind {
            CriticalKind::Minimum => c.minima += 1,
            CriticalKind::Maximum => c.maxima += 1,
            CriticalKind::Saddle => {
                c.saddles += 1;
                c.saddle_multiplicity += k.multiplicity() as usize;
            }
            CriticalKind::Regular => {}
        }
    }
    c
}

/// Euler characteristic from the critical points (Banchoff): the sum of the
/// vertex indices. Equals [`ManifoldMesh::euler_characteristic`] for every
/// field on every mesh.
pub fn euler_from_critical(critical: &[Critical]) -> i64 {
    critical.iter().map(Critical::index).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes::{icosphere, torus};

    fn height(m: &ManifoldMesh, dir: [f64; 3]) -> ScalarField {
        ScalarField::new(
            m.positions()
                .iter()
                .map(|p| crate::mesh::vec3::dot(*p, dir))
                .collect(),
        )
        .unwrap()
    }

    #[test]
    fn sphere_height_has_one_min_one_max() {
        let m = icosphere(1.0, 3);
        let f = height(&m, [0.3, 0.9, 0.1]);
        let c = count(&classify_all(&m, &f));
        assert_eq!((c.minima, c.maxima, c.saddles), (1, 1, 0));
    }

    #[test]
    fn banchoff_holds_for_random_fields() {
        // A deterministic pseudo-random field (xorshift) on sphere and torus.
        let mut s = 0x9E3779B97F4A7C15u64;
        for m in [icosphere(1.0, 2), torus(1.0, 0.4, 20, 10)] {
            for _ in 0..5 {
                let vals = (0..m.num_vertices())
                    .map(|_| {
                        s ^= s << 13;
                        s ^= s >> 7;
                        s ^= s << 17;
                        (s % 1000) as f64 // many ties on purpose
                    })
                    .collect();
                let f = ScalarField::new(vals).unwrap();
                let crit = classify_all(&m, &f);
                assert_eq!(euler_from_critical(&crit), m.euler_characteristic());
                let c = count(&crit);
                assert_eq!(
                    c.minima as i64 + c.maxima as i64 - c.saddle_multiplicity as i64,
                    m.euler_characteristic()
                );
            }
        }
    }

    #[test]
    fn open_square_boundary_index_sums_to_one() {
        let mut p = crate::shapes::testutil::unit_square();
        p.push([0.5, 0.5, 0.]);
        let f = vec![[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]];
        let m = ManifoldMesh::new(p, f).unwrap();
        for vals in [
            vec![0., 1., 2., 3., 1.5],
            vec![3., 0., 3., 0., 1.0],
            vec![0., 1., 0., 1., 2.0],
        ] {
            let f = ScalarField::new(vals).unwrap();
            let crit = classify_all(&m, &f);
            assert_eq!(euler_from_critical(&crit), 1);
        }
    }
}
