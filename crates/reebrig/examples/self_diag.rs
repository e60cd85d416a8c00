//! Where the direct path's skeleton of a mesh and of the same mesh split
//! 1 -> 4 ([`reebrig::shapes::subdivide`]) first differ: per stage, the
//! feature points, the contour graph, the simplified graph, the skeleton,
//! the class and the head.
//!
//! `cargo run --release --example self_diag -- MESH...`
//!
//! Environment: `FIRST` turns the template off (one pass from the
//! automatic source: no rerun from the head); `SAMEFEAT` rigs the split
//! mesh with the feature points and source of the first rig (snapped to
//! it), to tell the feature stage from the later ones; `SPLITS=n` splits
//! n times; `MAXIMA` lists the maxima of the distance from the source
//! with their persistence (above 0.5 % of the diagonal; the global
//! maximum is not listed); `SIM=k1,k2` replays the tip rule with each
//! maximum's saddle raised by k times half the longest edge at the saddle
//! vertex (a correction of the vertex sampling of the saddle, which lies
//! on the cut locus between vertices) and says whether both meshes then
//! get the same tips; `HEAT=s` (with `SIM`) uses the heat
//! method's distance at a fixed time `(s * diagonal)^2` instead of Dijkstra's;
//! `SOURCES` replays the default source with the vertex
//! average and with the area-weighted centroid.
//!
//! Findings (session 6, the 12 of 26 clean closed meshes that differ
//! split 1 -> 4; where the two runs first differ):
//! - tips flip at the persistence threshold (2 % of the diagonal): the
//!   vertex sampling of a saddle of the distance (on the cut locus, a
//!   ridge between vertices) moves a persistence by up to 0.75 % either
//!   way: decimated-knight 2.65/1.32 (first pass, 7 vs 6 feature points,
//!   then another head: biped/other), cat_lowres 2.19/1.91 (a front foot,
//!   in the pass from the head: quadruped/other), alec_spot 1.78/2.03 and
//!   1.63/2.39, 3holes 2.31/1.24; penguin's split run keeps another source;
//! - the default source is a near tie (magicarticulate_pig: the farthest
//!   vertex wins by 0.14 % of the diagonal, the two runs start 32 % apart;
//!   alec_homer's first pass picks the other foot), or a symmetry tie
//!   (magicarticulate_dog's head tip on the mirror side, 8.7 %; the torus);
//! - same tips and simplified graph, another class: alec_homer (biped/other,
//!   pelvis dot 0.003/0.014, shoulders 0.943/0.945, two mirror pairs: the
//!   legs test of `morphology::upright` fails on the split mesh, legs over
//!   spine 0.509/0.422 against 0.5, legs along the spine 0.949/0.972: the
//!   embedded forks moved, measured with a temporary print);
//! - same branching, joints beyond 2 %: koala_lowres (a foot tip 3.0 %: the
//!   farthest vertex of a blunt foot), fertility (a tip 4.2 %), centaur0 (the
//!   template's pelvis on a merged fork, 12 %).
//!
//! Split twice (1 -> 16, `SPLITS=2`), alec_homer, cat_lowres and
//! decimated-knight still lose their class (other, as at 1 -> 4): their
//! batch classes hold on the coarse sampling only, so a triangulation-
//! independent rule would likely lose them.
//!
//! I found no threshold in vertex counts or hops on these paths; the
//! unstable decisions are geometric thresholds met by sampling noise.
//! Replayed here (`FIRST`, direct path): the saddle correction gives the
//! same tips on 17/26 with k = 0, 16 with 0.5, 16 with 1 (fixes
//! alec_spot, breaks armadillo and centaur0); the heat distance at a
//! fixed time 16/25 (0.03) or 14/25 (0.01) of the meshes other than the
//! elephant, with other tip counts (octopus 6 arms of 8); the
//! area-weighted centroid moves the default source of 3 meshes the vertex
//! average keeps (fixes pig only). `proxy_agreement` with `PERS=0.015` or
//! `0.03`: 14 and 15 of 26 agree (14 by default), other meshes flipping
//! each time.
use reebrig::field::distance::EdgeGraph;
use reebrig::field::features::FeatureSet;
use reebrig::mesh::{ManifoldMesh, VertexId, vec3};
use reebrig::rig::{Features, Rig, RigOptions, Source, rig};

