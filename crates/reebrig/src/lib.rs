//! # reebrig: automatic rigging from harmonic Reeb graphs
//!
//! reebrig turns a triangle mesh of a character into an animation rig: a
//! skeleton placed inside the shape, skin weights, and files that animation
//! tools open. It follows the harmonic-skeleton method (a harmonic function
//! with its extrema at the tips of the limbs, its Reeb graph as the topology
//! of the skeleton) and goes beyond it on real, dirty assets.
//!
//! ## In one call
//! Read a mesh with [`read_mesh`] (OBJ, OFF, PLY, STL, glTF/GLB), rig it with
//! [`rig()`], write a skinned GLB with [`write_glb`]; every failure is an
//! [`Error`]. To change a late stage's options and run again without
//! solving the field again, keep a [`Rigger`].
//!
//! ```
//! use reebrig::{Mesh, RigOptions, Weights, rig, write_glb};
//!
//! fn main() -> reebrig::Result<()> {
//!     // A mesh as read (here built, not read: `reebrig::read_mesh(path)?`).
//!     let (positions, faces) = reebrig::shapes::icosphere(1.0, 3).into_parts();
//!     let mesh = Mesh { positions, faces, non_triangle_faces: 0 };
//!     let r = rig(&mesh, &RigOptions::default(), &mut |_stage| {})?;
//!     // The checked four influences per vertex the file formats store.
//!     let weights = Weights::from_sparse(&r.weights, r.skeleton().len())?;
//!     let out = std::env::temp_dir().join(format!("reebrig-doc-{}.glb", std::process::id()));
//!     let export = reebrig::export::Rig {
//!         positions: &mesh.positions,
//!         faces: &mesh.faces,
//!         skeleton: r.skeleton(),
//!         weights: &weights,
//!     };
//!     write_glb(&out, &export, &Default::default())?;
//!     assert!(std::fs::metadata(&out).map_or(0, |m| m.len()) > 0);
//!     let _ = std::fs::remove_file(&out);
//!     Ok(())
//! }
//! ```
//!
//! ## The pipeline, one module per stage
//! Each stage uses only the ones before it:
//!
//! | module | computes |
//! |---|---|
//! | [`io`] | a [`Mesh`] ([`mesh::RawMesh`], a triangle soup) from OBJ, OFF, PLY, STL, glTF/GLB; skeletons from RigNet text, TGF, our JSON, a skinned GLB |
//! | [`mesh`] | conditioning (weld, clean, orient), topology report, the validated [`mesh::ManifoldMesh`] |
//! | [`field`] | scalar functions on the vertices and their total order ([`field::ScalarField`]) |
//! | [`reeb`] | the augmented Reeb graph of a field |
//! | [`simplify`] | alpha filtering and beta contraction of the contour graph (seed chapter 3) |
//! | [`embed`] | the skeleton in R^3: symmetry (seed 4.2), joints at contour centres |
//! | [`morphology`] | bipeds and quadrupeds: the head, the class, the template skeleton, semantic names (seed chapter 5) |
//! | [`skeleton`] | the skeleton type: joints, parents, twins, sides |
//! | [`skin`] | skin weights: rigid from the sweep (seed 6.1), smooth across joints; the checked 4-influence [`skin::SkinWeights`] |
//! | [`proxy`] | a closed manifold volumetric proxy of any soup (fast winding number, surface nets), the path policy, weight transfer |
//! | [`pose`] | posing: joint rotations, linear blend and dual quaternion skinning |
//! | [`export`] | skinned GLB, BVH, JSON and coloured PLY files, written atomically |
//! | [`eval`] | RigNet's measures between two rigs (chamfer distances, bones inside, skin precision/recall/L1) |
//! | [`view`] | SVG pictures: the skeleton over the silhouette in three views, the Reeb graph of a field |
//! | [`rig`](mod@rig) | the whole pipeline: options of every stage, [`rig()`] in one call, the [`Rigger`] that keeps each stage's result |
//! | [`shapes`] | procedural test shapes (spheres, tori, genus-g surfaces, creatures) |
//!
//! Conventions: `f64` inside; per-vertex data is a `Vec<T>` whose length is
//! the vertex count; indices that cross module boundaries are the newtypes of
//! [`mesh`] ([`mesh::VertexId`], [`mesh::FaceId`]).
#![warn(missing_docs)]

pub mod embed;
pub mod eval;
pub mod export;
pub mod field;
pub mod io;
pub mod mesh;
pub mod morphology;
pub mod pose;
pub mod proxy;
pub mod reeb;
pub mod rig;
pub mod shapes;
pub mod simplify;
pub mod skeleton;
pub mod skin;
pub(crate) mod spatial;
pub(crate) mod union_find;
pub mod view;

pub use export::glb::write_glb;
pub use io::read_mesh;
/// A triangle mesh as read from a file: positions and faces, no
/// conditioning yet (any soup: open, non-manifold, several components).
/// The pipeline's input; [`Rig::weights`] has one row per vertex of it.
pub use mesh::RawMesh as Mesh;
pub use rig::{Rig, RigOptions, Rigger, Stage, rig};
pub use skeleton::{Joint, Skeleton};
/// Skin weights checked for export: at most four influences per vertex,
/// each row summing to 1 ([`skin::SkinWeights`]).
pub use skin::SkinWeights as Weights;

/// Why a call of the crate failed: reading a mesh, rigging it, checking
/// its weights or exporting it. Each variant wraps the error of that step,
/// which names the culprit and says how to fix it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A mesh file could not be read ([`read_mesh`]).
    #[error(transparent)]
    Read(#[from] io::ReadError),
    /// The pipeline failed ([`rig()`], [`Rigger`]).
    #[error(transparent)]
    Rig(#[from] rig::RigError),
    /// Weights are not valid for export ([`Weights::from_sparse`]).
    #[error(transparent)]
    Weights(#[from] skin::SkinError),
    /// A file could not be written ([`write_glb`] and the other exports).
    #[error(transparent)]
    Export(#[from] export::ExportError),
}

/// The crate's result: `Result<T>` fails with an [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
