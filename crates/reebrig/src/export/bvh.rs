//! BVH (Biovision hierarchy) writer: the skeleton as a `HIERARCHY` and a
//! `MOTION` block with the rest pose as frame 0, optionally followed by a
//! test animation that bends every joint in turn.
//!
//! ## Conventions
//! - Joints are written depth-first from the root (children in joint
//!   order); the k-th `ROOT`/`JOINT` is `depth_first_order(skeleton)[k]`.
//! - `OFFSET`: the root's is its position; every other joint's is its
//!   position minus its parent's (in the export frame, see
//!   [`ExportOptions`]). A leaf gets an `End Site` whose offset continues
//!   its bone by a quarter of its length (`0 0.1 0` for a lone root or a
//!   zero-length bone), so that importers give the last bone a length.
//! - `CHANNELS`: the root `6 Xposition Yposition Zposition Zrotation
//!   Xrotation Yrotation`, the others `3 Zrotation Xrotation Yrotation`
//!   (the local rotation is `Rz * Rx * Ry`, angles in degrees). The root's
//!   position channels hold its absolute position (the rest frame repeats
//!   its offset), which is how Blender and most tools read them.
//! - Test animation ([`BvhOptions::test_animation`]): for each joint in
//!   depth-first order, `frames_per_bend` frames rotate it from 0 to
//!   `bend_degrees` about an axis perpendicular to its bone (the bone to
//!   its first child, or from its parent for a leaf) and as many frames
//!   bring it back.
//! - Numbers are printed with 6 decimals: deterministic text.

use super::{ExportError, ExportOptions, Rig, atomic_write};
use crate::mesh::vec3;
use crate::pose::quat;
use crate::skeleton::{JointId, Skeleton};
use std::fmt::Write;
use std::path::Path;

/// Options of the BVH writer.
#[derive(Clone, Debug, PartialEq)]
pub struct BvhOptions {
    /// Append the test animation (see the module doc). Default: false.
    pub test_animation: bool,
    /// Angle of each test bend, degrees. Default: 60.
    pub bend_degrees: f64,
    /// Frames to bend (and as many to come back). Default: 10.
    pub frames_per_bend: usize,
    /// Seconds per frame. Default: 1/30.
    pub frame_time: f64,
}

impl Default for BvhOptions {
    fn default() -> Self {
        BvhOptions {
            test_animation: false,
            bend_degrees: 60.0,
            frames_per_bend: 10,
            frame_time: 1.0 / 30.0,
        }
    }
}

/// The joints in depth-first order from the root, children in joint order
/// (#J): the order of the BVH hierarchy and of its channels.
pub fn depth_first_order(skeleton: &Skeleton) -> Vec<JointId> {
    let mut children: Vec<Vec<JointId>> = vec![Vec::new(); skeleton.len()];
    for (i, j) in skeleton.joints().iter().enumerate() {
        if let Some(p) = j.parent {
            children[p.idx()].push(JointId(i as u32));
        }
    }
    let mut out = Vec::with_capacity(skeleton.len());
    let mut stack = vec![JointId(0)];
    while let Some(j) = stack.pop() {
        out.push(j);
        stack.extend(children[j.idx()].iter().rev());
    }
    out
}

/// ZXY Euler angles (degrees) of a unit quaternion: `[z, x, y]` with
/// `R = Rz(z) Rx(x) Ry(y)`.
pub fn euler_zxy_degrees(q: [f64; 4]) -> [f64; 3] {
    let m = quat::to_matrix(q);
    // Rz Rx Ry: m[2][1] = sin x, m[2][0] = -cos x sin y, m[2][2] = cos x cos y,
    // m[0][1] = -sin z cos x, m[1][1] = cos z cos x.
    let x = m[2][1].clamp(-1.0, 1.0).asin();
    let (z, y) = if m[2][1].abs() < 1.0 - 1e-12 {
        ((-m[0][1]).atan2(m[1][1]), (-m[2][0]).atan2(m[2][2]))
    } else {
        // Gimbal lock: put everything in z.
        (m[1][0].atan2(m[0][0]), 0.0)
    };
    [z.to_degrees(), x.to_degrees(), y.to_degrees()]
}

/// Writes `v` with 6 decimals, `0.000000` for anything that would print as
/// `-0.000000`.
fn f6(out: &mut String, v: f64) {
    let v = if v.abs() < 5e-7 { 0.0 } else { v };
    let _ = write!(out, "{v:.6}");
}

/// Writes `v` as three 6-decimal numbers separated by spaces, then a line
/// break.
fn f6_line(out: &mut String, v: [f64; 3]) {
    for (k, c) in v.iter().enumerate() {
        if k > 0 {
            out.push(' ');
        }
        f6(out, *c);
    }
    out.push('\n');
}

