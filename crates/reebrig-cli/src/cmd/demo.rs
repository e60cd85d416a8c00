//! The built-in demo character used when no mesh is given.

use reebrig::mesh::RawMesh;

/// The demo creature as a raw mesh.
pub fn demo_raw() -> RawMesh {
    let (p, f) = reebrig::shapes::icosphere(1.0, 3).into_parts();
    RawMesh {
        positions: p,
        faces: f,
        non_triangle_faces: 0,
    }
}
