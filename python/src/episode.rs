//! `Episode`: a run stepped one command at a time (the crate's `Episode`), for the Gymnasium
//! environment (`armlab/gym.py`). Observations are numpy vectors; a step's end is the run's
//! result dict, as `run` returns it.

use crate::errors::IntoPy;
use crate::options::{path_of, resolve};
use crate::run::result_dict;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// A run in progress, commanded from Python.
#[pyclass(name = "Episode", module = "armlab", unsendable)]
pub struct Episode {
    inner: Option<armlab::Episode>,
}

/// `(t, q, qd, q_ref, qd_ref)` of an observation.
fn observation<'py>(py: Python<'py>, o: &armlab::Observation) -> PyResult<Bound<'py, PyTuple>> {
    let v = |x: &Vec<f64>| PyArray1::from_slice(py, x);
    PyTuple::new(py, [o.t.into_pyobject(py)?.into_any(), v(&o.q).into_any(), v(&o.qd).into_any(), v(&o.q_ref).into_any(), v(&o.qd_ref).into_any()])
}

#[pymethods]
impl Episode {
    /// Starts the run of `scenario` (a TOML path or a dict) with `options` (as `run`'s),
    /// writing its log to `log` when given. Returns the episode and the first observation.
    #[staticmethod]
    #[pyo3(signature = (scenario=None, log=None, **options))]
    fn start<'py>(py: Python<'py>, scenario: Option<&Bound<'py, PyAny>>, log: Option<&Bound<'py, PyAny>>, options: Option<&Bound<'py, PyDict>>) -> PyResult<(Episode, Bound<'py, PyTuple>)> {
        let options = options.cloned().unwrap_or_else(|| PyDict::new(py));
        let s = resolve(py, scenario, &options)?;
        let log = log.map(|l| path_of(l, "log")).transpose()?;
        let (ep, first) = py.detach(|| armlab::Episode::start(&s, log)).py_err()?;
        Ok((Episode { inner: Some(ep) }, observation(py, &first)?))
    }

    /// The arm's joint count.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.as_ref().map_or(0, |e| e.dof())
    }

    /// Applies `tau` for one step: `(observation, result)`, `result` None while the run goes
    /// on, the run's result dict once it has ended (its last step, or divergence).
    fn step<'py>(&mut self, py: Python<'py>, tau: Vec<f64>) -> PyResult<(Bound<'py, PyTuple>, Option<Bound<'py, PyDict>>)> {
        let ep = self.inner.as_mut().ok_or_else(|| crate::errors::raise(py, "ParameterError", "invalid parameter `episode`: it was stopped"))?;
        let out = ep.step(&tau).py_err()?;
        let ended = out.ended.as_ref().map(|r| result_dict(py, r)).transpose()?;
        Ok((observation(py, &out.observation)?, ended))
    }

    /// Ends the run now (its log is finalized); returns its result dict.
    fn stop<'py>(&mut self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        match self.inner.take() {
            Some(ep) => {
                let r = py.detach(|| ep.stop()).py_err()?;
                Ok(Some(result_dict(py, &r)?))
            }
            None => Ok(None),
        }
    }
}
