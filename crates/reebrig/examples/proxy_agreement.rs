//! Diagnoses the proxy-vs-direct agreement of issue 7 on the clean closed
//! meshes of a MANIFEST.tsv folder: per mesh, the genus of the mesh and of
//! its proxy, the loops of both contour graphs, the feature points (count
//! and how far each path's are from the other's), the source, the tips,
//! the class, and the branching comparison with and without the template.
//!
//! `cargo run --release --example proxy_agreement -- DIR [RES] [FILTER]`
//!
//! Environment: `QUICK` rigs each mesh once per path with the default
//! pipeline (as `tests/proxy_shared_meshes.rs`) and prints the verdict and
//! both child-count lists; `VERBOSE` lists the simplified graph's degrees,
//! the branching joints and those with no partner within 2 %; `SBETA`,
//! `BETA` set the spatial and field beta, `PERS`, `CLUSTER` the feature
//! points' minimum persistence and cluster radius, `NOTEMPLATE`, `NOAXIS`,
//! `NOPULL` turn off the template, the axis merging, the pull inside;
//! `SELF` (with `QUICK`) compares the direct path with itself on the mesh
//! split 1 -> 4 instead of with the proxy (the direct path's own
//! stability under remeshing).

use reebrig::proxy::{ProxyOptions, ProxyPolicy};
use reebrig::rig::{Rig, RigOptions, rig};

fn spread(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    let mut worst: f64 = 0.0;
    for (x, y) in [(a, b), (b, a)] {
        for p in x {
            let d = y
                .iter()
                .map(|q| reebrig::mesh::vec3::dist(*p, *q))
                .fold(f64::INFINITY, f64::min);
            worst = worst.max(d);
        }
    }
    worst
}

