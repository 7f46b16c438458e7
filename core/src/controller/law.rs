//! The controllers' shared vocabulary: what a controller is given ([`Measurement`]) and writes
//! ([`ControlOutput`]), the [`Controller`] trait and the view of its network ([`NetworkView`]), and
//! the sliding-mode law of eq. 13 ([`sliding_law`]) with its gains ([`SlidingGains`]).

use super::nn::Network;
use super::nominal::Nominal;
use crate::error::{Error, Result};
use crate::joints::PerJoint;
use crate::reference::RefPoint;
use nalgebra::{DMatrix, DVector};

/// What the controller is given each step: measured (possibly noisy) joint state at time `t`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Measurement {
    /// Time (s).
    pub t: f64,
    /// Measured joint positions (rad, or m).
    pub q: DVector<f64>,
    /// Measured joint velocities (rad/s, or m/s).
    pub qd: DVector<f64>,
}

impl Measurement {
    /// At rest at zero at `t` = 0, for `n` joints.
    pub fn zeros(n: usize) -> Self {
        Measurement { t: 0.0, q: DVector::zeros(n), qd: DVector::zeros(n) }
    }
}

/// A controller's command and the internal signals worth logging. The loop hands the same one
/// to every step (sized once for the arm): a controller writes at least `tau`; the others are
/// logged as it leaves them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ControlOutput {
    /// Commanded joint torque before saturation (N m).
    pub tau: DVector<f64>,
    /// The controller's tracking error, from what it measured: `q_measured - q_d` (rad). The
    /// true error `q - q_d` is the loop's (`StepRecord::error`), what every measure uses.
    pub e_measured: DVector<f64>,
    /// Its derivative `e' = q'_measured - q_d'` (rad/s).
    pub de: DVector<f64>,
    /// Sliding variable `S = e' + beta e` (rad/s).
    pub s: DVector<f64>,
    /// The equivalent-control part of `tau` (N m).
    pub tau_nominal: DVector<f64>,
    /// The switching part of `tau`, `-M_n k sat(S/delta)` (N m).
    pub tau_switching: DVector<f64>,
    /// The estimate of the unknown dynamics used (rad/s^2); zero for SMC.
    pub zeta_hat: DVector<f64>,
}

impl ControlOutput {
    /// All zero, for `n` joints.
    pub fn zeros(n: usize) -> Self {
        let z = DVector::zeros(n);
        ControlOutput { tau: z.clone(), e_measured: z.clone(), de: z.clone(), s: z.clone(), tau_nominal: z.clone(), tau_switching: z.clone(), zeta_hat: z }
    }

    /// Its joint count.
    pub fn dof(&self) -> usize {
        self.tau.len()
    }
}

/// A feedback controller for a serial arm (of the joint count it was built for).
pub trait Controller {
    /// Name for tables and logs.
    fn name(&self) -> &str;
    /// This step's command, written into `out` (sized for the arm; it holds what this
    /// controller wrote at the previous step).
    fn control(&mut self, m: &Measurement, r: &RefPoint, out: &mut ControlOutput);
    /// Told after each step: the torque that was actually applied (after saturation, without the
    /// unknown disturbance) and the next measurement. Learning controllers adapt here.
    fn observe(&mut self, _prev: &Measurement, _applied: &DVector<f64>, _next: &Measurement) {}
    /// Back to the state it had before the run.
    fn reset(&mut self) {}
    /// The network this controller carries, as data, for whoever watches the run (the log
    /// builds `/nn/state` from it): the weights, and for an adaptive controller the projection's
    /// bounds and whether it changed this step's update. `None` (the default) without one.
    fn network(&self) -> Option<NetworkView<'_>> {
        None
    }
    /// Why this controller cannot go on, once it cannot (a user's callback that raised, a
    /// channel that closed): the loop asks after every command and stops the run there, as a
    /// failure ([`crate::Error::ControllerFailed`]); the tape and the log keep every step
    /// before it. `None` (the default) for the crate's own controllers, which cannot fail.
    fn failure(&mut self) -> Option<String> {
        None
    }
}

/// A controller's network seen from outside ([`Controller::network`]): the network, and for an
/// adaptive controller its adaptation's state.
#[derive(Debug, Clone, Copy)]
pub struct NetworkView<'a> {
    pub net: &'a Network,
    /// `None` for a frozen network.
    pub adaptive: Option<Adaptation>,
}

