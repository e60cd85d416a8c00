//! Reads a skinned GLB back into a rig: the mesh, the skeleton of the
//! skin's joints and the skin weights ([`read_skinned_glb`]).
//!
//! **What.** From the bytes of a GLB (glTF 2.0 binary) with one node that
//! has both a mesh and a skin: the positions and triangles of the mesh's
//! one primitive, a [`Skeleton`] (joint names and rest positions, parents
//! from the node tree), the [`SkinWeights`] of `JOINTS_0`/`WEIGHTS_0` and
//! the map from the skin's joint order to the skeleton's.
//!
//! **Place in the pipeline.** After [`crate::export::glb`]: it reads what
//! that writes, so that a rig can be posed ([`crate::pose`]) or checked
//! without the mesh it was built from.
//!
//! **Accepted rigs.** Joints without rest rotation or scale (their world
//! rest transforms are translations) and inverse bind matrices equal to the
//! inverse of those transforms, which is what reebrig writes; one root
//! joint; one TRIANGLES primitive whose accessors live in the BIN chunk
//! (no external buffers, no sparse accessors). Other rigs are refused with
//! a [`SkinnedGlbError`] naming the element at fault.
//!
//! **Conventions.** Coordinates are the file's (glTF: +Y up, metres), read
//! as `f32` and widened to `f64`. The skeleton is parent-first: the root,
//! then breadth-first in skin order; [`SkinnedRig::skin_joints`] maps skin
//! joint `k` (the index used by `JOINTS_0`) to its [`JointId`]. Weights of
//! exactly 0 are dropped.
//!
//! ```
//! use reebrig::export::{ExportOptions, Rig, glb::glb_bytes};
//! use reebrig::skeleton::{Joint, JointId, Skeleton};
//! use reebrig::skin::nearest_bone_weights;
//! let (positions, faces) = reebrig::shapes::icosphere(1.0, 1).into_parts();
//! let skeleton = Skeleton::new(vec![
//!     Joint::new("root", [0.0, -0.5, 0.0], None),
//!     Joint::new("tip", [0.0, 0.5, 0.0], Some(JointId(0))),
//! ]).unwrap();
//! let weights = nearest_bone_weights(&positions, &skeleton);
//! let rig = Rig { positions: &positions, faces: &faces, skeleton: &skeleton, weights: &weights };
//! let bytes = glb_bytes(&rig, &ExportOptions::default()).unwrap();
//! let back = reebrig::io::read_skinned_glb(&bytes).unwrap();
//! assert_eq!(back.skeleton.len(), 2);
//! assert_eq!(back.faces, faces);
//! ```

use crate::skeleton::{Joint, JointId, Skeleton};
use crate::skin::SkinWeights;

/// A rig read back from a skinned GLB.
#[derive(Clone, Debug)]
pub struct SkinnedRig {
    /// Vertex positions, #V by 3 (rest pose, the file's frame).
    pub positions: Vec<[f64; 3]>,
    /// Triangles, #F by 3, indices into `positions`.
    pub faces: Vec<[u32; 3]>,
    /// The skeleton of the skin's joints, parent-first.
    pub skeleton: Skeleton,
    /// The weights, #V rows, joint indices into `skeleton`.
    pub weights: SkinWeights,
    /// Per skin joint (the order of the file's `skin.joints`, the indices
    /// of `JOINTS_0`): its joint in `skeleton`.
    pub skin_joints: Vec<JointId>,
}

impl SkinnedRig {
    /// The skeleton in the skin's joint order (joint `k` is skin joint
    /// `k`, as `JOINTS_0` counts them), without weights.
    ///
    /// # Errors
    /// [`crate::io::rignet::RigTextError`] when a joint name cannot be
    /// written in the rig text (empty or with whitespace).
    pub fn skeleton_rig(
        &self,
    ) -> std::result::Result<crate::io::rignet::SkeletonRig, crate::io::rignet::RigTextError> {
        let mut skin_of = vec![0u32; self.skeleton.len()];
        for (k, j) in self.skin_joints.iter().enumerate() {
            skin_of[j.idx()] = k as u32;
        }
        let joints: Vec<&Joint> = self
            .skin_joints
            .iter()
            .map(|&j| self.skeleton.joint(j))
            .collect();
        crate::io::rignet::SkeletonRig::try_new(
            joints.iter().map(|j| j.name.clone()).collect(),
            joints.iter().map(|j| j.position).collect(),
            joints
                .iter()
                .map(|j| j.parent.map(|p| skin_of[p.idx()]))
                .collect(),
            None,
        )
    }
}

