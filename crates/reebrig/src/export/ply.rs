//! PLY with every vertex coloured by its main bone (the joint with the
//! largest weight), the picture of seed figure 6.1.
//!
//! Binary little-endian PLY written by hand (it is a few lines): `float x y
//! z`, `uchar red green blue` per vertex, `list uchar int vertex_indices`
//! per face, in the rig's vertex and face order and the export frame.
//! Colours come from [`joint_color`], a deterministic palette whose hues
//! step by the golden angle, so that neighbouring joint indices get well
//! separated colours.

use super::{ExportError, ExportOptions, Rig, atomic_write};
use std::path::Path;

/// The colour of joint `j`: hue `j * 137.507764` degrees (the golden angle)
/// modulo 360, saturation 0.65, value 0.95, as 8-bit RGB.
pub fn joint_color(j: u32) -> [u8; 3] {
    let h = (j as f64 * 137.507_764_050_037_85).rem_euclid(360.0) / 60.0;
    let (s, v) = (0.65, 0.95);
    let c = v * s;
    let x = c * (1.0 - (h.rem_euclid(2.0) - 1.0).abs());
    let (r, g, b) = match h as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = v - c;
    [r, g, b].map(|t| ((t + m) * 255.0).round().clamp(0.0, 255.0) as u8)
}

/// The coloured PLY of a rig, as bytes.
///
/// # Errors
/// [`ExportError`] from the rig checks and the export transform, and
/// [`ExportError::TooLarge`] over 2^31 vertices (PLY `int` indices).
pub fn ply_bytes(rig: &Rig, opts: &ExportOptions) -> Result<Vec<u8>, ExportError> {
    let framed = rig.framed(opts)?;
    let nv = framed.positions.len();
    let nf = framed.faces.len();
    if nv > i32::MAX as usize {
        return Err(ExportError::TooLarge {
            format: "PLY",
            bytes: nv as u64 * 15,
        });
    }
    let header = format!(
        "ply\nformat binary_little_endian 1.0\ncomment reebrig: vertices coloured by main joint\n\
         element vertex {nv}\nproperty float x\nproperty float y\nproperty float z\n\
         property uchar red\nproperty uchar green\nproperty uchar blue\n\
         element face {nf}\nproperty list uchar int vertex_indices\nend_header\n"
    );
    let mut out = Vec::with_capacity(header.len() + 15 * nv + 13 * nf);
    out.extend_from_slice(header.as_bytes());
    for (v, p) in framed.positions.iter().enumerate() {
        for c in p {
            out.extend_from_slice(&(*c as f32).to_le_bytes());
        }
        out.extend_from_slice(&joint_color(rig.weights.main_joint(v).0));
    }
    for t in &framed.faces {
        out.push(3);
        for &i in t {
            out.extend_from_slice(&(i as i32).to_le_bytes());
        }
    }
    Ok(out)
}

/// Writes the coloured PLY of a rig to `path` atomically.
///
/// # Errors
/// As [`ply_bytes`], and [`ExportError::Io`] naming the path.
pub fn write_ply(path: &Path, rig: &Rig, opts: &ExportOptions) -> Result<(), ExportError> {
    atomic_write(path, &ply_bytes(rig, opts)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::test_rig;
    use ply_rs_bw::ply::Property;

    #[test]
    fn reads_back_with_ply_rs_and_colours_follow_the_main_joint() {
        let o = test_rig::branching();
        let bytes = ply_bytes(&o.rig(), &ExportOptions::default()).unwrap();
        let parser = ply_rs_bw::parser::Parser::<ply_rs_bw::ply::DefaultElement>::new();
        let ply = parser
            .read_ply(&mut bytes.as_slice())
            .expect("ply-rs reads it");
        let verts = &ply.payload["vertex"];
        let faces = &ply.payload["face"];
        assert_eq!(verts.len(), o.positions.len());
        assert_eq!(faces.len(), o.faces.len());
        for (v, e) in verts.iter().enumerate() {
            let f = |k: &str| match e[k] {
                Property::Float(x) => x,
                _ => panic!("{k} is not a float"),
            };
            assert_eq!([f("x"), f("y"), f("z")], o.positions[v].map(|c| c as f32));
            let u = |k: &str| match e[k] {
                Property::UChar(x) => x,
                _ => panic!("{k} is not a uchar"),
            };
            assert_eq!(
                [u("red"), u("green"), u("blue")],
                joint_color(o.weights.main_joint(v).0)
            );
        }
        for (k, e) in faces.iter().enumerate() {
            match &e["vertex_indices"] {
                Property::ListInt(l) => assert_eq!(l, &o.faces[k].map(|i| i as i32).to_vec()),
                _ => panic!("not a list of int"),
            }
        }
    }

    #[test]
    fn palette_is_distinct_for_neighbouring_joints() {
        assert_eq!(joint_color(0), [242, 85, 85]); // hue 0: red at s 0.65, v 0.95
        for j in 0..64u32 {
            let a = joint_color(j);
            let b = joint_color(j + 1);
            let d: i32 = (0..3).map(|k| (a[k] as i32 - b[k] as i32).abs()).sum();
            assert!(d > 60, "joints {j} and {}: {a:?} {b:?}", j + 1);
        }
    }
}
