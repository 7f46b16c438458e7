//! The closed loop, one step at a time: measure -> control -> saturate -> disturb -> step ->
//! record. It owns nothing: a plant, a controller and a reference go in, a [`Tape`] comes out,
//! and an optional [`Observer`] (the MCAP logger) is shown every step without being able to
//! change it.
//!
//! Saturation is at the URDF effort limits (CONTROL.md section 4); the disturbance `tau_d` of
//! eq. 1 is added after saturation (it is an outside torque, not the motor's). A run whose state,
//! command or speed becomes non-finite or exceeds the scenario's velocity bound stops there: the
//! tape keeps every step up to it and the failure is returned beside it, never instead of it.

use crate::controller::{ControlOutput, Controller, Measurement, Nominal};
use crate::error::{Error, Result};
use crate::metrics::{Accumulator, Metrics};
use crate::plant::{JointState, Plant};
use crate::reference::{RefPoint, Trajectory};
use crate::rng::{SeededRng, Stream};
use nalgebra::SVector;

/// How close to a position limit a joint counts as at it (rad or m).
pub const LIMIT_TOLERANCE: f64 = 1e-3;

/// Gaussian measurement noise on what the controller reads (standard deviations; 0 = off).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MeasurementNoise {
    /// On joint positions (rad).
    pub q_std: f64,
    /// On joint velocities (rad/s).
    pub qd_std: f64,
}

/// Everything that happened in one control step, at time `t` = step * dt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepRecord<const N: usize> {
    /// Step index.
    pub step: usize,
    /// Time (s).
    pub t: f64,
    /// True joint state at `t` (from the plant).
    pub truth: JointState<N>,
    /// What the controller measured at `t`.
    pub measured: Measurement<N>,
    /// The reference at `t`.
    pub reference: RefPoint<N>,
    /// The controller's output.
    pub out: ControlOutput<N>,
    /// The torque the actuators delivered: `out.tau` saturated at the effort limits (N m).
    pub tau: SVector<f64, N>,
    /// Whether each joint's command was clipped.
    pub saturated: [bool; N],
    /// Whether each joint is at (within [`LIMIT_TOLERANCE`] of) or past a position limit.
    pub at_limit: [bool; N],
    /// The disturbance torque added this step (N m).
    pub disturbance: SVector<f64, N>,
    /// The measured model gap of this step against the nominal model (rad/s^2), see
    /// [`Nominal::measured_gap`]: what a network is asked to learn.
    pub zeta_measured: SVector<f64, N>,
}

impl<const N: usize> StepRecord<N> {
    /// The true tracking error `q - q_d` (rad): what the measures are computed on.
    pub fn error(&self) -> SVector<f64, N> {
        self.truth.q - self.reference.q
    }
}

/// The recorded run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tape<const N: usize> {
    pub dt: f64,
    pub records: Vec<StepRecord<N>>,
}

impl<const N: usize> Tape<N> {
    /// Every measure of the tape (see `metrics`), settling band `band` (rad), tail `tail_s` (s).
    pub fn metrics(&self, band: f64, tail_s: f64) -> Metrics {
        let mut acc = Accumulator::new(N, self.dt, self.records.len(), band, tail_s);
        for r in &self.records {
            acc.push(r.error().as_slice(), r.tau.as_slice(), &r.saturated);
        }
        acc.finish()
    }
}

/// Sees every step of a run; must not influence it (it gets shared references only).
pub trait Observer<const N: usize> {
    /// Called once per step, after the step was taken; `controller` is shown read-only.
    fn on_step(&mut self, rec: &StepRecord<N>, controller: &dyn Controller<N>) -> Result<()>;
    /// Whether step `step`'s record needs its measured model gap (`zeta_measured`, one more
    /// evaluation of the nominal model); when neither this nor the tape needs it, it is zero.
    fn wants_gap(&self, _step: usize) -> bool {
        true
    }
}

/// An observer that does nothing.
pub struct NoObserver;

impl<const N: usize> Observer<N> for NoObserver {
    fn on_step(&mut self, _rec: &StepRecord<N>, _controller: &dyn Controller<N>) -> Result<()> {
        Ok(())
    }

    fn wants_gap(&self, _step: usize) -> bool {
        false
    }
}

