//! The model a controller believes in (CONTROL.md section 2): eq. 1's `M_n(q)`,
//! `Vm_n(q, q') q' + G_n(q)` and `G_n(q)`, and from them the paper's `f_n = -M_n^-1 (Vm_n q' +
//! G_n)` and `g_n = M_n^-1` (eq. 2) and the measured gap of a step (CONTROL.md section 6).
//!
//! Two sources:
//! - [`Nominal::paper`]: the paper's closed form ([`ArmParams`], two joints only), computed
//!   exactly as `model.rs` computes it, so the paper's arm keeps its numbers bit for bit;
//! - [`Nominal::chain`]: the recursive algorithms (CRBA for `M`, RNEA for the bias) over a
//!   nominal URDF's rigid-body chain without its friction (`--nominal urdf` or a path).
//!
//! A `Nominal` owns its workspaces (sized once, for the arm's joint count): the methods return
//! references into them, and nothing here allocates per call.

use crate::dynamics::{self, Data, Model};
use crate::error::{Error, Result};
use crate::model::ArmParams;
use nalgebra::{Cholesky, DMatrix, DVector, Dyn, Vector2};

/// A controller's nominal model of a serial arm, with its workspaces.
#[derive(Debug, Clone)]
pub struct Nominal {
    source: Source,
    /// `M_n` of the last call.
    m: DMatrix<f64>,
    /// The last vector result (`f_n`, the bias, `G_n` or the measured gap).
    v: DVector<f64>,
    /// A second vector (the right-hand side of a solve).
    w: DVector<f64>,
    /// The Cholesky factor's storage (moved in and out of nalgebra's `Cholesky`).
    chol: DMatrix<f64>,
}

/// Where the values come from.
#[derive(Debug, Clone)]
enum Source {
    /// The paper's closed form (two joints).
    Paper(ArmParams),
    /// CRBA + RNEA over a chain's rigid bodies.
    Chain(Box<ChainNominal>),
}

/// A chain model and its workspaces.
#[derive(Debug, Clone)]
struct ChainNominal {
    model: Model,
    data: Data,
}

fn v2(v: &DVector<f64>) -> Vector2<f64> {
    Vector2::new(v[0], v[1])
}

fn copy2(from: &Vector2<f64>, to: &mut DVector<f64>) {
    to[0] = from[0];
    to[1] = from[1];
}

fn copy22(from: &nalgebra::Matrix2<f64>, to: &mut DMatrix<f64>) {
    to.copy_from(from);
}

impl Nominal {
    fn with(source: Source, n: usize) -> Self {
        Nominal { source, m: DMatrix::zeros(n, n), v: DVector::zeros(n), w: DVector::zeros(n), chol: DMatrix::zeros(n, n) }
    }

    /// The paper's closed form for an arm of `n` joints: an error unless `n` = 2.
    pub fn paper(p: ArmParams, n: usize) -> Result<Self> {
        if n != 2 {
            return Err(Error::param("nominal", "paper", format!("the paper's closed form is the two-link arm's; this arm has {n} joints (use --nominal urdf or a URDF path)")));
        }
        Ok(Self::with(Source::Paper(p), 2))
    }

    /// The recursive algorithms over `model` (its friction is not used).
    pub fn chain(model: Model) -> Self {
        let data = Data::new(&model);
        let n = model.nv();
        Self::with(Source::Chain(Box::new(ChainNominal { model, data })), n)
    }

    /// The recursive algorithms over `model`; an error unless it has `n` joints.
    pub fn chain_for(model: Model, n: usize) -> Result<Self> {
        if model.nv() != n {
            return Err(Error::param("nominal", model.nv(), format!("joints in the nominal model, for an arm of {n}")));
        }
        Ok(Self::chain(model))
    }

    /// Its joint count.
    pub fn dof(&self) -> usize {
        self.v.len()
    }

    /// The paper's parameters, if this is the paper's model.
    pub fn paper_params(&self) -> Option<&ArmParams> {
        match &self.source {
            Source::Paper(p) => Some(p),
            Source::Chain(_) => None,
        }
    }

