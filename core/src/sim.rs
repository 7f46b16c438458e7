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
use crate::following::Motion;
use crate::metrics::{Accumulator, Metrics};
use crate::plant::{JointState, Plant};
use crate::reference::{RefPoint, Trajectory};
use crate::rng::{SeededRng, Stream};
use nalgebra::DVector;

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
#[derive(Debug, Clone, PartialEq, Default)]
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
    pub tau: DVector<f64>,
    /// Whether each joint's command was clipped.
    pub saturated: Vec<bool>,
    /// Whether each joint is at (within [`LIMIT_TOLERANCE`] of) or past a position limit.
    pub at_limit: Vec<bool>,
    /// The disturbance torque added this step (N m).
    pub disturbance: DVector<f64>,
    /// The measured model gap of this step against the nominal model (rad/s^2), see
    /// [`Nominal::measured_gap`]: what a network is asked to learn.
    pub zeta_measured: DVector<f64>,
}

impl StepRecord {
    /// A record of `n` joints, all zero.
    pub fn zeros(n: usize) -> Self {
        let z = DVector::zeros(n);
        StepRecord {
            step: 0,
            t: 0.0,
            truth: JointState::zeros(n),
            measured: Measurement::zeros(n),
            reference: RefPoint::zeros(n),
            out: ControlOutput::zeros(n),
            tau: z.clone(),
            saturated: vec![false; n],
            at_limit: vec![false; n],
            disturbance: z.clone(),
            zeta_measured: z,
        }
    }

    /// Its joint count.
    pub fn dof(&self) -> usize {
        self.tau.len()
    }

    /// The true tracking error `q - q_d` (rad) of joint `i`: what the measures are computed on.
    pub fn error_of(&self, i: usize) -> f64 {
        self.truth.q[i] - self.reference.q[i]
    }

    /// The true tracking error `q - q_d` (rad), a new vector.
    pub fn error(&self) -> DVector<f64> {
        &self.truth.q - &self.reference.q
    }
}

/// The vectors of a record, in a tape row's order.
const VECTORS: usize = 17;

/// The vectors of a tape row: each column's name and the record's field it holds, in one list
/// (the names, [`StepRecord`]'s reads and its writes are generated from it, so they cannot fall
/// out of step).
macro_rules! tape_vectors {
    ($($name:literal => $($field:ident).+),* $(,)?) => {
        /// The names of a tape row's vector columns, in order (each has one entry per joint). One
        /// name per signal: `e_measured` is the controller's error `q_measured - q_d` (what `de`
        /// and `s` are computed from too); the true error `e = q - q_d` is `q - q_ref`, the log's
        /// `e`.
        pub const TAPE_VECTORS: [&str; VECTORS] = [$($name),*];

        impl StepRecord {
            /// The record's vectors in the tape's row order (see [`Tape`]).
            fn vectors(&self) -> [&DVector<f64>; VECTORS] {
                [$(&self.$($field).+),*]
            }

            fn vectors_mut(&mut self) -> [&mut DVector<f64>; VECTORS] {
                [$(&mut self.$($field).+),*]
            }
        }
    };
}

tape_vectors! {
    "q" => truth.q,
    "qd" => truth.qd,
    "q_measured" => measured.q,
    "qd_measured" => measured.qd,
    "q_ref" => reference.q,
    "qd_ref" => reference.qd,
    "qdd_ref" => reference.qdd,
    "tau_command" => out.tau,
    "e_measured" => out.e_measured,
    "de" => out.de,
    "s" => out.s,
    "tau_nominal" => out.tau_nominal,
    "tau_switching" => out.tau_switching,
    "zeta_hat" => out.zeta_hat,
    "tau" => tau,
    "disturbance" => disturbance,
    "zeta_measured" => zeta_measured,
}

/// The recorded run: one row per step in one flat buffer (reserved once, so recording a step
/// allocates nothing). A row is `step, t, t_measured`, then each vector of [`TAPE_VECTORS`]
/// (one entry per joint), then `saturated` and `at_limit` (1.0 or 0.0 per joint).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tape {
    pub dt: f64,
    dof: usize,
    rows: usize,
    data: Vec<f64>,
}

impl Tape {
    /// An empty tape of `n` joints with room for `capacity` steps.
    pub fn new(dt: f64, n: usize, capacity: usize) -> Self {
        Tape { dt, dof: n, rows: 0, data: Vec::with_capacity(capacity * Self::width_for(n)) }
    }

    /// Entries per row for `n` joints.
    pub fn width_for(n: usize) -> usize {
        3 + (VECTORS + 2) * n
    }

