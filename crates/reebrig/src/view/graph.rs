//! The Reeb graph of a field as a picture: the vertical axis is the field
//! value (up = higher), nodes are dots coloured by kind (minimum blue,
//! saddle green, maximum red), arcs are curves (parallel arcs between the
//! same two nodes bend apart so that each is visible), with a value axis
//! and a legend.
//!
//! The horizontal place of a node ([`node_columns`]) comes from the graph
//! alone: discovery order of a depth-first walk, then barycentre passes
//! that draw each node towards its neighbours while the nodes of each band
//! of values are pushed apart so that none overlap.

use super::escape_xml;
use crate::reeb::{NodeKind, ReebGraph};
use std::collections::HashMap;
use std::fmt::Write as _;

/// Bands of values in which [`node_columns`] keeps nodes apart.
const BANDS: usize = 24;
/// Barycentre passes of [`node_columns`].
const PASSES: usize = 40;

/// The lower-case name of a node kind: `"minimum"`, `"maximum"` or `"saddle"`.
pub fn node_kind_name(k: NodeKind) -> &'static str {
    match k {
        NodeKind::Minimum => "minimum",
        NodeKind::Maximum => "maximum",
        NodeKind::Saddle => "saddle",
    }
}

/// The colour of a node kind.
fn colour(k: NodeKind) -> &'static str {
    match k {
        NodeKind::Minimum => "#2b6cb0",
        NodeKind::Maximum => "#c53030",
        NodeKind::Saddle => "#2f855a",
    }
}

/// An SVG picture of `graph`; the title names the field (`field`, e.g.
/// `"harmonic"`) and the mesh (`mesh`, e.g. a file name). Deterministic;
/// never fails (an empty graph gives an empty plot).
///
/// ```
/// use reebrig::field::ScalarField;
/// let m = reebrig::shapes::torus(1.0, 0.3, 24, 12);
/// let f = ScalarField::new(m.positions().iter().map(|p| p[0] + 0.01 * p[2]).collect()).unwrap();
/// let g = reebrig::reeb::reeb_graph(&m, &f).unwrap();
/// let svg = reebrig::view::reeb_graph_svg(&g, "height", "torus");
/// assert!(svg.starts_with("<svg") && svg.contains("1 loops"));
/// ```
pub fn reeb_graph_svg(graph: &ReebGraph, field: &str, mesh: &str) -> String {
    let plot = Plot::new(graph);
    let mut s = String::new();
    let (w, h) = (plot.w, plot.h);
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="10" y="20" font-size="14">Reeb graph of the {} field on {}</text><text x="10" y="38">{} nodes, {} arcs, {} loops</text>"#,
        escape_xml(field),
        escape_xml(mesh),
        graph.nodes.len(),
        graph.arcs.len(),
        graph.loops()
    );
    plot.write_value_axis(&mut s);
    plot.write_arcs(&mut s, graph);
    plot.write_nodes(&mut s, graph);
    plot.write_legend(&mut s);
    s.push_str("</svg>\n");
    s
}

/// The frame of the picture: its size, margins, value range and the nodes'
/// horizontal places.
struct Plot {
    w: f64,
    h: f64,
    left: f64,
    right: f64,
    top: f64,
    bottom: f64,
    /// The value range drawn (never empty).
    lo: f64,
    hi: f64,
    /// [`node_columns`], #nodes.
    xs: Vec<f64>,
}

impl Plot {
    /// A frame wide enough for the nodes (30 pixels each, 520..=1400).
    fn new(g: &ReebGraph) -> Self {
        let (lo, hi) = value_range(g);
        let (lo, hi) = if lo.is_finite() && hi > lo {
            (lo, hi)
        } else {
            (lo.min(0.0), lo.max(0.0) + 1.0)
        };
        Plot {
            w: (260.0 + 30.0 * g.nodes.len() as f64).clamp(520.0, 1400.0),
            h: 680.0,
            left: 130.0,
            right: 150.0,
            top: 60.0,
            bottom: 40.0,
            lo,
            hi,
            xs: node_columns(g),
        }
    }

    /// Pixel column of node `i`.
    fn px(&self, i: usize) -> f64 {
        self.left + self.xs[i] * (self.w - self.left - self.right)
    }

    /// Pixel row of value `v`.
    fn py(&self, v: f64) -> f64 {
        self.top + (self.hi - v) / (self.hi - self.lo) * (self.h - self.top - self.bottom)
    }

    /// The value axis with five ticks and its label.
    fn write_value_axis(&self, s: &mut String) {
        let (lo, hi) = (self.lo, self.hi);
        let _ = writeln!(
            s,
            r##"<line x1="100" y1="{:.1}" x2="100" y2="{:.1}" stroke="#444"/>"##,
            self.py(hi),
            self.py(lo)
        );
        for k in 0..=4 {
            let v = lo + (hi - lo) * k as f64 / 4.0;
            let y = self.py(v);
            let _ = writeln!(
                s,
                r##"<line x1="95" y1="{y:.1}" x2="100" y2="{y:.1}" stroke="#444"/><text x="92" y="{:.1}" text-anchor="end">{}</text>"##,
                y + 4.0,
                fmt_value(v)
            );
        }
        let mid = 0.5 * (self.py(hi) + self.py(lo));
        let _ = writeln!(
            s,
            r##"<text x="14" y="{mid:.1}" transform="rotate(-90 14 {mid:.1})" text-anchor="middle">field value</text>"##,
        );
    }

