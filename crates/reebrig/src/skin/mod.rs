//! Skin weights: which joints move each vertex, and how much.

pub mod sweep;
