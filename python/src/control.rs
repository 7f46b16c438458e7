//! A controller written in Python, run in the crate's loop through its `Control` trait: a
//! callable `fn(t, q, qd, ref) -> tau`, or an object with `__call__` and, optionally,
//! `reset()` (called once at the run's start). `q`, `qd` and `ref.q`, `ref.qd`, `ref.qdd` are
//! read-only float64 numpy arrays made once per run and refilled every step (copy one to keep
//! it past the call). `tau` is anything numpy reads as one number per joint.
//!
//! An exception (or a `tau` of the wrong shape) is the controller's failure: the loop stops at
//! that step ([`armlab::Control::failure`]), the log is finalized, and the exception is kept in
//! [`Raised`] for the caller to raise, its traceback in the run's failure message.

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use std::cell::RefCell;
use std::rc::Rc;

/// The reference at one instant, as the controller gets it (`ref.q`, `ref.qd`, `ref.qdd`).
#[pyclass(frozen, name = "Reference", module = "armlab")]
pub struct Reference {
    /// Desired joint positions (rad or m).
    #[pyo3(get)]
    q: Py<PyArray1<f64>>,
    /// Desired velocities (rad/s or m/s).
    #[pyo3(get)]
    qd: Py<PyArray1<f64>>,
    /// Desired accelerations (rad/s^2 or m/s^2).
    #[pyo3(get)]
    qdd: Py<PyArray1<f64>>,
}

#[pymethods]
impl Reference {
    fn __repr__(&self, py: Python<'_>) -> String {
        let show = |a: &Py<PyArray1<f64>>| a.bind(py).repr().map(|r| r.to_string()).unwrap_or_default();
        format!("Reference(q={}, qd={}, qdd={})", show(&self.q), show(&self.qd), show(&self.qdd))
    }
}

/// The exception a Python controller raised, shared with the caller of the run.
pub type Raised = Rc<RefCell<Option<PyErr>>>;

/// A Python controller behind the crate's `Control`.
pub struct PyControl {
    call: Py<PyAny>,
    reset: Option<Py<PyAny>>,
    name: String,
    q: Py<PyArray1<f64>>,
    qd: Py<PyArray1<f64>>,
    reference: Py<Reference>,
    failure: Option<String>,
    raised: Raised,
}

/// A read-only numpy vector of `n` zeros (the controller cannot write into the loop's state).
fn buffer(py: Python<'_>, n: usize) -> PyResult<Py<PyArray1<f64>>> {
    let a = PyArray1::<f64>::zeros(py, n, false);
    a.call_method1("setflags", (false,))?;
    Ok(a.unbind())
}

/// Copies `src` into the numpy buffer `dst` (of the same length, made by [`buffer`]).
fn fill(py: Python<'_>, dst: &Py<PyArray1<f64>>, src: &[f64]) {
    // SAFETY: the buffers are this module's, contiguous, of the arm's length, and no Rust
    // reference into them outlives this call; the Python side sees them read-only.
    if let Ok(s) = unsafe { dst.bind(py).as_slice_mut() } {
        s.copy_from_slice(src);
    }
}

impl PyControl {
    /// `obj` for an arm of `n` joints; `raised` receives its exception, if it raises.
    pub fn new(py: Python<'_>, obj: &Bound<'_, PyAny>, n: usize, raised: Raised) -> PyResult<Self> {
        if !obj.is_callable() {
            return Err(crate::errors::raise(py, "ParameterError", "invalid parameter `controller`: must be a controller name (str), a function fn(t, q, qd, ref) -> tau, or an object with __call__"));
        }
        let reset = match obj.getattr_opt("reset")? {
            Some(r) if r.is_callable() => Some(r.unbind()),
            _ => None,
        };
        let label = match obj.getattr_opt("__name__")? {
            Some(n) => n.extract::<String>().ok(),
            None => None,
        };
        let label = match label {
            Some(l) => l,
            None => obj.get_type().name()?.to_string(),
        };
        let reference = Reference { q: buffer(py, n)?, qd: buffer(py, n)?, qdd: buffer(py, n)? };
        Ok(PyControl {
            call: obj.clone().unbind(),
            reset,
            name: format!("python:{label}"),
            q: buffer(py, n)?,
            qd: buffer(py, n)?,
            reference: Py::new(py, reference)?,
            failure: None,
            raised,
        })
    }

