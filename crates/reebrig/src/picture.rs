//! The skeleton picture under its earlier path: [`crate::view`] holds the
//! pictures; this module re-exports the skeleton view for callers that
//! still name `reebrig::picture`.

pub use crate::view::skeleton::{PictureOptions, skeleton_svg};
