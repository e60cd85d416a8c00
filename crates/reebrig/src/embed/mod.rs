//! Embedding of the simplified contour graph in R^3 (seed chapter 4):
//! symmetry of the graph ([`symmetry`]), then joint placement through the
//! contour query, axis merging and subdivision.

pub mod place;
pub mod symmetry;

pub use place::{
    EmbedError, EmbedInput, EmbedOptions, Embedded, RootChoice, Subdivide, embed_skeleton,
    pull_skeleton_inside,
};
