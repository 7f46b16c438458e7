//! The analytic plant of any chain (issue 11, item 4): classic RK4 of the forward dynamics
//! `M(q) q'' = tau - Vm(q, q') q' - G(q) - F q' - fc tanh(q'/v0)` with the URDF's viscous
//! damping `F` and a regularised dry friction `fc tanh(q'/v0)`, `v0` = [`DRY_FRICTION_V0`]
//! (1e-3 rad/s or m/s). It is the
//! engine's independent twin for parity tests and fast sweeps. It does not implement
//! [`crate::plant::Plant`] itself: `plant/chain_plants.rs` wraps it for a run's joint count.
//! Torques are held constant over a step; the step allocates nothing.
// RK4 stages index several per-joint arrays with one index.
#![allow(clippy::needless_range_loop)]

use super::algorithms::{forward_dynamics, kinetic_energy, potential_energy, NotPositiveDefinite};
use super::model::{Data, Model};
use nalgebra::DVector;

/// Velocity scale of the regularised dry friction (rad/s or m/s).
pub const DRY_FRICTION_V0: f64 = 1e-3;

/// RK4 integration of a chain's rigid-body model with its joint friction.
#[derive(Debug, Clone)]
pub struct ChainPlant {
    model: Model,
    data: Data,
    dt: f64,
    q: DVector<f64>,
    qd: DVector<f64>,
    // RK4 stages (position and velocity derivatives), a trial state and the net torque.
    kq: [DVector<f64>; 4],
    kv: [DVector<f64>; 4],
    q_trial: DVector<f64>,
    qd_trial: DVector<f64>,
    tau_net: DVector<f64>,
}

impl ChainPlant {
    /// The plant of `model` at step `dt` (s), at rest at q = 0.
    pub fn new(model: Model, dt: f64) -> Self {
        let n = model.nv();
        let z = || DVector::zeros(n);
        ChainPlant {
            data: Data::new(&model),
            model,
            dt,
            q: z(),
            qd: z(),
            kq: [z(), z(), z(), z()],
            kv: [z(), z(), z(), z()],
            q_trial: z(),
            qd_trial: z(),
            tau_net: z(),
        }
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Joint positions (rad or m).
    pub fn q(&self) -> &DVector<f64> {
        &self.q
    }

    /// Joint velocities (rad/s or m/s).
    pub fn qd(&self) -> &DVector<f64> {
        &self.qd
    }

    /// Places the chain at a state.
    ///
    /// # Panics
    /// If a slice's length is not the joint count.
    pub fn set_state(&mut self, q: &[f64], qd: &[f64]) {
        self.q.copy_from_slice(q);
        self.qd.copy_from_slice(qd);
    }

    /// Kinetic plus potential energy of the current state (J).
    pub fn energy(&mut self) -> f64 {
        kinetic_energy(&self.model, &mut self.data, self.q.as_slice(), self.qd.as_slice())
            + potential_energy(&self.model, &mut self.data, self.q.as_slice())
    }

    /// Advances one step of `dt` with joint torques `tau` (N m or N) held constant. On an
    /// error the state is left unchanged.
    pub fn step(&mut self, tau: &[f64]) -> Result<(), NotPositiveDefinite> {
        let h = self.dt;
        let weights = [0.0, 0.5, 0.5, 1.0];
        for s in 0..4 {
            if s == 0 {
                self.q_trial.copy_from(&self.q);
                self.qd_trial.copy_from(&self.qd);
            } else {
                let w = weights[s] * h;
                for i in 0..self.q.len() {
                    self.q_trial[i] = self.q[i] + w * self.kq[s - 1][i];
                    self.qd_trial[i] = self.qd[i] + w * self.kv[s - 1][i];
                }
            }
            for i in 0..self.q.len() {
                let v = self.qd_trial[i];
                self.tau_net[i] = tau[i] - self.model.damping[i] * v - self.model.friction[i] * (v / DRY_FRICTION_V0).tanh();
            }
            let qdd = forward_dynamics(&self.model, &mut self.data, self.q_trial.as_slice(), self.qd_trial.as_slice(), self.tau_net.as_slice())?;
            self.kv[s].copy_from(qdd);
            self.kq[s].copy_from(&self.qd_trial);
        }
        for i in 0..self.q.len() {
            self.q[i] += h / 6.0 * (self.kq[0][i] + 2.0 * self.kq[1][i] + 2.0 * self.kq[2][i] + self.kq[3][i]);
            self.qd[i] += h / 6.0 * (self.kv[0][i] + 2.0 * self.kv[1][i] + 2.0 * self.kv[2][i] + self.kv[3][i]);
        }
        Ok(())
    }
}