fn points(m: &ManifoldMesh, f: &FeatureSet) -> Vec<[f64; 3]> {
    f.all().iter().map(|v| m.position(*v)).collect()
}

/// For each point of `a`, the distance to the nearest of `b` (fraction of
/// `diag`, in %).
fn nearest(a: &[[f64; 3]], b: &[[f64; 3]], diag: f64) -> Vec<f64> {
    a.iter()
        .map(|p| {
            100.0
                * b.iter()
                    .map(|q| vec3::dist(*p, *q))
                    .fold(f64::INFINITY, f64::min)
                / diag
        })
        .collect()
}

fn describe(name: &str, r: &Rig, diag: f64) {
    let m = r.mesh();
    let mut deg = vec![0usize; r.contour_graph.values().len()];
    for &(x, y) in r.contour_graph.arcs() {
        deg[x] += 1;
        deg[y] += 1;
    }
    let count = |k: usize| deg.iter().filter(|&&d| d == k).count();
    let mut sdeg = r.simplified.degrees();
    sdeg.retain(|&d| d != 2);
    sdeg.sort_unstable();
    let mut kids: Vec<usize> = r.skeleton().branching().iter().map(|x| x.1).collect();
    kids.retain(|&x| x > 0);
    kids.sort_unstable();
    let h = &r.morphology.head;
    println!(
        "  {name}: dots pelvis {:?} shoulders {:?} mirror pairs {} template {} candidates {:?}",
        r.morphology.dot_pelvis,
        r.morphology.dot_shoulders,
        h.mirror_pairs,
        r.morphology.template,
        h.candidates
    );
    println!(
        "  {name}: V {} feat {} src {:.3?} | graph nodes {} (ends {}, deg3 {}, deg>3 {}) loops {} | simplified {:?} | kids {:?} joints {} | {:?} head {} {:.3?} conf {:.2} rerun {}",
        m.num_vertices(),
        r.features.all().len(),
        m.position(r.source).map(|x| x / diag),
        deg.len(),
        count(1),
        count(3),
        deg.iter().filter(|&&d| d > 3).count(),
        r.graph.loops(),
        sdeg,
        kids,
        r.skeleton().len(),
        r.morphology.class,
        h.how,
        h.position.map(|x| x / diag),
        h.confidence,
        r.morphology.rerun,
    );
}

/// Persistence of the maxima of `d` (a copy of the crate's union-find in
/// `field::features`), as (vertex, persistence).
fn persistence(g: &EdgeGraph, d: &[f64]) -> Vec<(u32, f64, u32)> {
    let mut order: Vec<u32> = (0..d.len() as u32)
        .filter(|v| d[*v as usize].is_finite())
        .collect();
    order.sort_unstable_by(|a, b| d[*b as usize].total_cmp(&d[*a as usize]).then(b.cmp(a)));
    let mut parent = vec![u32::MAX; d.len()];
    let mut top = vec![u32::MAX; d.len()];
    fn find(parent: &mut [u32], mut v: u32) -> u32 {
        while parent[v as usize] != v {
            parent[v as usize] = parent[parent[v as usize] as usize];
            v = parent[v as usize];
        }
        v
    }
    let higher = |a: u32, b: u32| {
        d[a as usize]
            .total_cmp(&d[b as usize])
            .then(a.cmp(&b))
            .is_gt()
    };
    let mut out = Vec::new();
    for &v in &order {
        parent[v as usize] = v;
        let mut roots: Vec<u32> = Vec::new();
        for (w, _) in g.neighbours(v) {
            if parent[w as usize] != u32::MAX && w != v {
                let r = find(&mut parent, w);
                if !roots.contains(&r) {
                    roots.push(r);
                }
            }
        }
        if roots.is_empty() {
            top[v as usize] = v;
            continue;
        }
        let mut best = roots[0];
        for &r in &roots[1..] {
            if higher(top[r as usize], top[best as usize]) {
                best = r;
            }
        }
        for &r in &roots {
            if r != best {
                let m = top[r as usize];
                out.push((m, d[m as usize] - d[v as usize], v));
                parent[r as usize] = best;
            }
        }
        parent[v as usize] = best;
    }
    out
}

