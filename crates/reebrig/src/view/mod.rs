//! Pictures a user can judge at a glance, as SVG text: the skeleton over
//! the mesh's silhouette in three views ([`skeleton_svg`]) and the Reeb
//! graph of a field with its nodes at the height of their values
//! ([`reeb_graph_svg`]).
//!
//! **Place in the pipeline.** Beside it, not in it: the functions read the
//! results of [`crate::reeb`] and [`crate::skeleton`] (or of
//! [`crate::rig::rig`]) and return a `String`; they never write files (the
//! caller does, e.g. with [`crate::io::atomic_write`]) and never fail.
//!
//! **Conventions.** Coordinates are the mesh's own axes (right-handed, no
//! unit); pixels grow right and down. Output is deterministic: the same
//! input gives the same bytes, numbers printed with fixed decimals, text
//! XML-escaped.
//!
//! **Knobs and costs.**
//!
//! | function | knobs | cost |
//! |---|---|---|
//! | [`skeleton_svg`] | [`PictureOptions`]: silhouette resolution (raise for thin limbs), view size, tip labels | one pass over the triangles per view, O(F + resolution²); a few hundred rectangles whatever the mesh size |
//! | [`reeb_graph_svg`] | the field and mesh names in the title | O(N + A) per layout pass, 40 passes ([`node_columns`]) |

pub mod graph;
pub mod skeleton;

pub use graph::{node_columns, node_kind_name, reeb_graph_svg};
pub use skeleton::{PictureOptions, skeleton_svg};

/// Escapes text for XML content and attribute values (`&`, `<`, `>`, `"`).
pub(crate) fn escape_xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
