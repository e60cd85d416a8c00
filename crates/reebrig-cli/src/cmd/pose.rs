//! `reebrig pose RIG.glb --rotate JOINT=AXIS,DEGREES ... [--dqs] -o posed.obj`:
//! reads a skinned GLB back (the skin's joints, inverse bind matrices,
//! `JOINTS_0`/`WEIGHTS_0` and the mesh), rotates joints and writes the
//! deformed mesh as OBJ (atomically), so that a user or a test can see a
//! bend.
//!
//! The GLB must have joints without rest rotation or scale and inverse
//! bind matrices equal to the inverse of the joints' world rest transforms,
//! which is what `reebrig` writes; other rigs are refused with a message
//! naming the joint. Rotations are about the joint's rest position, their
//! axis in the file's frame; several `--rotate` on one joint compose in
//! order.

use crate::Failure;
use anyhow::{anyhow, bail};
use reebrig::pose::{Pose, deform_dqs, deform_lbs};
use reebrig::skeleton::{Joint, JointId, Skeleton};
use reebrig::skin::SkinWeights;
use std::path::{Path, PathBuf};

/// Arguments of `reebrig pose`.
#[derive(clap::Args)]
pub struct Args {
    /// The skinned GLB (as written by `reebrig`).
    pub rig: PathBuf,
    /// A rotation: JOINT=AXIS,DEGREES where JOINT is a joint name or skin
    /// joint index and AXIS is x, y, z or a vector a,b,c
    /// (e.g. `spine=z,45` or `2=1,0,1,-30`). Repeatable.
    #[arg(long = "rotate", value_name = "JOINT=AXIS,DEGREES")]
    pub rotate: Vec<String>,
    /// Dual quaternion skinning instead of linear blend skinning.
    #[arg(long)]
    pub dqs: bool,
    /// The posed mesh (OBJ).
    #[arg(short = 'o', long)]
    pub output: PathBuf,
}

/// A rig read back from a GLB.
pub struct GlbRig {
    /// Vertex positions, #V by 3.
    pub positions: Vec<[f64; 3]>,
    /// Triangles, #F by 3.
    pub faces: Vec<[u32; 3]>,
    /// The skeleton (joints in skin order when it is parent-first).
    pub skeleton: Skeleton,
    /// The weights, joint indices into `skeleton`.
    pub weights: SkinWeights,
}

fn check_accessor(acc: &gltf::Accessor, blob_len: usize, what: &str) -> anyhow::Result<()> {
    let view = acc.view().ok_or_else(|| {
        anyhow!(
            "{what}: accessor {} has no buffer view (sparse accessors are not read)",
            acc.index()
        )
    })?;
    if !matches!(view.buffer().source(), gltf::buffer::Source::Bin) {
        bail!(
            "{what}: accessor {} refers to an external buffer; only the GLB's BIN chunk is read",
            acc.index()
        );
    }
    if acc.sparse().is_some() {
        bail!(
            "{what}: accessor {} is sparse, which is not read",
            acc.index()
        );
    }
    let elem = acc.size();
    let stride = view.stride().unwrap_or(elem);
    let need = if acc.count() == 0 {
        0
    } else {
        acc.offset() + stride * (acc.count() - 1) + elem
    };
    if view.offset() + view.length() > blob_len || need > view.length() {
        bail!(
            "{what}: accessor {} reads past the end of its buffer view or of the BIN chunk ({} bytes)",
            acc.index(),
            blob_len
        );
    }
    Ok(())
}

fn mat_mul(a: &[[f32; 4]; 4], b: &[[f32; 4]; 4]) -> [[f64; 4]; 4] {
    // Column-major: m[col][row].
    let mut c = [[0f64; 4]; 4];
    for (col, cc) in c.iter_mut().enumerate() {
        for (row, x) in cc.iter_mut().enumerate() {
            *x = (0..4).map(|k| a[k][row] as f64 * b[col][k] as f64).sum();
        }
    }
    c
}