/// The BVH text of a rig's skeleton (the mesh and weights are not used
/// beyond [`Rig::check`]).
///
/// # Errors
/// [`ExportError`] from the rig checks and the export transform.
pub fn bvh_string(
    rig: &Rig,
    opts: &ExportOptions,
    bvh: &BvhOptions,
) -> Result<String, ExportError> {
    let framed = rig.framed(opts)?;
    let mut out = String::from("HIERARCHY\n");
    write_hierarchy(&mut out, rig.skeleton, &framed.joints);
    let frames = frames(rig.skeleton, &framed.joints, bvh);
    write_motion(&mut out, framed.joints[0], &frames, bvh.frame_time);
    Ok(out)
}

/// Writes the `HIERARCHY` block (after its keyword): every joint depth-first
/// from the root with its offset and channels, and an `End Site` on each
/// leaf (see the module doc). `p` is the joint positions in the export frame.
fn write_hierarchy(out: &mut String, s: &Skeleton, p: &[[f64; 3]]) {
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); s.len()];
    for (i, j) in s.joints().iter().enumerate() {
        if let Some(q) = j.parent {
            children[q.idx()].push(i);
        }
    }
    // Recursive writer by explicit stack: open a joint at a depth, or
    // close the brace of a depth.
    enum Step {
        Open(usize, usize),
        Close(usize),
    }
    let mut stack = vec![Step::Open(0, 0)];
    while let Some(step) = stack.pop() {
        match step {
            Step::Open(i, d) => {
                write_joint(out, s, p, i, d, children[i].is_empty());
                stack.push(Step::Close(d));
                for &c in children[i].iter().rev() {
                    stack.push(Step::Open(c, d + 1));
                }
            }
            Step::Close(d) => {
                let _ = writeln!(out, "{}}}", "  ".repeat(d));
            }
        }
    }
}

/// Writes joint `i` at depth `d` up to its closing brace: the `ROOT` or
/// `JOINT` line, `OFFSET`, `CHANNELS`, and the `End Site` of a leaf.
fn write_joint(out: &mut String, s: &Skeleton, p: &[[f64; 3]], i: usize, d: usize, leaf: bool) {
    let ind = "  ".repeat(d);
    let j = &s.joints()[i];
    let off = match j.parent {
        None => p[i],
        Some(q) => vec3::sub(p[i], p[q.idx()]),
    };
    let _ = writeln!(
        out,
        "{ind}{} {}",
        if d == 0 { "ROOT" } else { "JOINT" },
        bvh_name(&j.name)
    );
    let _ = writeln!(out, "{ind}{{");
    out.push_str(&ind);
    out.push_str("  OFFSET ");
    f6_line(out, off);
    if d == 0 {
        let _ = writeln!(
            out,
            "{ind}  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"
        );
    } else {
        let _ = writeln!(out, "{ind}  CHANNELS 3 Zrotation Xrotation Yrotation");
    }
    if leaf {
        let tail = match j.parent {
            Some(q) if vec3::norm(vec3::sub(p[i], p[q.idx()])) > 0.0 => {
                vec3::scale(vec3::sub(p[i], p[q.idx()]), 0.25)
            }
            _ => [0.0, 0.1, 0.0],
        };
        let _ = writeln!(out, "{ind}  End Site");
        let _ = writeln!(out, "{ind}  {{");
        out.push_str(&ind);
        out.push_str("    OFFSET ");
        f6_line(out, tail);
        let _ = writeln!(out, "{ind}  }}");
    }
}

/// The frames (#frames by #J): per joint in depth-first order, its ZXY
/// angles. Frame 0 is the rest pose; the test animation, when asked for,
/// follows it (see the module doc).
fn frames(s: &Skeleton, p: &[[f64; 3]], bvh: &BvhOptions) -> Vec<Vec<[f64; 3]>> {
    let mut frames: Vec<Vec<[f64; 3]>> = vec![vec![[0.0; 3]; s.len()]];
    if bvh.test_animation && bvh.frames_per_bend > 0 {
        for (k, &j) in depth_first_order(s).iter().enumerate() {
            let axis = bend_axis(s, j, p);
            let n = bvh.frames_per_bend;
            for f in (1..=n).chain((0..n).rev()) {
                let a = bvh.bend_degrees * f as f64 / n as f64;
                let q = quat::from_axis_angle(axis, a.to_radians()).unwrap_or(quat::IDENTITY);
                let mut fr = vec![[0.0; 3]; s.len()];
                fr[k] = euler_zxy_degrees(q);
                frames.push(fr);
            }
        }
    }
    frames
}

