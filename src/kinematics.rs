//! Forward kinematics of the URDF chain in 3D (base_link frame): each joint's transform is
//! `T(origin xyz) R(origin rpy) R(axis, q)`, exactly as a URDF consumer (Foxglove's 3D panel)
//! composes it. Used for `/tf`, the tip trail and the reference path; the planar model's
//! `ArmParams::tip` gives the same tip in the arm's plane.

use crate::urdf::ArmDescription;
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector2, Vector3};

/// What FK needs of the arm.
#[derive(Debug, Clone, PartialEq)]
pub struct Kinematics {
    /// Frame names: base, link 1, link 2 (the URDF link names).
    pub frames: [String; 3],
    /// Joint origins (parent frame), their rotations, and unit axes.
    pub origins: [Vector3<f64>; 2],
    pub origin_rpy: [[f64; 3]; 2],
    pub axes: [Unit<Vector3<f64>>; 2],
    /// The tip in link 2's frame.
    pub tip: Vector3<f64>,
}

impl Kinematics {
    /// From a validated arm.
    pub fn new(arm: &ArmDescription) -> Self {
        let j = &arm.joints;
        Kinematics {
            frames: [arm.base_link.clone(), j[0].child.clone(), j[1].child.clone()],
            origins: [Vector3::from(j[0].origin_xyz), Vector3::from(j[1].origin_xyz)],
            origin_rpy: [j[0].origin_rpy, j[1].origin_rpy],
            axes: [Unit::new_normalize(Vector3::from(j[0].axis)), Unit::new_normalize(Vector3::from(j[1].axis))],
            tip: Vector3::new(arm.links[1].reach, 0.0, 0.0),
        }
    }

    /// The transform of joint `i` (parent link -> child link) at angle `q` (rad).
    pub fn joint_transform(&self, i: usize, q: f64) -> Isometry3<f64> {
        let [r, p, y] = self.origin_rpy[i];
        let rot = UnitQuaternion::from_euler_angles(r, p, y) * UnitQuaternion::from_axis_angle(&self.axes[i], q);
        Isometry3::from_parts(Translation3::from(self.origins[i]), rot)
    }

    /// Poses of link 1 and link 2 in the base frame.
    pub fn link_poses(&self, q: &Vector2<f64>) -> [Isometry3<f64>; 2] {
        let a = self.joint_transform(0, q[0]);
        let b = a * self.joint_transform(1, q[1]);
        [a, b]
    }

    /// The tip position in the base frame (m).
    pub fn tip(&self, q: &Vector2<f64>) -> Vector3<f64> {
        (self.link_poses(q)[1] * nalgebra::Point3::from(self.tip)).coords
    }
}
