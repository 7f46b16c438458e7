//! Controllers: what the arm is told to do. A controller sees only measurements, the reference
//! and its own copy of the *nominal* model (CONTROL.md section 2); it never imports a plant.
//!
//! All of the paper's controllers share the sliding-mode law of eq. 13 ([`sliding_law`]):
//! `u = M_n ( -(f_n + zeta_hat) + q_d'' - beta e' - k sat(S/delta) )`, `S = e' + beta e` (eq. 5),
//! `e = q - q_d`. They differ only in where `zeta_hat` comes from. The baselines (CONTROL.md
//! section 9, not in the paper) use the same nominal model and measurements: computed torque
//! ([`Ctc`]), PID with gravity compensation ([`Pid`]) and super-twisting SMC ([`Stsmc`]).
//! Users plug their own controller in by implementing [`Controller`].

pub mod adaptive;
mod ctc;
pub mod nn;
mod nnsmc;
pub mod nominal;
mod pid;
mod smc;
mod stsmc;

pub use adaptive::{AdaptiveConfig, Annsmc};
pub use ctc::{Ctc, CtcGains};
pub use nn::Network;
pub use nnsmc::NnSmc;
pub use nominal::Nominal;
pub use pid::{Pid, PidGains, PID_DEFAULT_OMEGA};
pub use smc::Smc;
pub use stsmc::{Stsmc, StsmcGains};

use crate::error::{Error, Result};
use crate::joints::PerJoint;
use crate::reference::RefPoint;
use nalgebra::SVector;

/// What the controller is given each step: measured (possibly noisy) joint state at time `t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement<const N: usize> {
    /// Time (s).
    pub t: f64,
    /// Measured joint positions (rad, or m).
    pub q: SVector<f64, N>,
    /// Measured joint velocities (rad/s, or m/s).
    pub qd: SVector<f64, N>,
}

impl<const N: usize> Default for Measurement<N> {
    fn default() -> Self {
        Measurement { t: 0.0, q: SVector::zeros(), qd: SVector::zeros() }
    }
}

/// A controller's command and the internal signals worth logging.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlOutput<const N: usize> {
    /// Commanded joint torque before saturation (N m).
    pub tau: SVector<f64, N>,
    /// Tracking error `e = q - q_d` (rad).
    pub e: SVector<f64, N>,
    /// Its derivative `e' = q' - q_d'` (rad/s).
    pub de: SVector<f64, N>,
    /// Sliding variable `S = e' + beta e` (rad/s).
    pub s: SVector<f64, N>,
    /// The equivalent-control part of `tau` (N m).
    pub tau_nominal: SVector<f64, N>,
    /// The switching part of `tau`, `-M_n k sat(S/delta)` (N m).
    pub tau_switching: SVector<f64, N>,
    /// The estimate of the unknown dynamics used (rad/s^2); zero for SMC.
    pub zeta_hat: SVector<f64, N>,
}

impl<const N: usize> Default for ControlOutput<N> {
    fn default() -> Self {
        let z = SVector::zeros();
        ControlOutput { tau: z, e: z, de: z, s: z, tau_nominal: z, tau_switching: z, zeta_hat: z }
    }
}

/// A feedback controller for an arm of `N` joints.
pub trait Controller<const N: usize> {
    /// Name for tables and logs.
    fn name(&self) -> &str;
    /// The command for this step.
    fn control(&mut self, m: &Measurement<N>, r: &RefPoint<N>) -> ControlOutput<N>;
    /// Told after each step: the torque that was actually applied (after saturation, without the
    /// unknown disturbance) and the next measurement. Learning controllers adapt here.
    fn observe(&mut self, _prev: &Measurement<N>, _applied: &SVector<f64, N>, _next: &Measurement<N>) {}
    /// Back to the state it had before the run.
    fn reset(&mut self) {}
    /// The network's state, for controllers that have one (logged on `/nn/state`): a new
    /// snapshot through [`Controller::nn_state_into`].
    fn nn_state(&self) -> Option<NnState> {
        let mut s = NnState::default();
        self.nn_state_into(&mut s).then_some(s)
    }
    /// The network's state written into `out` (whose vectors keep their capacity, so the log's
    /// sampled path allocates nothing), true; false, and `out` untouched, for controllers
    /// without a network (the default). A controller with a network implements this one, with
    /// [`NnState::fill`] (ANNSMC and NNSMC do).
    fn nn_state_into(&self, _out: &mut NnState) -> bool {
        false
    }
    /// Whether the projection changed this step's update of (Wk, Wj), for adaptive
    /// controllers: what the log checks every step (the whole [`NnState`] is taken only for
    /// the logged samples and the events).
    fn projecting(&self) -> Option<(bool, bool)> {
        None
    }
}

