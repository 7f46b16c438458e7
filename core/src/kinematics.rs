//! Forward kinematics of every URDF joint, for the log (`/tf`, the tip trail, the reference
//! path): each joint's transform parent link -> child link is `T(origin xyz) R(origin rpy)`
//! followed by `R(axis, q)` (revolute, continuous) or `T(axis q)` (prismatic), exactly as a URDF
//! consumer (Foxglove's 3D panel) composes it. Chain joints take the run's `q`; movable joints
//! the chain welds take their lock value; fixed joints none. The dynamics never use this module
//! (they use `dynamics::forward_kinematics` on the welded chain).

use crate::chain::Chain;
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use rapier3d_urdf::urdf_rs;
use std::collections::HashMap;

/// Where a movable joint's value comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Source {
    /// Chain joint `i` (0-based, root to tip).
    Joint(usize),
    /// Welded at this value (rad or m).
    Locked(f64),
}

/// How a joint moves its child.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FrameMotion {
    Fixed,
    Revolute(Source),
    Prismatic(Source),
}

/// One URDF joint as a frame transform.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameJoint {
    pub parent: String,
    pub child: String,
    pub origin_xyz: Vector3<f64>,
    pub origin_rpy: [f64; 3],
    pub axis: Unit<Vector3<f64>>,
    pub motion: FrameMotion,
    /// The largest |value| a prismatic chain joint reaches within its limits (m); 0 otherwise.
    pub travel: f64,
}

/// What FK needs of the arm.
#[derive(Debug, Clone, PartialEq)]
pub struct Kinematics {
    /// The root link (the base frame).
    pub base: String,
    /// Every URDF joint, parents before children.
    pub joints: Vec<FrameJoint>,
    /// Indices into `joints` from the root to the tip link.
    tip_path: Vec<usize>,
    /// The tracked point in the tip link's frame (m): the tip link's origin, or the paper arm's
    /// link-2 end.
    pub tip_offset: Vector3<f64>,
}

impl Kinematics {
    /// From the URDF `robot` the `chain` was read from; `tip_offset` is the tracked point in the
    /// tip link's frame.
    pub fn new(robot: &urdf_rs::Robot, chain: &Chain, tip_offset: Vector3<f64>) -> Self {
        let chain_index: HashMap<&str, usize> = chain.joints.iter().enumerate().map(|(i, j)| (j.name.as_str(), i)).collect();
        let locked: HashMap<&str, f64> = chain.locked.iter().map(|l| (l.joint.as_str(), l.value)).collect();
        // Parents before children: a breadth-first walk from the root.
        let mut order = Vec::new();
        let mut frontier = vec![chain.root.clone()];
        let mut placed = vec![false; robot.joints.len()];
        while let Some(link) = frontier.pop() {
            for (k, j) in robot.joints.iter().enumerate() {
                if !placed[k] && j.parent.link == link {
                    placed[k] = true;
                    order.push(k);
                    frontier.push(j.child.link.clone());
                }
            }
        }
        let joints: Vec<FrameJoint> = order
            .iter()
            .map(|&k| {
                let j = &robot.joints[k];
                let source = chain_index.get(j.name.as_str()).map(|&i| Source::Joint(i)).unwrap_or(Source::Locked(locked.get(j.name.as_str()).copied().unwrap_or(0.0)));
                let motion = match j.joint_type {
                    urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => FrameMotion::Revolute(source),
                    urdf_rs::JointType::Prismatic => FrameMotion::Prismatic(source),
                    _ => FrameMotion::Fixed,
                };
                let a = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
                let travel = match (source, &motion) {
                    (Source::Joint(i), FrameMotion::Prismatic(_)) => chain.joints[i].kind.limits().map_or(0.0, |(lo, hi)| lo.abs().max(hi.abs())),
                    (Source::Locked(v), FrameMotion::Prismatic(_)) => v.abs(),
                    _ => 0.0,
                };
                FrameJoint {
                    parent: j.parent.link.clone(),
                    child: j.child.link.clone(),
                    origin_xyz: Vector3::new(j.origin.xyz[0], j.origin.xyz[1], j.origin.xyz[2]),
                    origin_rpy: [j.origin.rpy[0], j.origin.rpy[1], j.origin.rpy[2]],
                    axis: Unit::try_new(a, 1e-12).unwrap_or(Vector3::x_axis()),
                    motion,
                    travel,
                }
            })
            .collect();
        // The path root -> tip, walking up from the tip.
        let mut tip_path = Vec::new();
        let mut link = chain.tip.clone();
        while let Some(k) = joints.iter().position(|j| j.child == link) {
            tip_path.push(k);
            link = joints[k].parent.clone();
        }
        tip_path.reverse();
        Kinematics { base: chain.root.clone(), joints, tip_path, tip_offset }
    }

