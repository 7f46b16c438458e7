//! The executor: the one function that runs a resolved experiment ([`Setup`]) and the one
//! place its guards live. Every run comes here: `armlab run` (through [`run_resolved`]) and
//! `rerun` (through [`run`]), compare's and sweep's runs, the library's [`crate::Experiment`]
//! (and so Python's `armlab.run`), [`crate::Episode`] (and so the Gymnasium environment), and
//! the offline training stage's episodes (its learning controller, recorded as `custom`). The
//! loop itself ([`run_loop`]: plant, log, `sim`'s closed loop of CONTROL.md section 2, measures,
//! report) is private to this module.
//!
//! The guards, once: a neural controller's network fits the arm and was trained on none of
//! the run's seeds (the evaluation seed is disjoint from the training episodes' seeds, CONTROL.md
//! section 5); a controller that needs a network is not run without one; and a controller
//! armlab did not build from the scenario is recorded as `custom`, so that a rerun of its report
//! is refused by name instead of running another law. The controllers are built here from the
//! scenario's kind (eq. 13's SMC, eqs. 14-15's NNSMC, eqs. 16-21's ANNSMC and the baselines).

use crate::controller::{Annsmc, Controller, Ctc, Network, NnSmc, Pid, Smc, Stsmc};
use crate::error::{Error, Result};
use crate::log::{RunLogger, DEFAULT_T0_NS};
use crate::run::{LogOptions, RunOutput, RunReport, Setup, RUN_REPORT_KIND};
use crate::sim::{self, NoObserver, Observer};
use std::path::PathBuf;
use std::time::Instant;
use crate::scenario::Scenario;
use crate::scenario::ControllerKind;
use crate::weights::WeightsFile;

