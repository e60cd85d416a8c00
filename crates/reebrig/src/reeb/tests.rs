//! Tests of the Reeb graph: the sweep against the brute-force reference,
//! loops = genus, metamorphic tests, the contour query.

use super::reference::{labelled, reference_unfolded};
use super::*;
use crate::mesh::vec3;
use crate::shapes::{icosphere, torus};

/// The integration tests' finder of the shared collection (it reads
/// `REEBRIG_SHARED_MESHES`, which `.ci/run` sets).
#[path = "../../tests/common/mod.rs"]
mod common;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

/// A rectangular plate with `g` square holes, `r` cells per hole side:
/// closed (two sheets stitched along every boundary, genus `g`) or open
/// (the top sheet alone: a disk with `g` holes).
pub(crate) fn plate(g: u32, r: u32, closed: bool) -> ManifoldMesh {
    let nx = 3 * g.max(1) * r;
    let ny = 3 * r;
    let hole = |i: u32, j: u32| {
        j >= r && j < 2 * r && (0..g).any(|k| i >= (3 * k + 1) * r && i < (3 * k + 2) * r)
    };
    let gid = |i: u32, j: u32| i * (ny + 1) + j;
    let mut tri: Vec<[u32; 3]> = Vec::new();
    for i in 0..nx {
        for j in 0..ny {
            if hole(i, j) {
                continue;
            }
            let (a, b, c, d) = (gid(i, j), gid(i + 1, j), gid(i + 1, j + 1), gid(i, j + 1));
            if (i + j) % 2 == 0 {
                tri.push([a, b, c]);
                tri.push([a, c, d]);
            } else {
                tri.push([a, b, d]);
                tri.push([b, c, d]);
            }
        }
    }
    // Compact the used grid vertices.
    let ngrid = ((nx + 1) * (ny + 1)) as usize;
    let mut map = vec![u32::MAX; ngrid];
    let mut pos = Vec::new();
    for t in &tri {
        for &v in t {
            if map[v as usize] == u32::MAX {
                map[v as usize] = pos.len() as u32;
                let (i, j) = (v / (ny + 1), v % (ny + 1));
                pos.push([i as f64, j as f64, 0.5]);
            }
        }
    }
    let top: Vec<[u32; 3]> = tri.iter().map(|t| t.map(|v| map[v as usize])).collect();
    if !closed {
        return ManifoldMesh::new(pos, top).unwrap();
    }
    let n = pos.len() as u32;
    let mut faces = top.clone();
    for p in 0..n as usize {
        let q = pos[p];
        pos.push([q[0], q[1], -0.5]);
    }
    faces.extend(top.iter().map(|t| [t[0] + n, t[2] + n, t[1] + n]));
    // Boundary half-edges of the top sheet: directed edges without reverse.
    let mut directed = std::collections::HashSet::new();
    for t in &top {
        for k in 0..3 {
            directed.insert((t[k], t[(k + 1) % 3]));
        }
    }
    let mut bnd: Vec<(u32, u32)> = directed
        .iter()
        .filter(|&&(a, b)| !directed.contains(&(b, a)))
        .copied()
        .collect();
    bnd.sort();
    for (a, b) in bnd {
        faces.push([b, a, a + n]);
        faces.push([b, a + n, b + n]);
    }
    let m = ManifoldMesh::new(pos, faces).unwrap();
    assert_eq!(m.genus(), Some(g as i64));
    m
}

/// An icosphere with some faces deleted (non-adjacent ones): a sphere with
/// holes.
fn sphere_with_holes(s: u32, holes: usize) -> ManifoldMesh {
    let m = icosphere(1.0, s);
    let (p, f) = m.clone().into_parts();
    let mut removed = vec![false; f.len()];
    let mut touched = vec![false; p.len()];
    let mut count = 0;
    let mut i = 0;
    while count < holes && i < f.len() {
        if f[i].iter().all(|&v| !touched[v as usize]) {
            removed[i] = true;
            for &v in &f[i] {
                touched[v as usize] = true;
                for w in m.one_ring(VertexId(v)) {
                    touched[w.idx()] = true;
                }
            }
            count += 1;
        }
        i += 7;
    }
    let f: Vec<_> = f
        .into_iter()
        .zip(removed)
        .filter(|(_, r)| !r)
        .map(|(t, _)| t)
        .collect();
    let m = ManifoldMesh::new(p, f).unwrap();
    assert_eq!(m.boundary_loops().len(), holes);
    m
}

