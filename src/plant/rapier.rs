//! The true plant: a rapier3d reduced-coordinate multibody built from the URDF by rapier3d-urdf.
//! rapier is touched only inside `plant/` (f32 inside; f64 at the boundary); the loading is
//! shared with the chain plant (`engine.rs`).
//!
//! What the loader ignores we apply ourselves (PLANT.md): `<dynamics damping>` goes to
//! `Multibody::damping_mut` (overwriting rapier's default 0.1 per angular DoF, which would be
//! friction nobody asked for), `<dynamics friction>` to `Multibody::frictions_mut` (dry friction,
//! MuJoCo `frictionloss` semantics). The fixed root is collapsed to zero DoFs by
//! `forward_kinematics` before any per-DoF vector is indexed, so the dynamics never advance
//! before the run starts. Effort limits are applied by the loop, which knows them from the URDF.
//!
//! A joint torque `tau` about the joint's world axis `a` acts as `+tau a` on the child link and
//! `-tau a` on the parent; body torques accumulate in rapier, so they are reset every step.

use super::{JointState, Plant};
use crate::error::{Error, Result};
use crate::urdf::ArmDescription;
use nalgebra::{Matrix2, Vector2};
use rapier3d::prelude::*;

/// Solver iterations per step. rapier integrates once per solver iteration (substeps), so the
/// open-loop error against RK4 falls as 1/iterations: measured on the ideal arm over 2 s at
/// dt = 1 ms, 2.0e-2 rad at 1, 5.1e-3 at 4 (rapier's default), 2.6e-3 at 8. Six keeps the parity
/// bound of 5e-3 rad with margin at ~75% of the cost of eight.
pub const DEFAULT_SOLVER_ITERATIONS: usize = 6;

/// One actuated joint as the engine sees it.
#[derive(Debug, Clone, Copy)]
struct EngineJoint {
    parent: RigidBodyHandle,
    child: RigidBodyHandle,
    /// Index of the joint's link inside the multibody.
    link: usize,
    /// Index of its DoF in the generalized vectors.
    dof: usize,
    /// Joint axis in the parent link frame.
    axis: Vector,
}

/// rapier3d multibody arm.
pub struct RapierPlant {
    world: PhysicsWorld,
    joints: [EngineJoint; 2],
    /// Handle of a joint of the multibody (to find it in the joint set).
    handle: MultibodyJointHandle,
    dt: f64,
    /// Engine steps per control step (the torque is held over all of them).
    substeps: usize,
}

impl RapierPlant {
    /// Builds the engine from a validated arm, stepping at `dt` (s).
    pub fn new(arm: &ArmDescription, dt: f64) -> Result<Self> {
        let engine_err = |reason: String| Error::Engine {
            file: arm.source.clone(),
            reason,
        };
        let engine = super::engine::load(&arm.robot, &arm.mesh_dir, dt, DEFAULT_SOLVER_ITERATIONS);
        let mut found = Vec::with_capacity(2);
        for desc in &arm.joints {
            let (parent, child, mb_handle) = engine
                .joint(&arm.robot, &desc.name)
                .ok_or_else(|| engine_err(format!("joint '{}' was not created by the loader", desc.name)))?;
            let mb_handle = mb_handle.ok_or_else(|| engine_err(format!("joint '{}' is not a multibody joint", desc.name)))?;
            found.push((parent, child, mb_handle, desc.axis));
        }
        let handle = found[0].2;
        let mut world = engine.world;

        // Collapse the fixed root to 0 DoFs without advancing the dynamics, then index DoFs.
        let (mb, _) = world
            .multibody_joints
            .get_mut(handle)
            .ok_or_else(|| engine_err("multibody missing after insertion".into()))?;
        mb.forward_kinematics(&world.bodies, true);
        mb.update_rigid_bodies(&mut world.bodies, true);
        if mb.ndofs() != 2 {
            return Err(engine_err(format!("expected 2 degrees of freedom, the engine built {}", mb.ndofs())));
        }
        let mut joints = Vec::with_capacity(2);
        for (parent, child, jh, axis) in &found {
            let (_, link) = world
                .multibody_joints
                .get(*jh)
                .ok_or_else(|| engine_err("joint handle lost".into()))?;
            let (mb, _) = world.multibody_joints.get(handle).ok_or_else(|| engine_err("multibody lost".into()))?;
            let dof = mb.link(link).map(|l| l.assembly_id()).ok_or_else(|| engine_err("link lost".into()))?;
            joints.push(EngineJoint {
                parent: *parent,
                child: *child,
                link,
                dof,
                axis: Vector::new(axis[0] as Real, axis[1] as Real, axis[2] as Real),
            });
        }
        let joints = [joints[0], joints[1]];

        let (mb, _) = world.multibody_joints.get_mut(handle).ok_or_else(|| engine_err("multibody lost".into()))?;
        // Overwrite the whole vectors: rapier's default damping must not leak in.
        mb.damping_mut().fill(0.0);
        mb.frictions_mut().fill(0.0);
        for (j, desc) in joints.iter().zip(&arm.joints) {
            mb.damping_mut()[j.dof] = desc.damping as Real;
            mb.frictions_mut()[j.dof] = desc.friction as Real;
        }

        Ok(RapierPlant {
            world,
            joints,
            handle,
            dt,
            substeps: 1,
        })
    }

