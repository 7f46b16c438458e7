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
pub mod inertia;
mod interface;
pub mod mass_check;

pub use chain_plants::{build_chain_plant, build_checked_plant};
pub use chain_rapier::ChainRapierPlant;
pub use interface::{JointState, Plant, PlantKind};
