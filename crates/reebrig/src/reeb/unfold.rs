//! Unfolding of interior multiple saddles into simple ones.
//!
//! A vertex whose link has `k >= 3` lower runs (a saddle of multiplicity
//! `k - 1`) hides loops: when the contour it splits is merged again by the
//! same vertex, the quotient pinches the loop to a point and the graph has
//! fewer loops than the surface's genus. Splitting the vertex (Edelsbrunner,
//! Harer, Natarajan and Pascucci 2003, "Morse-Smale complexes for piecewise
//! linear 3-manifolds", vertex unfolding; the same as an infinitesimal
//! perturbation of the function) fixes that: the link cycle is cut at two
//! upper vertices `x` (the last before lower run 1) and `y` (the first after
//! lower run 2); `v` keeps the fan from `x` to `y` (two lower runs: a simple
//! saddle), a copy `v'` at the same position, just after `v` in the order,
//! takes the rest, and the triangles `(v', x, v)` and `(v, y, v')` join
//! them. `v'` has `k - 1` lower runs and is split again until every saddle
//! is simple. The Euler characteristic and every other vertex's
//! classification are unchanged. Boundary saddles are left as they are.

use crate::field::ScalarField;
use crate::field::critical::Critical;
use crate::mesh::adjacency::ring_of_fan;
use crate::mesh::{ManifoldMesh, TopologyError, VertexId};

/// An unfolded mesh and its order.
pub(super) struct Unfolded {
    /// The mesh with every interior multiple saddle split.
    pub mesh: ManifoldMesh,
    /// The order on it: `rank(origin) * stride + copy index`.
    pub order: ScalarField,
    /// Per vertex of `mesh`: the original vertex it comes from.
    pub origin: Vec<VertexId>,
}

/// The faces of an unfolded mesh, before it is built: copies are numbered
/// after the original vertices, the copies of one vertex consecutively.
pub(super) struct UnfoldedFaces {
    /// The faces (the original ones, some corners moved to copies, then the
    /// joining triangles).
    pub faces: Vec<[u32; 3]>,
    /// Per vertex: the original vertex it comes from.
    pub origin: Vec<VertexId>,
    /// Per vertex: its copy index (0 for an original vertex).
    pub copy: Vec<u32>,
}

/// Unfolds `mesh` under `f`, or `None` when no interior saddle has
/// multiplicity above 1.
pub(super) fn unfold(
    mesh: &ManifoldMesh,
    f: &ScalarField,
    crit: &[Critical],
) -> Option<Result<Unfolded, TopologyError>> {
    let UnfoldedFaces {
        faces,
        origin,
        copy,
    } = unfold_faces(mesh, f, crit)?;
    let rank = f.ranks();
    let pos = origin.iter().map(|o| mesh.positions()[o.idx()]).collect();
    let stride = copy.iter().max().copied().unwrap_or(0) as f64 + 1.0;
    let values: Vec<f64> = origin
        .iter()
        .zip(&copy)
        .map(|(o, &c)| rank[o.idx()] as f64 * stride + c as f64)
        .collect();
    let order = ScalarField::new(values).expect("finite keys");
    Some(ManifoldMesh::new(pos, faces).map(|mesh| Unfolded {
        mesh,
        order,
        origin,
    }))
}

/// The faces of `mesh` unfolded under `f` (see [`unfold`]), or `None` when
/// no interior saddle has multiplicity above 1.
pub(super) fn unfold_faces(
    mesh: &ManifoldMesh,
    f: &ScalarField,
    crit: &[Critical],
) -> Option<UnfoldedFaces> {
    let multi: Vec<usize> = (0..crit.len())
        .filter(|&v| !crit[v].boundary && crit[v].lower_runs >= 3)
        .collect();
    if multi.is_empty() {
        return None;
    }
    let rank = f.ranks();
    let n = mesh.num_vertices();
    let mut faces = mesh.faces().to_vec();
    let mut origin: Vec<VertexId> = (0..n as u32).map(VertexId).collect();
    let mut copy: Vec<u32> = vec![0; n];
    // The faces around each multiple saddle, kept up to date as
    // neighbouring saddles are split (they may gain a joining triangle).
    let mut fans: std::collections::HashMap<u32, Vec<usize>> = multi
        .iter()
        .map(|&v| {
            let fs = mesh.faces_around(VertexId(v as u32)).map(|f| f.idx());
            (v as u32, fs.collect())
        })
        .collect();
    for &v in &multi {
        let (mut ring, mut fan) = ring_of_fan(&faces, v as u32, &fans[&(v as u32)]);
        let mut center = v as u32;
        let mut cluster = vec![v as u32];
        loop {
            let lower = |w: u32| cluster.contains(&w) || rank[origin[w as usize].idx()] < rank[v];
            let d = ring.len();
            let runs = (0..d)
                .filter(|&i| lower(ring[i]) && !lower(ring[(i + d - 1) % d]))
                .count();
            if runs < 3 {
                break;
            }
            // Rotate so that ring[0] starts a lower run.
            let s = (0..d)
                .find(|&i| lower(ring[i]) && !lower(ring[(i + d - 1) % d]))
                .unwrap_or(0);
            ring.rotate_left(s);
            fan.rotate_left(s);
            // y: the first upper vertex after the second lower run.
            let mut i = 0;
            let mut seen_lower_runs = 0;
            let mut in_lower = false;
            let b = loop {
                let l = lower(ring[i]);
                if l && !in_lower {
                    seen_lower_runs += 1;
                }
                if !l && in_lower && seen_lower_runs == 2 {
                    break i;
                }
                in_lower = l;
                i += 1;
            };
            let (x, y) = (ring[d - 1], ring[b]);
            let nv = origin.len() as u32;
            origin.push(VertexId(v as u32));
            copy.push(cluster.len() as u32);
            // Faces b..d-2 (between ring[i] and ring[i+1]) go to the copy.
            for &fi in &fan[b..d - 1] {
                for c in faces[fi].iter_mut() {
                    if *c == center {
                        *c = nv;
                    }
                }
            }
            let t1 = faces.len();
            faces.push([nv, x, center]);
            let t2 = faces.len();
            faces.push([center, y, nv]);
            if let Some(l) = fans.get_mut(&x) {
                l.push(t1);
            }
            if let Some(l) = fans.get_mut(&y) {
                l.push(t2);
            }
            // The copy's ring: center, ring[b..d], with its fan.
            let mut new_ring = vec![center];
            new_ring.extend_from_slice(&ring[b..d]);
            let mut new_fan = vec![t2];
            new_fan.extend_from_slice(&fan[b..d - 1]);
            new_fan.push(t1);
            ring = new_ring;
            fan = new_fan;
            center = nv;
            cluster.push(nv);
        }
    }
    Some(UnfoldedFaces {
        faces,
        origin,
        copy,
    })
}
