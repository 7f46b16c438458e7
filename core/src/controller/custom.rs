//! A controller written outside the crate, on slices: the [`Control`] trait of armlab's public
//! API (`armlab::Control`) and the adapter that puts one behind [`Controller`], so that it runs
//! in the same loop as every built-in controller (CONTROL.md section 2). Here in the core, so
//! that the adapter is compiled with the loop it runs in, per step.

use super::{ControlOutput, Controller, Measurement};
use crate::reference::RefPoint;

/// The reference at one instant, per joint (rad or m, and their derivatives).
#[derive(Debug, Clone, Copy)]
pub struct Target<'a> {
    pub q: &'a [f64],
    pub qd: &'a [f64],
    pub qdd: &'a [f64],
}

/// A feedback controller written by the user. It is called once per step with the measured
/// state and the reference, and writes the joint torques (N m, or N for a prismatic joint) into
/// `tau`, one per joint, root to tip. The loop then saturates them at the URDF's effort limits
/// and adds the disturbance, as for every built-in controller.
pub trait Control {
    /// The command at time `t` (s) for the measured `q`, `qd`.
    fn control(&mut self, t: f64, q: &[f64], qd: &[f64], reference: &Target, tau: &mut [f64]);
    /// Back to the state before a run (called once at its start).
    fn reset(&mut self) {}
    /// Name for the report and the log.
    fn name(&self) -> &str {
        "custom"
    }
    /// Why the controller cannot go on, once it cannot (e.g. a callback into another language
    /// that raised): asked after every [`Control::control`], it stops the run there with
    /// [`crate::Error::ControllerFailed`] as the report's failure, the log finalized with every
    /// step before it. The default never fails.
    fn failure(&mut self) -> Option<String> {
        None
    }
}

/// The rest of `out` for a command written from outside (a user's law, an episode's caller):
/// the errors the loop records, and the command as one term, all of it "nominal", none of it
/// switching.
pub(super) fn one_term(m: &Measurement, r: &RefPoint, out: &mut ControlOutput) {
    for i in 0..m.q.len() {
        out.e_measured[i] = m.q[i] - r.q[i];
        out.de[i] = m.qd[i] - r.qd[i];
        out.tau_nominal[i] = out.tau[i];
    }
}

/// The user's controller behind the crate's controller trait.
pub struct Custom<'a> {
    user: &'a mut dyn Control,
}

impl<'a> Custom<'a> {
    pub fn new(user: &'a mut dyn Control) -> Self {
        Custom { user }
    }
}

impl Controller for Custom<'_> {
    fn name(&self) -> &str {
        self.user.name()
    }

    fn control(&mut self, m: &Measurement, r: &RefPoint, out: &mut ControlOutput) {
        let target = Target { q: r.q.as_slice(), qd: r.qd.as_slice(), qdd: r.qdd.as_slice() };
        out.tau.fill(0.0);
        self.user.control(m.t, m.q.as_slice(), m.qd.as_slice(), &target, out.tau.as_mut_slice());
        one_term(m, r, out);
    }

    fn reset(&mut self) {
        self.user.reset();
    }

    fn failure(&mut self) -> Option<String> {
        self.user.failure()
    }
}

