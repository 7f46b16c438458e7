//! [`Model`]: what a chain *is*, for the recursive algorithms (per-joint fixed transform,
//! axis, type, spatial inertia; limits and friction per joint), and [`Data`]: the workspaces
//! they fill, allocated once for a model so that the per-call path allocates nothing (the
//! Model/Data split of Pinocchio and MuJoCo, ARCHITECTURE.md). Units: rad or m per joint, kg,
//! m, s; gravity (0, 0, -9.81) m/s^2 in the root frame.

use super::spatial::{Force, Motion, RigidInertia};
use crate::chain::{Chain, ChainJointKind, Pose};
use nalgebra::{DMatrix, DVector, Vector3};

/// Gravity in the root frame (m/s^2), z up (the paper's g = 9.81).
pub const GRAVITY: Vector3<f64> = Vector3::new(0.0, 0.0, -crate::model::GRAVITY);

/// How a joint moves its body.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointType {
    /// Rotation about the axis (revolute or continuous), q in rad.
    Revolute,
    /// Translation along the axis, q in m.
    Prismatic,
}

/// A chain's rigid-body model (joint i moves body i; body i's parent is `parent[i]`, `None`
/// for the fixed base).
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Joint names, root to tip.
    pub names: Vec<String>,
    pub joint_type: Vec<JointType>,
    /// Parent body of each body; always lower than the body's own index.
    pub parent: Vec<Option<usize>>,
    /// The joint frame in the parent body's frame.
    pub tree: Vec<Pose>,
    /// Unit joint axis in the joint frame.
    pub axis: Vec<Vector3<f64>>,
    /// Spatial inertia of each body in its own frame.
    pub inertia: Vec<RigidInertia>,
    /// Gravity in the root frame (m/s^2).
    pub gravity: Vector3<f64>,
    /// Position limits (rad or m); `None` for continuous joints.
    pub limits: Vec<Option<(f64, f64)>>,
    /// Effort limits (N m or N); `INFINITY` for none.
    pub effort: Vec<f64>,
    /// Viscous damping (N m s/rad or N s/m).
    pub damping: Vec<f64>,
    /// Dry friction (N m or N).
    pub friction: Vec<f64>,
}

impl Model {
    /// The model of a chain: its rigid-body part, damping and friction.
    pub fn from_chain(chain: &Chain) -> Model {
        let n = chain.dof();
        Model {
            names: chain.joints.iter().map(|j| j.name.clone()).collect(),
            joint_type: chain
                .joints
                .iter()
                .map(|j| match j.kind {
                    ChainJointKind::Prismatic { .. } => JointType::Prismatic,
                    _ => JointType::Revolute,
                })
                .collect(),
            parent: (0..n).map(|i| i.checked_sub(1)).collect(),
            tree: chain.joints.iter().map(|j| j.origin).collect(),
            axis: chain.joints.iter().map(|j| j.axis).collect(),
            inertia: chain.joints.iter().map(|j| RigidInertia::from_com(j.body.mass, &j.body.com, &j.body.inertia)).collect(),
            gravity: GRAVITY,
            limits: chain.joints.iter().map(|j| j.kind.limits()).collect(),
            effort: chain.joints.iter().map(|j| j.effort_limit()).collect(),
            damping: chain.joints.iter().map(|j| j.damping).collect(),
            friction: chain.joints.iter().map(|j| j.friction).collect(),
        }
    }

    /// Number of joints (= velocity dimension).
    pub fn nv(&self) -> usize {
        self.names.len()
    }

    /// The same model with no damping and no dry friction.
    pub fn without_friction(&self) -> Model {
        let n = self.nv();
        Model { damping: vec![0.0; n], friction: vec![0.0; n], ..self.clone() }
    }

    /// The joint's motion subspace `S_i` in body coordinates (constant for these joints).
    #[inline]
    pub fn subspace(&self, i: usize) -> Motion {
        match self.joint_type[i] {
            JointType::Revolute => Motion { w: self.axis[i], v: Vector3::zeros() },
            JointType::Prismatic => Motion { w: Vector3::zeros(), v: self.axis[i] },
        }
    }

    /// Body i's frame in its parent's frame at joint position `qi`.
    #[inline]
    pub fn joint_pose(&self, i: usize, qi: f64) -> Pose {
        let t = &self.tree[i];
        match self.joint_type[i] {
            JointType::Revolute => Pose { rot: t.rot * crate::chain::axis_angle(&self.axis[i], qi), pos: t.pos },
            JointType::Prismatic => Pose { rot: t.rot, pos: t.pos + t.rot * (self.axis[i] * qi) },
        }
    }
}

/// Workspaces of the algorithms, sized for one model. Each field is filled by the stage named.
#[derive(Debug, Clone)]
pub struct Data {
    /// Body i in its parent's frame (every algorithm).
    pub pose: Vec<Pose>,
    /// Body i in the root frame ([`super::forward_kinematics`]).
    pub world: Vec<Pose>,
    /// Spatial velocity, acceleration and net force of each body, body frame (RNEA).
    pub v: Vec<Motion>,
    pub a: Vec<Motion>,
    pub f: Vec<Force>,
    /// Composite inertia of each body's subtree, root frame (CRBA).
    pub composite: Vec<RigidInertia>,
    /// Each joint's motion subspace in the root frame, about the root origin (CRBA).
    pub s_world: Vec<Motion>,
    /// Inverse dynamics torque ([`super::rnea`]).
    pub tau: DVector<f64>,
    /// Joint-space inertia M(q), full symmetric ([`super::crba`]).
    pub mass: DMatrix<f64>,
    /// `Vm(q, q') q' + G(q)` ([`super::bias`]).
    pub bias: DVector<f64>,
    /// `G(q)` ([`super::gravity`]).
    pub gravity: DVector<f64>,
    /// Forward dynamics acceleration ([`super::forward_dynamics`]).
    pub qdd: DVector<f64>,
    /// Cholesky factor of M (lower triangle) ([`super::forward_dynamics`]).
    pub chol: DMatrix<f64>,
}

impl Data {
    /// Workspaces for `model`.
    pub fn new(model: &Model) -> Data {
        let n = model.nv();
        Data {
            pose: vec![Pose::IDENTITY; n],
            world: vec![Pose::IDENTITY; n],
            v: vec![Motion::ZERO; n],
            a: vec![Motion::ZERO; n],
            f: vec![Force::ZERO; n],
            composite: model.inertia.clone(),
            s_world: vec![Motion::ZERO; n],
            tau: DVector::zeros(n),
            mass: DMatrix::zeros(n, n),
            bias: DVector::zeros(n),
            gravity: DVector::zeros(n),
            qdd: DVector::zeros(n),
            chol: DMatrix::zeros(n, n),
        }
    }
}
