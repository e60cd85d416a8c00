//! Implicit solids (negative inside) made of a few primitives fused by a
//! smooth minimum, and their meshing by naive surface nets into a closed,
//! outward-oriented [`ManifoldMesh`].
//!
//! Method: the function is sampled on a regular grid of cubic cells (f32,
//! in cell units) covering the solid with three cells of positive padding.
//! Surface nets (our own, see [`surface_nets`] for why) makes the boundary of the
//! union of the voxels centred at the negative samples, with its vertices
//! moved onto the zero set. That boundary is a 2-manifold exactly when the
//! sample set is *well-composed* (Latecki 1997): no 2x2 square of samples
//! with only the diagonal pair inside (or outside), and no 2x2x2 cube with
//! only an antipodal pair inside (or outside). [`mesh_implicit`] repairs
//! such configurations before meshing by moving outside samples in (the
//! one with the smallest value, ties all together, so a mirror-symmetric
//! grid stays symmetric), a monotone process that ends.
//!
//! Cost: only the samples within `2 blend + 3 cells` of a primitive's
//! bounding box evaluate it; farther samples keep a positive constant,
//! which never touches a cell the surface crosses.

use crate::mesh::ManifoldMesh;

/// One solid primitive; `dist` is a signed distance (exact for all of
/// them), negative inside.
#[derive(Clone, Debug)]
pub(crate) enum Prim {
    /// Tapered capsule ("round cone"): the convex hull of a ball of radius
    /// `ra` at `a` and one of radius `rb` at `b`.
    Capsule {
        a: [f64; 3],
        b: [f64; 3],
        ra: f64,
        rb: f64,
    },
    /// Ball.
    Ball { c: [f64; 3], r: f64 },
    /// Torus around the axis through `c` parallel to z.
    Torus { c: [f64; 3], major: f64, minor: f64 },
    /// Axis-aligned box of half extents `half`, rounded by `r` (so the
    /// solid reaches `half + r` from `c`).
    RoundBox { c: [f64; 3], half: [f64; 3], r: f64 },
}

#[inline]
fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline]
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl Prim {
    /// A tapered capsule; when one ball contains the other the hull is that
    /// ball (the round-cone formula needs `|ra - rb| < |b - a|`).
    pub(crate) fn capsule(a: [f64; 3], b: [f64; 3], ra: f64, rb: f64) -> Prim {
        let l = dot(sub(b, a), sub(b, a)).sqrt();
        if (ra - rb).abs() >= l * 0.999 {
            if ra >= rb {
                Prim::Ball { c: a, r: ra }
            } else {
                Prim::Ball { c: b, r: rb }
            }
        } else {
            Prim::Capsule { a, b, ra, rb }
        }
    }

    /// Signed distance from `p`, negative inside.
    pub(crate) fn dist(&self, p: [f64; 3]) -> f64 {
        match *self {
            Prim::Capsule { a, b, ra, rb } => {
                // Inigo Quilez's exact round-cone distance.
                let ba = sub(b, a);
                let l2 = dot(ba, ba);
                let rr = ra - rb;
                let a2 = l2 - rr * rr;
                let il2 = 1.0 / l2;
                let pa = sub(p, a);
                let y = dot(pa, ba);
                let z = y - l2;
                let q = [
                    pa[0] * l2 - ba[0] * y,
                    pa[1] * l2 - ba[1] * y,
                    pa[2] * l2 - ba[2] * y,
                ];
                let x2 = dot(q, q);
                let y2 = y * y * l2;
                let z2 = z * z * l2;
                let k = rr.signum() * rr * rr * x2;
                if z.signum() * a2 * z2 > k {
                    (x2 + z2).sqrt() * il2 - rb
                } else if y.signum() * a2 * y2 < k {
                    (x2 + y2).sqrt() * il2 - ra
                } else {
                    ((x2 * a2 * il2).sqrt() + y * rr) * il2 - ra
                }
            }
            Prim::Ball { c, r } => dot(sub(p, c), sub(p, c)).sqrt() - r,
            Prim::Torus { c, major, minor } => {
                let d = sub(p, c);
                let qx = (d[0] * d[0] + d[1] * d[1]).sqrt() - major;
                (qx * qx + d[2] * d[2]).sqrt() - minor
            }
            Prim::RoundBox { c, half, r } => {
                let d = sub(p, c);
                let q = [
                    d[0].abs() - half[0],
                    d[1].abs() - half[1],
                    d[2].abs() - half[2],
                ];
                let outside = [q[0].max(0.0), q[1].max(0.0), q[2].max(0.0)];
                dot(outside, outside).sqrt() + q[0].max(q[1]).max(q[2]).min(0.0) - r
            }
        }
    }

    /// Axis-aligned bounding box of the solid.
    fn bbox(&self) -> ([f64; 3], [f64; 3]) {
        match *self {
            Prim::Capsule { a, b, ra, rb } => {
                let mut lo = [0.0; 3];
                let mut hi = [0.0; 3];
                for k in 0..3 {
                    lo[k] = (a[k] - ra).min(b[k] - rb);
                    hi[k] = (a[k] + ra).max(b[k] + rb);
                }
                (lo, hi)
            }
            Prim::Ball { c, r } => (
                [c[0] - r, c[1] - r, c[2] - r],
                [c[0] + r, c[1] + r, c[2] + r],
            ),
            Prim::Torus { c, major, minor } => {
                let e = major + minor;
                (
                    [c[0] - e, c[1] - e, c[2] - minor],
                    [c[0] + e, c[1] + e, c[2] + minor],
                )
            }
            Prim::RoundBox { c, half, r } => (
                [c[0] - half[0] - r, c[1] - half[1] - r, c[2] - half[2] - r],
                [c[0] + half[0] + r, c[1] + half[1] + r, c[2] + half[2] + r],
            ),
        }
    }
}

