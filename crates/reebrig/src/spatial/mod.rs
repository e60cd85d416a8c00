//! Spatial queries over triangle soups, shared by every stage that asks
//! "where is the surface?": the volumetric proxy (winding numbers, closest
//! points), the rig driver (inside tests for the joints), the weight
//! transfer back to the mesh as read, and the symmetry code.
//!
//! | item | what it answers |
//! |---|---|
//! | `Bvh` | a bounding-volume hierarchy over a soup's triangles: fast generalized winding number, closest point, box overlap |
//! | `triangle_meets_box` | the exact triangle / axis-aligned box overlap test |
//! | `CrossingGrid` | the winding number of a closed surface by signed ray crossings (one grid cell per query) |

mod bvh;
mod crossings;

pub(crate) use bvh::{Bvh, triangle_meets_box};
pub(crate) use crossings::CrossingGrid;
