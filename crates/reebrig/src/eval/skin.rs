//! Skin weight measures between two rigs of one mesh: per-vertex precision
//! and recall of the influencing joints, and the L1 distance of the rows.

use crate::io::rignet::{SkeletonRig, WeightRow};
use std::collections::HashMap;

/// A joint counts as influencing a vertex above this normalised weight
/// (RigNet's threshold).
const INFLUENCE: f64 = 1e-4;

/// Means over the vertices REF weights.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct SkinMeasures {
    /// Shared influencing joints / PRED's (0 for a vertex PRED leaves
    /// unweighted).
    pub precision: f64,
    /// Shared influencing joints / REF's.
    pub recall: f64,
    /// Sum of |w_pred - w_ref| over the joints of both rows.
    pub l1: f64,
}

/// A row normalised to sum 1, its joints renamed by `key` (unmatched
/// joints of PRED get keys no REF joint has); empty for an all-zero row.
fn normalised(row: &WeightRow, key: impl Fn(u32) -> u64) -> Vec<(u64, f64)> {
    let total: f64 = row.iter().map(|e| e.1).sum();
    if total <= 0.0 {
        return Vec::new();
    }
    let mut out: Vec<(u64, f64)> = row.iter().map(|&(j, w)| (key(j), w / total)).collect();
    out.sort_by_key(|e| e.0);
    out
}

/// The three measures at one vertex: (precision, recall, L1).
fn vertex_measures(pred: &[(u64, f64)], reference: &[(u64, f64)]) -> (f64, f64, f64) {
    let strong = |row: &[(u64, f64)]| -> Vec<u64> {
        row.iter()
            .filter(|e| e.1 > INFLUENCE)
            .map(|e| e.0)
            .collect()
    };
    let (p, r) = (strong(pred), strong(reference));
    let shared = p.iter().filter(|j| r.contains(j)).count() as f64;
    let precision = if p.is_empty() {
        0.0
    } else {
        shared / p.len() as f64
    };
    let recall = if r.is_empty() {
        0.0
    } else {
        shared / r.len() as f64
    };
    let weight = |row: &[(u64, f64)], j: u64| row.iter().find(|e| e.0 == j).map_or(0.0, |e| e.1);
    let only_pred: f64 = pred
        .iter()
        .filter(|e| weight(reference, e.0) == 0.0)
        .map(|e| e.1)
        .sum();
    let l1 = reference
        .iter()
        .map(|e| (e.1 - weight(pred, e.0)).abs())
        .sum::<f64>()
        + only_pred;
    (precision, recall, l1)
}

/// The skin measures, `None` unless both rigs carry weights, share a joint
/// name and REF weights a vertex.
pub(super) fn skin_measures(pred: &SkeletonRig, reference: &SkeletonRig) -> Option<SkinMeasures> {
    let (pw, rw) = (pred.weights()?, reference.weights()?);
    let by_name: HashMap<&str, u64> = reference
        .names()
        .iter()
        .enumerate()
        .map(|(j, n)| (n.as_str(), j as u64))
        .collect();
    let foreign = reference.len() as u64;
    let pred_key: Vec<u64> = pred
        .names()
        .iter()
        .enumerate()
        .map(|(j, n)| {
            by_name
                .get(n.as_str())
                .copied()
                .unwrap_or(foreign + j as u64)
        })
        .collect();
    if pred_key.iter().all(|&k| k >= foreign) {
        return None;
    }
    let (mut sum, mut count) = ((0.0, 0.0, 0.0), 0usize);
    for (v, row) in rw.iter().enumerate() {
        let r = normalised(row, u64::from);
        if r.is_empty() {
            continue;
        }
        let p = pw
            .get(v)
            .map_or_else(Vec::new, |row| normalised(row, |j| pred_key[j as usize]));
        let (pv, rv, lv) = vertex_measures(&p, &r);
        sum = (sum.0 + pv, sum.1 + rv, sum.2 + lv);
        count += 1;
    }
    (count > 0).then(|| {
        let n = count as f64;
        SkinMeasures {
            precision: sum.0 / n,
            recall: sum.1 / n,
            l1: sum.2 / n,
        }
    })
}
