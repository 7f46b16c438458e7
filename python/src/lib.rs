//! armlab's Python binding (`armlab._armlab`): a thin layer over the crate's public API, with
//! no physics of its own. `armlab/__init__.py` wraps it in typed Python (results as
//! dataclasses); `armlab/gym.py` builds the Gymnasium environment on [`episode::Episode`].

mod arm;
mod control;
mod convert;
mod episode;
mod errors;
mod log;
mod options;
mod run;

use pyo3::prelude::*;

#[pymodule]
fn _armlab(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("OPTIONS", options::OPTIONS.to_vec())?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(run::compare, m)?)?;
    m.add_function(wrap_pyfunction!(log::read_log, m)?)?;
    m.add_class::<arm::Arm>()?;
    m.add_class::<control::Reference>()?;
    m.add_class::<episode::Episode>()?;
    Ok(())
}
