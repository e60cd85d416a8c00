//! Export of a rig (mesh + skeleton + skin weights) to the files that
//! animators' tools open: a skinned glTF 2.0 binary ([`glb`]), a BVH
//! hierarchy with a rest frame and an optional test animation ([`bvh`]), the
//! skeleton and weights as JSON ([`json`]), and a PLY coloured by main bone
//! (seed figure 6.1, [`ply`]).
//!
//! Place in the pipeline: the last stage; it takes a [`Rig`] (borrowed
//! positions, faces, [`Skeleton`], [`SkinWeights`]) and never changes it.
//!
//! ## Conventions
//! - **Frame.** glTF is right-handed, +Y up, metres. reebrig does not guess
//!   the frame of the input: by default ([`ExportOptions::default`]) the
//!   mesh's own coordinates are written as they are, i.e. assumed already
//!   Y-up in metres. Give [`ExportOptions::transform`] (for instance
//!   [`Z_UP_TO_Y_UP`]) and/or [`ExportOptions::scale`] (0.01 for
//!   centimetres) to convert; the same map is applied to the vertices and
//!   the joints of every format, so all the files of one rig agree. A map
//!   with a negative determinant (a mirror) also reverses the winding of
//!   every triangle so that the faces stay outward.
//! - **Rest pose.** Joints have no rotation at rest: a joint's local
//!   translation is its position minus its parent's, its inverse bind
//!   matrix is the translation by minus its position.
//! - **Order.** The mesh's vertices and faces are written in their order.
//!   Joint `j` of the skeleton is glTF node `j`, skin joint `j` and JSON
//!   joint `j`; BVH nests joints depth-first, so its k-th joint is
//!   [`bvh::depth_first_order`]`[k]` (the same order when the skeleton's
//!   joints are stored depth-first).
//! - **Determinism.** The same rig and options give the same bytes.
//! - **Atomic writes.** Every `write_*` function writes a temporary file in
//!   the target's directory and renames it over the target
//!   ([`atomic_write`], over [`crate::io::atomic_write`]): on any error no
//!   file is left behind, and an existing target is either fully replaced
//!   or untouched.
//!
//! ## Errors
//! [`ExportError`]: a rig whose parts disagree (naming the vertex, face or
//! joint), a format limit (65536 joints in GLB, 4 GiB), or the file system
//! (naming the path).
//!
//! ```
//! use reebrig::export::{ExportOptions, Rig, glb};
//! use reebrig::skeleton::{Joint, JointId, JointOrigin, Side, Skeleton};
//! let j = |name: &str, y: f64, parent: Option<u32>| Joint {
//!     name: name.into(), position: [0.0, y, 0.0], parent: parent.map(JointId),
//!     origin: JointOrigin::Template, twin: None, side: Side::Center,
//! };
//! let skeleton = Skeleton::new(vec![j("root", -0.5, None), j("tip", 0.5, Some(0))]).unwrap();
//! let (positions, faces) = reebrig::shapes::icosphere(1.0, 1).into_parts();
//! let weights = reebrig::skin::nearest_bone_weights(&positions, &skeleton);
//! let rig = Rig { positions: &positions, faces: &faces, skeleton: &skeleton, weights: &weights };
//! let bytes = glb::glb_bytes(&rig, &ExportOptions::default()).unwrap();
//! assert_eq!(&bytes[..4], b"glTF");
//! // glb::write_glb(path, &rig, &opts) writes the same bytes atomically.
//! ```

pub mod bvh;
pub mod glb;
pub mod json;
pub mod ply;

use crate::skeleton::Skeleton;
use crate::skin::SkinWeights;
use std::path::{Path, PathBuf};

/// The rotation taking a Z-up frame to glTF's Y-up frame (-90 degrees
/// about x): `(x, y, z) -> (x, z, -y)`. Row-major, for
/// [`ExportOptions::transform`].
pub const Z_UP_TO_Y_UP: [[f64; 4]; 4] = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, -1.0, 0.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

