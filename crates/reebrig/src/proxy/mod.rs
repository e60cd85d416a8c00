//! A watertight volumetric proxy of any asset, the policy deciding when
//! the pipeline uses it, and the transfer of skin weights from the proxy
//! back to the mesh as read.
//!
//! Real characters are rarely one closed manifold: open necks and sleeves,
//! eyes and teeth as separate pieces, non-manifold edges, overlaps. The
//! seed (section 1.1) assumes one closed orientable surface. The proxy is
//! one: [`build_proxy`] computes the inside of the asset *as a whole* by
//! the generalized winding number (Jacobson et al. 2013), evaluated fast
//! with a triangle hierarchy and a dipole far field (Barill et al. 2018,
//! "Fast winding numbers for soups and clouds"), samples it on a grid of
//! cubic cells ([`ProxyOptions::resolution`] along the longest side) and
//! meshes `w = 1/2` with the crate's surface nets (the well-composed
//! repair of [`crate::shapes`] makes it a closed, outward-oriented
//! manifold; three rounds of tangential relaxation round the triangles).
//! Solid parts smaller than [`ProxyOptions::min_part_fraction`] of the
//! largest (by volume) are dropped.
//!
//! Before meshing, two repairs of the sampled volume:
//! - parts thinner than a cell (no sample inside them: the elephant's
//!   ears are two layers of triangles almost touching) are kept as sheets
//!   about a cell thick ([`ProxyOptions::keep_sheets`], `proxy/sheets.rs`);
//! - small tunnels are closed by membranes ([`ProxyOptions::tunnel_radius`],
//!   `proxy/topology.rs`): parts about a cell thick (a belly fold, a leg
//!   against the body) are sampled with holes, each a spurious handle of
//!   the proxy, a loop of its Reeb graph and, once cut, extra branches of
//!   the skeleton. Nothing is ever joined by it. Near the sheets, tunnels
//!   are closed with twice the radius, unless that encloses a cavity.
//!
//! Why both: on the 26 clean closed shared meshes at 128 cells, the proxy
//! has the mesh's genus on 25 with them and on 17 without (on the 26th,
//! cragl_pjump, the arm touches the body within a cell, which closes a
//! real handle); the farthest vertex of the elephant from its proxy is 5.9
//! cells with them and 18.4 without (ears lost), its 99th percentile 1.3
//! and 11.7 cells.
//!
//! Sampling is adaptive: blocks of 8 cells whose box (grown by half a
//! cell) meets no triangle (separating-axis test) take the trilinear interpolation of
//! their corners (the winding number is harmonic and smooth away from the
//! surface); others are split down to single cells, whose corners are
//! evaluated exactly. Only a band around the surface and a coarse lattice
//! are evaluated (see [`Proxy::samples_evaluated`]). Evaluation runs on
//! rayon; the result does not depend on the thread count.
//!
//! Size: the proxy has about `c * resolution^2` vertices. When it comes
//! out above [`ProxyOptions::vertex_budget`], it is rebuilt once at the
//! resolution scaled by `sqrt(budget / vertices)`: the budget is met by
//! choosing the resolution, not by decimating. Why no decimation: surface
//! nets at a given resolution already gives near-uniform triangles of
//! about a cell, which is what the harmonic field and the contours want;
//! a decimated finer proxy would pay the finer sampling (time grows about
//! as `res^1.8`) to keep details smaller than the coarser cell, which the
//! skeleton does not see; and what bounds the resolution from below is
//! thin parts, which a decimation would not bring back.
//!
//! Above the budget, [`crate::rig()`] samples the winding number of the
//! soup clustered at half a cell (`proxy/cluster.rs`: vertex clustering, the
//! faces kept), not of the soup as read: the tree, the samples and the
//! sheet search then cost O(proxy) instead of O(F) (a 2.7M-vertex scan:
//! 5.2 s for the tree of the soup as read, 0.2 s for the clustered soup).
//!
//! Policy ([`choose_path`], used by `rig` and `reebrig info` alike):
//! under [`ProxyPolicy::Auto`] the proxy is taken when the conditioned
//! mesh is not one clean closed manifold (several components, boundary
//! loops, non-manifold or non-orientable repairs) or has more vertices
//! than the budget.
//!
//! Weight transfer ([`transfer_weights`]): a point takes the weights of
//! its closest point on the proxy surface, the barycentric blend of that
//! triangle's three vertex weight lists, then the 4 largest, normalized,
//! less those below 0.01 (the heat weights' threshold), normalized again.
//! A vertex of a leg lies within about a cell of its own leg's proxy
//! surface and much farther from any other limb's, so it is never bound
//! to another leg (the quadruped test checks it).
//!
//! Knobs:
//! | field | raise it when | lower it when |
//! |---|---|---|
//! | `resolution` | thin parts (fingers, antlers) melt or merge | speed matters more than thin parts |
//! | `min_part_fraction` | floating debris gets its own part | separate solid parts must be kept |
//! | `vertex_budget` | the proxy is too coarse on a large mesh | the skeleton stages are too slow |
//!
//! Cost: O(F log F) for the tree, then about `4.5 res^2` to `6 res^2`
//! winding queries (a band around the surface and a coarse lattice) of
//! O(log F) each; the proxy has about `res^2` vertices (see
//! `benches/proxy.rs` and `examples/proxy_probe.rs`).
//!
//! ```
//! use reebrig::proxy::{build_proxy, ProxyOptions};
//! // An open sphere (three holes): the proxy is one closed surface.
//! let m = reebrig::shapes::sphere_with_holes(3, 3);
//! let opts = ProxyOptions { resolution: 32, ..ProxyOptions::default() };
//! let p = build_proxy(m.positions(), m.faces(), &opts).unwrap();
//! assert!(p.mesh.is_closed());
//! assert_eq!(p.mesh.components().len(), 1);
//! assert_eq!(p.mesh.genus(), Some(0));
//! ```