/// Reads a skinned GLB (see the module doc for what is accepted).
///
/// # Errors
/// A message naming the file element at fault.
pub fn read_glb_rig(bytes: &[u8]) -> anyhow::Result<GlbRig> {
    let g = gltf::Gltf::from_slice(bytes).map_err(|e| anyhow!("not a valid GLB: {e}"))?;
    let blob: &[u8] = g
        .blob
        .as_deref()
        .ok_or_else(|| anyhow!("the GLB has no BIN chunk"))?;
    let doc = &g.document;
    let node = doc
        .nodes()
        .find(|n| n.mesh().is_some() && n.skin().is_some())
        .ok_or_else(|| anyhow!("no node has both a mesh and a skin: not a skinned GLB"))?;
    let (mesh, skin) = (node.mesh().unwrap(), node.skin().unwrap());
    let mut prims = mesh.primitives();
    let prim = prims
        .next()
        .ok_or_else(|| anyhow!("mesh {} has no primitive", mesh.index()))?;
    if prims.next().is_some() {
        bail!(
            "mesh {} has several primitives; reebrig pose reads one",
            mesh.index()
        );
    }
    if prim.mode() != gltf::mesh::Mode::Triangles {
        bail!(
            "mesh {}: primitive mode {:?}, expected triangles",
            mesh.index(),
            prim.mode()
        );
    }
    for (sem, acc) in prim.attributes() {
        check_accessor(&acc, blob.len(), &format!("attribute {sem:?}"))?;
    }
    if let Some(acc) = prim.indices() {
        check_accessor(&acc, blob.len(), "indices")?;
    }
    let ibm_acc = skin
        .inverse_bind_matrices()
        .ok_or_else(|| anyhow!("skin {} has no inverseBindMatrices", skin.index()))?;
    check_accessor(&ibm_acc, blob.len(), "inverseBindMatrices")?;
    let get = |b: gltf::Buffer| matches!(b.source(), gltf::buffer::Source::Bin).then_some(blob);

    // Node tree: parents and world matrices.
    let nodes: Vec<gltf::Node> = doc.nodes().collect();
    let mut parent = vec![None; nodes.len()];
    for n in &nodes {
        for c in n.children() {
            parent[c.index()] = Some(n.index());
        }
    }
    let mut world: Vec<Option<[[f32; 4]; 4]>> = vec![None; nodes.len()];
    fn world_of(
        i: usize,
        nodes: &[gltf::Node],
        parent: &[Option<usize>],
        world: &mut [Option<[[f32; 4]; 4]>],
        depth: usize,
    ) -> anyhow::Result<[[f32; 4]; 4]> {
        if let Some(w) = world[i] {
            return Ok(w);
        }
        if depth > nodes.len() {
            bail!("the node tree has a cycle through node {i}");
        }
        let local = nodes[i].transform().matrix();
        let w = match parent[i] {
            None => local,
            Some(p) => {
                let pw = world_of(p, nodes, parent, world, depth + 1)?;
                mat_mul(&pw, &local).map(|c| c.map(|x| x as f32))
            }
        };
        world[i] = Some(w);
        Ok(w)
    }

    let joint_nodes: Vec<usize> = skin.joints().map(|n| n.index()).collect();
    let nj = joint_nodes.len();
    if nj == 0 {
        bail!("skin {} has no joint", skin.index());
    }
    let ibm: Vec<[[f32; 4]; 4]> = skin
        .reader(get)
        .read_inverse_bind_matrices()
        .ok_or_else(|| anyhow!("cannot read the inverse bind matrices"))?
        .collect();
    if ibm.len() != nj {
        bail!(
            "skin {}: {} inverse bind matrices for {nj} joints",
            skin.index(),
            ibm.len()
        );
    }
    let mut skin_index = vec![None; nodes.len()];
    for (k, &n) in joint_nodes.iter().enumerate() {
        skin_index[n] = Some(k);
    }
    // Joint parent = nearest ancestor that is a joint.
    let mut jparent: Vec<Option<usize>> = Vec::with_capacity(nj);
    let mut pos: Vec<[f64; 3]> = Vec::with_capacity(nj);
    let mut names: Vec<String> = Vec::with_capacity(nj);
    for (k, &n) in joint_nodes.iter().enumerate() {
        let name = nodes[n]
            .name()
            .map(str::to_string)
            .unwrap_or_else(|| format!("joint_{k}"));
        let w = world_of(n, &nodes, &parent, &mut world, 0)?;
        for (col, c) in w.iter().enumerate().take(3) {
            for (row, &x) in c.iter().enumerate().take(3) {
                let e = if col == row { 1.0 } else { 0.0 };
                if (x - e).abs() > 1e-4 {
                    bail!(
                        "joint {k} ({name}) has a rest rotation or scale; reebrig pose reads rigs whose joints have none (as reebrig writes them)"
                    );
                }
            }
        }
        let p = [w[3][0] as f64, w[3][1] as f64, w[3][2] as f64];
        let prod = mat_mul(&w, &ibm[k]);
        let scale = 1.0 + p.iter().map(|c| c.abs()).fold(0.0, f64::max);
        for (col, c) in prod.iter().enumerate() {
            for (row, &x) in c.iter().enumerate() {
                let e = if col == row { 1.0 } else { 0.0 };
                if (x - e).abs() > 1e-4 * scale {
                    bail!(
                        "joint {k} ({name}): its inverse bind matrix is not the inverse of its rest transform"
                    );
                }
            }
        }
        let mut a = parent[n];
        let mut guard = 0;
        while let Some(q) = a {
            if skin_index[q].is_some() || guard > nodes.len() {
                break;
            }
            a = parent[q];
            guard += 1;
        }
        jparent.push(a.and_then(|q| skin_index[q]));
        pos.push(p);
        names.push(name);
    }
    // Order parent-first (breadth-first from the single root), keep a map.
    let roots: Vec<usize> = (0..nj).filter(|&k| jparent[k].is_none()).collect();
    if roots.len() != 1 {
        bail!(
            "the skin has {} root joints; reebrig pose needs exactly one",
            roots.len()
        );
    }
    let mut order = vec![roots[0]];
    let mut i = 0;
    while i < order.len() {
        let j = order[i];
        order.extend((0..nj).filter(|&c| jparent[c] == Some(j)));
        i += 1;
    }
    if order.len() != nj {
        bail!("the skin's joints do not form one tree");
    }
    let mut new_of = vec![0u32; nj];
    for (new, &old) in order.iter().enumerate() {
        new_of[old] = new as u32;
    }
    let joints: Vec<Joint> = order
        .iter()
        .map(|&old| {
            Joint::new(
                names[old].clone(),
                pos[old],
                jparent[old].map(|p| JointId(new_of[p])),
            )
        })
        .collect();
    let skeleton = Skeleton::new(joints).map_err(|e| anyhow!("skin joints: {e}"))?;

    let r = prim.reader(get);
    let positions: Vec<[f64; 3]> = r
        .read_positions()
        .ok_or_else(|| anyhow!("the mesh has no POSITION"))?
        .map(|p| p.map(|c| c as f64))
        .collect();
    let nv = positions.len();
    let flat: Vec<u32> = match r.read_indices() {
        Some(ix) => ix.into_u32().collect(),
        None => (0..nv as u32).collect(),
    };
    if !flat.len().is_multiple_of(3) {
        bail!("{} indices is not a multiple of 3", flat.len());
    }
    if let Some(k) = flat.iter().position(|&i| i as usize >= nv) {
        bail!("index {k} is {} but the mesh has {nv} vertices", flat[k]);
    }
    let faces: Vec<[u32; 3]> = flat.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
    let joints: Vec<[u16; 4]> = r
        .read_joints(0)
        .ok_or_else(|| anyhow!("the mesh has no JOINTS_0"))?
        .into_u16()
        .collect();
    let wts: Vec<[f32; 4]> = r
        .read_weights(0)
        .ok_or_else(|| anyhow!("the mesh has no WEIGHTS_0"))?
        .into_f32()
        .collect();
    if joints.len() != nv || wts.len() != nv {
        bail!(
            "{nv} positions but {} JOINTS_0 and {} WEIGHTS_0",
            joints.len(),
            wts.len()
        );
    }
    let mut sparse = Vec::with_capacity(nv);
    for (v, (j, w)) in joints.iter().zip(&wts).enumerate() {
        let mut row = Vec::with_capacity(4);
        for k in 0..4 {
            if w[k] != 0.0 {
                if j[k] as usize >= nj {
                    bail!(
                        "vertex {v}: JOINTS_0 uses joint {} but the skin has {nj}",
                        j[k]
                    );
                }
                row.push((JointId(new_of[j[k] as usize]), w[k] as f64));
            }
        }
        sparse.push(row);
    }
    let weights = SkinWeights::from_sparse(&sparse, nj).map_err(|e| anyhow!("WEIGHTS_0: {e}"))?;
    Ok(GlbRig {
        positions,
        faces,
        skeleton,
        weights,
    })
}