    /// The joint count.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Steps recorded.
    pub fn len(&self) -> usize {
        self.rows
    }

    /// Whether no step was recorded.
    pub fn is_empty(&self) -> bool {
        self.rows == 0
    }

    /// Appends `rec` (of the tape's joint count).
    pub fn push(&mut self, rec: &StepRecord) {
        debug_assert_eq!(rec.dof(), self.dof);
        self.data.extend_from_slice(&[rec.step as f64, rec.t, rec.measured.t]);
        for v in rec.vectors() {
            self.data.extend_from_slice(v.as_slice());
        }
        self.data.extend(rec.saturated.iter().chain(&rec.at_limit).map(|b| if *b { 1.0 } else { 0.0 }));
        self.rows += 1;
    }

    /// Row `i`'s entries (see [`Tape`] for their order).
    pub fn row(&self, i: usize) -> &[f64] {
        let w = Self::width_for(self.dof);
        &self.data[i * w..(i + 1) * w]
    }

    /// The whole tape, row after row (`len() x width_for(dof())`, row-major).
    pub fn as_slice(&self) -> &[f64] {
        &self.data
    }

    /// Step `i` read into `rec` (of the tape's joint count), without allocating.
    pub fn read_into(&self, i: usize, rec: &mut StepRecord) {
        let n = self.dof;
        let row = self.row(i);
        rec.step = row[0] as usize;
        rec.t = row[1];
        rec.measured.t = row[2];
        for (k, v) in rec.vectors_mut().into_iter().enumerate() {
            v.copy_from_slice(&row[3 + k * n..3 + (k + 1) * n]);
        }
        let flags = &row[3 + VECTORS * n..];
        for j in 0..n {
            rec.saturated[j] = flags[j] != 0.0;
            rec.at_limit[j] = flags[n + j] != 0.0;
        }
    }

    /// Step `i` (a new record).
    pub fn get(&self, i: usize) -> StepRecord {
        let mut rec = StepRecord::zeros(self.dof);
        self.read_into(i, &mut rec);
        rec
    }

    /// The last step, if any.
    pub fn last(&self) -> Option<StepRecord> {
        self.rows.checked_sub(1).map(|i| self.get(i))
    }

    /// Every step, in order (each a new record).
    pub fn records(&self) -> impl ExactSizeIterator<Item = StepRecord> + '_ {
        (0..self.rows).map(|i| self.get(i))
    }

    /// Column `name` of [`TAPE_VECTORS`] for every joint: one row per step, one column per
    /// joint.
    pub fn matrix(&self, name: &str) -> Option<nalgebra::DMatrix<f64>> {
        let k = TAPE_VECTORS.iter().position(|c| *c == name)?;
        let (n, at) = (self.dof, 3 + k * self.dof);
        Some(nalgebra::DMatrix::from_fn(self.rows, n, |i, j| self.row(i)[at + j]))
    }

    /// The times of the steps (s).
    pub fn times(&self) -> Vec<f64> {
        (0..self.rows).map(|i| self.row(i)[1]).collect()
    }

    /// Every measure of the tape (see `metrics`), settling band `band` (rad), tail `tail_s` (s).
    pub fn metrics(&self, band: f64, tail_s: f64) -> Metrics {
        let n = self.dof;
        let mut acc = Accumulator::new(n, self.dt, self.rows, band, tail_s);
        let mut rec = StepRecord::zeros(n);
        let mut e = vec![0.0; n];
        for i in 0..self.rows {
            self.read_into(i, &mut rec);
            for (j, ej) in e.iter_mut().enumerate() {
                *ej = rec.error_of(j);
            }
            acc.push(&e, rec.tau.as_slice(), &rec.saturated);
        }
        acc.finish()
    }
}

/// Sees every step of a run; must not influence it (it gets shared references only).
pub trait Observer {
    /// Called once per step, after the step was taken; `controller` is shown read-only.
    fn on_step(&mut self, rec: &StepRecord, controller: &dyn Controller) -> Result<()>;
    /// Whether step `step`'s record needs its measured model gap (`zeta_measured`, one more
    /// evaluation of the nominal model); when neither this nor the tape needs it, it is zero.
    fn wants_gap(&self, _step: usize) -> bool {
        true
    }
}

/// An observer that does nothing.
pub struct NoObserver;

impl Observer for NoObserver {
    fn on_step(&mut self, _rec: &StepRecord, _controller: &dyn Controller) -> Result<()> {
        Ok(())
    }

    fn wants_gap(&self, _step: usize) -> bool {
        false
    }
}

