//! `reebrig field` end to end on the built-in demo shape and a written OBJ.

use std::process::Command;

fn reebrig(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_reebrig"))
        .args(args)
        .output()
        .expect("runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("reebrig-field-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

#[test]
fn json_report_has_the_keys_and_no_spurious_extremum() {
    let (code, out, err) = reebrig(&["field", "--json"]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in [
        "features",
        "source",
        "minima",
        "maxima",
        "saddles",
        "spurious_extrema",
        "seconds",
    ] {
        assert!(j.get(k).is_some(), "missing {k}");
    }
    assert_eq!(j["spurious_extrema"], 0);
    let f = j["features"].as_array().unwrap();
    assert!(f.contains(&j["source"]));
    // Banchoff on the sphere: #min + #max - #saddles = 2 (simple saddles).
    let (mi, ma, sa) = (
        j["minima"].as_i64().unwrap(),
        j["maxima"].as_i64().unwrap(),
        j["saddles"].as_i64().unwrap(),
    );
    assert!(mi + ma - sa <= 2 && mi >= 1 && ma >= 1);
    // Same input, same bytes (timings aside).
    let (_, out2, _) = reebrig(&["field", "--json"]);
    let mut a: serde_json::Value = serde_json::from_str(&out).unwrap();
    let mut b: serde_json::Value = serde_json::from_str(&out2).unwrap();
    a["seconds"] = serde_json::Value::Null;
    b["seconds"] = serde_json::Value::Null;
    assert_eq!(a, b);
}

#[test]
fn user_features_kinds_and_ply_output() {
    let ply = tmp("f.ply");
    let p = ply.to_str().unwrap();
    let (code, out, err) = reebrig(&[
        "field",
        "--features",
        "0,5,40",
        "--source",
        "5",
        "--json",
        "-o",
        p,
    ]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(j["source"], 5);
    assert_eq!(j["features"], serde_json::json!([0, 5, 40]));
    assert_eq!(j["spurious_extrema"], 0);
    let bytes = std::fs::read(&ply).unwrap();
    assert!(bytes.starts_with(b"ply\n"));
    assert!(String::from_utf8_lossy(&bytes[..400]).contains("quality"));
    for kind in ["distance", "height"] {
        let (code, _, err) = reebrig(&["field", "--kind", kind, "--json"]);
        assert_eq!(code, 0, "{kind}: {err}");
    }
    let (code, _, err) = reebrig(&["field", "--kind", "distance", "--heat"]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn bad_feature_input_exits_3_with_a_message() {
    let (code, _, err) = reebrig(&["field", "--features", "0,99999"]);
    assert_eq!(code, 3);
    assert!(err.contains("99999"), "{err}");
    let (code, _, err) = reebrig(&["field", "--features", "3,3"]);
    assert_eq!(code, 3);
    assert!(err.contains("both vertex 3"), "{err}");
    let (code, _, err) = reebrig(&["field", "--points", "0,0,9"]);
    assert_eq!(code, 3);
    assert!(err.contains("from the surface"), "{err}");
}

#[test]
fn bad_feature_syntax_exits_2_saying_what_is_expected() {
    for (args, expected) in [
        (["--features", "x"], "not a vertex id"),
        (["--features", "1,-2"], "not a vertex id"),
        (["--points", "0,0"], "expected three finite numbers x,y,z"),
        (
            ["--points", "0,0,1;a,b,c"],
            "expected three finite numbers x,y,z",
        ),
        (["--axis", "0,1,0;1,0,0"], "give one x,y,z"),
        (["--axis", "0,inf,0"], "expected three finite numbers x,y,z"),
    ] {
        let mut a = vec!["field"];
        a.extend(args);
        let (code, _, err) = reebrig(&a);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(
            err.contains(args[0]) && err.contains(expected),
            "{args:?}: {err}"
        );
    }
}