/// Parses `JOINT=AXIS,DEGREES` into (joint, axis, degrees).
pub fn parse_rotation(
    spec: &str,
    skeleton: &Skeleton,
    skin_order: &[String],
) -> anyhow::Result<(JointId, [f64; 3], f64)> {
    let (joint, rest) = spec
        .rsplit_once('=')
        .ok_or_else(|| anyhow!("--rotate {spec:?}: expected JOINT=AXIS,DEGREES"))?;
    let j = match skeleton.find(joint) {
        Some(j) => j,
        None => match joint.parse::<usize>() {
            Ok(k) if k < skin_order.len() => skeleton
                .find(&skin_order[k])
                .ok_or_else(|| anyhow!("--rotate {spec:?}: joint {k} not found"))?,
            _ => {
                let known: Vec<&str> = skeleton
                    .joints()
                    .iter()
                    .take(12)
                    .map(|j| j.name.as_str())
                    .collect();
                bail!(
                    "--rotate {spec:?}: no joint named {joint:?} (and not an index below {}); joints: {}{}",
                    skeleton.len(),
                    known.join(", "),
                    if skeleton.len() > 12 { ", ..." } else { "" }
                );
            }
        },
    };
    let parts: Vec<&str> = rest.split(',').map(str::trim).collect();
    let num = |s: &str| {
        s.parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| anyhow!("--rotate {spec:?}: {s:?} is not a number"))
    };
    let (axis, deg) = match parts.as_slice() {
        [a, d] => {
            let axis = match a.to_ascii_lowercase().as_str() {
                "x" => [1.0, 0.0, 0.0],
                "y" => [0.0, 1.0, 0.0],
                "z" => [0.0, 0.0, 1.0],
                _ => bail!("--rotate {spec:?}: axis {a:?} is not x, y, z or a,b,c"),
            };
            (axis, num(d)?)
        }
        [a, b, c, d] => {
            let axis = [num(a)?, num(b)?, num(c)?];
            if axis == [0.0; 3] {
                bail!("--rotate {spec:?}: the axis is zero");
            }
            (axis, num(d)?)
        }
        _ => bail!("--rotate {spec:?}: expected JOINT=AXIS,DEGREES with AXIS x, y, z or a,b,c"),
    };
    Ok((j, axis, deg))
}