/// What drives a run: the scenario's own controller (with its network, for a neural one), or
/// a controller armlab did not build.
pub enum Driver<'a> {
    /// The scenario's controller, which needs no network (SMC, CTC, PID, STSMC).
    BuiltIn,
    /// The scenario's neural controller on the network of a weights file; `what` names the file
    /// in errors. Its training episodes' seeds must not include the run's seed, and the report
    /// records the file's hash (and a warning when it was trained on another arm).
    Weights(&'a WeightsFile, &'a str),
    /// The scenario's neural controller on a network held in memory, without the record of its
    /// training (random or freshly initialised weights in benchmarks, a test's own network):
    /// the caller vouches that it was trained on none of the run's seeds. `annsmc-untrained`
    /// starts from it too; the report says so ([`NETWORK_UNCHECKED`]). Every command-line and
    /// library run but `armlab bench` (random weights) holds its network as a weights file
    /// ([`Driver::Weights`]).
    Network(&'a Network),
    /// A controller armlab did not build from the scenario (a user's `Control`, a test's
    /// controller, an episode's remote commands): the run records its controller as `custom`.
    Custom(&'a mut dyn Controller),
}

/// The warning of a run on a network held in memory ([`Driver::Network`]).
pub const NETWORK_UNCHECKED: &str = "the network was given in memory, without the record of its training: its training seeds were not checked against the run's seed, and no weights file is recorded (a rerun of this report trains its own network)";

/// Runs `setup` with `driver`, after the guards (module note). A run that fails part way still
/// returns its report, the failure stated and its log finalized.
pub fn execute(setup: &Setup, driver: Driver, log: &LogOptions) -> Result<RunOutput> {
    match driver {
        Driver::BuiltIn => {
            let mut c = build(setup, None)?;
            run_loop(setup, c.as_mut(), log)
        }
        Driver::Weights(file, what) => {
            file.check_disjoint(&[setup.resolved.seed], what)?;
            let n = setup.dof();
            let (net, initial) = (file.network(what, n)?, file.initial_network(n)?);
            let mut c = build(setup, Some((&net, &initial)))?;
            let mut out = run_loop(setup, c.as_mut(), log)?;
            out.report.warnings.extend(file.mismatch_warning(&setup.arm).map(|w| format!("{what}: {w}")));
            out.report.weights_sha256 = Some(file.hash());
            Ok(out)
        }
        Driver::Network(net) => {
            let mut c = build(setup, Some((net, net)))?;
            let mut out = run_loop(setup, c.as_mut(), log)?;
            out.report.warnings.push(NETWORK_UNCHECKED.to_string());
            Ok(out)
        }
        Driver::Custom(c) => run_loop(&setup.with_controller(ControllerKind::Custom), c, log),
    }
}

/// The closed loop of `setup` with `controller`, unguarded: [`execute`] alone calls it, after
/// its guards. The plant is built (and checked), the log created, the loop run, the measures
/// computed, the log finalized, and the report made.
fn run_loop(setup: &Setup, controller: &mut dyn Controller, log: &LogOptions) -> Result<RunOutput> {
    let s = &setup.resolved;
    let mut plant = setup.plant()?;
    let cfg = setup.loop_config(log.record_tape);
    // Two levels (issue 32, item 4): notices say which default the run took, warnings that
    // something may be wrong with what it measures.
    let notices = setup.notices();
    let mut warnings = setup.warnings();
    let mut logger = if log.mcap.is_some() || log.live.is_some() {
        let mut info = setup.run_info(controller);
        let (meshes, problems) = setup.meshes();
        info.meshes = meshes;
        warnings.extend(problems);
        let mut sinks: Vec<Box<dyn crate::log::Sink>> = Vec::new();
        if let Some(path) = &log.mcap {
            // Compression and I/O on a thread of their own, beside the loop.
            let file = crate::log::McapSink::create(path, log.force)?;
            sinks.push(Box::new(crate::log::BackgroundSink::spawn(Box::new(file), path)?));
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
    // A joint that did not follow its reference (a completed run only: a run that stopped
    // early says why it stopped).
    let not_following = match &outcome.failure {
        None => crate::following::warnings(&outcome.motion, &crate::following::JointFacts::of_chain(&setup.arm.chain)),
        Some(_) => Vec::new(),
    };
    warnings.extend(not_following.iter().cloned());
    let status = match &outcome.failure {
        None => "ok",
        Some(Error::Diverged { .. }) => "diverged",
        Some(Error::Interrupted { .. }) => "interrupted",
        Some(_) => "failed",
    };
    // A log that failed during the run fails again here: the first error is the cause.
    if let Some(Err(e)) = logger.map(|l| l.finish(Some(&metrics), failure.as_deref(), &not_following)) {
        return Err(match outcome.failure {
            Some(first @ Error::Log { .. }) => first,
            _ => e,
        });
    }
    let recorded = setup.scenario();
    let report = RunReport {
        kind: RUN_REPORT_KIND.to_string(),
        armlab_version: env!("CARGO_PKG_VERSION").to_string(),
        controller: controller.name().to_string(),
        urdf: setup.arm.source.clone(),
        urdf_sha256: setup.arm.hash(),
        plant: s.plant.as_str().to_string(),
        seed: s.seed,
        duration_s: s.duration,
        dt_s: s.dt,
        steps: outcome.steps,
        status: status.to_string(),
        failure,
        metrics,
        weights_sha256: None,
        identity: crate::identity::of(&recorded).map(|i| i.hash).unwrap_or_default(),
        scenario: recorded,
        chain: crate::chain::ChainChoice::of(&setup.arm.chain),
        notices,
        warnings,
        preset_why: setup.preset_why.clone(),
        train_seed: None,
        wall_s,
    };
    Ok(RunOutput { report, tape: outcome.tape })
}

/// The controller the scenario names, built as the executor builds it, with `network` for the
/// neural ones: for timing it or reading its state (benchmarks, tests). A run of it goes through
/// [`execute`] as [`Driver::Custom`], recorded as `custom`.
pub fn controller(setup: &Setup, network: Option<&Network>) -> Result<Box<dyn Controller>> {
    build(setup, network.map(|n| (n, n)))
}

/// The controller the scenario names, with `network` (the network, and the initial one that
/// `annsmc-untrained` starts from) for the neural ones.
fn build(setup: &Setup, network: Option<(&Network, &Network)>) -> Result<Box<dyn Controller>> {
    let s = &setup.resolved;
    let kind = s.controller;
    if let Some((w, _)) = network {
        if !kind.needs_weights() {
            return Err(Error::param("weights", "a network", format!("is given to controller {}, which has none", kind.as_str())));
        }
        if w.dof() != setup.dof() {
            return Err(Error::param("weights", format!("a network of {} outputs", w.dof()), format!("does not fit an arm of {} joints", setup.dof())));
        }
    }
    let need = || {
        network
            .map(|(w, i)| (w.clone(), i.clone()))
            .ok_or_else(|| Error::param("weights", "none", format!("controller {} needs network weights (train them first)", kind.as_str())))
    };
    let (nom, g, dt) = (setup.nominal.clone(), setup.gains.clone(), s.dt);
    let center = setup.trajectory.center();
    Ok(match kind {
        ControllerKind::Smc => Box::new(Smc::new(nom, g)),
        ControllerKind::Nnsmc => Box::new(NnSmc::frozen(nom, g, need()?.0)),
        ControllerKind::Annsmc => Box::new(Annsmc::new(nom, g, s.adaptive, need()?.0, dt)),
        ControllerKind::AnnsmcLiteral => Box::new(Annsmc::literal(nom, g, s.adaptive, need()?.0, dt)),
        ControllerKind::Ctc => Box::new(Ctc::new(nom, &s.ctc)?),
        ControllerKind::Pid => Box::new(Pid::new(nom, &s.pid.gains(), &center, dt)?),
        ControllerKind::Stsmc => Box::new(Stsmc::new(nom, &g, &s.stsmc, dt)?),
        ControllerKind::AnnsmcUntrained => {
            let (w, initial) = need()?;
            Box::new(Annsmc::untrained(nom, g, s.adaptive, &w, initial, dt))
        }
        ControllerKind::AnnsmcPrintedBounds => Box::new(Annsmc::printed_bounds(nom, g, s.adaptive, need()?.0, dt)),
        ControllerKind::AnnsmcWkOnly => Box::new(Annsmc::wk_only(nom, g, s.adaptive, need()?.0, dt)),
        ControllerKind::Custom => {
            return Err(Error::param(
                "controller",
                "custom",
                "is a user's own controller (a `Control` given to `Experiment::custom`): armlab cannot build it again; run it with `Experiment::custom` (a rerun of its report is refused)",
            ))
        }
    })
}

/// Runs a resolved setup with the scenario's controller, through the executor: a neural one
/// on the weights file the scenario names (a warning in the report says so when it was trained
/// on another arm). A weights file named for a controller without a network is refused, not
/// ignored.
pub fn run_resolved(setup: &Setup, log: &LogOptions) -> Result<RunOutput> {
    let s = &setup.resolved;
    match &s.weights {
        Some(path) if !s.controller.needs_weights() => Err(Error::param(
            "weights",
            path.display(),
            format!("is given to controller {}, which has no network: leave weights out, or choose a neural controller", s.controller.as_str()),
        )),
        Some(path) => {
            let (file, _) = WeightsFile::load(path, setup.dof())?;
            execute(setup, Driver::Weights(&file, &path.display().to_string()), log)
        }
        None => execute(setup, Driver::BuiltIn, log),
    }
}

/// Loads the scenario's arm, resolves the scenario for it and runs it with its controller
/// ([`run_resolved`]), keeping the tape.
pub fn run_full(s: &Scenario, log: &LogOptions) -> Result<RunOutput> {
    run_resolved(&Setup::from_scenario(s)?, log)
}

/// Runs a scenario on whatever arm its URDF describes and returns the report.
pub fn run(s: &Scenario, log: &LogOptions) -> Result<RunReport> {
    run_full(s, log).map(|o| o.report)
}
