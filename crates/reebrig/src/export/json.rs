//! The rig as JSON, for outside tools:
//!
//! ```text
//! {
//!   "joints": [{"name": "hips", "position": [x, y, z], "parent": null, "side": "center", "twin": null}, ...],
//!   "symmetry": ...,                       (only when given: passed through as is)
//!   "weights": {"indices": [[j0, j1, j2, j3], ...], "weights": [[w0, w1, w2, w3], ...]}
//! }
//! ```
//!
//! The keys `joints`, `name`, `position`, `parent` and `weights` are fixed
//! (outside tools read them); `parent` and `twin` are joint indices into
//! `joints` or `null`; `side` is `"center"`, `"left"` or `"right"`.
//! Positions are in the export frame ([`ExportOptions`]); `weights` rows
//! follow the mesh's vertex order, with the conventions of
//! [`crate::skin`]. One joint and one weight row per line: the file is
//! readable and diffable, and deterministic.

use super::{ExportError, ExportOptions, Rig, atomic_write};
use serde::Serialize;
use std::fmt::Write;
use std::path::Path;

#[derive(Serialize)]
struct JointOut<'a> {
    name: &'a str,
    position: [f64; 3],
    parent: Option<u32>,
    side: crate::skeleton::Side,
    twin: Option<u32>,
}

/// The JSON text of a rig; `symmetry` (for instance the report of
/// [`crate::embed::symmetry`]) is written as is under `"symmetry"` when
/// given.
///
/// # Errors
/// [`ExportError`] from the rig checks and the export transform.
pub fn json_string(
    rig: &Rig,
    opts: &ExportOptions,
    symmetry: Option<&serde_json::Value>,
) -> Result<String, ExportError> {
    let extra: Vec<(&str, &serde_json::Value)> =
        symmetry.map(|s| ("symmetry", s)).into_iter().collect();
    json_string_with(rig, opts, &extra)
}

/// As [`json_string`], with any extra top-level keys written as is, in
/// order, between `joints` and `weights` (for instance `symmetry` and
/// `morphology`).
///
/// # Errors
/// [`ExportError`] from the rig checks and the export transform.
pub fn json_string_with(
    rig: &Rig,
    opts: &ExportOptions,
    extra: &[(&str, &serde_json::Value)],
) -> Result<String, ExportError> {
    let framed = rig.framed(opts)?;
    let enc = |e: serde_json::Error| ExportError::Internal {
        format: "JSON",
        message: e.to_string(),
    };
    let mut out = String::from("{\n  \"joints\": [\n");
    let n = rig.skeleton.len();
    for (i, j) in rig.skeleton.joints().iter().enumerate() {
        let jo = JointOut {
            name: &j.name,
            position: framed.joints[i],
            parent: j.parent.map(|p| p.0),
            side: j.side,
            twin: j.twin.map(|t| t.0),
        };
        let _ = write!(out, "    {}", serde_json::to_string(&jo).map_err(enc)?);
        out.push_str(if i + 1 < n { ",\n" } else { "\n" });
    }
    out.push_str("  ],\n");
    for (key, value) in extra {
        let _ = writeln!(
            out,
            "  {}: {},",
            serde_json::to_string(key).map_err(enc)?,
            serde_json::to_string(value).map_err(enc)?
        );
    }
    out.push_str("  \"weights\": {\n    \"indices\": [\n");
    let nv = rig.weights.len();
    for (v, row) in rig.weights.indices().iter().enumerate() {
        let _ = write!(out, "      [{},{},{},{}]", row[0], row[1], row[2], row[3]);
        out.push_str(if v + 1 < nv { ",\n" } else { "\n" });
    }
    out.push_str("    ],\n    \"weights\": [\n");
    for (v, row) in rig.weights.weights().iter().enumerate() {
        // serde_json prints the shortest representation that reads back
        // to the same f32.
        let _ = write!(out, "      {}", serde_json::to_string(row).map_err(enc)?);
        out.push_str(if v + 1 < nv { ",\n" } else { "\n" });
    }
    out.push_str("    ]\n  }\n}\n");
    Ok(out)
}