/// Polynomial (quadratic) smooth minimum of Inigo Quilez: equal to
/// `min(a, b)` when `|a - b| >= k`, at most `k / 4` below it otherwise.
/// Commutative; 1-Lipschitz when `a` and `b` are.
#[inline]
pub(crate) fn smin(a: f64, b: f64, k: f64) -> f64 {
    if k <= 0.0 {
        return a.min(b);
    }
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - h * h * k * 0.25
}

/// A solid: the smooth union of `prims` (folded in order) with blend
/// radius `blend`. With `mirror_z`, the function is evaluated at
/// `(x, y, |z|)`, which makes it exactly symmetric about the plane z = 0.
#[derive(Clone, Debug)]
pub(crate) struct Model {
    pub prims: Vec<Prim>,
    pub blend: f64,
    pub mirror_z: bool,
}

impl Model {
    /// The implicit function at `p` (world units, negative inside).
    pub(crate) fn eval(&self, p: [f64; 3]) -> f64 {
        let p = if self.mirror_z {
            [p[0], p[1], p[2].abs()]
        } else {
            p
        };
        let mut v = f64::INFINITY;
        for prim in &self.prims {
            v = smin(v, prim.dist(p), self.blend);
        }
        v
    }

    /// Bounding box of the solid (symmetric in z for mirrored models).
    fn bbox(&self) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &self.prims {
            let (a, b) = p.bbox();
            for k in 0..3 {
                lo[k] = lo[k].min(a[k]);
                hi[k] = hi[k].max(b[k]);
            }
        }
        if self.mirror_z {
            let e = lo[2].abs().max(hi[2].abs());
            lo[2] = -e;
            hi[2] = e;
        }
        (lo, hi)
    }
}

/// The regular grid a model is sampled on: sample `(i, j, k)` sits at
/// `centre + (index - half) * cell` on each axis, where `half =
/// (dims - 1) / 2` (so a grid centred at z = 0 is exactly symmetric).
#[derive(Clone, Debug)]
pub(crate) struct Grid {
    pub(crate) centre: [f64; 3],
    pub(crate) cell: f64,
    pub(crate) dims: [u32; 3],
}

impl Grid {
    /// Cubic cells of side `longest side / resolution` over the box
    /// `lo..hi`, centred on it, with three cells of padding on every side
    /// (the surface never touches the grid's border).
    pub(crate) fn covering(lo: [f64; 3], hi: [f64; 3], resolution: u32) -> Grid {
        let ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
        let longest = ext[0].max(ext[1]).max(ext[2]).max(1e-300);
        let cell = longest / resolution as f64;
        let pad = 3u32;
        let mut centre = [0.0; 3];
        let mut dims = [0u32; 3];
        for k in 0..3 {
            centre[k] = 0.5 * (lo[k] + hi[k]);
            dims[k] = (ext[k] / cell).ceil() as u32 + 1 + 2 * pad;
        }
        Grid { centre, cell, dims }
    }
    fn half(&self, k: usize) -> f64 {
        (self.dims[k] - 1) as f64 / 2.0
    }
    fn coord(&self, k: usize, i: u32) -> f64 {
        self.centre[k] + (i as f64 - self.half(k)) * self.cell
    }
    /// Index range of the samples whose coordinate lies in `[lo, hi]`
    /// (clamped to the grid), as `start..end`.
    fn range(&self, k: usize, lo: f64, hi: f64) -> std::ops::Range<u32> {
        let t0 = ((lo - self.centre[k]) / self.cell + self.half(k)).ceil();
        let t1 = ((hi - self.centre[k]) / self.cell + self.half(k)).floor();
        let n = self.dims[k] as f64;
        let a = t0.clamp(0.0, n) as u32;
        let b = (t1 + 1.0).clamp(0.0, n) as u32;
        a..b.max(a)
    }
}

/// The result of meshing a model.
pub(crate) struct Meshed {
    pub mesh: ManifoldMesh,
    /// Edge length of the grid cells, world units.
    pub cell: f64,
    /// Number of samples moved inside by the well-composedness repair.
    pub repaired: usize,
}

