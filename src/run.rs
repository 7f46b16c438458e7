//! One run from a [`Scenario`]: load the URDF, build the plant and the controller, run the loop
//! with the logger watching, compute the measures, finalize the log. A run that fails part way
//! (divergence, a log write error) still returns its report, with the failure stated and the log
//! finalized with every step up to it.

use crate::controller::{Annsmc, Controller, Ctc, Network, NnSmc, Pid, Smc, Stsmc};
use crate::train::WeightsFile;
use crate::error::{Error, Result};
use crate::log::{RunInfo, RunLogger, DEFAULT_T0_NS};
use crate::metrics::Metrics;
use crate::plant::JointState;
use crate::scenario::{ControllerKind, Scenario};
use crate::sim::{self, LoopConfig, NoObserver, Observer, Tape};
use crate::urdf::ArmDescription;
use nalgebra::Vector2;
use std::path::PathBuf;
use std::time::Instant;

/// Where a run writes its log, and whether it keeps its tape.
#[derive(Clone)]
pub struct LogOptions {
    /// MCAP output path; `None` for no log.
    pub mcap: Option<PathBuf>,
    /// Overwrite an existing file.
    pub force: bool,
    /// Also serve the run live (the same channels), e.g. `log::live::LiveServer`.
    pub live: Option<std::sync::Arc<dyn crate::log::LiveTarget>>,
    /// Keep every step in `RunOutput::tape` (default true; sweeps turn it off: the measures
    /// are computed step by step either way).
    pub record_tape: bool,
}

impl Default for LogOptions {
    fn default() -> Self {
        LogOptions {
            mcap: None,
            force: false,
            live: None,
            record_tape: true,
        }
    }
}

impl std::fmt::Debug for LogOptions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LogOptions").field("mcap", &self.mcap).field("force", &self.force).field("live", &self.live.is_some()).finish()
    }
}

/// The outcome of one run, as written to the metrics JSON.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunReport {
    /// The armlab that produced it.
    #[serde(default)]
    pub armlab_version: String,
    pub controller: String,
    pub urdf: String,
    pub urdf_sha256: String,
    pub plant: String,
    pub seed: u64,
    pub duration_s: f64,
    pub dt_s: f64,
    /// Steps actually run (fewer than planned if the run failed).
    pub steps: usize,
    /// "ok", or why it stopped early: "diverged", "interrupted", "failed" (e.g. the log).
    pub status: String,
    /// Why the run stopped early, if it did.
    pub failure: Option<String>,
    /// The measures. For a run that stopped early they cover the steps it ran and are not
    /// written to its JSON (see [`RunReport::to_json`]).
    #[serde(flatten, default)]
    pub metrics: Metrics,
    /// SHA-256 of the weights file the controller started from (set by [`run`] and `compare`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights_sha256: Option<String>,
    /// The resolved scenario: everything needed to rerun it (`armlab rerun`).
    pub scenario: Scenario,
    /// Things the user should know about this run (e.g. weights trained on another arm).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
    /// Wall-clock time of the loop (s); the only non-deterministic field.
    pub wall_s: f64,
}

/// The metric keys of a report's JSON, dropped when a run stopped early.
const METRIC_KEYS: [&str; 9] = ["ise", "settle_s", "settled", "tv_per_s", "max_abs_tau", "rms_late", "max_abs_e_tail", "tail_s", "saturated_fraction"];

impl RunReport {
    /// Whether the run completed.
    pub fn ok(&self) -> bool {
        self.failure.is_none()
    }

    /// The report as JSON. A run that stopped early records its failure instead of numbers:
    /// the metric keys are left out, `partial` is true.
    pub fn to_json(&self) -> serde_json::Value {
        let mut v = serde_json::to_value(self).unwrap_or(serde_json::Value::Null);
        if let (false, Some(map)) = (self.ok(), v.as_object_mut()) {
            for k in METRIC_KEYS {
                map.remove(k);
            }
            map.insert("partial".into(), true.into());
        }
        v
    }
}

