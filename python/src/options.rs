//! The scenario of a call: a TOML file or a dict (fields as in the crate's `Scenario`, absent
//! ones at their defaults), then the keyword options, named as the command line's flags
//! (`--meas-noise-q` is `meas_noise_q`), each replacing the scenario's value as the flag does
//! (docs/cli.md). An unknown option, or a value of the wrong type, is a `ParameterError`
//! naming it.

use crate::errors::{raise, IntoPy};
use armlab::joints::PerJoint;
use armlab::reference::{Reference, Sines};
use armlab::scenario::{NominalSpec, Scenario};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::path::PathBuf;

/// The options `run`, `compare` and the environment take, as the command line's flags.
pub const OPTIONS: &[&str] = &[
    "urdf", "preset", "controller", "plant", "duration", "dt", "seed", "noise", "meas_noise_q", "meas_noise_qd", "nominal", "package_path", "tip", "lock",
    "ref_center", "ref_amplitude", "ref_omega", "ref_phase", "hidden", "beta", "delta", "k", "weights", "log_every", "q0", "eta2", "ctc_omega", "pid_kp",
    "pid_ki", "pid_kd", "stsmc_l",
];

/// The scenario `scenario` (None, a TOML path, or a dict) with `options` applied, validated.
pub fn resolve(py: Python<'_>, scenario: Option<&Bound<'_, PyAny>>, options: &Bound<'_, PyDict>) -> PyResult<Scenario> {
    let mut s = match scenario {
        None => Scenario::default(),
        Some(v) if v.is_instance_of::<PyDict>() => {
            let json: String = py.import("json")?.call_method1("dumps", (v,))?.extract()?;
            serde_json::from_str(&json).map_err(|e| raise(py, "ParameterError", &format!("scenario dict: not a valid scenario: {e}")))?
        }
        Some(v) => {
            let path = path_of(v, "scenario")?;
            Scenario::from_toml_file(&path).py_err()?
        }
    };
    // The `ref_*` options give per-joint sines; what they leave out keeps the scenario's sines.
    let mut refs: Option<Sines> = None;
    for (key, value) in options.iter() {
        let key: String = key.extract()?;
        if value.is_none() {
            continue;
        }
        if let Some(field) = key.strip_prefix("ref_") {
            let x = refs.get_or_insert_with(|| match &s.reference {
                Some(Reference::Sines(x)) => x.clone(),
                _ => Sines::default(),
            });
            let v = Some(per_joint(&key, &value)?);
            match field {
                "center" => x.center = v,
                "amplitude" => x.amplitude = v,
                "omega" => x.omega = v,
                "phase" => x.phase = v,
                _ => apply(&mut s, &key, &value)?,
            }
        } else {
            apply(&mut s, &key, &value)?;
        }
    }
    if let Some(x) = refs {
        s.reference = Some(Reference::Sines(x));
    }
    s.validate().py_err()?;
    Ok(s)
}

/// A path from a `str` or an `os.PathLike`.
pub fn path_of(v: &Bound<'_, PyAny>, what: &str) -> PyResult<PathBuf> {
    let text = if v.is_instance_of::<PyString>() { v.clone() } else { v.py().import("os")?.call_method1("fspath", (v,))? };
    text.extract::<PathBuf>().map_err(|_| bad(v.py(), what, v, "must be a path (str or os.PathLike)"))
}

fn bad(py: Python<'_>, field: &str, v: &Bound<'_, PyAny>, why: &str) -> PyErr {
    let shown = v.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into());
    raise(py, "ParameterError", &format!("invalid parameter `{field}` = {shown}: {why}"))
}

fn get<'py, T: FromPyObjectOwned<'py>>(field: &str, v: &Bound<'py, PyAny>, what: &str) -> PyResult<T> {
    v.extract::<T>().map_err(|_| bad(v.py(), field, v, &format!("must be {what}")))
}

