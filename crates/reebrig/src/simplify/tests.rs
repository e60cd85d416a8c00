//! Tests of the simplification: weights, alpha (sorted and not, kept
//! nodes, automatic), beta and spatial beta, loops, bad graphs.

use super::*;

/// The graph of these node values and arcs (valid by construction).
fn graph(values: &[f64], arcs: &[(usize, usize)]) -> Graph {
    Graph::new(values.to_vec(), arcs.to_vec()).unwrap()
}

/// A "comb": the spine rises through saddles s1 < s2 < ... and each
/// saddle has a branch up to a maximum.
fn comb(branch: &[f64]) -> Graph {
    // node 0: minimum at 0; saddles at 1..=k, at values i/(k+1) * 0.5;
    // maxima after; the top of the spine is the last saddle's continuation.
    let k = branch.len();
    let mut values = vec![0.0];
    for i in 0..k {
        values.push(0.1 + 0.05 * i as f64);
    }
    let mut arcs = vec![];
    for i in 0..k {
        let below = if i == 0 { 0 } else { i };
        arcs.push((below, i + 1));
    }
    for (i, &b) in branch.iter().enumerate() {
        values.push(values[i + 1] + b);
        arcs.push((i + 1, values.len() - 1));
    }
    // spine top
    values.push(1.0);
    arcs.push((k, values.len() - 1));
    Graph::new(values, arcs).unwrap()
}

#[test]
fn weights_are_normalized() {
    let g = comb(&[0.02, 0.5]);
    let w = g.weights();
    assert!(w.iter().all(|&x| (0.0..=1.0).contains(&x)));
    assert!(w.iter().any(|&x| (x - 0.02).abs() < 1e-12));
}

#[test]
fn alpha_removes_light_branches_only_and_merges_chains() {
    let g = comb(&[0.02, 0.5, 0.03]);
    let s = simplify_ab(&g, 0.05, 0.0);
    // Left: the minimum, the saddle of the 0.5 branch, two maxima.
    assert_eq!(s.nodes.len(), 4);
    assert_eq!(s.arcs.len(), 3);
    assert_eq!(s.loops(), 0);
    assert_eq!(s.removals.len(), 2);
    // Every original arc has a fate that points at something that exists.
    for f in &s.fate {
        match *f {
            Fate::Arc(i) | Fate::AbsorbedByArc(i) => assert!(i < s.arcs.len()),
            Fate::AbsorbedByNode(i) | Fate::Contracted(i) => assert!(i < s.nodes.len()),
        }
    }
    // Each surviving arc's chain is connected low to high.
    for a in &s.arcs {
        for pair in a.chain.windows(2) {
            assert_eq!(g.arcs()[pair[0]].1, g.arcs()[pair[1]].0);
        }
    }
}

/// Figure 3.1: with the same alpha, removing in index order erases a
/// branch that sorted removal keeps.
#[test]
fn sorting_matters_figure_3_1() {
    // Minimum 0 at 0.0 -> saddle 4 (0.5) -> saddle 1 (0.80), which has
    // two branches up to maxima 2 (0.97, weight 0.17) and 3 (0.85,
    // weight 0.05); saddle 4 also leads to the top maximum 5 (1.0).
    let g = graph(
        &[0.0, 0.80, 0.97, 0.85, 0.5, 1.0],
        &[(0, 4), (4, 1), (1, 2), (1, 3), (4, 5)],
    );
    let alpha = 0.18;
    let sorted = simplify_ab(&g, alpha, 0.0);
    let unsorted = simplify_unsorted(&g, alpha);
    // Sorted: the 0.05 branch goes first, the saddle becomes regular and
    // the 0.17 branch merges into a long arc (0.5 -> 0.97) that is kept.
    assert_eq!(sorted.removals.len(), 1);
    assert!(sorted.nodes.iter().any(|n| n.members == vec![2]));
    // Unsorted: the 0.17 branch comes first in index order and goes: the
    // long branch (maximum 2) is lost and the short one (maximum 3) kept.
    assert!(!unsorted.nodes.iter().any(|n| n.members == vec![2]));
    assert!(unsorted.nodes.iter().any(|n| n.members == vec![3]));
    assert!(!sorted.nodes.iter().any(|n| n.members == vec![3]));
}

