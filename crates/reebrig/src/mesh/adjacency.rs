//! The mesh's adjacency structures and queries, computed from a face list
//! alone: the one implementation every stage uses.
//!
//! - Half-edges: `3 f + k` runs from corner `k` of face `f` to corner
//!   `(k + 1) % 3` ([`next_half_edge`], [`prev_half_edge`], [`half_edge_from`]).
//! - Buckets in CSR form ([`Csr`], built by a counting sort, [`Csr::by_key`]):
//!   the corners around each vertex ([`corners_by_vertex`]), the half-edges
//!   by their undirected edge ([`sorted_edge_buckets`], [`sorted_edge_keys`],
//!   [`EdgeGroups`]), the edge neighbours of each vertex
//!   ([`vertex_neighbours`]).
//! - Rings from faces, for meshes that are not built yet
//!   ([`rings_from_faces`], [`ring_of_fan`]).
//!
//! Place in the pipeline: under [`super::analyze`] (the soup as read),
//! [`super::condition`] (gluing, fans), [`super::ManifoldMesh`] (its
//! half-edge twins and one-rings are paired from [`sorted_edge_buckets`]),
//! the edge graph of [`crate::field`] and the rings of [`crate::reeb`].
//!
//! Conventions: vertices, faces and half-edges are `u32`; a side whose two
//! corners are the same index is no edge and is left out of the edge
//! buckets. Every list is in a fixed order that depends on the face order
//! only (no hashing), so results are the same bit for bit on every run.
//!
//! Cost: O(F) time and memory for every structure (the buckets of an edge
//! are sorted by an insertion sort, a full sort past 32 entries).

/// "None": no half-edge, no vertex.
pub(crate) const NONE: u32 = u32::MAX;

/// The next half-edge in the same face.
#[inline]
pub(crate) fn next_half_edge(h: u32) -> u32 {
    if h % 3 == 2 { h - 2 } else { h + 1 }
}

/// The previous half-edge in the same face.
#[inline]
pub(crate) fn prev_half_edge(h: u32) -> u32 {
    if h.is_multiple_of(3) { h + 2 } else { h - 1 }
}

/// The source vertex of half-edge `h` of `faces`.
#[inline]
pub(crate) fn half_edge_from(faces: &[[u32; 3]], h: u32) -> u32 {
    faces[h as usize / 3][h as usize % 3]
}

/// Items in buckets `0..n` (compressed sparse rows): bucket `k` is
/// `items[start[k]..start[k + 1]]`; `start` has `n + 1` entries.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Csr<T> {
    /// Bucket bounds, `n + 1` entries, from 0 to `items.len()`.
    pub(crate) start: Vec<u32>,
    /// The items, bucket after bucket.
    pub(crate) items: Vec<T>,
}

impl<T: Copy + Default> Csr<T> {
    /// The `(bucket, item)` pairs of `pairs` in `n` buckets, by a counting
    /// sort: within a bucket, items keep the order of `pairs` (which is
    /// walked twice: once to count, once to fill).
    pub(crate) fn by_key<I>(n: usize, pairs: I) -> Self
    where
        I: Iterator<Item = (u32, T)> + Clone,
    {
        let mut start = vec![0u32; n + 1];
        for (k, _) in pairs.clone() {
            start[k as usize + 1] += 1;
        }
        for k in 0..n {
            start[k + 1] += start[k];
        }
        let mut fill = start.clone();
        let mut items = vec![T::default(); start[n] as usize];
        for (k, x) in pairs {
            let slot = &mut fill[k as usize];
            items[*slot as usize] = x;
            *slot += 1;
        }
        Csr { start, items }
    }
}

impl<T> Csr<T> {
    /// The number of buckets.
    pub(crate) fn len(&self) -> usize {
        self.start.len() - 1
    }
    /// Bucket `k`.
    #[inline]
    pub(crate) fn bucket(&self, k: usize) -> &[T] {
        &self.items[self.start[k] as usize..self.start[k + 1] as usize]
    }
}

/// Corners (3 f + k) grouped by vertex, over `nv` vertices; each vertex's
/// corners in increasing order.
pub(crate) fn corners_by_vertex(faces: &[[u32; 3]], nv: usize) -> Csr<u32> {
    let corners = faces
        .iter()
        .enumerate()
        .flat_map(|(f, t)| (0..3).map(move |k| (t[k], (3 * f + k) as u32)));
    Csr::by_key(nv, corners)
}

