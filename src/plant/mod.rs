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
//! The joint count is a const generic: a run is monomorphized for its arm's `N` (2 to 7, see
//! `run::dispatch`), so every per-step quantity is a stack `SVector<f64, N>` and the two-link
//! arm's types are exactly the nalgebra `Vector2`/`Matrix2` they always were.

mod chain_plants;
mod chain_rapier;
pub mod engine;
pub mod engine_study;

pub use chain_rapier::ChainRapierPlant;

use nalgebra::SVector;

pub use chain_plants::build_chain_plant;

/// Joint positions (rad, or m for a prismatic joint) and velocities (rad/s, m/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointState<const N: usize> {
    pub q: SVector<f64, N>,
    pub qd: SVector<f64, N>,
}

impl<const N: usize> Default for JointState<N> {
    fn default() -> Self {
        JointState { q: SVector::zeros(), qd: SVector::zeros() }
    }
}

/// A simulated arm of `N` joints.
pub trait Plant<const N: usize> {
    /// Integration step (s).
    fn dt(&self) -> f64;
    /// The current true joint state.
    fn state(&self) -> JointState<N>;
    /// Places the arm at a state (the initial condition of a run).
    fn set_state(&mut self, s: &JointState<N>);
    /// Advances one step of `dt` with joint torques `tau` (N m, or N) held constant.
    fn step(&mut self, tau: &SVector<f64, N>);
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