#[test]
fn kept_nodes_survive_any_alpha() {
    let g = comb(&[0.02, 0.5, 0.03]);
    // Maxima are nodes 4, 5, 6 (branches) and 7 (spine top).
    let s = simplify(
        &g,
        &SimplifyOptions {
            alpha: Some(1.0),
            beta: 0.0,
            keep: vec![0, 4, 6],
            ..SimplifyOptions::default()
        },
    );
    for n in [0, 4, 6] {
        assert!(s.node_of[n].is_some(), "node {n} removed");
    }
    assert!(s.node_of[5].is_none() || s.node_of[7].is_none());
}

/// The cow's graph (alec_cow.obj under the harmonic field): the legs
/// weigh 0.03 to 0.1 next to a 0.78 head-to-body arc; the noise gap
/// must not take the legs for noise.
#[test]
fn auto_alpha_keeps_light_limbs() {
    let vals = [
        0.0, 10.462, 10.487, 10.957, 10.962, 12.318, 12.32, 12.987, 12.991, 13.183, 13.215, 13.698,
        13.726, 14.117,
    ];
    let arcs = [
        (0, 3),
        (1, 3),
        (2, 4),
        (3, 4),
        (4, 5),
        (5, 6),
        (5, 11),
        (6, 7),
        (6, 12),
        (7, 9),
        (7, 8),
        (8, 10),
        (8, 13),
    ];
    let g = graph(&vals, &arcs);
    assert_eq!(auto_alpha(&g), 0.0);
}

#[test]
fn auto_alpha_finds_the_noise_gap() {
    let g = comb(&[0.001, 0.0012, 0.4, 0.5, 0.0011]);
    let a = auto_alpha(&g);
    assert!((0.0012..0.4).contains(&a), "{a}");
    let s = simplify(&g, &SimplifyOptions::default());
    assert_eq!(s.removals.len(), 3);
    // No gap: nothing removed.
    let g = comb(&[0.3, 0.4, 0.5]);
    assert_eq!(auto_alpha(&g), 0.0);
}

#[test]
fn levels_of_detail_are_monotone() {
    let g = comb(&[0.01, 0.05, 0.1, 0.2, 0.3]);
    let lods = levels_of_detail(&g, &[0.0, 0.02, 0.06, 0.15, 0.25, 0.35], 0.0);
    for pair in lods.windows(2) {
        assert!(pair[1].arcs.len() <= pair[0].arcs.len());
    }
    assert!(lods.last().unwrap().arcs.len() < lods[0].arcs.len());
}

/// Beta: two saddles close in value where two legs join become one
/// saddle of higher degree (figure 3.3).
#[test]
fn beta_contracts_close_saddles() {
    // min 0 (head) -> saddle 1 (0.50) -> saddle 2 (0.51) -> legs 3, 4, 5.
    let g = graph(
        &[0.0, 0.50, 0.51, 1.0, 0.95, 0.97],
        &[(0, 1), (1, 2), (1, 3), (2, 4), (2, 5)],
    );
    let s = simplify_ab(&g, 0.0, 0.02);
    assert_eq!(s.nodes.len(), 5);
    assert_eq!(s.arcs.len(), 4);
    assert_eq!(s.fate[1], Fate::Contracted(s.node_of[1].unwrap()));
    let degs = s.degrees();
    assert_eq!(*degs.iter().max().unwrap(), 4);
    // Not contracted when beta is below the weight.
    let s = simplify_ab(&g, 0.0, 0.005);
    assert_eq!(s.arcs.len(), 5);
}

