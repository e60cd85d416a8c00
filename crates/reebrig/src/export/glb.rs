//! Skinned glTF 2.0 binary (GLB) writer.
//!
//! The file holds:
//! - one mesh, one primitive (triangles): `POSITION` (f32, with min/max),
//!   `NORMAL` (f32, area-weighted vertex normals, unit length; `+Y` for a
//!   vertex on no face or on degenerate faces only), `JOINTS_0` (u16),
//!   `WEIGHTS_0` (f32) and u32 indices; vertices and faces in the rig's
//!   order;
//! - node `j` for joint `j` (name = joint name, `translation` = position
//!   minus parent position, no rotation or scale: the rest pose), node
//!   `#J` = `"Armature"`, a scene root whose only child is joint 0, node
//!   `#J + 1` = the skinned mesh node (a scene root without transform, as
//!   the spec asks of skinned meshes);
//! - one skin: joints = nodes `0..#J`, `skeleton` = node 0 (the root joint),
//!   `inverseBindMatrices` (f32 mat4, column-major) = translation by minus
//!   each joint's world rest position.
//!
//! The JSON is built with the `gltf-json` types (they serialize
//! deterministically: fields in declaration order, attributes in a
//! `BTreeMap`) and packed with `gltf::binary::Glb`.
//!
//! Errors: [`ExportError::TooManyJoints`] over 65536 joints (`JOINTS_0` is
//! u16), [`ExportError::TooLarge`] when the GLB would pass 4 GiB, and the
//! rig checks of [`Rig::check`].

use super::{ExportError, ExportOptions, Rig, atomic_write};
use gltf_json as json;
use json::validation::{Checked, USize64};
use std::collections::BTreeMap;
use std::path::Path;

/// Area-weighted unit vertex normals (#V by 3): each vertex gets the sum of
/// the (unnormalized, so area-weighted) normals of its faces, normalized;
/// `[0, 1, 0]` when that sum is zero.
pub fn area_weighted_normals(positions: &[[f64; 3]], faces: &[[u32; 3]]) -> Vec<[f64; 3]> {
    use crate::mesh::vec3;
    let mut n = vec![[0.0f64; 3]; positions.len()];
    for t in faces {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        let fnrm = vec3::cross(vec3::sub(b, a), vec3::sub(c, a));
        for &i in t {
            n[i as usize] = vec3::add(n[i as usize], fnrm);
        }
    }
    for x in &mut n {
        let l = vec3::norm(*x);
        *x = if l > 0.0 && l.is_finite() {
            vec3::scale(*x, 1.0 / l)
        } else {
            [0.0, 1.0, 0.0]
        };
    }
    n
}

/// The binary chunk being written and the buffer views over it.
struct Bin {
    data: Vec<u8>,
    views: Vec<json::buffer::View>,
}

impl Bin {
    /// Appends the bytes `fill` writes (in place: no intermediate list) as a
    /// new buffer view, padded to 4 bytes, and returns the view's index.
    fn view(
        &mut self,
        target: Option<json::buffer::Target>,
        fill: impl FnOnce(&mut Vec<u8>),
    ) -> json::Index<json::buffer::View> {
        debug_assert!(self.data.len().is_multiple_of(4));
        let offset = self.data.len();
        fill(&mut self.data);
        let length = self.data.len() - offset;
        while !self.data.len().is_multiple_of(4) {
            self.data.push(0);
        }
        self.views.push(json::buffer::View {
            buffer: json::Index::new(0),
            byte_length: USize64(length as u64),
            byte_offset: Some(USize64(offset as u64)),
            byte_stride: None,
            name: None,
            target: target.map(Checked::Valid),
            extensions: None,
            extras: Default::default(),
        });
        json::Index::new(self.views.len() as u32 - 1)
    }
}

