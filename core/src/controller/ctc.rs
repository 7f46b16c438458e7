//! Computed torque (CONTROL.md section 9; not in the paper): feedback linearisation on the
//! nominal model, `tau = M_n (q''_d - Kd e' - Kp e) + Vm_n q' + G_n`, i.e. eq. 1's inverse
//! dynamics with a PD outer loop. With an exact model the error obeys `e'' + Kd e' + Kp e = 0`
//! per joint; `Kp = w^2`, `Kd = 2 w` makes that critically damped at bandwidth `w`.

use super::law::{mat_vec, ControlOutput, Controller, Measurement};
use super::nominal::Nominal;
use crate::error::Result;
use crate::joints::PerJoint;
use crate::reference::RefPoint;
use nalgebra::DVector;

/// The closed-loop bandwidth per joint (rad/s).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CtcGains {
    /// `w` per joint: `Kp = w^2`, `Kd = 2 w` (a double pole at `-w`). Default 10 rad/s: twice
    /// the sliding surface's slope (beta = 5 1/s, the pole of SMC's error dynamics), 100 times
    /// below the 1 kHz control rate, and a peak command at the initial error of pi/6 rad just
    /// above the 100 N m effort limit (M_n11 Kp e0 = 2.67 x 100 x 0.52 = 140 N m: it clips for a
    /// few steps).
    pub omega: PerJoint,
}

impl Default for CtcGains {
    fn default() -> Self {
        CtcGains { omega: PerJoint::all(10.0) }
    }
}

impl CtcGains {
    /// Checks `w > 0`, finite.
    pub fn validate(&self) -> Result<()> {
        self.omega.check("ctc.omega", |w| w.is_finite() && w > 0.0, "bandwidth must be > 0 rad/s")
    }

    /// `(Kp, Kd)` per joint.
    pub fn kp_kd(&self, n: usize) -> Result<(DVector<f64>, DVector<f64>)> {
        self.validate()?;
        let w = self.omega.vector(n, "ctc.omega")?;
        Ok((w.component_mul(&w), w * 2.0))
    }
}

/// Computed-torque control on the nominal model.
#[derive(Debug, Clone)]
pub struct Ctc {
    nominal: Nominal,
    kp: DVector<f64>,
    kd: DVector<f64>,
    /// `v`, then `M_n v`, of the arm's size.
    v: DVector<f64>,
    mv: DVector<f64>,
}

impl Ctc {
    /// A CTC using `nominal` as its model of the arm.
    pub fn new(nominal: Nominal, gains: &CtcGains) -> Result<Self> {
        let n = nominal.dof();
        let (kp, kd) = gains.kp_kd(n)?;
        Ok(Ctc { nominal, kp, kd, v: DVector::zeros(n), mv: DVector::zeros(n) })
    }
}

impl Controller for Ctc {
    fn name(&self) -> &str {
        "ctc"
    }

    fn control(&mut self, m: &Measurement, r: &RefPoint, out: &mut ControlOutput) {
        for i in 0..m.q.len() {
            let e = m.q[i] - r.q[i];
            let de = m.qd[i] - r.qd[i];
            out.e_measured[i] = e;
            out.de[i] = de;
            self.v[i] = r.qdd[i] - self.kd[i] * de - self.kp[i] * e;
            // No sliding surface; logged as the PD's own error combination Kd e' + Kp e over Kd.
            out.s[i] = de + e * self.kp[i] / self.kd[i];
            out.zeta_hat[i] = 0.0;
        }
        // Feedforward `M_n q_d'' + bias` and the command `M_n v + bias`.
        let mn = self.nominal.mass_matrix(&m.q);
        mat_vec(mn, &r.qdd, &mut out.tau_nominal);
        mat_vec(mn, &self.v, &mut self.mv);
        let bias = self.nominal.bias(&m.q, &m.qd);
        for i in 0..m.q.len() {
            out.tau_nominal[i] += bias[i];
            out.tau[i] = self.mv[i] + bias[i];
            out.tau_switching[i] = out.tau[i] - out.tau_nominal[i];
        }
    }
}