/// The loop's settings (the parts of a scenario the loop itself needs).
#[derive(Debug, Clone)]
pub struct LoopConfig<const N: usize> {
    pub steps: usize,
    pub seed: u64,
    /// Disturbance amplitude per joint (N m).
    pub disturbance: SVector<f64, N>,
    pub noise: MeasurementNoise,
    pub initial: JointState<N>,
    pub reference: Trajectory<N>,
    /// Effort limits (N m).
    pub effort: SVector<f64, N>,
    /// Position limits per joint (`None`: continuous), for the at-limit flags.
    pub limits: [Option<(f64, f64)>; N],
    /// Divergence bound on joint speed (rad/s).
    pub max_velocity: f64,
    /// The controller's nominal model, for the measured gap `zeta_measured`.
    pub nominal: Nominal<N>,
    /// Settling band of the measures (rad).
    pub settle_band: f64,
    /// Keep every step in the tape (false: the measures are still computed, step by step).
    pub record_tape: bool,
}

/// The outcome of a run: the measures, the tape (empty unless recorded) and why it stopped
/// early (if it did).
#[derive(Debug)]
pub struct RunOutcome<const N: usize> {
    pub tape: Tape<N>,
    pub metrics: crate::metrics::Metrics,
    /// Steps run.
    pub steps: usize,
    pub failure: Option<Error>,
}

/// Runs the closed loop.
pub fn simulate<const N: usize>(
    plant: &mut dyn Plant<N>,
    controller: &mut dyn Controller<N>,
    cfg: &LoopConfig<N>,
    observer: &mut dyn Observer<N>,
) -> RunOutcome<N> {
    let dt = plant.dt();
    let mut nominal = cfg.nominal.clone();
    let mut dist_rng = SeededRng::new(cfg.seed, Stream::Disturbance);
    let mut noise_rng = SeededRng::new(cfg.seed, Stream::MeasurementNoise);
    // Draws in joint order (joint 1 first), as the two-joint loop always did.
    let mut measure = |s: &JointState<N>, t: f64| -> Measurement<N> {
        let mut m = Measurement { t, q: s.q, qd: s.qd };
        if cfg.noise.q_std > 0.0 {
            m.q += SVector::<f64, N>::from_fn(|_, _| noise_rng.normal()) * cfg.noise.q_std;
        }
        if cfg.noise.qd_std > 0.0 {
            m.qd += SVector::<f64, N>::from_fn(|_, _| noise_rng.normal()) * cfg.noise.qd_std;
        }
        m
    };

    controller.reset();
    plant.set_state(&cfg.initial);
    let mut tape = Tape {
        dt,
        records: Vec::with_capacity(if cfg.record_tape { cfg.steps } else { 0 }),
    };
    let mut acc = Accumulator::new(N, dt, cfg.steps, cfg.settle_band, crate::metrics::DEFAULT_TAIL_S);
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
        let saturated: [bool; N] = std::array::from_fn(|i| out.tau[i].abs() > cfg.effort[i]);
        let at_limit: [bool; N] = std::array::from_fn(|i| {
            cfg.limits[i].is_some_and(|(lo, hi)| truth.q[i] <= lo + LIMIT_TOLERANCE || truth.q[i] >= hi - LIMIT_TOLERANCE)
        });
        let disturbance = if cfg.disturbance.iter().any(|a| *a > 0.0) {
            SVector::<f64, N>::from_fn(|i, _| dist_rng.symmetric(cfg.disturbance[i]))
        } else {
            SVector::zeros()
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
            at_limit,
            disturbance,
            zeta_measured: SVector::zeros(),
        };
        if let Some(what) = check_finite(&rec) {
            return done(tape, &acc, Some(Error::Diverged { t, step, what }));
        }
        plant.step(&(tau + disturbance));
        let next = plant.state();
        let next_measured = measure(&next, t + dt);
        if cfg.record_tape || observer.wants_gap(step) {
            rec.zeta_measured = nominal.measured_gap(&measured.q, &measured.qd, &tau, &next_measured.qd, dt);
        }
        acc.push(rec.error().as_slice(), rec.tau.as_slice(), &rec.saturated);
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

fn done<const N: usize>(tape: Tape<N>, acc: &Accumulator, failure: Option<Error>) -> RunOutcome<N> {
    let metrics = acc.finish();
    RunOutcome {
        steps: acc.steps(),
        tape,
        metrics,
        failure,
    }
}

fn check_finite<const N: usize>(rec: &StepRecord<N>) -> Option<String> {
    if !rec.out.tau.iter().all(|v| v.is_finite()) {
        let list: Vec<String> = rec.out.tau.iter().map(|v| v.to_string()).collect();
        return Some(format!("controller commanded a non-finite torque [{}] N m", list.join(", ")));
    }
    None
}

fn check_state<const N: usize>(s: &JointState<N>, max_velocity: f64) -> Option<String> {
    for i in 0..N {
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