pub(crate) mod cluster;
mod sheets;
mod topology;

use crate::mesh::{Conditioned, ManifoldMesh, vec3};
use crate::skeleton::JointId;
use crate::spatial::Bvh;
use rayon::prelude::*;
use serde::Serialize;

/// How the proxy is built.
#[derive(Clone, Debug, PartialEq)]
pub struct ProxyOptions {
    /// Grid cells along the longest side of the bounding box (at least 8).
    /// Default: 128.
    pub resolution: u32,
    /// Far-field accuracy of the fast winding number: a cluster of
    /// triangles is replaced by its dipole when the query is farther than
    /// `beta` times its radius. Default: 2.0 (Barill et al.).
    pub beta: f64,
    /// Solid parts with less than this fraction of the largest part's
    /// volume are dropped. Default: 0.05.
    pub min_part_fraction: f64,
    /// Most proxy vertices; also the mesh size above which
    /// [`ProxyPolicy::Auto`] takes the proxy. 0: no budget. Default: 100 000.
    pub vertex_budget: usize,
    /// Tunnels of the sampled volume that a morphological closing of this
    /// many cells closes get a membrane before meshing (spurious handles
    /// from parts about a cell thick; nothing is ever joined, see
    /// `proxy/topology.rs`). 0 turns it off. Default: 1.
    pub tunnel_radius: u32,
    /// Parts thinner than a cell (no sample inside them) are kept as
    /// sheets about a cell thick instead of vanishing or leaving holes
    /// (`proxy/sheets.rs`). Default: true.
    pub keep_sheets: bool,
}

impl Default for ProxyOptions {
    fn default() -> Self {
        ProxyOptions {
            resolution: 128,
            beta: 2.0,
            min_part_fraction: 0.05,
            vertex_budget: 100_000,
            tunnel_radius: 1,
            keep_sheets: true,
        }
    }
}

/// Why no proxy could be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ProxyError {
    /// The soup has no triangle.
    #[error("the mesh has no triangle to build a proxy from")]
    Empty,
    /// No grid sample lies inside (a flat sheet, or a part thinner than a
    /// cell everywhere); raise the resolution or rig the mesh directly.
    #[error(
        "no volume: no grid sample is inside the mesh at resolution {resolution} (flat or open sheet?); raise the proxy resolution or use --proxy never"
    )]
    NoVolume {
        /// The resolution tried.
        resolution: u32,
    },
}

