//! A run stepped from outside, one control step per call: the caller is the controller (a
//! reinforcement-learning agent, a Gymnasium environment), and everything else is the crate's
//! own loop, unchanged: the true plant with its friction, the disturbance, the saturation at
//! the URDF's effort limits, the divergence checks, the measures and the MCAP log
//! (CONTROL.md section 2: measure -> control -> saturate -> disturb -> step -> record).
//!
//! [`Episode::start`] runs [`Setup::run`] on a thread of its own with a controller whose
//! command comes over a channel: [`Episode::step`] sends one torque per joint and waits for the
//! state the plant reached. The loop is the one every run takes, so an episode driven with the
//! torques of a controller gives that controller's run, step for step (tests/episode.rs). An
//! episode ended early ([`Episode::stop`], or dropped) stops the loop as a failed run
//! ([`crate::Error::ControllerFailed`]): its log is finalized with every step it ran.

use crate::api::RunResult;
use crate::controller::{ControlOutput, Controller, Measurement};
use crate::error::{Error, Result};
use crate::reference::{RefPoint, Trajectory};
use crate::run::{LogOptions, Setup};
use crate::scenario::Scenario;
use std::path::PathBuf;
use std::sync::mpsc::{channel, Receiver, Sender};
use std::thread::JoinHandle;

/// What the controller of an episode sees at one instant: the measured state and the reference
/// (rad, rad/s; m, m/s for a prismatic joint), one entry per joint, root to tip.
#[derive(Debug, Clone, PartialEq)]
pub struct Observation {
    /// Time (s): `step * dt`, the time of the step it starts.
    pub t: f64,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub q_ref: Vec<f64>,
    pub qd_ref: Vec<f64>,
}

impl Observation {
    fn new(m: &Measurement, r: &RefPoint) -> Self {
        Observation { t: m.t, q: m.q.as_slice().to_vec(), qd: m.qd.as_slice().to_vec(), q_ref: r.q.as_slice().to_vec(), qd_ref: r.qd.as_slice().to_vec() }
    }
}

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

/// What the loop's thread tells the caller.
enum Message {
    /// The state at a step's start (the first) or after a step.
    Observed(Observation),
    /// The loop wants the next command.
    Ready,
    /// The loop ended (boxed: a result is far larger than the other messages).
    Ended(Box<Result<RunResult>>),
}

/// The reason an episode's run records when it was ended from outside.
pub const STOPPED: &str = "the episode was ended from outside (stop, reset or drop) before its last step";

/// A run in progress, stepped by [`Episode::step`].
pub struct Episode {
    dof: usize,
    commands: Option<Sender<Vec<f64>>>,
    messages: Receiver<Message>,
    worker: Option<JoinHandle<()>>,
    last: Observation,
    ended: bool,
}

