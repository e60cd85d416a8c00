//! The skeleton over the mesh's silhouette in three orthographic views
//! (front, side, top), side by side in one SVG.
//!
//! The silhouette of each view is the mesh's triangles rasterized on a grid
//! of [`PictureOptions::resolution`] cells along the longest side, written
//! as runs of cells (a few hundred rectangles, whatever the mesh size).
//! Joints are dots (centre: grey, twins: the lower id of a pair orange, the
//! other blue), bones are lines, the root is a red ring, tips carry their
//! names in the front view.
//!
//! Views (right-handed, the mesh's own axes): front looks along -z (x
//! right, y up); side along -x with -z to the right, so that the front
//! view's x and the side view's depth agree; top along -y (x right, z
//! down). All three views share one scale: the bounding box of the mesh and
//! the joints.

use super::escape_xml;
use crate::mesh::bounding_box;
use crate::skeleton::Skeleton;
use std::fmt::Write;

/// Options of [`skeleton_svg`].
#[derive(Clone, Debug, PartialEq)]
pub struct PictureOptions {
    /// Silhouette cells along the longest side of a view (at least 8 are
    /// used). Raise it for thin limbs that vanish between cells.
    /// Default: 160.
    pub resolution: usize,
    /// Pixel size of one view's longest side. Default: 320.
    pub view_size: f64,
    /// Write the names of the tips (front view). Default: true.
    pub labels: bool,
}

impl Default for PictureOptions {
    fn default() -> Self {
        PictureOptions {
            resolution: 160,
            view_size: 320.0,
            labels: true,
        }
    }
}

/// A projection: (horizontal, vertical-up) coordinates of a point.
type Projection = fn([f64; 3]) -> [f64; 2];

/// The three views: name and projection.
const VIEWS: [(&str, Projection); 3] = [
    ("front", |p| [p[0], p[1]]),
    ("side", |p| [-p[2], p[1]]),
    ("top", |p| [p[0], -p[2]]),
];

/// Pixels between and around the views.
const MARGIN: f64 = 24.0;
/// Pixels above the views for their titles.
const TITLE: f64 = 16.0;

/// Renders the skeleton over the silhouette of the mesh (`positions` #V by
/// 3, `faces` #F by 3 indices into `positions`) in three views, side by
/// side. Deterministic; never fails (an empty mesh and skeleton give empty
/// views).
///
/// ```
/// use reebrig::skeleton::{Joint, JointId, JointOrigin, Side, Skeleton};
/// let m = reebrig::shapes::icosphere(1.0, 1);
/// let j = Joint { name: "root".into(), position: [0.0; 3], parent: None,
///     origin: JointOrigin::Template, twin: None, side: Side::Center };
/// let s = Skeleton::new(vec![j]).unwrap();
/// let svg = reebrig::view::skeleton_svg(m.positions(), m.faces(), &s, &Default::default());
/// assert!(svg.starts_with("<svg") && svg.contains("front"));
/// ```
pub fn skeleton_svg(
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    skeleton: &Skeleton,
    opts: &PictureOptions,
) -> String {
    let (lo, hi) = joint_and_mesh_box(positions, skeleton);
    let size = opts.view_size;
    let width = 3.0 * (size + MARGIN) + MARGIN;
    let height = size + 2.0 * MARGIN + TITLE;
    let mut out = String::new();
    let _ = write!(
        out,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="sans-serif" font-size="10">
<rect width="100%" height="100%" fill="#ffffff"/>
"##
    );
    for (vi, (name, proj)) in VIEWS.iter().enumerate() {
        let view = View::new(vi, *proj, lo, hi, size);
        let _ = writeln!(
            out,
            r##"<text x="{:.1}" y="{:.1}" font-size="12" fill="#333333">{name}</text>"##,
            view.ox,
            MARGIN + 4.0
        );
        let grid = Silhouette::rasterize(&view, positions, faces, opts.resolution);
        grid.write_runs(&mut out, &view);
        write_bones(&mut out, skeleton, &view);
        write_joints(&mut out, skeleton, &view);
        if opts.labels && vi == 0 {
            write_tip_labels(&mut out, skeleton, &view);
        }
    }
    let _ = writeln!(
        out,
        r##"<text x="{:.1}" y="{:.1}" fill="#555555">{} joints; root ringed in red; twins orange/blue</text>"##,
        MARGIN,
        height - 6.0,
        skeleton.len()
    );
    out.push_str("</svg>\n");
    out
}

/// The bounding box of the vertices and the joints together (the unit box
/// when both are empty).
fn joint_and_mesh_box(positions: &[[f64; 3]], skeleton: &Skeleton) -> ([f64; 3], [f64; 3]) {
    let mut all: Vec<[f64; 3]> = positions.to_vec();
    all.extend(skeleton.joints().iter().map(|j| j.position));
    bounding_box(&all).unwrap_or(([0.0; 3], [1.0; 3]))
}