/// Meshes the zero set of `model` with `resolution` cells along the
/// longest side of its bounding box (at least 4).
///
/// The result is closed, outward-oriented and manifold by construction
/// (a failure of [`ManifoldMesh::new`] here is a bug); its component
/// count and genus are those of the sampled solid, which the callers'
/// tests check.
pub(crate) fn mesh_implicit(model: &Model, resolution: u32) -> Meshed {
    let (grid, sdf) = sample(model, resolution);
    mesh_grid(sdf, grid.dims, grid.centre, grid.cell, model.mirror_z)
}

/// Meshes a grid of samples (negative inside, in cell units) into a
/// closed, outward-oriented manifold: well-composedness repair, surface
/// nets, [`RELAX_ITERATIONS`] rounds of tangential relaxation. Sample
/// `(i, j, k)` sits at `centre + ((i, j, k) - (dims - 1) / 2) * cell`;
/// `sdf` has `dims[0] * dims[1] * dims[2]` samples, x fastest.
///
/// Precondition: every sample with index 0, n-2 or n-1 on some axis is
/// outside (>= 0) and every axis has at least 4 samples; with `mirror_z`
/// the samples are symmetric about the middle z plane and `dims[2]` is even.
/// A grid with no inside sample gives an empty mesh (an error of
/// [`ManifoldMesh::new`]), which callers must rule out first.
pub(crate) fn mesh_grid(
    mut sdf: Vec<f32>,
    dims: [u32; 3],
    centre: [f64; 3],
    cell: f64,
    mirror_z: bool,
) -> Meshed {
    let [nx, ny, nz] = dims.map(|d| d as usize);
    let is_border = |s: usize| {
        let (i, j, k) = (s % nx, (s / nx) % ny, s / (nx * ny));
        i == 0 || j == 0 || k == 0 || i + 2 >= nx || j + 2 >= ny || k + 2 >= nz
    };
    // Mesh; if a cell the surface crosses holds a critical configuration,
    // repair and mesh again (rare: most grids need no repair).
    let mut repaired = 0;
    let nets = loop {
        let nets = surface_nets(&sdf, dims, mirror_z);
        let mut fixes = critical_fixes(&sdf, dims, &nets.cells);
        fixes.retain(|&s| !is_border(s));
        if fixes.is_empty() {
            break nets;
        }
        for &s in &fixes {
            sdf[s] = -1e-4;
        }
        repaired += fixes.len();
    };
    let mut nets = nets;
    relax(&mut nets.positions, &nets.faces, RELAX_ITERATIONS);
    if let Some(mirror) = &nets.mirror {
        symmetrize(&mut nets.positions, mirror);
    }
    let positions: Vec<[f64; 3]> = nets
        .positions
        .iter()
        .map(|p| {
            [
                centre[0] + p[0] * cell,
                centre[1] + p[1] * cell,
                centre[2] + p[2] * cell,
            ]
        })
        .collect();
    let mesh = ManifoldMesh::new(positions, nets.faces)
        .expect("surface nets over a well-composed grid is a manifold (this is a bug)");
    Meshed {
        mesh,
        cell,
        repaired,
    }
}

/// Samples `model` (in cell units, f32) on a grid with `resolution` cells
/// along the longest side of its bounding box (at least 4) and three
/// cells of padding; the samples with index 0, n-2 or n-1 on some axis are
/// forced outside (>= 1 cell).
fn sample(model: &Model, resolution: u32) -> (Grid, Vec<f32>) {
    let resolution = resolution.max(4);
    let (lo, hi) = model.bbox();
    let Grid {
        mut centre,
        cell,
        mut dims,
    } = Grid::covering(lo, hi, resolution);
    if model.mirror_z {
        // Centred at z = 0 with an even sample count: no sample lies on the
        // mirror plane, so no quad is its own mirror image and the
        // triangulation can be exactly symmetric.
        centre[2] = 0.0;
        dims[2] += dims[2] % 2;
    }
    let grid = Grid { centre, cell, dims };
    let [nx, ny, nz] = dims.map(|d| d as usize);
    let at = |i: usize, j: usize, k: usize| i + nx * (j + ny * k);

    // Sample: per primitive over its band box, folding in primitive order.
    let band = 2.0 * model.blend + 3.0 * cell;
    let mut vals = vec![band; nx * ny * nz];
    let k_start = if model.mirror_z { nz / 2 } else { 0 };
    for prim in &model.prims {
        let (plo, phi) = prim.bbox();
        let rx = grid.range(0, plo[0] - band, phi[0] + band);
        let ry = grid.range(1, plo[1] - band, phi[1] + band);
        let (zlo, zhi) = (plo[2] - band, phi[2] + band);
        let rz = if model.mirror_z {
            // Samples of the z >= 0 half see the primitive at |z| = z.
            let r = grid.range(2, zlo.max(0.0), zhi);
            r.start.max(k_start as u32)..r.end.max(k_start as u32)
        } else {
            grid.range(2, zlo, zhi)
        };
        let xs: Vec<f64> = rx.clone().map(|i| grid.coord(0, i)).collect();
        for k in rz {
            let z = grid.coord(2, k);
            for j in ry.clone() {
                let y = grid.coord(1, j);
                let row = at(rx.start as usize, j as usize, k as usize);
                for (v, &x) in vals[row..row + xs.len()].iter_mut().zip(&xs) {
                    *v = smin(*v, prim.dist([x, y, z]), model.blend);
                }
            }
        }
    }
    if model.mirror_z {
        for k in 0..k_start {
            let m = nz - 1 - k;
            for j in 0..ny {
                for i in 0..nx {
                    vals[at(i, j, k)] = vals[at(i, j, m)];
                }
            }
        }
    }
    let mut sdf: Vec<f32> = vals.iter().map(|v| (v / cell) as f32).collect();
    drop(vals);
    // Surface nets makes every face only for inside samples with indices
    // in 1..=n-3 on each axis. The padding keeps the solid there; enforce
    // it so that a bulge of the smooth union can never reach the border.
    for k in 0..nz {
        for j in 0..ny {
            let row = at(0, j, k);
            if k == 0 || j == 0 || k + 2 >= nz || j + 2 >= ny {
                for v in &mut sdf[row..row + nx] {
                    *v = v.max(1.0);
                }
            } else {
                for i in [0, nx - 2, nx - 1] {
                    sdf[row + i] = sdf[row + i].max(1.0);
                }
            }
        }
    }
    (grid, sdf)
}