impl Episode {
    /// Resolves `scenario` for its arm and starts its run, writing its MCAP log to `log` when
    /// given (replacing a file there); returns the episode and the state at t = 0. The
    /// scenario's `controller` is only a label: the caller commands the torques.
    pub fn start(scenario: &Scenario, log: Option<PathBuf>) -> Result<(Episode, Observation)> {
        let setup = Setup::from_scenario(scenario)?;
        let dof = setup.dof();
        let names = setup.arm.joint_names();
        let (commands, from_caller) = channel::<Vec<f64>>();
        let (to_caller, messages) = channel::<Message>();
        let mut remote = Remote { trajectory: setup.trajectory.clone(), next_ref: RefPoint::zeros(dof), dt: setup.scenario.dt, done: 0, to_caller: to_caller.clone(), from_caller, first: true, failure: None };
        let opts = LogOptions { mcap: log, force: true, live: None, record_tape: true };
        let worker = std::thread::Builder::new()
            .name("armlab-episode".into())
            .spawn(move || {
                let out = setup.run(&mut remote, &opts).map(|o| RunResult::new(o.report, o.tape, names));
                let _ = to_caller.send(Message::Ended(Box::new(out)));
            })
            .map_err(|e| Error::param("episode", "thread", format!("could not be started: {e}")))?;
        let mut episode = Episode { dof, commands: Some(commands), messages, worker: Some(worker), last: Observation { t: 0.0, q: vec![], qd: vec![], q_ref: vec![], qd_ref: vec![] }, ended: false };
        match episode.receive()? {
            Message::Observed(first) => {
                episode.last = first.clone();
                Ok((episode, first))
            }
            Message::Ended(r) => {
                episode.ended = true;
                Err((*r).err().unwrap_or_else(|| Error::param("duration", scenario.duration, "gives an episode of no step")))
            }
            Message::Ready => Err(Error::param("episode", "start", "the loop asked for a command before showing its state")),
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
        if let Some(c) = &self.commands {
            // A closed channel means the loop has ended: its message says how.
            let _ = c.send(tau.to_vec());
        }
        loop {
            match self.receive()? {
                Message::Observed(o) => self.last = o,
                Message::Ready => return Ok(StepOutcome { observation: self.last.clone(), ended: None }),
                Message::Ended(r) => {
                    self.ended = true;
                    self.join();
                    return Ok(StepOutcome { observation: self.last.clone(), ended: Some((*r)?) });
                }
            }
        }
    }

    /// Ends the episode now and returns its result: the steps so far, the run marked failed
    /// with [`STOPPED`] unless it had already ended (then its own result).
    pub fn stop(mut self) -> Result<RunResult> {
        self.commands = None;
        loop {
            match self.receive()? {
                Message::Ended(r) => {
                    self.ended = true;
                    self.join();
                    return *r;
                }
                Message::Observed(_) | Message::Ready => {}
            }
        }
    }

    fn receive(&mut self) -> Result<Message> {
        self.messages.recv().map_err(|_| Error::param("episode", "thread", "ended without its result (the run's thread stopped)"))
    }

    fn join(&mut self) {
        if let Some(w) = self.worker.take() {
            let _ = w.join();
        }
    }
}

impl Drop for Episode {
    /// Stops the loop (its log is finalized) and waits for its thread.
    fn drop(&mut self) {
        self.commands = None;
        if !self.ended {
            while let Ok(m) = self.messages.recv() {
                if matches!(m, Message::Ended(_)) {
                    break;
                }
            }
        }
        self.join();
    }
}

/// The controller of an episode's loop: shows the caller each state, applies its command.
struct Remote {
    trajectory: Trajectory,
    next_ref: RefPoint,
    /// The loop's step (s) and the steps done: the next step's time is `done * dt`, as the
    /// loop computes it (not the sum of steps, which drifts in the last bit).
    dt: f64,
    done: usize,
    to_caller: Sender<Message>,
    from_caller: Receiver<Vec<f64>>,
    first: bool,
    failure: Option<String>,
}

impl Controller for Remote {
    fn name(&self) -> &str {
        "external"
    }

    fn control(&mut self, m: &Measurement, r: &RefPoint, out: &mut ControlOutput) {
        let shown = if self.first { Message::Observed(Observation::new(m, r)) } else { Message::Ready };
        self.first = false;
        let _ = self.to_caller.send(shown);
        match self.from_caller.recv() {
            Ok(tau) => out.tau.copy_from_slice(&tau),
            Err(_) => {
                out.tau.fill(0.0);
                self.failure = Some(STOPPED.to_string());
            }
        }
        // The caller's command is one term, as a user's controller is (see `api`).
        for i in 0..m.q.len() {
            out.e[i] = m.q[i] - r.q[i];
            out.de[i] = m.qd[i] - r.qd[i];
            out.tau_nominal[i] = out.tau[i];
        }
    }

    fn observe(&mut self, _prev: &Measurement, _applied: &nalgebra::DVector<f64>, next: &Measurement) {
        self.done += 1;
        let t = self.done as f64 * self.dt;
        self.trajectory.at_into(t, &mut self.next_ref);
        let mut shown = Observation::new(next, &self.next_ref);
        shown.t = t;
        let _ = self.to_caller.send(Message::Observed(shown));
    }

    fn failure(&mut self) -> Option<String> {
        self.failure.take()
    }
}