/// Why a GLB could not be read as a rig. Each message names the element at
/// fault; the fix is to export the rig again with reebrig (or an exporter
/// that writes joints without rest rotation).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SkinnedGlbError {
    /// The bytes are not a GLB (bad header, chunks or JSON).
    #[error("not a valid GLB: {0}")]
    NotGlb(String),
    /// The GLB has no BIN chunk to read the accessors from.
    #[error("the GLB has no BIN chunk")]
    NoBinChunk,
    /// No node has both a mesh and a skin.
    #[error("no node has both a mesh and a skin: not a skinned GLB")]
    NotSkinned,
    /// The skinned mesh is not one triangle primitive.
    #[error("mesh {mesh}: {problem}")]
    Primitive {
        /// The mesh's index in the file.
        mesh: usize,
        /// What is wrong with its primitives.
        problem: String,
    },
    /// An accessor that cannot be read from the BIN chunk.
    #[error("{what}: accessor {accessor} {problem}")]
    Accessor {
        /// What it holds (`attribute Positions`, `indices`, ...).
        what: String,
        /// Its index in the file.
        accessor: usize,
        /// Why it cannot be read.
        problem: String,
    },
    /// The skin or the node tree does not give one tree of joints.
    #[error("{0}")]
    Skin(String),
    /// A joint with a rest rotation or scale, or an inverse bind matrix
    /// that is not the inverse of its rest transform.
    #[error("joint {index} ({name}) {problem}")]
    Joint {
        /// The joint's index in the skin.
        index: usize,
        /// Its name (`joint_K` when the node has none).
        name: String,
        /// What is wrong with it.
        problem: String,
    },
    /// A missing or inconsistent mesh attribute (POSITION, indices,
    /// JOINTS_0, WEIGHTS_0).
    #[error("{0}")]
    Attribute(String),
}

type Result<T> = std::result::Result<T, SkinnedGlbError>;

/// Positions (#V by 3) and triangles (#F by 3).
type Triangles = (Vec<[f64; 3]>, Vec<[u32; 3]>);

/// A column-major 4 by 4 matrix as glTF stores it: `m[col][row]`.
type Mat4 = [[f32; 4]; 4];

/// Reads a skinned GLB (see the module doc for what is accepted).
///
/// # Errors
/// A [`SkinnedGlbError`] naming the file element at fault.
pub fn read_skinned_glb(bytes: &[u8]) -> Result<SkinnedRig> {
    let g = gltf::Gltf::from_slice(bytes).map_err(|e| SkinnedGlbError::NotGlb(e.to_string()))?;
    let blob: &[u8] = g.blob.as_deref().ok_or(SkinnedGlbError::NoBinChunk)?;
    let doc = &g.document;
    let (mesh, skin) = doc
        .nodes()
        .find_map(|n| Some((n.mesh()?, n.skin()?)))
        .ok_or(SkinnedGlbError::NotSkinned)?;
    let prim = one_triangle_primitive(&mesh)?;
    check_accessors(&prim, &skin, blob.len())?;
    let get = |b: gltf::Buffer| matches!(b.source(), gltf::buffer::Source::Bin).then_some(blob);
    let ibm: Option<Vec<Mat4>> = skin
        .reader(get)
        .read_inverse_bind_matrices()
        .map(|m| m.collect());
    let joints = skin_joints(doc, &skin, ibm)?;
    let (skeleton, skin_joints) = parent_first_skeleton(&joints)?;
    let reader = prim.reader(get);
    let (positions, faces) = read_triangles(&reader)?;
    let weights = read_weights(&reader, positions.len(), &skin_joints)?;
    Ok(SkinnedRig {
        positions,
        faces,
        skeleton,
        weights,
        skin_joints,
    })
}