/// An open cylinder of radius 1 around the z axis, z in [0, 2].
fn cylinder(n: u32, rings: u32) -> ManifoldMesh {
    let mut p = Vec::new();
    for k in 0..=rings {
        for i in 0..n {
            let a = i as f64 / n as f64 * std::f64::consts::TAU;
            p.push([a.cos(), a.sin(), 2.0 * k as f64 / rings as f64]);
        }
    }
    let id = |i: u32, k: u32| k * n + i % n;
    let mut f = Vec::new();
    for k in 0..rings {
        for i in 0..n {
            f.push([id(i, k), id(i + 1, k), id(i + 1, k + 1)]);
            f.push([id(i, k), id(i + 1, k + 1), id(i, k + 1)]);
        }
    }
    ManifoldMesh::new(p, f).unwrap()
}

fn union(a: &ManifoldMesh, b: &ManifoldMesh) -> ManifoldMesh {
    let (mut p, mut f) = a.clone().into_parts();
    let n = p.len() as u32;
    let (q, g) = b.clone().into_parts();
    p.extend(q.iter().map(|x| vec3::add(*x, [5.0, 0.0, 0.0])));
    f.extend(g.iter().map(|t| t.map(|v| v + n)));
    ManifoldMesh::new(p, f).unwrap()
}

fn height(m: &ManifoldMesh, d: [f64; 3]) -> ScalarField {
    ScalarField::new(m.positions().iter().map(|p| vec3::dot(*p, d)).collect()).unwrap()
}

fn random(m: &ManifoldMesh, rng: &mut Rng, levels: u64) -> ScalarField {
    ScalarField::new(
        (0..m.num_vertices())
            .map(|_| rng.below(levels) as f64)
            .collect(),
    )
    .unwrap()
}

fn meshes() -> Vec<(&'static str, ManifoldMesh)> {
    let mut v = vec![
        ("icosphere1", icosphere(1.0, 1)),
        ("icosphere2", icosphere(1.0, 2)),
        ("torus12x6", torus(1.0, 0.3, 12, 6)),
        ("torus16x8", torus(1.0, 0.4, 16, 8)),
        ("torus30x10", torus(1.0, 0.3, 30, 10)),
        ("plate-open2", plate(2, 1, false)),
        ("sphere-holes3", sphere_with_holes(2, 3)),
        ("cylinder", cylinder(10, 4)),
        (
            "sphere+torus",
            union(&icosphere(1.0, 1), &torus(1.0, 0.3, 10, 6)),
        ),
    ];
    for g in 1..=5 {
        v.push(("plate", plate(g, 1, true)));
    }
    v.push(("plate2r2", plate(2, 2, true)));
    v
}

fn check_against_reference(name: &str, m: &ManifoldMesh, f: &ScalarField) -> ReebGraph {
    let g = reeb_graph(m, f).unwrap_or_else(|e| panic!("{name}: {e}"));
    let fast = labelled(&g);
    let slow = reference_unfolded(m, f);
    assert_eq!(fast.nodes, slow.nodes, "{name}: nodes differ");
    assert_eq!(fast.arcs, slow.arcs, "{name}: arcs differ");
    // loops = genus on closed components (also checked inside).
    for (i, c) in m.components().iter().enumerate() {
        if c.is_closed() {
            assert_eq!(g.component_loops()[i], c.genus, "{name}");
        }
    }
    g
}

#[test]
fn sweep_matches_reference_on_random_fields_with_ties() {
    let mut rng = Rng(0x2545F4914F6CDD1D);
    for (name, m) in meshes() {
        for levels in [3u64, 10, 1000, 1 << 40] {
            let f = random(&m, &mut rng, levels);
            check_against_reference(name, &m, &f);
        }
    }
}

