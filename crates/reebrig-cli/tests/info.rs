//! `reebrig info` end to end: the JSON keys, the demo shape, a soup with a
//! bow tie written by the test, and the exit code on unreadable input.

use crate::common::{RunOk, reebrig};

const KEYS: [&str; 12] = [
    "vertices",
    "faces",
    "components",
    "boundary_loops",
    "boundary_edges",
    "non_manifold_edges",
    "non_manifold_vertices",
    "duplicate_positions",
    "degenerate_faces",
    "closed",
    "euler_characteristic",
    "genus",
];

fn info_json(args: &[&str]) -> serde_json::Value {
    let out = reebrig().arg("info").args(args).arg("--json").run_ok();
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn demo_json_has_every_key_as_read_and_conditioned() {
    let j = info_json(&[]);
    for k in KEYS {
        assert!(j.get(k).is_some(), "top-level {k}");
        assert!(j["conditioned"].get(k).is_some(), "conditioned {k}");
    }
    for k in ["file", "format", "conditioning"] {
        assert!(j.get(k).is_some(), "{k}");
    }
    assert_eq!(j["closed"], true);
    assert_eq!(j["genus"], 0);
    assert_eq!(j["conditioned"]["genus"], 0);
    // Deterministic: same bytes twice.
    let a = reebrig().args(["info", "--json"]).output().unwrap().stdout;
    let b = reebrig().args(["info", "--json"]).output().unwrap().stdout;
    assert_eq!(a, b);
}

#[test]
fn bow_tie_soup_has_no_genus_as_read_and_genus_zero_conditioned() {
    // Two tetrahedra sharing vertex 1 (1-based in OBJ), written by the test.
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 2 0 0\nv 1 1 0\nv 1 0 1\n\
               f 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n\
               f 2 6 5\nf 2 5 7\nf 5 6 7\nf 2 7 6\n";
    let dir = std::env::temp_dir().join(format!("reebrig-info-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bowtie.obj");
    std::fs::write(&path, obj).unwrap();
    let j = info_json(&[path.to_str().unwrap()]);
    assert_eq!(j["format"], "OBJ");
    assert_eq!(j["components"], 1);
    assert_eq!(j["non_manifold_vertices"], 1);
    assert_eq!(j["closed"], true);
    assert_eq!(j["euler_characteristic"], 3);
    assert!(j["genus"].is_null());
    let c = &j["conditioned"];
    assert_eq!(c["components"], 2);
    assert_eq!(c["genus"], 0);
    assert_eq!(c["vertices"], 8);
    assert_eq!(j["conditioning"]["vertices_split"], 1);
    let text = reebrig().arg("info").arg(&path).output().unwrap();
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(text.contains("non-manifold vertices"));
    assert!(text.contains("splitting"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn unreadable_input_exits_3_with_one_line() {
    let out = reebrig()
        .args(["info", "/nonexistent/mesh.obj", "--json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3));
    assert!(out.stdout.is_empty());
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("/nonexistent/mesh.obj"));
}

#[test]
fn the_path_follows_the_vertex_budget() {
    // The demo is one clean closed manifold: direct by default and with no
    // budget (0), through the proxy once its vertex count exceeds the budget.
    let j = info_json(&[]);
    assert_eq!(j["path"]["kind"], "direct", "{}", j["path"]);
    let n = j["conditioned"]["vertices"].as_u64().unwrap();
    let j = info_json(&["--vertex-budget", "0"]);
    assert_eq!(j["path"]["kind"], "direct", "{}", j["path"]);
    let below = (n - 1).to_string();
    let j = info_json(&["--vertex-budget", &below]);
    assert_eq!(j["path"]["kind"], "proxy", "{}", j["path"]);
    let reason = j["path"]["reason"].as_str().unwrap();
    assert!(reason.contains("above the budget"), "{reason}");
    let j = info_json(&["--vertex-budget", &n.to_string()]);
    assert_eq!(j["path"]["kind"], "direct", "{}", j["path"]);
}
