//! `reebrig._reebrig`, the native module of the Python package `reebrig`:
//! the library's crate-root API ([`reebrig::read_mesh`], [`reebrig::rig()`],
//! the exports, [`reebrig::eval::evaluate`]) with numpy arrays in and out.
//!
//! Every computation (reading, rigging, writing, evaluating) runs without
//! the GIL ([`detached`]), so other Python threads run meanwhile and two
//! threads rig two meshes at once. Options are the CLI's, by name and text
//! value ([`reebrig::rig::named`]); the Python layer (`reebrig/__init__.py`)
//! turns keyword arguments into those pairs. Bad input raises
//! `reebrig.ReebrigError` (a `ValueError`) with the library's message, a
//! missing file `FileNotFoundError`, an unknown option `TypeError`.

// The library's errors are returned as they are and turned into Python
// exceptions at once: boxing them would only add an allocation.
#![allow(clippy::result_large_err)]

mod convert;
mod rig_obj;

use convert::{
    ReebrigError, SkeletonArg, bad_input, lib_error, mesh_from_arrays, read_error, rows_f64,
    skeleton_error,
};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use reebrig::Mesh;
use reebrig::io::rignet::SkeletonRig;
use reebrig::rig::named::{NamedOptions, OPTIONS, OptionError};
use rig_obj::PyRig;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Computations running without the GIL now, and the most at once.
static RUNNING: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

/// Runs `f` with the GIL released, counted in [`RUNNING`] and [`PEAK`].
pub fn detached<T: Send, E: Send>(
    py: Python<'_>,
    f: impl FnOnce() -> Result<T, E> + Send,
) -> Result<T, E> {
    py.detach(|| {
        let now = RUNNING.fetch_add(1, Ordering::SeqCst) + 1;
        PEAK.fetch_max(now, Ordering::SeqCst);
        let out = f();
        RUNNING.fetch_sub(1, Ordering::SeqCst);
        out
    })
}

/// The options from (name, value) pairs; an unknown name is a `TypeError`
/// as Python raises for an unexpected keyword argument.
fn options(pairs: &[(String, String)]) -> PyResult<NamedOptions> {
    NamedOptions::from_pairs(pairs.iter().map(|(k, v)| (k.as_str(), v.as_str()))).map_err(|e| {
        match e {
            OptionError::Unknown { name } => PyTypeError::new_err(format!(
                "unexpected keyword argument '{name}'; the options are: {}",
                OPTIONS
                    .iter()
                    .map(|o| o.name.replace('-', "_"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )),
            other => bad_input(other),
        }
    })
}

/// Rigs a mesh without the GIL and keeps what `Rig` needs. `progress`, when
/// given, is called with each stage's name as the stage starts (holding the
/// GIL for the call alone); its first exception is raised once the
/// pipeline is done, and it is not called again after one.
fn rig_mesh(
    py: Python<'_>,
    mesh: Mesh,
    o: NamedOptions,
    progress: Option<Py<PyAny>>,
) -> PyResult<PyRig> {
    let mut raised: Option<PyErr> = None;
    let out = detached(py, || {
        let mut report = |s: reebrig::Stage| {
            if let (Some(f), None) = (&progress, &raised) {
                raised = Python::attach(|py| f.call1(py, (s.name(),)).err());
            }
        };
        let r = reebrig::rig(&mesh, &o.rig, &mut report)?;
        let export = o.export_for(&r.morphology);
        PyRig::new(mesh, r, export)
    })
    .map_err(lib_error);
    match raised {
        Some(e) => Err(e),
        None => out,
    }
}

/// A mesh as numpy arrays: V (n, 3) float64, F (m, 3) int64.
type MeshArrays<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<i64>>);

/// Reads a mesh file (OBJ, OFF, PLY, STL, glTF, GLB): `(V, F)`, V float64
/// (n, 3) and F int64 (m, 3), in the file's own vertex order.
#[pyfunction]
fn read_mesh<'py>(py: Python<'py>, path: PathBuf) -> PyResult<MeshArrays<'py>> {
    let m = detached(py, || reebrig::read_mesh(&path)).map_err(read_error)?;
    let nf = m.faces.len();
    let faces: Vec<i64> = m
        .faces
        .into_flattened()
        .into_iter()
        .map(i64::from)
        .collect();
    let f = PyArray1::from_vec(py, faces).reshape([nf, 3])?;
    Ok((rows_f64(py, m.positions), f))
}

/// Rigs the mesh (V float64 (n, 3), F int64 (m, 3)) with the options as
/// (name, text value) pairs; `progress` as in [`rig_mesh`].
#[pyfunction]
#[pyo3(signature = (vertices, faces, options, progress = None))]
fn rig(
    py: Python<'_>,
    vertices: PyReadonlyArray2<'_, f64>,
    faces: PyReadonlyArray2<'_, i64>,
    options: Vec<(String, String)>,
    progress: Option<Py<PyAny>>,
) -> PyResult<PyRig> {
    let o = self::options(&options)?;
    let mesh = mesh_from_arrays(&vertices, &faces)?;
    rig_mesh(py, mesh, o, progress)
}

/// Reads and rigs a mesh file with the options as (name, text value) pairs;
/// `progress` as in [`rig_mesh`].
#[pyfunction]
#[pyo3(signature = (path, options, progress = None))]
fn rig_file(
    py: Python<'_>,
    path: PathBuf,
    options: Vec<(String, String)>,
    progress: Option<Py<PyAny>>,
) -> PyResult<PyRig> {
    let o = self::options(&options)?;
    let mesh = detached(py, || reebrig::read_mesh(&path)).map_err(read_error)?;
    rig_mesh(py, mesh, o, progress)
}