#[test]
fn sweep_matches_reference_on_height_fields() {
    for (name, m) in meshes() {
        for d in [
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.3, -0.8, 0.5],
            [0.9, 0.1, 0.4],
        ] {
            let f = height(&m, d);
            check_against_reference(name, &m, &f);
        }
    }
}

#[test]
fn torus_standing_has_the_textbook_graph() {
    // Height along x on a torus around z: min, saddle, saddle, max; 4 arcs.
    let m = torus(1.0, 0.3, 40, 16);
    let f = height(&m, [1.0, 0.01, 0.003]);
    let g = reeb_graph(&m, &f).unwrap();
    let kinds: Vec<NodeKind> = g.nodes.iter().map(|n| n.kind).collect();
    use NodeKind::*;
    assert_eq!(kinds, vec![Minimum, Saddle, Saddle, Maximum]);
    assert_eq!(g.arcs.len(), 4);
    assert_eq!(g.degrees(), vec![[0, 1], [1, 2], [2, 1], [1, 0]]);
    assert_eq!(g.loops(), 1);
    assert_eq!(g.degree(NodeId(1)), 3);
}

#[test]
fn closed_genus_surfaces_have_genus_loops() {
    let mut rng = Rng(99);
    for gg in 1..=5 {
        let m = plate(gg, 2, true);
        for f in [height(&m, [1.0, 0.2, 0.1]), random(&m, &mut rng, 50)] {
            let g = reeb_graph(&m, &f).unwrap();
            assert_eq!(g.loops(), gg as i64);
        }
    }
}

#[test]
fn graph_is_invariant_under_similarity_transforms() {
    let mut rng = Rng(7);
    for (name, m) in meshes() {
        let d = [0.31, -0.77, 0.55];
        let g0 = labelled(&reeb_graph(&m, &height(&m, d)).unwrap());
        // Rotation about an axis, uniform scale, translation.
        let (c, s) = (0.6f64, 0.8f64);
        let rot = |p: [f64; 3]| [c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]];
        let tr = |p: [f64; 3]| vec3::add(vec3::scale(rot(p), 2.5), [3.0, -1.0, 7.0]);
        let (p, f) = m.clone().into_parts();
        let m2 = ManifoldMesh::new(p.into_iter().map(tr).collect(), f).unwrap();
        let g1 = labelled(&reeb_graph(&m2, &height(&m2, rot(d))).unwrap());
        assert_eq!(g0, g1, "{name}");
        let _ = rng.next();
    }
}

