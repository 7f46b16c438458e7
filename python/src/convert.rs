//! Values across the boundary: the crate's matrices as C-ordered float64 numpy arrays (one row
//! per step or per joint), its serde values as Python objects through JSON (exact for every
//! finite f64: serde_json writes the shortest text that reads back to the same number, as
//! Python's `float` does; a non-finite measure is `None`).

use nalgebra::{DMatrix, DVector};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;

/// `m` (rows x cols) as a new C-ordered numpy array of that shape.
pub fn matrix<'py>(py: Python<'py>, m: &DMatrix<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (rows, cols) = m.shape();
    let mut flat = Vec::with_capacity(rows * cols);
    for i in 0..rows {
        flat.extend((0..cols).map(|j| m[(i, j)]));
    }
    PyArray1::from_vec(py, flat).reshape([rows, cols])
}

/// `v` as a new numpy vector.
pub fn vector<'py>(py: Python<'py>, v: &DVector<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v.as_slice())
}

/// A serde value as the Python object `json.loads` makes of it.
pub fn json<'py, T: serde::Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(format!("armlab: a result could not be written as JSON: {e}")))?;
    py.import("json")?.call_method1("loads", (text,))
}
