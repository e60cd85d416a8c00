//! `reebrig info MESH [--json]`.

use crate::Failure;
use std::path::PathBuf;

/// Arguments of `reebrig info`.
#[derive(clap::Args)]
pub struct Args {
    /// The mesh file (OBJ, OFF, PLY, STL, glTF, GLB). Without it: the
    /// built-in demo creature.
    pub mesh: Option<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs `reebrig info`.
pub fn run(args: Args) -> Result<(), Failure> {
    let m = match &args.mesh {
        Some(p) => reebrig::io::read_mesh(p).map_err(Failure::input)?,
        None => {
            let s = reebrig::shapes::icosphere(1.0, 2);
            let (p, f) = s.into_parts();
            reebrig::mesh::RawMesh {
                positions: p,
                faces: f,
                non_triangle_faces: 0,
            }
        }
    };
    println!("vertices {} faces {}", m.positions.len(), m.faces.len());
    Ok(())
}