fn accessor(
    view: json::Index<json::buffer::View>,
    count: usize,
    component: json::accessor::ComponentType,
    type_: json::accessor::Type,
    min_max: Option<(Vec<f32>, Vec<f32>)>,
) -> json::Accessor {
    let (min, max) = match min_max {
        Some((lo, hi)) => (Some(json::Value::from(lo)), Some(json::Value::from(hi))),
        None => (None, None),
    };
    json::Accessor {
        buffer_view: Some(view),
        byte_offset: None,
        count: USize64(count as u64),
        component_type: Checked::Valid(json::accessor::GenericComponentType(component)),
        extensions: None,
        extras: Default::default(),
        type_: Checked::Valid(type_),
        min,
        max,
        name: None,
        normalized: false,
        sparse: None,
    }
}

/// The accessor indices of the file, in the order [`write_buffers`] pushes
/// them.
mod slot {
    pub const POSITION: u32 = 0;
    pub const NORMAL: u32 = 1;
    pub const JOINTS: u32 = 2;
    pub const WEIGHTS: u32 = 3;
    pub const INDICES: u32 = 4;
    pub const INVERSE_BIND: u32 = 5;
}

/// The GLB file of a rig, as bytes (see the module doc for its layout).
///
/// # Errors
/// [`ExportError`] (rig checks, joint count, size).
pub fn glb_bytes(rig: &Rig, opts: &ExportOptions) -> Result<Vec<u8>, ExportError> {
    let framed = rig.framed(opts)?;
    let estimate = check_size(
        framed.positions.len(),
        framed.faces.len(),
        rig.skeleton.len(),
    )?;
    let mut bin = Bin {
        data: Vec::with_capacity(estimate as usize),
        views: Vec::new(),
    };
    let accessors = write_buffers(&mut bin, rig, &framed);
    let root = gltf_root(rig, &framed, accessors, &mut bin);
    let text = json::serialize::to_vec(&root).map_err(|e| ExportError::Internal {
        format: "glTF JSON",
        message: e.to_string(),
    })?;
    pack(text, bin.data)
}

/// Refuses a rig the format cannot hold: more joints than `JOINTS_0` (u16)
/// can name, or a file that would pass 4 GiB. Returns the estimated size of
/// the binary chunk, to reserve it at once.
fn check_size(nv: usize, nf: usize, nj: usize) -> Result<u64, ExportError> {
    if nj > 65536 {
        return Err(ExportError::TooManyJoints {
            joints: nj,
            format: "glTF JOINTS_0 (u16)",
            max: 65536,
        });
    }
    let estimate = 12 * 2 * nv as u64 + 24 * nv as u64 + 12 * nf as u64 + 64 * nj as u64;
    if estimate + 1_000_000 + 200 * nj as u64 > u32::MAX as u64 {
        return Err(ExportError::TooLarge {
            format: "GLB",
            bytes: estimate,
        });
    }
    Ok(estimate)
}

/// Writes the binary chunk (positions, normals, joints, weights, indices,
/// inverse bind matrices) and returns one accessor per array, indexed as in
/// [`slot`].
fn write_buffers(bin: &mut Bin, rig: &Rig, framed: &super::Framed) -> Vec<json::Accessor> {
    use json::accessor::{ComponentType as C, Type as T};
    use json::buffer::Target;
    let nv = framed.positions.len();
    let mut accessors = vec![position_accessor(bin, &framed.positions)];

    let normals = area_weighted_normals(&framed.positions, &framed.faces);
    let v = bin.view(Some(Target::ArrayBuffer), |d| {
        for &c in normals.iter().flatten() {
            d.extend_from_slice(&(c as f32).to_le_bytes());
        }
    });
    accessors.push(accessor(v, nv, C::F32, T::Vec3, None));

    let v = bin.view(Some(Target::ArrayBuffer), |d| {
        for &j in rig.weights.indices().iter().flatten() {
            d.extend_from_slice(&(j as u16).to_le_bytes());
        }
    });
    accessors.push(accessor(v, nv, C::U16, T::Vec4, None));

    let v = bin.view(Some(Target::ArrayBuffer), |d| {
        for w in rig.weights.weights().iter().flatten() {
            d.extend_from_slice(&w.to_le_bytes());
        }
    });
    accessors.push(accessor(v, nv, C::F32, T::Vec4, None));

    let v = bin.view(Some(Target::ElementArrayBuffer), |d| {
        for i in framed.faces.iter().flatten() {
            d.extend_from_slice(&i.to_le_bytes());
        }
    });
    accessors.push(accessor(v, 3 * framed.faces.len(), C::U32, T::Scalar, None));

    let v = bin.view(None, |d| {
        for p in &framed.joints {
            d.extend(inverse_bind(*p).iter().flat_map(|c| c.to_le_bytes()));
        }
    });
    accessors.push(accessor(v, framed.joints.len(), C::F32, T::Mat4, None));
    accessors
}

