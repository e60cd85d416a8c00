//! # reebrig: automatic rigging from harmonic Reeb graphs
//!
//! reebrig turns a triangle mesh of a character into an animation rig: a
//! skeleton placed inside the shape, skin weights, and files that animation
//! tools open. It follows the harmonic-skeleton method (a harmonic function
//! with its extrema at the tips of the limbs, its Reeb graph as the topology
//! of the skeleton) and goes beyond it on real, dirty assets.
//!
//! ## The pipeline, one module per stage
//! Each stage uses only the ones before it:
//!
//! | module | computes |
//! |---|---|
//! | [`io`] | a [`mesh::RawMesh`] (triangle soup) from OBJ, OFF, PLY, STL, glTF/GLB |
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
//! | [`view`] | SVG pictures: the skeleton over the silhouette in three views, the Reeb graph of a field |
//! | [`rig`] | the whole pipeline in one call, options of every stage |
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
pub mod picture;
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
