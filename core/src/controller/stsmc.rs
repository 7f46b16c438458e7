//! Super-twisting sliding mode control (CONTROL.md section 9; not in the paper; Levant 1993,
//! Moreno & Osorio 2012): the same surface `S = e' + beta e` (eq. 5) and equivalent control as
//! eq. 13 with `zeta_hat = 0`, the discontinuous switching term replaced by the continuous
//! second-order one, per joint:
//! `tau = M_n ( -f_n + q''_d - beta e' - k1 |S|^(1/2) sign(S) + v )`, `v' = -k2 sign(S)`.
//! Under this law `S' = -k1 |S|^(1/2) sign(S) + v + zeta` (zeta: the unknown dynamics in
//! acceleration units), and S reaches 0 in finite time when `|zeta'| <= L` and
//! the gains are large enough for L. `k1 = 1.5 sqrt(L)`, `k2 = 1.1 L` is Levant's recommended
//! choice (Levant 1998), validated in simulation, not a proof: the sufficient conditions
//! (Levant's, or the Lyapunov conditions of Moreno & Osorio 2012) ask for a larger k1 for the
//! same k2. `v` is an integrator: it converges to `-zeta`.

use super::law::{mat_vec, ControlOutput, Controller, Measurement, Sliding};
use super::nominal::Nominal;
use crate::error::{Error, Result};
use crate::joints::PerJoint;
use crate::reference::RefPoint;
use nalgebra::DVector;

/// Super-twisting gains, from the perturbation-rate bound `L`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StsmcGains {
    /// Assumed bound on |d zeta/dt| per joint (rad/s^3). Default 10: a design assumption, not a
    /// property of the plant: along the paper's reference the smooth part of the gap, joint 2's
    /// viscous friction through M_n^-1 (|M_n^-1|_22 <= 13.7, 0.5 N m s/rad, |q''_d| <= 0.26
    /// rad/s^2), changes at about 1.8 rad/s^3; 10 leaves margin for the configuration dependence.
    /// The dry friction and the white disturbance have unbounded derivatives and violate the
    /// assumption; their effect is a residual, not a finite-time convergence.
    pub l: PerJoint,
    /// Multipliers of the classical choice: `k1 = c1 sqrt(L)`, `k2 = c2 L` (1.5 and 1.1).
    pub c1: f64,
    pub c2: f64,
}

impl Default for StsmcGains {
    fn default() -> Self {
        StsmcGains { l: PerJoint::all(10.0), c1: 1.5, c2: 1.1 }
    }
}

impl StsmcGains {
    /// Checks `L > 0`, multipliers > 0, all finite.
    pub fn validate(&self) -> Result<()> {
        self.l.check("stsmc.l", |l| l.is_finite() && l > 0.0, "perturbation-rate bound must be > 0")?;
        for (f, v) in [("stsmc.c1", self.c1), ("stsmc.c2", self.c2)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::param(f, v, "must be > 0"));
            }
        }
        Ok(())
    }

    /// `(k1, k2)` per joint.
    pub fn k1_k2(&self, n: usize) -> Result<(DVector<f64>, DVector<f64>)> {
        self.validate()?;
        let l = self.l.vector(n, "stsmc.l")?;
        Ok((l.map(|l| self.c1 * l.sqrt()), l * self.c2))
    }
}

fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Super-twisting SMC with the nominal model.
#[derive(Debug, Clone)]
pub struct Stsmc {
    nominal: Nominal,
    beta: DVector<f64>,
    k1: DVector<f64>,
    k2: DVector<f64>,
    dt: f64,
    /// The integral term `v` (rad/s^2).
    v: DVector<f64>,
    last_s: DVector<f64>,
    /// The vectors the two products multiply, of the arm's size.
    a: DVector<f64>,
    b: DVector<f64>,
}

impl Stsmc {
    /// A super-twisting SMC on surface slopes `gains.beta`, for a loop of step `dt`.
    pub fn new(nominal: Nominal, gains: &Sliding, st: &StsmcGains, dt: f64) -> Result<Self> {
        let n = nominal.dof();
        let (k1, k2) = st.k1_k2(n)?;
        let z = DVector::zeros(n);
        Ok(Stsmc { nominal, beta: gains.beta.clone(), k1, k2, dt, v: z.clone(), last_s: z.clone(), a: z.clone(), b: z })
    }

    /// The integral term `v` (rad/s^2).
    pub fn v(&self) -> &DVector<f64> {
        &self.v
    }
}

impl Controller for Stsmc {
    fn name(&self) -> &str {
        "stsmc"
    }

    fn control(&mut self, m: &Measurement, r: &RefPoint, out: &mut ControlOutput) {
        let (mn, fn_) = self.nominal.mass_and_f(&m.q, &m.qd);
        for i in 0..m.q.len() {
            let e = m.q[i] - r.q[i];
            let de = m.qd[i] - r.qd[i];
            let s = de + self.beta[i] * e;
            out.e_measured[i] = e;
            out.de[i] = de;
            out.s[i] = s;
            out.zeta_hat[i] = 0.0;
            self.a[i] = -fn_[i] + r.qdd[i] - self.beta[i] * de;
            self.b[i] = -self.k1[i] * s.abs().sqrt() * sign(s) + self.v[i];
        }
        mat_vec(mn, &self.a, &mut out.tau_nominal);
        mat_vec(mn, &self.b, &mut out.tau_switching);
        for i in 0..m.q.len() {
            out.tau[i] = out.tau_nominal[i] + out.tau_switching[i];
        }
        self.last_s.copy_from(&out.s);
    }

    fn observe(&mut self, _prev: &Measurement, _applied: &DVector<f64>, _next: &Measurement) {
        for j in 0..self.v.len() {
            self.v[j] -= self.k2[j] * sign(self.last_s[j]) * self.dt;
        }
    }

    fn reset(&mut self) {
        self.v.fill(0.0);
        self.last_s.fill(0.0);
    }
}