/// The projection of an adaptive controller (eq. 19): its bounds and whether it changed the
/// last step's update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Adaptation {
    /// MB, the bound on |Wk|.
    pub wk_bound: f64,
    /// MB2, the bound on |Wj|.
    pub wj_bound: f64,
    /// Whether the projection changed the last update of (Wk, Wj).
    pub projecting: (bool, bool),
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

    /// The gains for `n` joints.
    pub fn resolve(&self, n: usize) -> Result<Sliding> {
        self.validate()?;
        Ok(Sliding { beta: self.beta.vector(n, "gains.beta")?, delta: self.delta, k: self.k.vector(n, "gains.k")? })
    }
}

/// [`SlidingGains`] resolved for an arm's joints.
#[derive(Debug, Clone, PartialEq)]
pub struct Sliding {
    pub beta: DVector<f64>,
    pub delta: f64,
    pub k: DVector<f64>,
}

/// The boundary-layer saturation of eq. 11, per component: `S/delta` inside, `sgn(S)` outside.
pub fn sat(s: f64, delta: f64) -> f64 {
    (s / delta).clamp(-1.0, 1.0)
}

/// `out = m v`, summed over the columns in order (nalgebra's `gemv`, as a fixed-size product
/// sums), into a vector of the right size: no allocation.
pub(crate) fn mat_vec(m: &DMatrix<f64>, v: &DVector<f64>, out: &mut DVector<f64>) {
    out.gemv(1.0, m, v, 0.0);
}

/// Eq. 13 with a given estimate `zeta_hat` of the unknown dynamics (acceleration units),
/// written into `out`. Each entry is computed in the order the fixed-size vector expressions
/// `M_n (-(f_n + zeta_hat) + q_d'' - beta e')` and `M_n (-k sat(S/delta))` compute it.
pub fn sliding_law(nominal: &mut Nominal, gains: &Sliding, m: &Measurement, r: &RefPoint, zeta_hat: &DVector<f64>, out: &mut ControlOutput) {
    let n = m.q.len();
    // Every vector has the arm's n entries (the slices below, checked once here, let the
    // loops run without a bounds check per entry).
    let (q, qd, rq, rqd, rqdd) = (m.q.as_slice(), &m.qd.as_slice()[..n], &r.q.as_slice()[..n], &r.qd.as_slice()[..n], &r.qdd.as_slice()[..n]);
    let (beta, k, zeta) = (&gains.beta.as_slice()[..n], &gains.k.as_slice()[..n], &zeta_hat.as_slice()[..n]);
    {
        let (e, de, sv) = (&mut out.e_measured.as_mut_slice()[..n], &mut out.de.as_mut_slice()[..n], &mut out.s.as_mut_slice()[..n]);
        for i in 0..n {
            e[i] = q[i] - rq[i];
            de[i] = qd[i] - rqd[i];
            sv[i] = de[i] + beta[i] * e[i];
        }
    }
    let (mn, fn_) = nominal.mass_and_f(&m.q, &m.qd);
    let fn_ = &fn_.as_slice()[..n];
    // `tau` holds the vector each product multiplies until it is the sum of the two.
    {
        let (tau, de) = (&mut out.tau.as_mut_slice()[..n], &out.de.as_slice()[..n]);
        for i in 0..n {
            tau[i] = -(fn_[i] + zeta[i]) + rqdd[i] - beta[i] * de[i];
        }
    }
    mat_vec(mn, &out.tau, &mut out.tau_nominal);
    {
        let (tau, sv) = (&mut out.tau.as_mut_slice()[..n], &out.s.as_slice()[..n]);
        for i in 0..n {
            tau[i] = -(k[i] * sat(sv[i], gains.delta));
        }
    }
    mat_vec(mn, &out.tau, &mut out.tau_switching);
    {
        let (tau, tn, ts) = (&mut out.tau.as_mut_slice()[..n], &out.tau_nominal.as_slice()[..n], &out.tau_switching.as_slice()[..n]);
        for i in 0..n {
            tau[i] = tn[i] + ts[i];
        }
    }
    out.zeta_hat.copy_from(zeta_hat);
}
