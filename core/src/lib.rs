//! # armlab-core: the numerical core of armlab
//!
//! The controlled chain read from a URDF ([`chain`]), its rigid-body dynamics ([`dynamics`]:
//! RNEA, CRBA, ABA), the plants ([`plant`]: the rapier3d multibody and its analytic twin), the
//! controllers of the paper and the baselines ([`controller`], eq. 13 and its parts), the
//! adapter of a user's own ([`controller::custom`]) and an episode's hand-off
//! ([`controller::remote`]), the reference ([`mod@reference`]), the closed loop ([`sim`]), its
//! measures ([`metrics`]) and the MCAP log ([`log`]). What runs per step lives here, so that it
//! is compiled optimized on its own; the crate `armlab` (the repository's root) builds
//! scenarios, runs, comparisons, sweeps and reports on it and re-exports these modules under
//! the same paths. Not a stable surface of its own: use `armlab`.

pub mod chain;
pub mod controller;
pub mod dynamics;
pub mod error;
pub mod following;
pub mod interrupt;
pub mod joints;
pub mod kinematics;
pub mod log;
pub mod mesh;
pub mod metrics;
pub mod model;
pub mod plant;
pub mod reference;
pub mod rng;
pub mod sim;
pub mod stats;

pub use error::{Error, Result};
pub use plant::PlantKind;
