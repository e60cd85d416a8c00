use super::*;
use crate::shapes::{icosphere, open_cylinder, plane_grid};

/// Two bones along z: joint 0 from `z[0]` to `z[1]`, joint 1 on to `z[2]`.
fn two_bones(z: [f64; 3]) -> [Bone; 2] {
    [0, 1].map(|k| Bone {
        a: [0.0, 0.0, z[k]],
        b: [0.0, 0.0, z[k + 1]],
        joint: JointId(k as u32),
    })
}

fn diag(p: &[[f64; 3]]) -> f64 {
    let (lo, hi) = crate::mesh::bounding_box(p).unwrap();
    vec3::dist(lo, hi)
}

/// The bone heat of [`two_bones`] (z -0.2, 0, 0.2) on the meshes `a` and
/// `b` as one triangle list, `b` moved by `shift`: the positions, the
/// first vertex of `b`, the rows and the report.
fn heat_of_two(
    a: &crate::mesh::ManifoldMesh,
    b: &crate::mesh::ManifoldMesh,
    shift: [f64; 3],
) -> (Vec<[f64; 3]>, u32, Rows, HeatReport) {
    let mut p = a.positions().to_vec();
    let mut f = a.faces().to_vec();
    let off = p.len() as u32;
    p.extend(b.positions().iter().map(|&x| vec3::add(x, shift)));
    f.extend(b.faces().iter().map(|t| t.map(|i| i + off)));
    let tree = Bvh::new(&p, &f);
    let (rows, report) = bone_heat(
        &p,
        &f,
        &tree,
        &two_bones([-0.2, 0.0, 0.2]),
        diag(&p),
        &HeatWeightOptions::default(),
    )
    .unwrap();
    (p, off, rows, report)
}

/// The mixed areas (twice Meyer's, as Blender keeps them) sum to twice
/// the surface's area; every row of the Laplacian sums to zero.
#[test]
fn mixed_areas_sum_to_twice_the_area_and_rows_to_zero() {
    for m in [icosphere(1.0, 2), open_cylinder(0.3, 1.0, 7, 5)] {
        let (edges, cot, area) = laplacian(m.positions(), m.faces());
        let total: f64 = m
            .faces()
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|i| m.positions()[i as usize]);
                0.5 * vec3::norm(vec3::cross(vec3::sub(b, a), vec3::sub(c, a)))
            })
            .sum();
        let sum: f64 = area.iter().sum();
        assert!((sum - 2.0 * total).abs() < 1e-9 * total, "{sum} {total}");
        // K x for x linear in position is zero at the interior vertices of
        // a flat grid (the cotangent Laplacian is exact on linear functions).
        assert_eq!(edges.len(), cot.len());
    }
    let g = plane_grid(6, 5);
    let (edges, cot, _) = laplacian(g.positions(), g.faces());
    let x: Vec<f64> = g
        .positions()
        .iter()
        .map(|p| 2.0 * p[0] - 3.0 * p[1])
        .collect();
    let mut kx = vec![0.0; x.len()];
    for (e, &[a, b]) in edges.iter().enumerate() {
        let d = cot[e] * (x[a as usize] - x[b as usize]);
        kx[a as usize] += d;
        kx[b as usize] -= d;
    }
    let boundary: std::collections::HashSet<u32> =
        g.boundary_loops().iter().flatten().map(|v| v.0).collect();
    for (v, r) in kx.iter().enumerate() {
        if !boundary.contains(&(v as u32)) {
            assert!(r.abs() < 1e-9, "vertex {v}: {r}");
        }
    }
}

/// A tube with two bones meeting half-way: a vertex at the joint is shared
/// equally (the tube and the bones are mirror images), a vertex near the
/// middle of a bone follows it; no row is empty.
#[test]
fn two_bones_share_the_joint_equally() {
    let m = open_cylinder(0.2, 1.2, 24, 24);
    let (p, f) = (m.positions(), m.faces());
    let tree = Bvh::new(p, f);
    let bones = two_bones([0.0, 0.6, 1.2]);
    let (rows, report) =
        bone_heat(p, f, &tree, &bones, diag(p), &HeatWeightOptions::default()).unwrap();
    assert_eq!(report.unseen, 0);
    assert_eq!(report.blind_pieces, 0);
    let mut at_joint = 0;
    for (v, row) in rows.iter().enumerate() {
        assert!(!row.is_empty());
        let w = |j: u32| row.iter().find(|e| e.0 == JointId(j)).map_or(0.0, |e| e.1);
        let z = p[v][2];
        if (z - 0.6).abs() < 1e-9 {
            assert!((w(0) - w(1)).abs() < 1e-6, "{row:?}");
            assert!(w(0) > 0.3, "{row:?}");
            at_joint += 1;
        }
        if z < 0.3 {
            assert!(w(0) > 0.9 && w(1) < 0.1, "z {z}: {row:?}");
        }
        if z > 0.9 {
            assert!(w(1) > 0.9 && w(0) < 0.1, "z {z}: {row:?}");
        }
    }
    assert_eq!(at_joint, 24);
}

