//! `reebrig skin` on bad input, end to end: a skeleton outside the mesh, a
//! joint far from any surface, a skeleton in other units (refused, or
//! scaled with `--fit`), a rig with no joints, a rig file that is not
//! there. Each refusal exits 3, names
//! what is wrong and what to do, and writes nothing.

use crate::common::{assert_exit, tmp_dir};
use crate::skin_cli::{setup, skin, skinned};
use reebrig::io::rignet::{SkeletonRig, read_skeleton, write_rig_text};
use std::path::Path;

/// The rig with every joint moved by `f`, written to `d/name`.
fn moved(d: &Path, rig: &SkeletonRig, name: &str, f: &dyn Fn(usize, [f64; 3]) -> [f64; 3]) {
    let r = SkeletonRig::try_new(
        rig.names().to_vec(),
        rig.positions()
            .iter()
            .enumerate()
            .map(|(i, &p)| f(i, p))
            .collect(),
        rig.parents().to_vec(),
        None,
    )
    .unwrap();
    write_rig_text(&d.join(name), &r).unwrap();
}

/// The mesh's bounding box and its diagonal.
fn bounds(d: &Path) -> ([f64; 3], [f64; 3], f64) {
    let m = reebrig::io::read_mesh(&d.join("mesh.obj")).unwrap();
    let (lo, hi) = reebrig::mesh::bounding_box(&m.positions).unwrap();
    (lo, hi, reebrig::mesh::vec3::dist(lo, hi))
}

#[test]
fn bad_skeletons_exit_3_name_the_fault_and_write_nothing() {
    let d = tmp_dir("skin-bad");
    let (rig, _) = setup(&d, 1.0);
    let (lo, hi, diag) = bounds(&d);
    // The whole skeleton beside the mesh (within reach of its box).
    moved(&d, &rig, "beside.txt", &|_, p| {
        [p[0], p[1], p[2] + 0.4 * diag]
    });
    // One joint (the last) far above the body (0.4 of the diagonal above
    // its box), the rest in place.
    let last = rig.len() - 1;
    let name = rig.names()[last].clone();
    moved(&d, &rig, "far.txt", &|i, p| {
        if i == last {
            [
                0.5 * (lo[0] + hi[0]),
                hi[1] + 0.4 * diag,
                0.5 * (lo[2] + hi[2]),
            ]
        } else {
            p
        }
    });
    moved(&d, &rig, "large.txt", &|_, p| p.map(|x| x * 100.0));
    moved(&d, &rig, "small.txt", &|_, p| p.map(|x| x * 0.01));
    std::fs::write(d.join("none.txt"), "# no joints\n").unwrap();
    let before = std::fs::read_dir(&d).unwrap().count();
    for (file, mentions) in [
        ("beside.txt", "does not fit this mesh"),
        ("beside.txt", "give the skeleton made for it"),
        ("far.txt", &format!("joint '{name}' lies outside the mesh")),
        ("far.txt", "move it into the body"),
        ("large.txt", "--fit"),
        ("small.txt", "other units"),
        ("small.txt", "--fit"),
        ("none.txt", "none.txt"),
        ("rig.bvh", "rig.bvh"),
    ] {
        assert_exit(&skin(&d, file, &[]), 3, mentions);
    }
    // --fit does not move a skeleton in the mesh's units elsewhere.
    assert_exit(&skin(&d, "beside.txt", &["--fit"]), 3, "beside.txt");
    assert_eq!(
        std::fs::read_dir(&d).unwrap().count(),
        before,
        "a file was written"
    );
}

#[test]
fn fit_scales_a_skeleton_in_other_units_to_the_mesh() {
    let (d, rig, n, reference) = skinned("skin-fit");
    for (file, scale) in [("cm.txt", 100.0), ("m.txt", 0.01), ("in.txt", 1.0 / 2.54)] {
        moved(&d, &rig, file, &|_, p| p.map(|x| x * scale));
        let out = skin(&d, file, &["--fit"]);
        assert_exit(&out, 0, "scaled by");
        let back = read_skeleton(&d.join("out.txt"), Some(n)).unwrap();
        for (a, b) in back.positions().iter().zip(rig.positions()) {
            assert!(
                reebrig::mesh::vec3::dist(*a, *b) < 1e-9,
                "{file}: {a:?} {b:?}"
            );
        }
        let (w, r) = (back.weights().unwrap(), reference.weights().unwrap());
        for (v, (a, b)) in w.iter().zip(r).enumerate() {
            let same = a.len() == b.len()
                && a.iter()
                    .zip(b)
                    .all(|(x, y)| x.0 == y.0 && (x.1 - y.1).abs() < 1e-6);
            assert!(
                same,
                "{file}: vertex {v}: {a:?} against {b:?} in the mesh's units"
            );
        }
    }
    // A skeleton already in the mesh's units is left as it is.
    let out = skin(&d, "rig.txt", &["--fit"]);
    assert_exit(&out, 0, "");
    assert!(!String::from_utf8_lossy(&out.stderr).contains("scaled by"));
}
