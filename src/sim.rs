//! The closed loop, one step at a time: measure -> control -> saturate -> disturb -> step ->
//! record. It owns nothing: a plant, a controller and a reference go in, a [`Tape`] comes out,
//! and an optional [`Observer`] (the MCAP logger) is shown every step without being able to
//! change it.
//!
//! Saturation is at the URDF effort limits (CONTROL.md section 4); the disturbance `tau_d` of
//! eq. 1 is added after saturation (it is an outside torque, not the motor's). A run whose state,
//! command or speed becomes non-finite or exceeds the scenario's velocity bound stops there: the
//! tape keeps every step up to it and the failure is returned beside it, never instead of it.

use crate::controller::{ControlOutput, Controller, Measurement};
use crate::error::{Error, Result};
use crate::metrics::Accumulator;
use crate::model::ArmParams;
use crate::plant::{JointState, Plant};
use crate::reference::{RefPoint, Reference};
use crate::rng::{SeededRng, Stream};
use crate::scenario::MeasurementNoise;
use nalgebra::Vector2;

/// Everything that happened in one control step, at time `t` = step * dt.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepRecord {
    /// Step index.
    pub step: usize,
    /// Time (s).
    pub t: f64,
    /// True joint state at `t` (from the plant).
    pub truth: JointState,
    /// What the controller measured at `t`.
    pub measured: Measurement,
    /// The reference at `t`.
    pub reference: RefPoint,
    /// The controller's output.
    pub out: ControlOutput,
    /// The torque the actuators delivered: `out.tau` saturated at the effort limits (N m).
    pub tau: Vector2<f64>,
    /// Whether each joint's command was clipped.
    pub saturated: [bool; 2],
    /// The disturbance torque added this step (N m).
    pub disturbance: Vector2<f64>,
    /// The measured model gap of this step against the nominal model (rad/s^2), see
    /// [`ArmParams::measured_gap`]: what a network is asked to learn.
    pub zeta_measured: Vector2<f64>,
}

impl StepRecord {
    /// The true tracking error `q - q_d` (rad): what the measures are computed on.
    pub fn error(&self) -> Vector2<f64> {
        self.truth.q - self.reference.q
    }
}

/// The recorded run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tape {
    pub dt: f64,
    pub records: Vec<StepRecord>,
}

/// Sees every step of a run; must not influence it (it gets shared references only).
pub trait Observer {
    /// Called once per step, after the step was taken; `controller` is shown read-only.
    fn on_step(&mut self, rec: &StepRecord, controller: &dyn Controller) -> Result<()>;
}

/// An observer that does nothing.
pub struct NoObserver;

impl Observer for NoObserver {
    fn on_step(&mut self, _rec: &StepRecord, _controller: &dyn Controller) -> Result<()> {
        Ok(())
    }
}

/// The loop's settings (the parts of a scenario the loop itself needs).
#[derive(Debug, Clone, Copy)]
pub struct LoopConfig {
    pub steps: usize,
    pub seed: u64,
    /// Disturbance amplitude (N m).
    pub disturbance: f64,
    pub noise: MeasurementNoise,
    pub initial: JointState,
    pub reference: Reference,
    /// Effort limits (N m).
    pub effort: Vector2<f64>,
    /// Divergence bound on joint speed (rad/s).
    pub max_velocity: f64,
    /// The controller's nominal model, for the measured gap `zeta_measured`.
    pub nominal: ArmParams,
    /// Settling band of the measures (rad).
    pub settle_band: f64,
    /// Keep every step in the tape (false: the measures are still computed, step by step).
    pub record_tape: bool,
}

/// The outcome of a run: the measures, the tape (empty unless recorded) and why it stopped
/// early (if it did).
#[derive(Debug)]
pub struct RunOutcome {
    pub tape: Tape,
    pub metrics: crate::metrics::Metrics,
    /// Steps run.
    pub steps: usize,
    pub failure: Option<Error>,
}