    /// One quadratic curve per arc; the k-th of `total` arcs between the
    /// same two nodes bends (k - (total - 1) / 2) * 40 pixels sideways.
    fn write_arcs(&self, s: &mut String, g: &ReebGraph) {
        let mut count = HashMap::new();
        for a in &g.arcs {
            *count.entry((a.from, a.to)).or_insert(0usize) += 1;
        }
        let mut seen = HashMap::new();
        for a in &g.arcs {
            let (i, j) = (a.from.idx(), a.to.idx());
            let (x1, y1) = (self.px(i), self.py(g.nodes[i].value));
            let (x2, y2) = (self.px(j), self.py(g.nodes[j].value));
            let k = seen.entry((a.from, a.to)).or_insert(0usize);
            let total = count[&(a.from, a.to)];
            let bend = (*k as f64 - (total as f64 - 1.0) / 2.0) * 40.0;
            *k += 1;
            let (len, mx, my) = (
                ((x2 - x1).powi(2) + (y2 - y1).powi(2)).sqrt().max(1e-9),
                0.5 * (x1 + x2),
                0.5 * (y1 + y2),
            );
            let (cx, cy) = (mx - (y2 - y1) / len * bend, my + (x2 - x1) / len * bend);
            let _ = writeln!(
                s,
                r##"<path d="M{x1:.1} {y1:.1} Q{cx:.1} {cy:.1} {x2:.1} {y2:.1}" fill="none" stroke="#888" stroke-width="1.5"/>"##
            );
        }
    }

    /// One dot per node (smaller above 200 nodes), with a tooltip.
    fn write_nodes(&self, s: &mut String, g: &ReebGraph) {
        let r = if g.nodes.len() > 200 { 2.5 } else { 5.0 };
        for (i, n) in g.nodes.iter().enumerate() {
            let _ = writeln!(
                s,
                r#"<circle cx="{:.1}" cy="{:.1}" r="{r}" fill="{}"><title>node {i}: {} (multiplicity {}) at vertex {}, value {}</title></circle>"#,
                self.px(i),
                self.py(n.value),
                colour(n.kind),
                node_kind_name(n.kind),
                n.multiplicity,
                n.vertex.0,
                fmt_value(n.value)
            );
        }
    }

    /// The legend: one dot per node kind, in the right margin.
    fn write_legend(&self, s: &mut String) {
        let lx = self.w - self.right + 30.0;
        let _ = writeln!(
            s,
            r##"<rect x="{:.0}" y="30" width="110" height="66" fill="white" stroke="#ccc"/>"##,
            lx - 8.0
        );
        for (k, kind) in [NodeKind::Minimum, NodeKind::Saddle, NodeKind::Maximum]
            .into_iter()
            .enumerate()
        {
            let y = 46.0 + 18.0 * k as f64;
            let _ = writeln!(
                s,
                r#"<circle cx="{:.0}" cy="{y:.0}" r="5" fill="{}"/><text x="{:.0}" y="{:.0}">{}</text>"#,
                lx + 4.0,
                colour(kind),
                lx + 16.0,
                y + 4.0,
                node_kind_name(kind)
            );
        }
    }
}

/// The smallest and largest node value (infinite for no node).
fn value_range(g: &ReebGraph) -> (f64, f64) {
    g.nodes
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), n| {
            (a.min(n.value), b.max(n.value))
        })
}

/// Horizontal places of the nodes in [0, 1], #nodes: discovery order of a
/// depth-first walk from each unvisited node, then barycentre passes (each
/// node drawn towards its neighbours) with the nodes of each band of values
/// pushed apart so that none overlap. Deterministic.
pub fn node_columns(g: &ReebGraph) -> Vec<f64> {
    let n = g.nodes.len();
    let adj = node_neighbours(g);
    if n < 2 {
        return vec![0.5; n];
    }
    let mut members = value_bands(g);
    let widest = members.iter().map(Vec::len).max().unwrap_or(1).max(2);
    let gap = 1.0 / widest as f64;
    let mut x: Vec<f64> = discovery_order(&adj)
        .iter()
        .map(|&o| o as f64 / n as f64)
        .collect();
    for _ in 0..PASSES {
        let mut y = barycentre_pass(&x, &adj);
        for m in &mut members {
            push_apart(m, &mut y, gap);
        }
        x = y;
    }
    let (a, b) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    x.iter()
        .map(|v| if b > a { (v - a) / (b - a) } else { 0.5 })
        .collect()
}

/// The neighbours of each node through the arcs (both ways, in arc order).
fn node_neighbours(g: &ReebGraph) -> Vec<Vec<u32>> {
    let mut adj: Vec<Vec<u32>> = vec![Vec::new(); g.nodes.len()];
    for a in &g.arcs {
        adj[a.from.idx()].push(a.to.0);
        adj[a.to.idx()].push(a.from.0);
    }
    adj
}