    /// Records `err` as the run's failure (its traceback as the message) and keeps it.
    fn fail(&mut self, py: Python<'_>, what: &str, err: PyErr) {
        let tb = traceback(py, &err);
        self.failure = Some(format!("{what}\n{tb}"));
        *self.raised.borrow_mut() = Some(err);
    }

    /// This step's command from the Python object, or the reason there is none.
    fn command(&self, py: Python<'_>, t: f64, tau: &mut [f64]) -> PyResult<Result<(), String>> {
        let out = self.call.bind(py).call1((t, self.q.bind(py), self.qd.bind(py), self.reference.bind(py)))?;
        let arr = match out.extract::<PyReadonlyArray1<f64>>() {
            Ok(a) => a,
            Err(_) => {
                let converted = py.import("numpy")?.call_method1("asarray", (&out, "float64"));
                match converted.ok().and_then(|a| a.extract::<PyReadonlyArray1<f64>>().ok()) {
                    Some(a) => a,
                    None => return Ok(Err(format!("returned {}, not one number per joint", short_repr(&out)))),
                }
            }
        };
        let values = arr.as_array();
        if values.len() != tau.len() {
            return Ok(Err(format!("returned {} values for an arm of {} joints: {}", values.len(), tau.len(), short_repr(&out))));
        }
        for (t, v) in tau.iter_mut().zip(values.iter()) {
            *t = *v;
        }
        Ok(Ok(()))
    }
}

fn short_repr(v: &Bound<'_, PyAny>) -> String {
    let r = v.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into());
    if r.chars().count() > 80 { format!("{}...", r.chars().take(80).collect::<String>()) } else { r }
}

/// The exception's traceback, as Python prints it.
pub fn traceback(py: Python<'_>, err: &PyErr) -> String {
    let formatted = py.import("traceback").and_then(|tb| tb.call_method1("format_exception", (err.get_type(py), err.value(py), err.traceback(py))));
    match formatted.and_then(|lines| lines.extract::<Vec<String>>()) {
        Ok(lines) => lines.concat().trim_end().to_string(),
        Err(_) => err.to_string(),
    }
}

impl armlab::Control for PyControl {
    fn control(&mut self, t: f64, q: &[f64], qd: &[f64], r: &armlab::Target, tau: &mut [f64]) {
        if self.failure.is_some() {
            return;
        }
        Python::attach(|py| {
            fill(py, &self.q, q);
            fill(py, &self.qd, qd);
            let rf = self.reference.get();
            fill(py, &rf.q, r.q);
            fill(py, &rf.qd, r.qd);
            fill(py, &rf.qdd, r.qdd);
            match self.command(py, t, tau) {
                Ok(Ok(())) => {}
                Ok(Err(why)) => {
                    let err = crate::errors::raise(py, "ControllerError", &format!("{} {why}", self.name));
                    self.failure = Some(why);
                    *self.raised.borrow_mut() = Some(err);
                }
                Err(err) => self.fail(py, "the Python controller raised:", err),
            }
        });
    }

    fn reset(&mut self) {
        Python::attach(|py| {
            let Some(reset) = self.reset.as_ref().map(|r| r.clone_ref(py)) else { return };
            if let Err(err) = reset.bind(py).call0() {
                self.fail(py, "the Python controller's reset() raised:", err);
            }
        });
    }

    fn name(&self) -> &str {
        &self.name
    }

    fn failure(&mut self) -> Option<String> {
        self.failure.take()
    }
}