/// The rotation taking the axis `up` (`"+x"`, `"-x"`, `"+y"`, `"-y"`,
/// `"+z"` or `"-z"`, as [`crate::morphology::nearest_axis`] names them) to
/// glTF's +Y, a quarter or half turn about x or z: `None` for `"+y"` (and
/// for a name not in the list), [`Z_UP_TO_Y_UP`] for `"+z"`.
pub fn up_to_y(up: &str) -> Option<[[f64; 4]; 4]> {
    // Rows of the 3 x 3 rotation; each maps `up` to (0, 1, 0).
    let r: [[f64; 3]; 3] = match up {
        "+x" => [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
        "-x" => [[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
        "-y" => [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]],
        "+z" => return Some(Z_UP_TO_Y_UP),
        "-z" => [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]],
        _ => return None,
    };
    let mut m = [[0.0; 4]; 4];
    for (i, row) in r.iter().enumerate() {
        m[i][..3].copy_from_slice(row);
    }
    m[3][3] = 1.0;
    Some(m)
}

/// How the rig's coordinates map to the file's frame (see the module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct ExportOptions {
    /// An affine map applied to every vertex and joint position before
    /// writing: row-major 4 x 4, points are columns, `p' = M [p, 1]` (the
    /// last row must be `0 0 0 1`). Default: `None` (identity: the mesh is
    /// assumed already +Y up).
    pub transform: Option<[[f64; 4]; 4]>,
    /// A uniform scale applied after `transform` (0.01 converts centimetres
    /// to metres). Default: 1.0.
    pub scale: f64,
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            transform: None,
            scale: 1.0,
        }
    }
}

/// What is exported: borrowed parts of a rig.
#[derive(Clone, Copy, Debug)]
pub struct Rig<'a> {
    /// Vertex positions, #V by 3 (rest pose, the mesh's coordinates).
    pub positions: &'a [[f64; 3]],
    /// Triangles, #F by 3, indices into `positions`.
    pub faces: &'a [[u32; 3]],
    /// The skeleton, in the same coordinates.
    pub skeleton: &'a Skeleton,
    /// Skin weights, #V rows.
    pub weights: &'a SkinWeights,
}

/// Why a rig could not be exported.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExportError {
    /// The mesh has no vertex or no face (glTF needs both).
    #[error(
        "the mesh has {vertices} vertices and {faces} faces; export needs at least one of each"
    )]
    EmptyMesh {
        /// Vertices.
        vertices: usize,
        /// Faces.
        faces: usize,
    },
    /// The weights do not have one row per vertex.
    #[error("{vertices} vertices but {weights} weight rows: compute the weights on this mesh")]
    WeightsSize {
        /// Vertices.
        vertices: usize,
        /// Weight rows.
        weights: usize,
    },
    /// The weights of a vertex use a joint the skeleton does not have.
    #[error("vertex {vertex} uses joint {joint} but the skeleton has {joints} joints")]
    JointOutOfRange {
        /// The vertex.
        vertex: usize,
        /// The joint.
        joint: u32,
        /// Joints of the skeleton.
        joints: usize,
    },
    /// A face refers to a vertex that does not exist.
    #[error("face {face} uses vertex {vertex} but the mesh has {vertices} vertices")]
    FaceIndex {
        /// The face.
        face: usize,
        /// The vertex index.
        vertex: u32,
        /// Vertices.
        vertices: usize,
    },
    /// A position (after the frame map) is NaN or infinite.
    #[error("vertex {vertex} has a non-finite position after the export transform")]
    NonFinite {
        /// The vertex.
        vertex: usize,
    },
    /// The export transform or scale is unusable.
    #[error("export transform: {reason}")]
    BadTransform {
        /// What is wrong.
        reason: &'static str,
    },
    /// More joints than the format holds.
    #[error("{joints} joints: {format} holds at most {max}")]
    TooManyJoints {
        /// Joints of the skeleton.
        joints: usize,
        /// The format.
        format: &'static str,
        /// Its limit.
        max: usize,
    },
    /// The file would exceed the format's size limit.
    #[error("the {format} file would be {bytes} bytes, over its 4 GiB limit")]
    TooLarge {
        /// The format.
        format: &'static str,
        /// Its size.
        bytes: u64,
    },
    /// Writing the file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The system's error.
        source: std::io::Error,
    },
    /// A serializer failed: a bug, please report it.
    #[error("internal error while encoding {format}: {message} (this is a bug, please report it)")]
    Internal {
        /// The format.
        format: &'static str,
        /// The message.
        message: String,
    },
}

