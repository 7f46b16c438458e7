//! Rigid-body dynamics of any serial chain read from a URDF (issue 11, items 3 and 4): eq. 1 of
//! the paper, `M(q) q'' + Vm(q, q') q' + G(q) = tau`, for n joints, by the standard recursive
//! algorithms in f64 on nalgebra (Featherstone, *Rigid Body Dynamics Algorithms*, 2008).
//!
//! - [`Model`] is what the chain is ([`Model::from_chain`]); [`Data`] holds the workspaces,
//!   allocated once per model.
//! - [`rnea`], [`crba`], [`bias`], [`gravity`], [`forward_dynamics`], [`forward_kinematics`],
//!   [`kinetic_energy`], [`potential_energy`] are plain functions `algo(model, data, ...)` that
//!   allocate nothing and return references into `data`.
//! - [`ChainPlant`] integrates the forward dynamics by RK4 with the URDF's friction.
//!
//! For the paper's arm these reproduce [`crate::model::ArmParams`]' closed form (tests/dynamics.rs).
//! This module knows no controller and no physics engine.

mod algorithms;
mod model;
mod plant;
pub mod spatial;

pub use algorithms::{bias, crba, forward_dynamics, forward_dynamics_held, forward_kinematics, gravity, kinetic_energy, mass_and_bias, potential_energy, rnea, NotPositiveDefinite};
pub use model::{Data, JointType, Model, GRAVITY};
pub use plant::{ChainPlant, DRY_FRICTION_V0};