/// The proxy: a closed, manifold, outward-oriented surface of the asset's
/// volume, and how it was made.
#[derive(Clone, Debug)]
pub struct Proxy {
    /// The proxy surface (closed, manifold, outward; one component per
    /// solid part kept).
    pub mesh: ManifoldMesh,
    /// Grid cell edge, world units.
    pub cell: f64,
    /// The resolution used (after the budget).
    pub resolution: u32,
    /// Grid samples per axis.
    pub dims: [u32; 3],
    /// Winding numbers evaluated exactly (the rest interpolated).
    pub samples_evaluated: usize,
    /// Solid parts dropped as too small.
    pub parts_dropped: usize,
    /// Samples moved inside by the well-composedness repair.
    pub repaired: usize,
    /// Samples made inside to close small tunnels
    /// ([`ProxyOptions::tunnel_radius`]).
    pub tunnels_closed: usize,
    /// Samples made inside to keep parts thinner than a cell
    /// ([`ProxyOptions::keep_sheets`]).
    pub sheet_samples: usize,
    /// The hierarchy over the proxy's triangles (closest points).
    pub(crate) tree: Bvh,
}

impl Proxy {
    /// Distance from `p` to the proxy surface.
    pub fn distance(&self, p: [f64; 3]) -> f64 {
        self.tree.closest(p).map_or(f64::INFINITY, |c| c.distance)
    }
}

/// Builds the proxy of the soup `faces` over `positions` (#V by 3, #F by
/// 3, indices in range).
///
/// # Errors
/// [`ProxyError::Empty`] without triangles, [`ProxyError::NoVolume`] when
/// nothing is inside.
pub fn build_proxy(
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    opts: &ProxyOptions,
) -> Result<Proxy, ProxyError> {
    let tree = Bvh::new(positions, faces);
    build_proxy_with(&tree, positions, faces, opts)
}

/// [`build_proxy`] with the hierarchy of the soup already built.
pub(crate) fn build_proxy_with(
    tree: &Bvh,
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    opts: &ProxyOptions,
) -> Result<Proxy, ProxyError> {
    if faces.is_empty() {
        return Err(ProxyError::Empty);
    }
    let used: Vec<[f64; 3]> = faces
        .iter()
        .flat_map(|t| t.map(|i| positions[i as usize]))
        .collect();
    let (lo, hi) = crate::mesh::bounding_box(&used).ok_or(ProxyError::Empty)?;
    let mut resolution = opts.resolution.max(8);
    let mut proxy = proxy_at(tree, lo, hi, resolution, opts)?;
    let n = proxy.mesh.num_vertices();
    if n > opts.vertex_budget && opts.vertex_budget > 0 {
        let scaled = (resolution as f64 * (opts.vertex_budget as f64 / n as f64).sqrt()) as u32;
        resolution = scaled.max(8);
        proxy = proxy_at(tree, lo, hi, resolution, opts)?;
    }
    Ok(proxy)
}

