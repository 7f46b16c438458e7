//! `run` and `compare`: the crate's `Experiment` and comparison, called from Python. A run with
//! a built-in controller goes on a thread of its own while the interpreter waits, checking for
//! Ctrl-C every 50 ms: a `KeyboardInterrupt` stops the run through the crate's interruption
//! flag (the log is finalized, as in the command line) and is raised once it has stopped. A
//! Python controller runs on the calling thread, attached to the interpreter; its Ctrl-C is the
//! `KeyboardInterrupt` its own code raises, which stops the run as any exception does.

use crate::control::{PyControl, Raised};
use crate::convert::{json, matrix};
use crate::errors::{raise, IntoPy};
use crate::options::{path_of, resolve};
use armlab::{Experiment, RunResult, Scenario};
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::path::PathBuf;
use std::sync::mpsc::{channel, RecvTimeoutError};
use std::time::Duration;

/// The result as a dict: `metrics`, `scenario`, `report` (the run's JSON report), `ok`,
/// `status`, `failure`, `joint_names`, and the tape's arrays `t` (steps,), `q`, `qd`, `q_ref`,
/// `qd_ref`, `tau`, `e` (the true error), `e_measured` (the controller's) (steps, joints).
pub fn result_dict<'py>(py: Python<'py>, r: &RunResult) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("metrics", json(py, r.metrics())?)?;
    d.set_item("scenario", json(py, r.scenario())?)?;
    d.set_item("report", json(py, &r.report.to_json())?)?;
    d.set_item("ok", r.ok())?;
    d.set_item("status", &r.report.status)?;
    d.set_item("failure", r.report.failure.as_deref())?;
    d.set_item("controller", &r.report.controller)?;
    d.set_item("joint_names", &r.joint_names)?;
    d.set_item("t", numpy::PyArray1::from_slice(py, &r.t))?;
    for (name, m) in [("q", &r.q), ("qd", &r.qd), ("q_ref", &r.q_ref), ("qd_ref", &r.qd_ref), ("tau", &r.tau), ("e", &r.e), ("e_measured", &r.e_measured)] {
        d.set_item(name, matrix(py, m)?)?;
    }
    Ok(d)
}

/// Runs `work` on a thread of its own; Ctrl-C in the meantime requests the crate's
/// interruption, waits for `work` to stop, and raises `KeyboardInterrupt`.
pub fn interruptible<T: Send + 'static>(py: Python<'_>, work: impl FnOnce() -> armlab::Result<T> + Send + 'static) -> PyResult<T> {
    let (tx, rx) = channel();
    let worker = std::thread::Builder::new()
        .name("armlab-run".into())
        .spawn(move || {
            let _ = tx.send(work());
        })
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(format!("armlab: could not start the run's thread: {e}")))?;
    let mut rx = rx;
    let out = loop {
        // The receiver goes into the detached closure and back (it is Send, not Sync).
        let (got, back) = py.detach(move || (rx.recv_timeout(Duration::from_millis(50)), rx));
        rx = back;
        match got {
            Ok(r) => break r,
            Err(RecvTimeoutError::Timeout) => {
                if let Err(interrupt) = py.check_signals() {
                    armlab::interrupt::request();
                    let _ = py.detach(move || rx.recv());
                    armlab::interrupt::clear();
                    let _ = worker.join();
                    return Err(interrupt);
                }
            }
            Err(RecvTimeoutError::Disconnected) => {
                let _ = worker.join();
                return Err(pyo3::exceptions::PyRuntimeError::new_err("armlab: the run's thread ended without a result"));
            }
        }
    };
    let _ = worker.join();
    out.py_err()
}

/// One run; see `armlab.run`.
#[pyfunction]
#[pyo3(signature = (scenario=None, controller=None, log=None, **options))]
pub fn run<'py>(py: Python<'py>, scenario: Option<&Bound<'py, PyAny>>, controller: Option<&Bound<'py, PyAny>>, log: Option<&Bound<'py, PyAny>>, options: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyDict>> {
    let options = options.cloned().unwrap_or_else(|| PyDict::new(py));
    let builtin = controller.is_some_and(|c| c.is_instance_of::<PyString>());
    if let (true, Some(c)) = (builtin, controller) {
        options.set_item("controller", c)?;
    }
    let s = resolve(py, scenario, &options)?;
    let log: Option<PathBuf> = log.map(|l| path_of(l, "log")).transpose()?;
    match controller {
        Some(obj) if !builtin => run_python(py, s, obj, log),
        _ => {
            let r = interruptible(py, move || with_log(Experiment::from_scenario(s), log).run())?;
            result_dict(py, &r)
        }
    }
}

fn with_log(e: Experiment, log: Option<PathBuf>) -> Experiment {
    match log {
        Some(p) => e.log(p),
        None => e,
    }
}

/// A run of a Python controller; its exception is raised as `armlab.ControllerError` (with the
/// traceback, `__cause__` the original, `result` the partial run), a `KeyboardInterrupt` as
/// itself, both once the log is finalized.
fn run_python<'py>(py: Python<'py>, s: Scenario, obj: &Bound<'py, PyAny>, log: Option<PathBuf>) -> PyResult<Bound<'py, PyDict>> {
    // The arm's joint count sizes the controller's arrays (the run loads the arm again).
    let n = armlab::run::load_arm(&s).py_err()?.dof();
    let raised: Raised = Default::default();
    let control = PyControl::new(py, obj, n, raised.clone())?;
    let r = with_log(Experiment::from_scenario(s), log).custom(control).run().py_err()?;
    let dict = result_dict(py, &r)?;
    let Some(original) = raised.borrow_mut().take() else { return Ok(dict) };
    if original.is_instance_of::<PyKeyboardInterrupt>(py) {
        return Err(original);
    }
    let message = r.report.failure.clone().unwrap_or_else(|| original.to_string());
    let err = raise(py, "ControllerError", &message);
    let value = err.value(py);
    value.setattr("result", &dict)?;
    if !original.matches(py, err.get_type(py))? {
        err.set_cause(py, Some(original));
    }
    Err(err)
}

/// Every controller on the same seeds; see `armlab.compare`.
#[pyfunction]
#[pyo3(signature = (scenario=None, seeds=3, out="runs".into(), logs=true, figures=true, train_seeds=1, force=false, **options))]
#[allow(clippy::too_many_arguments)]
pub fn compare<'py>(
    py: Python<'py>,
    scenario: Option<&Bound<'py, PyAny>>,
    seeds: u64,
    out: PathBuf,
    logs: bool,
    figures: bool,
    train_seeds: usize,
    force: bool,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let options = options.cloned().unwrap_or_else(|| PyDict::new(py));
    let s = resolve(py, scenario, &options)?;
    if seeds == 0 {
        return Err(armlab::Error::param("seeds", 0, "need at least one evaluation seed")).py_err();
    }
    if train_seeds == 0 {
        return Err(armlab::Error::param("train_seeds", 0, "need at least one training seed")).py_err();
    }
    let opts = armlab::compare::CompareOptions { logs, force, figures, train_seeds, ..armlab::compare::CompareOptions::new((1..=seeds).collect(), out.clone()) };
    let report = interruptible(py, move || {
        std::fs::create_dir_all(&out).map_err(|e| armlab::Error::io(&out, "creating output directory", e))?;
        let files = armlab::compare::ReportFiles::prepare(&out, force)?;
        let r = armlab::compare::compare(&s, &opts, &|_, _, _| {})?;
        armlab::compare::write_reports(&r, &files, "armlab.compare() from Python")?;
        Ok(r)
    })?;
    json(py, &report)
}
