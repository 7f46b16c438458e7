//! A run's MCAP log read back into the arrays of a [`crate::RunResult`]'s tape, for code
//! outside the crate (the Python binding's `read_log`). It reads what the file holds, every CRC
//! checked ([`crate::log::read`]): the `/controller/state` samples (one every `log_every`
//! steps; every step with `log_every = 1`), the joint names of `/joint_states`, and the resolved
//! scenario of the `run_config` metadata. JSON numbers round-trip exactly (serde_json writes the
//! shortest representation that reads back to the same f64), and each sample's time is put
//! back on the run's grid, `t = step dt`, from its log time (LOGGING.md: `t0 + round(t 1e9)`
//! ns), so a log of every step gives the run's tape bit for bit (tests/log_tape.rs).

use crate::error::{Error, Result};
use crate::log::schema::joint_key;
use crate::scenario::Scenario;
use foxglove::messages::JointStates;
use foxglove::Decode;
use nalgebra::DMatrix;
use std::path::Path;

/// The logged samples of a run: one row per sample, one column per joint, root to tip.
#[derive(Debug, Clone)]
pub struct LoggedTape {
    /// The controller's name, as the log gives it.
    pub controller: String,
    pub joint_names: Vec<String>,
    /// The resolved scenario the run recorded.
    pub scenario: Scenario,
    /// Each sample's time (s).
    pub t: Vec<f64>,
    /// True joint positions and velocities (rad, rad/s; m, m/s).
    pub q: DMatrix<f64>,
    pub qd: DMatrix<f64>,
    /// The reference and its velocity.
    pub q_ref: DMatrix<f64>,
    pub qd_ref: DMatrix<f64>,
    /// The applied torque, after saturation, without the disturbance (N m or N).
    pub tau: DMatrix<f64>,
    /// The true tracking error `q - q_d` (equal to the run's `e`, the controller's, when the
    /// scenario has no measurement noise).
    pub e: DMatrix<f64>,
}

/// The fields of a joint's `/controller/state` entry that a [`LoggedTape`] holds, in its order.
const FIELDS: [&str; 6] = ["q", "qd", "q_ref", "qd_ref", "tau", "e"];

/// Reads the run log at `path`. A file that is not an armlab run log (no samples, no
/// `run_config`, a sample without a joint's field) is an [`Error::Log`] saying what is missing.
pub fn read_run_log(path: &Path) -> Result<LoggedTape> {
    let bad = |reason: String| Error::Log { path: path.to_path_buf(), reason };
    let scenario = run_config_scenario(path)?;
    let t0_ns = crate::log::DEFAULT_T0_NS;
    let messages = crate::log::read::read_validated(path)?;
    let joint_names = match messages.iter().find(|m| m.channel.topic == "/joint_states") {
        Some(m) => JointStates::decode(&m.data[..]).map_err(|e| bad(format!("/joint_states: {e}")))?.joints.into_iter().map(|j| j.name).collect::<Vec<_>>(),
        None => return Err(bad("no /joint_states message: not an armlab run log".into())),
    };
    let n = joint_names.len();
    let samples: Vec<_> = messages.iter().filter(|m| m.channel.topic == "/controller/state").collect();
    if samples.is_empty() {
        return Err(bad("no /controller/state messages: not an armlab run log".into()));
    }
    let mut columns: Vec<Vec<f64>> = vec![Vec::with_capacity(samples.len() * n); FIELDS.len()];
    let mut t = Vec::with_capacity(samples.len());
    let mut controller = String::new();
    for m in &samples {
        let v: serde_json::Value = serde_json::from_slice(&m.data).map_err(|e| bad(format!("/controller/state: {e}")))?;
        if controller.is_empty() {
            controller = v["controller"].as_str().unwrap_or_default().to_string();
        }
        let ns = m.log_time.checked_sub(t0_ns).ok_or_else(|| bad(format!("/controller/state at log time {} ns, before the run's start", m.log_time)))?;
        let step = (ns as f64 * 1e-9 / scenario.dt).round();
        t.push(step * scenario.dt);
        for (k, f) in FIELDS.iter().enumerate() {
            for j in 0..n {
                let x = v[joint_key(j)][*f].as_f64().ok_or_else(|| bad(format!("/controller/state at step {step}: {}.{f} is missing or not a number", joint_key(j))))?;
                columns[k].push(x);
            }
        }
    }
    // Each column vector is row after row (n per sample); DMatrix is column-major.
    let rows = t.len();
    let take = |k: usize| DMatrix::from_fn(rows, n, |i, j| columns[k][i * n + j]);
    Ok(LoggedTape { controller, joint_names, scenario, t, q: take(0), qd: take(1), q_ref: take(2), qd_ref: take(3), tau: take(4), e: take(5) })
}

/// The resolved scenario of the log's `run_config` metadata.
fn run_config_scenario(path: &Path) -> Result<Scenario> {
    let bad = |reason: String| Error::Log { path: path.to_path_buf(), reason };
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, "reading log", e))?;
    let summary = mcap::Summary::read(&bytes).map_err(|e| bad(e.to_string()))?.ok_or_else(|| bad("no summary section: the log was not finalized".into()))?;
    for index in &summary.metadata_indexes {
        let meta = mcap::read::metadata(&bytes, index).map_err(|e| bad(e.to_string()))?;
        if meta.name == "run_config" {
            let text = meta.metadata.get("scenario").ok_or_else(|| bad("run_config has no scenario".into()))?;
            return serde_json::from_str(text).map_err(|e| bad(format!("run_config's scenario: {e}")));
        }
    }
    Err(bad("no run_config metadata: not an armlab run log".into()))
}
