//! Embedding of the simplified contour graph in R^3 (seed chapter 4): from
//! a simplified contour graph and a contour-centroid query to a
//! [`Skeleton`](crate::skeleton::Skeleton).
//!
//! Place in the pipeline: after [`simplify`](crate::simplify), before
//! [`morphology`](crate::morphology) and [`skin`](crate::skin).
//!
//! The geometry enters through one query, the centroid of the contour of an
//! original arc at a level ([`EmbedInput::centroid`]), so this stage can be
//! tested on synthetic graphs and reused with any contour source.
//!
//! ## Steps ([`embed_skeleton`]), one module each
//! - [`symmetry`] (seed 4.2, Algorithm 2): axis, twins and rotational
//!   classes of the graph, walked with its arcs in geometric order
//!   (`order`: the two sides of a hole, beyond the seed, are taken by
//!   geometry, not by the mesh's vertex order, so the same shape meshed
//!   twice forks and cuts alike).
//! - `joints` (seed 4.1): an extremum at the centroid of its arc's contour
//!   at `f(v) +- sigma * |f(v) - f(u)|`, into the arc; a saddle at the
//!   isobarycentre of a joint `N_i` on each incident arc at
//!   `f(v) +- epsilon * |f(v) - f(u)|`.
//! - `axis` (seed 4.2): for a saddle on the symmetry axis, the saddle and
//!   the `N_i` of the axis arcs merge into the axis `N_i` whose contour has
//!   the lower value (into the only one at the end of the axis).
//! - `subdivide` (seed 4.3): extra joints at evenly spaced levels along an
//!   arc, each at its contour centroid: by a weight threshold gamma, to a
//!   target number of joints, on named arcs, or automatically where the
//!   curve of contour centroids bends most (figure 4.13, by
//!   Douglas-Peucker), then bisecting until every bone lies inside the
//!   mesh. Twin arcs get the same joints.
//! - `tree`: breadth-first from the root joint (default: the joint of the
//!   symmetry axis nearest the centre of mass), which also breaks the loops
//!   of genus > 0 graphs (the arc that closes a loop loses its last bone).
//!   Joints of other mesh components are left out and counted.
//! - `inside` (beyond the seed): a joint the inside test rejects moves
//!   along one of its bones (at most 90 % of the way) to just inside; a tip
//!   first tries the nearest inside point on small rings around itself (a
//!   thin curved limb leaves the straight bone at once).
//!
//! ## Knobs ([`EmbedOptions`])
//! | option | default | effect |
//! |---|---|---|
//! | `sigma` | 0.05 | extremum joints further inside their limb when raised |
//! | `epsilon` | 0.02 | saddle neighbours further from the saddle when raised |
//! | `subdivide` | none | more joints along the limbs |
//! | `merge_axis` | true | fewer, more meaningful joints on the axis |
//! | `pull_inside` | true | joints outside the mesh move inside along a bone |
//!
//! Errors: [`EmbedError`] when the graph is empty or the source node was
//! simplified away.

mod axis;
mod inside;
mod joints;
mod order;
pub mod place;
mod subdivide;
pub mod symmetry;
#[cfg(test)]
pub(crate) mod testutil;
mod tree;

pub use inside::pull_skeleton_inside;
pub use place::{
    EmbedError, EmbedInput, EmbedOptions, Embedded, RootChoice, Subdivide, embed_skeleton,
};