/// Runs the closed loop.
pub fn simulate(
    plant: &mut dyn Plant,
    controller: &mut dyn Controller,
    cfg: &LoopConfig,
    observer: &mut dyn Observer,
) -> RunOutcome {
    let dt = plant.dt();
    let mut dist_rng = SeededRng::new(cfg.seed, Stream::Disturbance);
    let mut noise_rng = SeededRng::new(cfg.seed, Stream::MeasurementNoise);
    let mut measure = |s: &JointState, t: f64| -> Measurement {
        let mut m = Measurement { t, q: s.q, qd: s.qd };
        if cfg.noise.q_std > 0.0 {
            m.q += Vector2::new(noise_rng.normal(), noise_rng.normal()) * cfg.noise.q_std;
        }
        if cfg.noise.qd_std > 0.0 {
            m.qd += Vector2::new(noise_rng.normal(), noise_rng.normal()) * cfg.noise.qd_std;
        }
        m
    };

    controller.reset();
    plant.set_state(&cfg.initial);
    let mut tape = Tape {
        dt,
        records: Vec::with_capacity(if cfg.record_tape { cfg.steps } else { 0 }),
    };
    let mut acc = Accumulator::new(dt, cfg.steps, cfg.settle_band, crate::metrics::DEFAULT_TAIL_S);
    let mut truth = plant.state();
    let mut measured = measure(&truth, 0.0);
    for step in 0..cfg.steps {
        let t = step as f64 * dt;
        if crate::interrupt::requested() {
            return done(tape, &acc, Some(Error::Interrupted { t, step }));
        }
        let reference = cfg.reference.at(t);
        let out = controller.control(&measured, &reference);
        let tau = out.tau.zip_map(&cfg.effort, |u, lim| u.clamp(-lim, lim));
        let saturated = [out.tau[0].abs() > cfg.effort[0], out.tau[1].abs() > cfg.effort[1]];
        let disturbance = if cfg.disturbance > 0.0 {
            Vector2::new(dist_rng.symmetric(cfg.disturbance), dist_rng.symmetric(cfg.disturbance))
        } else {
            Vector2::zeros()
        };
        let mut rec = StepRecord {
            step,
            t,
            truth,
            measured,
            reference,
            out,
            tau,
            saturated,
            disturbance,
            zeta_measured: Vector2::zeros(),
        };
        if let Some(what) = check_finite(&rec) {
            return done(tape, &acc, Some(Error::Diverged { t, step, what }));
        }
        plant.step(&(tau + disturbance));
        let next = plant.state();
        let next_measured = measure(&next, t + dt);
        rec.zeta_measured = cfg.nominal.measured_gap(&measured.q, &measured.qd, &tau, &next_measured.qd, dt);
        acc.push(&rec);
        if cfg.record_tape {
            tape.records.push(rec);
        }
        // The observer sees the controller as it was for this step's command, before it adapts.
        if let Err(e) = observer.on_step(&rec, controller) {
            return done(tape, &acc, Some(e));
        }
        controller.observe(&measured, &tau, &next_measured);
        if let Some(what) = check_state(&next, cfg.max_velocity) {
            return done(tape, &acc, Some(Error::Diverged { t: t + dt, step: step + 1, what }));
        }
        truth = next;
        measured = next_measured;
    }
    done(tape, &acc, None)
}

fn done(tape: Tape, acc: &Accumulator, failure: Option<Error>) -> RunOutcome {
    let metrics = acc.finish();
    RunOutcome {
        steps: acc.steps(),
        tape,
        metrics,
        failure,
    }
}

fn check_finite(rec: &StepRecord) -> Option<String> {
    if !rec.out.tau.iter().all(|v| v.is_finite()) {
        return Some(format!(
            "controller commanded a non-finite torque [{}, {}] N m",
            rec.out.tau[0], rec.out.tau[1]
        ));
    }
    None
}

fn check_state(s: &JointState, max_velocity: f64) -> Option<String> {
    for i in 0..2 {
        if !s.q[i].is_finite() || !s.qd[i].is_finite() {
            return Some(format!("joint {} state is not finite (q = {}, qd = {})", i + 1, s.q[i], s.qd[i]));
        }
        if s.qd[i].abs() > max_velocity {
            return Some(format!(
                "joint {} speed |{:.3}| rad/s exceeds the bound max_velocity = {} rad/s",
                i + 1,
                s.qd[i],
                max_velocity
            ));
        }
    }
    None
}
