//! What a plant is to the loop: the trait a simulated arm implements ([`Plant`]), the true joint
//! state it reports ([`JointState`]), and which implementation a run uses ([`PlantKind`]).

use nalgebra::DVector;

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
