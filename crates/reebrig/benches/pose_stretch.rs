//! Rigid, blended and heat weights under test poses:
//! every joint that has a parent and a child is bent 60 degrees in turn
//! (about an axis perpendicular to its bone), the mesh is deformed by
//! linear blend skinning, and the stretch `| |e'| / |e| - 1 |` of the mesh
//! edges within 10 % of the bounding-box diagonal of the joint is measured.
//!
//! Run: `cargo bench -p reebrig --features bench --bench pose_stretch [-- MESH...]` (without meshes:
//! the procedural creatures). Prints a Markdown table.

use reebrig::mesh::{RawMesh, vec3};
use reebrig::pose::{Pose, deform_lbs};
use reebrig::rig::{RigOptions, WeightMethod, rig};
use reebrig::skeleton::JointId;
use reebrig::skin::SkinWeights;
use std::collections::BTreeSet;

struct Stretch {
    max: f64,
    mean: f64,
    bends: usize,
}

fn measure(raw: &RawMesh, method: WeightMethod) -> Result<(usize, Stretch), String> {
    let opts = RigOptions {
        weights: method,
        ..RigOptions::default()
    };
    let r = rig(raw, &opts, &mut |_| {}).map_err(|e| e.to_string())?;
    let sk = r.skeleton();
    let w = SkinWeights::from_sparse(&r.weights, sk.len()).map_err(|e| e.to_string())?;
    let mut edges = BTreeSet::new();
    for t in &raw.faces {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.insert((a.min(b), a.max(b)));
        }
    }
    let diag = reebrig::mesh::bounding_box(&raw.positions)
        .map(|(lo, hi)| vec3::dist(lo, hi))
        .unwrap_or(1.0);
    let (mut max, mut sum, mut count, mut bends) = (0.0f64, 0.0, 0usize, 0usize);
    for (i, j) in sk.joints().iter().enumerate() {
        let Some(p) = j.parent else { continue };
        if sk.children(JointId(i as u32)).is_empty() {
            continue;
        }
        let bone = vec3::sub(j.position, sk.joint(p).position);
        if vec3::norm(bone) < 1e-12 {
            continue;
        }
        let helper = if bone[0].abs() < 0.9 * vec3::norm(bone) {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        let axis = vec3::cross(bone, helper);
        let mut pose = Pose::rest(sk.len());
        pose.rotate(JointId(i as u32), axis, 60.0)
            .map_err(|e| e.to_string())?;
        let moved = deform_lbs(&raw.positions, &w, sk, &pose).map_err(|e| e.to_string())?;
        bends += 1;
        for &(a, b) in &edges {
            let (pa, pb) = (raw.positions[a as usize], raw.positions[b as usize]);
            if vec3::dist(pa, j.position).min(vec3::dist(pb, j.position)) > 0.1 * diag {
                continue;
            }
            let l0 = vec3::dist(pa, pb);
            if l0 <= 0.0 {
                continue;
            }
            let l1 = vec3::dist(moved[a as usize], moved[b as usize]);
            let s = (l1 / l0 - 1.0).abs();
            max = max.max(s);
            sum += s;
            count += 1;
        }
    }
    Ok((
        sk.len(),
        Stretch {
            max,
            mean: if count > 0 { sum / count as f64 } else { 0.0 },
            bends,
        },
    ))
}

fn main() {
    // `cargo bench` passes `--bench`: the flags are not meshes.
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let mut inputs: Vec<(String, RawMesh)> = Vec::new();
    let to_raw = |m: reebrig::mesh::ManifoldMesh| RawMesh::from(&m);
    if args.is_empty() {
        let p = reebrig::shapes::CreatureParams::default();
        inputs.push(("demo".into(), to_raw(reebrig::shapes::demo().mesh)));
        inputs.push((
            "quadruped".into(),
            to_raw(reebrig::shapes::quadruped(&p).mesh),
        ));
        inputs.push(("biped".into(), to_raw(reebrig::shapes::biped(&p).mesh)));
        inputs.push(("hand".into(), to_raw(reebrig::shapes::hand(&p).mesh)));
    } else {
        for a in &args {
            match reebrig::io::read_mesh(std::path::Path::new(a)) {
                Ok(m) => inputs.push((a.rsplit('/').next().unwrap_or(a).to_string(), m)),
                Err(e) => eprintln!("{e}"),
            }
        }
    }
    println!(
        "| mesh | joints | bends | rigid max | rigid mean | blend max | blend mean | heat max | heat mean | bone-heat max | bone-heat mean |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for (name, raw) in &inputs {
        match (
            measure(raw, WeightMethod::Rigid),
            measure(raw, WeightMethod::Blend),
            measure(raw, WeightMethod::Heat),
            measure(raw, WeightMethod::BoneHeat),
        ) {
            (Ok((n, r)), Ok((_, b)), Ok((_, h)), Ok((_, bh))) => println!(
                "| {name} | {n} | {} | {:.3} | {:.4} | {:.3} | {:.4} | {:.3} | {:.4} | {:.3} | {:.4} |",
                r.bends, r.max, r.mean, b.max, b.mean, h.max, h.mean, bh.max, bh.mean
            ),
            (Err(e), _, _, _) | (_, Err(e), _, _) | (_, _, Err(e), _) | (_, _, _, Err(e)) => {
                println!("| {name} | error: {e} |")
            }
        }
    }
}