    /// `M_n(q)` (kg m^2, or kg for prismatic joints).
    pub fn mass_matrix(&mut self, q: &DVector<f64>) -> &DMatrix<f64> {
        match &mut self.source {
            Source::Paper(p) => copy22(&p.mass_matrix(&v2(q)), &mut self.m),
            Source::Chain(c) => self.m.copy_from(dynamics::crba(&c.model, &mut c.data, q.as_slice())),
        }
        &self.m
    }

    /// `Vm_n(q, q') q' + G_n(q)` (N m).
    pub fn bias(&mut self, q: &DVector<f64>, qd: &DVector<f64>) -> &DVector<f64> {
        match &mut self.source {
            Source::Paper(p) => copy2(&p.bias(&v2(q), &v2(qd)), &mut self.v),
            Source::Chain(c) => self.v.copy_from(dynamics::bias(&c.model, &mut c.data, q.as_slice(), qd.as_slice())),
        }
        &self.v
    }

    /// `G_n(q)` (N m).
    pub fn gravity(&mut self, q: &DVector<f64>) -> &DVector<f64> {
        match &mut self.source {
            Source::Paper(p) => copy2(&p.gravity(&v2(q)), &mut self.v),
            Source::Chain(c) => self.v.copy_from(dynamics::gravity(&c.model, &mut c.data, q.as_slice())),
        }
        &self.v
    }

    /// `g_n = M_n^-1` (eq. 2); zero if `M_n` is singular (it is not, for positive masses).
    /// A new matrix (not on the loop's path).
    pub fn g_matrix(&mut self, q: &DVector<f64>) -> DMatrix<f64> {
        let n = self.dof();
        match &self.source {
            Source::Paper(p) => {
                let m = p.g_matrix(&v2(q));
                DMatrix::from_fn(2, 2, |r, c| m[(r, c)])
            }
            Source::Chain(_) => self.mass_matrix(q).clone().try_inverse().unwrap_or_else(|| DMatrix::zeros(n, n)),
        }
    }

    /// `f_n = -M_n^-1 (Vm_n q' + G_n)` (eq. 2, with the sign reading of `model.rs`), rad/s^2.
    pub fn f(&mut self, q: &DVector<f64>, qd: &DVector<f64>) -> &DVector<f64> {
        self.mass_and_f(q, qd).1
    }

    /// Solves `M x = w` for the `M` in `self.m` into `self.v` (Cholesky, or the inverse if `M` is
    /// not positive definite), with `sign` applied to the result.
    fn solve_m(&mut self, negate: bool) {
        self.chol.copy_from(&self.m);
        let buffer = std::mem::replace(&mut self.chol, DMatrix::zeros(0, 0));
        self.v.copy_from(&self.w);
        match Cholesky::<f64, Dyn>::new(buffer) {
            Some(ch) => {
                ch.solve_mut(&mut self.v);
                self.chol = ch.unpack_dirty();
            }
            None => {
                // Not positive definite: the inverse, or zero (a degenerate model; allocates).
                let n = self.dof();
                self.chol = DMatrix::zeros(n, n);
                let inv = self.m.clone().try_inverse().unwrap_or_else(|| DMatrix::zeros(n, n));
                self.v = inv * &self.w;
            }
        }
        if negate {
            self.v.neg_mut();
        }
    }

    /// `M_n` and `f_n` at one state, sharing one CRBA (what the sliding law needs).
    pub fn mass_and_f(&mut self, q: &DVector<f64>, qd: &DVector<f64>) -> (&DMatrix<f64>, &DVector<f64>) {
        match &mut self.source {
            Source::Paper(p) => {
                let (q2, qd2) = (v2(q), v2(qd));
                copy22(&p.mass_matrix(&q2), &mut self.m);
                copy2(&p.f(&q2, &qd2), &mut self.v);
            }
            Source::Chain(c) => {
                let (m, b) = dynamics::mass_and_bias(&c.model, &mut c.data, q.as_slice(), qd.as_slice());
                self.m.copy_from(m);
                self.w.copy_from(b);
                self.solve_m(true);
            }
        }
        (&self.m, &self.v)
    }