/// One proxy at one resolution.
fn proxy_at(
    tree: &Bvh,
    lo: [f64; 3],
    hi: [f64; 3],
    resolution: u32,
    opts: &ProxyOptions,
) -> Result<Proxy, ProxyError> {
    let grid = sample_winding(tree, lo, hi, resolution, opts.beta);
    if !grid.sdf.iter().any(|&v| v < 0.0) {
        return Err(ProxyError::NoVolume { resolution });
    }
    let mut grid = grid;
    let mut inside: Vec<bool> = grid.sdf.iter().map(|&v| v < 0.0).collect();
    let mut sheet_samples = 0;
    let mut sheet_zone = None;
    if opts.keep_sheets {
        let lattice = sheets::Lattice {
            centre: grid.centre,
            cell: grid.cell,
            dims: grid.dims,
        };
        let marked = sheets::sheet_samples(tree.triangles(), &inside, &lattice);
        sheet_samples = marked.len();
        for &s in &marked {
            inside[s] = true;
            grid.sdf[s] = -0.05;
        }
        sheet_zone = sheets::zone(&marked, grid.dims, SHEET_ZONE);
    }
    let mut tunnels_closed =
        topology::close_tunnels(&mut inside, grid.dims, opts.tunnel_radius, None);
    // Where a sheet meets a thick part, its cells join it at a few places
    // a couple of cells apart: close those tunnels with twice the radius
    // (there only: elsewhere it would close real small handles, such as
    // the pig's).
    // Kept only when it encloses no new cavity: a cavity's wall would be
    // dropped with it, leaving the vertices around it far from the proxy.
    // All of it on the box around the zone (a cavity there is counted in
    // the box: one open only beyond it counts too, which errs on the side
    // of leaving the wider closing out).
    let radius = 2 * opts.tunnel_radius;
    if let Some(zone) = &sheet_zone
        && let Some(b) = topology::SubBox::around(zone, grid.dims, 2 * radius as usize + 2)
    {
        let before = b.crop(&inside, grid.dims);
        let mut wider = before.clone();
        let only = b.crop(zone, grid.dims);
        let added = topology::close_tunnels(&mut wider, b.dims, radius, Some(&only));
        if added > 0 && topology::enclosed(&wider, b.dims) <= topology::enclosed(&before, b.dims) {
            b.paste(&wider, &mut inside, grid.dims);
            tunnels_closed += added;
        }
    }
    if tunnels_closed > 0 {
        for (v, &i) in grid.sdf.iter_mut().zip(&inside) {
            if i && *v >= 0.0 {
                *v = -0.05;
            }
        }
    }
    let meshed = crate::shapes::mesh_grid(grid.sdf, grid.dims, grid.centre, grid.cell, false);
    let (mesh, parts_dropped) = keep_parts(meshed.mesh, opts.min_part_fraction);
    let tree = Bvh::new(mesh.positions(), mesh.faces());
    Ok(Proxy {
        mesh,
        cell: grid.cell,
        resolution,
        dims: grid.dims,
        samples_evaluated: grid.evaluated,
        parts_dropped,
        repaired: meshed.repaired,
        tunnels_closed,
        sheet_samples,
        tree,
    })
}

/// Samples of `1/2 - |w|` on a grid (the absolute value: an open mesh
/// whose faces point inwards has `w` near -1 inside) (cell units do not matter to surface
/// nets: only signs and the linear crossing).
struct Sampled {
    sdf: Vec<f32>,
    dims: [u32; 3],
    centre: [f64; 3],
    cell: f64,
    evaluated: usize,
}

/// Cells (26-steps) around the sheet samples where tunnels are closed
/// with twice [`ProxyOptions::tunnel_radius`].
const SHEET_ZONE: usize = 4;

/// Blocks whose box grown by this many cells meets no triangle are
/// interpolated.
const MARGIN: f64 = 0.5;

/// Cells per side of the top-level sampling blocks.
const BLOCK: u32 = 8;

/// An axis-aligned block of samples `o ..= o + s` (s >= 1 per axis).
#[derive(Clone, Copy)]
struct Block {
    o: [u32; 3],
    s: [u32; 3],
}

/// The sample lattice: sample `(i, j, k)` sits at `centre + ((i, j, k) -
/// half) * cell`, index `i + nx * (j + ny * k)`.
struct Lattice {
    centre: [f64; 3],
    cell: f64,
    dims: [u32; 3],
    half: [f64; 3],
}

impl Lattice {
    /// Coordinate `k` (0 = x) of the samples with index `i` on that axis.
    fn coord(&self, k: usize, i: u32) -> f64 {
        self.centre[k] + (i as f64 - self.half[k]) * self.cell
    }

    /// The flat index of sample `(i, j, k)`.
    fn at(&self, i: u32, j: u32, k: u32) -> usize {
        let [nx, ny, _] = self.dims.map(|d| d as usize);
        i as usize + nx * (j as usize + ny * k as usize)
    }