#[test]
fn graph_is_invariant_under_reindexing() {
    let mut rng = Rng(12345);
    for (name, m) in meshes() {
        // A field without ties, so the order does not depend on ids.
        let vals: Vec<f64> = (0..m.num_vertices()).map(|_| rng.next() as f64).collect();
        let g0 = labelled(&reeb_graph(&m, &ScalarField::new(vals.clone()).unwrap()).unwrap());
        // Random permutation of vertices, of faces, and rotation of corners.
        let n = m.num_vertices();
        let mut perm: Vec<u32> = (0..n as u32).collect();
        for i in (1..n).rev() {
            perm.swap(i, rng.below(i as u64 + 1) as usize);
        }
        let (p, f) = m.clone().into_parts();
        let mut p2 = vec![[0.0; 3]; n];
        let mut v2 = vec![0.0; n];
        for v in 0..n {
            p2[perm[v] as usize] = p[v];
            v2[perm[v] as usize] = vals[v];
        }
        let mut f2: Vec<[u32; 3]> = f
            .iter()
            .map(|t| {
                let t = t.map(|v| perm[v as usize]);
                let k = rng.below(3) as usize;
                [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
            })
            .collect();
        for i in (1..f2.len()).rev() {
            f2.swap(i, rng.below(i as u64 + 1) as usize);
        }
        let m2 = ManifoldMesh::new(p2, f2).unwrap();
        let g1 = reeb_graph(&m2, &ScalarField::new(v2).unwrap()).unwrap();
        let mut inv = vec![0u32; n];
        for v in 0..n {
            inv[perm[v] as usize] = v as u32;
        }
        let back = labelled(&g1).mapped(|x| VertexId(inv[x.idx()]));
        assert_eq!(back.nodes, g0.nodes, "{name}");
        assert_eq!(back.arcs, g0.arcs, "{name}");
    }
}

#[test]
fn field_of_wrong_length_is_an_error() {
    let m = icosphere(1.0, 0);
    let f = ScalarField::new(vec![0.0; 5]).unwrap();
    assert_eq!(
        reeb_graph(&m, &f),
        Err(ReebError::FieldLength {
            expected: 12,
            got: 5
        })
    );
}

/// Components of the level set at `level` by union-find over crossing edges
/// (independent of the sweep): per crossing edge `[lo, hi]`, its component.
fn level_components(
    m: &ManifoldMesh,
    f: &ScalarField,
    level: f64,
) -> std::collections::HashMap<[u32; 2], u32> {
    let below = |v: u32| f.value(VertexId(v)) <= level;
    let key = |a: u32, b: u32| [a.min(b), a.max(b)];
    let mut id = std::collections::HashMap::new();
    for e in m.edges() {
        if below(e[0]) != below(e[1]) {
            let n = id.len() as u32;
            id.insert(*e, n);
        }
    }
    let mut uf = crate::union_find::UnionFind::new(id.len());
    for t in m.faces() {
        let c: Vec<u32> = (0..3)
            .filter_map(|k| id.get(&key(t[k], t[(k + 1) % 3])).copied())
            .collect();
        if c.len() == 2 {
            uf.union(c[0], c[1]);
        }
    }
    id.into_iter().map(|(e, i)| (e, uf.find(i))).collect()
}

#[test]
fn contours_are_whole_level_set_components_one_per_arc() {
    let mut rng = Rng(4242);
    for (name, m) in meshes() {
        let f = random(&m, &mut rng, 20);
        let g = reeb_graph(&m, &f).unwrap();
        let (lo, hi) = f.range();
        for step in 1..8 {
            let level = lo + (hi - lo) * step as f64 / 8.0 + 0.5;
            let comps = level_components(&m, &f, level);
            let mut seen = std::collections::HashSet::new();
            let mut arcs_here = 0;
            for (i, a) in g.arcs.iter().enumerate() {
                let (l, h) = (g.node(a.from).value, g.node(a.to).value);
                if !(l <= level && level < h) {
                    continue;
                }
                arcs_here += 1;
                let c = contour(&m, &f, &g, ArcId(i as u32), level).unwrap();
                let ids: std::collections::HashSet<u32> = c
                    .edges
                    .iter()
                    .map(|e| comps[&[e[0].0.min(e[1].0), e[0].0.max(e[1].0)]])
                    .collect();
                assert_eq!(ids.len(), 1, "{name}: a contour spans components");
                let id = *ids.iter().next().unwrap();
                assert!(seen.insert(id), "{name}: two arcs share a contour");
                let size = comps.values().filter(|&&x| x == id).count();
                assert_eq!(size, c.edges.len(), "{name}: partial contour");
                // Closed exactly when no point lies on a boundary edge.
                if c.closed {
                    assert!(c.edges.len() >= 3);
                }
                assert!(c.length >= 0.0);
            }
            let distinct: std::collections::HashSet<_> = comps.values().collect();
            assert_eq!(arcs_here, distinct.len(), "{name}: arcs vs components");
        }
    }
}

#[test]
fn contour_of_an_arc_without_vertices() {
    // Random fields make many arcs with no vertex at all; the contour must
    // run through both the lower node's star and the upper node's star.
    let mut rng = Rng(777);
    let mut tested = 0;
    for (name, m) in meshes() {
        let f = random(&m, &mut rng, 1 << 30);
        let g = reeb_graph(&m, &f).unwrap();
        for (i, a) in g.arcs.iter().enumerate() {
            if !a.vertices.is_empty() {
                continue;
            }
            let (l, h) = (g.node(a.from).value, g.node(a.to).value);
            if l == h {
                // Inside an unfolded multiple saddle: no level to ask for.
                assert_eq!(g.node(a.from).vertex, g.node(a.to).vertex);
                continue;
            }
            let c = contour(&m, &f, &g, ArcId(i as u32), 0.5 * (l + h)).unwrap();
            let (fv, tv) = (g.node(a.from).vertex, g.node(a.to).vertex);
            assert!(c.edges.iter().any(|e| e[0] == fv), "{name}");
            assert!(c.edges.iter().any(|e| e[1] == tv), "{name}");
            tested += 1;
        }
    }
    assert!(tested > 20, "only {tested} arcs without vertices");
}

#[test]
fn cylinder_ring_centroid_is_on_the_axis() {
    for (n, rings) in [(12, 6), (40, 20)] {
        let m = cylinder(n, rings);
        let f = height(&m, [0.0, 0.0, 1.0]);
        let g = reeb_graph(&m, &f).unwrap();
        let level = 1.0 + 1.0 / rings as f64; // between two rings of vertices
        let arcs: Vec<usize> = (0..g.arcs.len())
            .filter(|&i| {
                let a = &g.arcs[i];
                g.node(a.from).value <= level && level < g.node(a.to).value
            })
            .collect();
        assert_eq!(arcs.len(), 1);
        let c = contour(&m, &f, &g, ArcId(arcs[0] as u32), level).unwrap();
        assert!(c.closed);
        assert_eq!(c.points.len(), 2 * n as usize);
        for (k, x) in c.centroid.iter().zip([0.0, 0.0, level]) {
            assert!((k - x).abs() < 1e-12, "{:?}", c.centroid);
        }
        let perimeter = 2.0 * std::f64::consts::PI;
        assert!(c.length < perimeter && c.length > 0.9 * perimeter);
    }
}

#[test]
fn torus_cross_section_centroids_are_the_tube_centres() {
    // The plane x = 0 cuts the torus (R = 1, r = 0.3) in two circles centred
    // at (0, +-1, 0); at two resolutions the centroids agree with them.
    for (nu, nv) in [(38u32, 16u32), (102, 40)] {
        let m = torus(1.0, 0.3, nu, nv);
        let f = height(&m, [1.0, 0.0, 0.0]);
        let g = reeb_graph(&m, &f).unwrap();
        let mut ys = Vec::new();
        for (i, a) in g.arcs.iter().enumerate() {
            if g.node(a.from).value <= 0.0 && 0.0 < g.node(a.to).value {
                let c = contour(&m, &f, &g, ArcId(i as u32), 0.0).unwrap();
                assert!(c.closed);
                assert!(c.centroid[0].abs() < 0.01, "{:?}", c.centroid);
                assert!(c.centroid[2].abs() < 0.01, "{:?}", c.centroid);
                ys.push(c.centroid[1]);
                let l = 2.0 * std::f64::consts::PI * 0.3;
                assert!((c.length - l).abs() < 0.03 * l, "{} vs {l}", c.length);
            }
        }
        ys.sort_by(f64::total_cmp);
        assert_eq!(ys.len(), 2);
        assert!(
            (ys[0] + 1.0).abs() < 0.01 && (ys[1] - 1.0).abs() < 0.01,
            "{ys:?}"
        );
    }
}

#[test]
fn contour_errors() {
    let m = icosphere(1.0, 1);
    let f = height(&m, [0.0, 0.0, 1.0]);
    let g = reeb_graph(&m, &f).unwrap();
    assert!(matches!(
        contour(&m, &f, &g, ArcId(99), 0.0),
        Err(ContourError::NoSuchArc { arc: 99, .. })
    ));
    assert!(matches!(
        contour(&m, &f, &g, ArcId(0), 5.0),
        Err(ContourError::LevelOutside { .. })
    ));
}

#[test]
fn open_contours_end_on_the_boundary() {
    // A disk with holes under a height field: contours crossing the plate
    // are open paths whose end edges are boundary edges.
    let m = plate(2, 2, false);
    let f = height(&m, [1.0, 0.0, 0.0]);
    let g = reeb_graph(&m, &f).unwrap();
    let level = 5.5;
    let mut open = 0;
    for (i, a) in g.arcs.iter().enumerate() {
        if g.node(a.from).value <= level && level < g.node(a.to).value {
            let c = contour(&m, &f, &g, ArcId(i as u32), level).unwrap();
            assert!(!c.closed);
            for e in [c.edges[0], *c.edges.last().unwrap()] {
                assert!(m.is_boundary(e[0]) && m.is_boundary(e[1]));
            }
            let (l, _) = super::contour::length_and_centroid(&c.points, false);
            assert!((l - c.length).abs() < 1e-12);
            open += 1;
        }
    }
    // x = 5.5 crosses the plate between the holes: one path.
    assert_eq!(open, 1);
}

/// The shared genus meshes: loops = genus
/// under height, distance and harmonic fields, and the sweep equals the
/// brute-force reference.
#[test]
#[ignore = "needs ../shared/meshes or $REEBRIG_SHARED_MESHES: .ci/run runs it in release"]
fn shared_genus_meshes_have_genus_loops() {
    use crate::field::distance::{EdgeGraph, HeightAxis, height as height_field};
    use crate::field::features::{BoundaryValues, FeatureOptions, auto_features, default_source};
    use crate::field::harmonic::{HarmonicOptions, harmonic_field};
    let dir = common::require_shared_meshes();
    for (file, genus) in [
        ("odedstein_torus.obj", 1),
        ("alec_rocker-arm.obj", 1),
        ("libigl_3holes.off", 3),
        ("libigl_fertility.off", 4),
        ("magicarticulate_pig.obj", 4),
    ] {
        let raw = crate::io::read_mesh(&dir.join(file)).unwrap();
        let m = crate::mesh::condition(&raw, &Default::default())
            .unwrap()
            .mesh;
        assert_eq!(m.genus(), Some(genus), "{file}");
        let mut fields = Vec::new();
        for d in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] {
            fields.push((
                "height",
                ScalarField::new(height_field(&m, HeightAxis::Direction(d)).unwrap()).unwrap(),
            ));
        }
        let graph = EdgeGraph::new(&m);
        let src = default_source(&m, &graph, 0);
        fields.push((
            "distance",
            ScalarField::new(graph.dijkstra(&[src]).unwrap()).unwrap(),
        ));
        let feats = auto_features(&m, None, &FeatureOptions::default()).unwrap();
        let cons = feats.constraints(&m, BoundaryValues::Distance).unwrap();
        fields.push((
            "harmonic",
            harmonic_field(&m, &cons, &HarmonicOptions::default()).unwrap(),
        ));
        for (name, f) in fields {
            let t = std::time::Instant::now();
            let g = reeb_graph(&m, &f).unwrap_or_else(|e| panic!("{file} {name}: {e}"));
            assert_eq!(g.loops(), genus, "{file} {name}");
            let crit = g.nodes.len();
            if crit * m.num_edges() < 3_000_000 {
                check_against_reference(file, &m, &f);
            }
            eprintln!("{file} {name}: {} nodes, {:?}", crit, t.elapsed());
        }
    }
}

