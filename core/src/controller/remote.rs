//! A controller whose command comes from outside the loop, one step at a time, over channels:
//! the per-step half of `armlab::Episode` (a reinforcement-learning agent or a Gymnasium
//! environment as the controller). [`Remote`] is the controller the loop runs (on its own
//! thread): it shows the caller each state and applies the command it gets back. [`Caller`] is
//! the caller's end: one command in, the state the plant reached out. Here in the core, so that
//! the hand-off is compiled with the loop it runs in, per step. The loop itself is unchanged
//! (CONTROL.md section 2: measure -> control -> saturate -> disturb -> step -> record).

use super::{ControlOutput, Controller, Measurement};
use crate::reference::{RefPoint, Trajectory};
use std::sync::mpsc::{channel, Receiver, Sender};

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

    fn empty() -> Self {
        Observation { t: 0.0, q: vec![], qd: vec![], q_ref: vec![], qd_ref: vec![] }
    }
}

/// What the loop's side tells the caller.
pub enum Shown {
    /// The state at a step's start (the first) or after a step.
    Observed(Observation),
    /// The loop wants the next command.
    Ready,
    /// The loop ended; its result is the loop thread's to give (sent by whoever ran the loop,
    /// after it returned).
    Ended,
}

/// What [`Caller::step`] and [`Caller::first`] found.
pub enum Stepped {
    /// The state the plant reached (or, for the first, the state at t = 0).
    State(Observation),
    /// The loop ended before showing another state.
    Ended,
}

/// The channel's far end is gone: the loop's thread stopped without saying it ended.
#[derive(Debug)]
pub struct Gone;

/// The reason an episode's run records when it was ended from outside.
pub const STOPPED: &str = "the episode was ended from outside (stop, reset or drop) before its last step";

/// The controller of an episode's loop: shows the caller each state, applies its command.
pub struct Remote {
    trajectory: Trajectory,
    next_ref: RefPoint,
    /// The loop's step (s) and the steps done: the next step's time is `done * dt`, as the
    /// loop computes it (not the sum of steps, which drifts in the last bit).
    dt: f64,
    done: usize,
    to_caller: Sender<Shown>,
    from_caller: Receiver<Vec<f64>>,
    first: bool,
    failure: Option<String>,
}

/// The caller's end of an episode's channels.
pub struct Caller {
    commands: Option<Sender<Vec<f64>>>,
    messages: Receiver<Shown>,
    last: Observation,
}

/// A connected pair for a loop of `dof` joints stepped every `dt` s along `trajectory`, and the
/// sender with which the loop's thread says [`Shown::Ended`] once the run returned.
pub fn pair(trajectory: Trajectory, dof: usize, dt: f64) -> (Remote, Caller, Sender<Shown>) {
    let (commands, from_caller) = channel::<Vec<f64>>();
    let (to_caller, messages) = channel::<Shown>();
    let remote = Remote { trajectory, next_ref: RefPoint::zeros(dof), dt, done: 0, to_caller: to_caller.clone(), from_caller, first: true, failure: None };
    (remote, Caller { commands: Some(commands), messages, last: Observation::empty() }, to_caller)
}

impl Caller {
    /// The loop's first message: the state at t = 0, or its end (a run of no step, or one that
    /// failed before its first). `Err(None)` when the loop asked for a command before showing a
    /// state (a broken loop), `Err(Some(Gone))` when its thread stopped without a word.
    pub fn first(&mut self) -> Result<Stepped, Option<Gone>> {
        match self.receive().map_err(Some)? {
            Shown::Observed(o) => {
                self.last = o.clone();
                Ok(Stepped::State(o))
            }
            Shown::Ended => Ok(Stepped::Ended),
            Shown::Ready => Err(None),
        }
    }

    /// Sends `tau` for one step and waits for the state the plant reached, or the loop's end.
    pub fn step(&mut self, tau: &[f64]) -> Result<Stepped, Gone> {
        if let Some(c) = &self.commands {
            // A closed channel means the loop has ended: its message says how.
            let _ = c.send(tau.to_vec());
        }
        loop {
            match self.receive()? {
                Shown::Observed(o) => self.last = o,
                Shown::Ready => return Ok(Stepped::State(self.last.clone())),
                Shown::Ended => return Ok(Stepped::Ended),
            }
        }
    }

    /// The last state shown (after the loop ended: the state it ended in).
    pub fn last(&self) -> &Observation {
        &self.last
    }

    /// Stops sending commands (the loop then fails its next step with [`STOPPED`]) and waits
    /// for its end; `Err(Gone)` when its thread stopped without saying it ended.
    pub fn stop(&mut self) -> Result<(), Gone> {
        self.commands = None;
        loop {
            if let Shown::Ended = self.receive()? {
                return Ok(());
            }
        }
    }

    fn receive(&mut self) -> Result<Shown, Gone> {
        self.messages.recv().map_err(|_| Gone)
    }
}

impl Controller for Remote {
    fn name(&self) -> &str {
        "external"
    }

    fn control(&mut self, m: &Measurement, r: &RefPoint, out: &mut ControlOutput) {
        let shown = if self.first { Shown::Observed(Observation::new(m, r)) } else { Shown::Ready };
        self.first = false;
        let _ = self.to_caller.send(shown);
        match self.from_caller.recv() {
            Ok(tau) => out.tau.copy_from_slice(&tau),
            Err(_) => {
                out.tau.fill(0.0);
                self.failure = Some(STOPPED.to_string());
            }
        }
        // The caller's command is one term, as a user's controller is.
        super::custom::one_term(m, r, out);
    }

    fn observe(&mut self, _prev: &Measurement, _applied: &nalgebra::DVector<f64>, next: &Measurement) {
        self.done += 1;
        let t = self.done as f64 * self.dt;
        self.trajectory.at_into(t, &mut self.next_ref);
        let mut shown = Observation::new(next, &self.next_ref);
        shown.t = t;
        let _ = self.to_caller.send(Shown::Observed(shown));
    }

    fn failure(&mut self) -> Option<String> {
        self.failure.take()
    }
}