/// A snapshot of a controller's network for the log: flat weights (Foxglove cannot plot
/// arrays of arrays), Frobenius norms, and the projection's bounds and activity.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct NnState {
    /// `Wj` row-major (inputs x hidden, 5 x 5 on two joints).
    pub wj: Vec<f64>,
    /// `Wk` row-major (hidden x outputs, 5 x 2 on two joints).
    pub wk: Vec<f64>,
    pub wj_norm: f64,
    pub wk_norm: f64,
    /// Projection bounds (MB2 on |Wj|, MB on |Wk|); absent for frozen networks.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wj_bound: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wk_bound: Option<f64>,
    /// Whether the projection modified this step's update.
    pub wj_projecting: bool,
    pub wk_projecting: bool,
}

impl NnState {
    /// Snapshot of `net` into `self`, with `((MB, MB2), (projecting Wk, projecting Wj))` if
    /// adaptive: the weight vectors keep their capacity (no allocation once they have held the
    /// network: the log's per-sample path).
    pub fn fill<const N: usize>(&mut self, net: &Network<N>, adaptive: Option<((f64, f64), (bool, bool))>) {
        let rows = |m: &nalgebra::DMatrix<f64>, out: &mut Vec<f64>| {
            out.clear();
            for r in 0..m.nrows() {
                out.extend((0..m.ncols()).map(|c| m[(r, c)]));
            }
        };
        rows(&net.wj, &mut self.wj);
        rows(&net.wk, &mut self.wk);
        self.wj_norm = net.wj.norm();
        self.wk_norm = net.wk.norm();
        self.wj_bound = adaptive.map(|a| a.0 .1);
        self.wk_bound = adaptive.map(|a| a.0 .0);
        self.wj_projecting = adaptive.is_some_and(|a| a.1 .1);
        self.wk_projecting = adaptive.is_some_and(|a| a.1 .0);
    }
}

/// Gains of the sliding surface and switching term (CONTROL.md section 4).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SlidingGains {
    /// Surface slope per joint, `S = e' + beta e` (1/s). READING: the paper gives none; 5.
    pub beta: PerJoint,
    /// Boundary-layer thickness of sat(S/delta) (rad/s). READING: the paper gives none; 0.05.
    pub delta: f64,
    /// Switching gain per joint (rad/s^2), k1 = k2 = 1.5 in the paper.
    pub k: PerJoint,
}

impl Default for SlidingGains {
    fn default() -> Self {
        SlidingGains { beta: PerJoint::all(5.0), delta: 0.05, k: PerJoint::all(1.5) }
    }
}

impl SlidingGains {
    /// Checks signs: beta > 0 (a Hurwitz surface, eq. 6), delta > 0, k >= 0, all finite.
    pub fn validate(&self) -> Result<()> {
        self.beta.check("gains.beta", |b| b.is_finite() && b > 0.0, "must be > 0 (eq. 6 needs a Hurwitz surface)")?;
        if !(self.delta.is_finite() && self.delta > 0.0) {
            return Err(Error::param("gains.delta", self.delta, "boundary layer must be > 0"));
        }
        self.k.check("gains.k", |k| k.is_finite() && k >= 0.0, "switching gain must be >= 0")
    }

    /// The gains for `N` joints.
    pub fn resolve<const N: usize>(&self) -> Result<Sliding<N>> {
        self.validate()?;
        Ok(Sliding { beta: self.beta.vector::<N>("gains.beta")?, delta: self.delta, k: self.k.vector::<N>("gains.k")? })
    }
}

/// [`SlidingGains`] resolved for `N` joints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sliding<const N: usize> {
    pub beta: SVector<f64, N>,
    pub delta: f64,
    pub k: SVector<f64, N>,
}

/// The boundary-layer saturation of eq. 11, per component: `S/delta` inside, `sgn(S)` outside.
pub fn sat(s: f64, delta: f64) -> f64 {
    (s / delta).clamp(-1.0, 1.0)
}

/// Eq. 13 with a given estimate `zeta_hat` of the unknown dynamics (acceleration units).
pub fn sliding_law<const N: usize>(
    nominal: &mut Nominal<N>,
    gains: &Sliding<N>,
    m: &Measurement<N>,
    r: &RefPoint<N>,
    zeta_hat: &SVector<f64, N>,
) -> ControlOutput<N> {
    let beta = gains.beta;
    let e = m.q - r.q;
    let de = m.qd - r.qd;
    let s = de + beta.component_mul(&e);
    let (mn, fn_) = nominal.mass_and_f(&m.q, &m.qd);
    let switching = SVector::<f64, N>::from_fn(|i, _| gains.k[i] * sat(s[i], gains.delta));
    let tau_nominal = mn * (-(fn_ + zeta_hat) + r.qdd - beta.component_mul(&de));
    let tau_switching = mn * (-switching);
    ControlOutput {
        tau: tau_nominal + tau_switching,
        e,
        de,
        s,
        tau_nominal,
        tau_switching,
        zeta_hat: *zeta_hat,
    }
}
