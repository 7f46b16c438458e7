//! `read_log`: a run's MCAP log read back (the crate's `read_run_log`) into the arrays of a
//! run's tape.

use crate::convert::{json, matrix};
use crate::errors::IntoPy;
use crate::options::path_of;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The log at `path` as a dict: `controller`, `joint_names`, `scenario`, `t` (samples,) and
/// `q`, `qd`, `q_ref`, `qd_ref`, `tau`, `e` (samples, joints).
#[pyfunction]
pub fn read_log<'py>(py: Python<'py>, path: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let path = path_of(path, "path")?;
    let back = py.detach(|| armlab::read_run_log(&path)).py_err()?;
    let d = PyDict::new(py);
    d.set_item("controller", &back.controller)?;
    d.set_item("joint_names", &back.joint_names)?;
    d.set_item("scenario", json(py, &back.scenario)?)?;
    d.set_item("t", numpy::PyArray1::from_slice(py, &back.t))?;
    for (name, m) in [("q", &back.q), ("qd", &back.qd), ("q_ref", &back.q_ref), ("qd_ref", &back.qd_ref), ("tau", &back.tau), ("e", &back.e)] {
        d.set_item(name, matrix(py, m)?)?;
    }
    Ok(d)
}