/// The half-edges `3 f + k` of `faces` keyed by their undirected edge
/// `(lo << 32) | hi`, sorted by (key, half-edge); sides with two equal
/// corners left out. The same list as [`sorted_edge_buckets`], spelled out.
pub(crate) fn sorted_edge_keys(faces: &[[u32; 3]]) -> Vec<(u64, u32)> {
    let buckets = sorted_edge_buckets(faces);
    let mut keyed = Vec::with_capacity(buckets.items.len());
    for lo in 0..buckets.len() {
        for &e in buckets.bucket(lo) {
            keyed.push((((lo as u64) << 32) | (e >> 32), e as u32));
        }
    }
    keyed
}

/// The half-edges of [`sorted_edge_keys`] in buckets by their smaller end
/// `lo`, each entry `(hi << 32) | half-edge`, sorted (so by (hi,
/// half-edge)); there are (largest vertex + 1) buckets. Half the memory of
/// the spelled-out keys.
///
/// Built in O(F): a counting sort on the smaller end (the half-edges
/// arrive in increasing order), then a sort of each end's few entries.
pub(crate) fn sorted_edge_buckets(faces: &[[u32; 3]]) -> Csr<u64> {
    let nv = faces
        .iter()
        .flat_map(|t| t.iter())
        .max()
        .map_or(0, |&m| m as usize + 1);
    let sides = faces.iter().enumerate().flat_map(|(f, t)| {
        (0..3).filter_map(move |k| {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            (a != b).then(|| {
                let (lo, hi) = if a < b { (a, b) } else { (b, a) };
                (lo, ((hi as u64) << 32) | (3 * f + k) as u64)
            })
        })
    });
    let mut buckets = Csr::by_key(nv, sides);
    for v in 0..nv {
        let bucket = &mut buckets.items[buckets.start[v] as usize..buckets.start[v + 1] as usize];
        // Insertion sort: a vertex has a handful of edges (a sort for the
        // hub of a fan).
        if bucket.len() > 32 {
            bucket.sort_unstable();
            continue;
        }
        for i in 1..bucket.len() {
            let mut j = i;
            while j > 0 && bucket[j - 1] > bucket[j] {
                bucket.swap(j - 1, j);
                j -= 1;
            }
        }
    }
    buckets
}

/// Half-edges grouped by undirected edge: a sorted list of (key, half-edge)
/// ([`sorted_edge_keys`]) and where each edge's group starts. Sides with
/// two equal corners are left out.
pub(crate) struct EdgeGroups {
    keyed: Vec<(u64, u32)>,
    starts: Vec<u32>,
}

impl EdgeGroups {
    /// The groups of the half-edges of `faces`.
    pub(crate) fn new(faces: &[[u32; 3]]) -> Self {
        let keyed = sorted_edge_keys(faces);
        let mut starts = Vec::new();
        for i in 0..keyed.len() {
            if i == 0 || keyed[i].0 != keyed[i - 1].0 {
                starts.push(i as u32);
            }
        }
        starts.push(keyed.len() as u32);
        EdgeGroups { keyed, starts }
    }
    /// Each group: the (key, half-edge) entries of one undirected edge, in
    /// increasing half-edge order.
    pub(crate) fn iter(&self) -> impl Iterator<Item = &[(u64, u32)]> + '_ {
        self.starts
            .windows(2)
            .map(|w| &self.keyed[w[0] as usize..w[1] as usize])
    }
    /// The undirected edge `[lo, hi]` of a group.
    pub(crate) fn key(&self, g: &[(u64, u32)]) -> [u32; 2] {
        let k = g[0].0;
        [(k >> 32) as u32, k as u32]
    }
}

/// The edge neighbours of each of `nv` vertices, from undirected `edges`:
/// the neighbours of `v` in the order of the edges that hold it.
pub(crate) fn vertex_neighbours(nv: usize, edges: &[[u32; 2]]) -> Csr<u32> {
    Csr::by_key(nv, edges.iter().flat_map(|&[a, b]| [(a, b), (b, a)]))
}

/// Why [`rings_from_faces`] found no ring.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum RingError {
    /// The faces around the vertex do not chain into one path.
    NotACycle(u32),
    /// The faces chain into a path that does not close up (a boundary).
    Open(u32),
}

