//! The rapier set-up of the engine plant (PLANT.md): a URDF into a rapier3d multibody with
//! no colliders (the arm touches nothing, so no broad or narrow phase work), a fixed root,
//! bodies that never sleep, gravity (0, 0, -g), `dt` and the solver iterations; each link's
//! inertia rotated into its link frame first ([`inertias_in_link_frames`]), and its principal
//! moments and axes computed in f64 by armlab (`super::inertia`; parry's f32 eigensolver
//! misplaces them for small tensors); and the mass properties merged into the bodies, so that the engine's M is right before any step
//! (rapier-urdf leaves them in `additional_mass_properties` until a step merges them).
//! [`super::ChainRapierPlant`] indexes the result by its chain's joints (every arm, the paper's
//! included). [`EngineConfig`] is the engine's configuration per arm
//! (issue 12): rapier's substeps and inner iterations, CCD, and how joint limits are handed to
//! rapier; its default is the configuration every run used before it existed.

use rapier3d::prelude::*;
use rapier3d_urdf::{urdf_rs, UrdfJointHandle, UrdfLoaderOptions, UrdfMultibodyOptions, UrdfRobot};
use std::path::Path;

/// How the URDF's joint limits reach rapier (issue 12). rapier 0.36.1 builds a constraint row
/// for every limited DoF at every substep (an `M^-1 J` solve each), even when the joint is far
/// inside its range, where the row's impulse bounds are `[0, 0]` and it does nothing; and the
/// row only pushes once the joint is *past* the limit at the start of a substep
/// (`unit_joint_limit_constraint`: `min_enabled = curr_pos < limits[0]`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum LimitMode {
    /// Every limit handed to rapier at every step (rapier's own behaviour; the default).
    Always,
    /// A joint's limit is handed to rapier for the next step only while the joint's distance to
    /// it is at most `margin + 2 dt (|q'| + 2 |q' - q'_prev|)` (rad or m; q'_prev the speed a
    /// step earlier), or the joint is past it; otherwise the limit row, which would be inert,
    /// is not built. Within a step
    /// rapier only acts on a limit the joint has already passed, so this gives the same motion as
    /// `Always` whenever no joint covers more than that distance in one step
    /// (`ChainRapierPlant::limit_misses` counts the steps where one did).
    Near { margin: f64 },
    /// No limits at all: the joints pass them. For studies of the limits' cost only.
    Off,
}

/// The engine's configuration (issue 12). `Default` is the configuration armlab used before
/// this type existed, and the paper's preset's: 6 solver iterations, rapier's inner iterations
/// and CCD, limits always on. Why 6: rapier integrates once per solver iteration, so the
/// open-loop error against RK4 falls with the iterations; on the paper's ideal arm over 2 s
/// at dt = 1 ms (the larger of `tests/parity.rs`'s two torque profiles) it is 2.2e-2 rad at 1,
/// 5.5e-3 at 4 (rapier's default), 3.6e-3 at 6 and 2.8e-3 at 8, so six keeps that test's
/// bound of 5e-3 rad with margin at ~75% of the cost of eight (each iteration is a substep).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EngineConfig {
    /// `IntegrationParameters::num_solver_iterations`: in rapier 0.36.1 each is a substep of
    /// `dt / solver_iterations` (the multibody's mass matrix is rebuilt and LU-factorized in
    /// every one), so this is the integrator's resolution and the cost's main factor.
    pub solver_iterations: usize,
    /// `num_internal_pgs_iterations`: constraint sweeps per substep (joint limits, dry friction).
    pub pgs_iterations: usize,
    /// `num_internal_stabilization_iterations`: unbiased constraint sweeps per substep.
    pub stabilization_iterations: usize,
    /// How the joint limits reach rapier.
    pub limits: LimitMode,
}

/// The most constraint sweeps (PGS or stabilization) per substep that a scenario may ask for.
pub const MAX_SWEEPS: usize = 100;

impl Default for EngineConfig {
    fn default() -> Self {
        EngineConfig { solver_iterations: 6, pgs_iterations: 1, stabilization_iterations: 1, limits: LimitMode::Always }
    }
}

impl EngineConfig {
    /// Today's configuration with another iteration count.
    pub fn with_solver_iterations(solver_iterations: usize) -> Self {
        EngineConfig { solver_iterations, ..EngineConfig::default() }
    }

