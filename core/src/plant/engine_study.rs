//! The engine's cost and accuracy by configuration (issue 12): for a chain, per
//! [`EngineConfig`], the median cost of one [`ChainRapierPlant`] step, and the open-loop error
//! of the engine against the chain's RK4 twin ([`ChainPlant`]: the recursive algorithms of the
//! same rigid-body model, `M(q) q'' = tau - Vm q' - G - F q' + f` with exact Coulomb friction
//! `f`, eq. 1 for n joints) under one fixed, smooth torque profile.
//!
//! Apples to apples: both plants are built from the same chain (masses, inertias, axes,
//! viscous damping `F`), the same gravity (`crate::model::GRAVITY` along -z, both), the same
//! start (at rest, the engine's read-back start compared with the one asked for) and the same
//! torques held over each step. Both plants' dry friction is exact Coulomb (rapier's
//! `frictionloss` rows, the RK4 plant's stick/slip), but their stick/slip events fall at their
//! own time steps, which an open-loop error would mix with the integration's: the study chain
//! has its dry friction set to zero on both sides ([`study_chain`]), damping kept. The engine integrates semi-implicitly (damping and
//! Coriolis implicit, one mass matrix per substep), the RK4 plant explicitly at the same `dt`:
//! the difference is the engine's discretization error (RK4's is orders of magnitude smaller).
//!
//! The torque profile ([`TorqueProfile`]) holds the arm where it starts (the gravity torque of
//! the start pose) and swings each joint by a small cosine acceleration, each torque clamped
//! to the joint's effort. It is open loop: the arm sags away from the start, identically in an
//! exact integrator; the comparison stops early if the RK4 arm comes within [`LIMIT_GUARD`] of
//! a limit (the engine enforces limits, the RK4 plant has none).

use super::engine::EngineConfig;
use super::ChainRapierPlant;
use crate::chain::Chain;
use crate::dynamics::{crba, gravity, ChainPlant, Data, Model};
use crate::error::{Error, Result};
use std::time::Instant;

/// The open-loop comparison stops when the RK4 arm is this close to a limit (rad or m).
pub const LIMIT_GUARD: f64 = 0.05;

/// The chain of the study: `chain` with its dry friction set to zero, damping kept (see the
/// module note).
pub fn study_chain(chain: &Chain) -> Chain {
    let mut c = chain.clone();
    for j in &mut c.joints {
        j.friction = 0.0;
    }
    c
}

/// The start pose of the study: each limited joint 0.1 past the middle of its range (0.3 rad
/// for a joint without limits), so that no joint starts at a symmetric point.
pub fn start_pose(chain: &Chain) -> Vec<f64> {
    chain
        .joints
        .iter()
        .map(|j| j.kind.limits().map_or(0.3, |(lower, upper)| 0.5 * (lower + upper) + 0.1))
        .collect()
}

/// The fixed torque profile of the open-loop comparison:
/// `tau(t) = clamp(G(q0) + M(q0) a(t), -effort, effort)`, `a_i(t) = 0.5 cos((3 + 0.5 i) t)`
/// rad/s^2: the torques that, at the start pose, hold the arm against gravity and accelerate
/// each joint by a cosine whose swing, `0.5 / w_i^2` (<= 0.056 rad), has no drift. Open loop,
/// the arm still sags away from the start (it is held, not balanced).
#[derive(Debug, Clone)]
pub struct TorqueProfile {
    hold: Vec<f64>,
    inertia: nalgebra::DMatrix<f64>,
    effort: Vec<f64>,
    acc: Vec<f64>,
}

impl TorqueProfile {
    /// The profile of `chain` started at `q0`.
    pub fn new(chain: &Chain, q0: &[f64]) -> Self {
        let model = Model::from_chain(chain);
        let mut data = Data::new(&model);
        let hold = gravity(&model, &mut data, q0).as_slice().to_vec();
        let inertia = crba(&model, &mut data, q0).clone();
        // A URDF without an effort (0) is not clamped.
        let effort = chain.joints.iter().map(|j| j.effort_limit()).collect();
        TorqueProfile { hold, inertia, effort, acc: vec![0.0; chain.dof()] }
    }

    /// The torques at time `t` (s) into `out`.
    pub fn torque(&mut self, t: f64, out: &mut [f64]) {
        for (i, a) in self.acc.iter_mut().enumerate() {
            *a = 0.5 * ((3.0 + 0.5 * i as f64) * t).cos();
        }
        for (i, o) in out.iter_mut().enumerate() {
            let raw = self.hold[i] + (0..self.acc.len()).map(|k| self.inertia[(i, k)] * self.acc[k]).sum::<f64>();
            *o = raw.clamp(-self.effort[i], self.effort[i]);
        }
    }
}

/// The open-loop figure of one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OpenLoop {
    /// max over steps and joints of |q_engine - q_rk4| (rad or m).
    pub max_error: f64,
    /// When that maximum was reached (s).
    pub at: f64,
    /// How long the two were compared (s): the duration asked for, or less if the RK4 arm came
    /// within [`LIMIT_GUARD`] of a limit.
    pub compared: f64,
    /// The joint (chain index) of the maximum.
    pub joint: usize,
}

fn near_limit(chain: &Chain, q: &[f64]) -> bool {
    chain.joints.iter().zip(q).any(|(j, &x)| match j.kind.limits() {
        Some((lower, upper)) => x < lower + LIMIT_GUARD || x > upper - LIMIT_GUARD,
        None => false,
    })
}