/// The maxima of the distance from the rig's source with persistence
/// above 0.5 % of the diagonal: position, distance, persistence (% diag),
/// and `*` when a feature point.
fn maxima(r: &Rig) {
    let m = r.mesh();
    let diag = m.diagonal();
    let g = EdgeGraph::new(m);
    let d = g.dijkstra(&[r.source]).expect("source");
    let mut p = persistence(&g, &d);
    p.retain(|x| x.1 >= 0.005 * diag);
    p.sort_by(|a, b| d[b.0 as usize].total_cmp(&d[a.0 as usize]));
    for (v, q, _) in p {
        println!(
            "    max {:.3?} d {:.1} pers {:.2}{}",
            m.position(VertexId(v)).map(|x| x / diag),
            100.0 * d[v as usize] / diag,
            100.0 * q / diag,
            if r.features.contains(VertexId(v)) {
                " *"
            } else {
                ""
            }
        );
    }
}

/// The tips the crate's rule would pick with the saddle of each maximum
/// raised by `k` times half the longest edge at the saddle vertex.
fn simulate(r: &Rig, k: f64) -> Vec<[f64; 3]> {
    let m = r.mesh();
    let diag = m.diagonal();
    let g = EdgeGraph::new(m);
    let d = match std::env::var("HEAT")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
    {
        None => g.dijkstra(&[r.source]).expect("source"),
        Some(sigma) => {
            let ne = m.num_edges().max(1) as f64;
            let h: f64 = m
                .edges()
                .iter()
                .map(|&[a, b]| vec3::dist(m.position(VertexId(a)), m.position(VertexId(b))))
                .sum::<f64>()
                / ne;
            let opts = reebrig::field::distance::HeatOptions {
                time_factor: (sigma * diag / h).powi(2),
                ..Default::default()
            };
            reebrig::field::distance::HeatSolver::new(m, &opts)
                .expect("heat")
                .distance(&[r.source])
                .expect("distance")
        }
    };
    let half = |v: u32| 0.5 * g.neighbours(v).map(|x| x.1).fold(0.0, f64::max);
    let mut cand: Vec<u32> = persistence(&g, &d)
        .into_iter()
        .filter(|(_, p, s)| *p - k * half(*s) >= 0.02 * diag)
        .map(|x| x.0)
        .collect();
    // the global maximum (infinite persistence)
    let top = (0..d.len() as u32)
        .max_by(|a, b| d[*a as usize].total_cmp(&d[*b as usize]))
        .unwrap();
    cand.push(top);
    cand.sort_unstable_by(|a, b| d[*b as usize].total_cmp(&d[*a as usize]).then(a.cmp(b)));
    let mut acc: Vec<u32> = Vec::new();
    let mut is_tip = std::collections::HashSet::new();
    for c in cand {
        if g.within(c, 0.05 * diag, |w, _| !is_tip.contains(&w)) {
            is_tip.insert(c);
            acc.push(c);
        }
    }
    acc.iter().map(|v| m.position(VertexId(*v))).collect()
}

/// The default source (farthest by Dijkstra from the vertex nearest a
/// centroid): with the vertex average (`area` false, the crate's rule) or
/// the area-weighted centroid of the surface.
fn source_of(m: &ManifoldMesh, area: bool) -> [f64; 3] {
    let p = m.positions();
    let mut c = [0.0; 3];
    if area {
        let mut w = 0.0;
        for t in m.faces() {
            let [a, b, cc] = t.map(|i| p[i as usize]);
            let ar = 0.5 * vec3::norm(vec3::cross(vec3::sub(b, a), vec3::sub(cc, a)));
            c = vec3::add(c, vec3::scale(vec3::add(vec3::add(a, b), cc), ar / 3.0));
            w += ar;
        }
        c = vec3::scale(c, 1.0 / w);
    } else {
        for q in p {
            c = vec3::add(c, *q);
        }
        c = vec3::scale(c, 1.0 / p.len() as f64);
    }
    let start = (0..p.len())
        .min_by(|a, b| vec3::dist(p[*a], c).total_cmp(&vec3::dist(p[*b], c)))
        .unwrap();
    let g = EdgeGraph::new(m);
    let d = g.dijkstra(&[VertexId(start as u32)]).unwrap();
    let far = (0..p.len())
        .max_by(|a, b| d[*a].total_cmp(&d[*b]).then(b.cmp(a)))
        .unwrap();
    // the runner-up at least 10 % of the diagonal away
    let diag = m.diagonal();
    let second = (0..p.len())
        .filter(|&v| vec3::dist(p[v], p[far]) > 0.1 * diag)
        .map(|v| d[v])
        .fold(0.0, f64::max);
    println!(
        "    source ({}) start {:.3?} far {:.3?} margin {:.2} %",
        if area { "area" } else { "vertex" },
        p[start].map(|x| x / diag),
        p[far].map(|x| x / diag),
        100.0 * (d[far] - second) / diag
    );
    p[far]
}