/// The mesh's only primitive, which must be TRIANGLES.
fn one_triangle_primitive<'a>(mesh: &gltf::Mesh<'a>) -> Result<gltf::Primitive<'a>> {
    let problem = |problem: String| SkinnedGlbError::Primitive {
        mesh: mesh.index(),
        problem,
    };
    let mut prims = mesh.primitives();
    let prim = prims.next().ok_or_else(|| problem("no primitive".into()))?;
    if prims.next().is_some() {
        return Err(problem("several primitives; one is read".into()));
    }
    if prim.mode() != gltf::mesh::Mode::Triangles {
        return Err(problem(format!(
            "primitive mode {:?}, expected triangles",
            prim.mode()
        )));
    }
    Ok(prim)
}

/// Checks every accessor read (the primitive's attributes and indices, the
/// inverse bind matrices) against the BIN chunk of `blob_len` bytes.
fn check_accessors(prim: &gltf::Primitive, skin: &gltf::Skin, blob_len: usize) -> Result<()> {
    for (sem, acc) in prim.attributes() {
        check_accessor(&acc, blob_len, &format!("attribute {sem:?}"))?;
    }
    if let Some(acc) = prim.indices() {
        check_accessor(&acc, blob_len, "indices")?;
    }
    let ibm = skin.inverse_bind_matrices().ok_or_else(|| {
        SkinnedGlbError::Skin(format!("skin {} has no inverseBindMatrices", skin.index()))
    })?;
    check_accessor(&ibm, blob_len, "inverseBindMatrices")
}

/// An accessor must be dense, in the BIN chunk, and inside its buffer view
/// and the chunk: the `gltf` reader would otherwise panic or read nothing.
fn check_accessor(acc: &gltf::Accessor, blob_len: usize, what: &str) -> Result<()> {
    let fail = |problem: &str| SkinnedGlbError::Accessor {
        what: what.to_string(),
        accessor: acc.index(),
        problem: problem.to_string(),
    };
    let view = acc
        .view()
        .ok_or_else(|| fail("has no buffer view (sparse accessors are not read)"))?;
    if !matches!(view.buffer().source(), gltf::buffer::Source::Bin) {
        return Err(fail(
            "refers to an external buffer; only the GLB's BIN chunk is read",
        ));
    }
    if acc.sparse().is_some() {
        return Err(fail("is sparse, which is not read"));
    }
    let elem = acc.size();
    let stride = view.stride().unwrap_or(elem);
    let need = if acc.count() == 0 {
        0
    } else {
        acc.offset() + stride * (acc.count() - 1) + elem
    };
    if view.offset() + view.length() > blob_len || need > view.length() {
        return Err(fail(&format!(
            "reads past the end of its buffer view or of the BIN chunk ({blob_len} bytes)"
        )));
    }
    Ok(())
}

/// The product `a b` of two column-major matrices, in `f64`.
fn mat_mul(a: &Mat4, b: &Mat4) -> [[f64; 4]; 4] {
    let mut c = [[0f64; 4]; 4];
    for (col, cc) in c.iter_mut().enumerate() {
        for (row, x) in cc.iter_mut().enumerate() {
            *x = (0..4).map(|k| a[k][row] as f64 * b[col][k] as f64).sum();
        }
    }
    c
}

/// The node tree: each node's parent and, computed on demand, its world
/// transform.
struct NodeTree<'a> {
    nodes: Vec<gltf::Node<'a>>,
    parent: Vec<Option<usize>>,
    world: Vec<Option<Mat4>>,
}

impl<'a> NodeTree<'a> {
    /// The parents of every node of the document.
    fn new(doc: &'a gltf::Document) -> Self {
        let nodes: Vec<gltf::Node> = doc.nodes().collect();
        let mut parent = vec![None; nodes.len()];
        for n in &nodes {
            for c in n.children() {
                parent[c.index()] = Some(n.index());
            }
        }
        let world = vec![None; nodes.len()];
        NodeTree {
            nodes,
            parent,
            world,
        }
    }

    /// The world transform of node `i` (its parents' local transforms
    /// times its own), memoized; a cycle is an error.
    fn world(&mut self, i: usize, depth: usize) -> Result<Mat4> {
        if let Some(w) = self.world[i] {
            return Ok(w);
        }
        if depth > self.nodes.len() {
            return Err(SkinnedGlbError::Skin(format!(
                "the node tree has a cycle through node {i}"
            )));
        }
        let local = self.nodes[i].transform().matrix();
        let w = match self.parent[i] {
            None => local,
            Some(p) => {
                let pw = self.world(p, depth + 1)?;
                mat_mul(&pw, &local).map(|c| c.map(|x| x as f32))
            }
        };
        self.world[i] = Some(w);
        Ok(w)
    }

