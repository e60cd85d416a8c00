//! Procedural shapes for tests, doctests, benchmarks and the demo: shapes
//! whose topology (and, for the creatures, whose true skeleton) is known,
//! so that every later stage can be tested without files.
//!
//! | function | surface | topology |
//! |---|---|---|
//! | [`icosphere`] | subdivided icosahedron on a sphere | closed, genus 0 |
//! | [`torus`] | torus of revolution around z | closed, genus 1 |
//! | [`genus_surface`] | `g` tori fused in a row along x ("pretzel") | closed, genus `g` |
//! | [`sphere_with_holes`] | icosphere with `k` caps cut off | `k` boundary loops, chi = 2 - k |
//! | [`open_cylinder`] | tube around z, both ends open | 2 boundary loops, chi = 0 |
//! | [`disk`] | flat disk in z = 0 | 1 boundary loop, chi = 1 |
//! | [`plane_grid`] | unit square grid in z = 0 | 1 boundary loop, chi = 1 |
//! | [`mobius_strip`] | half-twisted band, a [`crate::mesh::RawMesh`] soup | non-orientable, 1 boundary loop, chi = 0 |
//! | [`quadruped`], [`biped`], [`hand`], [`octopus`], [`demo`] | capsule [`Creature`]s with a [`TrueSkeleton`] | closed, genus 0 |
//! | [`subdivide`] | any triangle list split 1-to-4 (large meshes) | that of its input |
//! | [`capsule_rig`] | icosphere stretched along +y with a 3-joint chain | closed, genus 0 |
//! | [`append_copy`] | a scaled, moved copy of a mesh added to a soup | parts that overlap or not |
//!
//! Every surface above but [`mobius_strip`] comes as a consistently oriented [`crate::mesh::ManifoldMesh`] (closed
//! ones outward, open ones as documented) with one connected component, and
//! is deterministic: the same arguments give the same vertices and faces.
//! Nothing here fails or panics on odd arguments: counts and parameters are
//! clamped to the documented ranges.
//!
//! Cost (debug build, CPU time per call, measured on a loaded 2-core
//! machine): quadruped, biped, hand and 8-arm octopus 35 to 55 ms at the
//! default resolution 64 (4300 to 6700 vertices); [`demo`] (17k vertices)
//! about 140 ms; `genus_surface(5, 0)` about 50 ms.
//!
//! Method for the implicit shapes ([`genus_surface`] and the creatures):
//! a smooth union (quadratic smooth minimum, Inigo Quilez) of exact
//! signed distances of tapered capsules, balls, tori and rounded boxes,
//! sampled on a grid of cubic cells (`resolution` cells along the longest
//! side of the bounding box) and meshed by naive surface nets (written
//! here, checked against the `fast-surface-nets` crate in the tests: that
//! crate's generic entry point would compile unoptimized in the debug
//! builds the tests run in). Before meshing, the grid is made
//! *well-composed* (no 2x2 square or 2x2x2 cube whose inside samples
//! touch only along a diagonal), which is exactly what makes the surface
//! nets output a 2-manifold; a mesher failure after that is a bug. Three
//! rounds of tangential relaxation then round the triangles (smallest
//! angle about 23 degrees, 6 to 9 % obtuse triangles, no slivers) while
//! every vertex stays within half a cell of the implicit surface.
//!
//! Frame of the creatures (glTF convention): +Y up, the creature faces +X,
//! its right side is +Z; mirror-symmetric creatures are exactly symmetric
//! about the plane z = 0 (the implicit function is evaluated at
//! `(x, y, |z|)` on a grid symmetric about z = 0). Units: the quadruped's
//! body is about 1 long, the biped about 1.2 tall, before
//! [`CreatureParams::scale`].

mod basic;
mod creature;
mod genus;
mod implicit;
mod open;
mod subdivide;
#[cfg(test)]
pub(crate) mod testutil;

pub use basic::{append_copy, capsule_rig, icosphere, torus};
pub use creature::{
    Creature, CreatureKind, CreatureParams, TrueSkeleton, biped, creature, demo, hand, octopus,
    quadruped,
};
pub use genus::genus_surface;
pub(crate) use implicit::{Grid, mesh_grid};
pub use open::{disk, mobius_strip, open_cylinder, plane_grid, sphere_with_holes};
pub use subdivide::subdivide;