/// Neighbour rings of a closed mesh given by its faces, over `n` vertices:
/// per vertex, its neighbours counter-clockwise from the corner of its
/// lowest face (the order of [`super::ManifoldMesh::outgoing`]), bucket `v`
/// of the result. Vertices `v` with `skip(v)` get an unspecified ring.
///
/// # Errors
/// [`RingError`] naming the first vertex whose faces are not a closed fan.
pub(crate) fn rings_from_faces(
    n: usize,
    faces: &[[u32; 3]],
    skip: impl Fn(usize) -> bool,
) -> Result<Csr<u32>, RingError> {
    let corners = corners_by_vertex(faces, n);
    // Per corner, in face order: the successor pair (next, after) of its
    // vertex's ring.
    let pairs: Vec<[u32; 2]> = corners
        .items
        .iter()
        .map(|&c| {
            let (t, k) = (faces[c as usize / 3], c as usize % 3);
            [t[(k + 1) % 3], t[(k + 2) % 3]]
        })
        .collect();
    let Csr { start, items } = corners;
    let mut nbr = items;
    for v in 0..n {
        if skip(v) {
            continue;
        }
        let (s, e) = (start[v] as usize, start[v + 1] as usize);
        let p = &pairs[s..e];
        let mut w = p.first().map_or(0, |q| q[0]);
        for slot in &mut nbr[s..e] {
            *slot = w;
            match p.iter().find(|q| q[0] == w) {
                Some(q) => w = q[1],
                None => return Err(RingError::NotACycle(v as u32)),
            }
        }
        if p.first().is_some_and(|q| q[0] != w) {
            return Err(RingError::Open(v as u32));
        }
    }
    Ok(Csr { start, items: nbr })
}

/// The ring of interior vertex `c` (counter-clockwise, from its smallest
/// neighbour) and the face between `ring[i]` and `ring[i + 1]`, from the
/// faces `fan` around it (indices into `faces`, any order).
pub(crate) fn ring_of_fan(faces: &[[u32; 3]], c: u32, fan: &[usize]) -> (Vec<u32>, Vec<usize>) {
    let mut e: Vec<(u32, u32, usize)> = fan
        .iter()
        .map(|&fi| {
            let t = faces[fi];
            let k = (0..3).find(|&k| t[k] == c).unwrap_or(0);
            (t[(k + 1) % 3], t[(k + 2) % 3], fi)
        })
        .collect();
    e.sort_unstable();
    let mut ring = Vec::with_capacity(e.len());
    let mut out = Vec::with_capacity(e.len());
    let mut i = 0;
    for _ in 0..e.len() {
        ring.push(e[i].0);
        out.push(e[i].2);
        match e.binary_search_by_key(&e[i].1, |x| x.0) {
            Ok(j) => i = j,
            Err(_) => break,
        }
        if i == 0 {
            break;
        }
    }
    (ring, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The counting sort gives the list that sorting every (key,
    /// half-edge) pair gives: on a torus, an open sphere, a soup with
    /// repeated corners, and a fan whose hub has more than 32 edges.
    #[test]
    fn sorted_edge_keys_equal_a_full_sort() {
        let brute = |faces: &[[u32; 3]]| {
            let mut keyed = Vec::new();
            for (f, t) in faces.iter().enumerate() {
                for k in 0..3 {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    if a != b {
                        let (lo, hi) = (a.min(b), a.max(b));
                        keyed.push((((lo as u64) << 32) | hi as u64, (3 * f + k) as u32));
                    }
                }
            }
            keyed.sort();
            keyed
        };
        let torus = crate::shapes::torus(1.0, 0.3, 24, 12).into_parts().1;
        let open = crate::shapes::sphere_with_holes(3, 3).into_parts().1;
        let soup: Vec<[u32; 3]> = vec![[0, 1, 2], [2, 1, 0], [3, 3, 1], [4, 0, 4], [1, 2, 0]];
        let fan: Vec<[u32; 3]> = (0..50).map(|i| [0, 1 + i, 1 + (i + 1) % 50]).collect();
        for faces in [&torus[..], &open[..], &soup[..], &fan[..]] {
            assert_eq!(sorted_edge_keys(faces), brute(faces));
        }
        assert!(sorted_edge_keys(&[]).is_empty());
    }

    /// The rings from faces are the one-rings of the built mesh, as sets
    /// and in cyclic order, on a closed mesh.
    #[test]
    fn rings_from_faces_are_the_one_rings() {
        let m = crate::shapes::icosphere(1.0, 2);
        let rings = rings_from_faces(m.num_vertices(), m.faces(), |_| false).unwrap();
        for v in 0..m.num_vertices() {
            let mut ring: Vec<u32> = m
                .one_ring(crate::mesh::VertexId(v as u32))
                .map(|w| w.0)
                .collect();
            let mine = rings.bucket(v);
            let s = ring.iter().position(|&w| w == mine[0]).unwrap();
            ring.rotate_left(s);
            assert_eq!(ring, mine, "vertex {v}");
        }
        let open = crate::shapes::sphere_with_holes(3, 3);
        assert!(rings_from_faces(open.num_vertices(), open.faces(), |_| false).is_err());
    }
}