    /// The nearest proper ancestor of node `n` that is a skin joint, as a
    /// skin index.
    fn joint_ancestor(&self, n: usize, skin_index: &[Option<usize>]) -> Option<usize> {
        let mut a = self.parent[n];
        let mut guard = 0;
        while let Some(q) = a {
            if skin_index[q].is_some() || guard > self.nodes.len() {
                break;
            }
            a = self.parent[q];
            guard += 1;
        }
        a.and_then(|q| skin_index[q])
    }
}

/// The skin's joints in skin order, as read from the node tree.
struct SkinJoints {
    /// Name of each joint (`joint_K` for a node without one).
    names: Vec<String>,
    /// Rest position of each joint (the translation of its world transform).
    positions: Vec<[f64; 3]>,
    /// Parent of each joint as a skin index (none for a root).
    parents: Vec<Option<usize>>,
}

/// Reads the skin's joints: names, rest positions, parents, each checked
/// against its inverse bind matrix (`ibm`, as read from the skin).
fn skin_joints(
    doc: &gltf::Document,
    skin: &gltf::Skin,
    ibm: Option<Vec<Mat4>>,
) -> Result<SkinJoints> {
    let joint_nodes: Vec<usize> = skin.joints().map(|n| n.index()).collect();
    let nj = joint_nodes.len();
    if nj == 0 {
        return Err(SkinnedGlbError::Skin(format!(
            "skin {} has no joint",
            skin.index()
        )));
    }
    let ibm =
        ibm.ok_or_else(|| SkinnedGlbError::Skin("cannot read the inverse bind matrices".into()))?;
    if ibm.len() != nj {
        return Err(SkinnedGlbError::Skin(format!(
            "skin {}: {} inverse bind matrices for {nj} joints",
            skin.index(),
            ibm.len()
        )));
    }
    let mut tree = NodeTree::new(doc);
    let mut skin_index = vec![None; tree.nodes.len()];
    for (k, &n) in joint_nodes.iter().enumerate() {
        skin_index[n] = Some(k);
    }
    let mut joints = SkinJoints {
        names: Vec::with_capacity(nj),
        positions: Vec::with_capacity(nj),
        parents: Vec::with_capacity(nj),
    };
    for (k, &n) in joint_nodes.iter().enumerate() {
        let name = tree.nodes[n]
            .name()
            .map(str::to_string)
            .unwrap_or_else(|| format!("joint_{k}"));
        let w = tree.world(n, 0)?;
        let p = rest_position(&w, &ibm[k]).map_err(|problem| SkinnedGlbError::Joint {
            index: k,
            name: name.clone(),
            problem: problem.into(),
        })?;
        joints.parents.push(tree.joint_ancestor(n, &skin_index));
        joints.positions.push(p);
        joints.names.push(name);
    }
    Ok(joints)
}

/// The rest position of a joint from its world transform `w`, which must
/// be a translation whose inverse is `ibm` (to 1e-4, relative to the
/// position's size for the product).
fn rest_position(w: &Mat4, ibm: &Mat4) -> std::result::Result<[f64; 3], &'static str> {
    for (col, c) in w.iter().enumerate().take(3) {
        for (row, &x) in c.iter().enumerate().take(3) {
            let e = if col == row { 1.0 } else { 0.0 };
            if (x - e).abs() > 1e-4 {
                return Err(
                    "has a rest rotation or scale; only rigs whose joints have none (as reebrig writes them) are read",
                );
            }
        }
    }
    let p = [w[3][0] as f64, w[3][1] as f64, w[3][2] as f64];
    let prod = mat_mul(w, ibm);
    let scale = 1.0 + p.iter().map(|c| c.abs()).fold(0.0, f64::max);
    for (col, c) in prod.iter().enumerate() {
        for (row, &x) in c.iter().enumerate() {
            let e = if col == row { 1.0 } else { 0.0 };
            if (x - e).abs() > 1e-4 * scale {
                return Err(
                    "has an inverse bind matrix that is not the inverse of its rest transform",
                );
            }
        }
    }
    Ok(p)
}