/// One view: its projection, pixel origin and scale, and the projected box.
struct View {
    proj: Projection,
    /// Pixel origin (top left) of the view.
    ox: f64,
    oy: f64,
    /// The projected box: horizontal minimum, vertical maximum.
    min_h: f64,
    max_h: f64,
    min_v: f64,
    max_v: f64,
    /// The longer side of the projected box (at least 1e-12).
    extent: f64,
    /// Pixels per unit.
    scale: f64,
}

impl View {
    /// The `index`-th view of the box `lo..hi`, `size` pixels on its longer side.
    fn new(index: usize, proj: Projection, lo: [f64; 3], hi: [f64; 3], size: f64) -> Self {
        let (a0, a1) = (proj(lo), proj(hi));
        let (min_h, max_h) = (a0[0].min(a1[0]), a0[0].max(a1[0]));
        let (min_v, max_v) = (a0[1].min(a1[1]), a0[1].max(a1[1]));
        let extent = (max_h - min_h).max(max_v - min_v).max(1e-12);
        View {
            proj,
            ox: MARGIN + index as f64 * (size + MARGIN),
            oy: MARGIN + TITLE,
            min_h,
            max_h,
            min_v,
            max_v,
            extent,
            scale: size / extent,
        }
    }

    /// Pixel coordinates of a point.
    fn to_px(&self, p: [f64; 3]) -> (f64, f64) {
        let q = (self.proj)(p);
        (
            self.ox + (q[0] - self.min_h) * self.scale,
            self.oy + (self.max_v - q[1]) * self.scale,
        )
    }
}

/// The cells of a view covered by the mesh, row by row from the top.
struct Silhouette {
    /// Cell side, in mesh units.
    cell: f64,
    /// Cells across and down.
    nh: usize,
    nv: usize,
    /// `nh * nv` flags, row-major.
    covered: Vec<bool>,
}

impl Silhouette {
    /// Marks every cell whose centre lies in a projected triangle.
    fn rasterize(
        view: &View,
        positions: &[[f64; 3]],
        faces: &[[u32; 3]],
        resolution: usize,
    ) -> Self {
        let n = resolution.max(8);
        let cell = view.extent / n as f64;
        let nh = (((view.max_h - view.min_h) / cell).ceil() as usize).clamp(1, n);
        let nv = (((view.max_v - view.min_v) / cell).ceil() as usize).clamp(1, n);
        let mut covered = vec![false; nh * nv];
        let (min_h, max_v) = (view.min_h, view.max_v);
        let cx = |x: f64| ((x - min_h) / cell).floor() as isize;
        let cy = |y: f64| ((max_v - y) / cell).floor() as isize;
        for t in faces {
            let p: Vec<[f64; 2]> = t
                .iter()
                .map(|&i| (view.proj)(positions[i as usize]))
                .collect();
            let (x0, x1) = (
                cx(p[0][0].min(p[1][0]).min(p[2][0])).max(0),
                cx(p[0][0].max(p[1][0]).max(p[2][0])).min(nh as isize - 1),
            );
            let (y0, y1) = (
                cy(p[0][1].max(p[1][1]).max(p[2][1])).max(0),
                cy(p[0][1].min(p[1][1]).min(p[2][1])).min(nv as isize - 1),
            );
            for gy in y0..=y1 {
                for gx in x0..=x1 {
                    let c = [
                        min_h + (gx as f64 + 0.5) * cell,
                        max_v - (gy as f64 + 0.5) * cell,
                    ];
                    if in_triangle(c, p[0], p[1], p[2]) {
                        covered[gy as usize * nh + gx as usize] = true;
                    }
                }
            }
        }
        Silhouette {
            cell,
            nh,
            nv,
            covered,
        }
    }

    /// Writes one rectangle per run of covered cells in a row (each 0.3
    /// pixel wider and taller, so that neighbouring runs leave no seam).
    fn write_runs(&self, out: &mut String, view: &View) {
        let px = self.cell * view.scale;
        let nh = self.nh;
        for gy in 0..self.nv {
            let row = &self.covered[gy * nh..(gy + 1) * nh];
            let mut gx = 0;
            while gx < nh {
                if !row[gx] {
                    gx += 1;
                    continue;
                }
                let start = gx;
                while gx < nh && row[gx] {
                    gx += 1;
                }
                let _ = writeln!(
                    out,
                    r##"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="#d5dbe3"/>"##,
                    view.ox + start as f64 * px,
                    view.oy + gy as f64 * px,
                    (gx - start) as f64 * px + 0.3,
                    px + 0.3
                );
            }
        }
    }
}

