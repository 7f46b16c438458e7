//! The model a controller believes in (CONTROL.md section 2): eq. 1's `M_n(q)`,
//! `Vm_n(q, q') q' + G_n(q)` and `G_n(q)`, and from them the paper's `f_n = -M_n^-1 (Vm_n q' +
//! G_n)` and `g_n = M_n^-1` (eq. 2) and the measured gap of a step (CONTROL.md section 6).
//!
//! Two sources, for an arm of `N` joints:
//! - [`Nominal::Paper`]: the paper's closed form ([`ArmParams`], `N` = 2 only), computed exactly
//!   as `model.rs` computes it, so the paper's arm keeps its numbers bit for bit;
//! - [`Nominal::Chain`]: the recursive algorithms (CRBA for `M`, RNEA for the bias) over a
//!   nominal URDF's rigid-body chain without its friction (`--nominal urdf` or a path).
//!
//! The values are copied into stack matrices of size `N`; nothing here allocates per call.

use crate::dynamics::{self, Data, Model};
use crate::error::{Error, Result};
use crate::model::ArmParams;
use nalgebra::{SMatrix, SVector, Vector2};

/// A controller's nominal model of an `N`-joint arm.
#[derive(Debug, Clone)]
pub enum Nominal<const N: usize> {
    /// The paper's closed form (two joints).
    Paper(ArmParams),
    /// CRBA + RNEA over a chain's rigid bodies.
    Chain(Box<ChainNominal>),
}

/// A chain model and its workspaces.
#[derive(Debug, Clone)]
pub struct ChainNominal {
    model: Model,
    data: Data,
}

impl ChainNominal {
    /// `M_n(q)` and `Vm_n q' + G_n` at one state, the joint transforms computed once for both.
    fn mass_and_bias<const N: usize>(&mut self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        let (m, b) = dynamics::mass_and_bias(&self.model, &mut self.data, q.as_slice(), qd.as_slice());
        (SMatrix::from_fn(|r, k| m[(r, k)]), SVector::from_column_slice(b.as_slice()))
    }
}

fn v2<const N: usize>(v: &SVector<f64, N>) -> Vector2<f64> {
    Vector2::new(v[0], v[1])
}

fn from2<const N: usize>(v: &Vector2<f64>) -> SVector<f64, N> {
    SVector::from_fn(|i, _| v[i])
}

impl<const N: usize> Nominal<N> {
    /// The paper's closed form; an error unless `N` = 2.
    pub fn paper(p: ArmParams) -> Result<Self> {
        if N != 2 {
            return Err(Error::param("nominal", "paper", format!("the paper's closed form is the two-link arm's; this arm has {N} joints (use --nominal urdf or a URDF path)")));
        }
        Ok(Nominal::Paper(p))
    }

    /// The recursive algorithms over `model` (its friction is not used); an error unless it
    /// has `N` joints.
    pub fn chain(model: Model) -> Result<Self> {
        if model.nv() != N {
            return Err(Error::param("nominal", model.nv(), format!("joints in the nominal model, for an arm of {N}")));
        }
        let data = Data::new(&model);
        Ok(Nominal::Chain(Box::new(ChainNominal { model, data })))
    }

    /// The paper's parameters, if this is the paper's model.
    pub fn paper_params(&self) -> Option<&ArmParams> {
        match self {
            Nominal::Paper(p) => Some(p),
            Nominal::Chain(_) => None,
        }
    }

    /// `M_n(q)` (kg m^2, or kg for prismatic joints).
    pub fn mass_matrix(&mut self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        match self {
            Nominal::Paper(p) => {
                let m = p.mass_matrix(&v2(q));
                SMatrix::from_fn(|r, c| m[(r, c)])
            }
            Nominal::Chain(c) => {
                let m = dynamics::crba(&c.model, &mut c.data, q.as_slice());
                SMatrix::from_fn(|r, k| m[(r, k)])
            }
        }
    }