/// A rig mapped into the export frame: positions, faces (winding reversed
/// for a mirroring map) and joint positions.
#[derive(Clone, Debug)]
pub(crate) struct Framed {
    pub positions: Vec<[f64; 3]>,
    pub faces: Vec<[u32; 3]>,
    pub joints: Vec<[f64; 3]>,
}

impl ExportOptions {
    /// Maps a point into the export frame.
    pub fn apply(&self, p: [f64; 3]) -> [f64; 3] {
        let q = match &self.transform {
            None => p,
            Some(m) => {
                let r = |i: usize| m[i][0] * p[0] + m[i][1] * p[1] + m[i][2] * p[2] + m[i][3];
                [r(0), r(1), r(2)]
            }
        };
        if self.scale == 1.0 {
            q
        } else {
            [q[0] * self.scale, q[1] * self.scale, q[2] * self.scale]
        }
    }

    /// Checks the map; returns whether it mirrors (negative determinant).
    fn check(&self) -> Result<bool, ExportError> {
        if !(self.scale.is_finite() && self.scale > 0.0) {
            return Err(ExportError::BadTransform {
                reason: "scale must be finite and positive",
            });
        }
        let Some(m) = &self.transform else {
            return Ok(false);
        };
        if m.iter().flatten().any(|x| !x.is_finite()) {
            return Err(ExportError::BadTransform {
                reason: "an entry is not finite",
            });
        }
        if m[3] != [0.0, 0.0, 0.0, 1.0] {
            return Err(ExportError::BadTransform {
                reason: "the last row must be 0 0 0 1 (affine map)",
            });
        }
        let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        if det == 0.0 || !det.is_finite() {
            return Err(ExportError::BadTransform {
                reason: "the linear part is singular",
            });
        }
        Ok(det < 0.0)
    }
}

impl Rig<'_> {
    /// Checks that the parts agree: at least one vertex and face, face
    /// indices in range, one weight row per vertex, weight joints in the
    /// skeleton.
    ///
    /// # Errors
    /// The first [`ExportError`] found, naming the element.
    pub fn check(&self) -> Result<(), ExportError> {
        let nv = self.positions.len();
        if nv == 0 || self.faces.is_empty() {
            return Err(ExportError::EmptyMesh {
                vertices: nv,
                faces: self.faces.len(),
            });
        }
        if self.weights.len() != nv {
            return Err(ExportError::WeightsSize {
                vertices: nv,
                weights: self.weights.len(),
            });
        }
        for (f, t) in self.faces.iter().enumerate() {
            if let Some(&v) = t.iter().find(|&&v| v as usize >= nv) {
                return Err(ExportError::FaceIndex {
                    face: f,
                    vertex: v,
                    vertices: nv,
                });
            }
        }
        let nj = self.skeleton.len();
        for (v, row) in self.weights.indices().iter().enumerate() {
            if let Some(&j) = row.iter().find(|&&j| j as usize >= nj) {
                return Err(ExportError::JointOutOfRange {
                    vertex: v,
                    joint: j,
                    joints: nj,
                });
            }
        }
        Ok(())
    }

    /// Checks the rig and maps it into the export frame.
    pub(crate) fn framed(&self, opts: &ExportOptions) -> Result<Framed, ExportError> {
        self.check()?;
        let mirror = opts.check()?;
        let positions: Vec<[f64; 3]> = self.positions.iter().map(|&p| opts.apply(p)).collect();
        if let Some(v) = positions
            .iter()
            .position(|p| !p.iter().all(|c| c.is_finite()))
        {
            return Err(ExportError::NonFinite { vertex: v });
        }
        let faces = if mirror {
            self.faces.iter().map(|&[a, b, c]| [a, c, b]).collect()
        } else {
            self.faces.to_vec()
        };
        let joints = self
            .skeleton
            .joints()
            .iter()
            .map(|j| opts.apply(j.position))
            .collect();
        Ok(Framed {
            positions,
            faces,
            joints,
        })
    }
}

/// Writes `bytes` to `path` atomically with [`crate::io::atomic_write`]:
/// a temporary file in the same directory, flushed to disk, then renamed
/// over `path`. On error the temporary file is removed and `path` is
/// untouched.
///
/// # Errors
/// [`ExportError::Io`] naming `path` (for instance when its directory does
/// not exist).
pub fn atomic_write(path: &Path, bytes: &[u8]) -> Result<(), ExportError> {
    use std::io::Write;
    crate::io::atomic_write(path, |w| w.write_all(bytes)).map_err(|e| match e {
        crate::io::WriteError::Io { path, source } => ExportError::Io { path, source },
        other => ExportError::Internal {
            format: "file",
            message: other.to_string(),
        },
    })
}