    /// Checks the values: 1 to 1000 substeps, 1 to [`MAX_SWEEPS`] PGS sweeps and at most
    /// [`MAX_SWEEPS`] stabilization sweeps per substep, a finite margin >= 0. The bounds keep
    /// one step short enough to be interrupted (the loop checks Ctrl-C between steps): a
    /// damaged report's `pgs_iterations` of 1e5 made a single step run for minutes.
    pub fn validate(&self) -> crate::error::Result<()> {
        use crate::error::Error;
        if self.solver_iterations == 0 || self.solver_iterations > 1000 {
            return Err(Error::param("engine.solver_iterations", self.solver_iterations, "must be between 1 and 1000"));
        }
        if self.pgs_iterations == 0 || self.pgs_iterations > MAX_SWEEPS {
            return Err(Error::param("engine.pgs_iterations", self.pgs_iterations, format!("must be between 1 and {MAX_SWEEPS}")));
        }
        if self.stabilization_iterations > MAX_SWEEPS {
            return Err(Error::param("engine.stabilization_iterations", self.stabilization_iterations, format!("must be between 0 and {MAX_SWEEPS}")));
        }
        if let LimitMode::Near { margin } = self.limits
            && !(margin.is_finite() && margin >= 0.0)
        {
            return Err(Error::param("engine.limits.near.margin", margin, "must be a finite distance >= 0 (rad or m)"));
        }
        Ok(())
    }

    /// A short label for tables: `6 it, limits always`.
    pub fn label(&self) -> String {
        let limits = match self.limits {
            LimitMode::Always => "limits always".to_string(),
            LimitMode::Near { margin } => format!("limits near ({margin} margin)"),
            LimitMode::Off => "limits off".to_string(),
        };
        let mut s = format!("{} it, {limits}", self.solver_iterations);
        if self.pgs_iterations != 1 {
            s += &format!(", {} pgs", self.pgs_iterations);
        }
        if self.stabilization_iterations != 1 {
            s += &format!(", {} stab", self.stabilization_iterations);
        }
        s
    }
}

/// A scenario's `[engine]` table as written: each field absent or given. A run resolves it
/// field by field over its preset's engine ([`EngineSpec::over`]), so that `[engine]
/// solver_iterations = 3` on an arm of the `urdf` preset keeps that preset's limit mode, and
/// records the whole resolved configuration.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EngineSpec {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solver_iterations: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pgs_iterations: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stabilization_iterations: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limits: Option<LimitMode>,
}

impl From<EngineConfig> for EngineSpec {
    fn from(c: EngineConfig) -> Self {
        EngineSpec {
            solver_iterations: Some(c.solver_iterations),
            pgs_iterations: Some(c.pgs_iterations),
            stabilization_iterations: Some(c.stabilization_iterations),
            limits: Some(c.limits),
        }
    }
}

impl EngineSpec {
    /// The given fields over `base` (a preset's engine).
    pub fn over(&self, base: &EngineConfig) -> EngineConfig {
        EngineConfig {
            solver_iterations: self.solver_iterations.unwrap_or(base.solver_iterations),
            pgs_iterations: self.pgs_iterations.unwrap_or(base.pgs_iterations),
            stabilization_iterations: self.stabilization_iterations.unwrap_or(base.stabilization_iterations),
            limits: self.limits.unwrap_or(base.limits),
        }
    }

    /// Checks the given values (as [`EngineConfig::validate`] does, over any base).
    pub fn validate(&self) -> crate::error::Result<()> {
        self.over(&EngineConfig::default()).validate()
    }

    /// An error when the limit mode is changed from `base`'s on an arm without position
    /// limits, where no limit constraint exists for it to act on. (The constraint sweeps,
    /// `pgs_iterations` and `stabilization_iterations`, also act on the joint motors that carry
    /// the URDF's damping and dry friction, so they can act on any arm: `tests/engine_fields.rs`
    /// measures both on the paper's arm, which has no limit.) A value equal to `base`'s is the
    /// default written out, and is accepted.
    pub fn check_applies(&self, base: &EngineConfig, has_limits: bool, source: &str) -> crate::error::Result<()> {
        match self.limits.filter(|v| !has_limits && *v != base.limits) {
            None => Ok(()),
            Some(v) => Err(crate::error::Error::param(
                "engine.limits",
                format!("{v:?}").to_lowercase(),
                format!("cannot change anything on {source}: none of its joints has a position limit, so there is no limit constraint for the mode to act on (remove it, or give an arm with limits)"),
            )),
        }
    }
}