/// One value for every joint, or one per joint.
fn per_joint(field: &str, v: &Bound<'_, PyAny>) -> PyResult<PerJoint> {
    if let Ok(x) = v.extract::<f64>() {
        return Ok(PerJoint::all(x));
    }
    let list: Vec<f64> = get(field, v, "a number or a sequence of numbers, one per joint")?;
    if list.is_empty() {
        return Err(bad(v.py(), field, v, "needs at least one value"));
    }
    Ok(if list.len() == 1 { PerJoint::all(list[0]) } else { PerJoint::each(list) })
}

/// A value of a clap `ValueEnum` of the crate, by the name the command line takes.
fn named<T: serde::de::DeserializeOwned>(field: &str, v: &Bound<'_, PyAny>) -> PyResult<T> {
    let name: String = get(field, v, "a name (str)")?;
    serde_json::from_value(serde_json::Value::String(name)).map_err(|e| bad(v.py(), field, v, &e.to_string()))
}

/// `NAME=VALUE` strings or a `{name: value}` dict.
fn locks(v: &Bound<'_, PyAny>) -> PyResult<Vec<(String, f64)>> {
    if let Ok(d) = v.cast::<PyDict>() {
        return d.iter().map(|(k, x)| Ok((get("lock", &k, "a joint name")?, get("lock", &x, "a number (rad or m)")?))).collect();
    }
    let specs: Vec<String> = get("lock", v, "a dict {joint: value} or a list of 'NAME=VALUE'")?;
    specs
        .iter()
        .map(|spec| {
            let parsed = spec.split_once('=').and_then(|(n, x)| Some((n.trim().to_string(), x.trim().parse::<f64>().ok()?)));
            parsed.filter(|(n, x)| !n.is_empty() && x.is_finite()).ok_or_else(|| bad(v.py(), "lock", v, &format!("'{spec}' is not NAME=VALUE with a finite value")))
        })
        .collect()
}

fn apply(s: &mut Scenario, key: &str, v: &Bound<'_, PyAny>) -> PyResult<()> {
    match key {
        "urdf" => s.urdf = path_of(v, key)?,
        "preset" => s.preset = named(key, v)?,
        "controller" => s.controller = named(key, v)?,
        "plant" => s.plant = named(key, v)?,
        "duration" => s.duration = get(key, v, "a number of seconds")?,
        "dt" => s.dt = get(key, v, "a number of seconds")?,
        "seed" => s.seed = get(key, v, "a non-negative integer")?,
        "noise" => s.disturbance = Some(PerJoint::all(get(key, v, "a number (N m)")?)),
        "meas_noise_q" => s.measurement_noise.q_std = get(key, v, "a number (rad)")?,
        "meas_noise_qd" => s.measurement_noise.qd_std = get(key, v, "a number (rad/s)")?,
        "nominal" => s.nominal = NominalSpec::parse(&get::<String>(key, v, "'paper', 'urdf' or a URDF path")?),
        "package_path" => s.package_paths = get(key, v, "a list of folders")?,
        "tip" => s.tip = Some(get(key, v, "a link name")?),
        "lock" => s.locks = locks(v)?,
        "hidden" => s.training.hidden = Some(get(key, v, "a positive integer")?),
        "beta" => s.gains.beta = per_joint(key, v)?,
        "delta" => s.gains.delta = get(key, v, "a number (rad/s)")?,
        "k" => s.gains.k = per_joint(key, v)?,
        "weights" => s.weights = Some(path_of(v, key)?),
        "log_every" => s.log_every = get(key, v, "a positive integer")?,
        "q0" => s.initial.q = Some(per_joint(key, v)?),
        "eta2" => s.adaptive.eta2 = get(key, v, "a number")?,
        "ctc_omega" => s.ctc.omega = per_joint(key, v)?,
        "pid_kp" => s.pid.kp = Some(per_joint(key, v)?),
        "pid_ki" => s.pid.ki = Some(per_joint(key, v)?),
        "pid_kd" => s.pid.kd = Some(per_joint(key, v)?),
        "stsmc_l" => s.stsmc.l = per_joint(key, v)?,
        other => return Err(raise(v.py(), "ParameterError", &format!("unknown option `{other}`; the options are the command line's flags: {}", OPTIONS.join(", ")))),
    }
    Ok(())
}
