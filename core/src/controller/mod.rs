//! Controllers: what the arm is told to do. A controller sees only measurements, the reference
//! and its own copy of the *nominal* model (CONTROL.md section 2); it never imports a plant.
//!
//! All of the paper's controllers share the sliding-mode law of eq. 13 ([`sliding_law`]):
//! `u = M_n ( -(f_n + zeta_hat) + q_d'' - beta e' - k sat(S/delta) )`, `S = e' + beta e` (eq. 5),
//! `e = q - q_d`. They differ only in where `zeta_hat` comes from. The baselines (CONTROL.md
//! section 9, not in the paper) use the same nominal model and measurements: computed torque
//! ([`Ctc`]), PID with gravity compensation ([`Pid`]) and super-twisting SMC ([`Stsmc`]).
//! Users plug their own controller in by implementing [`Controller`].

pub mod adaptive;
mod ctc;
pub mod custom;
pub mod remote;
mod law;
pub mod nn;
mod nnsmc;
pub mod nominal;
mod pid;
mod smc;
mod stsmc;

pub use adaptive::{AdaptiveConfig, Annsmc};
pub use ctc::{Ctc, CtcGains};
pub use law::{sat, sliding_law, Adaptation, ControlOutput, Controller, Measurement, NetworkView, Sliding, SlidingGains};
pub use nn::Network;
pub use nnsmc::NnSmc;
pub use nominal::Nominal;
pub use pid::{Pid, PidGains, PID_DEFAULT_OMEGA};
pub use smc::Smc;
pub use stsmc::{Stsmc, StsmcGains};
