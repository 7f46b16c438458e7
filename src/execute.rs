//! The executor: the one function that runs a resolved experiment ([`Setup`]) and the one
//! place its guards live. Every entry point that evaluates a controller comes here: `armlab
//! run` and `rerun` (through [`run_full`]), compare's and sweep's runs, the
//! library's [`crate::Experiment`] (and so Python's `armlab.run`), and [`crate::Episode`] (and
//! so the Gymnasium environment). Only the offline training stage runs the loop itself, on its
//! own training seeds.
//!
//! The guards, once: a neural controller's network fits the arm and was trained on none of
//! the run's seeds (the evaluation seed is disjoint from the training episodes' seeds, CONTROL.md
//! section 5); a controller that needs a network is not run without one; and a controller
//! armlab did not build from the scenario is recorded as `custom`, so that a rerun of its report
//! is refused by name instead of running another law. The controllers are built here from the
//! scenario's kind (eq. 13's SMC, eqs. 14-15's NNSMC, eqs. 16-21's ANNSMC and the baselines).

use crate::controller::{Annsmc, Controller, Ctc, Network, NnSmc, Pid, Smc, Stsmc};
use crate::error::{Error, Result};
use crate::run::{LogOptions, RunOutput, RunReport, Setup};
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
    /// starts from it too. Every command-line and library run holds its network as a weights
    /// file ([`Driver::Weights`]).
    Network(&'a Network),
    /// A controller armlab did not build from the scenario (a user's `Control`, a test's
    /// controller, an episode's remote commands): the run records its controller as `custom`.
    Custom(&'a mut dyn Controller),
}

/// Runs `setup` with `driver`, after the guards (module note). A run that fails part way still
/// returns its report, the failure stated and its log finalized.
pub fn execute(setup: &Setup, driver: Driver, log: &LogOptions) -> Result<RunOutput> {
    match driver {
        Driver::BuiltIn => {
            let mut c = build(setup, None)?;
            setup.run_loop(c.as_mut(), log)
        }
        Driver::Weights(file, what) => {
            file.check_disjoint(&[setup.scenario.seed], what)?;
            let n = setup.dof();
            let (net, initial) = (file.network(what, n)?, file.initial_network(n)?);
            let mut c = build(setup, Some((&net, &initial)))?;
            let mut out = setup.run_loop(c.as_mut(), log)?;
            out.report.warnings.extend(file.mismatch_warning(&setup.arm).map(|w| format!("{what}: {w}")));
            out.report.weights_sha256 = Some(file.hash());
            Ok(out)
        }
        Driver::Network(net) => {
            let mut c = build(setup, Some((net, net)))?;
            setup.run_loop(c.as_mut(), log)
        }
        Driver::Custom(c) => setup.with_controller(ControllerKind::Custom).run_loop(c, log),
    }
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
    let s = &setup.scenario;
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
        ControllerKind::Pid => Box::new(Pid::new(nom, &s.pid, &center, dt)?),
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
/// on another arm).
pub fn run_resolved(setup: &Setup, log: &LogOptions) -> Result<RunOutput> {
    let s = &setup.scenario;
    match (&s.weights, s.controller.needs_weights()) {
        (Some(path), true) => {
            let (file, _) = WeightsFile::load(path, setup.dof())?;
            execute(setup, Driver::Weights(&file, &path.display().to_string()), log)
        }
        _ => execute(setup, Driver::BuiltIn, log),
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
