//! An arm's rigid-body dynamics at any state, for code outside the crate (the Python binding,
//! a user's own controller): [`ArmDynamics`] reads a URDF into the controlled chain, as a run
//! does ([`crate::arm::Arm`]: tip, locked joints), and evaluates eq. 1's terms of the URDF's
//! own rigid bodies, `M(q)`, `Vm(q, q') q' + G(q)` and `G(q)`, by the crate's recursive
//! algorithms ([`crate::dynamics`]). Friction is not in them (it is the plant's, not the rigid
//! bodies'), as in Pinocchio's `crba` and `nonLinearEffects`. Every input is checked (its
//! length, finite values): a bad state is an error naming it, never a panic.

use crate::arm::Arm;
use crate::dynamics::{self, Data, Model};
use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};
use std::path::Path;

/// A loaded arm and the workspaces of its algorithms (allocated once).
#[derive(Debug, Clone)]
pub struct ArmDynamics {
    arm: Arm,
    model: Model,
    data: Data,
}

impl ArmDynamics {
    /// Reads `urdf` with the chain's `tip` link (default: the leaf reached through the most
    /// actuated joints) and `locks`, (joint, value in rad or m) of movable joints off the chain.
    pub fn load(urdf: &Path, tip: Option<&str>, locks: &[(String, f64)]) -> Result<Self> {
        let arm = Arm::load(urdf, tip, locks)?;
        let model = Model::from_chain(&arm.chain.without_friction());
        let data = Data::new(&model);
        Ok(ArmDynamics { arm, model, data })
    }

    /// The actuated joints' count.
    pub fn dof(&self) -> usize {
        self.arm.dof()
    }

    /// The actuated joints' names, root to tip (the URDF's).
    pub fn joint_names(&self) -> Vec<String> {
        self.arm.joint_names()
    }

    /// The URDF's effort limits (N m or N; infinite where the URDF gives none).
    pub fn effort_limits(&self) -> Vec<f64> {
        self.arm.effort()
    }

    /// The position limits, `None` for a continuous joint (rad or m).
    pub fn position_limits(&self) -> Vec<Option<(f64, f64)>> {
        self.arm.limits()
    }

    /// The loaded arm.
    pub fn arm(&self) -> &Arm {
        &self.arm
    }

    /// The joint-space inertia `M(q)` (kg m^2, kg for prismatic rows), symmetric.
    pub fn mass_matrix(&mut self, q: &[f64]) -> Result<DMatrix<f64>> {
        self.check("q", q)?;
        Ok(dynamics::crba(&self.model, &mut self.data, q).clone())
    }

    /// `Vm(q, q') q' + G(q)` (N m or N).
    pub fn bias(&mut self, q: &[f64], qd: &[f64]) -> Result<DVector<f64>> {
        self.check("q", q)?;
        self.check("qd", qd)?;
        Ok(dynamics::bias(&self.model, &mut self.data, q, qd).clone())
    }

    /// `G(q)` (N m or N).
    pub fn gravity(&mut self, q: &[f64]) -> Result<DVector<f64>> {
        self.check("q", q)?;
        Ok(dynamics::gravity(&self.model, &mut self.data, q).clone())
    }

    fn check(&self, field: &str, v: &[f64]) -> Result<()> {
        let n = self.dof();
        if v.len() != n {
            return Err(Error::param(field, format!("{} values", v.len()), format!("needs one per joint: {n} for {}", self.arm.source)));
        }
        match v.iter().position(|x| !x.is_finite()) {
            Some(i) => Err(Error::param(field, v[i], format!("entry {i} (joint '{}') is not finite", self.arm.chain.joints[i].name))),
            None => Ok(()),
        }
    }
}