fn feature_points(r: &Rig) -> Vec<[f64; 3]> {
    r.features
        .all()
        .iter()
        .map(|v| r.mesh().position(*v))
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dir = std::path::PathBuf::from(args.get(1).expect("usage: proxy_agreement DIR [RES]"));
    let res: u32 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(128);
    let filter = args.get(3).cloned().unwrap_or_default();
    let manifest = std::fs::read_to_string(dir.join("MANIFEST.tsv")).expect("MANIFEST.tsv");
    let mut lines = manifest.lines();
    let header: Vec<&str> = lines.next().expect("header").split('\t').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let (c_file, c_closed, c_manifold, c_comp) = (
        col("file"),
        col("closed"),
        col("edge_manifold"),
        col("components"),
    );
    println!(
        "file\tgenus d/p\tparts\tloops d/p\tfeat d/p\tfeat spread %\tsource %\ttips d/p\tclass d/p\tgeneric\tdefault\tmax cells"
    );
    let (mut agree_generic, mut agree_default, mut total) = (0, 0, 0);

    for line in lines.filter(|l| !l.trim().is_empty()) {
        let cells: Vec<&str> = line.split('\t').collect();
        if cells[c_closed] != "yes" || cells[c_manifold] != "yes" || cells[c_comp] != "1" {
            continue;
        }
        if !cells[c_file].contains(&filter) {
            continue;
        }
        let raw = reebrig::io::read_mesh(&dir.join(cells[c_file])).expect("readable");
        let opts = |p, template: bool| {
            let mut o = RigOptions {
                proxy: p,
                proxy_options: ProxyOptions {
                    resolution: res,
                    ..ProxyOptions::default()
                },
                ..RigOptions::default()
            };
            if let Some(b) = std::env::var("SBETA").ok().and_then(|s| s.parse().ok()) {
                o.simplify.spatial_beta = b;
            }
            if let Some(b) = std::env::var("BETA").ok().and_then(|s| s.parse().ok()) {
                o.simplify.beta = b;
            }
            if let Some(b) = std::env::var("PERS").ok().and_then(|s| s.parse().ok()) {
                o.feature_options.min_persistence = b;
            }
            if let Some(b) = std::env::var("CLUSTER").ok().and_then(|s| s.parse().ok()) {
                o.feature_options.cluster_radius = b;
            }
            if std::env::var("NOPULL").is_ok() {
                o.embed.pull_inside = false;
            }
            if std::env::var("NOAXIS").is_ok() {
                o.embed.merge_axis = false;
            }
            if !template {
                o.morphology.template = reebrig::morphology::Template::None;
            }
            o
        };
        let quick = std::env::var("QUICK").is_ok();
        let tmpl = std::env::var("NOTEMPLATE").is_err();
        let dg = rig(&raw, &opts(ProxyPolicy::Never, quick && tmpl), &mut |_| {}).expect("direct");
        // `SELF`: the second rig is the direct path on the mesh split
        // 1 -> 4 (the same surface, another discretization), not the
        // proxy: how stable the direct path is under remeshing alone.
        let pg = if std::env::var("SELF").is_ok() {
            let mut fine = raw.clone();
            fine.faces = reebrig::shapes::subdivide(&mut fine.positions, &raw.faces);
            rig(&fine, &opts(ProxyPolicy::Never, quick && tmpl), &mut |_| {}).expect("split")
        } else {
            rig(&raw, &opts(ProxyPolicy::Always, quick && tmpl), &mut |_| {}).expect("proxy")
        };
        if quick {
            let sk = |r: &Rig| {
                let mut d: Vec<usize> = r.skeleton().branching().iter().map(|x| x.1).collect();
                d.retain(|&x| x > 0);
                d.sort_unstable();
                format!("{d:?}")
            };
            let diag = dg.conditioned.mesh.diagonal();
            let verdict = match dg.skeleton().branching_distance(pg.skeleton()) {
                Err(_) => "topology".to_string(),
                Ok(w) => format!("{:.1} %", 100.0 * w / diag),
            };
            let ok = dg
                .skeleton()
                .branching_distance(pg.skeleton())
                .is_ok_and(|w| w <= 0.02 * diag);
            total += 1;
            agree_default += ok as usize;
            if std::env::var("VERBOSE").is_ok() {
                for (name, r) in [("direct", &dg), ("proxy", &pg)] {
                    let mut deg: Vec<usize> = r.simplified.degrees();
                    deg.retain(|&d| d >= 3);
                    deg.sort_unstable();
                    eprintln!(
                        "  {name} simplified degrees {deg:?} loops {} axis {:?} root {:?} pulled {}",
                        r.simplified.loops(),
                        r.embedded.symmetry.axis_nodes.len(),
                        r.skeleton()
                            .joints()
                            .iter()
                            .position(|j| j.parent.is_none()),
                        r.embedded.pulled_inside
                    );
                    let sk = r.skeleton();
                    let other = if name == "direct" { &pg } else { &dg };
                    for (p, c) in sk.branching() {
                        let d = other
                            .skeleton()
                            .branching()
                            .iter()
                            .filter(|q| q.1 == c)
                            .map(|q| reebrig::mesh::vec3::dist(q.0, p))
                            .fold(f64::INFINITY, f64::min);
                        if d > 0.02 * diag {
                            let j = sk.nearest_joint(p);
                            eprintln!(
                                "  FAR {name} {c} kids {} off by {:.1} %: {:?}",
                                sk.joints()[j.idx()].name,
                                100.0 * d / diag,
                                sk.joints()[j.idx()].origin
                            );
                        }
                    }
                    for (p, c) in sk.branching() {
                        let j = sk.nearest_joint(p);
                        eprintln!(
                            "  {name} {c} kids at {:.3?} {}",
                            p.map(|x| x / diag),
                            sk.joints()[j.idx()].name
                        );
                    }
                }
            }
            println!(
                "{}\t{}\t{}\t{}\t{}\t{:?}/{:?}",
                cells[c_file],
                if ok { "agree" } else { "differs" },
                verdict,
                sk(&dg),
                sk(&pg),
                dg.morphology.class,
                pg.morphology.class
            );
            continue;
        }
        let dd = rig(&raw, &opts(ProxyPolicy::Never, true), &mut |_| {}).expect("direct");
        let pd = rig(&raw, &opts(ProxyPolicy::Always, true), &mut |_| {}).expect("proxy");
        let diag = dg.conditioned.mesh.diagonal();
        let proxy = pg.proxy.as_ref().expect("proxy");
        let cmp = |a: &Rig, b: &Rig| match a.skeleton().branching_distance(b.skeleton()) {
            Err(_) => {
                let deg = |r: &Rig| {
                    let mut d: Vec<usize> = r.skeleton().branching().iter().map(|x| x.1).collect();
                    d.retain(|&x| x > 0);
                    d.sort_unstable();
                    format!("{d:?}")
                };
                format!("topo {} vs {}", deg(a), deg(b))
            }
            Ok(w) => format!("{:.1}%", 100.0 * w / diag),
        };
        let ok = |a: &Rig, b: &Rig| {
            a.skeleton()
                .branching_distance(b.skeleton())
                .is_ok_and(|w| w <= 0.02 * diag)
        };
        total += 1;
        agree_generic += ok(&dg, &pg) as usize;
        agree_default += ok(&dd, &pd) as usize;

        if std::env::var("VERBOSE").is_ok() {
            for (name, r) in [("direct", &dg), ("proxy", &pg)] {
                let sk = r.skeleton();
                let mut kids = vec![0; sk.len()];
                for j in sk.joints() {
                    if let Some(p) = j.parent {
                        kids[p.idx()] += 1;
                    }
                }
                for (i, j) in sk.joints().iter().enumerate() {
                    if kids[i] != 1 || j.parent.is_none() {
                        let p = j.position.map(|x| x / diag);
                        let up = j.parent.map(|p| p.0 as i64).unwrap_or(-1);
                        eprintln!(
                            "  {name} j{i} parent j{up} kids {} at {:.3?} ({:?})",
                            kids[i], p, j.origin
                        );
                    }
                }
            }
        }
        let maxc = dg
            .conditioned
            .mesh
            .positions()
            .iter()
            .map(|&q| proxy.distance(q) / proxy.cell)
            .fold(0.0, f64::max);
        println!(
            "{}\t{:?}/{:?}\t{}\t{}/{}\t{}/{}\t{:.1}\t{:.1}\t{}/{}\t{:?}/{:?}\t{}\t{}\t{:.2}",
            cells[c_file],
            dg.conditioned.mesh.genus(),
            proxy.mesh.genus(),
            proxy.mesh.components().len(),
            dg.graph.loops(),
            pg.graph.loops(),
            dg.features.all().len(),
            pg.features.all().len(),
            100.0 * spread(&feature_points(&dg), &feature_points(&pg)) / diag,
            100.0
                * reebrig::mesh::vec3::dist(
                    dg.mesh().position(dg.source),
                    pg.mesh().position(pg.source)
                )
                / diag,
            dg.skeleton().leaves().len(),
            pg.skeleton().leaves().len(),
            dd.morphology.class,
            pd.morphology.class,
            cmp(&dg, &pg),
            cmp(&dd, &pd),
            maxc,
        );
    }
    println!("agree: generic {agree_generic}/{total}, default {agree_default}/{total}");
}