    /// The position of the sample of flat index `s`.
    fn point(&self, s: usize) -> [f64; 3] {
        let [nx, ny, _] = self.dims.map(|d| d as usize);
        let (i, j, k) = (s % nx, (s / nx) % ny, s / (nx * ny));
        [
            self.coord(0, i as u32),
            self.coord(1, j as u32),
            self.coord(2, k as u32),
        ]
    }

    /// The flat index of corner `q` (bit `a` set: the far side on axis `a`)
    /// of a block.
    fn corner(&self, b: &Block, q: u32) -> usize {
        let c = [0, 1, 2].map(|a| b.o[a] + ((q >> a) & 1) * b.s[a]);
        self.at(c[0], c[1], c[2])
    }
}

/// Samples `1/2 - |w|` of the winding number of `tree` on the grid covering
/// `lo..hi` with `resolution` cells along the longest side, adaptively (see
/// the module doc): exact at the corners of blocks down to single cells near
/// the surface, trilinear inside blocks that meet no triangle.
fn sample_winding(tree: &Bvh, lo: [f64; 3], hi: [f64; 3], resolution: u32, beta: f64) -> Sampled {
    let crate::shapes::Grid { centre, cell, dims } =
        crate::shapes::Grid::covering(lo, hi, resolution);
    let grid = Lattice {
        centre,
        cell,
        dims,
        half: dims.map(|d| (d - 1) as f64 / 2.0),
    };
    let total = dims.iter().map(|&d| d as usize).product();
    let mut val = vec![0.0f64; total];
    let mut exact = vec![false; total];
    let (interpolated, evaluated) =
        evaluate_near_surface(tree, &grid, beta, top_blocks(dims), &mut val, &mut exact);
    interpolate(&grid, &interpolated, &mut val, &exact);
    Sampled {
        sdf: level_set(&val, dims),
        dims,
        centre,
        cell,
        evaluated,
    }
}

/// The top-level blocks of [`BLOCK`] cells per side (smaller at the far
/// sides) tiling the grid, z slowest.
fn top_blocks(dims: [u32; 3]) -> Vec<Block> {
    let starts = |n: u32| {
        (0..n - 1)
            .step_by(BLOCK as usize)
            .map(move |o| (o, BLOCK.min(n - 1 - o)))
    };
    let mut blocks = Vec::new();
    for (k, sk) in starts(dims[2]) {
        for (j, sj) in starts(dims[1]) {
            for (i, si) in starts(dims[0]) {
                blocks.push(Block {
                    o: [i, j, k],
                    s: [si, sj, sk],
                });
            }
        }
    }
    blocks
}

/// Evaluates the winding number exactly at the corners of `blocks`, then
/// splits every block whose box (grown by [`MARGIN`] cells) meets a
/// triangle, level by level down to single cells. Writes `val` and `exact`
/// at the evaluated samples; returns the blocks left to interpolate and the
/// number of samples evaluated.
fn evaluate_near_surface(
    tree: &Bvh,
    grid: &Lattice,
    beta: f64,
    mut blocks: Vec<Block>,
    val: &mut [f64],
    exact: &mut [bool],
) -> (Vec<Block>, usize) {
    let mut queued = vec![false; val.len()];
    let mut interpolated: Vec<Block> = Vec::new();
    let mut evaluated = 0;
    while !blocks.is_empty() {
        let mut need = Vec::new();
        for b in &blocks {
            for q in 0..8u32 {
                let s = grid.corner(b, q);
                if !queued[s] {
                    queued[s] = true;
                    need.push(s);
                }
            }
        }
        let values: Vec<f64> = need
            .par_iter()
            .map(|&s| tree.winding(grid.point(s), beta).abs())
            .collect();
        evaluated += need.len();
        for (&s, &v) in need.iter().zip(&values) {
            val[s] = v;
            exact[s] = true;
        }
        let mut next = Vec::new();
        for b in &blocks {
            if b.s.iter().all(|&s| s <= 1) {
                continue;
            }
            let blo = [0, 1, 2].map(|a| grid.coord(a, b.o[a]) - MARGIN * grid.cell);
            let bhi = [0, 1, 2].map(|a| grid.coord(a, b.o[a] + b.s[a]) + MARGIN * grid.cell);
            if tree.any_in_box(blo, bhi) {
                split(b, &mut next);
            } else {
                interpolated.push(*b);
            }
        }
        blocks = next;
    }
    (interpolated, evaluated)
}

