//! The crate's errors as Python exceptions, carrying the crate's message: a missing file is
//! `armlab.NotFoundError` (a `FileNotFoundError`), a bad parameter or scenario is
//! `armlab.ParameterError` (a `ValueError`), everything else the `armlab.Error` subclass of its
//! kind. The classes are the Python package's (`armlab/errors.py`), so that they can derive
//! from both `armlab.Error` and the built-in exception.

use armlab::Error;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

/// The `armlab.errors` class that stands for `e`.
fn class_of(e: &Error) -> &'static str {
    match e {
        Error::Io { error, .. } if error.kind() == std::io::ErrorKind::NotFound => "NotFoundError",
        Error::Io { .. } => "IOFailure",
        Error::InvalidParameter { .. } | Error::ScenarioParse { .. } => "ParameterError",
        Error::UrdfParse { .. } | Error::UrdfInvalid { .. } | Error::Chain(_) => "UrdfError",
        Error::Diverged { .. } => "DivergedError",
        Error::ControllerFailed { .. } => "ControllerError",
        Error::Interrupted { .. } | Error::InterruptedEarly { .. } => "RunInterrupted",
        Error::Log { .. } => "LogError",
        Error::Weights { .. } => "WeightsError",
        Error::Engine { .. } => "EngineError",
    }
}

/// `e` as the Python exception of its kind, with the crate's message.
pub fn to_py(e: Error) -> PyErr {
    Python::attach(|py| raise(py, class_of(&e), &e.to_string()))
}

/// An exception of class `name` of `armlab.errors` with `message`.
pub fn raise(py: Python<'_>, name: &str, message: &str) -> PyErr {
    let made = py.import("armlab.errors").and_then(|m| m.getattr(name)).and_then(|c| c.call1((message,)));
    match made {
        Ok(exc) => PyErr::from_value(exc),
        Err(e) => PyRuntimeError::new_err(format!("{message} (and armlab.errors.{name} could not be raised: {e})")),
    }
}

/// `Result<T, armlab::Error>` as a `PyResult`.
pub trait IntoPy<T> {
    fn py_err(self) -> PyResult<T>;
}

impl<T> IntoPy<T> for armlab::Result<T> {
    fn py_err(self) -> PyResult<T> {
        self.map_err(to_py)
    }
}