/// A loaded engine: the world, and per URDF joint the handles the loader made for it.
pub struct Engine {
    pub world: PhysicsWorld,
    /// `(index of the joint in robot.joints, its bodies and multibody joint)`, in load order.
    pub joints: Vec<(usize, UrdfJointHandle<Option<MultibodyJointHandle>>)>,
}

impl Engine {
    /// The handles of the URDF joint named `name` in `robot`: (parent body, child body, the
    /// multibody joint, `None` if the loader made it no multibody joint). `None` if the loader
    /// did not create it.
    pub fn joint(&self, robot: &urdf_rs::Robot, name: &str) -> Option<(RigidBodyHandle, RigidBodyHandle, Option<MultibodyJointHandle>)> {
        self.joints
            .iter()
            .find(|(i, _)| robot.joints.get(*i).is_some_and(|j| j.name == name))
            .map(|(_, h)| (h.link1, h.link2, h.joint))
    }
}

/// Rotates every link's inertia tensor from its `<inertial><origin rpy>` frame into the link
/// frame (`I_link = R I R^T`, R = Rz(yaw) Ry(pitch) Rx(roll)) and zeroes the rpy. rapier3d-urdf
/// 0.36.1 reads an inertial's origin translation but not its rpy (`urdf_to_rigid_body` takes the
/// tensor as given in the link frame); real descriptions rotate their inertial frames (UR5's
/// upper arm and forearm: rpy = 0 pi/2 0), which made the engine's M differ from the URDF's by
/// 15%. The centre of mass is unchanged; a link with rpy 0 is left exactly as it is.
pub fn inertias_in_link_frames(robot: &mut urdf_rs::Robot) {
    for link in &mut robot.links {
        let inertial = &mut link.inertial;
        let [r, p, y] = inertial.origin.rpy.0;
        if r == 0.0 && p == 0.0 && y == 0.0 {
            continue;
        }
        let rot = nalgebra::Rotation3::from_euler_angles(r, p, y);
        let i = &inertial.inertia;
        let tensor = nalgebra::Matrix3::new(i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz);
        let t = rot.matrix() * tensor * rot.matrix().transpose();
        inertial.inertia = urdf_rs::Inertia { ixx: t[(0, 0)], ixy: t[(0, 1)], ixz: t[(0, 2)], iyy: t[(1, 1)], iyz: t[(1, 2)], izz: t[(2, 2)] };
        inertial.origin.rpy = urdf_rs::Vec3([0.0, 0.0, 0.0]);
    }
}

/// The first number the engine reads from `robot` that f32 cannot hold (rapier works in f32,
/// the chain in f64): the element, what it is and its value. The engine reads the inertials,
/// the joints' origins, axes and limits, and the damping and friction the plant writes; a
/// finite f64 beyond `f32::MAX` would become an infinity inside rapier.
pub fn beyond_f32(robot: &urdf_rs::Robot) -> Option<(String, &'static str, f64)> {
    let over = |v: &[f64]| v.iter().copied().find(|x| (*x as f32).is_infinite());
    for l in &robot.links {
        let i = &l.inertial;
        let t = &i.inertia;
        let e = || format!("link '{}' <inertial>", l.name);
        for (what, v) in [("origin", [i.origin.xyz.0, i.origin.rpy.0].concat()), ("mass", vec![i.mass.value]), ("inertia", vec![t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz])] {
            if let Some(x) = over(&v) {
                return Some((e(), what, x));
            }
        }
    }
    for j in &robot.joints {
        let d = j.dynamics.as_ref().map_or([0.0, 0.0], |d| [d.damping, d.friction]);
        for (what, v) in [("<origin>", [j.origin.xyz.0, j.origin.rpy.0].concat()), ("<axis>", j.axis.xyz.0.to_vec()), ("<limit>", vec![j.limit.lower, j.limit.upper]), ("<dynamics>", d.to_vec())] {
            if let Some(x) = over(&v) {
                return Some((format!("joint '{}'", j.name), what, x));
            }
        }
    }
    None
}

