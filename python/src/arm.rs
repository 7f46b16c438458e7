//! `armlab.Arm`: an arm's rigid-body dynamics at any state (the crate's `ArmDynamics`: the
//! URDF's own rigid bodies, without friction), as numpy arrays.

use crate::convert::{matrix, vector};
use crate::errors::IntoPy;
use crate::options::path_of;
use armlab::ArmDynamics;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// An arm read from a URDF: its controlled chain (tip, locked joints) and its dynamics.
#[pyclass(name = "Arm", module = "armlab")]
pub struct Arm {
    inner: ArmDynamics,
}

#[pymethods]
impl Arm {
    /// Reads `urdf`; `tip` names the chain's tip link, `lock` maps joints off the chain to the
    /// values (rad or m) they are welded at.
    #[new]
    #[pyo3(signature = (urdf, tip=None, lock=None))]
    fn new(urdf: &Bound<'_, PyAny>, tip: Option<String>, lock: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let path = path_of(urdf, "urdf")?;
        let locks: Vec<(String, f64)> = match lock {
            Some(d) => d.iter().map(|(k, v)| Ok((k.extract()?, v.extract()?))).collect::<PyResult<_>>()?,
            None => Vec::new(),
        };
        Ok(Arm { inner: ArmDynamics::load(&path, tip.as_deref(), &locks).py_err()? })
    }

    /// The actuated joints' count.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// The actuated joints' names, root to tip.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.joint_names()
    }

    /// The URDF's effort limits (N m or N; inf where the URDF gives none).
    #[getter]
    fn effort_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.effort_limits())
    }

    /// The position limits per joint, `None` for a continuous joint (rad or m).
    #[getter]
    fn position_limits(&self) -> Vec<Option<(f64, f64)>> {
        self.inner.position_limits()
    }

    /// `M(q)` (dof, dof), symmetric positive definite (kg m^2).
    fn mass_matrix<'py>(&mut self, py: Python<'py>, q: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        matrix(py, &self.inner.mass_matrix(&q).py_err()?)
    }

    /// `C(q, qd) qd + g(q)` (dof,) (N m), as Pinocchio's `nonLinearEffects`.
    fn bias<'py>(&mut self, py: Python<'py>, q: Vec<f64>, qd: Vec<f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(vector(py, &self.inner.bias(&q, &qd).py_err()?))
    }

    /// `g(q)` (dof,) (N m): the torque that holds the arm still at `q`.
    fn gravity<'py>(&mut self, py: Python<'py>, q: Vec<f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(vector(py, &self.inner.gravity(&q).py_err()?))
    }

    fn __repr__(&self) -> String {
        format!("Arm({:?}, dof={}, joints={:?})", self.inner.arm().source, self.inner.dof(), self.inner.joint_names())
    }
}
