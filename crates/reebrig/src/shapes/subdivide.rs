//! Midpoint subdivision of a triangle list: every triangle split 1-to-4
//! at its edge midpoints (shared between the two faces of an edge), the
//! shape unchanged. Makes large meshes of any procedural or read shape
//! for the large-mesh benchmark and example.

use std::collections::HashMap;

/// Splits every face of `faces` (indices into `positions`, in range)
/// 1-to-4: appends one vertex per undirected edge (its midpoint, in the
/// order the edges are first met) to `positions` and returns the new
/// faces, four per input face in input order (the three corners' faces,
/// then the middle one), each oriented as its parent.
///
/// ```
/// let (mut p, f) = reebrig::shapes::icosphere(1.0, 0).into_parts();
/// let g = reebrig::shapes::subdivide(&mut p, &f);
/// assert_eq!((p.len(), g.len()), (12 + 30, 80));
/// ```
pub fn subdivide(positions: &mut Vec<[f64; 3]>, faces: &[[u32; 3]]) -> Vec<[u32; 3]> {
    let mut mid: HashMap<(u32, u32), u32> = HashMap::with_capacity(faces.len() * 3 / 2);
    let mut out = Vec::with_capacity(faces.len() * 4);
    for t in faces {
        let mut m = [0u32; 3];
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            m[k] = *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let (p, q) = (positions[a as usize], positions[b as usize]);
                positions.push([0, 1, 2].map(|i| 0.5 * (p[i] + q[i])));
                positions.len() as u32 - 1
            });
        }
        out.push([t[0], m[0], m[2]]);
        out.push([t[1], m[1], m[0]]);
        out.push([t[2], m[2], m[1]]);
        out.push(m);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A closed genus-1 surface stays one closed manifold of genus 1 with
    /// V + E vertices and 4 F faces, and every new vertex is an edge
    /// midpoint.
    #[test]
    fn subdivided_torus_keeps_its_topology() {
        let t = crate::shapes::torus(1.0, 0.3, 12, 8);
        let (v, e, f) = (t.num_vertices(), t.edges().len(), t.num_faces());
        let (mut p, faces) = t.into_parts();
        let g = subdivide(&mut p, &faces);
        assert_eq!((p.len(), g.len()), (v + e, 4 * f));
        let m = crate::mesh::ManifoldMesh::new(p.clone(), g).expect("manifold");
        assert!(m.is_closed());
        assert_eq!(m.genus(), Some(1));
        for w in v..p.len() {
            let ring: Vec<_> = m.one_ring(crate::mesh::VertexId(w as u32)).collect();
            assert_eq!(ring.len(), 6, "a midpoint has six neighbours");
        }
    }
}