/// Rounds of [`relax`] after meshing.
const RELAX_ITERATIONS: usize = 3;

/// Tangential relaxation: each round moves every vertex half-way towards
/// the mean of its neighbours, minus the component along its normal (the
/// sum of its faces' area vectors), so triangles become rounder while the
/// vertices stay on the surface to first order (no shrinking). Surface
/// nets alone leaves slivers, even zero-area triangles where several
/// cells' vertices meet at a sample lying on the surface, which would break
/// cotangent weights downstream.
fn relax(p: &mut [[f64; 3]], faces: &[[u32; 3]], rounds: usize) {
    let n = p.len();
    let mut sum = vec![[0.0f64; 3]; n];
    let mut count = vec![0.0f64; n];
    let mut normal = vec![[0.0f64; 3]; n];
    for _ in 0..rounds {
        sum.fill([0.0; 3]);
        count.fill(0.0);
        normal.fill([0.0; 3]);
        for t in faces {
            let [a, b, c] = t.map(|i| i as usize);
            let (pa, pb, pc) = (p[a], p[b], p[c]);
            let u = sub(pb, pa);
            let v = sub(pc, pa);
            let area = [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ];
            // Every edge of a closed mesh is in two faces: each neighbour
            // is counted twice, so the mean is the plain one.
            for k in 0..3 {
                sum[a][k] += pb[k] + pc[k];
                sum[b][k] += pc[k] + pa[k];
                sum[c][k] += pa[k] + pb[k];
                normal[a][k] += area[k];
                normal[b][k] += area[k];
                normal[c][k] += area[k];
            }
            count[a] += 2.0;
            count[b] += 2.0;
            count[c] += 2.0;
        }
        for v in 0..n {
            let mut d = [0.0; 3];
            for k in 0..3 {
                d[k] = 0.5 * (sum[v][k] / count[v] - p[v][k]);
            }
            let nn = dot(normal[v], normal[v]);
            if nn > 0.0 {
                let s = dot(d, normal[v]) / nn;
                for k in 0..3 {
                    d[k] -= s * normal[v][k];
                }
            }
            for k in 0..3 {
                p[v][k] += d[k];
            }
        }
    }
}

/// The output of [`surface_nets`], in centred grid units (sample
/// `(i, j, k)` at `(i, j, k) - (dims - 1) / 2`, so the mirror z -> -z of a
/// grid with an even z count maps samples onto samples).
struct Nets {
    /// Per vertex: the sample index of its cell's minimum corner.
    cells: Vec<usize>,
    /// With `mirror_z`: per vertex, the vertex of the mirrored cell.
    mirror: Option<Vec<u32>>,
    /// Per vertex: its position, the mean of the zero crossings on its
    /// cell's edges.
    positions: Vec<[f64; 3]>,
    /// Two triangles per sign-changing grid edge, counter-clockwise seen
    /// from the positive (outside) side.
    faces: Vec<[u32; 3]>,
}

/// Corner `q` of a cell is at offset `(q & 1, (q >> 1) & 1, q >> 2)`.
const CUBE_EDGES: [[usize; 2]; 12] = [
    [0, 1],
    [2, 3],
    [4, 5],
    [6, 7],
    [0, 2],
    [1, 3],
    [4, 6],
    [5, 7],
    [0, 4],
    [1, 5],
    [2, 6],
    [3, 7],
];

