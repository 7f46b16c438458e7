//! The small public surface: run an arm from code and look at what it did. [`Experiment`] is a
//! builder over a [`Scenario`]; [`Experiment::run`] returns a [`RunResult`] with the measures,
//! the resolved scenario and the tape as plain arrays, whatever the arm's joint count. A user's
//! own controller implements one trait, [`Control`], on slices. No type here has a joint-count
//! parameter. (The loop inside is the crate's, the same as the command line's: CONTROL.md
//! section 2, measure -> control -> saturate -> disturb -> step -> record.)

pub use crate::controller::custom::{Control, Target};
use crate::controller::custom::Custom;
use crate::error::Result;
use crate::execute::{execute, Driver};
use crate::metrics::Metrics;
use crate::plant::PlantKind;
use crate::preset::Preset;
use crate::run::{LogOptions, RunReport, Setup};
use crate::scenario::{ControllerKind, Scenario};
use nalgebra::DMatrix;
use std::path::{Path, PathBuf};

/// A run to set up, then [`Experiment::run`].
#[derive(Default)]
pub struct Experiment {
    scenario: Scenario,
    custom: Option<Box<dyn Control>>,
    log: Option<PathBuf>,
}

impl Experiment {
    /// An experiment on the arm of `urdf`, with every other setting at its default (SMC, the
    /// preset `auto`: the paper's setup on the paper's arm, the URDF's own defaults otherwise).
    pub fn new(urdf: impl AsRef<Path>) -> Self {
        Experiment { scenario: Scenario { urdf: urdf.as_ref().to_path_buf(), ..Scenario::default() }, ..Default::default() }
    }

    /// An experiment from a whole scenario (e.g. [`Scenario::from_toml_file`]).
    pub fn from_scenario(scenario: Scenario) -> Self {
        Experiment { scenario, ..Default::default() }
    }

    /// One of armlab's controllers.
    pub fn controller(mut self, kind: ControllerKind) -> Self {
        self.scenario.controller = kind;
        self.custom = None;
        self
    }

    /// The user's own controller instead of a built-in one; the report's resolved scenario
    /// records it as [`ControllerKind::Custom`] (a rerun of it is refused: armlab cannot
    /// rebuild the user's code).
    pub fn custom(mut self, controller: impl Control + 'static) -> Self {
        self.custom = Some(Box::new(controller));
        self
    }

    /// Seed of the run's random streams (disturbance, measurement noise).
    pub fn seed(mut self, seed: u64) -> Self {
        self.scenario.seed = seed;
        self
    }

    /// Run length (s).
    pub fn duration(mut self, seconds: f64) -> Self {
        self.scenario.duration = seconds;
        self
    }

    /// The named defaults for what is left unset.
    pub fn preset(mut self, preset: Preset) -> Self {
        self.scenario.preset = preset;
        self
    }

    /// The rapier engine (the default) or the analytic twin of the same URDF.
    pub fn plant(mut self, plant: PlantKind) -> Self {
        self.scenario.plant = plant;
        self
    }

    /// The chain's tip link.
    pub fn tip(mut self, link: &str) -> Self {
        self.scenario.tip = Some(link.to_string());
        self
    }

    /// The link the chain starts at (`--root`): the movable joints above it are welded.
    pub fn root(mut self, link: &str) -> Self {
        self.scenario.root = Some(link.to_string());
        self
    }

    /// A trained network for the neural controllers (without one they are trained first, in
    /// memory: no file is written).
    pub fn weights(mut self, path: impl AsRef<Path>) -> Self {
        self.scenario.weights = Some(path.as_ref().to_path_buf());
        self
    }

    /// Also write the run's MCAP log (for Foxglove) to `path`, replacing a file there.
    pub fn log(mut self, path: impl AsRef<Path>) -> Self {
        self.log = Some(path.as_ref().to_path_buf());
        self
    }

