//! Computed torque (CONTROL.md section 9; not in the paper): feedback linearisation on the
//! nominal model, `tau = M_n (q''_d - Kd e' - Kp e) + Vm_n q' + G_n`, i.e. eq. 1's inverse
//! dynamics with a PD outer loop. With an exact model the error obeys `e'' + Kd e' + Kp e = 0`
//! per joint; `Kp = w^2`, `Kd = 2 w` makes that critically damped at bandwidth `w`.

use super::{ControlOutput, Controller, Measurement, Nominal};
use crate::error::Result;
use crate::joints::PerJoint;
use crate::reference::RefPoint;
use nalgebra::SVector;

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
    pub fn kp_kd<const N: usize>(&self) -> Result<(SVector<f64, N>, SVector<f64, N>)> {
        self.validate()?;
        let w = self.omega.vector::<N>("ctc.omega")?;
        Ok((w.component_mul(&w), w * 2.0))
    }
}

/// Computed-torque control on the nominal model.
#[derive(Debug, Clone)]
pub struct Ctc<const N: usize> {
    nominal: Nominal<N>,
    kp: SVector<f64, N>,
    kd: SVector<f64, N>,
}

impl<const N: usize> Ctc<N> {
    /// A CTC using `nominal` as its model of the arm.
    pub fn new(nominal: Nominal<N>, gains: &CtcGains) -> Result<Self> {
        let (kp, kd) = gains.kp_kd::<N>()?;
        Ok(Ctc { nominal, kp, kd })
    }
}

impl<const N: usize> Controller<N> for Ctc<N> {
    fn name(&self) -> &str {
        "ctc"
    }

    fn control(&mut self, m: &Measurement<N>, r: &RefPoint<N>) -> ControlOutput<N> {
        let e = m.q - r.q;
        let de = m.qd - r.qd;
        let v = r.qdd - self.kd.component_mul(&de) - self.kp.component_mul(&e);
        let mn = self.nominal.mass_matrix(&m.q);
        let bias = self.nominal.bias(&m.q, &m.qd);
        let feedforward = mn * r.qdd + bias;
        let tau = mn * v + bias;
        ControlOutput {
            tau,
            e,
            de,
            // No sliding surface; logged as the PD's own error combination Kd e' + Kp e over Kd.
            s: de + e.component_mul(&self.kp).component_div(&self.kd),
            tau_nominal: feedforward,
            tau_switching: tau - feedforward,
            zeta_hat: SVector::zeros(),
        }
    }
}