/// A run's report and its tape.
#[derive(Debug)]
pub struct RunOutput {
    pub report: RunReport,
    pub tape: Tape,
}

/// The network before any training episode under `s.training` (what `annsmc-untrained` starts
/// from).
pub fn untrained_network(t: &crate::train::TrainingConfig) -> Network {
    Network::random(t.init_seed, t.init_std_wj, t.init_std_wk)
}

/// Builds the controller a scenario names; the neural ones need `weights`. `annsmc-untrained`
/// starts from the initial weights of `s.training` (see [`build_controller_from`]).
pub fn build_controller(s: &Scenario, weights: Option<&Network>) -> Result<Box<dyn Controller>> {
    build_controller_from(s, weights, &untrained_network(&s.training))
}

/// [`build_controller`] with the untrained weights given (a loaded weights file's initial
/// network, from its provenance).
pub fn build_controller_from(s: &Scenario, weights: Option<&Network>, initial: &Network) -> Result<Box<dyn Controller>> {
    s.gains.validate()?;
    let need = || {
        weights.copied().ok_or_else(|| {
            Error::param("weights", "none", format!("controller {} needs network weights (train them first)", s.controller.as_str()))
        })
    };
    Ok(match s.controller {
        ControllerKind::Smc => Box::new(Smc::new(s.nominal, s.gains)),
        ControllerKind::Nnsmc => Box::new(NnSmc::frozen(s.nominal, s.gains, need()?)),
        ControllerKind::Annsmc => Box::new(Annsmc::new(s.nominal, s.gains, s.adaptive, need()?, s.dt)),
        ControllerKind::AnnsmcLiteral => Box::new(Annsmc::literal(s.nominal, s.gains, s.adaptive, need()?, s.dt)),
        ControllerKind::Ctc => Box::new(Ctc::new(s.nominal, s.ctc)),
        ControllerKind::Pid => Box::new(Pid::new(s.nominal, s.pid, s.dt)),
        ControllerKind::Stsmc => Box::new(Stsmc::new(s.nominal, s.gains, s.stsmc, s.dt)),
        ControllerKind::AnnsmcUntrained => Box::new(Annsmc::untrained(s.nominal, s.gains, s.adaptive, &need()?, *initial, s.dt)),
        ControllerKind::AnnsmcPrintedBounds => Box::new(Annsmc::printed_bounds(s.nominal, s.gains, s.adaptive, need()?, s.dt)),
        ControllerKind::AnnsmcWkOnly => Box::new(Annsmc::wk_only(s.nominal, s.gains, s.adaptive, need()?, s.dt)),
    })
}

/// Runs a scenario with its controller; neural controllers load `s.weights` (a warning in the
/// report says so when they were trained on another arm).
pub fn run(s: &Scenario, log: &LogOptions) -> Result<RunOutput> {
    s.validate()?;
    let arm = ArmDescription::from_file(&s.urdf)?;
    let (net, warning, hash, initial) = match (&s.weights, s.controller.needs_weights()) {
        (Some(path), true) => {
            let (file, net) = WeightsFile::load(path)?;
            file.check_disjoint(&[s.seed], &path.display().to_string())?;
            let initial = file.initial_network();
            (Some(net), file.mismatch_warning(&arm).map(|w| format!("{}: {w}", path.display())), Some(file.hash()), initial)
        }
        _ => (None, None, None, untrained_network(&s.training)),
    };
    let mut c = build_controller_from(s, net.as_ref(), &initial)?;
    let mut out = run_arm(s, &arm, c.as_mut(), log)?;
    out.report.warnings.extend(warning);
    out.report.weights_sha256 = hash;
    Ok(out)
}

