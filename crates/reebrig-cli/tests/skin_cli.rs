//! `reebrig skin` end to end: on a procedural quadruped written as a
//! triangle soup with its true skeleton, the GLB, the rig text and the
//! JSON keep the rig's joints and order and weight every vertex; the
//! skeleton of a skinned GLB is read back (bad skeletons:
//! `skin_input_cli.rs`).

use crate::common::{assert_exit, ok_in, read_json, run_in, tmp_dir};
use reebrig::io::rignet::{SkeletonRig, read_skeleton, write_rig_text};
use reebrig::shapes::{CreatureParams, quadruped};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Writes the quadruped as a triangle soup OBJ (every corner its own
/// vertex) and its skeleton, scaled by `scale`, as `rig.txt`; returns the
/// rig and the vertex count.
pub(crate) fn setup(d: &Path, scale: f64) -> (SkeletonRig, usize) {
    let c = quadruped(&CreatureParams {
        resolution: 40,
        ..CreatureParams::default()
    });
    let mut obj = String::new();
    for t in c.mesh.faces() {
        for &v in t {
            let p = c.mesh.positions()[v as usize];
            let _ = writeln!(obj, "v {} {} {}", p[0], p[1], p[2]);
        }
    }
    for f in 0..c.mesh.num_faces() {
        let _ = writeln!(obj, "f {} {} {}", 3 * f + 1, 3 * f + 2, 3 * f + 3);
    }
    std::fs::write(d.join("mesh.obj"), obj).unwrap();
    let s = &c.skeleton;
    let rig = SkeletonRig::try_new(
        s.names.clone(),
        s.joints.iter().map(|p| p.map(|x| x * scale)).collect(),
        s.parents.iter().map(|p| p.map(|p| p as u32)).collect(),
        None,
    )
    .unwrap();
    write_rig_text(&d.join("rig.txt"), &rig).unwrap();
    (rig, 3 * c.mesh.num_faces())
}

/// `reebrig skin mesh.obj --skeleton RIG -o out.glb --rig-txt out.txt
/// --json out.json` and `extra`.
pub(crate) fn skin(d: &Path, rig: &str, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "skin",
        "mesh.obj",
        "--skeleton",
        rig,
        "-o",
        "out.glb",
        "--rig-txt",
        "out.txt",
        "--json",
        "out.json",
    ];
    args.extend_from_slice(extra);
    run_in(d, &args)
}

/// A fresh directory `name` set up ([`setup`], scale 1) and skinned
/// ([`skin`]): the directory, the rig, the vertex count and the rig read
/// back from `out.txt`.
pub(crate) fn skinned(name: &str) -> (PathBuf, SkeletonRig, usize, SkeletonRig) {
    let d = tmp_dir(name);
    let (rig, n) = setup(&d, 1.0);
    assert_exit(&skin(&d, "rig.txt", &["--quiet"]), 0, "");
    let out = read_skeleton(&d.join("out.txt"), Some(n)).unwrap();
    (d, rig, n, out)
}

#[test]
fn skin_keeps_the_joints_and_weights_every_vertex() {
    let (d, rig, n, out) = skinned("skin-ok");
    assert_eq!(out.names(), rig.names());
    assert_eq!(out.parents(), rig.parents());
    let w = out.weights().unwrap();
    assert_eq!(w.len(), n);
    for (v, row) in w.iter().enumerate() {
        let s: f64 = row.iter().map(|e| e.1).sum();
        assert!(
            !row.is_empty() && row.len() <= 4 && (s - 1.0).abs() < 1e-9,
            "vertex {v}: {row:?}"
        );
    }
    let js = read_json(&d.join("out.json"));
    assert_eq!(js["skin"]["domain"], "welded");
    // The GLB's skeleton, read back as a skeleton file: same joints, same order.
    let glb = read_skeleton(&d.join("out.glb"), None).unwrap();
    assert_eq!(glb.names(), rig.names());
    assert_eq!(glb.parents(), rig.parents());
    // Skinning again from the GLB's skeleton gives the same bytes.
    ok_in(
        &d,
        &[
            "skin",
            "mesh.obj",
            "--skeleton",
            "out.glb",
            "-o",
            "again.glb",
            "-q",
        ],
    );
    ok_in(
        &d,
        &[
            "skin",
            "mesh.obj",
            "--skeleton",
            "rig.txt",
            "-o",
            "twice.glb",
            "-q",
        ],
    );
    let bytes = std::fs::read(d.join("out.glb")).unwrap();
    assert_eq!(
        bytes,
        std::fs::read(d.join("twice.glb")).unwrap(),
        "not deterministic"
    );
}