/// The rank of each node in a depth-first walk started from each
/// unvisited node in index order (neighbours pushed in reverse, so the
/// first neighbour is visited first).
fn discovery_order(adj: &[Vec<u32>]) -> Vec<u32> {
    let n = adj.len();
    let mut order = vec![u32::MAX; n];
    let mut next = 0u32;
    for s in 0..n {
        if order[s] != u32::MAX {
            continue;
        }
        let mut stack = vec![s as u32];
        while let Some(x) = stack.pop() {
            if order[x as usize] != u32::MAX {
                continue;
            }
            order[x as usize] = next;
            next += 1;
            for &y in adj[x as usize].iter().rev() {
                if order[y as usize] == u32::MAX {
                    stack.push(y);
                }
            }
        }
    }
    order
}

/// The nodes of each of [`BANDS`] bands of equal value width.
fn value_bands(g: &ReebGraph) -> Vec<Vec<usize>> {
    let (lo, hi) = value_range(g);
    let band = |v: f64| {
        if hi > lo {
            (((v - lo) / (hi - lo)) * (BANDS as f64 - 1.0)).round() as usize
        } else {
            0
        }
    };
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); BANDS];
    for (i, nd) in g.nodes.iter().enumerate() {
        members[band(nd.value)].push(i);
    }
    members
}

/// Each node with neighbours moves 70 % of the way to their mean place.
fn barycentre_pass(x: &[f64], adj: &[Vec<u32>]) -> Vec<f64> {
    let mut y = x.to_vec();
    for (i, nb) in adj.iter().enumerate() {
        if !nb.is_empty() {
            let m: f64 = nb.iter().map(|&j| x[j as usize]).sum::<f64>() / nb.len() as f64;
            y[i] = 0.3 * x[i] + 0.7 * m;
        }
    }
    y
}

/// Sorts one band's nodes by place and pushes them at least `gap` apart,
/// then shifts them back to the band's former mean place.
fn push_apart(m: &mut [usize], y: &mut [f64], gap: f64) {
    m.sort_by(|&a, &b| y[a].total_cmp(&y[b]).then(a.cmp(&b)));
    let mean = m.iter().map(|&i| y[i]).sum::<f64>() / m.len().max(1) as f64;
    for k in 1..m.len() {
        if y[m[k]] < y[m[k - 1]] + gap {
            y[m[k]] = y[m[k - 1]] + gap;
        }
    }
    let shift = mean - m.iter().map(|&i| y[i]).sum::<f64>() / m.len().max(1) as f64;
    for &i in m.iter() {
        y[i] += shift;
    }
}

/// A value with about 4 significant digits, deterministic.
fn fmt_value(v: f64) -> String {
    let a = v.abs();
    if v != 0.0 && !(1e-3..1e5).contains(&a) {
        format!("{v:.3e}")
    } else if a >= 100.0 {
        format!("{v:.1}")
    } else if a >= 1.0 {
        format!("{v:.3}")
    } else {
        format!("{v:.4}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::field::ScalarField;
    use crate::reeb::reeb_graph;

    fn torus_graph() -> ReebGraph {
        let m = crate::shapes::torus(1.0, 0.3, 24, 12);
        let f =
            ScalarField::new(m.positions().iter().map(|p| p[0] + 0.01 * p[2]).collect()).unwrap();
        reeb_graph(&m, &f).unwrap()
    }

    #[test]
    fn svg_has_one_circle_per_node_and_one_curve_per_arc() {
        let g = torus_graph();
        let s = reeb_graph_svg(&g, "height", "a<b>");
        assert_eq!(s.matches("<circle").count(), g.nodes.len() + 3);
        assert_eq!(s.matches("stroke-width=\"1.5\"").count(), g.arcs.len());
        assert!(s.contains("a&lt;b&gt;"));
        assert_eq!(s, reeb_graph_svg(&g, "height", "a<b>"));
    }

    #[test]
    fn columns_are_in_the_unit_interval_and_apart_within_a_band() {
        let g = torus_graph();
        let xs = node_columns(&g);
        assert_eq!(xs.len(), g.nodes.len());
        assert!(xs.iter().all(|x| (0.0..=1.0).contains(x)), "{xs:?}");
        // Nodes of one value band never share a place.
        for band in value_bands(&g) {
            for (k, &a) in band.iter().enumerate() {
                for &b in &band[k + 1..] {
                    assert!((xs[a] - xs[b]).abs() > 1e-9, "{a} and {b} overlap");
                }
            }
        }
    }

    #[test]
    fn values_print_with_about_four_digits() {
        assert_eq!(fmt_value(0.0), "0.0000");
        assert_eq!(fmt_value(0.5), "0.5000");
        assert_eq!(fmt_value(12.3456), "12.346");
        assert_eq!(fmt_value(123.45), "123.5");
        assert_eq!(fmt_value(1e-5), "1.000e-5");
    }
}