/// Loads `robot` into a new world stepping at `dt` (s) with `solver_iterations` (rapier
/// integrates once per iteration) and the rest of [`EngineConfig::default`]. `mesh_dir` is
/// where the loader would look for meshes (it builds no colliders, so it reads none).
pub fn load(robot: &urdf_rs::Robot, mesh_dir: &Path, dt: f64, solver_iterations: usize) -> Engine {
    load_with(robot, mesh_dir, dt, &EngineConfig::with_solver_iterations(solver_iterations))
}

/// [`load`] with a whole [`EngineConfig`]. The loader's integration parameters are set here;
/// [`LimitMode::Near`] is applied step by step by the plant ([`super::ChainRapierPlant`]);
/// [`LimitMode::Off`] clears every joint's limit here, and a joint the chain reads without a
/// position limit (`lower == upper`) has its limit cleared whatever the mode.
pub fn load_with(robot: &urdf_rs::Robot, mesh_dir: &Path, dt: f64, config: &EngineConfig) -> Engine {
    let mut robot = robot.clone();
    inertias_in_link_frames(&mut robot);
    let options = UrdfLoaderOptions {
        create_colliders_from_collision_shapes: false,
        create_colliders_from_visual_shapes: false,
        apply_imported_mass_props: true,
        make_roots_fixed: true,
        squeeze_empty_fixed_links: false,
        rigid_body_blueprint: RigidBodyBuilder::dynamic().can_sleep(false),
        ..Default::default()
    };
    let mut urdf_robot = UrdfRobot::from_robot(&robot, options, mesh_dir);
    // A link whose loader-built inertia is not its URDF tensor gets armlab's f64 decomposition
    // (`super::inertia`: parry's f32 eigensolver misplaces the principal axes of tensors under
    // about 1e-5 kg m^2).
    for link in &mut urdf_robot.links {
        if let Some(mp) = robot.links.get(link.urdf_link_index).and_then(|l| super::inertia::repaired(&l.inertial)) {
            link.body.set_additional_mass_properties(mp, false);
        }
    }
    // The loader's joint order follows `robot.joints`; remember which URDF joint each is.
    let urdf_index: Vec<usize> = urdf_robot.joints.iter().map(|j| j.urdf_joint_index).collect();
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, 0.0, -(crate::model::GRAVITY as Real));
    world.integration_parameters.dt = dt as Real;
    world.integration_parameters.num_solver_iterations = config.solver_iterations.max(1);
    world.integration_parameters.num_internal_pgs_iterations = config.pgs_iterations.max(1);
    world.integration_parameters.num_internal_stabilization_iterations = config.stabilization_iterations;
    // CCD has nothing to sweep (no colliders): rapier's default of 1, not a setting (a field
    // that changes no trajectory is refused, not recorded).
    world.integration_parameters.max_ccd_substeps = 1;
    let handles = urdf_robot.insert_using_multibody_joints(
        &mut world.bodies,
        &mut world.colliders,
        &mut world.multibody_joints,
        UrdfMultibodyOptions::DISABLE_SELF_CONTACTS,
    );
    let body_handles: Vec<RigidBodyHandle> = world.bodies.iter().map(|(h, _)| h).collect();
    for h in body_handles {
        if let Some(rb) = world.bodies.get_mut(h) {
            rb.recompute_mass_properties_from_colliders(&world.colliders);
        }
    }
    // The limits rapier keeps: none with `LimitMode::Off`; otherwise the chain's reading of
    // each joint (`chain::urdf_position_limits`): rapier3d-urdf hands over every revolute and
    // prismatic range as written, and a `lower == upper` range, which the chain reads as no
    // limit, would freeze the joint at that value.
    let unlimited = |i: usize| config.limits == LimitMode::Off || robot.joints.get(i).is_some_and(|j| matches!(crate::chain::urdf_position_limits(j), Ok(None)));
    let multibodies: Vec<MultibodyJointHandle> = urdf_index.iter().zip(&handles.joints).filter(|(i, _)| unlimited(**i)).filter_map(|(_, h)| h.joint).collect();
    for h in multibodies {
        if let Some((mb, link)) = world.multibody_joints.get_mut(h)
            && let Some(l) = mb.link_mut(link)
        {
            l.joint.data.limit_axes = JointAxesMask::empty();
        }
    }
    Engine { world, joints: urdf_index.into_iter().zip(handles.joints).collect() }
}
