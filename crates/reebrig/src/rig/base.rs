//! The stages that do not depend on the source: condition and proxy.
//!
//! Every pass of the pipeline (the first one, the rerun from the head, a
//! probe) shares one [`Base`]: the conditioned mesh as read, its map from
//! the vertices as read, the path ([`choose_path`]), the small separate
//! pieces, and on the proxy path the proxy and the tree of the soup it was
//! built from.

use super::{RigError, RigOptions, Stage, Timer};
use crate::field::distance::EdgeGraph;
use crate::mesh::{Conditioned, ManifoldMesh, RawMesh, condition, vec3};
use crate::proxy::{PathKind, Pieces, Proxy, ProxyPolicy, RigPath, build_proxy_with, choose_path};
use crate::skin::bind::MeshCache;
use crate::spatial::{Bvh, CrossingGrid};
use std::collections::HashMap;
use std::sync::{Mutex, OnceLock};

/// The source-independent results of one rig: the condition and proxy
/// stages.
#[derive(Debug)]
pub(crate) struct Base {
    /// The conditioned mesh as read.
    pub conditioned: Conditioned,
    /// Raw vertex -> conditioned vertex (#V raw; `u32::MAX` when it has none).
    pub raw_map: Vec<u32>,
    /// The path taken and why.
    pub path: RigPath,
    /// Per component of the conditioned mesh: whether it is a small piece.
    pub pieces: Vec<bool>,
    /// Above the proxy's vertex budget: the feature points are searched on
    /// the proxy itself.
    pub large: bool,
    /// The proxy (proxy path only).
    pub proxy: Option<Proxy>,
    /// The tree of the soup the proxy was built from (proxy path only).
    soup_tree: Option<Bvh>,
    /// The tree of the conditioned mesh (direct path), built on first use.
    own_tree: OnceLock<Bvh>,
    /// On the direct path with a closed conditioned mesh, its crossing
    /// grid (the inside test), built on first use.
    own_grid: OnceLock<Option<CrossingGrid>>,
    /// The edge graph of [`Base::mesh`], built on first use (every pass's
    /// features and boundary values read it).
    graph: OnceLock<EdgeGraph>,
    /// The edge graph of the conditioned mesh on the proxy path, built on
    /// first use.
    conditioned_graph: OnceLock<EdgeGraph>,
    /// What the bone-heat skin computes from the mesh as read alone (the
    /// weld, the coarse domain), kept across skeletons and runs.
    pub skin_cache: Mutex<MeshCache>,
    /// The warnings of these stages, first in every pass's list.
    pub warnings: Vec<String>,
    /// Seconds of the condition and proxy stages.
    pub timings: Vec<(Stage, f64)>,
}

impl Base {
    /// The mesh the skeleton is built on: the proxy, else the conditioned mesh.
    pub fn mesh(&self) -> &ManifoldMesh {
        match &self.proxy {
            Some(p) => &p.mesh,
            None => &self.conditioned.mesh,
        }
    }

    /// The tree that answers "inside the mesh as read" by the fast winding
    /// number: the original soup's on the proxy path, else the conditioned
    /// mesh's (the embedding asks it a few hundred times).
    pub fn tree(&self) -> &Bvh {
        match &self.soup_tree {
            Some(t) => t,
            None => self.own_tree.get_or_init(|| {
                let m = &self.conditioned.mesh;
                Bvh::new(m.positions(), m.faces())
            }),
        }
    }

    /// The edge graph of [`Base::mesh`].
    pub fn graph(&self) -> &EdgeGraph {
        self.graph.get_or_init(|| EdgeGraph::new(self.mesh()))
    }

    /// The edge graph of the conditioned mesh (on the direct path, that of
    /// [`Base::mesh`]).
    pub fn conditioned_graph(&self) -> &EdgeGraph {
        match &self.proxy {
            None => self.graph(),
            Some(_) => self
                .conditioned_graph
                .get_or_init(|| EdgeGraph::new(&self.conditioned.mesh)),
        }
    }

    /// The parts a [`super::Rig`] holds: the conditioned mesh, the path and
    /// the proxy.
    pub fn into_parts(self) -> (Conditioned, RigPath, Option<Proxy>) {
        (self.conditioned, self.path, self.proxy)
    }

    /// Whether a point is inside the mesh as read: winding number above
    /// 1/2. On the direct path with a closed conditioned mesh the winding
    /// number is an integer, counted exactly by ray crossings (a grid built
    /// in one pass, where the fast winding number's tree cost more than
    /// the few hundred queries); else the fast winding number.
    pub fn inside(&self, p: [f64; 3]) -> bool {
        if self.soup_tree.is_none() {
            let grid = self.own_grid.get_or_init(|| {
                let m = &self.conditioned.mesh;
                m.is_closed()
                    .then(|| CrossingGrid::new(m.positions(), m.faces()))
            });
            if let Some(g) = grid {
                return g.winding(p) > 0;
            }
        }
        self.tree().winding(p, 2.0) > 0.5
    }
}