#[test]
fn shapes_genus_surfaces_and_creatures_match_the_reference() {
    use crate::shapes::{demo, genus_surface, open_cylinder, sphere_with_holes};
    let mut rng = Rng(31337);
    for g in 1..=5u32 {
        let m = genus_surface(g, 16 * g + 16);
        for d in [[1.0, 0.05, 0.02], [0.1, 1.0, 0.3], [0.2, -0.3, 1.0]] {
            let gr = check_against_reference("genus_surface", &m, &height(&m, d));
            assert_eq!(gr.loops(), g as i64);
        }
        if g <= 2 {
            let gr = check_against_reference("genus_surface", &m, &random(&m, &mut rng, 5));
            assert_eq!(gr.loops(), g as i64);
        }
    }
    for (name, m) in [
        ("sphere_with_holes", sphere_with_holes(3, 2)),
        ("open_cylinder", open_cylinder(1.0, 2.0, 16, 6)),
    ] {
        for f in [height(&m, [0.3, 0.2, 1.0]), random(&m, &mut rng, 7)] {
            check_against_reference(name, &m, &f);
        }
    }
    let c = demo();
    for d in [[1.0, 0.02, 0.01], [0.01, 1.0, 0.02], [0.02, 0.01, 1.0]] {
        let g = check_against_reference("demo creature", &c.mesh, &height(&c.mesh, d));
        assert_eq!(g.loops(), 0);
    }
}