    /// The transform of joint `k` (parent link -> child link) at the chain's positions `q`.
    pub fn joint_transform(&self, k: usize, q: &[f64]) -> Isometry3<f64> {
        let j = &self.joints[k];
        let [r, p, y] = j.origin_rpy;
        let value = |s: Source| match s {
            Source::Joint(i) => q.get(i).copied().unwrap_or(0.0),
            Source::Locked(v) => v,
        };
        let origin = UnitQuaternion::from_euler_angles(r, p, y);
        match j.motion {
            FrameMotion::Fixed => Isometry3::from_parts(Translation3::from(j.origin_xyz), origin),
            FrameMotion::Revolute(s) => {
                Isometry3::from_parts(Translation3::from(j.origin_xyz), origin * UnitQuaternion::from_axis_angle(&j.axis, value(s)))
            }
            FrameMotion::Prismatic(s) => {
                Isometry3::from_parts(Translation3::from(j.origin_xyz + origin * (j.axis.into_inner() * value(s))), origin)
            }
        }
    }

    /// The tip link's pose in the base frame at `q`.
    pub fn tip_pose(&self, q: &[f64]) -> Isometry3<f64> {
        let mut pose = Isometry3::identity();
        for (n, &k) in self.tip_path.iter().enumerate() {
            // The first factor alone, not identity * it: the two-link arm keeps its bits.
            pose = if n == 0 { self.joint_transform(k, q) } else { pose * self.joint_transform(k, q) };
        }
        pose
    }

    /// The shoulder (the first chain joint on the path to the tip, placed at `q`) in the base
    /// frame, and the arm's reach from it (m): the sum of the lengths of every joint offset
    /// beyond the shoulder, the prismatic joints' largest travel and the tracked point's offset,
    /// an upper bound of how far the tip can get from the shoulder. An arm without a movable
    /// joint on that path has its shoulder at the base.
    pub fn reach(&self, q: &[f64]) -> (Vector3<f64>, f64) {
        let movable = |k: usize| matches!(self.joints[k].motion, FrameMotion::Revolute(Source::Joint(_)) | FrameMotion::Prismatic(Source::Joint(_)));
        let first = self.tip_path.iter().position(|&k| movable(k)).unwrap_or(self.tip_path.len());
        let mut pose = Isometry3::identity();
        for &k in &self.tip_path[..first] {
            pose *= self.joint_transform(k, q);
        }
        let shoulder = match self.tip_path.get(first) {
            Some(&k) => pose * nalgebra::Point3::from(self.joints[k].origin_xyz),
            None => pose * nalgebra::Point3::origin(),
        };
        let beyond: f64 = self.tip_path.iter().skip(first).enumerate().map(|(n, &k)| if n == 0 { 0.0 } else { self.joints[k].origin_xyz.norm() } + self.joints[k].travel).sum();
        (shoulder.coords, beyond + self.tip_offset.norm())
    }

    /// The tracked tip point in the base frame (m).
    pub fn tip(&self, q: &[f64]) -> Vector3<f64> {
        (self.tip_pose(q) * nalgebra::Point3::from(self.tip_offset)).coords
    }
}
