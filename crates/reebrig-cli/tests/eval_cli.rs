//! `reebrig eval` end to end: the JSON keys on stdout alone, the exit code
//! and message on a bad rig file, and the dataset mode on a folder with a
//! procedural quadruped (its true skeleton as the reference) and a broken
//! character that must not stop the run.

use crate::common::{RunOk, assert_exit, reebrig, tmp_dir};
use std::path::Path;

const KEYS: [&str; 11] = [
    "cd_j2j",
    "cd_j2b",
    "cd_b2b",
    "joints_pred",
    "joints_ref",
    "bones_inside",
    "max_children",
    "skin_precision",
    "skin_recall",
    "skin_l1",
    "skin_deformation",
];

const PRED: &str = "joints a 0 0 0\njoints b 0 1 0\nroot a\nhier a b\nskin 0 a 1\nskin 1 b 1\n";
const REF: &str = "joints p 0.5 0 0\njoints b 0.5 1 0\nroot p\nhier p b\nskin 0 p 1\nskin 1 b 1\n";

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

#[test]
fn json_on_stdout_alone_with_every_key() {
    let d = tmp_dir("eval-pair");
    let (pred, reference) = (write(&d, "pred.txt", PRED), write(&d, "ref.txt", REF));
    let out = reebrig()
        .args(["eval", &pred, &reference, "--json", "-"])
        .run_ok();
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).expect("only JSON on stdout");
    for k in KEYS {
        assert!(j.get(k).is_some(), "{k}");
    }
    assert_eq!(j.as_object().unwrap().len(), KEYS.len());
    // Joints half a unit apart over a unit-long reference: 50 %.
    assert!((j["cd_j2j"].as_f64().unwrap() - 0.5).abs() < 1e-12);
    assert_eq!(j["joints_pred"], 2);
    assert!(j["bones_inside"].is_null());
    // Joint "b" matches by name, "a" does not: precision 1/2 over the two
    // vertices (0 then 1).
    assert!((j["skin_precision"].as_f64().unwrap() - 0.5).abs() < 1e-12);
    let text = reebrig().args(["eval", &pred, &reference]).run_ok();
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(text.contains("CD-J2J") && text.contains("50.00"), "{text}");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn bad_rig_exits_3_naming_line_and_joint() {
    let d = tmp_dir("eval-bad");
    let pred = write(&d, "pred.txt", PRED);
    let bad = write(
        &d,
        "bad.txt",
        "joints p 0 0 0\njoints q 0 1 0\nroot p\nhier zed q\n",
    );
    let out = reebrig().args(["eval", &pred, &bad]).output().unwrap();
    assert_eq!(out.status.code(), Some(3));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("line 4") && err.contains("zed"), "{err}");
    let nan = write(&d, "nan.txt", "joints p 0 NaN 0\nroot p\n");
    let out = reebrig().args(["eval", &nan, &pred]).output().unwrap();
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr).contains("line 1"));
    std::fs::remove_dir_all(&d).unwrap();
}

/// The rig text of a procedural creature's true skeleton.
fn true_rig_text(s: &reebrig::shapes::TrueSkeleton) -> String {
    let rig = reebrig::io::rignet::SkeletonRig::try_new(
        s.names.clone(),
        s.joints.clone(),
        s.parents.iter().map(|p| p.map(|p| p as u32)).collect(),
        None,
    )
    .unwrap();
    reebrig::io::rignet::rig_text_string(&rig)
}

#[test]
fn dataset_rows_means_and_errors_in_rows() {
    let d = tmp_dir("eval-dataset");
    let c = reebrig::shapes::quadruped(&reebrig::shapes::CreatureParams::default());
    reebrig::io::write_obj(&d.join("dog.obj"), c.mesh.positions(), c.mesh.faces()).unwrap();
    write(&d, "dog_rig.txt", &true_rig_text(&c.skeleton));
    write(&d, "broken.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    write(&d, "broken_rig.txt", "joints p 0 0 0\nhier p q\n");
    write(&d, "lonely.obj", "v 0 0 0\n");
    write(
        &d,
        "MANIFEST.tsv",
        "name\tclass\tnotes\ndog\tquadruped\tx\nbroken\tother\ty\n",
    );
    let json = d.join("eval.json");
    let out = reebrig()
        .args(["eval", "--dataset"])
        .arg(&d)
        .arg("--json")
        .arg(&json)
        .run_ok();
    let table = String::from_utf8(out.stdout).unwrap();
    assert!(table.contains("dog") && table.contains("broken"), "{table}");
    assert!(
        table.contains("error: ") && table.contains("mean of 1/2"),
        "{table}"
    );
    let j: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let rows = j["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2, "lonely.obj has no rig");
    assert_eq!(rows[0]["name"], "broken");
    assert!(rows[0]["error"].as_str().unwrap().contains("line 2"));
    let dog = &rows[1];
    assert_eq!(dog["class_ref"], "quadruped");
    assert!(dog["skin_l1"].is_null());
    assert!(dog["cd_j2b"].as_f64().unwrap() < 0.1, "{dog}");
    assert!(dog["bones_inside"].as_f64().unwrap() > 0.5, "{dog}");
    assert_eq!(j["means"]["measured"], 1);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn dataset_set_passes_rig_options_by_name() {
    let d = tmp_dir("eval-dataset-set");
    let c = reebrig::shapes::quadruped(&reebrig::shapes::CreatureParams::default());
    reebrig::io::write_obj(&d.join("dog.obj"), c.mesh.positions(), c.mesh.faces()).unwrap();
    write(&d, "dog_rig.txt", &true_rig_text(&c.skeleton));
    let joints = |set: &[&str]| {
        let mut cmd = reebrig();
        cmd.args(["eval", "--quiet", "--json", "-", "--dataset"])
            .arg(&d);
        for s in set {
            cmd.args(["--set", s]);
        }
        let out = cmd.run_ok();
        let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        j["rows"][0]["joints_pred"].as_u64().unwrap()
    };
    // Arcs in pieces of at most 0.05 of the weight: more joints.
    let plain = joints(&["subdivide=none"]);
    let finer = joints(&["subdivide=gamma=0.05"]);
    assert!(finer > plain, "{finer} <= {plain}");
    // Bad pairs are bad input, named.
    let out = reebrig()
        .args(["eval", "--dataset"])
        .arg(&d)
        .args(["--set", "alpah=0.1"])
        .output()
        .unwrap();
    assert_exit(&out, 3, "alpah");
    let out = reebrig()
        .args(["eval", "--dataset"])
        .arg(&d)
        .args(["--set", "alpha"])
        .output()
        .unwrap();
    assert_exit(&out, 3, "NAME=VALUE");
    std::fs::remove_dir_all(&d).unwrap();
}
