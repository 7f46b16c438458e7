//! Analytic reference plant: classic RK4 of eq. 1 with the *true* arm's parameters (from its
//! URDF, not the paper's nominal ones), viscous damping `F q'` and Coulomb friction `fc sgn(q')`.
//!
//! Coulomb friction is regularised as `fc tanh(q'/v0)` with `v0` = 1e-3 rad/s so that RK4 sees a
//! smooth right-hand side; the engine models stiction exactly, so the two agree only where the
//! joints move. Parity tests therefore run with friction off.

use super::{JointState, Plant};
use crate::model::ArmParams;
use crate::urdf::ArmDescription;
use nalgebra::Vector2;

/// Velocity scale of the regularised Coulomb friction (rad/s).
const COULOMB_V0: f64 = 1e-3;

/// RK4 integration of the arm's rigid-body model.
#[derive(Debug, Clone)]
pub struct AnalyticPlant {
    params: ArmParams,
    damping: Vector2<f64>,
    friction: Vector2<f64>,
    dt: f64,
    state: JointState<2>,
}

impl AnalyticPlant {
    /// The analytic twin of a URDF arm, at step `dt` (s).
    pub fn new(arm: &ArmDescription, dt: f64) -> Self {
        Self::from_params(arm.params(), arm.damping().into(), arm.friction().into(), dt)
    }

    /// From explicit parameters.
    pub fn from_params(params: ArmParams, damping: Vector2<f64>, friction: Vector2<f64>, dt: f64) -> Self {
        AnalyticPlant {
            params,
            damping,
            friction,
            dt,
            state: JointState::default(),
        }
    }

    fn accel(&self, q: &Vector2<f64>, qd: &Vector2<f64>, tau: &Vector2<f64>) -> Vector2<f64> {
        let fric = self.damping.component_mul(qd)
            + self.friction.component_mul(&qd.map(|v| (v / COULOMB_V0).tanh()));
        self.params
            .forward_dynamics(q, qd, &(tau - fric))
            .unwrap_or_else(|| Vector2::repeat(f64::NAN))
    }
}

impl Plant<2> for AnalyticPlant {
    fn dt(&self) -> f64 {
        self.dt
    }

    fn state(&self) -> JointState<2> {
        self.state
    }

    fn set_state(&mut self, s: &JointState<2>) {
        self.state = *s;
    }

    fn step(&mut self, tau: &Vector2<f64>) {
        let h = self.dt;
        let JointState::<2> { q, qd } = self.state;
        let k1q = qd;
        let k1v = self.accel(&q, &qd, tau);
        let k2q = qd + k1v * (h / 2.0);
        let k2v = self.accel(&(q + k1q * (h / 2.0)), &k2q, tau);
        let k3q = qd + k2v * (h / 2.0);
        let k3v = self.accel(&(q + k2q * (h / 2.0)), &k3q, tau);
        let k4q = qd + k3v * h;
        let k4v = self.accel(&(q + k3q * h), &k4q, tau);
        self.state = JointState::<2> {
            q: q + (k1q + 2.0 * k2q + 2.0 * k3q + k4q) * (h / 6.0),
            qd: qd + (k1v + 2.0 * k2v + 2.0 * k3v + k4v) * (h / 6.0),
        };
    }

    fn name(&self) -> &'static str {
        "analytic"
    }
}
