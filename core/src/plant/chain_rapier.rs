//! The true plant of any serial chain (issue 11, first step): the rapier3d multibody that
//! rapier3d-urdf builds from the whole URDF, driven and read through the joints of a
//! [`Chain`], in the chain's order; every arm's engine, the paper's included. The recipe of
//! PLANT.md, loaded by `engine::load_with`: no colliders, a fixed root, mass properties
//! merged before the first step; then the URDF's damping and dry friction written over rapier's
//! defaults, and a joint effort applied as
//! equal and opposite body torques (revolute) or forces (prismatic) along the joint's world
//! axis. Fixed joints stay in the engine as locked links (the chain welds them; the dynamics
//! are the same). Movable joints the chain welds (a gripper off the chain, joints beyond the
//! tip) become fixed joints at their lock value before loading (`weld_locked`), so the engine
//! carries them as payload exactly as the chain's model does.
//!
//! Inertias are rotated into their link frames before loading (`engine::inertias_in_link_frames`:
//! rapier3d-urdf ignores an inertial's rpy).
//!
//! The engine's configuration ([`EngineConfig`], issue 12) is taken whole by
//! [`ChainRapierPlant::with_config`]; with [`LimitMode::Near`] the plant hands a joint's limit
//! to rapier only for the steps that start within the margin of it (see that variant).
//!
//! The closed loop drives it through `chain_plants.rs` (the `Plant` trait); the parity tests
//! (`tests/chain_engine_parity.rs`, `tests/chain_closed_loop.rs`) compare it with the recursive
//! algorithms and the analytic plant.

use crate::chain::{Chain, ChainJointKind};
use super::engine::{EngineConfig, LimitMode};
use crate::error::{Error, Result};
use nalgebra::DMatrix;
use rapier3d::prelude::*;
use rapier3d_urdf::urdf_rs;

/// One chain joint as the engine sees it.
#[derive(Debug, Clone, Copy)]
struct EngineJoint {
    parent: RigidBodyHandle,
    child: RigidBodyHandle,
    link: usize,
    dof: usize,
    /// The joint axis in the child link's frame (= the joint frame).
    axis: Vector,
    prismatic: bool,
    /// The joint's limits (lower, upper) and its bit in rapier's joint data, if it has any.
    limit: Option<(f64, f64, JointAxesMask)>,
}

/// rapier3d multibody of a serial chain.
pub struct ChainRapierPlant {
    world: PhysicsWorld,
    joints: Vec<EngineJoint>,
    handle: MultibodyJointHandle,
    /// Scratch for displacements (engine DoF order).
    disp: Vec<Real>,
    config: EngineConfig,
    dt: f64,
    /// Per chain joint: is its limit handed to rapier for the coming step (`Near` only).
    limit_on: Vec<bool>,
    /// Per chain joint: the velocity at the start of the last step (`Near` only).
    qd_prev: Vec<f64>,
    /// Steps that ended past a limit which was not handed to rapier for that step.
    misses: u64,
}

impl ChainRapierPlant {
    /// Builds the engine from the URDF text the chain was read from, stepping at `dt` (s) with
    /// `solver_iterations` (rapier integrates once per iteration).
    pub fn new(urdf_text: &str, chain: &Chain, dt: f64, solver_iterations: usize) -> Result<Self> {
        Self::with_config(urdf_text, chain, dt, &EngineConfig::with_solver_iterations(solver_iterations))
    }

