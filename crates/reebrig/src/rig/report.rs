//! The rig's symmetry in joint indices, as the JSON files of the front
//! ends (the CLI's `--json`, the Python package's `write_json`) write it
//! under `"symmetry"`.

use super::Rig;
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
}
