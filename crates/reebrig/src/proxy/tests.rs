use super::*;
use crate::mesh::vec3::{dist, norm};
use crate::shapes::testutil::volume;
use crate::shapes::{genus_surface, icosphere, open_cylinder, sphere_with_holes, torus};

fn opts(resolution: u32) -> ProxyOptions {
    ProxyOptions {
        resolution,
        ..ProxyOptions::default()
    }
}

/// Largest distance from each mesh's vertices to the other's surface.
fn hausdorff(a: &ManifoldMesh, b: &ManifoldMesh) -> f64 {
    let ta = Bvh::new(a.positions(), a.faces());
    let tb = Bvh::new(b.positions(), b.faces());
    let one = |m: &ManifoldMesh, t: &Bvh| {
        m.positions()
            .iter()
            .map(|&p| t.closest(p).unwrap().distance)
            .fold(0.0, f64::max)
    };
    one(a, &tb).max(one(b, &ta))
}

#[test]
fn closed_shapes_keep_their_topology_and_stay_near() {
    let cases: Vec<(ManifoldMesh, i64)> = vec![
        (icosphere(1.0, 4), 0),
        (torus(1.0, 0.35, 64, 32), 1),
        (genus_surface(3, 0), 3),
    ];
    for (m, genus) in cases {
        let p = build_proxy(m.positions(), m.faces(), &opts(48)).unwrap();
        assert!(p.mesh.is_closed());
        assert_eq!(p.mesh.components().len(), 1);
        assert_eq!(p.mesh.genus(), Some(genus));
        assert!(volume(&p.mesh) > 0.0, "outward");
        let h = hausdorff(&m, &p.mesh);
        assert!(h < 1.0 * p.cell, "Hausdorff {h} vs cell {}", p.cell);
        assert!(p.samples_evaluated < (p.dims.iter().product::<u32>() as usize));
    }
}

#[test]
fn adaptive_sampling_agrees_with_exact_winding_signs() {
    // Every sample's sign from the adaptive grid against the exact
    // winding number, away from the surface (|w - 1/2| > 0.05).
    let m = torus(1.0, 0.3, 48, 24);
    let tree = Bvh::new(m.positions(), m.faces());
    let (lo, hi) = crate::mesh::bounding_box(m.positions()).unwrap();
    let g = sample_winding(&tree, lo, hi, 24, 2.0);
    let [nx, ny, nz] = g.dims.map(|d| d as usize);
    let half = g.dims.map(|d| (d - 1) as f64 / 2.0);
    let mut checked = 0;
    for (s, &v) in g.sdf.iter().enumerate() {
        let ijk = [s % nx, (s / nx) % ny, s / (nx * ny)];
        let p = [0, 1, 2].map(|k| g.centre[k] + (ijk[k] as f64 - half[k]) * g.cell);
        let border = ijk
            .iter()
            .zip([nx, ny, nz])
            .any(|(&i, n)| i == 0 || i + 2 >= n);
        if border {
            continue;
        }
        let w = crate::mesh::winding_number(m.positions(), m.faces(), p);
        if (w - 0.5).abs() > 0.05 {
            assert_eq!(v < 0.0, w > 0.5, "sample {s} at {p:?}: {v} vs w {w}");
            checked += 1;
        }
        // Interpolated values are close to the exact ones.
        assert!((f64::from(v) - (0.5 - w)).abs() < 0.02, "{s}: {v} vs {w}");
    }
    assert!(checked > 100);
}

#[test]
fn open_meshes_give_one_closed_proxy() {
    for m in [sphere_with_holes(3, 3), open_cylinder(0.4, 2.0, 32, 16)] {
        let p = build_proxy(m.positions(), m.faces(), &opts(40)).unwrap();
        assert!(p.mesh.is_closed());
        assert_eq!(p.mesh.components().len(), 1);
        assert_eq!(p.mesh.genus(), Some(0));
        // The middle of the shape is inside the proxy.
        let c = [
            0.0,
            0.0,
            if m.boundary_loops().len() == 2 {
                1.0
            } else {
                0.0
            },
        ];
        let w = crate::mesh::winding_number(p.mesh.positions(), p.mesh.faces(), c);
        assert!((w - 1.0).abs() < 1e-6);
    }
}