/// Spatial beta: a saddle-saddle arc heavy in the field but short in
/// space is contracted; the same arc long in space, or unmeasured, is
/// not; `simplify` (no geometry) ignores the option.
#[test]
fn spatial_beta_contracts_arcs_short_in_space() {
    // min 0 -> saddle 1 (0.3) -> saddle 2 (0.6) -> legs; the arc 1-2
    // weighs 0.3, far above beta.
    let g = graph(
        &[0.0, 0.3, 0.6, 1.0, 0.95, 0.97],
        &[(0, 1), (1, 2), (1, 3), (2, 4), (2, 5)],
    );
    let opts = SimplifyOptions {
        alpha: Some(0.0),
        beta: 0.01,
        spatial_beta: 1.0,
        ..SimplifyOptions::default()
    };
    let asked = std::cell::RefCell::new(Vec::new());
    let short = |chain: &[usize]| {
        asked.borrow_mut().push(chain.to_vec());
        Some(0.5)
    };
    let s = simplify_with(&g, &opts, Some(&short));
    assert_eq!(s.arcs.len(), 4);
    assert_eq!(s.fate[1], Fate::Contracted(s.node_of[1].unwrap()));
    assert_eq!(*s.degrees().iter().max().unwrap(), 4);
    // Only the saddle-saddle arc was measured, once.
    assert_eq!(*asked.borrow(), vec![vec![1]]);
    for long in [Some(1.5), None] {
        let q = move |_: &[usize]| long;
        let s = simplify_with(&g, &opts, Some(&q));
        assert_eq!(s.arcs.len(), 5, "shortness {long:?}");
    }
    assert_eq!(simplify(&g, &opts).arcs.len(), 5);
    let off = SimplifyOptions {
        spatial_beta: 0.0,
        ..opts.clone()
    };
    assert_eq!(simplify_with(&g, &off, Some(&short)).arcs.len(), 5);
}

/// Spatial beta never closes a loop on itself, however short.
#[test]
fn spatial_beta_keeps_loops() {
    let g = graph(&[0.0, 0.4, 0.6, 1.0], &[(0, 1), (1, 2), (1, 2), (2, 3)]);
    let opts = SimplifyOptions {
        alpha: Some(0.0),
        spatial_beta: 1.0,
        ..SimplifyOptions::default()
    };
    let s = simplify_with(&g, &opts, Some(&|_: &[usize]| Some(0.0)));
    assert_eq!(s.loops(), 1);
    assert_eq!(s.arcs.len(), 4);
}

/// The closest arc goes first: of a chain of three saddles, the arc
/// shorter in space is contracted, then the other when both pass.
#[test]
fn spatial_beta_contracts_the_closest_first() {
    // min 0 -> s1 (0.3) -> s2 (0.5) -> s3 (0.7) -> max 4; a leg at
    // each saddle (5, 6, 7).
    let g = graph(
        &[0.0, 0.3, 0.5, 0.7, 1.0, 0.9, 0.9, 0.9],
        &[(0, 1), (1, 2), (2, 3), (3, 4), (1, 5), (2, 6), (3, 7)],
    );
    let opts = SimplifyOptions {
        alpha: Some(0.0),
        spatial_beta: 1.0,
        ..SimplifyOptions::default()
    };
    // Arc 1 (s1-s2) is 0.9 radii long, arc 2 (s2-s3) 0.4.
    let q = |c: &[usize]| Some(if c == [1] { 0.9 } else { 0.4 });
    let s = simplify_with(&g, &opts, Some(&q));
    assert!(matches!(s.fate[1], Fate::Contracted(_)));
    assert!(matches!(s.fate[2], Fate::Contracted(_)));
    assert_eq!(s.nodes.len(), 6);
    // With arc 1 too long, only s2 and s3 merge.
    let q = |c: &[usize]| Some(if c == [1] { 1.1 } else { 0.4 });
    let s = simplify_with(&g, &opts, Some(&q));
    assert!(matches!(s.fate[1], Fate::Arc(_)));
    assert_eq!(s.fate[2], Fate::Contracted(s.node_of[2].unwrap()));
    assert_eq!(s.node_of[2], s.node_of[3]);
}

#[test]
fn beta_keeps_loops() {
    // A torus-like graph: min, split saddle, two parallel arcs, join
    // saddle, max. Contracting one parallel arc would erase the loop.
    let g = graph(&[0.0, 0.4, 0.41, 1.0], &[(0, 1), (1, 2), (1, 2), (2, 3)]);
    let s = simplify_ab(&g, 0.0, 0.5);
    assert_eq!(s.loops(), 1);
}

#[test]
fn bad_graphs_are_errors() {
    assert!(matches!(
        Graph::new(vec![0.0, 1.0], vec![(0, 2)]),
        Err(GraphError::NodeOutOfRange {
            arc: 0,
            node: 2,
            ..
        })
    ));
    assert!(matches!(
        Graph::new(vec![0.0, 1.0], vec![(1, 0)]),
        Err(GraphError::NotIncreasing { arc: 0 })
    ));
    assert!(Graph::new(vec![f64::NAN], vec![]).is_err());
}