    /// Runs the engine at `dt / n` inside each control step of `dt` (`n` >= 1).
    pub fn with_substeps(mut self, n: usize) -> Self {
        self.substeps = n.max(1);
        self.world.integration_parameters.dt = (self.dt / self.substeps as f64) as Real;
        self
    }

    /// Mutable access to the engine's integration parameters (for tuning experiments).
    pub fn integration_parameters_mut(&mut self) -> &mut IntegrationParameters {
        &mut self.world.integration_parameters
    }

    /// Sets the engine's solver iterations per step (rapier's default is 4).
    pub fn with_solver_iterations(mut self, n: usize) -> Self {
        self.world.integration_parameters.num_solver_iterations = n.max(1);
        self
    }

    fn multibody(&self) -> &Multibody {
        match self.world.multibody_joints.get(self.handle) {
            Some((mb, _)) => mb,
            None => unreachable!("multibody handle validated at construction"),
        }
    }

    fn multibody_mut(&mut self) -> &mut Multibody {
        match self.world.multibody_joints.get_mut(self.handle) {
            Some((mb, _)) => mb,
            None => unreachable!("multibody handle validated at construction"),
        }
    }

    /// The engine's per-DoF viscous damping, in joint order (N m s/rad).
    pub fn engine_damping(&self) -> [f64; 2] {
        let mb = self.multibody();
        self.joints.map(|j| mb.damping()[j.dof] as f64)
    }

    /// The engine's per-DoF dry friction, in joint order (N m).
    pub fn engine_friction(&self) -> [f64; 2] {
        let mb = self.multibody();
        self.joints.map(|j| mb.frictions()[j.dof] as f64)
    }

    /// The engine's joint-space inertia matrix at the current configuration (kg m^2), from its
    /// own articulated-body assembly (armature included, damping excluded).
    pub fn mass_matrix(&mut self) -> Option<Matrix2<f64>> {
        let joints = self.joints;
        let world = &mut self.world;
        let (mb, _) = world.multibody_joints.get_mut(self.handle)?;
        // Reassembles M at dt = 0 (no damping term) for the current coordinates.
        mb.dof_inverse_inertia(&world.bodies);
        let minv = mb.inv_augmented_mass().clone().try_inverse()?;
        let mut m = Matrix2::zeros();
        for (r, jr) in joints.iter().enumerate() {
            for (c, jc) in joints.iter().enumerate() {
                m[(r, c)] = minv[(jr.dof, jc.dof)] as f64;
            }
        }
        m.try_inverse()
    }

    /// The engine's own last generalized acceleration (rad/s^2): diagnostics only, never for a
    /// controller.
    pub fn engine_acceleration(&self) -> Vector2<f64> {
        let mb = self.multibody();
        let a = mb.generalized_acceleration();
        Vector2::new(a[self.joints[0].dof] as f64, a[self.joints[1].dof] as f64)
    }
}

impl Plant<2> for RapierPlant {
    fn dt(&self) -> f64 {
        self.dt
    }

    fn state(&self) -> JointState<2> {
        let mb = self.multibody();
        let v = mb.generalized_velocity();
        let mut s = JointState::default();
        for (i, j) in self.joints.iter().enumerate() {
            // A revolute joint's free coordinate is its local angular X, aligned with the URDF axis.
            s.q[i] = mb.link(j.link).map(|l| l.joint().coords()[3] as f64).unwrap_or(f64::NAN);
            s.qd[i] = v[j.dof] as f64;
        }
        s
    }

    fn set_state(&mut self, s: &JointState<2>) {
        let now = self.state();
        let joints = self.joints;
        let mb = self.multibody_mut();
        let mut disp: [Real; 2] = [0.0; 2];
        for (i, j) in joints.iter().enumerate() {
            disp[j.dof] = (s.q[i] - now.q[i]) as Real;
        }
        mb.apply_displacements(&disp);
        for (i, j) in joints.iter().enumerate() {
            mb.generalized_velocity_mut()[j.dof] = s.qd[i] as Real;
        }
        let world = &mut self.world;
        if let Some((mb, _)) = world.multibody_joints.get_mut(self.handle) {
            mb.forward_kinematics(&world.bodies, false);
            mb.update_rigid_bodies(&mut world.bodies, true);
        }
    }

    fn step(&mut self, tau: &Vector2<f64>) {
        for j in &self.joints {
            for h in [j.parent, j.child] {
                if let Some(rb) = self.world.bodies.get_mut(h) {
                    rb.reset_torques(false);
                }
            }
        }
        for (i, j) in self.joints.iter().enumerate() {
            let axis_world = match self.world.bodies.get(j.parent) {
                Some(rb) => *rb.rotation() * j.axis,
                None => continue,
            };
            let t = axis_world * (tau[i] as Real);
            if let Some(rb) = self.world.bodies.get_mut(j.child) {
                rb.add_torque(t, true);
            }
            if let Some(rb) = self.world.bodies.get_mut(j.parent) {
                rb.add_torque(-t, true);
            }
        }
        for _ in 0..self.substeps {
            self.world.step();
        }
    }

    fn name(&self) -> &'static str {
        "rapier"
    }
}