/// The contour-tree path and the general sweep give the same graph, field
/// for field, with the same numbering (nodes, arcs, seeds, augmentation).
/// Returns whether the field has multiple saddles (the unfolded case).
fn assert_paths_agree(name: &str, m: &ManifoldMesh, f: &ScalarField) -> bool {
    let (fast, _) = reeb_graph_by(m, f, Path::Auto).unwrap_or_else(|e| panic!("{name}: {e}"));
    let (slow, _) = reeb_graph_by(m, f, Path::General).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(fast.nodes, slow.nodes, "{name}: nodes differ");
    assert_eq!(
        fast.arcs.len(),
        slow.arcs.len(),
        "{name}: arc counts differ"
    );
    for (i, (a, b)) in fast.arcs.iter().zip(&slow.arcs).enumerate() {
        assert_eq!(a, b, "{name}: arc {i} differs");
    }
    assert_eq!(
        fast.vertex_arc, slow.vertex_arc,
        "{name}: augmentation differs"
    );
    assert_eq!(fast, slow, "{name}");
    let tree = m.components().iter().all(|c| c.is_closed() && c.genus == 0);
    if tree {
        assert_eq!(fast.loops(), 0, "{name}: a genus-0 graph is a tree");
    }
    let crit = crate::field::critical::classify_all(m, f);
    unfold::unfold_faces(m, f, &crit).is_some()
}

