//! `reebrig graph`: JSON keys and values on the built-in torus, the SVG
//! file, exit codes on bad input.

use crate::common::{RunOk, reebrig, tmp_dir};

#[test]
fn graph_json_of_the_built_in_torus() {
    let out = reebrig()
        .args(["graph", "--kind", "height", "--axis", "x", "--json"])
        .run_ok();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["loops"], 1);
    assert_eq!(v["components"], 1);
    let nodes = v["nodes"].as_array().unwrap();
    let kinds: Vec<&str> = nodes.iter().map(|n| n["kind"].as_str().unwrap()).collect();
    assert_eq!(kinds, ["minimum", "saddle", "saddle", "maximum"]);
    for (i, n) in nodes.iter().enumerate() {
        assert_eq!(n["id"], i);
        assert!(n["value"].is_number() && n["vertex"].is_number());
        assert!(n["multiplicity"].is_number());
    }
    let arcs = v["arcs"].as_array().unwrap();
    assert_eq!(arcs.len(), 4);
    for a in arcs {
        assert!(a["from"].as_u64().unwrap() < a["to"].as_u64().unwrap());
    }
    // Deterministic: same bytes twice.
    let again = reebrig()
        .args(["graph", "--kind", "height", "--axis", "x", "--json"])
        .output()
        .unwrap();
    assert_eq!(out.stdout, again.stdout);
}

#[test]
fn graph_writes_an_svg_and_rejects_bad_input() {
    let dir = tmp_dir("graph");
    let svg = dir.join("g.svg");
    reebrig()
        .args(["graph", "--kind", "distance", "-o"])
        .arg(&svg)
        .run_ok();
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.starts_with("<svg") && s.trim_end().ends_with("</svg>"));
    assert!(s.contains("minimum") && s.contains("maximum"));
    let bad = dir.join("bad.obj");
    std::fs::write(&bad, "v 0 0 0\nf 1 2 3\n").unwrap();
    let out = reebrig().arg("graph").arg(&bad).output().unwrap();
    assert_eq!(out.status.code(), Some(3));
    let out = reebrig()
        .args(["graph", "--kind", "height", "--source", "99999"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3));
    std::fs::remove_dir_all(&dir).unwrap();
}
