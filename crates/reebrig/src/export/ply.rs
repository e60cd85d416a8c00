//! PLY with every vertex coloured by its main bone (the joint with the
//! largest weight), the picture of seed figure 6.1.
//!
//! Binary little-endian PLY written by [`crate::io::write_ply_to`]: `double
//! x y z`, `uchar red green blue` per vertex, `list uchar int
//! vertex_indices` per face, in the rig's vertex and face order and the
//! export frame.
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
    if nv > i32::MAX as usize {
        return Err(ExportError::TooLarge {
            format: "PLY",
            bytes: nv as u64 * 27,
        });
    }
    let colors: Vec<[u8; 3]> = (0..nv)
        .map(|v| joint_color(rig.weights.main_joint(v).0))
        .collect();
    let mut out = Vec::with_capacity(300 + 27 * nv + 13 * framed.faces.len());
    crate::io::write_ply_to(
        &mut out,
        &framed.positions,
        &framed.faces,
        None,
        Some(&colors),
        crate::io::PlyEncoding::BinaryLittleEndian,
    )
    .map_err(|e| ExportError::Internal {
        format: "PLY",
        message: e.to_string(),
    })?;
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

    /// Hand decoding of the binary body: per vertex 3 f64 + 3 u8, per
    /// face a u8 count and 3 i32.
    #[test]
    fn reads_back_and_colours_follow_the_main_joint() {
        let o = test_rig::branching();
        let bytes = ply_bytes(&o.rig(), &ExportOptions::default()).unwrap();
        let end = b"end_header\n";
        let h = bytes.windows(end.len()).position(|w| w == end).unwrap() + end.len();
        let header = std::str::from_utf8(&bytes[..h]).unwrap();
        assert!(header.contains("format binary_little_endian 1.0"));
        assert!(header.contains(&format!("element vertex {}", o.positions.len())));
        assert!(header.contains("property uchar red\nproperty uchar green\nproperty uchar blue"));
        let mut at = h;
        for (v, p) in o.positions.iter().enumerate() {
            for c in p {
                let x = f64::from_le_bytes(bytes[at..at + 8].try_into().unwrap());
                assert_eq!(x, *c);
                at += 8;
            }
            assert_eq!(bytes[at..at + 3], joint_color(o.weights.main_joint(v).0));
            at += 3;
        }
        for f in &o.faces {
            assert_eq!(bytes[at], 3);
            for (k, &i) in f.iter().enumerate() {
                let s = at + 1 + 4 * k;
                assert_eq!(
                    i32::from_le_bytes(bytes[s..s + 4].try_into().unwrap()),
                    i as i32
                );
            }
            at += 13;
        }
        assert_eq!(at, bytes.len());
        // The io reader reads the same mesh back.
        let m = crate::io::read_mesh_bytes(&bytes, std::path::Path::new("x.ply"), None).unwrap();
        assert_eq!(m.positions, o.positions);
        assert_eq!(m.faces, o.faces);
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
