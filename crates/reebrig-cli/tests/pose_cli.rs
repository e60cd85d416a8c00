//! `reebrig demo-rig` and `reebrig pose` end to end.

use crate::common::{assert_exit, reebrig, tmp_dir};

use std::path::Path;
use std::process::Output;

/// Runs `reebrig pose INPUT EXTRA... -o OUT`, whatever the exit.
fn pose(input: impl AsRef<Path>, extra: &[&str], out: impl AsRef<Path>) -> Output {
    reebrig()
        .arg("pose")
        .arg(input.as_ref())
        .args(extra)
        .arg("-o")
        .arg(out.as_ref())
        .output()
        .unwrap()
}

fn read_obj(p: &Path) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let text = std::fs::read_to_string(p).unwrap();
    let mut v = Vec::new();
    let mut f = Vec::new();
    for line in text.lines() {
        let t: Vec<&str> = line.split_whitespace().collect();
        match t.first() {
            Some(&"v") => v.push([
                t[1].parse().unwrap(),
                t[2].parse().unwrap(),
                t[3].parse().unwrap(),
            ]),
            Some(&"f") => f.push([
                t[1].parse().unwrap(),
                t[2].parse().unwrap(),
                t[3].parse().unwrap(),
            ]),
            _ => {}
        }
    }
    (v, f)
}

fn demo(d: &Path) {
    let st = reebrig()
        .args(["demo-rig", "--subdivisions", "3", "-o"])
        .arg(d)
        .status()
        .unwrap();
    assert!(st.success());
    for f in ["demo.glb", "demo.bvh", "demo.json", "demo.ply"] {
        assert!(d.join(f).is_file(), "{f} missing");
    }
}

#[test]
fn pose_bends_the_upper_half_about_the_middle_joint() {
    let d = tmp_dir("bend");
    demo(&d);
    let glb = d.join("demo.glb");
    let st = reebrig()
        .arg("pose")
        .arg(&glb)
        .arg("-o")
        .arg(d.join("rest.obj"))
        .status()
        .unwrap();
    assert!(st.success());
    let (rest, faces) = read_obj(&d.join("rest.obj"));
    assert_eq!(rest.len(), 642);
    assert_eq!(faces.len(), 1280);
    for lbs_or_dqs in [None, Some("--dqs")] {
        let mut c = reebrig();
        c.arg("pose")
            .arg(&glb)
            .args(["--rotate", "middle=z,90", "-o"])
            .arg(d.join("bent.obj"));
        if let Some(flag) = lbs_or_dqs {
            c.arg(flag);
        }
        assert!(c.status().unwrap().success());
        let (bent, f2) = read_obj(&d.join("bent.obj"));
        assert_eq!(f2, faces);
        let (mut moved, mut still) = (0, 0);
        for (a, b) in rest.iter().zip(&bent) {
            // Rigid demo weights: above y = 0.6 + (a little) everything is
            // bound to `middle`, below 0.6 to `root`.
            if a[1] > 0.65 {
                // 90 degrees about z through (0, 0.6, 0): (x, y) -> (0.6 - y... )
                let e = [-(a[1] - 0.6), 0.6 + a[0], a[2]];
                for k in 0..3 {
                    assert!((b[k] - e[k]).abs() < 1e-5, "{a:?} -> {b:?}, expected {e:?}");
                }
                moved += 1;
            } else if a[1] < 0.55 {
                assert_eq!(a, b);
                still += 1;
            }
        }
        assert!(moved > 200 && still > 200, "{moved} {still}");
    }
    // A joint by skin index and a vector axis give the same as by name.
    let st = reebrig()
        .arg("pose")
        .arg(&glb)
        .args(["--rotate", "1=0,0,2,90", "-o"])
        .arg(d.join("bent2.obj"))
        .status()
        .unwrap();
    assert!(st.success());
    let (a, fa) = read_obj(&d.join("bent2.obj"));
    let (b, fb) = read_obj(&d.join("bent.obj"));
    assert!(fa == fb && a.len() == b.len());
    for (x, y) in a.iter().zip(&b) {
        assert!(
            (0..3).all(|k| (x[k] - y[k]).abs() < 1e-12),
            "{x:?} vs {y:?}"
        );
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn pose_errors_exit_codes_and_no_partial_output() {
    let d = tmp_dir("errors");
    demo(&d);
    let glb = d.join("demo.glb");
    let out = d.join("x.obj");
    let o = pose(&glb, &["--rotate", "nope=z,9"], &out);
    assert_exit(&o, 3, "nope");
    // A bad syntax is a usage error: exit 2, saying what is expected.
    for (bad, expected) in [
        ("middle=w,9", "is not x, y, z or a,b,c"),
        ("middle=z", "expected JOINT=AXIS,DEGREES"),
        ("middle=z,abc", "is not a number"),
        ("middle=0,0,0,9", "the axis is zero"),
        ("middle", "expected JOINT=AXIS,DEGREES"),
    ] {
        let o = pose(&glb, &["--rotate", bad], &out);
        assert_exit(&o, 2, expected);
        assert!(
            String::from_utf8_lossy(&o.stderr).contains("--rotate"),
            "{bad}"
        );
    }
    assert!(!out.exists());
    // Not a GLB: exit 3 naming the file.
    let o = pose(d.join("demo.json"), &[], &out);
    assert_exit(&o, 3, "demo.json");
    // A truncated GLB: exit 3, no panic.
    let bytes = std::fs::read(&glb).unwrap();
    std::fs::write(d.join("cut.glb"), &bytes[..bytes.len() / 2]).unwrap();
    let o = pose(d.join("cut.glb"), &[], &out);
    assert_exit(&o, 3, "");
    // Output directory missing: exit 4, nothing created.
    let o = pose(&glb, &[], d.join("no").join("x.obj"));
    assert_exit(&o, 4, "");
    assert!(!d.join("no").exists());
    std::fs::remove_dir_all(&d).unwrap();
}

/// A rig pose cannot read (no skin) is refused with exit code 3 and a
/// message that says so; what the reader refuses and why is tested in the
/// library (`reebrig::io::skinned`).
#[test]
fn rigs_pose_cannot_read_are_refused() {
    let d = tmp_dir("foreign");
    demo(&d);
    let bytes = std::fs::read(d.join("demo.glb")).unwrap();
    let out = d.join("x.obj");
    // Blank out the skin reference in place: the JSON chunk keeps its length.
    let at = bytes
        .windows(9)
        .position(|w| w == br#","skin":0"#)
        .expect("the demo mesh node has a skin");
    let mut unskinned = bytes.clone();
    unskinned[at..at + 9].fill(b' ');
    std::fs::write(d.join("noskin.glb"), unskinned).unwrap();
    let o = pose(d.join("noskin.glb"), &[], &out);
    assert_exit(&o, 3, "skin");
    assert!(!out.exists());
    std::fs::remove_dir_all(&d).unwrap();
}