#[test]
fn overlapping_and_separate_components_fuse_and_small_ones_drop() {
    // Two overlapping spheres (one soup) and a far small ball.
    let a = icosphere(1.0, 3);
    let mut p = a.positions().to_vec();
    let mut f = a.faces().to_vec();
    crate::shapes::append_copy(&mut p, &mut f, &a, 0.8, [1.2, 0.0, 0.0]);
    crate::shapes::append_copy(&mut p, &mut f, &a, 0.15, [3.5, 0.0, 0.0]);
    let fused = build_proxy(&p, &f, &opts(64)).unwrap();
    assert_eq!(fused.mesh.components().len(), 1);
    assert_eq!(fused.parts_dropped, 1);
    assert_eq!(fused.mesh.genus(), Some(0));
    // Keeping every part: two components.
    let all = ProxyOptions {
        min_part_fraction: 0.0,
        ..opts(64)
    };
    let both = build_proxy(&p, &f, &all).unwrap();
    assert_eq!(both.mesh.components().len(), 2);
    // No vertex of the proxy is inside the union of the balls by more
    // than a cell, none outside by more than a cell.
    for &q in fused.mesh.positions() {
        let d0 = norm(q) - 1.0;
        let d1 = dist(q, [1.2, 0.0, 0.0]) - 0.8;
        assert!(d0.min(d1).abs() < fused.cell, "{q:?}");
    }
}

#[test]
fn budget_lowers_the_resolution_and_output_is_deterministic() {
    let m = torus(1.0, 0.35, 64, 32);
    let big = build_proxy(m.positions(), m.faces(), &opts(64)).unwrap();
    let capped = ProxyOptions {
        vertex_budget: big.mesh.num_vertices() / 4,
        ..opts(64)
    };
    let small = build_proxy(m.positions(), m.faces(), &capped).unwrap();
    assert!(small.resolution < 64);
    assert!(small.mesh.num_vertices() <= capped.vertex_budget * 5 / 4);
    let again = build_proxy(m.positions(), m.faces(), &opts(64)).unwrap();
    assert_eq!(again.mesh.positions(), big.mesh.positions());
    assert_eq!(again.mesh.faces(), big.mesh.faces());
}

#[test]
fn flat_sheets_and_empty_soups_are_errors() {
    let d = crate::shapes::disk(1.0, 4);
    assert_eq!(
        build_proxy(d.positions(), d.faces(), &opts(32)).unwrap_err(),
        ProxyError::NoVolume { resolution: 32 }
    );
    assert_eq!(
        build_proxy(&[], &[], &opts(32)).unwrap_err(),
        ProxyError::Empty
    );
}

#[test]
fn transfer_blends_the_closest_triangle() {
    let m = icosphere(1.0, 2);
    let p = build_proxy(m.positions(), m.faces(), &opts(24)).unwrap();
    // Joint 0 on the upper half, 1 on the lower half (by y).
    let w: Vec<Vec<(JointId, f64)>> = p
        .mesh
        .positions()
        .iter()
        .map(|q| vec![(JointId(if q[1] > 0.0 { 0 } else { 1 }), 1.0)])
        .collect();
    let pts = [[0.0, 0.95, 0.0], [0.0, -1.02, 0.1], [0.9, 0.0, 0.0]];
    let t = transfer_weights(&p, &w, &pts);
    assert_eq!(t[0], vec![(JointId(0), 1.0)]);
    assert_eq!(t[1], vec![(JointId(1), 1.0)]);
    let s: f64 = t[2].iter().map(|e| e.1).sum();
    assert!((s - 1.0).abs() < 1e-12 && t[2].len() <= 2);
    assert!(t.iter().flatten().all(|e| e.1 >= 0.0));
}
