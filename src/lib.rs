//! # armlab: a testbed for robot-arm control research
//!
//! armlab reproduces Massou & Boumhidi (2023), sliding mode control of a two-link arm, on an
//! honest plant: the controller knows only the paper's nominal model, while the arm it drives
//! is a rapier3d multibody loaded from a URDF, with joint friction and random disturbances.
//!
//! ## The public API
//!
//! The stable surface is small: [`Experiment`] (a builder over a [`Scenario`]) runs an arm and
//! returns a [`RunResult`] (the measures, the resolved scenario, the tape as arrays of one row
//! per step and one column per joint); a controller of your own implements [`Control`]. No type
//! of it has a joint-count parameter. Beside them: [`ArmDynamics`] (an arm's `M(q)`, bias and
//! `G(q)`), [`Episode`] (a run stepped from outside, one command per call) and
//! [`read_run_log`] (a run's MCAP back into the tape's arrays), which the Python binding
//! (`python/`) wraps. The result types [`RunReport`] and [`Metrics`] (each per-joint measure
//! named by a [`Measure`]), and [`Preset`], [`ControllerKind`], [`PlantKind`] and [`Error`]
//! complete it; everything else is hidden (below).
//!
//! ```
//! use armlab::{ControllerKind, Experiment};
//! # fn main() -> armlab::Result<()> {
//! // The paper's arm, under the paper's setup (the preset `auto` chooses it and says why).
//! let r = Experiment::new("urdf/two_link.urdf").controller(ControllerKind::Smc).seed(1).duration(2.0).run()?;
//! assert!(r.ok());
//! println!("ISE per joint: {:?} (preset {:?})", r.metrics().ise, r.scenario().preset);
//! # Ok(())
//! # }
//! ```
//!
//! A test of your own that asserts a tracking bound on your arm, with a controller of your own:
//! here a plain PD law on the 3-joint example arm. Without gravity compensation a PD sags by
//! about `G(q) / kp` (on this arm, at these gains, up to 0.15 rad on joint 3 after the first
//! 2 s), so the requirement asserted is a loose 0.25 rad:
//!
//! ```
//! use armlab::{Control, Experiment, Target};
//!
//! struct Pd { kp: f64, kd: f64 }
//! impl Control for Pd {
//!     fn control(&mut self, _t: f64, q: &[f64], qd: &[f64], r: &Target, tau: &mut [f64]) {
//!         for i in 0..q.len() {
//!             tau[i] = -self.kp * (q[i] - r.q[i]) - self.kd * (qd[i] - r.qd[i]);
//!         }
//!     }
//! }
//!
//! # fn main() -> armlab::Result<()> {
//! let r = Experiment::new("urdf/arms/three_link.urdf").custom(Pd { kp: 400.0, kd: 40.0 }).duration(4.0).run()?;
//! assert!(r.ok(), "{:?}", r.report.failure);
//! let worst = r.max_abs_error_after(2.0);
//! assert_eq!(worst.len(), 3);
//! assert!(worst.iter().all(|e| *e < 0.25), "tracking error after 2 s: {worst:?} rad");
//! # Ok(())
//! # }
//! ```
//!
//! ## The pipeline, inside
//!
//! Every arm, the paper's included, takes one path:
//! 1. `chain`: URDF file -> the controlled chain, validated once (`arm::Arm` holds it).
//! 2. `preset`: the scenario's named defaults (the paper's setup on its arm, or the URDF's own).
//! 3. `plant`: the chain -> a `plant::Plant` (the rapier engine, or its analytic RK4 twin).
//! 4. `controller`: measurements + `reference` + the nominal model -> torque (eq. 13).
//! 5. `sim`: measure -> control -> saturate -> disturb -> step -> record, into a `sim::Tape`,
//!    watched by the MCAP `log`ger; `metrics`: pure functions of the tape.
//!
//! `scenario::Scenario` describes a run completely; `resolve::Setup` is it resolved for its arm, and
//! `execute::execute` runs a `Setup` (the one executor, with the run's guards).
//!
//! ## Sign conventions
//! z up, gravity (0, 0, -9.81); on the paper's arm links extend along +x of their frame and the
//! joint axes are `0 -1 0`, so positive q lifts the arm; q1 is measured from the horizontal, q2
//! relative to link 1. `e = q - q_d`, `S = e' + beta e`. Torques in N m, angles in rad, time in s.
//!
//! ## Internals: unstable
//!
//! The modules are public so that the command line, the tests, the examples, the benchmarks
//! and the Python binding can use them, and hidden from these docs (`#[doc(hidden)]`): their
//! items may change in any release. Build on [`Experiment`], [`RunResult`] and [`Control`].

#[doc(hidden)]
pub mod api;
#[doc(hidden)]
pub mod arm;
#[doc(hidden)]
pub mod arm_dynamics;
#[doc(hidden)]
pub mod bench;
#[doc(hidden)]
pub mod compare;
#[doc(hidden)]
pub mod episode;
#[doc(hidden)]
pub mod execute;
#[doc(hidden)]
pub mod header;
#[doc(hidden)]
pub mod identity;
#[doc(hidden)]
pub mod inspect;
#[doc(hidden)]
pub mod log_tape;
#[doc(hidden)]
pub mod parity;
#[doc(hidden)]
pub mod plot;
#[doc(hidden)]
pub mod outputs;
#[doc(hidden)]
pub mod preset;
#[doc(hidden)]
pub mod rerun;
#[doc(hidden)]
pub mod resolve;
#[doc(hidden)]
pub mod resolved;
#[doc(hidden)]
pub mod run;
#[doc(hidden)]
pub mod scenario;
#[doc(hidden)]
pub mod singular;
#[doc(hidden)]
pub mod static_torque;
#[doc(hidden)]
pub mod sweep;
#[doc(hidden)]
pub mod train;
#[doc(hidden)]
pub mod weights;

// The numerical core (the chain, its dynamics, the plants, the controllers, the loop, the log)
// is the crate `armlab-core` (`core/`), compiled optimized; this crate is the layer above it
// (scenarios, presets, runs, comparisons, sweeps, reports, figures), compiled for build speed
// (Cargo.toml, `[profile.release.package.armlab]`). Its modules appear here under their usual
// paths, so `armlab::chain`, `armlab::plant`, ... are what they always were.
#[doc(hidden)]
pub use armlab_core::{
    chain, controller, dynamics, error, following, interrupt, joints, kinematics, log, mesh, metrics, model, plant,
    reference, rng, sim, stats,
};

pub use api::{Control, Experiment, RunResult, Target};
pub use metrics::{Measure, Metrics};
pub use run::RunReport;
pub use arm_dynamics::ArmDynamics;
pub use episode::{Episode, Observation, StepOutcome};
pub use log_tape::{read_run_log, LoggedTape};
pub use error::{Error, Result};
pub use plant::PlantKind;
pub use preset::Preset;
pub use scenario::{ControllerKind, Scenario};