    /// The scenario as set so far (not yet resolved for the arm).
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// Runs it. A run that stops early (divergence, an interruption) is a result, with
    /// [`RunResult::ok`] false and the failure in its report; bad settings are an error.
    pub fn run(self) -> Result<RunResult> {
        let Experiment { scenario, mut custom, log } = self;
        let arm = crate::run::load_arm(&scenario)?;
        let names = arm.joint_names();
        let opts = LogOptions { mcap: log, force: true, live: None, record_tape: true };
        let user: Option<&mut dyn Control> = match custom.as_mut() {
            Some(c) => Some(c.as_mut()),
            None => None,
        };
        let (report, tape) = run_arm(&scenario, arm, user, &opts)?;
        Ok(RunResult::new(report, tape, names))
    }
}

fn run_arm(s: &Scenario, arm: crate::arm::Arm, custom: Option<&mut dyn Control>, log: &LogOptions) -> Result<(RunReport, crate::sim::Tape)> {
    let out = match custom {
        Some(user) => {
            // The report and its resolved scenario say what ran: the user's own law (the
            // executor records it as `custom`).
            let setup = Setup::new(&Scenario { weights: None, ..s.clone() }, arm)?;
            execute(&setup, Driver::Custom(&mut Custom::new(user)), log)?
        }
        None if s.controller.needs_weights() && s.weights.is_none() => {
            let setup = Setup::new(s, arm)?;
            let file = crate::train::train_setup(&setup, &mut |_, _| {})?;
            execute(&setup, Driver::Weights(&file, "the network trained for this run"), log)?
        }
        None => crate::execute::run_resolved(&Setup::new(s, arm)?, log)?,
    };
    Ok((out.report, out.tape))
}

/// What a run did: its measures, the resolved scenario (every default filled in: rerunning it
/// gives the same numbers), its report, and the tape. Each tape array has one row per step and
/// one column per joint, root to tip, in [`RunResult::joint_names`]' order.
#[derive(Debug, Clone)]
pub struct RunResult {
    pub report: RunReport,
    pub joint_names: Vec<String>,
    /// Time of each step (s).
    pub t: Vec<f64>,
    /// True joint positions and velocities (rad, rad/s; m, m/s).
    pub q: DMatrix<f64>,
    pub qd: DMatrix<f64>,
    /// The reference and its velocity.
    pub q_ref: DMatrix<f64>,
    pub qd_ref: DMatrix<f64>,
    /// The applied torque, after saturation, without the disturbance (N m or N).
    pub tau: DMatrix<f64>,
    /// The true tracking error `e = q - q_d` (the measures' and the log's `e`).
    pub e: DMatrix<f64>,
    /// The tracking error the controller saw, from the measured q (`e` itself without
    /// measurement noise).
    pub e_measured: DMatrix<f64>,
}

impl RunResult {
    pub(crate) fn new(report: RunReport, tape: crate::sim::Tape, joint_names: Vec<String>) -> Self {
        let take = |name: &str| tape.matrix(name).unwrap_or_else(|| DMatrix::zeros(tape.len(), tape.dof()));
        RunResult {
            t: tape.times(),
            q: take("q"),
            qd: take("qd"),
            q_ref: take("q_ref"),
            qd_ref: take("qd_ref"),
            tau: take("tau"),
            e: take("q") - take("q_ref"),
            e_measured: take("e_measured"),
            report,
            joint_names,
        }
    }

    /// Whether the run completed.
    pub fn ok(&self) -> bool {
        self.report.ok()
    }

    /// The measures (ISE, settling, chattering, ...; one value per joint each).
    pub fn metrics(&self) -> &Metrics {
        &self.report.metrics
    }

    /// The resolved scenario.
    pub fn scenario(&self) -> &Scenario {
        &self.report.scenario
    }

    /// The largest |q - q_d| of each joint over the steps at or after `t0` (s), from the true
    /// state: a tracking bound to assert.
    pub fn max_abs_error_after(&self, t0: f64) -> Vec<f64> {
        (0..self.q.ncols())
            .map(|j| (0..self.q.nrows()).filter(|&i| self.t[i] >= t0).map(|i| (self.q[(i, j)] - self.q_ref[(i, j)]).abs()).fold(0.0, f64::max))
            .collect()
    }
}
