//! # armlab: a testbed for robot-arm control research
//!
//! armlab reproduces Massou & Boumhidi (2023), sliding mode control of a two-link arm, on an
//! honest plant: the controller knows only the paper's nominal model, while the arm it drives
//! is a rapier3d multibody loaded from a URDF, with joint friction and random disturbances.
//!
//! The pipeline, in five lines:
//! 1. [`arm`]: URDF file -> [`arm::Arm`], read once into its [`chain`] (what the true arm is).
//! 2. [`plant`]: the description -> a [`plant::Plant`] (rapier engine, or analytic RK4 twin).
//! 3. [`controller`]: measurements + [`reference`] + the nominal [`model`] -> torque (eq. 13).
//! 4. [`sim`]: measure -> control -> saturate -> disturb -> step -> record, into a [`sim::Tape`],
//!    watched by the MCAP [`log`]ger.
//! 5. [`metrics`]: pure functions of the tape (ISE, settling, chattering, ...).
//!
//! [`scenario::Scenario`] describes a run completely; [`run::run`] executes one.
//!
//! ## Sign conventions
//! z up, gravity (0, 0, -9.81); links extend along +x of their frame; joint axes `0 -1 0`, so
//! positive q lifts the arm. q1 is measured from the horizontal, q2 relative to link 1.
//! `e = q - q_d`, `S = e' + beta e`. Torques in N m, angles in rad, time in s.

pub mod arm;
pub mod bench;
pub mod chain;
pub mod compare;
pub mod controller;
pub mod dynamics;
pub mod error;
pub mod inspect;
pub mod joints;
pub mod interrupt;
pub mod kinematics;
pub mod log;
pub mod mesh;
pub mod metrics;
pub mod model;
pub mod parity;
pub mod plot;
pub mod preset;
pub mod plant;
pub mod reference;
pub mod rng;
pub mod run;
pub mod scenario;
pub mod sim;
pub mod stats;
pub mod sweep;
pub mod train;
pub mod weights;

pub use error::{Error, Result};