/// The loop's settings (the parts of a scenario the loop itself needs), for an arm of
/// [`LoopConfig::dof`] joints (every per-joint field has that many entries).
#[derive(Debug, Clone)]
pub struct LoopConfig {
    pub steps: usize,
    pub seed: u64,
    /// Disturbance amplitude per joint (N m).
    pub disturbance: DVector<f64>,
    pub noise: MeasurementNoise,
    pub initial: JointState,
    pub reference: Trajectory,
    /// Effort limits (N m).
    pub effort: DVector<f64>,
    /// Position limits per joint (`None`: continuous), for the at-limit flags.
    pub limits: Vec<Option<(f64, f64)>>,
    /// Divergence bound on joint speed (rad/s).
    pub max_velocity: f64,
    /// The controller's nominal model, for the measured gap `zeta_measured`.
    pub nominal: Nominal,
    /// Settling band of the measures (rad).
    pub settle_band: f64,
    /// Keep every step in the tape (false: the measures are still computed, step by step).
    pub record_tape: bool,
}

impl LoopConfig {
    /// The joint count.
    pub fn dof(&self) -> usize {
        self.effort.len()
    }

    /// An error naming the first per-joint field whose count is not the plant's `n`.
    fn check(&self, n: usize) -> Result<()> {
        let counts = [
            ("disturbance", self.disturbance.len()),
            ("initial.q", self.initial.q.len()),
            ("initial.qd", self.initial.qd.len()),
            ("reference", self.reference.dof()),
            ("effort", self.effort.len()),
            ("limits", self.limits.len()),
            ("nominal", self.nominal.dof()),
        ];
        match counts.iter().find(|(_, k)| *k != n) {
            Some((field, k)) => Err(Error::param(*field, k, format!("joints in the loop's {field}, for a plant of {n}"))),
            None => Ok(()),
        }
    }
}

/// The outcome of a run: the measures, the tape (empty unless recorded) and why it stopped
/// early (if it did).
#[derive(Debug)]
pub struct RunOutcome {
    pub tape: Tape,
    pub metrics: crate::metrics::Metrics,
    /// The ranges and limit counts of every joint, for [`crate::following`]'s check.
    pub motion: Motion,
    /// Steps run.
    pub steps: usize,
    pub failure: Option<Error>,
}

/// Adds measurement noise to `m` (joint order, joint 1 first, as the two-joint loop always drew).
fn add_noise(m: &mut Measurement, noise: &MeasurementNoise, rng: &mut SeededRng) {
    if noise.q_std > 0.0 {
        for v in m.q.iter_mut() {
            *v += rng.normal() * noise.q_std;
        }
    }
    if noise.qd_std > 0.0 {
        for v in m.qd.iter_mut() {
            *v += rng.normal() * noise.qd_std;
        }
    }
}

