//! `reebrig.Rig`: what `rig()` returns, the arrays and the files.

use crate::convert::{bad_input, json_to_py, lib_error, matrix, rows_f64};
use crate::detached;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use reebrig::export::{ExportOptions, Rig as ExportRig, bvh, json};
use reebrig::io::rignet::{SkeletonRig, write_rig_text};
use reebrig::rig::Stage;
use reebrig::skeleton::JointId;
use reebrig::{Mesh, Skeleton, Weights};
use std::path::PathBuf;

/// A rigged mesh: the skeleton, the skin weights of every vertex as given,
/// the morphology found, the time of each stage; writes the GLB, JSON, BVH
/// and RigNet text files the CLI writes.
///
/// Coordinates are the mesh's own (as given); the files written apply the
/// `up` and `scale` options (except `write_rig_txt`, in the mesh's own
/// coordinates, as RigNet's files are).
#[pyclass(name = "Rig", module = "reebrig", frozen)]
pub struct PyRig {
    /// The mesh as given (the GLB's vertices and faces).
    mesh: Mesh,
    skeleton: Skeleton,
    /// The pipeline's weights per vertex, every influence.
    sparse: Vec<Vec<(JointId, f64)>>,
    /// The four largest influences per vertex, as the files store them.
    weights: Weights,
    morphology: serde_json::Value,
    symmetry: serde_json::Value,
    timings: Vec<(Stage, f64)>,
    warnings: Vec<String>,
    path: (String, String),
    export: ExportOptions,
}

impl PyRig {
    /// Keeps what the Python object needs of a library rig (the field, the
    /// graphs and the conditioned mesh are dropped).
    pub fn new(
        mesh: Mesh,
        r: reebrig::Rig,
        export: ExportOptions,
    ) -> Result<PyRig, reebrig::Error> {
        let weights = Weights::from_sparse(&r.weights, r.skeleton().len())?;
        let symmetry = r.symmetry_json();
        let morphology = serde_json::to_value(&r.morphology).unwrap_or(serde_json::Value::Null);
        let path = (r.path.kind.name().to_string(), r.path.reason.clone());
        Ok(PyRig {
            mesh,
            skeleton: r.embedded.skeleton,
            sparse: r.weights,
            weights,
            morphology,
            symmetry,
            timings: r.timings,
            warnings: r.warnings,
            path,
            export,
        })
    }

    fn export_rig(&self) -> ExportRig<'_> {
        ExportRig {
            positions: &self.mesh.positions,
            faces: &self.mesh.faces,
            skeleton: &self.skeleton,
            weights: &self.weights,
        }
    }

    /// The skeleton and the weights in RigNet's terms (for `eval`).
    pub fn skeleton_rig(&self) -> Result<SkeletonRig, String> {
        SkeletonRig::from_skeleton(&self.skeleton, Some(&self.sparse)).map_err(|e| e.to_string())
    }

    /// The vertex count of the mesh as given.
    pub fn vertex_count(&self) -> usize {
        self.mesh.positions.len()
    }

    /// The JSON text `write_json` writes: as `reebrig rig --json`, in the
    /// mesh's own coordinates and units whatever `up` and `scale` say.
    fn json_text(&self) -> Result<String, reebrig::Error> {
        Ok(json::rig_json_string(
            &self.export_rig(),
            &self.symmetry,
            &self.morphology,
        )?)
    }
}

