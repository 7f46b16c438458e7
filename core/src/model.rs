//! The planar two-link rigid-body model of eq. 1: `M(q) q'' + Vm(q, q') q' + G(q) = tau`
//! (friction and disturbance are the plant's business, see `plant`).
//!
//! [`ArmParams`] says what an arm is (masses, lengths, centres of mass, inertias); the functions
//! below are plain algorithms over `(params, q, qd)`, with no hidden state. The controllers use
//! them with [`ArmParams::paper`], the *nominal* model the paper's controller knows (CONTROL.md
//! section 2). The plants are the chain's (`plant`); this closed form is the paper preset's
//! nominal model, and the tests' independent check of the chain's recursive algorithms.
//!
//! For uniform rods (`lc = l/2`, `I = m l^2/12`, `l1 = l2 = l`) these reduce to the paper's
//! printed entries, with one **READING (typo)**: the paper prints `M11 = m2 l^2/3 + 4 m2 l^2/3 +
//! m2 l^2 cos q2`; the uniform-rod derivation gives `m1 l^2/3` for the first term (equal when
//! m1 = m2). The `paper_entries_match_general_model` test checks the printed forms.
//!
//! Units: rad, rad/s, rad/s^2, N m, kg, m. Angles: q1 from the horizontal, q2 relative to link 1,
//! positive up.

use nalgebra::{Matrix2, Vector2};

/// Standard gravity (m/s^2), as the paper uses.
pub const GRAVITY: f64 = 9.81;

/// Rigid-body parameters of a planar two-link arm.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ArmParams {
    /// Link masses (kg).
    pub m1: f64,
    pub m2: f64,
    /// Joint-1-to-joint-2 distance (m).
    pub l1: f64,
    /// Joint 2 to the tip (m): kinematics only.
    pub l2: f64,
    /// Distance from each link's joint to its centre of mass, along the link (m).
    pub lc1: f64,
    pub lc2: f64,
    /// Inertia of each link about its centre of mass, about the joint axis (kg m^2).
    pub i1: f64,
    pub i2: f64,
    /// Gravity (m/s^2), acting along -z.
    pub g: f64,
}

impl ArmParams {
    /// Uniform rods of mass `m` and length `l`.
    pub fn uniform_rods(m1: f64, m2: f64, l1: f64, l2: f64) -> Self {
        ArmParams {
            m1,
            m2,
            l1,
            l2,
            lc1: l1 / 2.0,
            lc2: l2 / 2.0,
            i1: m1 * l1 * l1 / 12.0,
            i2: m2 * l2 * l2 / 12.0,
            g: GRAVITY,
        }
    }

    /// The paper's arm (section 4): m1 = m2 = 1 kg, l1 = l2 = 1 m, uniform rods. This is the
    /// nominal model every controller knows.
    pub fn paper() -> Self {
        Self::uniform_rods(1.0, 1.0, 1.0, 1.0)
    }

    /// `M(q)`, the joint-space inertia matrix (kg m^2).
    pub fn mass_matrix(&self, q: &Vector2<f64>) -> Matrix2<f64> {
        let c2 = q[1].cos();
        let a = self.i1 + self.m1 * self.lc1.powi(2) + self.i2 + self.m2 * (self.l1.powi(2) + self.lc2.powi(2));
        let b = self.m2 * self.l1 * self.lc2;
        let d = self.i2 + self.m2 * self.lc2.powi(2);
        let m11 = a + 2.0 * b * c2;
        let m12 = d + b * c2;
        Matrix2::new(m11, m12, m12, d)
    }

    /// `Vm(q, q')`, the Coriolis/centripetal matrix in the paper's (Christoffel) form, so that
    /// `M' - 2 Vm` is skew-symmetric.
    pub fn coriolis(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> Matrix2<f64> {
        let h = self.m2 * self.l1 * self.lc2 * q[1].sin();
        Matrix2::new(-h * qd[1], -h * (qd[0] + qd[1]), h * qd[0], 0.0)
    }

    /// `G(q)`, the gravity torque (N m).
    pub fn gravity(&self, q: &Vector2<f64>) -> Vector2<f64> {
        let c1 = q[0].cos();
        let c12 = (q[0] + q[1]).cos();
        let g2 = self.m2 * self.lc2 * self.g * c12;
        Vector2::new((self.m1 * self.lc1 + self.m2 * self.l1) * self.g * c1 + g2, g2)
    }

    /// `Vm q' + G`: every torque the model needs besides inertia (N m).
    pub fn bias(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> Vector2<f64> {
        self.coriolis(q, qd) * qd + self.gravity(q)
    }

    /// Forward dynamics: `q'' = M^-1 (tau - Vm q' - G)`. `None` if `M` is singular (it never
    /// is for positive masses; this is a value, not a panic).
    pub fn forward_dynamics(&self, q: &Vector2<f64>, qd: &Vector2<f64>, tau: &Vector2<f64>) -> Option<Vector2<f64>> {
        self.mass_matrix(q).try_inverse().map(|mi| mi * (tau - self.bias(q, qd)))
    }

    /// Inverse dynamics: the torque that produces `qdd` at `(q, qd)`.
    pub fn inverse_dynamics(&self, q: &Vector2<f64>, qd: &Vector2<f64>, qdd: &Vector2<f64>) -> Vector2<f64> {
        self.mass_matrix(q) * qdd + self.bias(q, qd)
    }

    /// The paper's `f_n(x) = -M^-1 (Vm q' + G)` (eq. 2, **READING (sign typo)**: the paper
    /// prints `-M^-1{-Vm q' - H - G}`; the inner signs are wrong). Acceleration units.
    pub fn f(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> Vector2<f64> {
        -self.g_matrix(q) * self.bias(q, qd)
    }

    /// The paper's `g_n(x) = M^-1` (eq. 2).
    pub fn g_matrix(&self, q: &Vector2<f64>) -> Matrix2<f64> {
        // M is symmetric positive definite for positive masses; the fallback keeps this total.
        self.mass_matrix(q).try_inverse().unwrap_or_else(Matrix2::zeros)
    }

    /// The measured gap between the true plant and this model over one step, in acceleration
    /// units (CONTROL.md section 6): `zeta_k = (q'_{k+1} - q'_k)/dt - f_n(x_k) - g_n(x_k) u_k`,
    /// from velocity readouts and the torque actually applied, never from the engine's internals.
    pub fn measured_gap(
        &self,
        q: &Vector2<f64>,
        qd: &Vector2<f64>,
        tau: &Vector2<f64>,
        qd_next: &Vector2<f64>,
        dt: f64,
    ) -> Vector2<f64> {
        (qd_next - qd) / dt - self.f(q, qd) - self.g_matrix(q) * tau
    }

    /// Tip position in the arm's plane (x forward, z up) relative to joint 1 (m).
    pub fn tip(&self, q: &Vector2<f64>) -> (f64, f64) {
        let (a, b) = (q[0], q[0] + q[1]);
        (self.l1 * a.cos() + self.l2 * b.cos(), self.l1 * a.sin() + self.l2 * b.sin())
    }

    /// Elbow (joint 2) position relative to joint 1 (m).
    pub fn elbow(&self, q: &Vector2<f64>) -> (f64, f64) {
        (self.l1 * q[0].cos(), self.l1 * q[0].sin())
    }
}