/// Appends the halves of a block along every axis longer than one cell (up
/// to 8 blocks, z slowest).
fn split(b: &Block, out: &mut Vec<Block>) {
    let halves = |a: usize| -> Vec<(u32, u32)> {
        let (o, s) = (b.o[a], b.s[a]);
        if s > 1 {
            vec![(o, s / 2), (o + s / 2, s - s / 2)]
        } else {
            vec![(o, s)]
        }
    };
    for &(ok, sk) in &halves(2) {
        for &(oj, sj) in &halves(1) {
            for &(oi, si) in &halves(0) {
                out.push(Block {
                    o: [oi, oj, ok],
                    s: [si, sj, sk],
                });
            }
        }
    }
}

/// Fills the samples of each block not evaluated exactly with the trilinear
/// interpolation of the block's corners.
fn interpolate(grid: &Lattice, blocks: &[Block], val: &mut [f64], exact: &[bool]) {
    for b in blocks {
        let c: [f64; 8] = std::array::from_fn(|q| val[grid.corner(b, q as u32)]);
        for k in b.o[2]..=b.o[2] + b.s[2] {
            let z = (k - b.o[2]) as f64 / b.s[2] as f64;
            for j in b.o[1]..=b.o[1] + b.s[1] {
                let y = (j - b.o[1]) as f64 / b.s[1] as f64;
                for i in b.o[0]..=b.o[0] + b.s[0] {
                    let s = grid.at(i, j, k);
                    if exact[s] {
                        continue;
                    }
                    let x = (i - b.o[0]) as f64 / b.s[0] as f64;
                    let lerp = |a: f64, b: f64, t: f64| a + (b - a) * t;
                    let c00 = lerp(c[0], c[1], x);
                    let c10 = lerp(c[2], c[3], x);
                    let c01 = lerp(c[4], c[5], x);
                    let c11 = lerp(c[6], c[7], x);
                    val[s] = lerp(lerp(c00, c10, y), lerp(c01, c11, y), z);
                }
            }
        }
    }
}

/// The surface nets input of the winding numbers `val`: `0.501 - w`,
/// forced outside on the border samples.
fn level_set(val: &[f64], dims: [u32; 3]) -> Vec<f32> {
    let [nx, ny, nz] = dims.map(|d| d as usize);
    // The level 1/2 + 1e-3: a sample exactly on a flat sheet sees 1/2 up
    // to rounding and must not count as inside.
    let mut sdf: Vec<f32> = val.iter().map(|&w| (0.501 - w) as f32).collect();
    // Surface nets' precondition: samples with index 0, n-2 or n-1 on some
    // axis are outside (the padding keeps the asset away from them).
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let border = |x: usize, n: usize| x == 0 || x + 2 >= n;
                if border(i, nx) || border(j, ny) || border(k, nz) {
                    let s = i + nx * (j + ny * k);
                    sdf[s] = sdf[s].max(0.5);
                }
            }
        }
    }
    sdf
}

/// Drops the components with less than `fraction` of the largest
/// component's enclosed volume; returns the mesh and the number dropped.
fn keep_parts(mesh: ManifoldMesh, fraction: f64) -> (ManifoldMesh, usize) {
    let nc = mesh.components().len();
    if nc <= 1 {
        return (mesh, 0);
    }
    let comp = mesh.component_ids();
    let mut volume = vec![0.0f64; nc];
    for t in mesh.faces() {
        let [a, b, c] = t.map(|i| mesh.positions()[i as usize]);
        volume[comp[t[0] as usize] as usize] += vec3::dot(a, vec3::cross(b, c)) / 6.0;
    }
    let largest = volume.iter().cloned().fold(0.0, f64::max);
    let keep: Vec<bool> = volume.iter().map(|&v| v >= fraction * largest).collect();
    let dropped = keep.iter().filter(|k| !**k).count();
    if dropped == 0 {
        return (mesh, 0);
    }
    let mut new_id = vec![u32::MAX; mesh.num_vertices()];
    let mut positions = Vec::new();
    for (v, p) in mesh.positions().iter().enumerate() {
        if keep[comp[v] as usize] {
            new_id[v] = positions.len() as u32;
            positions.push(*p);
        }
    }
    let faces: Vec<[u32; 3]> = mesh
        .faces()
        .iter()
        .filter(|t| keep[comp[t[0] as usize] as usize])
        .map(|t| t.map(|i| new_id[i as usize]))
        .collect();
    let mesh = ManifoldMesh::new(positions, faces)
        .expect("whole components of a manifold are a manifold (this is a bug)");
    (mesh, dropped)
}

