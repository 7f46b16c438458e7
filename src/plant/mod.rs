//! The true plant: the arm the controller drives, which it knows nothing about.
//!
//! Two implementations of one small trait: [`RapierPlant`], the physics engine loaded from a URDF
//! (the honest plant of every run), and [`AnalyticPlant`], RK4 integration of the same arm's
//! rigid-body model (eq. 1 with the URDF's own parameters and friction), for parity tests and fast
//! controller tests. Neither imports a controller. Both apply what they are given as joint torques
//! held constant over one step (zero-order hold); saturation and disturbance are the loop's job.
//! For any serial chain (issue 11) the same pair exists: [`ChainRapierPlant`] (the engine) and
//! [`crate::dynamics::ChainPlant`] (RK4 of CRBA + RNEA forward dynamics), both behind the same
//! trait for the chain's joint count `N` (`chain_plants.rs`).
//!
//! The joint count is a const generic: a run is monomorphized for its arm's `N` (2 to 7, see
//! `run::dispatch`), so every per-step quantity is a stack `SVector<f64, N>` and the two-link
//! arm's types are exactly the nalgebra `Vector2`/`Matrix2` they always were.

mod analytic;
mod chain_plants;
mod chain_rapier;
pub mod engine;
pub mod engine_study;
mod rapier;

pub use analytic::AnalyticPlant;
pub use chain_rapier::ChainRapierPlant;
pub use rapier::{RapierPlant, DEFAULT_SOLVER_ITERATIONS};

use crate::error::{Error, Result};
use crate::urdf::ArmDescription;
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
    /// Builds the plant for an arm at step `dt` (s); `solver_iterations` applies to rapier.
    pub fn build(self, arm: &ArmDescription, dt: f64, solver_iterations: usize) -> Result<Box<dyn Plant<2>>> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(Error::param("dt", dt, "must be a positive number of seconds"));
        }
        if solver_iterations == 0 {
            return Err(Error::param("solver_iterations", solver_iterations, "must be at least 1"));
        }
        Ok(match self {
            PlantKind::Rapier => Box::new(RapierPlant::new(arm, dt)?.with_solver_iterations(solver_iterations)),
            PlantKind::Analytic => Box::new(AnalyticPlant::new(arm, dt)),
        })
    }

    /// The name used in logs and on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            PlantKind::Rapier => "rapier",
            PlantKind::Analytic => "analytic",
        }
    }
}