/// A shell around a closed ball with the bones inside the ball: most
/// vertices of the shell see no bone (the ball is in the way; rays grazing
/// the ball's edges may pass), yet every row is weighted and the shell's
/// top follows the upper bone, its bottom the lower one.
#[test]
fn a_piece_that_sees_no_bone_takes_its_nearest() {
    let ball = icosphere(0.5, 3);
    let shell = icosphere(1.0, 2);
    let (p, _, rows, report) = heat_of_two(&ball, &shell, [0.0; 3]);
    assert!(report.unseen > shell.num_vertices() / 2, "{report:?}");
    for (v, row) in rows.iter().enumerate() {
        assert!(!row.is_empty() && row.iter().all(|e| e.1 > 0.0 && e.1.is_finite()));
        let w = |j: u32| row.iter().find(|e| e.0 == JointId(j)).map_or(0.0, |e| e.1);
        if p[v][2] > 0.6 {
            assert!(w(1) > w(0), "vertex {v}: {row:?}");
        }
        if p[v][2] < -0.6 {
            assert!(w(0) > w(1), "vertex {v}: {row:?}");
        }
    }
}

/// Blender's limit: nothing below half the threshold, a ramp up to it,
/// the weight itself above.
#[test]
fn limit_weight_ramps_between_half_the_threshold_and_it() {
    assert_eq!(limit_weight(0.02, 0.05), 0.0);
    assert!((limit_weight(0.0375, 0.05) - 0.025).abs() < 1e-12);
    assert_eq!(limit_weight(0.3, 0.05), 0.3);
}

/// `n` points spread over the cube `[lo, hi]^3` by an additive
/// recurrence (the fractional parts of `k` times irrational steps).
fn points(n: usize, lo: f64, hi: f64) -> Vec<[f64; 3]> {
    let steps = [
        0.754_877_666_246_692_7,
        0.569_840_290_998_053_3,
        0.438_289_146_357_443_1,
    ];
    (1..=n)
        .map(|k| steps.map(|a| lo + (hi - lo) * (k as f64 * a * 7.3).fract()))
        .collect()
}

/// A segment whose ends are on the two sides of a closed surface crosses
/// it, and enters it only when it runs from outside in; a short one deep
/// inside does neither.
#[test]
fn segments_cross_a_closed_surface_and_enter_it_from_outside() {
    let m = icosphere(1.0, 3);
    let tree = Bvh::new(m.positions(), m.faces());
    let pts = points(400, -1.6, 1.6);
    let mut crossings = 0;
    let all = [0.0, 1.0];
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (ia, ib) = (vec3::norm(a) < 0.99, vec3::norm(b) < 0.99);
        let (oa, ob) = (vec3::norm(a) > 1.01, vec3::norm(b) > 1.01);
        if (ia && ob) || (oa && ib) {
            assert!(tree.segment_hits(a, b, 0.0), "{a:?} {b:?}");
            assert_eq!(tree.segment_enters(a, b, all), oa, "{a:?} {b:?}");
            crossings += 1;
        }
        if vec3::norm(a) < 0.4 && vec3::norm(b) < 0.4 {
            assert!(!tree.segment_hits(a, b, 0.0) && !tree.segment_enters(a, b, all));
        }
    }
    assert!(crossings > 50);
    // From a vertex inward: its own fan is skipped; through the ball it
    // leaves (not entering) at the far side.
    let v = m.positions()[0];
    let margin = [RAY_MARGIN, 1.0 - RAY_MARGIN];
    assert!(!tree.segment_hits(v, vec3::scale(v, 0.1), RAY_MARGIN));
    assert!(tree.segment_hits(v, vec3::scale(v, -1.5), RAY_MARGIN));
    assert!(!tree.segment_enters(v, vec3::scale(v, -1.5), margin));
    assert!(tree.segment_enters(vec3::scale(v, 2.0), vec3::scale(v, 0.5), margin));
}

/// A small ball outside a closed wall (a sphere around both bones): every
/// segment from it to its nearest bone enters the wall, so none of its
/// vertices sees a bone and it is a blind piece, exactly one; looked at
/// alone, it follows its nearest bone (the upper one) whole. The wall's
/// vertices all see their bones.
#[test]
fn a_piece_behind_a_closed_wall_is_blind_and_follows_its_nearest_bone() {
    let wall = icosphere(1.0, 3);
    let piece = icosphere(0.2, 1);
    let (_, off, rows, report) = heat_of_two(&wall, &piece, [0.4, 0.3, 1.6]);
    assert_eq!(report.unseen, piece.num_vertices(), "{report:?}");
    assert_eq!(report.blind_pieces, 1, "{report:?}");
    for (v, row) in rows.iter().enumerate().skip(off as usize) {
        assert!(
            row.len() == 1 && row[0].0 == JointId(1) && (row[0].1 - 1.0).abs() < 1e-3,
            "vertex {v}: {row:?}"
        );
    }
    for row in &rows[..off as usize] {
        assert!(!row.is_empty() && row.iter().all(|e| e.1 > 0.0 && e.1.is_finite()));
    }
}