    /// [`Self::new`] with a whole engine configuration (issue 12).
    pub fn with_config(urdf_text: &str, chain: &Chain, dt: f64, config: &EngineConfig) -> Result<Self> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(Error::param("dt", dt, "must be a positive number of seconds"));
        }
        config.validate()?;
        let engine_err = |reason: String| Error::Engine { file: chain.source.clone(), reason };
        let mut robot = crate::chain::read_urdf(urdf_text).map_err(|e| engine_err(format!("URDF: {e}")))?.0;
        weld_locked(&mut robot, chain);
        if let Some((element, what, x)) = super::engine::beyond_f32(&robot) {
            return Err(engine_err(format!("{element}: {what} {x:e} is beyond the engine's f32 range (|x| <= {:e})", f32::MAX)));
        }
        let engine = super::engine::load_with(&robot, std::path::Path::new("."), dt, config);
        let mut found = Vec::with_capacity(chain.dof());
        for j in &chain.joints {
            let (parent, child, mb) = engine
                .joint(&robot, &j.name)
                .ok_or_else(|| engine_err(format!("joint '{}' was not created by the loader", j.name)))?;
            let mb = mb.ok_or_else(|| engine_err(format!("joint '{}' is not a multibody joint", j.name)))?;
            found.push((parent, child, mb, j.axis, matches!(j.kind, ChainJointKind::Prismatic { .. })));
        }
        let handle = found.first().map(|f| f.2).ok_or_else(|| engine_err("the chain has no joint".into()))?;
        let mut world = engine.world;
        let (mb, _) = world.multibody_joints.get_mut(handle).ok_or_else(|| engine_err("multibody missing".into()))?;
        mb.forward_kinematics(&world.bodies, true);
        mb.update_rigid_bodies(&mut world.bodies, true);
        if mb.ndofs() != chain.dof() {
            return Err(engine_err(format!(
                "the engine built {} degrees of freedom for a chain of {} (the joints the chain locks, {:?}, should have been welded)",
                mb.ndofs(),
                chain.dof(),
                chain.lock_values()
            )));
        }
        let mut joints = Vec::with_capacity(found.len());
        for (parent, child, jh, axis, prismatic) in &found {
            let (_, link) = world.multibody_joints.get(*jh).ok_or_else(|| engine_err("joint handle lost".into()))?;
            let (mb, _) = world.multibody_joints.get(handle).ok_or_else(|| engine_err("multibody lost".into()))?;
            let dof = mb.link(link).map(|l| l.assembly_id()).ok_or_else(|| engine_err("link lost".into()))?;
            let axis_bit = if *prismatic { JointAxesMask::LIN_X } else { JointAxesMask::ANG_X };
            let limited = mb.link(link).is_some_and(|l| l.joint().data.limit_axes.contains(axis_bit));
            let limit = if limited {
                mb.link(link).map(|l| {
                    let k = if *prismatic { 0 } else { 3 };
                    let lim = l.joint().data.limits[k];
                    (lim.min as f64, lim.max as f64, axis_bit)
                })
            } else {
                None
            };
            joints.push(EngineJoint {
                parent: *parent,
                child: *child,
                link,
                dof,
                axis: Vector::new(axis.x as Real, axis.y as Real, axis.z as Real),
                prismatic: *prismatic,
                limit,
            });
        }
        let (mb, _) = world.multibody_joints.get_mut(handle).ok_or_else(|| engine_err("multibody lost".into()))?;
        // Overwrite the whole vectors: rapier's default damping must not leak in.
        mb.damping_mut().fill(0.0);
        mb.frictions_mut().fill(0.0);
        for (e, j) in joints.iter().zip(&chain.joints) {
            mb.damping_mut()[e.dof] = j.damping as Real;
            mb.frictions_mut()[e.dof] = j.friction as Real;
        }
        let n = chain.dof();
        // rapier-urdf hands every limit over; a joint without one has none to hand over.
        let limit_on = joints.iter().map(|j| j.limit.is_some()).collect();
        let mut plant = ChainRapierPlant {
            world,
            joints,
            handle,
            disp: vec![0.0; n],
            config: config.clone(),
            dt,
            limit_on,
            qd_prev: vec![0.0; n],
            misses: 0,
        };
        plant.gate_limits();
        Ok(plant)
    }

    /// The configuration the engine was built with.
    pub fn config(&self) -> &EngineConfig {
        &self.config
    }

    /// How many times a joint ended a step past a limit that [`LimitMode::Near`] had not
    /// handed to rapier for that step (it is handed over from the next step on). Always 0 for
    /// the other modes.
    pub fn limit_misses(&self) -> u64 {
        self.misses
    }

    /// Which chain joints' limits are handed to rapier for the coming step (false for a joint
    /// without limits).
    pub fn limits_handed_over(&self) -> &[bool] {
        &self.limit_on
    }

    /// [`LimitMode::Near`]: turns each limited joint's limit bit on in rapier's joint data
    /// while the joint is within reach of a limit, off otherwise; counts the misses of the step
    /// that just ended. A no-op for the other modes.
    fn gate_limits(&mut self) {
        let LimitMode::Near { margin } = self.config.limits else { return };
        let dt = self.dt;
        let Some((mb, _)) = self.world.multibody_joints.get_mut(self.handle) else { return };
        for (i, j) in self.joints.iter().enumerate() {
            let Some((lower, upper, bit)) = j.limit else { continue };
            let k = if j.prismatic { 0 } else { 3 };
            let q = mb.link(j.link).map_or(0.0, |l| l.joint().coords()[k] as f64);
            let qd = mb.generalized_velocity()[j.dof] as f64;
            let gap = (q - lower).min(upper - q);
            if gap < 0.0 && !self.limit_on[i] {
                self.misses += 1;
            }
            // What the joint may cover in the coming step, with room to spare: twice the step
            // at its speed plus twice the last step's speed change (an acceleration that
            // doubles), plus the margin.
            let reach = margin + 2.0 * dt * (qd.abs() + 2.0 * (qd - self.qd_prev[i]).abs());
            let on = gap <= reach;
            self.qd_prev[i] = qd;
            if on != self.limit_on[i] {
                if let Some(l) = mb.link_mut(j.link) {
                    if on {
                        l.joint.data.limit_axes.insert(bit);
                    } else {
                        l.joint.data.limit_axes.remove(bit);
                    }
                }
                self.limit_on[i] = on;
            }
        }
    }

    fn multibody(&self) -> Option<&Multibody> {
        self.world.multibody_joints.get(self.handle).map(|(mb, _)| mb)
    }

    /// The joint positions (rad or m) and velocities, in the chain's order.
    pub fn state(&self, q: &mut [f64], qd: &mut [f64]) {
        let Some(mb) = self.multibody() else { return };
        let v = mb.generalized_velocity();
        for (i, j) in self.joints.iter().enumerate() {
            // The joint frame's X is the URDF axis: angular X for a revolute joint, linear X
            // for a prismatic one.
            let k = if j.prismatic { 0 } else { 3 };
            q[i] = mb.link(j.link).map_or(f64::NAN, |l| l.joint().coords()[k] as f64);
            qd[i] = v[j.dof] as f64;
        }
    }

    /// Sets the joint positions and velocities (chain order).
    pub fn set_state(&mut self, q: &[f64], qd: &[f64]) {
        let n = self.joints.len();
        let (mut now_q, mut now_qd) = (vec![0.0; n], vec![0.0; n]);
        self.state(&mut now_q, &mut now_qd);
        for (i, j) in self.joints.iter().enumerate() {
            self.disp[j.dof] = (q[i] - now_q[i]) as Real;
        }
        let world = &mut self.world;
        if let Some((mb, _)) = world.multibody_joints.get_mut(self.handle) {
            mb.apply_displacements(&self.disp);
            for (i, j) in self.joints.iter().enumerate() {
                mb.generalized_velocity_mut()[j.dof] = qd[i] as Real;
            }
            mb.forward_kinematics(&world.bodies, false);
            mb.update_rigid_bodies(&mut world.bodies, true);
        }
        // A placed state is a new start: its velocity change is not a step's.
        self.qd_prev.copy_from_slice(qd);
        let misses = self.misses;
        self.gate_limits();
        self.misses = misses;
    }

    /// The engine's per-DoF viscous damping, in chain order (N m s/rad or N s/m): what the
    /// URDF's `<dynamics damping>` became in rapier (diagnostics, never for a controller).
    pub fn engine_damping(&self) -> Vec<f64> {
        self.multibody().map_or_else(Vec::new, |mb| self.joints.iter().map(|j| mb.damping()[j.dof] as f64).collect())
    }

    /// The engine's per-DoF dry friction, in chain order (N m or N): what the URDF's
    /// `<dynamics friction>` became in rapier (diagnostics, never for a controller).
    pub fn engine_friction(&self) -> Vec<f64> {
        self.multibody().map_or_else(Vec::new, |mb| self.joints.iter().map(|j| mb.frictions()[j.dof] as f64).collect())
    }

    /// The engine's joint-space inertia at the current configuration (chain order): rapier's
    /// own factorization of it (`P M = L U`, f32) multiplied back in f64. (Inverting the
    /// factorization and the inverse again, as this did before, doubled the f32 error by the
    /// condition number: 1.2e-3 on a forty-joint chain.) `None` if the engine has no
    /// multibody or a factor is not finite.
    pub fn mass_matrix(&mut self) -> Option<DMatrix<f64>> {
        let world = &mut self.world;
        let (mb, _) = world.multibody_joints.get_mut(self.handle)?;
        mb.dof_inverse_inertia(&world.bodies);
        let (p, l, u) = mb.inv_augmented_mass().clone().unpack();
        let mut full = l.map(|x| x as f64) * u.map(|x| x as f64);
        p.inv_permute_rows(&mut full);
        let n = self.joints.len();
        if self.joints.iter().any(|j| j.dof >= full.nrows()) {
            return None;
        }
        let m = DMatrix::from_fn(n, n, |r, c| full[(self.joints[r].dof, self.joints[c].dof)]);
        m.iter().all(|x| x.is_finite()).then_some(m)
    }

    /// Test hook (issue 22): multiplies the mass and rotational inertia of the body that chain
    /// joint `joint` moves by `factor`, so that a test can show the start-of-run check
    /// ([`super::mass_check`]) refusing a plant that is not the URDF. `false` if there is no
    /// such joint or `factor` is not a positive finite number.
    #[doc(hidden)]
    pub fn scale_body_mass(&mut self, joint: usize, factor: f64) -> bool {
        let Some(j) = self.joints.get(joint) else { return false };
        if !(factor > 0.0 && factor.is_finite()) {
            return false;
        }
        let Some(rb) = self.world.bodies.get_mut(j.child) else { return false };
        let mut mp = rb.mass_properties().local_mprops;
        mp.inv_mass /= factor as Real;
        mp.inv_principal_inertia /= factor as Real;
        rb.set_additional_mass_properties(mp, false);
        rb.recompute_mass_properties_from_colliders(&self.world.colliders);
        true
    }

    /// One engine step under joint efforts `tau` (N m or N, chain order), held over the step.
    pub fn step(&mut self, tau: &[f64]) {
        for j in &self.joints {
            for h in [j.parent, j.child] {
                if let Some(rb) = self.world.bodies.get_mut(h) {
                    rb.reset_torques(false);
                    rb.reset_forces(false);
                }
            }
        }
        for (i, j) in self.joints.iter().enumerate() {
            let (axis_world, at) = match self.world.bodies.get(j.child) {
                Some(rb) => (*rb.rotation() * j.axis, rb.center_of_mass()),
                None => continue,
            };
            let f = axis_world * (tau[i] as Real);
            // A prismatic pair acts at one point (the child's centre of mass), so it adds no
            // moment about the joints upstream; a revolute pair is a couple.
            if let Some(rb) = self.world.bodies.get_mut(j.child) {
                if j.prismatic { rb.add_force(f, true) } else { rb.add_torque(f, true) }
            }
            if let Some(rb) = self.world.bodies.get_mut(j.parent) {
                if j.prismatic { rb.add_force_at_point(-f, at, true) } else { rb.add_torque(-f, true) }
            }
        }
        self.world.step();
        self.gate_limits();
    }
}