/// The JSON of `reebrig rig --json` (and of the front ends that write the
/// same file): the joints, then `symmetry` and `morphology` as given (the
/// reports of [`crate::rig::Rig::symmetry_json`] and of the rig's
/// [`crate::morphology::Morphology`]), then the weights, in the mesh's own
/// frame whatever the frame of the other files written (as RigNet's text:
/// it overlays the mesh as read).
///
/// # Errors
/// As [`json_string_with`].
pub fn rig_json_string(
    rig: &Rig,
    symmetry: &serde_json::Value,
    morphology: &serde_json::Value,
) -> Result<String, ExportError> {
    json_string_with(
        rig,
        &ExportOptions::default(),
        &[("symmetry", symmetry), ("morphology", morphology)],
    )
}

/// Writes the JSON of a rig to `path` atomically.
///
/// # Errors
/// As [`json_string`], and [`ExportError::Io`] naming the path.
pub fn write_json(
    path: &Path,
    rig: &Rig,
    opts: &ExportOptions,
    symmetry: Option<&serde_json::Value>,
) -> Result<(), ExportError> {
    atomic_write(path, json_string(rig, opts, symmetry)?.as_bytes())
}

/// Writes [`json_string_with`] to `path` atomically.
///
/// # Errors
/// As [`json_string_with`], and [`ExportError::Io`] naming the path.
pub fn write_json_with(
    path: &Path,
    rig: &Rig,
    opts: &ExportOptions,
    extra: &[(&str, &serde_json::Value)],
) -> Result<(), ExportError> {
    atomic_write(path, json_string_with(rig, opts, extra)?.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::test_rig;
    use crate::skeleton::JointId;

    #[test]
    fn keys_present_and_values_read_back() {
        let mut o = test_rig::branching();
        let mut joints = o.skeleton.joints().to_vec();
        joints[2].twin = Some(JointId(4));
        joints[4].twin = Some(JointId(2));
        joints[2].side = crate::skeleton::Side::Left;
        o.skeleton = crate::skeleton::Skeleton::new(joints).unwrap();
        let sym = serde_json::json!({"axis": [0, 1, 5], "classes": [[2, 4]]});
        let text = json_string(&o.rig(), &ExportOptions::default(), Some(&sym)).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).expect("valid JSON");
        let js = v["joints"].as_array().unwrap();
        assert_eq!(js.len(), o.skeleton.len());
        for (j, src) in js.iter().zip(o.skeleton.joints()) {
            for key in ["name", "position", "parent", "side", "twin"] {
                assert!(j.get(key).is_some(), "missing {key}");
            }
            assert_eq!(j["name"], src.name.as_str());
            let p: Vec<f64> = j["position"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            assert_eq!(p, src.position.to_vec());
            assert_eq!(j["parent"].as_u64(), src.parent.map(|p| p.0 as u64));
        }
        assert!(js[0]["parent"].is_null());
        assert_eq!(js[2]["twin"], 4);
        assert_eq!(js[2]["side"], "left");
        assert_eq!(v["symmetry"], sym);
        let w = &v["weights"];
        let ix = w["indices"].as_array().unwrap();
        let wt = w["weights"].as_array().unwrap();
        assert_eq!(ix.len(), o.positions.len());
        assert_eq!(wt.len(), o.positions.len());
        for (v, row) in wt.iter().enumerate() {
            let r: Vec<f32> = row
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap() as f32)
                .collect();
            assert_eq!(r, o.weights.weights()[v].to_vec());
            let s: f32 = r.iter().sum();
            assert!((s - 1.0).abs() < 1e-6);
        }
        // Without symmetry there is no "symmetry" key.
        let plain: serde_json::Value =
            serde_json::from_str(&json_string(&o.rig(), &ExportOptions::default(), None).unwrap())
                .unwrap();
        assert!(plain.get("symmetry").is_none());
        assert_eq!(
            text,
            json_string(&o.rig(), &ExportOptions::default(), Some(&sym)).unwrap()
        );
    }
}
