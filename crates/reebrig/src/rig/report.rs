//! What the front ends report of a rig: its symmetry in joint indices and
//! the JSON file of `reebrig rig --json` (the CLI's `--json`, the Python
//! package's `write_json`, the studio's rig), and the field and feature
//! points carried back to the mesh as read (the studio draws them).

use super::Rig;
use crate::export::{self, ExportError};
use crate::mesh::{RawMesh, VertexId, vec3};
use crate::spatial::Bvh;
use serde_json::json;

impl Rig {
    /// `{"axis": [joint, ...], "twins": [[a, b], ...], "rotational": [arcs, ...]}`:
    /// the joints on the symmetry axis, the twin pairs (lower index first),
    /// and the size of each rotational symmetry class (in arcs).
    pub fn symmetry_json(&self) -> serde_json::Value {
        let sk = self.skeleton();
        let e = &self.embedded;
        let axis: Vec<u32> = (0..sk.len() as u32)
            .filter(|&j| {
                let (n, a) = (e.joint_node[j as usize], e.joint_arc[j as usize]);
                n.is_some_and(|n| e.symmetry.axis_nodes.contains(&n))
                    || a.is_some_and(|a| e.symmetry.axis_arcs.contains(&a))
            })
            .collect();
        let twins: Vec<[u32; 2]> = sk
            .joints()
            .iter()
            .enumerate()
            .filter_map(|(i, j)| j.twin.filter(|t| t.idx() > i).map(|t| [i as u32, t.0]))
            .collect();
        let rotational: Vec<usize> = e.symmetry.rotational.iter().map(|c| c.arcs.len()).collect();
        json!({ "axis": axis, "twins": twins, "rotational": rotational })
    }

    /// The JSON of `reebrig rig --json` for this rig exported as `export`
    /// (its skeleton and weights): [`export::json::rig_json_string`] with
    /// this rig's symmetry and morphology.
    ///
    /// # Errors
    /// As [`export::json::rig_json_string`].
    pub fn json_string(&self, export: &export::Rig) -> Result<String, ExportError> {
        let morphology =
            serde_json::to_value(&self.morphology).map_err(|e| ExportError::Internal {
                format: "JSON",
                message: e.to_string(),
            })?;
        export::json::rig_json_string(export, &self.symmetry_json(), &morphology)
    }

    /// The harmonic field at each vertex of `raw` (the mesh as read, the
    /// one rigged): the field of [`Rig::mesh`] at the closest point of its
    /// surface, interpolated linearly on that triangle. One value per
    /// vertex of `raw`, in its order.
    pub fn field_as_read(&self, raw: &RawMesh) -> Vec<f64> {
        let mesh = self.mesh();
        let bvh = Bvh::new(mesh.positions(), mesh.faces());
        let values = self.field.values();
        let faces = mesh.faces();
        let mut hint = None;
        raw.positions
            .iter()
            .map(|&p| {
                let Some(c) = bvh.closest_near(p, hint) else {
                    return 0.0;
                };
                hint = Some(c.slot);
                let f = faces[c.face as usize];
                (0..3).map(|k| c.bary[k] * values[f[k] as usize]).sum()
            })
            .collect()
    }

    /// The feature points (the field's sources and the limb tips) as
    /// vertices of `raw`: for each, the vertex of `raw` nearest to it,
    /// sorted, without repeats.
    pub fn features_as_read(&self, raw: &RawMesh) -> Vec<u32> {
        let mesh = self.mesh();
        let mut out: Vec<u32> = self
            .features
            .all()
            .into_iter()
            .filter_map(|v: VertexId| {
                let p = mesh.positions()[v.idx()];
                nearest(&raw.positions, p)
            })
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }
}

/// The index of the point of `points` nearest to `p` (the first of equals).
fn nearest(points: &[[f64; 3]], p: [f64; 3]) -> Option<u32> {
    let d = |q: &[f64; 3]| vec3::dist(*q, p);
    (0..points.len())
        .min_by(|&a, &b| d(&points[a]).total_cmp(&d(&points[b])))
        .map(|i| i as u32)
}