/// Writes one line per bone.
fn write_bones(out: &mut String, skeleton: &Skeleton, view: &View) {
    for (p, c) in skeleton.bones() {
        let (x0, y0) = view.to_px(skeleton.joint(p).position);
        let (x1, y1) = view.to_px(skeleton.joint(c).position);
        let _ = writeln!(
            out,
            r##"<line x1="{x0:.2}" y1="{y0:.2}" x2="{x1:.2}" y2="{y1:.2}" stroke="#1b2631" stroke-width="2" stroke-linecap="round"/>"##
        );
    }
}

/// Writes a dot per joint (coloured by twin pair) and a ring on the root.
fn write_joints(out: &mut String, skeleton: &Skeleton, view: &View) {
    for (i, j) in skeleton.joints().iter().enumerate() {
        let (x, y) = view.to_px(j.position);
        let colour = match j.twin {
            Some(t) if t.idx() > i => "#e67e22",
            Some(_) => "#2e86c1",
            None => "#555555",
        };
        let _ = writeln!(
            out,
            r##"<circle cx="{x:.2}" cy="{y:.2}" r="3.2" fill="{colour}"/>"##
        );
        if i == 0 {
            let _ = writeln!(
                out,
                r##"<circle cx="{x:.2}" cy="{y:.2}" r="6" fill="none" stroke="#c0392b" stroke-width="1.5"/>"##
            );
        }
    }
}

/// Writes the name of each tip beside it.
fn write_tip_labels(out: &mut String, skeleton: &Skeleton, view: &View) {
    for leaf in skeleton.leaves() {
        let j = skeleton.joint(leaf);
        let (x, y) = view.to_px(j.position);
        let _ = writeln!(
            out,
            r##"<text x="{:.2}" y="{:.2}" fill="#1b2631">{}</text>"##,
            x + 5.0,
            y - 4.0,
            escape_xml(&j.name)
        );
    }
}

/// Whether `p` lies in the triangle `abc` (either orientation, boundary
/// included).
fn in_triangle(p: [f64; 2], a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> bool {
    let d = |u: [f64; 2], v: [f64; 2], w: [f64; 2]| {
        (v[0] - u[0]) * (w[1] - u[1]) - (v[1] - u[1]) * (w[0] - u[0])
    };
    let (d1, d2, d3) = (d(a, b, p), d(b, c, p), d(c, a, p));
    let neg = d1 < 0.0 || d2 < 0.0 || d3 < 0.0;
    let pos = d1 > 0.0 || d2 > 0.0 || d3 > 0.0;
    !(neg && pos)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::{Joint, JointId};

    fn two_joints(tip: &str) -> Skeleton {
        let j =
            |name: &str, p: [f64; 3], parent: Option<u32>| Joint::new(name, p, parent.map(JointId));
        Skeleton::new(vec![
            j("root", [0.0; 3], None),
            j(tip, [0.0, 0.8, 0.0], Some(0)),
        ])
        .unwrap()
    }

    #[test]
    fn silhouette_covers_the_disc_and_output_is_deterministic() {
        let m = crate::shapes::icosphere(1.0, 3);
        let s = two_joints("tip<1>");
        let opts = PictureOptions {
            resolution: 40,
            ..PictureOptions::default()
        };
        let a = skeleton_svg(m.positions(), m.faces(), &s, &opts);
        let b = skeleton_svg(m.positions(), m.faces(), &s, &opts);
        assert_eq!(a, b);
        assert_eq!(a.matches("<line").count(), 3); // one bone in three views
        assert!(a.contains("tip&lt;1&gt;"));
        // The rectangles of one view cover about pi/4 of its square.
        let area: f64 = a
            .lines()
            .filter(|l| l.starts_with("<rect x"))
            .map(|l| {
                let num = |key: &str| -> f64 {
                    let i = l.find(key).unwrap() + key.len();
                    l[i..].split('"').next().unwrap().parse().unwrap()
                };
                (num("width=\"") - 0.3) * (num("height=\"") - 0.3)
            })
            .sum::<f64>()
            / 3.0;
        let square = 320.0f64 * 320.0;
        let frac = area / square;
        assert!((frac - std::f64::consts::FRAC_PI_4).abs() < 0.06, "{frac}");
    }

    #[test]
    fn labels_off_and_empty_mesh_still_give_a_picture() {
        let s = two_joints("tip");
        let opts = PictureOptions {
            labels: false,
            ..PictureOptions::default()
        };
        let svg = skeleton_svg(&[], &[], &s, &opts);
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>\n"));
        assert!(!svg.contains(">tip<"));
        assert_eq!(svg.matches("<rect x").count(), 0);
        assert_eq!(svg.matches("r=\"3.2\"").count(), 6); // two joints, three views
    }
}