/// Runs the condition and proxy stages.
///
/// # Errors
/// [`RigError::Condition`]; [`RigError::Proxy`] when the proxy fails under
/// [`ProxyPolicy::Always`] (under `Auto` the direct path is taken, with a
/// warning).
pub(crate) fn build_base(
    raw: &RawMesh,
    opts: &RigOptions,
    progress: &mut dyn FnMut(Stage),
) -> Result<Base, RigError> {
    let mut timer = Timer::new();
    progress(Stage::Condition);
    let conditioned = condition(raw, &opts.condition)?;
    let raw_map = raw_to_conditioned(raw, &conditioned);
    timer.lap(Stage::Condition);

    let path = choose_path(&conditioned, opts.proxy, opts.proxy_options.vertex_budget);
    let pieces = find_pieces(&conditioned.mesh, opts.piece_size);
    // Above the vertex budget the proxy's soup is clustered and the feature
    // points are searched on the proxy.
    let large = path.kind == PathKind::Proxy
        && opts.proxy_options.vertex_budget > 0
        && conditioned.mesh.num_vertices() > opts.proxy_options.vertex_budget;
    let mut base = Base {
        conditioned,
        raw_map,
        path,
        pieces,
        large,
        proxy: None,
        soup_tree: None,
        own_tree: OnceLock::new(),
        own_grid: OnceLock::new(),
        graph: OnceLock::new(),
        conditioned_graph: OnceLock::new(),
        skin_cache: Mutex::default(),
        warnings: Vec::new(),
        timings: Vec::new(),
    };
    if base.path.kind == PathKind::Proxy {
        progress(Stage::Proxy);
        proxy_stage(&mut base, opts)?;
        timer.lap(Stage::Proxy);
    }
    base.timings = timer.into_timings();
    Ok(base)
}

/// The proxy stage: builds the proxy of the conditioned soup (pieces left
/// out under [`Pieces::Ignore`]; above the budget, of the soup clustered at
/// a fraction of the proxy's cell), or falls back to the direct path.
fn proxy_stage(base: &mut Base, opts: &RigOptions) -> Result<(), RigError> {
    let cm = &base.conditioned.mesh;
    let comp = cm.component_ids();
    let faces: Vec<[u32; 3]> = match opts.pieces {
        Pieces::Attach => cm.faces().to_vec(),
        Pieces::Ignore => cm
            .faces()
            .iter()
            .copied()
            .filter(|t| !base.pieces[comp[t[0] as usize] as usize])
            .collect(),
    };
    let clustered = base.large.then(|| {
        let cell =
            crate::proxy::cluster::cell_for(cm.positions(), &faces, opts.proxy_options.resolution);
        crate::proxy::cluster::cluster(cm.positions(), &faces, cell)
    });
    let (positions, faces) = match &clustered {
        Some(c) => (&c.positions[..], &c.faces[..]),
        None => (cm.positions(), &faces[..]),
    };
    let tree = Bvh::new(positions, faces);
    match build_proxy_with(&tree, positions, faces, &opts.proxy_options) {
        Ok(p) => {
            base.warnings.push(format!(
                "proxy path ({}): skeleton built on a {}-vertex proxy (resolution {})",
                base.path.reason,
                p.mesh.num_vertices(),
                p.resolution
            ));
            base.proxy = Some(p);
            base.soup_tree = Some(tree);
        }
        Err(e) if opts.proxy == ProxyPolicy::Auto => {
            base.warnings
                .push(format!("{e}; falling back to the direct path"));
            base.path = RigPath {
                kind: PathKind::Direct,
                reason: format!("{} (proxy failed: {e})", base.path.reason),
            };
        }
        Err(e) => return Err(e.into()),
    }
    Ok(())
}

/// Raw vertex -> conditioned vertex (`u32::MAX` when it has none).
fn raw_to_conditioned(raw: &RawMesh, c: &Conditioned) -> Vec<u32> {
    let mut map = vec![u32::MAX; raw.positions.len()];
    for (new, &old) in c.original_vertex.iter().enumerate() {
        if (old as usize) < map.len() && map[old as usize] == u32::MAX {
            map[old as usize] = new as u32;
        }
    }
    // Vertices the conditioning dropped (unused, or welded away) find a
    // conditioned vertex at their position; most meshes have none.
    if !map.contains(&u32::MAX) {
        return map;
    }
    let key = |p: [f64; 3]| p.map(f64::to_bits);
    let mut by_pos: HashMap<[u64; 3], u32> = HashMap::new();
    for (new, p) in c.mesh.positions().iter().enumerate() {
        by_pos.entry(key(*p)).or_insert(new as u32);
    }
    for (r, m) in map.iter_mut().enumerate() {
        if *m == u32::MAX
            && let Some(&n) = by_pos.get(&key(raw.positions[r]))
        {
            *m = n;
        }
    }
    map
}

/// Per component of `mesh`: whether it is a small separate piece (not
/// the largest, bounding-box diagonal below `size` times the mesh's).
fn find_pieces(mesh: &ManifoldMesh, size: f64) -> Vec<bool> {
    let nc = mesh.components().len();
    let comp = mesh.component_ids();
    let mut lo = vec![[f64::INFINITY; 3]; nc];
    let mut hi = vec![[f64::NEG_INFINITY; 3]; nc];
    let mut count = vec![0usize; nc];
    for (v, p) in mesh.positions().iter().enumerate() {
        let c = comp[v] as usize;
        count[c] += 1;
        for k in 0..3 {
            lo[c][k] = lo[c][k].min(p[k]);
            hi[c][k] = hi[c][k].max(p[k]);
        }
    }
    let largest = (0..nc)
        .max_by_key(|&c| (count[c], std::cmp::Reverse(c)))
        .unwrap_or(0);
    let limit = size * mesh.diagonal();
    (0..nc)
        .map(|c| c != largest && count[c] > 0 && vec3::dist(lo[c], hi[c]) < limit)
        .collect()
}