/// Naive surface nets (Gibson 1998) over a grid of samples, negative
/// inside: one vertex per cell with a sign change, one quad per
/// sign-changing edge joining the four cells around it, split along its
/// shorter diagonal. With `mirror_z` (the grid and the samples must be
/// symmetric about z = 0, with an even z count), the positions are made
/// exactly symmetric before the quads are split, and ties are broken by
/// mirror-invariant keys, so the whole mesh is its own mirror image.
/// Written here rather than calling `fast-surface-nets`
/// because that crate's generic entry point is compiled in this crate
/// (unoptimized in debug builds, where the tests run), and because only
/// the cells along sign-changing edges need visiting.
///
/// Precondition: inside samples have indices in `1..=n-3` on every axis.
fn surface_nets(sdf: &[f32], dims: [u32; 3], mirror_z: bool) -> Nets {
    let g = NetsGrid::new(dims);
    let edges = sign_changing_edges(sdf, &g);
    let (vertex_of, cells) = net_cells(&g, &edges, sdf.len());
    let mut positions = cell_positions(sdf, &g, &cells);
    let mirror = mirror_z.then(|| mirror_map(&g, &cells, &vertex_of));
    if let Some(m) = &mirror {
        symmetrize(&mut positions, m);
    }
    let faces = split_quads(sdf, &g, &edges, &vertex_of, &positions);
    Nets {
        cells,
        mirror,
        positions,
        faces,
    }
}

/// The sample grid of [`surface_nets`]: sizes, index strides per axis and
/// the centre (in sample units) that positions are measured from.
struct NetsGrid {
    n: [usize; 3],
    strides: [usize; 3],
    half: [f64; 3],
}

impl NetsGrid {
    fn new(dims: [u32; 3]) -> NetsGrid {
        let n = dims.map(|d| d as usize);
        NetsGrid {
            n,
            strides: [1, n[0], n[0] * n[1]],
            half: dims.map(|d| (d - 1) as f64 / 2.0),
        }
    }

    /// The four cells around an edge along axis A, counter-clockwise about
    /// +A: min corners s, s - B, s - B - C, s - C with (A, B, C) cyclic.
    fn around(&self, s: usize, axis: usize) -> [usize; 4] {
        let b = self.strides[(axis + 1) % 3];
        let c = self.strides[(axis + 2) % 3];
        [s, s - b, s - b - c, s - c]
    }
}

/// The sign-changing edges (lower sample, axis), in sample order.
fn sign_changing_edges(sdf: &[f32], g: &NetsGrid) -> Vec<(usize, usize)> {
    let [nx, ny, nz] = g.n;
    let nxy = g.strides[2];
    let mut edges: Vec<(usize, usize)> = Vec::new();
    for k in 0..nz - 1 {
        for j in 0..ny - 1 {
            let row = nx * j + nxy * k;
            for s in row..row + nx - 1 {
                let a = sdf[s] < 0.0;
                if a != (sdf[s + 1] < 0.0) {
                    edges.push((s, 0));
                }
                if a != (sdf[s + nx] < 0.0) {
                    edges.push((s, 1));
                }
                if a != (sdf[s + nxy] < 0.0) {
                    edges.push((s, 2));
                }
            }
        }
    }
    edges
}

/// The cells around the edges, numbered in the order first met: returns
/// the vertex of each cell (`u32::MAX` for none, indexed by the cell's min
/// sample) and the cell of each vertex.
fn net_cells(g: &NetsGrid, edges: &[(usize, usize)], samples: usize) -> (Vec<u32>, Vec<usize>) {
    let mut vertex_of = vec![u32::MAX; samples];
    let mut cells = Vec::new();
    for &(s, axis) in edges {
        for c in g.around(s, axis) {
            if vertex_of[c] == u32::MAX {
                vertex_of[c] = cells.len() as u32;
                cells.push(c);
            }
        }
    }
    (vertex_of, cells)
}

/// The vertex of each cell: the mean of the linear zero crossings on its
/// sign-changing edges, in sample units about the grid's centre.
fn cell_positions(sdf: &[f32], g: &NetsGrid, cells: &[usize]) -> Vec<[f64; 3]> {
    let [nx, ny, _] = g.n;
    let nxy = g.strides[2];
    let half = g.half;
    let corner = |c: usize, q: usize| c + (q & 1) + ((q >> 1) & 1) * nx + (q >> 2) * nxy;
    cells
        .iter()
        .map(|&c| {
            let v: [f64; 8] = std::array::from_fn(|q| f64::from(sdf[corner(c, q)]));
            let mut sum = [0.0; 3];
            let mut count = 0.0;
            for [q0, q1] in CUBE_EDGES {
                let (v0, v1) = (v[q0], v[q1]);
                if (v0 < 0.0) != (v1 < 0.0) {
                    let t = v0 / (v0 - v1);
                    for (d, s) in sum.iter_mut().enumerate() {
                        let (a, b) = (((q0 >> d) & 1) as f64, ((q1 >> d) & 1) as f64);
                        *s += a + t * (b - a);
                    }
                    count += 1.0;
                }
            }
            let (i, j, k) = (c % nx, (c / nx) % ny, c / nxy);
            [
                i as f64 - half[0] + sum[0] / count,
                j as f64 - half[1] + sum[1] / count,
                k as f64 - half[2] + sum[2] / count,
            ]
        })
        .collect()
}

