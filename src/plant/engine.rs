//! The rapier set-up both engine plants share (PLANT.md): a URDF into a rapier3d multibody with
//! no colliders (the arm touches nothing, so no broad or narrow phase work), a fixed root,
//! bodies that never sleep, gravity (0, 0, -g), `dt` and the solver iterations; each link's
//! inertia rotated into its link frame first ([`inertias_in_link_frames`]); and the mass
//! properties merged into the bodies, so that the engine's M is right before any step
//! (rapier-urdf leaves them in `additional_mass_properties` until a step merges them).
//! [`super::RapierPlant`] (the paper's two joints) and [`super::ChainRapierPlant`] (any chain)
//! index the result by their joints.

use rapier3d::prelude::*;
use rapier3d_urdf::{urdf_rs, UrdfJointHandle, UrdfLoaderOptions, UrdfMultibodyOptions, UrdfRobot};
use std::path::Path;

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

/// Loads `robot` into a new world stepping at `dt` (s) with `solver_iterations` (rapier
/// integrates once per iteration). `mesh_dir` is where the loader would look for meshes (it
/// builds no colliders, so it reads none).
pub fn load(robot: &urdf_rs::Robot, mesh_dir: &Path, dt: f64, solver_iterations: usize) -> Engine {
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
    let urdf_robot = UrdfRobot::from_robot(&robot, options, mesh_dir);
    // The loader's joint order follows `robot.joints`; remember which URDF joint each is.
    let urdf_index: Vec<usize> = urdf_robot.joints.iter().map(|j| j.urdf_joint_index).collect();
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, 0.0, -(crate::model::GRAVITY as Real));
    world.integration_parameters.dt = dt as Real;
    world.integration_parameters.num_solver_iterations = solver_iterations.max(1);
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
    Engine { world, joints: urdf_index.into_iter().zip(handles.joints).collect() }
}