/// Turns every joint the chain locks into a fixed joint at its lock value: the origin absorbs
/// the joint's motion (`R(rpy) R(axis, v)` for a rotation, `xyz + R(rpy) axis v` for a
/// translation).
fn weld_locked(robot: &mut urdf_rs::Robot, chain: &Chain) {
    use nalgebra::{Rotation3, Unit, Vector3 as V3};
    for crate::chain::LockedJoint { joint: name, value, .. } in &chain.locked {
        let Some(j) = robot.joints.iter_mut().find(|j| &j.name == name) else { continue };
        let o = &j.origin;
        let rot = Rotation3::from_euler_angles(o.rpy[0], o.rpy[1], o.rpy[2]);
        let axis = V3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
        match j.joint_type {
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                let r = rot * Rotation3::from_axis_angle(&Unit::new_normalize(axis), *value);
                let (roll, pitch, yaw) = r.euler_angles();
                j.origin.rpy = urdf_rs::Vec3([roll, pitch, yaw]);
            }
            urdf_rs::JointType::Prismatic => {
                // The URDF axis need not be unit length; the chain normalizes it, and so here.
                let p = V3::new(o.xyz[0], o.xyz[1], o.xyz[2]) + rot * (Unit::new_normalize(axis).into_inner() * *value);
                j.origin.xyz = urdf_rs::Vec3([p.x, p.y, p.z]);
            }
            _ => {}
        }
        j.joint_type = urdf_rs::JointType::Fixed;
    }
}
