//! The command line itself: a bad value exits 2 and says what is
//! expected, `-q/--quiet` is taken by every subcommand.

use crate::common::{RunOk, reebrig, tmp_dir};

/// Runs `reebrig ARGS` expecting exit code 2; returns its stderr.
fn usage_error(args: &[&str]) -> String {
    let out = reebrig().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    err
}

#[test]
fn a_bad_enum_value_exits_2_and_lists_the_choices() {
    for (args, choices) in [
        (
            &["rig", "--laplacian", "x"][..],
            &["robust", "cotan", "delaunay"][..],
        ),
        (&["rig", "--proxy", "x"], &["auto", "always", "never"]),
        (&["rig", "--pieces", "x"], &["attach", "ignore"]),
        (
            &["rig", "--template", "dragon"],
            &["auto", "quadruped", "biped", "none"],
        ),
        (&["rig", "--names", "x"], &["semantic", "mixamo"]),
        (
            &["rig", "--weights", "x"],
            &["bone-heat", "heat", "blend", "rigid"],
        ),
        (&["rig", "--up", "w"], &["y", "z"]),
        (
            &["field", "--kind", "x"],
            &["harmonic", "distance", "height"],
        ),
        (&["graph", "--axis", "w"], &["principal", "x", "y", "z"]),
    ] {
        let err = usage_error(args);
        for c in choices {
            assert!(err.contains(c), "{args:?}: {c} not named in {err}");
        }
    }
}

#[test]
fn a_bad_point_list_or_number_exits_2_and_says_what_is_expected() {
    for (args, expected) in [
        (&["rig", "--root", "1:2"][..], "x:y:z"),
        (&["rig", "--features", "1,x"], "vertex id"),
        (&["rig", "--features", "1:2:3,4"], "x:y:z"),
        (&["rig", "--source", "a"], "vertex id or a point"),
        (&["rig", "--alpha", "2"], "auto or a number in [0, 1]"),
        (&["rig", "--subdivide", "gamma=0"], "(0, 1]"),
        (&["rig", "--subdivide", "sometimes"], "gamma=G"),
        (&["rig", "--beta", "1.5"], "[0, 1]"),
        (&["rig", "--sigma", "0.5"], "[0, 0.5)"),
        (&["rig", "--scale", "0"], "positive"),
        (&["rig", "--proxy-resolution", "4"], "8..=1024"),
    ] {
        let err = usage_error(args);
        assert!(
            err.contains(expected),
            "{args:?}: {expected:?} not in {err}"
        );
    }
}

#[test]
fn quiet_prints_nothing_on_every_subcommand() {
    let d = tmp_dir("quiet");
    std::fs::create_dir_all(d.join("in")).unwrap();
    std::fs::write(
        d.join("in/tet.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n",
    )
    .unwrap();
    reebrig()
        .current_dir(&d)
        .args(["demo-rig", "--subdivisions", "2"])
        .run_ok();
    let commands: [&[&str]; 8] = [
        &["rig", "-q", "-o", "r.glb"],
        &["skeleton", "-q"],
        &["info", "-q"],
        &["field", "-q"],
        &["graph", "-q"],
        &["pose", "demo.glb", "-q", "-o", "p.obj"],
        &["demo-rig", "-q", "--mesh", "in/tet.obj"],
        &["-q", "info"],
    ];
    for args in commands {
        let out = reebrig().current_dir(&d).args(args).run_ok();
        assert!(
            out.stdout.is_empty(),
            "{args:?}: {:?}",
            String::from_utf8_lossy(&out.stdout)
        );
        assert!(
            out.stderr.is_empty(),
            "{args:?}: {:?}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    // Batch keeps its one summary line.
    let out = reebrig()
        .current_dir(&d)
        .args(["batch", "in", "-o", "out", "--quiet"])
        .run_ok();
    assert_eq!(String::from_utf8_lossy(&out.stdout).lines().count(), 1);
    // --json is still printed.
    let out = reebrig()
        .current_dir(&d)
        .args(["info", "-q", "--json"])
        .run_ok();
    assert!(serde_json::from_slice::<serde_json::Value>(&out.stdout).is_ok());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn the_rig_summary_reports_the_wall_time_of_the_whole_command() {
    let d = tmp_dir("walltime");
    let t = std::time::Instant::now();
    let out = reebrig()
        .current_dir(&d)
        .args(["rig", "-o", "demo.glb"])
        .run_ok();
    let wall = t.elapsed().as_secs_f64();
    let said = String::from_utf8(out.stdout).unwrap();
    let secs: f64 = said
        .split(" s in all")
        .next()
        .and_then(|s| s.rsplit(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no time in {said}"));
    assert!(
        secs > 0.0 && secs <= wall + 0.01,
        "{secs} s said, {wall} s measured"
    );
    std::fs::remove_dir_all(&d).unwrap();
}
