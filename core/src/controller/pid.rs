//! Independent-joint PID with nominal gravity compensation and anti-windup (CONTROL.md
//! section 9; not in the paper): the industrial default,
//! `tau_i = G_n,i(q) - Kp_i e_i - Ki_i int(e_i) - Kd_i e'_i`, per joint, no model coupling.
//!
//! Anti-windup by conditional integration: joint i's integral is frozen on a step whose command
//! was clipped at the effort limit (seen in `observe`: the applied torque differs from the
//! command).
//!
//! Default gains: pole placement on each joint seen as a double integrator of inertia `m_i`
//! (the nominal `M_n,ii` at the reference's centre; on the paper's arm 8/3 and 1/3 kg m^2, which
//! depend on q2 only): `m s^3 + Kd s^2 + Kp s + Ki = m (s + w)^3` gives `Kp = 3 m w^2`,
//! `Kd = 3 m w`, `Ki = m w^3`; `w` = 5 rad/s (the sliding surface's beta). A run fills them in
//! (`PidGains::resolve`) and records them in its scenario.

use super::law::{ControlOutput, Controller, Measurement};
use super::nominal::Nominal;
use crate::error::{Error, Result};
use crate::joints::PerJoint;
use crate::reference::RefPoint;
use nalgebra::DVector;

/// PID gains per joint (N m/rad, N m/(rad s), N m s/rad); absent gains are placed by
/// [`PidGains::resolve`].
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PidGains {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kp: Option<PerJoint>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ki: Option<PerJoint>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kd: Option<PerJoint>,
}

/// The default bandwidth of the pole placement (rad/s).
pub const PID_DEFAULT_OMEGA: f64 = 5.0;

impl PidGains {
    /// `m (s + w)^3` per joint: `Kp = 3 m w^2`, `Ki = m w^3`, `Kd = 3 m w`.
    pub fn pole_placement(m: &[f64], w: f64) -> Self {
        let each = |f: &dyn Fn(f64) -> f64| Some(PerJoint::each(m.iter().map(|m| f(*m)).collect::<Vec<_>>()));
        PidGains { kp: each(&|m| 3.0 * m * w * w), ki: each(&|m| m * w * w * w), kd: each(&|m| 3.0 * m * w) }
    }

    /// The gains with absent ones placed on the nominal `M_n,ii(q_center)` at
    /// [`PID_DEFAULT_OMEGA`].
    pub fn resolve(&self, nominal: &mut Nominal, q_center: &DVector<f64>) -> PidGains {
        let m = nominal.mass_matrix(q_center);
        let diag: Vec<f64> = (0..m.nrows()).map(|i| m[(i, i)]).collect();
        let placed = Self::pole_placement(&diag, PID_DEFAULT_OMEGA);
        PidGains {
            kp: self.kp.clone().or(placed.kp),
            ki: self.ki.clone().or(placed.ki),
            kd: self.kd.clone().or(placed.kd),
        }
    }

    /// Checks gains >= 0, finite.
    pub fn validate(&self) -> Result<()> {
        for (name, g) in [("pid.kp", &self.kp), ("pid.ki", &self.ki), ("pid.kd", &self.kd)] {
            if let Some(g) = g {
                g.check(name, |v| v.is_finite() && v >= 0.0, "gain must be >= 0 and finite")?;
            }
        }
        Ok(())
    }

    /// `(Kp, Ki, Kd)` for `N` joints; every gain must be given or resolved.
    pub fn vectors(&self, n: usize) -> Result<[DVector<f64>; 3]> {
        self.validate()?;
        let get = |g: &Option<PerJoint>, f: &str| -> Result<DVector<f64>> {
            g.as_ref().ok_or_else(|| Error::param(f, "none", "was not resolved (PidGains::resolve)"))?.vector(n, f)
        };
        Ok([get(&self.kp, "pid.kp")?, get(&self.ki, "pid.ki")?, get(&self.kd, "pid.kd")?])
    }
}

/// PID with gravity compensation and conditional-integration anti-windup.
#[derive(Debug, Clone)]
pub struct Pid {
    nominal: Nominal,
    kp: DVector<f64>,
    ki: DVector<f64>,
    kd: DVector<f64>,
    dt: f64,
    /// `int(e) dt` per joint (rad s).
    integral: DVector<f64>,
    /// The last command and error, for `observe`.
    last_cmd: DVector<f64>,
    last_e: DVector<f64>,
}

impl Pid {
    /// A PID for a loop of step `dt`, compensating gravity with `nominal`; absent gains are
    /// placed at the nominal inertia at `q_center` (see [`PidGains::resolve`]).
    pub fn new(mut nominal: Nominal, gains: &PidGains, q_center: &DVector<f64>, dt: f64) -> Result<Self> {
        let n = nominal.dof();
        let [kp, ki, kd] = gains.resolve(&mut nominal, q_center).vectors(n)?;
        let z = DVector::zeros(n);
        Ok(Pid { nominal, kp, ki, kd, dt, integral: z.clone(), last_cmd: z.clone(), last_e: z })
    }

    /// The integral of the error so far (rad s).
    pub fn integral(&self) -> &DVector<f64> {
        &self.integral
    }
}

impl Controller for Pid {
    fn name(&self) -> &str {
        "pid"
    }

    fn control(&mut self, m: &Measurement, r: &RefPoint, out: &mut ControlOutput) {
        let g = self.nominal.gravity(&m.q);
        for i in 0..m.q.len() {
            let e = m.q[i] - r.q[i];
            let de = m.qd[i] - r.qd[i];
            let feedback = -(self.kp[i] * e + self.ki[i] * self.integral[i] + self.kd[i] * de);
            out.tau[i] = g[i] + feedback;
            out.e_measured[i] = e;
            out.de[i] = de;
            out.s[i] = de + e * PID_DEFAULT_OMEGA;
            out.tau_nominal[i] = g[i];
            out.tau_switching[i] = feedback;
            out.zeta_hat[i] = 0.0;
        }
        self.last_cmd.copy_from(&out.tau);
        self.last_e.copy_from(&out.e_measured);
    }

    fn observe(&mut self, _prev: &Measurement, applied: &DVector<f64>, _next: &Measurement) {
        for j in 0..applied.len() {
            let clipped = (applied[j] - self.last_cmd[j]).abs() > 1e-12 * (1.0 + self.last_cmd[j].abs());
            if !clipped {
                self.integral[j] += self.last_e[j] * self.dt;
            }
        }
    }

    fn reset(&mut self) {
        self.integral.fill(0.0);
        self.last_cmd.fill(0.0);
        self.last_e.fill(0.0);
    }
}