/// Runs the engine (built from `urdf_text` and `chain` with `config`) and the RK4 plant of the
/// same chain side by side for `duration` (s) at `dt` under [`TorqueProfile`] from
/// [`start_pose`], at rest. Pass the [`study_chain`] for the apples-to-apples comparison.
pub fn open_loop(urdf_text: &str, chain: &Chain, dt: f64, config: &EngineConfig, duration: f64) -> Result<OpenLoop> {
    let n = chain.dof();
    let mut engine = ChainRapierPlant::with_config(urdf_text, chain, dt, config)?;
    let mut rk4 = ChainPlant::new(Model::from_chain(chain), dt);
    let q0 = start_pose(chain);
    let zero = vec![0.0; n];
    engine.set_state(&q0, &zero);
    rk4.set_state(&q0, &zero);
    let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
    engine.state(&mut q, &mut qd);
    // The engine stores f32: its start is q0 to within f32 rounding, not exactly.
    let start_gap = q.iter().zip(&q0).fold(0.0f64, |w, (a, b)| w.max((a - b).abs()));
    if start_gap > 1e-5 {
        return Err(Error::Engine { file: chain.source.clone(), reason: format!("the engine was placed {start_gap:.3e} away from the start pose") });
    }
    let mut profile = TorqueProfile::new(chain, &q0);
    let mut tau = vec![0.0; n];
    let mut out = OpenLoop { max_error: 0.0, at: 0.0, compared: 0.0, joint: 0 };
    let steps = (duration / dt).round() as usize;
    for k in 0..steps {
        profile.torque(k as f64 * dt, &mut tau);
        engine.step(&tau);
        rk4.step(&tau).map_err(|e| Error::Engine { file: chain.source.clone(), reason: format!("RK4 plant: {e:?}") })?;
        if near_limit(chain, rk4.q().as_slice()) {
            break;
        }
        engine.state(&mut q, &mut qd);
        let t = (k + 1) as f64 * dt;
        for (i, (a, b)) in q.iter().zip(rk4.q().iter()).enumerate() {
            let e = (a - b).abs();
            if !e.is_finite() {
                return Err(Error::Engine { file: chain.source.clone(), reason: format!("joint {i} went non-finite at t = {t} s") });
            }
            if e > out.max_error {
                out = OpenLoop { max_error: e, at: t, compared: out.compared, joint: i };
            }
        }
        out.compared = t;
    }
    Ok(out)
}

/// The cost of one plant step (µs): median, min and max over repeats.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepCost {
    pub median_us: f64,
    pub min_us: f64,
    pub max_us: f64,
}

/// Times `steps` engine steps under the study's torque profile from its start, `repeats` times
/// (a new engine each time, built outside the timing), and returns the per-step cost.
pub fn step_cost(urdf_text: &str, chain: &Chain, dt: f64, config: &EngineConfig, steps: usize, repeats: usize) -> Result<StepCost> {
    let n = chain.dof();
    let q0 = start_pose(chain);
    let mut profile = TorqueProfile::new(chain, &q0);
    // The torques are computed beforehand, so that only the plant step is timed.
    let mut taus = vec![0.0; n * steps];
    for (k, tau) in taus.chunks_mut(n).enumerate() {
        profile.torque(k as f64 * dt, tau);
    }
    let mut per_step = Vec::with_capacity(repeats.max(1));
    for _ in 0..repeats.max(1) {
        let mut engine = ChainRapierPlant::with_config(urdf_text, chain, dt, config)?;
        engine.set_state(&q0, &vec![0.0; n]);
        let t = Instant::now();
        for tau in taus.chunks(n) {
            engine.step(tau);
        }
        per_step.push(t.elapsed().as_secs_f64() / steps.max(1) as f64 * 1e6);
    }
    per_step.sort_by(f64::total_cmp);
    Ok(StepCost { median_us: per_step[per_step.len() / 2], min_us: per_step[0], max_us: per_step[per_step.len() - 1] })
}

/// One configuration's row of the study.
#[derive(Debug, Clone)]
pub struct StudyRow {
    pub config: EngineConfig,
    pub cost: StepCost,
    pub open_loop: OpenLoop,
}

/// Both figures for every configuration, on the [`study_chain`] of `chain`. The timing repeats
/// go round the configurations (repeat 1 of each, then repeat 2 of each, ...), so that a busy
/// minute of a shared machine falls on all of them alike and their ratios stay comparable.
pub fn study(urdf_text: &str, chain: &Chain, dt: f64, configs: &[EngineConfig], duration: f64, steps: usize, repeats: usize) -> Result<Vec<StudyRow>> {
    let chain = study_chain(chain);
    let mut samples: Vec<Vec<f64>> = vec![Vec::new(); configs.len()];
    for _ in 0..repeats.max(1) {
        for (c, config) in configs.iter().enumerate() {
            samples[c].push(step_cost(urdf_text, &chain, dt, config, steps, 1)?.median_us);
        }
    }
    configs
        .iter()
        .zip(samples)
        .map(|(config, mut s)| {
            s.sort_by(f64::total_cmp);
            let cost = StepCost { median_us: s[s.len() / 2], min_us: s[0], max_us: s[s.len() - 1] };
            Ok(StudyRow { config: config.clone(), cost, open_loop: open_loop(urdf_text, &chain, dt, config, duration)? })
        })
        .collect()
}