/// A rig to compare: a `Rig`, or what [`SkeletonArg`] takes.
enum RigIn {
    Ready(SkeletonRig),
    Arg(SkeletonArg),
}

impl RigIn {
    fn extract(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<RigIn> {
        if let Ok(r) = obj.extract::<PyRef<'_, PyRig>>() {
            return r
                .skeleton_rig()
                .map(RigIn::Ready)
                .map_err(|e| bad_input(format!("{what}: {e}")));
        }
        SkeletonArg::extract(obj, what).map(RigIn::Arg)
    }

    fn load(self, vertices: Option<usize>) -> PyResult<SkeletonRig> {
        match self {
            RigIn::Ready(s) => Ok(s),
            RigIn::Arg(a) => a.load(vertices).map_err(skeleton_error),
        }
    }
}

/// RigNet's measures between two rigs (the CLI's `reebrig eval PRED REF
/// --mesh MESH --json`): each a `Rig`, a rig file's path or a tuple
/// `(positions, parents, names)`; `mesh` a path or `(V, F)`.
#[pyfunction]
#[pyo3(signature = (pred, reference, mesh = None))]
fn eval<'py>(
    py: Python<'py>,
    pred: &Bound<'py, PyAny>,
    reference: &Bound<'py, PyAny>,
    mesh: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let pred = RigIn::extract(pred, "pred")?;
    let reference = RigIn::extract(reference, "ref")?;
    let mesh: Option<Mesh> = match mesh {
        None => None,
        Some(m) if m.is_none() => None,
        Some(m) => Some(match m.extract::<PathBuf>() {
            Ok(p) => detached(py, || reebrig::read_mesh(&p)).map_err(read_error)?,
            Err(_) => {
                let (v, f) = m
                    .extract::<(PyReadonlyArray2<'_, f64>, PyReadonlyArray2<'_, i64>)>()
                    .map_err(|_| {
                        PyTypeError::new_err("mesh: give a mesh file's path or a tuple (V, F)")
                    })?;
                mesh_from_arrays(&v, &f)?
            }
        }),
    };
    let vertices = mesh.as_ref().map(|m| m.positions.len());
    let pred = pred.load(vertices)?;
    let reference = reference.load(vertices)?;
    let m = detached(py, || {
        reebrig::eval::evaluate(&pred, &reference, mesh.as_ref())
    })
    .map_err(bad_input)?;
    let v = serde_json::to_value(&m).map_err(bad_input)?;
    convert::json_to_py(py, &v)
}

/// Skin weights of the mesh (V float64 (n, 3), F int64 (m, 3)) for a given
/// skeleton (the CLI's `reebrig skin`, [`reebrig::skin::bind::bind`]): a rig
/// file's path or a tuple `(positions, parents, names)`; `(n, j)` float32,
/// columns in the skeleton's joint order, each row summing to 1.
#[pyfunction]
#[pyo3(signature = (vertices, faces, skeleton, max_influences = 4, tip_weights = false))]
fn skin<'py>(
    py: Python<'py>,
    vertices: PyReadonlyArray2<'py, f64>,
    faces: PyReadonlyArray2<'py, i64>,
    skeleton: &Bound<'py, PyAny>,
    max_influences: usize,
    tip_weights: bool,
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    if !(1..=4).contains(&max_influences) {
        return Err(bad_input(format!(
            "max_influences: {max_influences}: use 1 to 4 (glTF's JOINTS_0 holds four)"
        )));
    }
    let skeleton = SkeletonArg::extract(skeleton, "skeleton")?;
    let mesh = mesh_from_arrays(&vertices, &faces)?;
    let rig = detached(py, || skeleton.load(None)).map_err(skeleton_error)?;
    let opts = reebrig::skin::bind::SkinOptions {
        max_influences,
        tip_weights,
        ..Default::default()
    };
    let b = detached(py, || {
        reebrig::skin::bind::bind(&mesh.positions, &mesh.faces, &rig, &opts)
    })
    .map_err(bad_input)?;
    let j = rig.len();
    let mut dense = vec![0f32; b.weights.len() * j];
    for (v, row) in b.weights.iter().enumerate() {
        for &(k, w) in row {
            dense[v * j + k as usize] = w as f32;
        }
    }
    PyArray1::from_vec(py, dense).reshape([b.weights.len(), j])
}

/// `(running, peak)`: computations running without the GIL now, and the
/// most at once since the last reset (`reset=True` sets it to `running`).
#[pyfunction]
#[pyo3(signature = (reset = false))]
fn concurrency(reset: bool) -> (usize, usize) {
    let now = RUNNING.load(Ordering::SeqCst);
    let peak = if reset {
        PEAK.swap(now, Ordering::SeqCst)
    } else {
        PEAK.load(Ordering::SeqCst)
    };
    (now, peak)
}

/// The native module.
#[pymodule]
fn _reebrig(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ReebrigError", py.get_type::<ReebrigError>())?;
    m.add_class::<PyRig>()?;
    m.add_function(wrap_pyfunction!(read_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(rig, m)?)?;
    m.add_function(wrap_pyfunction!(rig_file, m)?)?;
    m.add_function(wrap_pyfunction!(eval, m)?)?;
    m.add_function(wrap_pyfunction!(skin, m)?)?;
    m.add_function(wrap_pyfunction!(concurrency, m)?)?;
    let table: Vec<(String, Option<&str>, &str)> = OPTIONS
        .iter()
        .map(|o| (o.name.replace('-', "_"), o.default, o.help))
        .collect();
    m.add("OPTIONS", table)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