/// Runs the closed loop. Every vector is sized once, here, for the plant's joint count; a
/// configuration of another count is a failure of step 0.
pub fn simulate(plant: &mut dyn Plant, controller: &mut dyn Controller, cfg: &LoopConfig, observer: &mut dyn Observer) -> RunOutcome {
    let dt = plant.dt();
    let n = plant.dof();
    let mut tape = Tape::new(dt, n, if cfg.record_tape { cfg.steps } else { 0 });
    let mut acc = Accumulator::new(n, dt, cfg.steps, cfg.settle_band, crate::metrics::DEFAULT_TAIL_S);
    let mut motion = Motion::new(n);
    if let Err(e) = cfg.check(n) {
        return done(tape, &acc, motion, Some(e));
    }
    let mut nominal = cfg.nominal.clone();
    let mut dist_rng = SeededRng::new(cfg.seed, Stream::Disturbance);
    let mut noise_rng = SeededRng::new(cfg.seed, Stream::MeasurementNoise);

    controller.reset();
    plant.set_state(&cfg.initial);
    // This step's record (its `truth` and `measured` are the state at `t`), the next state and
    // its measurement, the plant's input, and the error the measures take.
    let mut rec = StepRecord::zeros(n);
    let mut next = JointState::zeros(n);
    let mut next_measured = Measurement::zeros(n);
    let mut input = DVector::zeros(n);
    let mut error = vec![0.0; n];
    plant.state_into(&mut rec.truth);
    rec.measured.q.copy_from(&rec.truth.q);
    rec.measured.qd.copy_from(&rec.truth.qd);
    add_noise(&mut rec.measured, &cfg.noise, &mut noise_rng);
    let disturbed = cfg.disturbance.iter().any(|a| *a > 0.0);
    for step in 0..cfg.steps {
        let t = step as f64 * dt;
        if crate::interrupt::requested() {
            return done(tape, &acc, motion, Some(Error::Interrupted { t, step }));
        }
        rec.step = step;
        rec.t = t;
        cfg.reference.at_into(t, &mut rec.reference);
        controller.control(&rec.measured, &rec.reference, &mut rec.out);
        if let Some(reason) = controller.failure() {
            return done(tape, &acc, motion, Some(Error::ControllerFailed { controller: controller.name().to_string(), t, step, reason }));
        }
        if let Some(len) = resized(&rec.out, n) {
            // Everything after it (the saturation, the tape's rows, the log's joints) indexes
            // the arm's n entries: a failure of this step, not a panic.
            let why = format!("resized its output vectors (one has {len} entries; the arm has {n} joints): a controller writes into the vectors it is given");
            return done(tape, &acc, motion, Some(Error::param("controller", controller.name(), why)));
        }
        for i in 0..n {
            let (u, lim) = (rec.out.tau[i], cfg.effort[i]);
            rec.tau[i] = u.clamp(-lim, lim);
            rec.saturated[i] = u.abs() > lim;
            let q = rec.truth.q[i];
            rec.at_limit[i] = cfg.limits[i].is_some_and(|(lo, hi)| q <= lo + LIMIT_TOLERANCE || q >= hi - LIMIT_TOLERANCE);
            rec.disturbance[i] = if disturbed { dist_rng.symmetric(cfg.disturbance[i]) } else { 0.0 };
            rec.zeta_measured[i] = 0.0;
        }
        if let Some(what) = check_finite(&rec) {
            return done(tape, &acc, motion, Some(Error::Diverged { t, step, what }));
        }
        for i in 0..n {
            input[i] = rec.tau[i] + rec.disturbance[i];
        }
        plant.step(&input);
        plant.state_into(&mut next);
        next_measured.t = t + dt;
        next_measured.q.copy_from(&next.q);
        next_measured.qd.copy_from(&next.qd);
        add_noise(&mut next_measured, &cfg.noise, &mut noise_rng);
        if cfg.record_tape || observer.wants_gap(step) {
            let gap = nominal.measured_gap(&rec.measured.q, &rec.measured.qd, &rec.tau, &next_measured.qd, dt);
            rec.zeta_measured.copy_from(gap);
        }
        for (j, e) in error.iter_mut().enumerate() {
            *e = rec.error_of(j);
        }
        acc.push(&error, rec.tau.as_slice(), &rec.saturated);
        motion.push(rec.truth.q.as_slice(), rec.truth.qd.as_slice(), rec.reference.q.as_slice(), rec.out.tau.as_slice(), &rec.saturated, &rec.at_limit);
        if cfg.record_tape {
            tape.push(&rec);
        }
        // The observer sees the controller as it was for this step's command, before it adapts.
        if let Err(e) = observer.on_step(&rec, controller) {
            return done(tape, &acc, motion, Some(e));
        }
        controller.observe(&rec.measured, &rec.tau, &next_measured);
        if let Some(what) = check_state(&next, cfg.max_velocity) {
            return done(tape, &acc, motion, Some(Error::Diverged { t: t + dt, step: step + 1, what }));
        }
        std::mem::swap(&mut rec.truth, &mut next);
        std::mem::swap(&mut rec.measured, &mut next_measured);
    }
    done(tape, &acc, motion, None)
}

fn done(tape: Tape, acc: &Accumulator, motion: Motion, failure: Option<Error>) -> RunOutcome {
    let metrics = acc.finish();
    RunOutcome {
        steps: acc.steps(),
        tape,
        metrics,
        motion,
        failure,
    }
}

/// The length of the first output vector that is not the arm's `n`, if any.
fn resized(o: &ControlOutput, n: usize) -> Option<usize> {
    [o.tau.len(), o.e_measured.len(), o.de.len(), o.s.len(), o.tau_nominal.len(), o.tau_switching.len(), o.zeta_hat.len()].into_iter().find(|l| *l != n)
}

fn check_finite(rec: &StepRecord) -> Option<String> {
    if !rec.out.tau.iter().all(|v| v.is_finite()) {
        let list: Vec<String> = rec.out.tau.iter().map(|v| v.to_string()).collect();
        return Some(format!("controller commanded a non-finite torque [{}] N m", list.join(", ")));
    }
    None
}

fn check_state(s: &JointState, max_velocity: f64) -> Option<String> {
    for i in 0..s.q.len() {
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