#[cfg(test)]
pub(crate) mod test_rig {
    //! A procedural rig for the export tests: an icosphere stretched into a
    //! capsule along +y with a 3-joint chain and nearest-bone weights.
    use crate::skeleton::{Joint, JointId, Skeleton};
    use crate::skin::{SkinWeights, nearest_bone_weights};

    pub struct Owned {
        pub positions: Vec<[f64; 3]>,
        pub faces: Vec<[u32; 3]>,
        pub skeleton: Skeleton,
        pub weights: SkinWeights,
    }

    impl Owned {
        /// The rig of a mesh and skeleton with nearest-bone weights.
        pub fn with_nearest_weights(
            positions: Vec<[f64; 3]>,
            faces: Vec<[u32; 3]>,
            skeleton: Skeleton,
        ) -> Owned {
            let weights = nearest_bone_weights(&positions, &skeleton);
            Owned {
                positions,
                faces,
                skeleton,
                weights,
            }
        }

        pub fn rig(&self) -> super::Rig<'_> {
            super::Rig {
                positions: &self.positions,
                faces: &self.faces,
                skeleton: &self.skeleton,
                weights: &self.weights,
            }
        }
    }

    pub fn joint(name: &str, p: [f64; 3], parent: Option<u32>) -> Joint {
        Joint::new(name, p, parent.map(JointId))
    }

    /// A capsule of radius 0.3 from y = -0.3 to y = 2.3, joints at y = 0, 1, 2.
    pub fn capsule() -> Owned {
        let (p, faces) = crate::shapes::icosphere(0.3, 3).into_parts();
        let positions: Vec<[f64; 3]> = p
            .iter()
            .map(|q| {
                let y = if q[1] > 0.0 { q[1] + 2.0 } else { q[1] };
                [q[0], y, q[2]]
            })
            .collect();
        let skeleton = Skeleton::new(vec![
            joint("hips", [0.0, 0.0, 0.0], None),
            joint("spine", [0.0, 1.0, 0.0], Some(0)),
            joint("head", [0.0, 2.0, 0.0], Some(1)),
        ])
        .unwrap();
        Owned::with_nearest_weights(positions, faces, skeleton)
    }

    /// The procedural creatures (quadruped, biped, hand, octopus) at a low
    /// resolution, with their true skeletons and nearest-bone weights.
    pub fn creatures() -> Vec<Owned> {
        use crate::shapes::{CreatureParams, biped, hand, octopus, quadruped};
        let p = CreatureParams {
            resolution: 32,
            ..CreatureParams::default()
        };
        [quadruped(&p), biped(&p), hand(&p), octopus(5, &p)]
            .into_iter()
            .map(|c| {
                let t = &c.skeleton;
                let joints = (0..t.len())
                    .map(|i| joint(&t.names[i], t.joints[i], t.parents[i].map(|p| p as u32)))
                    .collect();
                let skeleton = Skeleton::new(joints).unwrap();
                let (positions, faces) = c.mesh.into_parts();
                Owned::with_nearest_weights(positions, faces, skeleton)
            })
            .collect()
    }

    /// A small branching skeleton (a Y) for the format tests.
    pub fn branching() -> Owned {
        let mut o = capsule();
        o.skeleton = Skeleton::new(vec![
            joint("root", [0.1, 0.0, 0.0], None),
            joint("spine", [0.0, 1.0, 0.0], Some(0)),
            joint("arm_l", [0.5, 1.5, 0.1], Some(1)),
            joint("hand_l", [0.9, 1.9, 0.1], Some(2)),
            joint("arm_r", [-0.5, 1.5, 0.1], Some(1)),
            joint("head", [0.0, 2.2, 0.0], Some(1)),
        ])
        .unwrap();
        o.weights = nearest_bone_weights(&o.positions, &o.skeleton);
        o
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_to_a_missing_directory_fails_and_creates_nothing() {
        let base = std::env::temp_dir().join(format!("reebrig-export-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&base);
        let target = base.join("missing").join("rig.glb");
        let err = atomic_write(&target, b"abc").unwrap_err();
        assert!(matches!(err, ExportError::Io { ref path, .. } if path == &target));
        assert!(!base.exists());
        // And a working write replaces the file, leaving no temporary.
        std::fs::create_dir_all(&base).unwrap();
        let t = base.join("x.bin");
        std::fs::write(&t, b"old").unwrap();
        atomic_write(&t, b"new").unwrap();
        assert_eq!(std::fs::read(&t).unwrap(), b"new");
        let names: Vec<_> = std::fs::read_dir(&base)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
        // A failing write (the target is a directory) leaves no temporary.
        let d = base.join("dir");
        std::fs::create_dir(&d).unwrap();
        assert!(atomic_write(&d, b"x").is_err());
        let names: Vec<_> = std::fs::read_dir(&base)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
        std::fs::remove_dir_all(&base).unwrap();
    }

    #[test]
    fn rig_check_names_the_culprit() {
        let o = test_rig::capsule();
        let mut faces = o.faces.clone();
        faces[7][1] = 99999;
        let bad = Rig {
            faces: &faces,
            ..o.rig()
        };
        assert!(matches!(
            bad.check(),
            Err(ExportError::FaceIndex {
                face: 7,
                vertex: 99999,
                ..
            })
        ));
        let short = &o.positions[..10];
        let bad = Rig {
            positions: short,
            ..o.rig()
        };
        assert!(matches!(bad.check(), Err(ExportError::WeightsSize { .. })));
        let opts = ExportOptions {
            scale: 0.0,
            ..Default::default()
        };
        assert!(matches!(
            o.rig().framed(&opts),
            Err(ExportError::BadTransform { .. })
        ));
    }

    #[test]
    fn mirror_transform_reverses_winding_and_z_up_maps_axes() {
        let o = test_rig::capsule();
        let mirror = ExportOptions {
            transform: Some([
                [-1.0, 0.0, 0.0, 0.0],
                [0.0, 1.0, 0.0, 0.0],
                [0.0, 0.0, 1.0, 0.0],
                [0.0, 0.0, 0.0, 1.0],
            ]),
            scale: 2.0,
        };
        let f = o.rig().framed(&mirror).unwrap();
        assert_eq!(f.faces[3], [o.faces[3][0], o.faces[3][2], o.faces[3][1]]);
        assert_eq!(f.joints[2], [-0.0, 4.0, 0.0]);
        let z = ExportOptions {
            transform: Some(Z_UP_TO_Y_UP),
            scale: 1.0,
        };
        assert_eq!(z.apply([1.0, 2.0, 3.0]), [1.0, 3.0, -2.0]);
        assert_eq!(o.rig().framed(&z).unwrap().faces, o.faces);
    }

    #[test]
    fn up_to_y_turns_each_axis_to_plus_y_by_a_rotation() {
        let axes = [
            ("+x", [1.0, 0.0, 0.0]),
            ("-x", [-1.0, 0.0, 0.0]),
            ("+y", [0.0, 1.0, 0.0]),
            ("-y", [0.0, -1.0, 0.0]),
            ("+z", [0.0, 0.0, 1.0]),
            ("-z", [0.0, 0.0, -1.0]),
        ];
        for (name, u) in axes {
            let Some(m) = up_to_y(name) else {
                assert_eq!(name, "+y");
                continue;
            };
            let apply = |p: [f64; 3]| -> [f64; 3] {
                std::array::from_fn(|i| (0..3).map(|k| m[i][k] * p[k]).sum::<f64>() + m[i][3])
            };
            assert_eq!(apply(u), [0.0, 1.0, 0.0], "{name}");
            // A rotation: orthonormal rows, determinant +1, no translation.
            let r = |i: usize| [m[i][0], m[i][1], m[i][2]];
            for i in 0..3 {
                for k in 0..3 {
                    let dot: f64 = (0..3).map(|c| r(i)[c] * r(k)[c]).sum();
                    assert_eq!(dot, if i == k { 1.0 } else { 0.0 }, "{name}");
                }
            }
            let det = crate::mesh::vec3::dot(r(0), crate::mesh::vec3::cross(r(1), r(2)));
            assert_eq!(det, 1.0, "{name}");
            assert_eq!(m[3], [0.0, 0.0, 0.0, 1.0]);
        }
        assert_eq!(up_to_y("+z"), Some(Z_UP_TO_Y_UP));
        assert_eq!(up_to_y("up"), None);
    }
}