/// The `POSITION` view and accessor, with the min / max of the f32 values
/// actually written (the spec requires them).
fn position_accessor(bin: &mut Bin, positions: &[[f64; 3]]) -> json::Accessor {
    use json::accessor::{ComponentType as C, Type as T};
    let pos32: Vec<[f32; 3]> = positions.iter().map(|p| p.map(|c| c as f32)).collect();
    let mut lo = pos32[0];
    let mut hi = pos32[0];
    for p in &pos32 {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let v = bin.view(Some(json::buffer::Target::ArrayBuffer), |d| {
        for c in pos32.iter().flatten() {
            d.extend_from_slice(&c.to_le_bytes());
        }
    });
    accessor(
        v,
        pos32.len(),
        C::F32,
        T::Vec3,
        Some((lo.to_vec(), hi.to_vec())),
    )
}

/// The inverse bind matrix of a joint at world position `p` in the rest
/// pose: the translation by `-p`, column-major.
fn inverse_bind(p: [f64; 3]) -> [f32; 16] {
    let mut m = [0.0f32; 16];
    for k in 0..4 {
        m[5 * k] = 1.0;
    }
    m[12] = -p[0] as f32;
    m[13] = -p[1] as f32;
    m[14] = -p[2] as f32;
    m
}

/// The glTF JSON document: the mesh, the joint nodes, the armature and mesh
/// nodes, the skin and the scene over the buffer views of `bin`.
fn gltf_root(
    rig: &Rig,
    framed: &super::Framed,
    accessors: Vec<json::Accessor>,
    bin: &mut Bin,
) -> json::Root {
    let nj = rig.skeleton.len();
    let skin = json::Skin {
        extensions: None,
        extras: Default::default(),
        inverse_bind_matrices: Some(json::Index::new(slot::INVERSE_BIND)),
        joints: (0..nj as u32).map(json::Index::new).collect(),
        name: Some("skin".into()),
        skeleton: Some(json::Index::new(0)),
    };
    json::Root {
        accessors,
        asset: json::Asset {
            copyright: None,
            extensions: None,
            extras: Default::default(),
            generator: Some(format!("reebrig {}", env!("CARGO_PKG_VERSION"))),
            min_version: None,
            version: "2.0".into(),
        },
        buffers: vec![json::Buffer {
            byte_length: USize64(bin.data.len() as u64),
            name: None,
            uri: None,
            extensions: None,
            extras: Default::default(),
        }],
        buffer_views: std::mem::take(&mut bin.views),
        meshes: vec![skinned_mesh()],
        nodes: nodes(rig, framed),
        scene: Some(json::Index::new(0)),
        scenes: vec![json::Scene {
            extensions: None,
            extras: Default::default(),
            name: Some("scene".into()),
            nodes: vec![json::Index::new(nj as u32), json::Index::new(nj as u32 + 1)],
        }],
        skins: vec![skin],
        ..Default::default()
    }
}

/// The one mesh: a triangle primitive over the accessors of [`slot`].
fn skinned_mesh() -> json::Mesh {
    let idx = json::Index::<json::Accessor>::new;
    let mut attributes = BTreeMap::new();
    attributes.insert(
        Checked::Valid(json::mesh::Semantic::Positions),
        idx(slot::POSITION),
    );
    attributes.insert(
        Checked::Valid(json::mesh::Semantic::Normals),
        idx(slot::NORMAL),
    );
    attributes.insert(
        Checked::Valid(json::mesh::Semantic::Joints(0)),
        idx(slot::JOINTS),
    );
    attributes.insert(
        Checked::Valid(json::mesh::Semantic::Weights(0)),
        idx(slot::WEIGHTS),
    );
    json::Mesh {
        extensions: None,
        extras: Default::default(),
        name: Some("mesh".into()),
        primitives: vec![json::mesh::Primitive {
            attributes,
            extensions: None,
            extras: Default::default(),
            indices: Some(idx(slot::INDICES)),
            material: None,
            mode: Checked::Valid(json::mesh::Mode::Triangles),
            targets: None,
        }],
        weights: None,
    }
}

/// The nodes: joint `j` as node `j` (translation relative to its parent),
/// then the `"Armature"` root over joint 0, then the skinned mesh node.
fn nodes(rig: &Rig, framed: &super::Framed) -> Vec<json::Node> {
    let nj = rig.skeleton.len();
    let mut children: Vec<Vec<json::Index<json::Node>>> = vec![Vec::new(); nj];
    for (i, j) in rig.skeleton.joints().iter().enumerate() {
        if let Some(p) = j.parent {
            children[p.idx()].push(json::Index::new(i as u32));
        }
    }
    let mut nodes: Vec<json::Node> = Vec::with_capacity(nj + 2);
    for (i, j) in rig.skeleton.joints().iter().enumerate() {
        let local = match j.parent {
            None => framed.joints[i],
            Some(p) => {
                let q = framed.joints[p.idx()];
                let c = framed.joints[i];
                [c[0] - q[0], c[1] - q[1], c[2] - q[2]]
            }
        };
        let ch = std::mem::take(&mut children[i]);
        nodes.push(json::Node {
            name: Some(j.name.clone()),
            translation: Some(local.map(|c| c as f32)),
            children: if ch.is_empty() { None } else { Some(ch) },
            ..Default::default()
        });
    }
    nodes.push(json::Node {
        name: Some("Armature".into()),
        children: Some(vec![json::Index::new(0)]),
        ..Default::default()
    });
    nodes.push(json::Node {
        name: Some("mesh".into()),
        mesh: Some(json::Index::new(0)),
        skin: Some(json::Index::new(0)),
        ..Default::default()
    });
    nodes
}

/// Packs the JSON text and the binary chunk into a GLB container.
fn pack(text: Vec<u8>, data: Vec<u8>) -> Result<Vec<u8>, ExportError> {
    let total = 12 + 8 + text.len().div_ceil(4) * 4 + 8 + data.len();
    if total as u64 > u32::MAX as u64 {
        return Err(ExportError::TooLarge {
            format: "GLB",
            bytes: total as u64,
        });
    }
    let glb = gltf::binary::Glb {
        header: gltf::binary::Header {
            magic: *b"glTF",
            version: 2,
            length: total as u32,
        },
        json: std::borrow::Cow::Owned(text),
        bin: Some(std::borrow::Cow::Owned(data)),
    };
    glb.to_vec().map_err(|e| ExportError::Internal {
        format: "GLB",
        message: e.to_string(),
    })
}

/// Writes the GLB of a rig to `path` atomically.
///
/// # Errors
/// As [`glb_bytes`], and [`ExportError::Io`] naming the path.
pub fn write_glb(path: &Path, rig: &Rig, opts: &ExportOptions) -> Result<(), ExportError> {
    atomic_write(path, &glb_bytes(rig, opts)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::test_rig;

    fn read(bytes: &[u8]) -> (gltf::Document, Vec<u8>) {
        let g = gltf::Gltf::from_slice(bytes).expect("the gltf crate reads the GLB back");
        let blob = g.blob.clone().expect("a BIN chunk");
        (g.document, blob)
    }

    #[test]
    fn round_trip_through_the_gltf_crate() {
        let mut rigs = vec![test_rig::capsule(), test_rig::branching()];
        rigs.extend(test_rig::creatures());
        for (ri, o) in rigs.into_iter().enumerate() {
            let bytes = glb_bytes(&o.rig(), &ExportOptions::default()).unwrap();
            assert_eq!(bytes.len() % 4, 0);
            let (doc, blob) = read(&bytes);
            let get = |b: gltf::Buffer| (b.index() == 0).then_some(blob.as_slice());
            assert_eq!(doc.meshes().count(), 1);
            let prim = doc.meshes().next().unwrap().primitives().next().unwrap();
            let r = prim.reader(get);
            let pos: Vec<[f32; 3]> = r.read_positions().unwrap().collect();
            assert_eq!(pos.len(), o.positions.len());
            for (a, b) in pos.iter().zip(&o.positions) {
                assert_eq!(*a, b.map(|c| c as f32));
            }
            let idx: Vec<u32> = r.read_indices().unwrap().into_u32().collect();
            let flat: Vec<u32> = o.faces.iter().flatten().copied().collect();
            assert_eq!(idx, flat);
            let normals: Vec<[f32; 3]> = r.read_normals().unwrap().collect();
            for n in &normals {
                let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                assert!((l - 1.0).abs() < 1e-6);
            }
            // Outward normals on the capsules (convex, around the y axis).
            for (n, p) in normals.iter().zip(&pos).filter(|_| ri < 2) {
                let c = [p[0], p[1] - p[1].clamp(0.0, 2.0), p[2]];
                assert!(n[0] * c[0] + n[1] * c[1] + n[2] * c[2] > 0.0);
            }
            let joints: Vec<[u16; 4]> = r.read_joints(0).unwrap().into_u16().collect();
            let weights: Vec<[f32; 4]> = r.read_weights(0).unwrap().into_f32().collect();
            for (v, (j, w)) in joints.iter().zip(&weights).enumerate() {
                let s: f32 = w.iter().sum();
                assert!((s - 1.0).abs() < 1e-6, "vertex {v}");
                for k in 0..4 {
                    assert!(
                        w[k] > 0.0 || j[k] == 0,
                        "vertex {v}: unused slot with joint {}",
                        j[k]
                    );
                    assert_eq!(j[k] as u32, o.weights.indices()[v][k]);
                }
            }
            let skin = doc.skins().next().unwrap();
            let nj = o.skeleton.len();
            assert_eq!(skin.joints().count(), nj);
            assert_eq!(skin.skeleton().unwrap().index(), 0);
            let ibm: Vec<[[f32; 4]; 4]> = skin
                .reader(get)
                .read_inverse_bind_matrices()
                .unwrap()
                .collect();
            assert_eq!(ibm.len(), nj);
            // World matrices of the joint nodes from the node tree (parents
            // first), times the inverse bind matrices: identity.
            let nodes: Vec<gltf::Node> = doc.nodes().collect();
            let mut parent = vec![None; nodes.len()];
            for n in &nodes {
                for c in n.children() {
                    parent[c.index()] = Some(n.index());
                }
            }
            let mul = |a: &[[f32; 4]; 4], b: &[[f32; 4]; 4]| {
                // column-major: m[col][row]
                let mut c = [[0f32; 4]; 4];
                for col in 0..4 {
                    for row in 0..4 {
                        c[col][row] = (0..4).map(|k| a[k][row] * b[col][k]).sum();
                    }
                }
                c
            };
            fn world(i: usize, nodes: &[gltf::Node], parent: &[Option<usize>]) -> [[f32; 4]; 4] {
                let local = nodes[i].transform().matrix();
                match parent[i] {
                    None => local,
                    Some(p) => {
                        let w = world(p, nodes, parent);
                        let mut c = [[0f32; 4]; 4];
                        for col in 0..4 {
                            for row in 0..4 {
                                c[col][row] = (0..4).map(|k| w[k][row] * local[col][k]).sum();
                            }
                        }
                        c
                    }
                }
            }
            for (k, jn) in skin.joints().enumerate() {
                assert_eq!(jn.name(), Some(o.skeleton.joints()[k].name.as_str()));
                let w = world(jn.index(), &nodes, &parent);
                let prod = mul(&w, &ibm[k]);
                for col in 0..4 {
                    for row in 0..4 {
                        let e = if col == row { 1.0 } else { 0.0 };
                        assert!((prod[col][row] - e).abs() < 1e-5, "joint {k}: {prod:?}");
                    }
                }
                // The joint's world position is its skeleton position.
                for (a, &c) in o.skeleton.joints()[k].position.iter().enumerate() {
                    assert!((w[3][a] - c as f32).abs() < 1e-5);
                }
            }
            // The skinned mesh node and the armature are the scene roots.
            let scene = doc.default_scene().unwrap();
            let roots: Vec<_> = scene
                .nodes()
                .map(|n| n.name().unwrap_or("").to_string())
                .collect();
            assert_eq!(roots, ["Armature", "mesh"]);
        }
    }

    #[test]
    fn the_io_reader_reads_the_mesh_back() {
        let o = test_rig::branching();
        let bytes = glb_bytes(&o.rig(), &ExportOptions::default()).unwrap();
        let m = crate::io::read_mesh_bytes(&bytes, Path::new("r.glb"), None).unwrap();
        assert_eq!(m.faces, o.faces);
        assert_eq!(m.positions.len(), o.positions.len());
        for (a, b) in m.positions.iter().zip(&o.positions) {
            assert_eq!(*a, b.map(|c| c as f32 as f64));
        }
    }

    #[test]
    fn same_bytes_twice() {
        let o = test_rig::branching();
        let a = glb_bytes(&o.rig(), &ExportOptions::default()).unwrap();
        let b = glb_bytes(&o.rig(), &ExportOptions::default()).unwrap();
        assert_eq!(a, b);
        let dir = std::env::temp_dir().join(format!("reebrig-glb-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        write_glb(&dir.join("r.glb"), &o.rig(), &ExportOptions::default()).unwrap();
        assert_eq!(std::fs::read(dir.join("r.glb")).unwrap(), a);
        assert!(
            write_glb(
                &dir.join("nope").join("r.glb"),
                &o.rig(),
                &ExportOptions::default()
            )
            .is_err()
        );
        assert!(!dir.join("nope").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn more_than_65536_joints_fail_clearly() {
        use crate::skeleton::Skeleton;
        let o = test_rig::capsule();
        let joints: Vec<_> = (0..65537u32)
            .map(|i| {
                test_rig::joint(
                    &format!("j{i}"),
                    [0.0, i as f64 * 1e-4, 0.0],
                    (i > 0).then(|| i - 1),
                )
            })
            .collect();
        let big = Skeleton::new(joints).unwrap();
        let rig = Rig {
            skeleton: &big,
            ..o.rig()
        };
        match glb_bytes(&rig, &ExportOptions::default()) {
            Err(ExportError::TooManyJoints { joints: 65537, .. }) => {}
            other => panic!("expected TooManyJoints, got {other:?}"),
        }
    }

    #[test]
    fn normals_of_a_flat_square_point_up() {
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 0.0, -1.0],
            [0.0, 0.0, -1.0],
            [5.0, 5.0, 5.0],
        ];
        let n = area_weighted_normals(&p, &[[0, 1, 2], [0, 2, 3]]);
        for v in &n[..4] {
            assert_eq!(*v, [0.0, 1.0, 0.0]);
        }
        assert_eq!(n[4], [0.0, 1.0, 0.0]); // isolated vertex: the fallback
        let m = area_weighted_normals(&p, &[[0, 2, 1]]);
        assert_eq!(m[0], [0.0, -1.0, 0.0]);
    }
}
