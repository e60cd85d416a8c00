//! Between Python and the library: numpy arrays to and from meshes, JSON
//! values to Python objects, skeleton arguments, and the library's errors
//! as Python exceptions.

use numpy::ndarray::Array2;
use numpy::{PyArray2, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyFileNotFoundError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use reebrig::Mesh;
use reebrig::io::rignet::{SkeletonFileError, SkeletonRig};
use std::path::PathBuf;

pyo3::create_exception!(
    reebrig,
    ReebrigError,
    pyo3::exceptions::PyValueError,
    "Bad input for reebrig (a mesh that cannot be read or rigged, a bad option value, a bad skeleton): the library's message says what and where."
);

/// A `ReebrigError` with the message of `e`.
pub fn bad_input(e: impl std::fmt::Display) -> PyErr {
    ReebrigError::new_err(e.to_string())
}

/// An error of the file system: `FileNotFoundError` when the file is
/// missing, else `ReebrigError`, with the library's message.
fn io_error(e: &dyn std::fmt::Display, source: &std::io::Error) -> PyErr {
    if source.kind() == std::io::ErrorKind::NotFound {
        PyFileNotFoundError::new_err(e.to_string())
    } else {
        bad_input(e)
    }
}

/// A mesh file's error as a Python exception.
pub fn read_error(e: reebrig::io::ReadError) -> PyErr {
    match &e {
        reebrig::io::ReadError::Io { source, .. } => io_error(&e, source),
        _ => bad_input(&e),
    }
}

/// A skeleton file's error as a Python exception.
pub fn skeleton_error(e: SkeletonFileError) -> PyErr {
    match &e {
        SkeletonFileError::Io { cause, .. } => io_error(&e, cause),
        _ => bad_input(&e),
    }
}

/// A library error (read, rig, weights, export) as a Python exception.
pub fn lib_error(e: reebrig::Error) -> PyErr {
    match e {
        reebrig::Error::Read(r) => read_error(r),
        other => bad_input(other),
    }
}

/// The mesh of a vertex array (n, 3) float64 and a face array (m, 3)
/// int64, checked: shapes, face indices in range (the library checks the
/// coordinates).
pub fn mesh_from_arrays(
    vertices: &PyReadonlyArray2<'_, f64>,
    faces: &PyReadonlyArray2<'_, i64>,
) -> PyResult<Mesh> {
    let check_shape = |what: &str, shape: &[usize]| {
        if shape.len() == 2 && shape[1] == 3 {
            Ok(())
        } else {
            Err(bad_input(format!(
                "{what} must be an (n, 3) array, got shape {shape:?}"
            )))
        }
    };
    check_shape("vertices", vertices.shape())?;
    check_shape("faces", faces.shape())?;
    let v = vertices.as_array();
    let positions: Vec<[f64; 3]> = v.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect();
    let n = positions.len();
    let f = faces.as_array();
    let mut tris = Vec::with_capacity(f.nrows());
    for (i, r) in f.rows().into_iter().enumerate() {
        let mut t = [0u32; 3];
        for (slot, &x) in t.iter_mut().zip(r.iter()) {
            if x < 0 || x as u64 >= n as u64 {
                return Err(bad_input(format!(
                    "face {i} refers to vertex {x}, but the mesh has only {n} vertices"
                )));
            }
            *slot = x as u32;
        }
        tris.push(t);
    }
    Ok(Mesh {
        positions,
        faces: tris,
        non_triangle_faces: 0,
    })
}

/// Rows of three numbers as an (n, 3) numpy array, without a copy.
pub fn rows_f64<'py>(py: Python<'py>, rows: Vec<[f64; 3]>) -> Bound<'py, PyArray2<f64>> {
    let n = rows.len();
    let flat = rows.into_flattened();
    // The shape matches the length by construction.
    Array2::from_shape_vec((n, 3), flat)
        .map(|a| PyArray2::from_owned_array(py, a))
        .unwrap_or_else(|_| PyArray2::zeros(py, [0, 3], false))
}

/// An (n, k) array from a flat row-major vector.
pub fn matrix<'py, T: numpy::Element>(
    py: Python<'py>,
    flat: Vec<T>,
    n: usize,
    k: usize,
) -> PyResult<Bound<'py, PyArray2<T>>> {
    Array2::from_shape_vec((n, k), flat)
        .map(|a| PyArray2::from_owned_array(py, a))
        .map_err(|e| {
            bad_input(format!(
                "internal error: {e}; this is a bug, please report it"
            ))
        })
}

/// A JSON value as the Python object `json.loads` would give.
pub fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value as V;
    Ok(match v {
        V::Null => py.None().into_bound(py),
        V::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        V::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(u)) => u.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        V::String(s) => s.into_pyobject(py)?.into_any(),
        V::Array(a) => {
            let list = PyList::empty(py);
            for x in a {
                list.append(json_to_py(py, x)?)?;
            }
            list.into_any()
        }
        V::Object(o) => {
            let dict = PyDict::new(py);
            for (k, x) in o {
                dict.set_item(k, json_to_py(py, x)?)?;
            }
            dict.into_any()
        }
    })
}

/// A skeleton given from Python: a rig file's path (RigNet text, TGF,
/// reebrig's JSON) or a tuple `(positions, parents, names)`.
pub enum SkeletonArg {
    /// A file, read without the GIL.
    Path(PathBuf),
    /// Built and checked from the tuple.
    Given(SkeletonRig),
}

impl SkeletonArg {
    /// Extracts the argument `what` (for the messages).
    pub fn extract(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<SkeletonArg> {
        if let Ok(p) = obj.extract::<PathBuf>() {
            return Ok(SkeletonArg::Path(p));
        }
        let Ok((positions, parents, names)) =
            obj.extract::<(PyReadonlyArray2<'_, f64>, Vec<i64>, Vec<String>)>()
        else {
            return Err(PyTypeError::new_err(format!(
                "{what}: give a rig file's path, a Rig, or a tuple (positions (j, 3) float, parents (j,) int with -1 at the root, names list of str)"
            )));
        };
        if positions.shape() != [names.len(), 3] {
            return Err(bad_input(format!(
                "{what}: positions must be a ({}, 3) array (one row per name), got shape {:?}",
                names.len(),
                positions.shape()
            )));
        }
        let pos: Vec<[f64; 3]> = positions
            .as_array()
            .rows()
            .into_iter()
            .map(|r| [r[0], r[1], r[2]])
            .collect();
        let n = parents.len();
        let mut par = Vec::with_capacity(n);
        for (j, &p) in parents.iter().enumerate() {
            par.push(match p {
                -1 => None,
                p if p >= 0 && (p as u64) < n as u64 => Some(p as u32),
                p => {
                    return Err(bad_input(format!(
                        "{what}: joint {j} has parent {p}, not one of the {n} joints; use a joint index (0 to {}), or -1 at the root",
                        n.saturating_sub(1)
                    )));
                }
            });
        }
        SkeletonRig::try_new(names, pos, par, None)
            .map(SkeletonArg::Given)
            .map_err(|e| bad_input(format!("{what}: {e}")))
    }

    /// The skeleton, reading the file (call without the GIL); `vertices`
    /// checks a rig text's skin lines.
    pub fn load(self, vertices: Option<usize>) -> Result<SkeletonRig, SkeletonFileError> {
        match self {
            SkeletonArg::Path(p) => reebrig::io::rignet::read_skeleton(&p, vertices),
            SkeletonArg::Given(s) => Ok(s),
        }
    }
}