    /// `Vm_n(q, q') q' + G_n(q)` (N m).
    pub fn bias(&mut self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        match self {
            Nominal::Paper(p) => from2(&p.bias(&v2(q), &v2(qd))),
            Nominal::Chain(c) => SVector::from_column_slice(dynamics::bias(&c.model, &mut c.data, q.as_slice(), qd.as_slice()).as_slice()),
        }
    }

    /// `G_n(q)` (N m).
    pub fn gravity(&mut self, q: &SVector<f64, N>) -> SVector<f64, N> {
        match self {
            Nominal::Paper(p) => from2(&p.gravity(&v2(q))),
            Nominal::Chain(c) => SVector::from_column_slice(dynamics::gravity(&c.model, &mut c.data, q.as_slice()).as_slice()),
        }
    }

    /// `g_n = M_n^-1` (eq. 2); zero if `M_n` is singular (it is not, for positive masses).
    pub fn g_matrix(&mut self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        match self {
            Nominal::Paper(p) => {
                let m = p.g_matrix(&v2(q));
                SMatrix::from_fn(|r, c| m[(r, c)])
            }
            Nominal::Chain(_) => self.mass_matrix(q).try_inverse().unwrap_or_else(SMatrix::zeros),
        }
    }

    /// `f_n = -M_n^-1 (Vm_n q' + G_n)` (eq. 2, with the sign reading of `model.rs`), rad/s^2.
    pub fn f(&mut self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        match self {
            Nominal::Paper(p) => from2(&p.f(&v2(q), &v2(qd))),
            Nominal::Chain(_) => -self.g_matrix(q) * self.bias(q, qd),
        }
    }

    /// `M_n` and `f_n` at one state, sharing one CRBA (what the sliding law needs).
    pub fn mass_and_f(&mut self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        match self {
            Nominal::Paper(_) => (self.mass_matrix(q), self.f(q, qd)),
            Nominal::Chain(c) => {
                let (m, b) = c.mass_and_bias(q, qd);
                let f = match m.cholesky() {
                    Some(ch) => -ch.solve(&b),
                    None => -m.try_inverse().unwrap_or_else(SMatrix::zeros) * b,
                };
                (m, f)
            }
        }
    }

    /// The measured gap of one step in acceleration units (CONTROL.md section 6):
    /// `zeta_k = (q'_{k+1} - q'_k)/dt - f_n(x_k) - g_n(x_k) u_k`.
    pub fn measured_gap(
        &mut self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau: &SVector<f64, N>,
        qd_next: &SVector<f64, N>,
        dt: f64,
    ) -> SVector<f64, N> {
        match self {
            Nominal::Paper(p) => from2(&p.measured_gap(&v2(q), &v2(qd), &v2(tau), &v2(qd_next), dt)),
            Nominal::Chain(c) => {
                let (m, b) = c.mass_and_bias(q, qd);
                // f_n + g_n u = M^-1 (u - bias).
                let acc = match m.cholesky() {
                    Some(ch) => ch.solve(&(tau - b)),
                    None => m.try_inverse().unwrap_or_else(SMatrix::zeros) * (tau - b),
                };
                (qd_next - qd) / dt - acc
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_form_refuses_other_joint_counts() {
        assert!(Nominal::<2>::paper(ArmParams::paper()).is_ok());
        let e = Nominal::<3>::paper(ArmParams::paper()).unwrap_err().to_string();
        assert!(e.contains("3 joints"), "{e}");
    }

    #[test]
    fn paper_values_are_the_closed_forms_bits() {
        let p = ArmParams::paper();
        let mut n = Nominal::<2>::paper(p).unwrap();
        let (q, qd) = (Vector2::new(0.3, -0.7), Vector2::new(1.1, 0.4));
        assert_eq!(n.mass_matrix(&q), p.mass_matrix(&q));
        assert_eq!(n.f(&q, &qd), p.f(&q, &qd));
        assert_eq!(n.gravity(&q), p.gravity(&q));
        let (m, f) = n.mass_and_f(&q, &qd);
        assert_eq!((m, f), (p.mass_matrix(&q), p.f(&q, &qd)));
    }
}
