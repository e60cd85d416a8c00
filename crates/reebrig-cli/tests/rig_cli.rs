//! `reebrig rig`, `reebrig skeleton` and `reebrig batch` end to end: the
//! files written, the JSON keys outside tools read, exit codes, and no
//! partial output on failure.

use crate::common::{RunOk, ok_in, read_json, reebrig, run_in, tmp_dir};
use std::path::Path;

/// Rigs the demo quietly in `d` (GLB at its default path), writing the
/// skeleton JSON to `STEM.json` and the BVH to `STEM.bvh`.
fn rig_json_bvh(d: &Path, stem: &str) {
    let (json, bvh) = (format!("{stem}.json"), format!("{stem}.bvh"));
    ok_in(d, &["rig", "--quiet", "--json", &json, "--bvh", &bvh]);
}

#[test]
fn rig_writes_a_glb_and_the_json_of_the_skeleton() {
    let d = tmp_dir("demo");
    rig_json_bvh(&d, "demo");
    let glb = std::fs::read(d.join("demo.glb")).unwrap();
    assert_eq!(&glb[..4], b"glTF");
    let js = read_json(&d.join("demo.json"));
    let joints = js["joints"].as_array().unwrap();
    assert!(
        joints.len() >= 6,
        "a quadruped needs a joint per limb at least"
    );
    for (i, j) in joints.iter().enumerate() {
        assert!(j["name"].is_string());
        assert_eq!(j["position"].as_array().unwrap().len(), 3);
        match j["parent"].as_u64() {
            None => assert_eq!(i, 0, "only the root has no parent"),
            Some(p) => assert!((p as usize) < i),
        }
    }
    assert!(js["weights"].is_object() || js["weights"].is_array());
    let bvh = std::fs::read_to_string(d.join("demo.bvh")).unwrap();
    assert_eq!(
        bvh.matches("JOINT").count() + bvh.matches("ROOT").count(),
        joints.len()
    );
}