fn main() {
    let first_only = std::env::var("FIRST").is_ok();
    let same_feat = std::env::var("SAMEFEAT").is_ok();
    for path in std::env::args().skip(1) {
        let raw = reebrig::io::read_mesh(std::path::Path::new(&path)).expect("readable");
        let mut opts = RigOptions {
            proxy: reebrig::proxy::ProxyPolicy::Never,
            ..RigOptions::default()
        };
        if first_only {
            opts.morphology.template = reebrig::morphology::Template::None;
        }
        let a = rig(&raw, &opts, &mut |_| {}).expect("direct");
        let mut fine = raw.clone();
        let splits: usize = std::env::var("SPLITS")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(1);
        for _ in 0..splits {
            let faces = fine.faces.clone();
            fine.faces = reebrig::shapes::subdivide(&mut fine.positions, &faces);
        }
        let mut fopts = opts.clone();
        if same_feat {
            let m = a.mesh();
            fopts.source = Source::Point(m.position(a.source));
            fopts.features = Features::Points(
                a.features
                    .all()
                    .iter()
                    .filter(|v| **v != a.source)
                    .map(|v| m.position(*v))
                    .collect(),
            );
        }
        let b = rig(&fine, &fopts, &mut |_| {}).expect("split");
        let diag = a.conditioned.mesh.diagonal();
        let (pa, pb) = (points(a.mesh(), &a.features), points(b.mesh(), &b.features));
        let fmt = |v: Vec<f64>| {
            v.iter()
                .map(|x| format!("{x:.1}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        let verdict = match a.skeleton().branching_distance(b.skeleton()) {
            Err(e) => e,
            Ok(w) => format!("{:.1} %", 100.0 * w / diag),
        };
        println!("{path}: {verdict}");
        describe("coarse", &a, diag);
        describe("split ", &b, diag);
        let ks: Vec<f64> = std::env::var("SIM")
            .unwrap_or_default()
            .split(',')
            .filter_map(|s| s.parse().ok())
            .collect();
        for k in ks {
            let (sa, sb) = (simulate(&a, k), simulate(&b, k));
            let w = nearest(&sa, &sb, diag)
                .into_iter()
                .chain(nearest(&sb, &sa, diag))
                .fold(0.0, f64::max);
            println!(
                "  SIM k={k}: tips {} vs {} worst {w:.1} % {}",
                sa.len(),
                sb.len(),
                if sa.len() == sb.len() && w < 2.0 {
                    "SAME"
                } else {
                    "DIFF"
                }
            );
        }
        if std::env::var("SOURCES").is_ok() {
            for area in [false, true] {
                let (x, y) = (source_of(a.mesh(), area), source_of(b.mesh(), area));
                println!(
                    "  SRC area={area}: moved {:.1} %",
                    100.0 * vec3::dist(x, y) / diag
                );
            }
        }
        if std::env::var("MAXIMA").is_ok() {
            println!("   coarse maxima:");
            maxima(&a);
            println!("   split maxima:");
            maxima(&b);
        }
        println!(
            "  feature a->b % [{}]  b->a % [{}]  source moved {:.1} %",
            fmt(nearest(&pa, &pb, diag)),
            fmt(nearest(&pb, &pa, diag)),
            100.0 * vec3::dist(a.mesh().position(a.source), b.mesh().position(b.source)) / diag
        );
    }
}