#[pymethods]
impl PyRig {
    /// Joint names (j), unique; joint 0 is the root.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.skeleton
            .joints()
            .iter()
            .map(|j| j.name.clone())
            .collect()
    }

    /// Joint positions, (j, 3) float64, in the mesh's coordinates.
    #[getter]
    fn joint_positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows_f64(
            py,
            self.skeleton.joints().iter().map(|j| j.position).collect(),
        )
    }

    /// The parent of each joint, (j,) int64, -1 at the root.
    #[getter]
    fn parents<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let p: Vec<i64> = self
            .skeleton
            .joints()
            .iter()
            .map(|j| j.parent.map_or(-1, |p| i64::from(p.0)))
            .collect();
        PyArray1::from_vec(py, p)
    }

    /// Skin weights, (n, j) float32, one row per vertex as given, each
    /// summing to 1: the four largest influences the files store
    /// (`weight_indices`, `weight_values`) spread over the joints.
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let (n, j) = (self.weights.len(), self.skeleton.len());
        let dense = py.detach(|| {
            let mut dense = vec![0f32; n * j];
            for (v, (idx, w)) in self
                .weights
                .indices()
                .iter()
                .zip(self.weights.weights())
                .enumerate()
            {
                for (&i, &x) in idx.iter().zip(w) {
                    dense[v * j + i as usize] += x;
                }
            }
            dense
        });
        matrix(py, dense, n, j)
    }

    /// Joint indices of the four influences per vertex, (n, 4) int64 (glTF's
    /// JOINTS_0; an unused slot has index 0 and weight 0).
    #[getter]
    fn weight_indices<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        let flat: Vec<i64> = self
            .weights
            .indices()
            .iter()
            .flat_map(|r| r.map(i64::from))
            .collect();
        matrix(py, flat, self.weights.len(), 4)
    }

    /// The four influences' weights per vertex, (n, 4) float32 (glTF's
    /// WEIGHTS_0), each row summing to 1.
    #[getter]
    fn weight_values<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let flat: Vec<f32> = self.weights.weights().iter().flatten().copied().collect();
        matrix(py, flat, self.weights.len(), 4)
    }

    /// The morphology: `class`, `template`, `head` (where, how, confidence),
    /// the dot products and the Reveret parameters, as in the CLI's JSON.
    #[getter]
    fn morphology<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.morphology)
    }

    /// Seconds per stage (`condition`, `proxy`, `features`, `field`, `reeb`,
    /// `simplify`, `embed`, `morphology`, `skin`), in order.
    #[getter]
    fn timings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (s, t) in &self.timings {
            d.set_item(s.name(), t)?;
        }
        Ok(d)
    }

    /// Things worth knowing about the rig (none is an error).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// The path taken, `"direct"` or `"proxy"`, and why.
    #[getter]
    fn path(&self) -> (String, String) {
        self.path.clone()
    }

    /// Writes the skinned glTF binary (the CLI's `-o rig.glb`).
    fn write_glb(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        detached(py, || {
            reebrig::write_glb(&path, &self.export_rig(), &self.export).map_err(Into::into)
        })
        .map_err(lib_error)
    }

    /// Writes the skeleton and weights as JSON (the CLI's `--json`, the same
    /// bytes).
    fn write_json(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        detached(py, || {
            let text = self.json_text()?;
            reebrig::export::atomic_write(&path, text.as_bytes()).map_err(Into::into)
        })
        .map_err(lib_error)
    }

    /// Writes the skeleton as BVH (the CLI's `--bvh`; `animation`: its
    /// `--bvh-animation`, a test animation bending every joint).
    #[pyo3(signature = (path, animation = false))]
    fn write_bvh(&self, py: Python<'_>, path: PathBuf, animation: bool) -> PyResult<()> {
        let bo = bvh::BvhOptions {
            test_animation: animation,
            ..bvh::BvhOptions::default()
        };
        detached(py, || {
            bvh::write_bvh(&path, &self.export_rig(), &self.export, &bo).map_err(Into::into)
        })
        .map_err(lib_error)
    }

    /// Writes the rig in RigNet's text format (the CLI's `--rig-txt`): in
    /// the mesh's own coordinates, one skin line per vertex as given.
    fn write_rig_txt(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        detached(py, || {
            let text = self.skeleton_rig()?;
            write_rig_text(&path, &text).map_err(|e| e.to_string())
        })
        .map_err(bad_input)
    }

    /// The rig as the JSON `write_json` writes, parsed (`joints`,
    /// `symmetry`, `morphology`, `weights`), with `timings`, `warnings` and
    /// `path` added.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let mut v: serde_json::Value = detached(py, || {
            let text = self.json_text()?;
            serde_json::from_str(&text).map_err(|e| {
                reebrig::Error::Export(reebrig::export::ExportError::Internal {
                    format: "JSON",
                    message: e.to_string(),
                })
            })
        })
        .map_err(lib_error)?;
        let timings: serde_json::Map<String, serde_json::Value> = self
            .timings
            .iter()
            .map(|(s, t)| (s.name().to_string(), serde_json::json!(t)))
            .collect();
        v["timings"] = timings.into();
        v["warnings"] = serde_json::json!(self.warnings);
        v["path"] = serde_json::json!({"kind": self.path.0, "reason": self.path.1});
        json_to_py(py, &v)
    }

    fn __repr__(&self) -> String {
        let class = self.morphology["class"].as_str().unwrap_or("?");
        format!(
            "<reebrig.Rig: {} vertices, {} joints, {class}>",
            self.vertex_count(),
            self.skeleton.len()
        )
    }
}