fn read_file(path: &Path) -> Result<Vec<u8>, Failure> {
    std::fs::read(path).map_err(|e| Failure::input(anyhow!("{}: {e}", path.display())))
}

/// Runs `reebrig pose`.
pub fn run(args: Args) -> Result<(), Failure> {
    let bytes = read_file(&args.rig)?;
    let rig = read_glb_rig(&bytes)
        .map_err(|e| Failure::input(e.context(args.rig.display().to_string())))?;
    // Skin order names, for joint indices on the command line.
    let g = gltf::Gltf::from_slice(&bytes).map_err(Failure::input)?;
    let skin_order: Vec<String> = g
        .document
        .nodes()
        .find(|n| n.mesh().is_some() && n.skin().is_some())
        .and_then(|n| n.skin())
        .map(|s| {
            s.joints()
                .enumerate()
                .map(|(k, n)| {
                    n.name()
                        .map(str::to_string)
                        .unwrap_or_else(|| format!("joint_{k}"))
                })
                .collect()
        })
        .unwrap_or_default();
    let mut pose = Pose::rest(rig.skeleton.len());
    for spec in &args.rotate {
        let (j, axis, deg) =
            parse_rotation(spec, &rig.skeleton, &skin_order).map_err(Failure::input)?;
        pose.rotate(j, axis, deg).map_err(Failure::input)?;
    }
    let out = if args.dqs {
        deform_dqs(&rig.positions, &rig.weights, &rig.skeleton, &pose)
    } else {
        deform_lbs(&rig.positions, &rig.weights, &rig.skeleton, &pose)
    }
    .map_err(Failure::internal)?;
    reebrig::io::write_obj(&args.output, &out, &rig.faces).map_err(Failure::output)?;
    Ok(())
}