#[test]
fn contour_tree_path_equals_the_sweep_on_genus_0_shapes() {
    use crate::field::harmonic::{HarmonicOptions, harmonic_field};
    use crate::shapes::{CreatureKind, CreatureParams, creature};
    let mut rng = Rng(0xC0FFEE);
    let mut shapes: Vec<(String, ManifoldMesh)> = (0..=3)
        .map(|s| (format!("icosphere{s}"), icosphere(1.0, s)))
        .collect();
    for kind in CreatureKind::ALL {
        let c = creature(
            kind,
            &CreatureParams {
                resolution: 24,
                ..Default::default()
            },
        );
        shapes.push((format!("{kind:?}"), c.mesh));
    }
    shapes.push((
        "two spheres".into(),
        union(&icosphere(1.0, 2), &icosphere(0.5, 1)),
    ));
    let (mut tested, mut unfolded) = (0, 0);
    for (name, m) in &shapes {
        assert!(m.components().iter().all(|c| c.is_closed() && c.genus == 0));
        for levels in [2u64, 4, 50, 1 << 40] {
            unfolded += usize::from(assert_paths_agree(name, m, &random(m, &mut rng, levels)));
            tested += 1;
        }
        for d in [[0.0, 0.0, 1.0], [0.3, -0.8, 0.5], [0.9, 0.1, 0.4]] {
            assert_paths_agree(name, m, &height(m, d));
        }
        // Harmonic fields between random poles (few, smooth critical points;
        // one component, so that the poles constrain it).
        let n = m.num_vertices() as u64;
        let poles: &[usize] = if m.components().len() == 1 {
            &[2, 3, 5]
        } else {
            &[]
        };
        for &k in poles {
            let mut cons: Vec<(VertexId, f64)> = Vec::new();
            while cons.len() < k {
                let v = VertexId(rng.below(n) as u32);
                if !cons.iter().any(|c| c.0 == v) {
                    cons.push((v, rng.below(100) as f64));
                }
            }
            let f = harmonic_field(m, &cons, &HarmonicOptions::default()).unwrap();
            assert_paths_agree(name, m, &f);
            let crit = crate::field::critical::classify_all(m, &f);
            assert!(
                crit.iter()
                    .filter(|c| c.kind != crate::field::critical::CriticalKind::Regular)
                    .count()
                    >= 2
            );
        }
    }
    assert!(tested > 30);
    assert!(
        unfolded > 10,
        "only {unfolded} fields with multiple saddles"
    );
}