/// The skeleton of the joints ordered parent-first (breadth-first from the
/// single root, children in skin order), and the skeleton joint of each
/// skin joint.
fn parent_first_skeleton(j: &SkinJoints) -> Result<(Skeleton, Vec<JointId>)> {
    let nj = j.parents.len();
    let roots: Vec<usize> = (0..nj).filter(|&k| j.parents[k].is_none()).collect();
    if roots.len() != 1 {
        return Err(SkinnedGlbError::Skin(format!(
            "the skin has {} root joints; exactly one is needed",
            roots.len()
        )));
    }
    let mut order = vec![roots[0]];
    let mut i = 0;
    while i < order.len() {
        let p = order[i];
        order.extend((0..nj).filter(|&c| j.parents[c] == Some(p)));
        i += 1;
    }
    if order.len() != nj {
        return Err(SkinnedGlbError::Skin(
            "the skin's joints do not form one tree".into(),
        ));
    }
    let mut new_of = vec![JointId(0); nj];
    for (new, &old) in order.iter().enumerate() {
        new_of[old] = JointId(new as u32);
    }
    let joints: Vec<Joint> = order
        .iter()
        .map(|&old| {
            Joint::new(
                j.names[old].clone(),
                j.positions[old],
                j.parents[old].map(|p| new_of[p]),
            )
        })
        .collect();
    let skeleton =
        Skeleton::new(joints).map_err(|e| SkinnedGlbError::Skin(format!("skin joints: {e}")))?;
    Ok((skeleton, new_of))
}

