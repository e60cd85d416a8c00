//! Pictures a user can judge at a glance: the skeleton over the mesh's
//! silhouette in three orthographic views (front, side, top), as SVG.
//!
//! The silhouette of each view is the mesh's triangles rasterized on a grid
//! of [`PictureOptions::resolution`] cells along the longest side, written
//! as runs of cells (a few hundred rectangles, whatever the mesh size).
//! Joints are dots (centre: grey, twins: left orange / right blue by pair),
//! bones are lines, the root is a ring, tips carry their names.
//!
//! Views (right-handed, the mesh's own axes): front looks along -z (x right,
//! y up), side along -x (z right... shown as -z to the right so the front
//! view's x and the side view's depth agree), top along -y (x right, z down).

use crate::mesh::bounding_box;
use crate::skeleton::Skeleton;
use std::fmt::Write;

/// Options of [`skeleton_svg`].
#[derive(Clone, Debug, PartialEq)]
pub struct PictureOptions {
    /// Silhouette cells along the longest side of a view. Default: 160.
    pub resolution: usize,
    /// Pixel size of one view's longest side. Default: 320.
    pub view_size: f64,
    /// Write the names of the tips. Default: true.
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

/// The three views.
const VIEWS: [(&str, Projection); 3] = [
    ("front", |p| [p[0], p[1]]),
    ("side", |p| [-p[2], p[1]]),
    ("top", |p| [p[0], -p[2]]),
];

/// Renders the skeleton over the silhouette of the mesh (`positions`,
/// `faces`) in three views, side by side. Deterministic.
///
/// ```
/// use reebrig::skeleton::{Joint, JointId, JointOrigin, Side, Skeleton};
/// let m = reebrig::shapes::icosphere(1.0, 1);
/// let j = Joint { name: "root".into(), position: [0.0; 3], parent: None,
///     origin: JointOrigin::Template, twin: None, side: Side::Center };
/// let s = Skeleton::new(vec![j]).unwrap();
/// let svg = reebrig::picture::skeleton_svg(m.positions(), m.faces(), &s, &Default::default());
/// assert!(svg.starts_with("<svg") && svg.contains("front"));
/// ```
pub fn skeleton_svg(
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    skeleton: &Skeleton,
    opts: &PictureOptions,
) -> String {
    let mut all: Vec<[f64; 3]> = positions.to_vec();
    all.extend(skeleton.joints().iter().map(|j| j.position));
    let (lo, hi) = bounding_box(&all).unwrap_or(([0.0; 3], [1.0; 3]));
    let margin = 24.0;
    let size = opts.view_size;
    let width = 3.0 * (size + margin) + margin;
    let height = size + 2.0 * margin + 16.0;
    let mut out = String::new();
    let _ = write!(
        out,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="sans-serif" font-size="10">
<rect width="100%" height="100%" fill="#ffffff"/>
"##
    );
    // Twin pair colours: the joint with the smaller id of a pair is orange.
    let colour = |i: usize| -> &'static str {
        match skeleton.joints()[i].twin {
            Some(t) if t.idx() > i => "#e67e22",
            Some(_) => "#2e86c1",
            None => "#555555",
        }
    };
    for (vi, (name, proj)) in VIEWS.iter().enumerate() {
        let ox = margin + vi as f64 * (size + margin);
        let oy = margin + 16.0;
        let (a0, a1) = (proj(lo), proj(hi));
        let (min_h, max_h) = (a0[0].min(a1[0]), a0[0].max(a1[0]));
        let (min_v, max_v) = (a0[1].min(a1[1]), a0[1].max(a1[1]));
        let extent = (max_h - min_h).max(max_v - min_v).max(1e-12);
        let scale = size / extent;
        let to_px = |p: [f64; 3]| -> (f64, f64) {
            let q = proj(p);
            (ox + (q[0] - min_h) * scale, oy + (max_v - q[1]) * scale)
        };
        let _ = writeln!(
            out,
            r##"<text x="{:.1}" y="{:.1}" font-size="12" fill="#333333">{name}</text>"##,
            ox,
            margin + 4.0
        );
        // Silhouette raster.
        let n = opts.resolution.max(8);
        let cell = extent / n as f64;
        let nh = (((max_h - min_h) / cell).ceil() as usize).clamp(1, n);
        let nv = (((max_v - min_v) / cell).ceil() as usize).clamp(1, n);
        let mut grid = vec![false; nh * nv];
        for t in faces {
            let p: Vec<[f64; 2]> = t.iter().map(|&i| proj(positions[i as usize])).collect();
            let cx = |x: f64| ((x - min_h) / cell).floor() as isize;
            let cy = |y: f64| ((max_v - y) / cell).floor() as isize;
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
                        grid[gy as usize * nh + gx as usize] = true;
                    }
                }
            }
        }
        let px = cell * scale;
        for gy in 0..nv {
            let mut gx = 0;
            while gx < nh {
                if grid[gy * nh + gx] {
                    let start = gx;
                    while gx < nh && grid[gy * nh + gx] {
                        gx += 1;
                    }
                    let _ = writeln!(
                        out,
                        r##"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="#d5dbe3"/>"##,
                        ox + start as f64 * px,
                        oy + gy as f64 * px,
                        (gx - start) as f64 * px + 0.3,
                        px + 0.3
                    );
                } else {
                    gx += 1;
                }
            }
        }
        // Bones, then joints on top.
        for (p, c) in skeleton.bones() {
            let (x0, y0) = to_px(skeleton.joint(p).position);
            let (x1, y1) = to_px(skeleton.joint(c).position);
            let _ = writeln!(
                out,
                r##"<line x1="{x0:.2}" y1="{y0:.2}" x2="{x1:.2}" y2="{y1:.2}" stroke="#1b2631" stroke-width="2" stroke-linecap="round"/>"##
            );
        }
        for (i, j) in skeleton.joints().iter().enumerate() {
            let (x, y) = to_px(j.position);
            let _ = writeln!(
                out,
                r##"<circle cx="{x:.2}" cy="{y:.2}" r="3.2" fill="{}"/>"##,
                colour(i)
            );
            if i == 0 {
                let _ = writeln!(
                    out,
                    r##"<circle cx="{x:.2}" cy="{y:.2}" r="6" fill="none" stroke="#c0392b" stroke-width="1.5"/>"##
                );
            }
        }
        if opts.labels && vi == 0 {
            for leaf in skeleton.leaves() {
                let j = skeleton.joint(leaf);
                let (x, y) = to_px(j.position);
                let _ = writeln!(
                    out,
                    r##"<text x="{:.2}" y="{:.2}" fill="#1b2631">{}</text>"##,
                    x + 5.0,
                    y - 4.0,
                    escape(&j.name)
                );
            }
        }
    }
    let _ = writeln!(
        out,
        r##"<text x="{:.1}" y="{:.1}" fill="#555555">{} joints; root ringed in red; twins orange/blue</text>"##,
        margin,
        height - 6.0,
        skeleton.len()
    );
    out.push_str("</svg>\n");
    out
}

fn in_triangle(p: [f64; 2], a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> bool {
    let d = |u: [f64; 2], v: [f64; 2], w: [f64; 2]| {
        (v[0] - u[0]) * (w[1] - u[1]) - (v[1] - u[1]) * (w[0] - u[0])
    };
    let (d1, d2, d3) = (d(a, b, p), d(b, c, p), d(c, a, p));
    let neg = d1 < 0.0 || d2 < 0.0 || d3 < 0.0;
    let pos = d1 > 0.0 || d2 > 0.0 || d3 > 0.0;
    !(neg && pos)
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::{Joint, JointId};

    #[test]
    fn silhouette_covers_the_disc_and_output_is_deterministic() {
        let m = crate::shapes::icosphere(1.0, 3);
        let j =
            |name: &str, p: [f64; 3], parent: Option<u32>| Joint::new(name, p, parent.map(JointId));
        let s = Skeleton::new(vec![
            j("root", [0.0; 3], None),
            j("tip<1>", [0.0, 0.8, 0.0], Some(0)),
        ])
        .unwrap();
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
}