/// Writes the `MOTION` block: the frame count and time, then per frame the
/// root position followed by every joint's angles.
fn write_motion(out: &mut String, root: [f64; 3], frames: &[Vec<[f64; 3]>], frame_time: f64) {
    let _ = writeln!(out, "MOTION\nFrames: {}", frames.len());
    out.push_str("Frame Time: ");
    f6(out, frame_time);
    out.push('\n');
    for fr in frames {
        let mut first = true;
        let mut push = |out: &mut String, v: f64| {
            if !first {
                out.push(' ');
            }
            first = false;
            f6(out, v);
        };
        for c in root {
            push(out, c);
        }
        for a in fr {
            for &c in a {
                push(out, c);
            }
        }
        out.push('\n');
    }
}

/// A unit axis perpendicular to the joint's bone (see the module doc).
fn bend_axis(s: &Skeleton, j: JointId, p: &[[f64; 3]]) -> [f64; 3] {
    let child = s.children(j).first().copied();
    let dir = match (child, s.joint(j).parent) {
        (Some(c), _) => vec3::sub(p[c.idx()], p[j.idx()]),
        (None, Some(q)) => vec3::sub(p[j.idx()], p[q.idx()]),
        (None, None) => [0.0, 1.0, 0.0],
    };
    // The coordinate axis least aligned with the bone, crossed with it.
    let a = dir.map(f64::abs);
    let e = if a[0] <= a[1] && a[0] <= a[2] {
        [1.0, 0.0, 0.0]
    } else if a[1] <= a[2] {
        [0.0, 1.0, 0.0]
    } else {
        [0.0, 0.0, 1.0]
    };
    let c = vec3::cross(dir, e);
    let n = vec3::norm(c);
    if n > 0.0 {
        vec3::scale(c, 1.0 / n)
    } else {
        [1.0, 0.0, 0.0]
    }
}

/// BVH names cannot hold white space: it is replaced by `_`.
fn bvh_name(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| if c.is_whitespace() { '_' } else { c })
        .collect();
    if s.is_empty() { "joint".into() } else { s }
}