/// Runs a scenario with any controller (the scenario's `controller` field is then only a label
/// when it differs).
pub fn run_with(s: &Scenario, controller: &mut dyn Controller, log: &LogOptions) -> Result<RunOutput> {
    let arm = ArmDescription::from_file(&s.urdf)?;
    run_arm(s, &arm, controller, log)
}

/// The provenance and layout facts a run's log needs.
pub fn run_info(s: &Scenario, arm: &ArmDescription, controller: &dyn Controller) -> RunInfo {
    RunInfo {
        controller: controller.name().to_string(),
        joint_names: arm.joint_names().map(String::from),
        urdf_path: arm.source.clone(),
        urdf_text: arm.text.clone(),
        urdf_hash: arm.hash(),
        scenario_json: serde_json::to_string(s).unwrap_or_default(),
        t0_ns: DEFAULT_T0_NS,
        has_nn: controller.nn_state().is_some(),
        kinematics: crate::kinematics::Kinematics::new(arm),
        reference: s.reference,
        duration: s.duration,
        log_every: s.log_every,
    }
}

/// Runs a scenario on an already loaded arm.
pub fn run_arm(s: &Scenario, arm: &ArmDescription, controller: &mut dyn Controller, log: &LogOptions) -> Result<RunOutput> {
    s.validate()?;
    let mut plant = s.plant.build(arm, s.dt, s.solver_iterations)?;
    let cfg = LoopConfig {
        steps: s.steps(),
        seed: s.seed,
        disturbance: s.disturbance,
        noise: s.measurement_noise,
        initial: JointState {
            q: Vector2::from(s.initial.q),
            qd: Vector2::from(s.initial.qd),
        },
        reference: s.reference,
        effort: Vector2::from(arm.effort()),
        max_velocity: s.max_velocity,
        nominal: s.nominal,
        settle_band: s.settle_band,
        record_tape: log.record_tape,
    };
    let mut logger = if log.mcap.is_some() || log.live.is_some() {
        let info = run_info(s, arm, controller);
        let mut sinks: Vec<Box<dyn crate::log::Sink>> = Vec::new();
        if let Some(path) = &log.mcap {
            sinks.push(Box::new(crate::log::McapSink::create(path, log.force)?));
        }
        if let Some(live) = &log.live {
            sinks.push(live.sink(controller.name())?);
        }
        let label = log.mcap.clone().unwrap_or_else(|| PathBuf::from("live view"));
        let writer = crate::log::LogWriter::new(sinks, DEFAULT_T0_NS, label);
        Some(RunLogger::create(writer, info, s.dt)?)
    } else {
        None
    };

    let start = Instant::now();
    let outcome = match logger.as_mut() {
        Some(l) => sim::simulate(plant.as_mut(), controller, &cfg, l as &mut dyn Observer),
        None => sim::simulate(plant.as_mut(), controller, &cfg, &mut NoObserver),
    };
    let wall_s = start.elapsed().as_secs_f64();

    let metrics = outcome.metrics.clone();
    let failure = outcome.failure.as_ref().map(Error::to_string);
    let status = match &outcome.failure {
        None => "ok",
        Some(Error::Diverged { .. }) => "diverged",
        Some(Error::Interrupted { .. }) => "interrupted",
        Some(_) => "failed",
    };
    if let Some(l) = logger {
        l.finish(Some(&metrics), failure.as_deref())?;
    }
    let report = RunReport {
        armlab_version: env!("CARGO_PKG_VERSION").to_string(),
        controller: controller.name().to_string(),
        urdf: arm.source.clone(),
        urdf_sha256: arm.hash(),
        plant: s.plant.as_str().to_string(),
        seed: s.seed,
        duration_s: s.duration,
        dt_s: s.dt,
        steps: outcome.steps,
        status: status.to_string(),
        failure,
        metrics,
        weights_sha256: None,
        scenario: s.clone(),
        warnings: Vec::new(),
        wall_s,
    };
    Ok(RunOutput {
        report,
        tape: outcome.tape,
    })
}
