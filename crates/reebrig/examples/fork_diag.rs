//! Diagnoses where the forks of one mesh go, directly and through the
//! proxy (issue 7): per path, every simplified node with its members (their
//! normalized field values and positions) and its arcs (the member each
//! attaches to), the feature points with their boundary values, and the
//! joints of the saddles.
//!
//! `cargo run --release --example fork_diag -- MESH`. Environment:
//! `SUBDIV` compares the direct path with itself on the mesh split 1 -> 4; `ONES` sets every tip's boundary value to 1; `TEMPLATE` keeps the template (default pipeline; without it, the generic
//! skeleton with one pass); `CURVE_direct=ARC`, `CURVE_proxy=ARC` print the
//! contour centroids and lengths along that simplified arc of each path.
use reebrig::proxy::{ProxyOptions, ProxyPolicy};
use reebrig::rig::{Rig, RigOptions, rig};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let raw = reebrig::io::read_mesh(std::path::Path::new(&args[1])).expect("readable");
    let tmpl = std::env::var("TEMPLATE").is_ok();
    let opts = |p| {
        let mut o = RigOptions {
            proxy: p,
            proxy_options: ProxyOptions {
                resolution: 128,
                ..ProxyOptions::default()
            },
            ..RigOptions::default()
        };
        if std::env::var("ONES").is_ok() {
            o.boundary_values = reebrig::field::features::BoundaryValues::Ones;
        }
        if !tmpl {
            o.morphology.template = reebrig::morphology::Template::None;
        }
        o
    };
    let d = rig(&raw, &opts(ProxyPolicy::Never), &mut |_| {}).expect("direct");
    // `SUBDIV`: the second rig is the direct path on the mesh split 1 -> 4
    // (the same surface, another discretization), not the proxy.
    let p = if std::env::var("SUBDIV").is_ok() {
        let mut fine = raw.clone();
        fine.faces = reebrig::shapes::subdivide(&mut fine.positions, &raw.faces);
        rig(&fine, &opts(ProxyPolicy::Never), &mut |_| {}).expect("subdivided")
    } else {
        rig(&raw, &opts(ProxyPolicy::Always), &mut |_| {}).expect("proxy")
    };
    let diag = d.conditioned.mesh.diagonal();
    if let Some(limb) = std::env::var("GAP")
        .ok()
        .and_then(|x| x.parse::<usize>().ok())
    {
        gap(&d, limb, p.proxy.as_ref().map_or(1.0, |x| x.cell), diag);
    }
    for (name, r) in [("direct", &d), ("proxy", &p)] {
        show(name, r, diag);
    }
    match d.skeleton().branching_distance(p.skeleton()) {
        Ok(w) => println!("branching distance {:.1} %", 100.0 * w / diag),
        Err(e) => println!("branching {e}"),
    }
}