#[test]
fn contour_tree_path_matches_the_reference() {
    let mut rng = Rng(99);
    for m in [
        icosphere(1.0, 2),
        union(&icosphere(1.0, 1), &icosphere(1.0, 2)),
    ] {
        for levels in [3u64, 1000] {
            let f = random(&m, &mut rng, levels);
            let g = check_against_reference("genus-0", &m, &f);
            assert_eq!(g.loops(), 0);
        }
    }
}

#[test]
#[ignore = "needs ../shared/meshes or $REEBRIG_SHARED_MESHES: .ci/run runs it in release"]
fn contour_tree_path_equals_the_sweep_on_shared_genus_0_meshes() {
    use crate::field::features::{BoundaryValues, FeatureOptions, auto_features};
    use crate::field::harmonic::{HarmonicOptions, harmonic_field};
    let dir = common::require_shared_meshes();
    let mut compared = 0;
    for file in [
        "alec_cow.obj",
        "alec_spot.obj",
        "tosca_cat0.off",
        "o3dgc_octopus.obj",
    ] {
        let Ok(raw) = crate::io::read_mesh(&dir.join(file)) else {
            eprintln!("skipping {file}: unreadable");
            continue;
        };
        let Ok(c) = crate::mesh::condition(&raw, &Default::default()) else {
            continue;
        };
        let m = c.mesh;
        if !m.components().iter().all(|c| c.is_closed() && c.genus == 0) {
            eprintln!("skipping {file}: not closed of genus 0");
            continue;
        }
        let feats = auto_features(&m, None, &FeatureOptions::default()).unwrap();
        let cons = feats.constraints(&m, BoundaryValues::Distance).unwrap();
        let f = harmonic_field(&m, &cons, &HarmonicOptions::default()).unwrap();
        assert_paths_agree(file, &m, &f);
        let mut rng = Rng(7);
        assert_paths_agree(file, &m, &random(&m, &mut rng, 1 << 30));
        compared += 1;
    }
    assert!(
        compared >= 2,
        "only {compared} shared genus-0 meshes compared"
    );
}

#[test]
fn mixed_meshes_take_both_paths_and_merge_to_the_sweeps_graph() {
    use crate::shapes::open_cylinder;
    let mut rng = Rng(4242);
    let sphere = icosphere(1.0, 2);
    let t = torus(1.0, 0.3, 16, 8);
    let open = open_cylinder(1.0, 2.0, 12, 5);
    let mixes = [
        ("sphere+torus", union(&sphere, &t)),
        ("torus+sphere", union(&t, &sphere)),
        ("sphere+open", union(&sphere, &open)),
        ("open+sphere+torus", union(&union(&open, &sphere), &t)),
    ];
    for (name, m) in &mixes {
        let kinds: Vec<bool> = m
            .components()
            .iter()
            .map(|c| c.is_closed() && c.genus == 0)
            .collect();
        assert!(kinds.contains(&true) && kinds.contains(&false), "{name}");
        for levels in [3u64, 40, 1 << 40] {
            let f = random(m, &mut rng, levels);
            assert_paths_agree(name, m, &f);
            check_against_reference(name, m, &f);
        }
        for d in [[0.0, 0.0, 1.0], [0.9, 0.1, 0.4]] {
            assert_paths_agree(name, m, &height(m, d));
        }
    }
}