/// The mirror partner (about z = 0) of each vertex.
///
/// # Panics
/// When a cell has no mirror cell: the grid was not symmetric (a bug of
/// the caller).
fn mirror_map(g: &NetsGrid, cells: &[usize], vertex_of: &[u32]) -> Vec<u32> {
    let nxy = g.strides[2];
    let nz = g.n[2];
    cells
        .iter()
        .map(|&c| {
            let (ij, k) = (c % nxy, c / nxy);
            let m = vertex_of[ij + (nz - 2 - k) * nxy];
            assert!(
                m != u32::MAX,
                "mirror_z needs a symmetric grid (this is a bug)"
            );
            m
        })
        .collect()
}

/// Two triangles per sign-changing edge: the quad of the four cells around
/// it, oriented with the outside on its normal's side, split along its
/// shorter diagonal (ties broken by mirror-invariant keys).
fn split_quads(
    sdf: &[f32],
    g: &NetsGrid,
    edges: &[(usize, usize)],
    vertex_of: &[u32],
    positions: &[[f64; 3]],
) -> Vec<[u32; 3]> {
    let nxy = g.strides[2];
    let mut faces = Vec::with_capacity(2 * edges.len());
    for &(s, axis) in edges {
        let mut q = g.around(s, axis).map(|c| vertex_of[c]);
        // The quad is counter-clockwise about +A; the outside must be on
        // the side the normal points to.
        if sdf[s + g.strides[axis]] < 0.0 {
            q.reverse();
        }
        let d = |a: u32, b: u32| {
            let (p, r) = (positions[a as usize], positions[b as usize]);
            (p[0] - r[0]).powi(2) + (p[1] - r[1]).powi(2) + (p[2] - r[2]).powi(2)
        };
        // Shorter diagonal; ties by mirror-invariant keys: the midpoint's x
        // and y, then the direction with z seen from the side of the mirror
        // plane the edge is on (so a quad and its mirror image decide
        // alike), sign-normalized.
        let side = {
            let zc = (s / nxy) as f64 - g.half[2] + if axis == 2 { 0.5 } else { 0.0 };
            if zc > 0.0 { 1.0 } else { -1.0 }
        };
        let key = |a: u32, b: u32| {
            let (p, r) = (positions[a as usize], positions[b as usize]);
            let mut dir = [r[0] - p[0], r[1] - p[1], side * (r[2] - p[2])];
            if dir < [0.0; 3] {
                dir = dir.map(|x| -x);
            }
            (-(p[0] + r[0]), -(p[1] + r[1]), dir)
        };
        let (d02, d13) = (d(q[0], q[2]), d(q[1], q[3]));
        let first = if d02 != d13 {
            d02 < d13
        } else {
            key(q[0], q[2]) <= key(q[1], q[3])
        };
        if first {
            faces.push([q[0], q[1], q[2]]);
            faces.push([q[0], q[2], q[3]]);
        } else {
            faces.push([q[1], q[2], q[3]]);
            faces.push([q[1], q[3], q[0]]);
        }
    }
    faces
}

/// Makes positions (centred, so the mirror is z -> -z) exactly symmetric:
/// each vertex and its mirror partner `mirror[v]` move to the average of
/// one and the other's reflection. Exact in floating point: `(a - b) / 2`
/// is the negation of `(b - a) / 2`, and sums commute.
fn symmetrize(p: &mut [[f64; 3]], mirror: &[u32]) {
    for v in 0..p.len() {
        let m = mirror[v] as usize;
        if m < v {
            continue;
        }
        let (a, b) = (p[v], p[m]);
        let x = (a[0] + b[0]) / 2.0;
        let y = (a[1] + b[1]) / 2.0;
        let z = (a[2] - b[2]) / 2.0;
        p[v] = [x, y, z];
        p[m] = [x, y, (b[2] - a[2]) / 2.0];
    }
}

