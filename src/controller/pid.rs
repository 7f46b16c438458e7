//! Independent-joint PID with nominal gravity compensation and anti-windup (CONTROL.md
//! section 9; not in the paper): the industrial default,
//! `tau_i = G_n,i(q) - Kp_i e_i - Ki_i int(e_i) - Kd_i e'_i`, per joint, no model coupling.
//!
//! Anti-windup by conditional integration: joint i's integral is frozen on a step whose command
//! was clipped at the effort limit (seen in `observe`: the applied torque differs from the
//! command).
//!
//! Default gains: pole placement on each joint seen as a double integrator of inertia `m_i`
//! (the nominal `M_n,ii` at q2 = 0: 8/3 and 1/3 kg m^2): `m s^3 + Kd s^2 + Kp s + Ki = m (s + w)^3`
//! gives `Kp = 3 m w^2`, `Kd = 3 m w`, `Ki = m w^3`; `w` = 5 rad/s (the sliding surface's beta).

use super::{ControlOutput, Controller, Measurement};
use crate::error::{Error, Result};
use crate::model::ArmParams;
use crate::reference::RefPoint;
use nalgebra::Vector2;

/// PID gains per joint (N m/rad, N m/(rad s), N m s/rad).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PidGains {
    pub kp: [f64; 2],
    pub ki: [f64; 2],
    pub kd: [f64; 2],
}

/// The default bandwidth of the pole placement (rad/s).
pub const PID_DEFAULT_OMEGA: f64 = 5.0;

impl Default for PidGains {
    fn default() -> Self {
        let p = ArmParams::paper();
        let m = p.mass_matrix(&Vector2::zeros());
        Self::pole_placement([m[(0, 0)], m[(1, 1)]], PID_DEFAULT_OMEGA)
    }
}

impl PidGains {
    /// `m (s + w)^3` per joint: `Kp = 3 m w^2`, `Ki = m w^3`, `Kd = 3 m w`.
    pub fn pole_placement(m: [f64; 2], w: f64) -> Self {
        PidGains {
            kp: m.map(|m| 3.0 * m * w * w),
            ki: m.map(|m| m * w * w * w),
            kd: m.map(|m| 3.0 * m * w),
        }
    }

    /// Checks gains >= 0, finite.
    pub fn validate(&self) -> Result<()> {
        for (name, g) in [("pid.kp", self.kp), ("pid.ki", self.ki), ("pid.kd", self.kd)] {
            for (i, v) in g.iter().enumerate() {
                if !(v.is_finite() && *v >= 0.0) {
                    return Err(Error::param(format!("{name}[{i}]"), v, "gain must be >= 0 and finite"));
                }
            }
        }
        Ok(())
    }
}

/// PID with gravity compensation and conditional-integration anti-windup.
#[derive(Debug, Clone)]
pub struct Pid {
    nominal: ArmParams,
    gains: PidGains,
    dt: f64,
    /// `int(e) dt` per joint (rad s).
    integral: Vector2<f64>,
    /// The last command and error, for `observe`.
    last_cmd: Vector2<f64>,
    last_e: Vector2<f64>,
}

impl Pid {
    /// A PID for a loop of step `dt`, compensating gravity with `nominal`.
    pub fn new(nominal: ArmParams, gains: PidGains, dt: f64) -> Self {
        Pid { nominal, gains, dt, integral: Vector2::zeros(), last_cmd: Vector2::zeros(), last_e: Vector2::zeros() }
    }

    /// The integral of the error so far (rad s).
    pub fn integral(&self) -> Vector2<f64> {
        self.integral
    }
}

impl Controller for Pid {
    fn name(&self) -> &str {
        "pid"
    }

    fn control(&mut self, m: &Measurement, r: &RefPoint) -> ControlOutput {
        let e = m.q - r.q;
        let de = m.qd - r.qd;
        let g = self.nominal.gravity(&m.q);
        let (kp, ki, kd) = (Vector2::from(self.gains.kp), Vector2::from(self.gains.ki), Vector2::from(self.gains.kd));
        let feedback = -(kp.component_mul(&e) + ki.component_mul(&self.integral) + kd.component_mul(&de));
        let tau = g + feedback;
        self.last_cmd = tau;
        self.last_e = e;
        ControlOutput {
            tau,
            e,
            de,
            s: de + e * PID_DEFAULT_OMEGA,
            tau_nominal: g,
            tau_switching: feedback,
            zeta_hat: Vector2::zeros(),
        }
    }

    fn observe(&mut self, _prev: &Measurement, applied: &Vector2<f64>, _next: &Measurement) {
        for j in 0..2 {
            let clipped = (applied[j] - self.last_cmd[j]).abs() > 1e-12 * (1.0 + self.last_cmd[j].abs());
            if !clipped {
                self.integral[j] += self.last_e[j] * self.dt;
            }
        }
    }

    fn reset(&mut self) {
        self.integral = Vector2::zeros();
        self.last_cmd = Vector2::zeros();
        self.last_e = Vector2::zeros();
    }
}
