//! A run stepped from outside, one control step per call: the caller is the controller (a
//! reinforcement-learning agent, a Gymnasium environment), and everything else is the crate's
//! own loop, unchanged: the true plant with its friction, the disturbance, the saturation at
//! the URDF's effort limits, the divergence checks, the measures and the MCAP log
//! (CONTROL.md section 2: measure -> control -> saturate -> disturb -> step -> record).
//!
//! [`Episode::start`] runs the executor ([`crate::execute::execute`], as [`crate::execute::Driver::Custom`]) on a thread of its own with a controller whose
//! command comes over a channel (`controller::remote`, in the core: the per-step hand-off): [`Episode::step`] sends one torque per joint and waits for the
//! state the plant reached. The loop is the one every run takes, so an episode driven with the
//! torques of a controller gives that controller's run, step for step (tests/episode.rs). An
//! episode ended early ([`Episode::stop`], or dropped) stops the loop as a failed run
//! ([`crate::Error::ControllerFailed`]): its log is finalized with every step it ran.

use crate::api::RunResult;
pub use crate::controller::remote::{Observation, STOPPED};
use crate::controller::remote::{pair, Caller, Stepped};
use crate::error::{Error, Result};
use crate::run::{LogOptions, Setup};
use crate::scenario::Scenario;
use std::path::PathBuf;
use std::thread::JoinHandle;

/// What one [`Episode::step`] did.
#[derive(Debug)]
pub struct StepOutcome {
    /// The state after the step; when the command itself was refused (a non-finite torque),
    /// the state before it.
    pub observation: Observation,
    /// The run's result, when the loop ended with this step: at its last step (`ok()`), or
    /// because the arm diverged (`report.status` "diverged").
    pub ended: Option<RunResult>,
}

/// A run in progress, stepped by [`Episode::step`].
pub struct Episode {
    dof: usize,
    link: Caller,
    /// The loop's thread; it returns the run's result after saying that the loop ended.
    worker: Option<JoinHandle<Result<RunResult>>>,
    ended: bool,
}

fn gone() -> Error {
    Error::param("episode", "thread", "ended without its result (the run's thread stopped)")
}

impl Episode {
    /// Resolves `scenario` for its arm and starts its run, writing its MCAP log to `log` when
    /// given (replacing a file there); returns the episode and the state at t = 0. The caller
    /// commands the torques, so the run records its controller as
    /// [`ControllerKind::Custom`](crate::scenario::ControllerKind::Custom), whatever the
    /// scenario's: a rerun of its report is refused by name, never run with another law.
    pub fn start(scenario: &Scenario, log: Option<PathBuf>) -> Result<(Episode, Observation)> {
        // The executor records the remote commands as the `custom` controller.
        let setup = Setup::from_scenario(scenario)?;
        let dof = setup.dof();
        let names = setup.arm.joint_names();
        let (mut remote, link, ended) = pair(setup.trajectory.clone(), dof, setup.resolved.dt);
        let opts = LogOptions { mcap: log, force: true, live: None, record_tape: true };
        let worker = std::thread::Builder::new()
            .name("armlab-episode".into())
            .spawn(move || {
                let out = crate::execute::execute(&setup, crate::execute::Driver::Custom(&mut remote), &opts).map(|o| RunResult::new(o.report, o.tape, names));
                let _ = ended.send(crate::controller::remote::Shown::Ended);
                out
            })
            .map_err(|e| Error::param("episode", "thread", format!("could not be started: {e}")))?;
        let mut episode = Episode { dof, link, worker: Some(worker), ended: false };
        match episode.link.first() {
            Ok(Stepped::State(first)) => Ok((episode, first)),
            Ok(Stepped::Ended) => {
                episode.ended = true;
                Err(episode.result()?.err().unwrap_or_else(|| Error::param("duration", scenario.duration, "gives an episode of no step")))
            }
            Err(Some(_)) => Err(gone()),
            Err(None) => Err(Error::param("episode", "start", "the loop asked for a command before showing its state")),
        }
    }

    /// The arm's joint count (the length of every command and observation).
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Applies `tau` (N m or N per joint, saturated at the effort limits by the loop, which
    /// then adds the disturbance) for one step. An episode that has ended, or a command of the
    /// wrong length, is an error; a non-finite command ends the run as diverged, as it does
    /// for any controller.
    pub fn step(&mut self, tau: &[f64]) -> Result<StepOutcome> {
        if self.ended {
            return Err(Error::param("episode", "ended", "has ended: start a new one"));
        }
        if tau.len() != self.dof {
            return Err(Error::param("action", format!("{} values", tau.len()), format!("needs one torque per joint: {} for this arm", self.dof)));
        }
        match self.link.step(tau).map_err(|_| gone())? {
            Stepped::State(observation) => Ok(StepOutcome { observation, ended: None }),
            Stepped::Ended => {
                self.ended = true;
                let r = self.result()??;
                Ok(StepOutcome { observation: self.link.last().clone(), ended: Some(r) })
            }
        }
    }

    /// Ends the episode now and returns its result: the steps so far, the run marked failed
    /// with [`STOPPED`] unless it had already ended (then its own result).
    pub fn stop(mut self) -> Result<RunResult> {
        if !self.ended {
            self.link.stop().map_err(|_| gone())?;
            self.ended = true;
        }
        self.result()?
    }

    /// The run's result, from its thread (after the loop said it ended).
    fn result(&mut self) -> Result<Result<RunResult>> {
        let w = self.worker.take().ok_or_else(gone)?;
        w.join().map_err(|_| gone())
    }
}

impl Drop for Episode {
    /// Stops the loop (its log is finalized) and waits for its thread.
    fn drop(&mut self) {
        if !self.ended {
            let _ = self.link.stop();
        }
        if let Some(w) = self.worker.take() {
            let _ = w.join();
        }
    }
}