/// Writes the BVH of a rig to `path` atomically.
///
/// # Errors
/// As [`bvh_string`], and [`ExportError::Io`] naming the path.
pub fn write_bvh(
    path: &Path,
    rig: &Rig,
    opts: &ExportOptions,
    bvh: &BvhOptions,
) -> Result<(), ExportError> {
    atomic_write(path, bvh_string(rig, opts, bvh)?.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::test_rig;

    /// A tiny BVH parser: (name, parent index, offset) per joint in file
    /// order, the channel count, and the frames.
    struct Parsed {
        joints: Vec<(String, Option<usize>, [f64; 3])>,
        end_sites: usize,
        channels: usize,
        frames: Vec<Vec<f64>>,
        declared_frames: usize,
    }

    fn parse(text: &str) -> Parsed {
        let mut toks = text.split_whitespace().peekable();
        assert_eq!(toks.next(), Some("HIERARCHY"));
        let mut joints = Vec::new();
        let mut stack: Vec<Option<usize>> = Vec::new(); // None = End Site
        let mut channels = 0;
        let mut end_sites = 0;
        loop {
            let t = toks.next().expect("unexpected end");
            match t {
                "ROOT" | "JOINT" => {
                    let name = toks.next().unwrap().to_string();
                    assert_eq!(toks.next(), Some("{"));
                    let parent = stack.iter().rev().find_map(|x| *x);
                    assert_eq!(t == "ROOT", stack.is_empty());
                    assert_eq!(toks.next(), Some("OFFSET"));
                    let o: Vec<f64> = (0..3)
                        .map(|_| toks.next().unwrap().parse().unwrap())
                        .collect();
                    joints.push((name, parent, [o[0], o[1], o[2]]));
                    stack.push(Some(joints.len() - 1));
                    assert_eq!(toks.next(), Some("CHANNELS"));
                    let n: usize = toks.next().unwrap().parse().unwrap();
                    assert_eq!(n, if t == "ROOT" { 6 } else { 3 });
                    for _ in 0..n {
                        assert!(toks.next().unwrap().ends_with("rotation") || t == "ROOT");
                    }
                    channels += n;
                }
                "End" => {
                    assert_eq!(toks.next(), Some("Site"));
                    assert_eq!(toks.next(), Some("{"));
                    assert_eq!(toks.next(), Some("OFFSET"));
                    for _ in 0..3 {
                        toks.next().unwrap().parse::<f64>().unwrap();
                    }
                    stack.push(None);
                    end_sites += 1;
                }
                "}" => {
                    stack.pop().expect("unbalanced braces");
                }
                "MOTION" => break,
                other => panic!("unexpected token {other}"),
            }
        }
        assert!(stack.is_empty());
        assert_eq!(toks.next(), Some("Frames:"));
        let declared_frames: usize = toks.next().unwrap().parse().unwrap();
        assert_eq!(toks.next(), Some("Frame"));
        assert_eq!(toks.next(), Some("Time:"));
        toks.next().unwrap().parse::<f64>().unwrap();
        let rest: Vec<f64> = toks.map(|t| t.parse().unwrap()).collect();
        assert_eq!(rest.len() % channels, 0);
        let frames = rest.chunks(channels).map(|c| c.to_vec()).collect();
        Parsed {
            joints,
            end_sites,
            channels,
            frames,
            declared_frames,
        }
    }

    #[test]
    fn hierarchy_parses_back_and_offsets_sum_to_positions() {
        let mut rigs = vec![test_rig::branching()];
        rigs.extend(test_rig::creatures());
        for o in rigs {
            hierarchy_of(&o);
        }
    }

    fn hierarchy_of(o: &test_rig::Owned) {
        let text = bvh_string(&o.rig(), &ExportOptions::default(), &BvhOptions::default()).unwrap();
        let b = parse(&text);
        let s = &o.skeleton;
        assert_eq!(b.joints.len(), s.len());
        assert_eq!(b.end_sites, s.leaves().len());
        assert_eq!(b.channels, 6 + 3 * (s.len() - 1));
        assert_eq!(b.frames.len(), 1);
        assert_eq!(b.declared_frames, 1);
        // Rest frame: root position then zeros.
        for k in 0..3 {
            assert!((b.frames[0][k] - s.joints()[0].position[k]).abs() <= 5e-7);
        }
        assert!(b.frames[0][3..].iter().all(|&x| x == 0.0));
        let mut world: Vec<[f64; 3]> = Vec::new();
        for (name, parent, off) in &b.joints {
            let w = match parent {
                None => *off,
                Some(q) => vec3::add(world[*q], *off),
            };
            let j = s.find(name).expect("a joint of the skeleton");
            assert!(vec3::dist(w, s.joint(j).position) < 1e-5, "{name}");
            // The parent in the file is the skeleton's parent.
            assert_eq!(
                parent.map(|q| b.joints[q].0.clone()),
                s.joint(j).parent.map(|q| s.joint(q).name.clone())
            );
            world.push(w);
        }
    }

    /// The rotation `Rz(z) Rx(x) Ry(y)` of ZXY angles in degrees.
    fn from_zxy_degrees([z, x, y]: [f64; 3]) -> [f64; 4] {
        let about = |axis, deg: f64| quat::from_axis_angle(axis, deg.to_radians()).unwrap();
        let qz = about([0.0, 0.0, 1.0], z);
        let qx = about([1.0, 0.0, 0.0], x);
        let qy = about([0.0, 1.0, 0.0], y);
        quat::mul(quat::mul(qz, qx), qy)
    }

    #[test]
    fn test_animation_bends_every_joint_in_turn() {
        let o = test_rig::branching();
        let opts = BvhOptions {
            test_animation: true,
            ..Default::default()
        };
        let b = parse(&bvh_string(&o.rig(), &ExportOptions::default(), &opts).unwrap());
        let n = o.skeleton.len();
        assert_eq!(b.frames.len(), 1 + n * 20);
        assert_eq!(b.declared_frames, b.frames.len());
        // Frame 10 of joint k's bend (its peak) rotates joint k only, by 60 degrees.
        for k in 0..n {
            let fr = &b.frames[1 + 20 * k + 9];
            for m in 0..n {
                let a = &fr[3 + 3 * m..6 + 3 * m];
                let q = from_zxy_degrees([a[0], a[1], a[2]]);
                let angle = 2.0 * q[3].abs().min(1.0).acos().to_degrees();
                if m == k {
                    assert!((angle - 60.0).abs() < 1e-3, "joint {k}: {angle}");
                } else {
                    assert!(angle < 1e-6);
                }
            }
        }
        // The last frame is back at rest.
        assert!(b.frames.last().unwrap()[3..].iter().all(|&x| x == 0.0));
    }

    #[test]
    fn euler_zxy_round_trips() {
        let mut s = 12345u64;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..200 {
            let q = quat::from_axis_angle([next(), next(), next()], next() * 3.0).unwrap();
            let [z, x, y] = euler_zxy_degrees(q);
            let r = from_zxy_degrees([z, x, y]);
            let d = (q[0] * r[0] + q[1] * r[1] + q[2] * r[2] + q[3] * r[3]).abs();
            assert!((d - 1.0).abs() < 1e-9, "{q:?} -> {z} {x} {y}");
        }
    }

    #[test]
    fn bvh_is_deterministic() {
        let o = test_rig::branching();
        let opts = BvhOptions {
            test_animation: true,
            ..Default::default()
        };
        let a = bvh_string(&o.rig(), &ExportOptions::default(), &opts).unwrap();
        let b = bvh_string(&o.rig(), &ExportOptions::default(), &opts).unwrap();
        assert_eq!(a, b);
    }
}
