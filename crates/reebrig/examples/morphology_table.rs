//! The morphology table of the project notes: class, head, dot products and
//! Reveret figures for the procedural creatures and the shared quadrupeds
//! and bipeds (`../shared/meshes`, skipped when absent).
//!
//! `cargo run --release --example morphology_table [MESH...]`

use reebrig::mesh::RawMesh;
use reebrig::rig::{RigOptions, rig};
use reebrig::shapes::{CreatureParams, biped, quadruped};
use std::time::Instant;

const SHARED: [&str; 20] = [
    "tosca_cat0.off",
    "tosca_dog0.off",
    "tosca_horse0.off",
    "tosca_wolf0.off",
    "tosca_centaur0.off",
    "tosca_michael0.off",
    "sumner_cat_reference.obj",
    "sumner_horse_cragl.obj",
    "sumner_elephant_cragl.obj",
    "odedstein_cat_lowres.obj",
    "odedstein_koala_lowres.obj",
    "magicarticulate_dog.obj",
    "magicarticulate_pig.obj",
    "alec_spot.obj",
    "alec_cow.obj",
    "libigl_horse_quad.obj",
    "puppeteer_spiderman.obj",
    "vlasic_samba.obj",
    "briceno_pdance.obj",
    "cragl_pjump.obj",
];

fn row(name: &str, raw: &RawMesh) {
    row_with(name, raw, &RigOptions::default());
}

fn row_with(name: &str, raw: &RawMesh, opts: &RigOptions) {
    let t = Instant::now();
    let r = match rig(raw, opts, &mut |_| {}) {
        Ok(r) => r,
        Err(e) => {
            println!("| {name} | error: {e} |");
            return;
        }
    };
    let m = &r.morphology;
    if let Ok(dir) = std::env::var("MORPH_SVG") {
        let svg = reebrig::picture::skeleton_svg(
            r.mesh().positions(),
            r.mesh().faces(),
            r.skeleton(),
            &Default::default(),
        );
        let _ = std::fs::write(std::path::Path::new(&dir).join(format!("{name}.svg")), svg);
    }
    if std::env::var("MORPH_DEBUG").is_ok() {
        let s = &r.simplified;
        let deg = s.degrees();
        eprintln!(
            "{name}: source node {:?}",
            r.simplified.node_of[r
                .graph
                .nodes
                .iter()
                .position(|n| n.vertex == r.source)
                .unwrap_or(0)]
        );
        eprintln!(
            "  axis {:?} arcs {:?}",
            r.embedded.symmetry.axis_nodes, r.embedded.symmetry.axis_arcs
        );
        eprintln!(
            "  mirror {:?} rot {:?}",
            r.embedded.symmetry.mirror, r.embedded.symmetry.rotational
        );
        for (k, a) in s.arcs.iter().enumerate() {
            eprintln!(
                "  arc {k}: {} (deg {}, f {:.3}) -> {} (deg {}, f {:.3}) w {:.3}",
                a.from,
                deg[a.from],
                s.nodes[a.from].value,
                a.to,
                deg[a.to],
                s.nodes[a.to].value,
                a.weight
            );
        }
    }
    let f = |x: Option<f64>| x.map_or("-".into(), |v| format!("{v:.2}"));
    let (bb_lo, bb_hi) =
        reebrig::mesh::bounding_box(r.mesh().positions()).unwrap_or(([0.0; 3], [0.0; 3]));
    let rel: Vec<String> = (0..3)
        .map(|k| {
            format!(
                "{:.2}",
                (m.head.position[k] - bb_lo[k]) / (bb_hi[k] - bb_lo[k]).max(1e-12)
            )
        })
        .collect();
    let cands: Vec<String> = m
        .head
        .candidates
        .iter()
        .map(|c| format!("{:.3}/{:.2}", c.thickness / r.mesh().diagonal(), c.branch))
        .collect();
    println!(
        "| {name} | {:?} | {} | {} ({}) conf {:.2} | {} | {} | {} | {} | {} | {} | {} | {:.2} s{} |",
        m.class,
        m.template,
        m.head.how,
        rel.join(","),
        m.head.confidence,
        cands.join(" "),
        m.head.mirror_pairs,
        f(m.dot_pelvis),
        f(m.dot_shoulders),
        f(m.reveret.as_ref().map(|x| x.spine_tilt)),
        f(m.reveret.as_ref().map(|x| x.legs_height)),
        r.skeleton().len(),
        t.elapsed().as_secs_f64(),
        if m.rerun {
            format!(" (rerun, first pass {:.2} s)", m.first_pass_seconds)
        } else {
            String::new()
        }
    );
}

fn raw_of(m: &reebrig::mesh::ManifoldMesh) -> RawMesh {
    RawMesh {
        positions: m.positions().to_vec(),
        faces: m.faces().to_vec(),
        non_triangle_faces: 0,
    }
}

fn main() {
    println!(
        "| mesh | class | template | head (bbox-relative xyz) | thickness/diag, branch of axis ends | mirror pairs | dot P | dot A | spine tilt | legs height | joints | time |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.is_empty() {
        let p = CreatureParams::default();
        for (name, c) in [
            ("procedural quadruped", quadruped(&p)),
            ("procedural biped", biped(&p)),
        ] {
            row(name, &raw_of(&c.mesh));
            let tips =
                reebrig::rig::Features::Vertices(c.tip_vertices().iter().map(|v| v.0).collect());
            let o = RigOptions {
                features: tips,
                ..RigOptions::default()
            };
            row_with(&format!("{name}, true tips"), &raw_of(&c.mesh), &o);
            if std::env::var("MORPH_DEBUG").is_ok() {
                let head = c
                    .skeleton
                    .leaves()
                    .iter()
                    .position(|&l| {
                        c.skeleton.names[l].contains("head")
                            || c.skeleton.names[l].contains("snout")
                    })
                    .unwrap_or(0);
                let o = RigOptions {
                    source: reebrig::rig::Source::Vertex(c.tip_vertices()[head].0),
                    ..RigOptions::default()
                };
                row_with(&format!("{name}, source on the head"), &raw_of(&c.mesh), &o);
            }
        }
    }
    let here = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let dir = [
        here.join("../../../shared/meshes"),
        here.join("../../shared/meshes"),
        std::path::PathBuf::from("/work/shared/meshes"),
    ]
    .into_iter()
    .find(|p| p.join("MANIFEST.tsv").is_file())
    .unwrap_or_default();
    let list: Vec<String> = if args.is_empty() {
        SHARED.iter().map(|s| s.to_string()).collect()
    } else {
        args
    };
    for name in list {
        let path = if std::path::Path::new(&name).exists() {
            std::path::PathBuf::from(&name)
        } else {
            dir.join(&name)
        };
        if !path.exists() {
            println!("| {name} | skipped: not found |");
            continue;
        }
        match reebrig::io::read_mesh(&path) {
            Ok(raw) => row(&name, &raw),
            Err(e) => println!("| {name} | read error: {e} |"),
        }
    }
}