    /// The measured gap of one step in acceleration units (CONTROL.md section 6):
    /// `zeta_k = (q'_{k+1} - q'_k)/dt - f_n(x_k) - g_n(x_k) u_k`.
    pub fn measured_gap(&mut self, q: &DVector<f64>, qd: &DVector<f64>, tau: &DVector<f64>, qd_next: &DVector<f64>, dt: f64) -> &DVector<f64> {
        match &mut self.source {
            Source::Paper(p) => copy2(&p.measured_gap(&v2(q), &v2(qd), &v2(tau), &v2(qd_next), dt), &mut self.v),
            Source::Chain(c) => {
                let (m, b) = dynamics::mass_and_bias(&c.model, &mut c.data, q.as_slice(), qd.as_slice());
                self.m.copy_from(m);
                // f_n + g_n u = M^-1 (u - bias).
                for i in 0..self.w.len() {
                    self.w[i] = tau[i] - b[i];
                }
                self.solve_m(false);
                for i in 0..self.v.len() {
                    self.v[i] = (qd_next[i] - qd[i]) / dt - self.v[i];
                }
            }
        }
        &self.v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_form_refuses_other_joint_counts() {
        assert!(Nominal::paper(ArmParams::paper(), 2).is_ok());
        let e = Nominal::paper(ArmParams::paper(), 3).unwrap_err().to_string();
        assert!(e.contains("3 joints"), "{e}");
    }

    #[test]
    fn only_the_paper_form_has_the_papers_parameters() {
        let p = ArmParams::paper();
        assert_eq!(Nominal::paper(p, 2).unwrap().paper_params(), Some(&p));
        let chain = crate::chain::Chain::from_urdf_str(PENDULUM, "p.urdf", None, &[]).unwrap();
        assert_eq!(Nominal::chain(Model::from_chain(&chain)).paper_params(), None);
    }

    /// One revolute joint about -y carrying 1 kg at x = 0.5 m.
    const PENDULUM: &str = r#"<robot name="p"><link name="base"/>
      <joint name="j" type="revolute"><parent link="base"/><child link="bob"/><axis xyz="0 -1 0"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
      <link name="bob"><inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
    </robot>"#;

    #[test]
    fn a_mass_matrix_that_is_not_positive_definite_is_inverted_not_factored() {
        // A degenerate model (no URDF gives one: the loader refuses negative masses): the bob's
        // mass made -2 kg, so M = -2 * 0.5^2 = -0.5 kg m^2 and Cholesky fails. f = -M^-1 b with
        // b = G = m g l cos(q) about -y (lifting is positive): -2 * 9.81 * 0.5 * cos(0.3).
        let chain = crate::chain::Chain::from_urdf_str(PENDULUM, "p.urdf", None, &[]).unwrap();
        let mut model = Model::from_chain(&chain);
        model.inertia[0] = crate::dynamics::spatial::RigidInertia::from_com(-2.0, &nalgebra::Vector3::new(0.5, 0.0, 0.0), &nalgebra::Matrix3::zeros());
        let mut n = Nominal::chain(model);
        let (q, qd) = (DVector::from_element(1, 0.3), DVector::from_element(1, 0.0));
        let (m, f) = n.mass_and_f(&q, &qd);
        let (m, f) = (m[(0, 0)], f[0]);
        let g = -2.0 * crate::model::GRAVITY * 0.5 * 0.3f64.cos();
        assert!((m + 0.5).abs() < 1e-12, "M {m}");
        assert!((f - (-g / -0.5)).abs() < 1e-9, "f {f}, expected {}", -g / -0.5);
    }

    #[test]
    fn paper_values_are_the_closed_forms_bits() {
        let p = ArmParams::paper();
        let mut n = Nominal::paper(p, 2).unwrap();
        let (q, qd) = (Vector2::new(0.3, -0.7), Vector2::new(1.1, 0.4));
        let (dq, dqd) = (DVector::from_column_slice(q.as_slice()), DVector::from_column_slice(qd.as_slice()));
        assert_eq!(n.mass_matrix(&dq).as_slice(), p.mass_matrix(&q).as_slice());
        assert_eq!(n.f(&dq, &dqd).as_slice(), p.f(&q, &qd).as_slice());
        assert_eq!(n.gravity(&dq).as_slice(), p.gravity(&q).as_slice());
        let (m, f) = n.mass_and_f(&dq, &dqd);
        assert_eq!((m.as_slice(), f.as_slice()), (p.mass_matrix(&q).as_slice(), p.f(&q, &qd).as_slice()));
    }
}