/// Each point of `points` takes the weights of its closest point on the
/// proxy surface: the barycentric blend of the weight lists of that
/// triangle's vertices (`proxy_weights` is #V of the proxy), merged, the
/// 4 largest kept and normalized to sum 1. #points lists out.
pub fn transfer_weights(
    proxy: &Proxy,
    proxy_weights: &[Vec<(JointId, f64)>],
    points: &[[f64; 3]],
) -> Vec<Vec<(JointId, f64)>> {
    points
        .par_iter()
        .map(|&p| weights_at(proxy, proxy_weights, p))
        .collect()
}

/// The transferred weights at one point (see [`transfer_weights`]).
pub(crate) fn weights_at(
    proxy: &Proxy,
    proxy_weights: &[Vec<(JointId, f64)>],
    p: [f64; 3],
) -> Vec<(JointId, f64)> {
    weights_near(proxy, proxy_weights, p, &mut None)
}

/// [`weights_at`] with a hint for the closest-point search (the same
/// answer, faster when `hint` was found for a point near `p`; it is
/// replaced by this point's).
pub(crate) fn weights_near(
    proxy: &Proxy,
    proxy_weights: &[Vec<(JointId, f64)>],
    p: [f64; 3],
    hint: &mut Option<u32>,
) -> Vec<(JointId, f64)> {
    let Some(c) = proxy.tree.closest_near(p, *hint) else {
        return vec![(JointId(0), 1.0)];
    };
    *hint = Some(c.slot);
    let t = proxy.mesh.faces()[c.face as usize];
    // Merged on the stack (a vertex of the proxy has a few joints), then
    // one list of at most 4 is allocated.
    let mut merged = [(JointId(0), 0.0f64); 16];
    let mut spill: Vec<(JointId, f64)> = Vec::new();
    let mut len = 0;
    for (k, &v) in t.iter().enumerate() {
        for &(j, w) in &proxy_weights[v as usize] {
            let add = w * c.bary[k];
            if let Some(e) = merged[..len].iter_mut().find(|e| e.0 == j) {
                e.1 += add;
            } else if let Some(e) = spill.iter_mut().find(|e| e.0 == j) {
                e.1 += add;
            } else if len < merged.len() {
                merged[len] = (j, add);
                len += 1;
            } else {
                spill.push((j, add));
            }
        }
    }
    let mut kept = 0;
    for i in 0..len {
        if merged[i].1 > 0.0 {
            merged[kept] = merged[i];
            kept += 1;
        }
    }
    let row_slice: &mut [(JointId, f64)] = if spill.is_empty() {
        &mut merged[..kept]
    } else {
        spill.splice(0..0, merged[..kept].iter().copied());
        spill.retain(|e| e.1 > 0.0);
        &mut spill[..]
    };
    row_slice.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    let mut row = row_slice[..row_slice.len().min(4)].to_vec();
    let total: f64 = row.iter().map(|e| e.1).sum();
    if total <= 0.0 || !total.is_finite() {
        // The closest vertex's first joint.
        let v = t[c
            .bary
            .iter()
            .enumerate()
            .fold(0, |b, (k, &x)| if x > c.bary[b] { k } else { b })];
        let j = proxy_weights[v as usize]
            .first()
            .map(|e| e.0)
            .unwrap_or(JointId(0));
        return vec![(j, 1.0)];
    }
    for e in &mut row {
        e.1 /= total;
    }
    // The heat weights' own threshold, once more after the blend: a
    // proxy vertex's smallest weight times a small barycentric
    // coordinate would otherwise survive (about 2e-3 on another leg where
    // the proxy of a clustered soup joins two legs).
    if row.len() > 1 {
        row.retain(|e| e.1 >= TRANSFER_MIN);
        let total: f64 = row.iter().map(|e| e.1).sum();
        for e in &mut row {
            e.1 /= total;
        }
    }
    row.sort_by_key(|e| e.0);
    row
}

