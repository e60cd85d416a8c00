//! A coarser copy of a large soup for the proxy's winding numbers: vertex
//! clustering on a uniform grid (Rossignac and Borrel 1993).
//!
//! Used by [`crate::rig`] above [`super::ProxyOptions::vertex_budget`]:
//! the proxy samples the winding number of the soup at about a cell of
//! its grid, so triangles much smaller than a cell only cost time (the
//! tree, the samples and the sheet search are O(F)). Every vertex is
//! moved to the mean of the vertices in its cluster cell (a cube of side
//! `cell`), faces keep their orientation and their order, and faces with
//! two corners in one cluster are dropped. Nothing else is merged: a part
//! thinner than a cluster cell keeps both of its sides (their windings
//! cancel, and [`super::ProxyOptions::keep_sheets`] keeps it as a sheet,
//! as for the soup itself).
//!
//! Conventions: clusters are numbered in the order of their first vertex
//! (same soup, same output, bit for bit); cells are `floor(p / cell)`
//! per axis. Cost: O(V + F) with one hash map over the clusters.

use std::collections::HashMap;

/// The clustered soup: positions (#clusters by 3, the mean of each
/// cluster's vertices) and faces (#F' by 3, the faces of the input that
/// keep three distinct clusters, in input order).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Clustered {
    /// Cluster positions.
    pub positions: Vec<[f64; 3]>,
    /// Faces over the clusters.
    pub faces: Vec<[u32; 3]>,
}

/// Cluster cells per proxy cell (along each axis) above the budget.
pub(crate) const CLUSTERS_PER_CELL: f64 = 2.0;

/// The cluster cell for a proxy of `resolution` cells along the longest
/// side of the box of the corners of `faces`: that cell over
/// [`CLUSTERS_PER_CELL`] (1 for an empty or flat soup).
pub(crate) fn cell_for(positions: &[[f64; 3]], faces: &[[u32; 3]], resolution: u32) -> f64 {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for t in faces {
        for &v in t {
            let p = positions[v as usize];
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
    }
    let side = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    let cell = side / (resolution.max(8) as f64 * CLUSTERS_PER_CELL);
    if cell.is_finite() && cell > 0.0 {
        cell
    } else {
        1.0
    }
}

/// Clusters the vertices used by `faces` (indices in range) on a grid of
/// cubes of side `cell` (> 0, finite).
pub(crate) fn cluster(positions: &[[f64; 3]], faces: &[[u32; 3]], cell: f64) -> Clustered {
    const NONE: u32 = u32::MAX;
    let mut id = vec![NONE; positions.len()];
    let mut of_cell: HashMap<[i64; 3], u32> = HashMap::new();
    let mut sum: Vec<[f64; 3]> = Vec::new();
    let mut count: Vec<u32> = Vec::new();
    for t in faces {
        for &v in t {
            let v = v as usize;
            if id[v] != NONE {
                continue;
            }
            let p = positions[v];
            let key = p.map(|c| (c / cell).floor() as i64);
            let next = sum.len() as u32;
            let c = *of_cell.entry(key).or_insert(next);
            if c == next {
                sum.push([0.0; 3]);
                count.push(0);
            }
            let s = &mut sum[c as usize];
            for k in 0..3 {
                s[k] += p[k];
            }
            count[c as usize] += 1;
            id[v] = c;
        }
    }
    let positions = sum
        .iter()
        .zip(&count)
        .map(|(s, &n)| s.map(|x| x / n as f64))
        .collect();
    let faces = faces
        .iter()
        .map(|t| t.map(|v| id[v as usize]))
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
        .collect();
    Clustered { positions, faces }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::winding_number;
    use crate::shapes::{icosphere, torus};

    /// Brute force: each cluster is the mean of the vertices in its cell,
    /// each kept face is an input face with its corners' cells, and the
    /// faces dropped are exactly those with a repeated cell.
    #[test]
    fn clusters_are_cell_means_and_faces_keep_their_corners() {
        let (p, f) = torus(1.0, 0.35, 60, 30).into_parts();
        let cell = 0.11;
        let c = cluster(&p, &f, cell);
        let key = |q: [f64; 3]| q.map(|x| (x / cell).floor() as i64);
        // Mean of every cell, brute force.
        let mut cells: Vec<[i64; 3]> = p.iter().map(|&q| key(q)).collect();
        cells.sort_unstable();
        cells.dedup();
        assert_eq!(c.positions.len(), cells.len());
        for q in &c.positions {
            let k = key(*q);
            let members: Vec<[f64; 3]> = p.iter().copied().filter(|&x| key(x) == k).collect();
            assert!(!members.is_empty());
            for a in 0..3 {
                let mean = members.iter().map(|m| m[a]).sum::<f64>() / members.len() as f64;
                assert!((mean - q[a]).abs() < 1e-12);
            }
        }
        let mut kept = 0;
        for t in &f {
            let ks = t.map(|v| key(p[v as usize]));
            if ks[0] != ks[1] && ks[1] != ks[2] && ks[0] != ks[2] {
                let out = c.faces[kept];
                assert_eq!(out.map(|v| key(c.positions[v as usize])), ks);
                kept += 1;
            }
        }
        assert_eq!(kept, c.faces.len());
        assert!(kept > 100 && kept < f.len());
    }

    /// The winding number of the clustered soup is that of the shape away
    /// from the surface (inside about 1, outside about 0).
    #[test]
    fn clustered_sphere_keeps_inside_and_outside() {
        let (p, f) = icosphere(1.0, 5).into_parts();
        let c = cluster(&p, &f, 0.15);
        assert!(c.faces.len() < f.len() / 4);
        for q in [[0.0, 0.0, 0.0], [0.5, 0.2, -0.3], [0.0, 0.7, 0.0]] {
            assert!((winding_number(&c.positions, &c.faces, q) - 1.0).abs() < 1e-6);
        }
        for q in [[1.3, 0.0, 0.0], [0.0, -1.2, 0.5], [2.0, 2.0, 2.0]] {
            assert!(winding_number(&c.positions, &c.faces, q).abs() < 1e-6);
        }
    }
}