/// The samples to move inside (value -> tiny negative) to remove the
/// critical configurations of the given cubes (by the sample index of
/// their minimum corner):
/// for each configuration, its outside samples of smallest value (ties
/// all), sorted and deduplicated. Taking all configurations at once keeps
/// the fixes equivariant under the grid's symmetries; the caller repeats
/// until none is left (a monotone process: it ends).
fn critical_fixes(sdf: &[f32], dims: [u32; 3], cubes: &[usize]) -> Vec<usize> {
    let nx = dims[0] as usize;
    let nxy = nx * dims[1] as usize;
    let mut fixes: Vec<usize> = Vec::new();
    // The out-samples of a configuration with the smallest value.
    let push_min_out = |ids: &[usize], fixes: &mut Vec<usize>| {
        let mut best = f32::INFINITY;
        for &s in ids {
            if sdf[s] >= 0.0 {
                best = best.min(sdf[s]);
            }
        }
        for &s in ids {
            if sdf[s] >= 0.0 && sdf[s] == best {
                fixes.push(s);
            }
        }
    };
    for &s0 in cubes {
        let c = [
            s0,
            s0 + 1,
            s0 + nx,
            s0 + nx + 1,
            s0 + nxy,
            s0 + nxy + 1,
            s0 + nxy + nx,
            s0 + nxy + nx + 1,
        ];
        let mut ins = [false; 8];
        let mut n_in = 0;
        for q in 0..8 {
            ins[q] = sdf[c[q]] < 0.0;
            n_in += ins[q] as usize;
        }
        if n_in == 0 || n_in == 8 {
            continue;
        }
        // The three faces through corner 0: every square of the grid is a
        // corner-0 face of exactly one cube, which is mixed when the
        // square is (squares on the positive border are all outside).
        for [a, b, cc, d] in [[0, 1, 2, 3], [0, 1, 4, 5], [0, 2, 4, 6]] {
            if ins[a] == ins[d] && ins[b] == ins[cc] && ins[a] != ins[b] {
                push_min_out(&[c[a], c[b], c[cc], c[d]], &mut fixes);
            }
        }
        // Antipodal pair alone inside, or alone outside.
        if n_in == 2 || n_in == 6 {
            let lone = n_in == 2;
            for a in 0..4 {
                if ins[a] == lone && ins[7 - a] == lone {
                    push_min_out(&c, &mut fixes);
                }
            }
        }
    }
    fixes.sort_unstable();
    fixes.dedup();
    fixes
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Repairs a whole grid (all cubes), returns how many samples moved.
    fn make_well_composed(sdf: &mut [f32], dims: [u32; 3]) -> usize {
        let mut cubes = Vec::new();
        for k in 0..dims[2] - 1 {
            for j in 0..dims[1] - 1 {
                for i in 0..dims[0] - 1 {
                    cubes.push((i + dims[0] * (j + dims[1] * k)) as usize);
                }
            }
        }
        let mut moved = 0;
        loop {
            let fixes = critical_fixes(sdf, dims, &cubes);
            if fixes.is_empty() {
                return moved;
            }
            for &s in &fixes {
                sdf[s] = -1e-4;
            }
            moved += fixes.len();
        }
    }

    #[test]
    fn capsule_distance_matches_brute_force() {
        let cap = Prim::capsule([0.0, 0.0, 0.0], [1.0, 0.5, 0.2], 0.3, 0.15);
        let (a, b) = ([0.0, 0.0, 0.0], [1.0, 0.5, 0.2]);
        // The round cone's distance is the distance to the union of balls
        // along the segment (radius linear in the parameter) -- that union
        // is the hull, so sample it densely.
        for p in [
            [0.5, 0.8, -0.1],
            [-0.4, 0.1, 0.0],
            [1.3, 0.7, 0.2],
            [0.5, 0.25, 0.1],
            [0.2, -0.5, 0.6],
        ] {
            let mut best = f64::INFINITY;
            for i in 0..=20000 {
                let t = i as f64 / 20000.0;
                let c = [
                    a[0] + t * (b[0] - a[0]),
                    a[1] + t * (b[1] - a[1]),
                    a[2] + t * (b[2] - a[2]),
                ];
                let r = 0.3 + t * (0.15 - 0.3);
                best = best.min(dot(sub(p, c), sub(p, c)).sqrt() - r);
            }
            // Outside, the union of balls and the hull agree to first order;
            // inside, the minimum over balls is the exact value too.
            assert!(
                (cap.dist(p) - best).abs() < 2e-3,
                "{p:?}: {} vs {best}",
                cap.dist(p)
            );
        }
    }

    #[test]
    fn smooth_min_bounds() {
        for (a, b) in [(0.0, 0.0), (0.1, 0.3), (-1.0, 2.0), (0.5, 0.45)] {
            let s = smin(a, b, 0.2);
            assert!(s <= a.min(b));
            assert!(s >= a.min(b) - 0.05 - 1e-12);
            assert_eq!(s, smin(b, a, 0.2));
        }
        assert_eq!(smin(0.0, 1.0, 0.2), 0.0);
    }

    /// Samples of a grid: -1 at `inside`, 1 elsewhere.
    fn grid_with_inside(dims: [u32; 3], inside: &[[usize; 3]]) -> Vec<f32> {
        let [nx, ny, nz] = dims.map(|d| d as usize);
        let mut sdf = vec![1.0f32; nx * ny * nz];
        for &[i, j, k] in inside {
            sdf[i + nx * (j + ny * k)] = -1.0;
        }
        sdf
    }

    #[test]
    fn well_composed_repair_removes_a_diagonal_pair() {
        // 4x4x3 grid, all outside but two diagonal samples of one square.
        let dims = [4u32, 4, 3];
        let mut sdf = grid_with_inside(dims, &[[1, 1, 1], [2, 2, 1]]);
        let at = |i: usize, j: usize, k: usize| i + 4 * (j + 4 * k);
        sdf[at(2, 1, 1)] = 0.5;
        let moved = make_well_composed(&mut sdf, dims);
        assert_eq!(moved, 1);
        assert!(sdf[at(2, 1, 1)] < 0.0);
        assert_eq!(make_well_composed(&mut sdf, dims), 0);
    }

    /// Meshes a small grid with the crate's own surface nets.
    fn nets_mesh(sdf: &[f32], dims: [u32; 3]) -> Result<ManifoldMesh, crate::mesh::TopologyError> {
        let n = surface_nets(sdf, dims, false);
        ManifoldMesh::new(n.positions, n.faces)
    }

    #[test]
    fn antipodal_pair_is_repaired() {
        let dims = [5u32, 5, 5];
        let mut sdf = grid_with_inside(dims, &[[1, 1, 1], [2, 2, 2]]);
        let moved = make_well_composed(&mut sdf, dims);
        assert!(moved >= 2);
        // Meshing the repaired grid must give a manifold.
        let m = nets_mesh(&sdf, dims).expect("manifold");
        assert_eq!(m.genus(), Some(0));
        assert_eq!(m.components().len(), 1);
    }

    #[test]
    fn unrepaired_antipodal_pair_is_not_manifold() {
        // The reason the repair exists: surface nets alone fails here.
        let dims = [5u32, 5, 5];
        let sdf = grid_with_inside(dims, &[[1, 1, 1], [2, 2, 2]]);
        assert!(nets_mesh(&sdf, dims).is_err());
    }

    #[test]
    fn surface_nets_agrees_with_the_fast_surface_nets_crate() {
        use fast_surface_nets::ndshape::RuntimeShape;
        let model = Model {
            prims: vec![
                Prim::capsule([0.0, 0.0, 0.0], [1.0, 0.3, 0.1], 0.3, 0.2),
                Prim::Torus {
                    c: [0.5, 0.0, 0.0],
                    major: 0.6,
                    minor: 0.15,
                },
            ],
            blend: 0.05,
            mirror_z: false,
        };
        let (grid, mut sdf) = sample(&model, 40);
        // This grid has critical configurations (a thin blend): repair
        // first, or both meshes have non-manifold edges.
        assert!(make_well_composed(&mut sdf, grid.dims) > 0);
        let ours = surface_nets(&sdf, grid.dims, false);
        let mut buf = fast_surface_nets::SurfaceNetsBuffer::default();
        let shape = RuntimeShape::<u32, 3>::new(grid.dims);
        let max = grid.dims.map(|d| d - 1);
        fast_surface_nets::surface_nets(&sdf, &shape, [0; 3], max, &mut buf);
        assert_eq!(ours.positions.len(), buf.positions.len());
        assert_eq!(ours.faces.len() * 3, buf.indices.len());
        // Same vertex set (the crate stores f32 positions).
        let mut a: Vec<[f64; 3]> = ours.positions.clone();
        // The crate's positions are in plain grid units, ours centred.
        let half = grid.dims.map(|d| (d - 1) as f64 / 2.0);
        let mut b: Vec<[f64; 3]> = buf
            .positions
            .iter()
            .map(|p| [0, 1, 2].map(|k| f64::from(p[k]) - half[k]))
            .collect();
        let key = |p: &[f64; 3]| p.map(|c| (c * 1e3).round() as i64);
        a.sort_by_key(key);
        b.sort_by_key(key);
        for (p, q) in a.iter().zip(&b) {
            for k in 0..3 {
                assert!((p[k] - q[k]).abs() < 1e-4, "{p:?} vs {q:?}");
            }
        }
        // Same orientation: both meshes enclose the same positive volume.
        let m1 = ManifoldMesh::new(ours.positions.clone(), ours.faces.clone()).unwrap();
        let m2 = ManifoldMesh::new(
            buf.positions.iter().map(|p| p.map(f64::from)).collect(),
            buf.indices
                .chunks_exact(3)
                .map(|t| [t[0], t[1], t[2]])
                .collect(),
        )
        .unwrap();
        let (v1, v2) = (
            crate::shapes::testutil::volume(&m1),
            crate::shapes::testutil::volume(&m2),
        );
        assert!(v1 > 0.0 && (v1 - v2).abs() < 1e-3 * v1, "{v1} vs {v2}");
        // The capsule lies across the torus's hole and fuses with the tube
        // on both sides: it splits the hole in two.
        assert_eq!(m1.genus(), Some(2));
    }

    #[test]
    fn one_voxel_is_an_outward_octahedron() {
        let dims = [5u32, 5, 5];
        let mut sdf = vec![1.0f32; 125];
        sdf[1 + 5 * (1 + 5)] = -1.0;
        let m = nets_mesh(&sdf, dims).expect("manifold");
        // 8 cells around the sample, 6 quads: a closed octahedron-like
        // surface with 8 vertices, 12 triangles, positive volume.
        assert_eq!(m.num_vertices(), 8);
        assert_eq!(m.num_faces(), 12);
        assert!(crate::shapes::testutil::volume(&m) > 0.0);
    }
}