/// The primitive's positions and triangles (indices checked; no index
/// accessor means consecutive triples).
fn read_triangles<'a, 's, F>(r: &gltf::mesh::Reader<'a, 's, F>) -> Result<Triangles>
where
    F: Clone + Fn(gltf::Buffer<'a>) -> Option<&'s [u8]>,
{
    let positions: Vec<[f64; 3]> = r
        .read_positions()
        .ok_or_else(|| SkinnedGlbError::Attribute("the mesh has no POSITION".into()))?
        .map(|p| p.map(|c| c as f64))
        .collect();
    let nv = positions.len();
    let flat: Vec<u32> = match r.read_indices() {
        Some(ix) => ix.into_u32().collect(),
        None => (0..nv as u32).collect(),
    };
    if !flat.len().is_multiple_of(3) {
        return Err(SkinnedGlbError::Attribute(format!(
            "{} indices is not a multiple of 3",
            flat.len()
        )));
    }
    if let Some(k) = flat.iter().position(|&i| i as usize >= nv) {
        return Err(SkinnedGlbError::Attribute(format!(
            "index {k} is {} but the mesh has {nv} vertices",
            flat[k]
        )));
    }
    let faces = flat.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
    Ok((positions, faces))
}

/// The weights of `JOINTS_0`/`WEIGHTS_0` for `nv` vertices, skin joints
/// mapped by `skin_joints`; zero weights dropped.
fn read_weights<'a, 's, F>(
    r: &gltf::mesh::Reader<'a, 's, F>,
    nv: usize,
    skin_joints: &[JointId],
) -> Result<SkinWeights>
where
    F: Clone + Fn(gltf::Buffer<'a>) -> Option<&'s [u8]>,
{
    let missing = |what: &str| SkinnedGlbError::Attribute(format!("the mesh has no {what}"));
    let joints: Vec<[u16; 4]> = r
        .read_joints(0)
        .ok_or_else(|| missing("JOINTS_0"))?
        .into_u16()
        .collect();
    let wts: Vec<[f32; 4]> = r
        .read_weights(0)
        .ok_or_else(|| missing("WEIGHTS_0"))?
        .into_f32()
        .collect();
    if joints.len() != nv || wts.len() != nv {
        return Err(SkinnedGlbError::Attribute(format!(
            "{nv} positions but {} JOINTS_0 and {} WEIGHTS_0",
            joints.len(),
            wts.len()
        )));
    }
    let nj = skin_joints.len();
    let mut sparse = Vec::with_capacity(nv);
    for (v, (j, w)) in joints.iter().zip(&wts).enumerate() {
        let mut row = Vec::with_capacity(4);
        for k in 0..4 {
            if w[k] != 0.0 {
                let Some(&joint) = skin_joints.get(j[k] as usize) else {
                    return Err(SkinnedGlbError::Attribute(format!(
                        "vertex {v}: JOINTS_0 uses joint {} but the skin has {nj}",
                        j[k]
                    )));
                };
                row.push((joint, w[k] as f64));
            }
        }
        sparse.push(row);
    }
    SkinWeights::from_sparse(&sparse, nj)
        .map_err(|e| SkinnedGlbError::Attribute(format!("WEIGHTS_0: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::test_rig::{Owned, branching, capsule};
    use crate::export::{ExportOptions, glb::glb_bytes};

    fn glb(o: &Owned) -> Vec<u8> {
        glb_bytes(&o.rig(), &ExportOptions::default()).unwrap()
    }

    /// Writes and reads back: the same mesh, joints and weights (to `f32`).
    fn assert_round_trip(o: &Owned) {
        let back = read_skinned_glb(&glb(o)).unwrap();
        assert_eq!(back.faces, o.faces);
        assert_eq!(back.positions.len(), o.positions.len());
        for (a, b) in back.positions.iter().zip(&o.positions) {
            assert!((0..3).all(|k| (a[k] - b[k]).abs() < 1e-6), "{a:?} {b:?}");
        }
        assert_eq!(back.skeleton.len(), o.skeleton.len());
        for (k, &j) in back.skin_joints.iter().enumerate() {
            let (a, b) = (back.skeleton.joint(j), o.skeleton.joint(JointId(k as u32)));
            assert_eq!(a.name, b.name);
            assert!((0..3).all(|c| (a.position[c] - b.position[c]).abs() < 1e-6));
            let parent = |s: &Skeleton, p: Option<JointId>| p.map(|p| s.joint(p).name.clone());
            assert_eq!(
                parent(&back.skeleton, a.parent),
                parent(&o.skeleton, b.parent)
            );
        }
        for v in 0..o.positions.len() {
            let mut a: Vec<(String, f32)> = back
                .weights
                .influences(v)
                .map(|(j, w)| (back.skeleton.joint(j).name.clone(), w))
                .collect();
            let mut b: Vec<(String, f32)> = o
                .weights
                .influences(v)
                .map(|(j, w)| (o.skeleton.joint(j).name.clone(), w))
                .collect();
            a.sort_by(|x, y| x.0.cmp(&y.0));
            b.sort_by(|x, y| x.0.cmp(&y.0));
            assert_eq!(a.len(), b.len(), "vertex {v}");
            for (x, y) in a.iter().zip(&b) {
                assert!(
                    x.0 == y.0 && (x.1 - y.1).abs() < 1e-6,
                    "vertex {v}: {x:?} {y:?}"
                );
            }
        }
    }

    #[test]
    fn a_chain_and_a_branching_rig_read_back_as_written() {
        assert_round_trip(&capsule());
        assert_round_trip(&branching());
    }

    #[test]
    fn not_a_glb_and_a_truncated_glb_are_refused() {
        assert!(matches!(
            read_skinned_glb(b"{\"asset\":1}"),
            Err(SkinnedGlbError::NotGlb(_))
        ));
        let bytes = glb(&capsule());
        for cut in [bytes.len() / 2, 40, 12] {
            assert!(read_skinned_glb(&bytes[..cut]).is_err(), "cut at {cut}");
        }
    }

    #[test]
    fn a_rest_rotation_is_refused_naming_the_joint() {
        let bytes = glb(&capsule());
        let jlen = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
        let json = std::str::from_utf8(&bytes[20..20 + jlen]).unwrap();
        let edited = json.replace(
            r#""name":"spine","translation""#,
            r#""name":"spine","rotation":[0.0,0.0,0.38268343,0.9238795],"translation""#,
        );
        assert_ne!(edited, json);
        let mut j = edited.into_bytes();
        while !j.len().is_multiple_of(4) {
            j.push(b' ');
        }
        let bin = &bytes[20 + jlen..];
        let mut out = Vec::new();
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&((12 + 8 + j.len() + bin.len()) as u32).to_le_bytes());
        out.extend_from_slice(&(j.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&j);
        out.extend_from_slice(bin);
        let err = read_skinned_glb(&out).unwrap_err();
        assert!(
            matches!(&err, SkinnedGlbError::Joint { name, .. } if name == "spine"),
            "{err}"
        );
        assert!(err.to_string().contains("rest rotation"), "{err}");
    }
}