#[test]
fn json_dash_prints_the_rig_json_alone() {
    let d = tmp_dir("json-stdout");
    let out = ok_in(&d, &["rig", "--json", "-"]);
    let j: serde_json::Value =
        serde_json::from_slice(&out.stdout).expect("stdout is the JSON alone");
    assert!(!j["joints"].as_array().unwrap().is_empty());
    assert!(d.join("demo.glb").exists());
    assert!(!d.join("-").exists(), "no file named -");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn bad_input_exits_3_and_writes_nothing() {
    let d = tmp_dir("bad");
    std::fs::write(d.join("broken.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 9\n").unwrap();
    let out = run_in(&d, &["rig", "broken.obj", "-o", "broken.glb"]);
    assert_eq!(out.status.code(), Some(3));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("broken.obj"),
        "the message names the file: {err}"
    );
    assert!(!d.join("broken.glb").exists());
    assert_eq!(
        std::fs::read_dir(&d).unwrap().count(),
        1,
        "no temporary file left"
    );
    let out = reebrig().args(["rig", "--up", "w"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    // Finite but huge coordinates: named, once, and nothing written.
    std::fs::remove_file(d.join("broken.obj")).unwrap();
    let huge = "v 0 0 0\nv 1e300 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n";
    std::fs::write(d.join("huge.obj"), huge).unwrap();
    let out = run_in(&d, &["rig", "huge.obj", "-o", "huge.glb"]);
    assert_eq!(out.status.code(), Some(3));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("vertex 1") && err.contains("rescale"), "{err}");
    assert_eq!(err.matches("rescale").count(), 1, "said once: {err}");
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1, "nothing written");
}

#[test]
fn skeleton_json_and_picture() {
    let d = tmp_dir("skeleton");
    let out = ok_in(&d, &["skeleton", "--json", "-o", "s.svg"]);
    let js: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(js["joints"].as_array().is_some_and(|j| !j.is_empty()));
    assert!(js["symmetry"]["axis"].is_array());
    assert!(js["symmetry"]["twins"].is_array());
    let svg = std::fs::read_to_string(d.join("s.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("front") && svg.contains("side"));
}

#[test]
fn batch_goes_on_after_a_bad_file() {
    let d = tmp_dir("batch");
    let input = d.join("in");
    std::fs::create_dir_all(&input).unwrap();
    std::fs::write(input.join("garbage.ply"), b"ply\nformat nonsense\n").unwrap();
    // A tetrahedron that rigs.
    std::fs::write(
        input.join("tet.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n",
    )
    .unwrap();
    reebrig()
        .args(["batch"])
        .arg(&input)
        .arg("-o")
        .arg(d.join("out"))
        .arg("--quiet")
        .run_ok();
    let rep = read_json(&d.join("out/report.json"));
    let files = rep["files"].as_array().unwrap();
    assert_eq!(files.len(), 2);
    let by = |n: &str| files.iter().find(|f| f["file"] == n).unwrap().clone();
    assert_eq!(by("garbage.ply")["ok"], false);
    assert!(
        by("garbage.ply")["error"]
            .as_str()
            .unwrap()
            .contains("garbage.ply")
    );
    assert_eq!(by("tet.obj")["ok"], true);
    assert!(d.join("out/tet.glb").exists());
    let tsv = std::fs::read_to_string(d.join("out/report.tsv")).unwrap();
    assert_eq!(tsv.lines().count(), 3);
}

/// The morphology key (class, dot products, head, proportions),
/// semantic names in the JSON and the BVH, `--template none`, and a bad
/// `--template` refused with exit code 2.
#[test]
fn rig_reports_the_morphology_and_names_the_joints() {
    let d = tmp_dir("morph");
    rig_json_bvh(&d, "q");
    let js = read_json(&d.join("q.json"));
    let m = &js["morphology"];
    assert_eq!(m["class"], "quadruped", "{m}");
    assert_eq!(m["template"], "quadruped");
    for key in ["dot_pelvis", "dot_shoulders"] {
        let x = m[key].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&x), "{key} {x}");
    }
    assert!(m["head"]["confidence"].is_number());
    assert!(m["reveret"]["spine_tilt"].is_number() && m["reveret"]["legs_height"].is_number());
    let names: Vec<&str> = js["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["name"].as_str().unwrap())
        .collect();
    assert_eq!(names[0], "pelvis");
    for n in ["hip.L", "hip.R", "spine_2", "scapula.L", "head"] {
        assert!(names.contains(&n), "no {n} in {names:?}");
    }
    let bvh = std::fs::read_to_string(d.join("q.bvh")).unwrap();
    assert!(bvh.contains("ROOT pelvis") && bvh.contains("JOINT hip.L"));

    let out = run_in(
        &d,
        &["rig", "--quiet", "--template", "none", "--json", "g.json"],
    );
    assert!(out.status.success());
    let js = read_json(&d.join("g.json"));
    assert_eq!(js["morphology"]["template"], "none");
    assert_eq!(js["morphology"]["class"], "quadruped");
    assert!(
        js["joints"]
            .as_array()
            .unwrap()
            .iter()
            .all(|j| j["name"] != "pelvis")
    );

    let out = run_in(&d, &["rig", "--quiet", "--template", "dragon"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn rig_above_the_vertex_budget_takes_the_proxy_and_says_so() {
    let d = tmp_dir("budget");
    let out = ok_in(&d, &["rig", "--vertex-budget", "1000", "-o", "demo.glb"]);
    // The summary and its warnings go to standard output.
    let said = String::from_utf8(out.stdout).unwrap();
    assert!(said.contains("proxy path"), "{said}");
    assert!(said.contains("above the budget of 1000"), "{said}");
    let glb = std::fs::read(d.join("demo.glb")).unwrap();
    assert_eq!(&glb[..4], b"glTF");
    let bad = run_in(&d, &["rig", "--vertex-budget", "lots", "-o", "bad.glb"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(!d.join("bad.glb").exists());
}

/// `--rig-txt` writes RigNet's format: the joints of the JSON in the same
/// order, both in the mesh's own frame whatever `--scale` and `--up` say
/// (the JSON of the same rig without them), one skin line per vertex with
/// weights summing to 1, one root, and a `hier` line per other joint.
#[test]
fn rig_txt_and_json_list_the_joints_in_mesh_units_and_a_skin_line_per_vertex() {
    let d = tmp_dir("rigtxt");
    ok_in(
        &d,
        &[
            "rig",
            "-q",
            "--scale",
            "2",
            "--up",
            "z",
            "--json",
            "r.json",
            "--rig-txt",
            "r.txt",
        ],
    );
    let plain = tmp_dir("rigtxt-plain");
    ok_in(&plain, &["rig", "-q", "--json", "r.json"]);
    let unframed = read_json(&plain.join("r.json"));
    let js = read_json(&d.join("r.json"));
    let joints = js["joints"].as_array().unwrap();
    let text = std::fs::read_to_string(d.join("r.txt")).unwrap();
    let lines: Vec<Vec<&str>> = text
        .lines()
        .map(|l| l.split_whitespace().collect())
        .collect();
    let txt_joints: Vec<&Vec<&str>> = lines.iter().filter(|l| l[0] == "joints").collect();
    assert_eq!(txt_joints.len(), joints.len());
    assert_eq!(
        js["joints"], unframed["joints"],
        "--up/--scale moved the JSON"
    );
    for (t, j) in txt_joints.iter().zip(joints) {
        assert_eq!(t[1], j["name"].as_str().unwrap());
        for k in 0..3 {
            let in_txt: f64 = t[2 + k].parse().unwrap();
            let in_json = j["position"][k].as_f64().unwrap();
            assert!((in_txt - in_json).abs() < 1e-4, "{t:?} vs {j}");
        }
    }
    assert_eq!(lines.iter().filter(|l| l[0] == "root").count(), 1);
    assert_eq!(
        lines.iter().filter(|l| l[0] == "hier").count(),
        joints.len() - 1
    );
    let skins: Vec<&Vec<&str>> = lines.iter().filter(|l| l[0] == "skin").collect();
    let rows = js["weights"]["weights"].as_array().unwrap();
    assert_eq!(skins.len(), rows.len(), "one skin line per vertex");
    for (v, s) in skins.iter().enumerate() {
        assert_eq!(s[1].parse::<usize>().unwrap(), v);
        let sum: f64 = s[2..].chunks(2).map(|p| p[1].parse::<f64>().unwrap()).sum();
        assert!((sum - 1.0).abs() < 1e-5, "vertex {v}: {sum}");
    }
}