/// Transferred weights below this are dropped (then the rest normalized),
/// as [`crate::skin::heat::HeatWeightOptions::threshold`] does on the proxy.
const TRANSFER_MIN: f64 = 0.01;

/// When the pipeline builds the skeleton on a proxy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum ProxyPolicy {
    /// When the conditioned mesh is not one clean closed manifold, or is
    /// above the vertex budget.
    #[default]
    Auto,
    /// Always.
    Always,
    /// Never (the skeleton is built on the largest component as it is).
    Never,
}

/// What the proxy path does with small separate pieces (eyes, teeth,
/// buttons: components of the conditioned mesh whose bounding-box
/// diagonal is below [`crate::rig::RigOptions::piece_size`] of the whole).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum Pieces {
    /// Part of the proxy's volume; each piece moves rigidly with the
    /// weights of the proxy surface point closest to its centroid.
    #[default]
    Attach,
    /// Left out of the proxy; bound rigidly to the root joint.
    Ignore,
}

/// Which path the pipeline takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum PathKind {
    /// The skeleton is built on the conditioned mesh itself.
    Direct,
    /// The skeleton is built on a [`Proxy`], the weights transferred.
    Proxy,
}

impl PathKind {
    /// "direct" or "proxy".
    pub fn name(self) -> &'static str {
        match self {
            PathKind::Direct => "direct",
            PathKind::Proxy => "proxy",
        }
    }
}

/// The path taken and why.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct RigPath {
    /// The path.
    pub kind: PathKind,
    /// Why, in words (for the summary, `reebrig info` and the logs).
    pub reason: String,
}

/// Decides the path for a conditioned mesh: the one source of truth for
/// `rig` and `reebrig info`. `budget` is [`ProxyOptions::vertex_budget`]
/// (0: no budget).
pub fn choose_path(c: &Conditioned, policy: ProxyPolicy, budget: usize) -> RigPath {
    let direct = |reason: String| RigPath {
        kind: PathKind::Direct,
        reason,
    };
    let proxy = |reason: String| RigPath {
        kind: PathKind::Proxy,
        reason,
    };
    match policy {
        ProxyPolicy::Always => return proxy("--proxy always".into()),
        ProxyPolicy::Never => return direct("--proxy never".into()),
        ProxyPolicy::Auto => {}
    }
    let m = &c.mesh;
    let r = &c.report;
    let mut why = Vec::new();
    if m.components().len() > 1 {
        why.push(format!("{} components", m.components().len()));
    }
    if !m.boundary_loops().is_empty() {
        why.push(format!("{} boundary loop(s)", m.boundary_loops().len()));
    }
    if r.non_manifold_edges > 0 || r.faces_detached > 0 {
        why.push(format!("{} non-manifold edge(s)", r.non_manifold_edges));
    }
    if r.vertices_split > 0 {
        why.push(format!("{} non-manifold vertex split(s)", r.vertices_split));
    }
    if r.non_orientable_pieces > 0 || r.orientation_cuts > 0 {
        why.push("non-orientable parts cut".into());
    }
    if budget > 0 && m.num_vertices() > budget {
        why.push(format!(
            "{} vertices above the budget of {budget}",
            m.num_vertices()
        ));
    }
    if why.is_empty() {
        direct(format!(
            "one clean closed manifold of {} vertices",
            m.num_vertices()
        ))
    } else {
        proxy(why.join(", "))
    }
}

#[cfg(test)]
mod tests;