fn show(name: &str, r: &Rig, diag: f64) {
    let s = &r.simplified;
    let g = &r.contour_graph;
    let deg = s.degrees();
    let range = g.range();
    let (lo, _) = r.field.range();
    let pos = |n: usize| r.mesh().position(r.graph.nodes[n].vertex).map(|x| x / diag);
    let sy = &r.embedded.symmetry;
    println!(
        "== {name}: field range {range:.4}, source node {:?} axis {:?} axis_arcs {:?} mirror {:?}",
        r.morphology.head.node, sy.axis_nodes, sy.axis_arcs, sy.mirror
    );
    for (n, node) in s.nodes.iter().enumerate() {
        let vals: Vec<String> = node
            .members
            .iter()
            .map(|&m| format!("{m}:{:.4}@{:.3?}", (g.values()[m] - lo) / range, pos(m)))
            .collect();
        let arcs: Vec<String> = s
            .arcs
            .iter()
            .enumerate()
            .filter(|(_, a)| a.from == n || a.to == n)
            .map(|(i, a)| {
                let first = if a.from == n {
                    g.arcs()[a.chain[0]].0
                } else {
                    g.arcs()[*a.chain.last().unwrap()].1
                };
                format!(
                    "a{i}{}{} w{:.3} at m{first}",
                    if a.from == n { "^" } else { "v" },
                    if a.from == n { a.to } else { a.from },
                    a.weight
                )
            })
            .collect();
        println!(
            "  n{n} deg {} axis {} : {} | {}",
            deg[n],
            sy.axis_nodes.contains(&n),
            vals.join(" "),
            arcs.join(", ")
        );
    }
    for (o, fate) in s.fate.iter().enumerate() {
        if let reebrig::simplify::Fate::Contracted(n) = fate {
            let (x, y) = g.arcs()[o];
            for back in [0.003, 0.01] {
                let level = g.values()[y] - back * range;
                let c = reebrig::reeb::contour(
                    r.mesh(),
                    &r.field,
                    &r.graph,
                    reebrig::reeb::ArcId(o as u32),
                    level,
                )
                .map(|c| {
                    format!(
                        "{:.3?} len {:.3}",
                        c.centroid.map(|v| v / diag),
                        c.length / diag
                    )
                });
                println!("  contracted arc {o} m{x}->m{y} into n{n}: {back} below its top {c:?}");
            }
        }
    }
    let cons = r
        .features
        .constraints(r.mesh(), reebrig::field::features::BoundaryValues::Distance)
        .unwrap();
    for (v, x) in &cons {
        println!(
            "  feature {} value {:.3} field {:.3} at {:.3?}",
            v.0,
            x,
            r.field.value(*v),
            r.mesh().position(*v).map(|c| c / diag)
        );
    }
    if let Some(arc) = std::env::var(format!("CURVE_{name}"))
        .ok()
        .and_then(|x| x.parse::<usize>().ok())
    {
        let a = &s.arcs[arc];
        let lo = g.values()[g.arcs()[a.chain[0]].0];
        let hi = g.values()[g.arcs()[*a.chain.last().unwrap()].1];
        for k in 0..=40 {
            let t = k as f64 / 40.0;
            let level = lo + t * (hi - lo) * 0.999 + 1e-9;
            let o = a
                .chain
                .iter()
                .copied()
                .find(|&o| {
                    let (x, y) = g.arcs()[o];
                    g.values()[x] <= level && level < g.values()[y]
                })
                .unwrap_or(a.chain[0]);
            if let Ok(c) = reebrig::reeb::contour(
                r.mesh(),
                &r.field,
                &r.graph,
                reebrig::reeb::ArcId(o as u32),
                level,
            ) {
                println!(
                    "  curve t {t:.3} level {:.4} len {:.3} centroid {:.3?}",
                    (level - lo) / range,
                    c.length / diag,
                    c.centroid.map(|x| x / diag)
                );
            }
        }
    }
    let sk = r.skeleton();
    for (i, j) in sk.joints().iter().enumerate() {
        if let Some(n) = r.embedded.joint_node[i]
            && deg[n] >= 2
        {
            println!(
                "  joint {i} {} node n{n} at {:.3?}",
                j.name,
                j.position.map(|x| x / diag)
            );
        }
    }
}

/// `GAP=ARC`: how close the surface of that simplified arc of the direct
/// rig comes to the rest of the mesh (vertices on other arcs, not within
/// 3 cells of its ends), per tenth of its value span, in proxy cells.
fn gap(r: &Rig, limb: usize, cell: f64, diag: f64) {
    let s = &r.simplified;
    let m = r.mesh();
    let on = |v: usize| match r.graph.vertex_arc[v] {
        reebrig::reeb::Place::Arc(a) => match s.fate[a.idx()] {
            reebrig::simplify::Fate::Arc(x) => x == limb,
            _ => false,
        },
        reebrig::reeb::Place::Node(_) => false,
    };
    let (lo, hi) = {
        let vals: Vec<f64> = (0..m.num_vertices())
            .filter(|&v| on(v))
            .map(|v| r.field.values()[v])
            .collect();
        (
            vals.iter().copied().fold(f64::INFINITY, f64::min),
            vals.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        )
    };
    let others: Vec<[f64; 3]> = (0..m.num_vertices())
        .filter(|&v| !on(v))
        .map(|v| m.positions()[v])
        .collect();
    let mut best = [f64::INFINITY; 10];
    let mut at = [[0.0; 3]; 10];
    for v in (0..m.num_vertices()).filter(|&v| on(v)) {
        let t = ((r.field.values()[v] - lo) / (hi - lo) * 10.0).min(9.0) as usize;
        let p = m.positions()[v];
        let d = others
            .iter()
            .map(|&q| reebrig::mesh::vec3::dist(p, q))
            .fold(f64::INFINITY, f64::min);
        if d < best[t] {
            best[t] = d;
            at[t] = p;
        }
    }
    for t in 0..10 {
        println!(
            "  gap arc {limb} tenth {t}: {:.2} cells at {:.3?}",
            best[t] / cell,
            at[t].map(|x| x / diag)
        );
    }
}
