//! The true plant: the arm the controller drives, which it knows nothing about.
//!
//! Every arm, the paper's included, is read once into its chain ([`crate::chain::Chain`]) and
//! has the same pair of implementations of one small trait, for the chain's joint count `N`
//! (`chain_plants.rs`, built by [`build_chain_plant`]): [`ChainRapierPlant`], the rapier3d
//! multibody loaded from the URDF (the honest plant of every run, configured by
//! [`engine::EngineConfig`]), and [`crate::dynamics::ChainPlant`], RK4 of the same chain's
//! rigid-body model (CRBA + RNEA forward dynamics with the URDF's damping and regularised dry
//! friction), for parity tests and fast controller tests. Neither imports a controller. Both
//! apply what they are given as joint torques held constant over one step (zero-order hold);
//! saturation and disturbance are the loop's job.
//!
//! The joint count is a run-time value (any serial chain, one joint or many): the per-step
//! quantities are `DVector`s sized once per run, and the trait's methods write into them
//! (the Pinocchio Model/Data pattern), so a step allocates nothing.

mod chain_plants;
mod chain_rapier;
pub mod engine;
pub mod engine_study;

pub use chain_rapier::ChainRapierPlant;

use nalgebra::DVector;

pub use chain_plants::build_chain_plant;

/// Joint positions (rad, or m for a prismatic joint) and velocities (rad/s, m/s).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct JointState {
    pub q: DVector<f64>,
    pub qd: DVector<f64>,
}

impl JointState {
    /// At rest at zero, for `n` joints.
    pub fn zeros(n: usize) -> Self {
        JointState { q: DVector::zeros(n), qd: DVector::zeros(n) }
    }

    /// The joint count.
    pub fn dof(&self) -> usize {
        self.q.len()
    }
}

/// A simulated serial arm.
pub trait Plant {
    /// Its joint count.
    fn dof(&self) -> usize;
    /// Integration step (s).
    fn dt(&self) -> f64;
    /// The current true joint state, written into `s` (of [`Plant::dof`] joints).
    fn state_into(&self, s: &mut JointState);
    /// The current true joint state (a new one; the loop uses [`Plant::state_into`]).
    fn state(&self) -> JointState {
        let mut s = JointState::zeros(self.dof());
        self.state_into(&mut s);
        s
    }
    /// Places the arm at a state (the initial condition of a run).
    fn set_state(&mut self, s: &JointState);
    /// Advances one step of `dt` with joint torques `tau` (N m, or N) held constant.
    fn step(&mut self, tau: &DVector<f64>);
    /// Short name for logs ("rapier", "analytic").
    fn name(&self) -> &'static str;
}

/// Which plant a run uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum PlantKind {
    /// rapier3d multibody from the URDF (the default, the honest plant).
    #[default]
    Rapier,
    /// RK4 of the URDF arm's analytic model (same friction), for parity checks.
    Analytic,
}

impl PlantKind {
    /// The name used in logs and on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            PlantKind::Rapier => "rapier",
            PlantKind::Analytic => "analytic",
        }
    }
}
