//! URDF -> the controlled chain: the serial chain of actuated joints from the tree's root to a
//! tip link, with every other link welded into the moving body (or the fixed base) it hangs from.
//! This is what the true arm *is* for any serial arm (issue 11, item 1); [`crate::dynamics`]
//! turns it into the rigid-body model of eq. 1, `M(q) q'' + Vm(q, q') q' + G(q) = tau`, for n
//! joints.
//!
//! The rules, from ARMS.md and the URDF specification:
//! - any tree with one root; the chain runs from the root to the tip. The default tip is the
//!   leaf reached through the most movable joints; a tie is [`ChainError::AmbiguousTip`];
//! - revolute, continuous and prismatic joints on the chain are actuated;
//! - fixed joints are merged: the child's inertia is welded into the parent as a composite
//!   rigid body (masses add, the centre of mass is the mass-weighted mean, each inertia is
//!   rotated `R I R^T` into the body's axes and then shifted by the parallel-axis theorem);
//! - movable joints off the chain or beyond the tip are welded at zero (clamped into their
//!   limits) or at a `locks` value, so a gripper becomes payload;
//! - any unit axis (normalized; default `1 0 0`) and any origin rpy (`Rz Ry Rx`);
//! - `<mimic>`, `<transmission>` and `<gazebo>` are ignored with a one-line notice naming them;
//!   mesh visuals are accepted without their files (the dynamics does not need them). Notices
//!   are returned as data ([`Chain::notices`]); the library prints nothing.
//!
//! Touches no physics engine and no controller.

mod error;
mod notices;
mod pose;
mod tree;
mod weld;

pub use error::ChainError;
pub use pose::{axis_angle, rpy_matrix, Pose};

use nalgebra::{Matrix3, Vector3};
use rapier3d_urdf::urdf_rs;
use notices::{ignored_notices, mesh_notice};
use std::collections::{HashMap, HashSet, VecDeque};
use tree::Tree;
use weld::{add_inertial, Composite};
use std::path::Path;

/// Result of the chain module.
pub type ChainResult<T> = std::result::Result<T, ChainError>;

/// Tolerance for "zero" in lengths, axis norms and masses.
const TOL: f64 = 1e-12;

/// An actuated joint's type.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ChainJointKind {
    /// Rotation within `[lower, upper]` rad.
    Revolute { lower: f64, upper: f64 },
    /// Unlimited rotation.
    Continuous,
    /// Translation along the axis within `[lower, upper]` m.
    Prismatic { lower: f64, upper: f64 },
}

impl ChainJointKind {
    /// The URDF's name of the type.
    pub fn as_str(self) -> &'static str {
        match self {
            ChainJointKind::Revolute { .. } => "revolute",
            ChainJointKind::Continuous => "continuous",
            ChainJointKind::Prismatic { .. } => "prismatic",
        }
    }

    /// Position limits (rad or m), `None` for a continuous joint.
    pub fn limits(self) -> Option<(f64, f64)> {
        match self {
            ChainJointKind::Revolute { lower, upper } | ChainJointKind::Prismatic { lower, upper } => Some((lower, upper)),
            ChainJointKind::Continuous => None,
        }
    }

    /// True for a translation.
    pub fn is_prismatic(self) -> bool {
        matches!(self, ChainJointKind::Prismatic { .. })
    }
}

/// A rigid body: one link, or a link with the links welded to it.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// The link whose frame is the body frame.
    pub link: String,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the body frame (m); zero for a massless body.
    pub com: Vector3<f64>,
    /// Inertia about the centre of mass, in body-frame axes (kg m^2).
    pub inertia: Matrix3<f64>,
}

/// One actuated joint of the chain and the body it moves.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainJoint {
    pub name: String,
    pub kind: ChainJointKind,
    /// The joint frame in the previous body's frame (the base for the first joint): the URDF
    /// origin, with the fixed joints between the two bodies folded in.
    pub origin: Pose,
    /// Unit axis in the joint frame.
    pub axis: Vector3<f64>,
    /// `<limit effort>`: N m (revolute) or N (prismatic).
    pub effort: f64,
    /// `<limit velocity>`: rad/s or m/s.
    pub velocity: f64,
    /// `<dynamics damping>`: N m s/rad or N s/m.
    pub damping: f64,
    /// `<dynamics friction>` (dry): N m or N.
    pub friction: f64,
    /// The body this joint moves; its frame is the joint's child link frame.
    pub body: Body,
}

/// A link welded to a moving body or to the base.
#[derive(Debug, Clone, PartialEq)]
pub struct WeldedLink {
    pub link: String,
    /// Index of the joint whose body holds it; `None` for the fixed base.
    pub body: Option<usize>,
    /// The link frame in that body's frame (the locked joint values applied).
    pub pose: Pose,
}

/// The controlled chain of a URDF.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// Where it came from (a path, or a label for text).
    pub source: String,
    /// The robot's name attribute.
    pub robot_name: String,
    /// The root link (the fixed base frame; gravity is (0, 0, -9.81) in it).
    pub root: String,
    /// The tip link.
    pub tip: String,
    /// The fixed base: the root with the links welded to it.
    pub base: Body,
    /// Actuated joints, root to tip.
    pub joints: Vec<ChainJoint>,
    /// Every link welded to a body or the base, in tree order.
    pub welded: Vec<WeldedLink>,
    /// Movable joints welded off the chain, with the value (rad or m) they are welded at.
    pub locked: Vec<(String, f64)>,
    /// One-line notices: what was ignored, where a default was clamped, missing mesh files.
    pub notices: Vec<String>,
}

impl Chain {
    /// Reads a URDF file. `tip`: the tip link (default: see the module note). `locks`: values
    /// (rad or m) of movable joints off the chain.
    pub fn from_file(path: impl AsRef<Path>, tip: Option<&str>, locks: &[(String, f64)]) -> ChainResult<Chain> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ChainError::Read { file: file.clone(), reason: e.to_string() })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        build(&text, &file, Some(dir), tip, locks)
    }

    /// Reads URDF text; `source` names it in errors. Relative mesh paths are not checked.
    pub fn from_urdf_str(text: &str, source: &str, tip: Option<&str>, locks: &[(String, f64)]) -> ChainResult<Chain> {
        build(text, source, None, tip, locks)
    }

    /// Number of actuated joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Actuated joint names, root to tip.
    pub fn joint_names(&self) -> Vec<&str> {
        self.joints.iter().map(|j| j.name.as_str()).collect()
    }

    /// Names of the welded links.
    pub fn welded_names(&self) -> Vec<&str> {
        self.welded.iter().map(|w| w.link.as_str()).collect()
    }

    /// Where a link is: the body that holds it (`None` for the fixed base) and the link frame in
    /// that body's frame. `None` for an unknown link.
    pub fn link_frame(&self, link: &str) -> Option<(Option<usize>, Pose)> {
        if link == self.root {
            return Some((None, Pose::IDENTITY));
        }
        if let Some(k) = self.joints.iter().position(|j| j.body.link == link) {
            return Some((Some(k), Pose::IDENTITY));
        }
        self.welded.iter().find(|w| w.link == link).map(|w| (w.body, w.pose))
    }

    /// The same chain without damping and dry friction: the rigid-body part a controller may
    /// know (`--nominal urdf`).
    pub fn without_friction(&self) -> Chain {
        let mut c = self.clone();
        for j in &mut c.joints {
            j.damping = 0.0;
            j.friction = 0.0;
        }
        c
    }

    /// Checks that `nominal` has this chain's joints: the same count, names and types, in
    /// order. Its masses, lengths and friction may differ (that is what a nominal model is for).
    pub fn check_nominal(&self, nominal: &Chain) -> ChainResult<()> {
        let mismatch = |reason: String| ChainError::NominalMismatch { nominal: nominal.source.clone(), truth: self.source.clone(), reason };
        if nominal.dof() != self.dof() {
            return Err(mismatch(format!("{} actuated joint(s), the true arm has {}", nominal.dof(), self.dof())));
        }
        for (i, (a, b)) in self.joints.iter().zip(&nominal.joints).enumerate() {
            if a.name != b.name {
                return Err(mismatch(format!("joint {} is '{}', the true arm's is '{}'", i + 1, b.name, a.name)));
            }
            if a.kind.as_str() != b.kind.as_str() {
                return Err(mismatch(format!("joint '{}' is {}, the true arm's is {}", a.name, b.kind.as_str(), a.kind.as_str())));
            }
        }
        Ok(())
    }
}

pub(super) struct Ctx<'a> {
    pub file: &'a str,
}

impl Ctx<'_> {
    pub fn invalid(&self, element: impl Into<String>, reason: impl Into<String>) -> ChainError {
        ChainError::Invalid { file: self.file.to_string(), element: element.into(), reason: reason.into() }
    }
}

pub(super) fn is_movable(t: &urdf_rs::JointType) -> bool {
    matches!(t, urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous | urdf_rs::JointType::Prismatic)
}

fn type_name(t: &urdf_rs::JointType) -> &'static str {
    use urdf_rs::JointType::*;
    match t {
        Revolute => "revolute",
        Continuous => "continuous",
        Prismatic => "prismatic",
        Fixed => "fixed",
        Floating => "floating",
        Planar => "planar",
        Spherical => "spherical",
    }
}

fn build(text: &str, file: &str, mesh_dir: Option<&Path>, tip: Option<&str>, locks: &[(String, f64)]) -> ChainResult<Chain> {
    let cx = Ctx { file };
    if !text.contains("<robot") {
        return Err(ChainError::Parse { file: file.into(), reason: "no <robot> element".into() });
    }
    let robot = urdf_rs::read_from_string(text).map_err(|e| ChainError::Parse { file: file.into(), reason: e.to_string() })?;
    check_values(&robot, &cx)?;
    let tree = Tree::new(&robot, &cx)?;
    let tip = tree.tip(tip, &cx)?;
    let tip_name = robot.links[tip].name.clone();
    let path = tree.path_to(tip);
    let on_chain: HashSet<usize> = path.iter().copied().filter(|&j| is_movable(&robot.joints[j].joint_type)).collect();
    if on_chain.is_empty() {
        return Err(ChainError::NoActuatedJoints { file: file.into(), tip: tip_name });
    }
    for &j in &path {
        let jt = &robot.joints[j];
        if !is_movable(&jt.joint_type) && jt.joint_type != urdf_rs::JointType::Fixed {
            return Err(cx.invalid(
                format!("joint '{}'", jt.name),
                format!("{} joint on the chain to tip '{tip_name}': armlab controls revolute, continuous and prismatic joints", type_name(&jt.joint_type)),
            ));
        }
    }
    let lock_value = check_locks(&robot, locks, &on_chain, &tip_name, &cx)?;

    // Walk the tree from the root, parents before children: each link either starts a new body
    // (the child of a chain joint) or is welded, with its joint at its weld value, to the body
    // (or base) its parent belongs to.
    let mut notices = Vec::new();
    let n_links = robot.links.len();
    let mut owner: Vec<(Option<usize>, Pose)> = vec![(None, Pose::IDENTITY); n_links];
    let mut bodies: Vec<Composite> = Vec::new();
    let mut base = Composite::empty();
    let mut joints: Vec<ChainJoint> = Vec::new();
    let mut welded = Vec::new();
    let mut locked = Vec::new();
    add_inertial(&robot.links[tree.root], &Pose::IDENTITY, &mut base, &cx)?;
    let mut queue = VecDeque::from([tree.root]);
    while let Some(l) = queue.pop_front() {
        let (body, pose) = owner[l];
        for &ji in &tree.children[l] {
            let j = &robot.joints[ji];
            let c = tree.child(ji);
            let origin = pose.compose(&Pose::from_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0));
            if on_chain.contains(&ji) {
                // On a path the chain joints are met root to tip, so body k is joint k's.
                let k = joints.len();
                joints.push(chain_joint(j, origin, &cx)?);
                bodies.push(Composite::empty());
                add_inertial(&robot.links[c], &Pose::IDENTITY, &mut bodies[k], &cx)?;
                owner[c] = (Some(k), Pose::IDENTITY);
            } else {
                let motion = if is_movable(&j.joint_type) {
                    let value = weld_value(j, lock_value.get(j.name.as_str()).copied(), &mut notices);
                    locked.push((j.name.clone(), value));
                    joint_motion(j, value, &cx)?
                } else {
                    if j.joint_type != urdf_rs::JointType::Fixed {
                        notices.push(format!("{} joint '{}' is off the chain: welded at its origin", type_name(&j.joint_type), j.name));
                    }
                    Pose::IDENTITY
                };
                let at = origin.compose(&motion);
                add_inertial(&robot.links[c], &at, body.map_or(&mut base, |k| &mut bodies[k]), &cx)?;
                welded.push(WeldedLink { link: j.child.link.clone(), body, pose: at });
                owner[c] = (body, at);
            }
            queue.push_back(c);
        }
    }
    for (k, j) in joints.iter_mut().enumerate() {
        j.body = bodies[k].body(&j.body.link);
        if j.body.mass <= TOL {
            return Err(ChainError::MovingLinkWithoutInertia { file: file.into(), link: j.body.link.clone(), joint: j.name.clone(), mass: j.body.mass });
        }
    }
    notices.extend(ignored_notices(text, &robot));
    notices.extend(mesh_notice(&robot, mesh_dir));
    Ok(Chain {
        source: file.into(),
        robot_name: robot.name.clone(),
        root: robot.links[tree.root].name.clone(),
        tip: tip_name,
        base: base.body(&robot.links[tree.root].name),
        joints,
        welded,
        locked,
        notices,
    })
}

/// Validates `locks` (known, movable, off the chain, within limits, once each).
fn check_locks<'a>(robot: &urdf_rs::Robot, locks: &'a [(String, f64)], on_chain: &HashSet<usize>, tip: &str, cx: &Ctx) -> ChainResult<HashMap<&'a str, f64>> {
    let file = cx.file;
    let mut out = HashMap::new();
    for (name, value) in locks {
        let Some(ji) = robot.joints.iter().position(|j| &j.name == name) else {
            return Err(ChainError::UnknownLockJoint { file: file.into(), joint: name.clone() });
        };
        let j = &robot.joints[ji];
        if !is_movable(&j.joint_type) {
            return Err(ChainError::LockNotMovable { file: file.into(), joint: name.clone(), kind: type_name(&j.joint_type).into() });
        }
        if on_chain.contains(&ji) {
            return Err(ChainError::LockOnChain { file: file.into(), joint: name.clone(), tip: tip.into() });
        }
        let (lo, hi) = match j.joint_type {
            urdf_rs::JointType::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
            _ => (j.limit.lower, j.limit.upper),
        };
        if !(value.is_finite() && *value >= lo && *value <= hi) {
            return Err(ChainError::LockOutsideLimits { file: file.into(), joint: name.clone(), value: *value, lower: lo, upper: hi });
        }
        if out.insert(name.as_str(), *value).is_some() {
            return Err(ChainError::DuplicateLock { file: file.into(), joint: name.clone() });
        }
    }
    Ok(out)
}

/// The actuated joint as the chain stores it (its body is filled in later).
fn chain_joint(j: &urdf_rs::Joint, origin: Pose, cx: &Ctx) -> ChainResult<ChainJoint> {
    let elem = |what: &str| format!("joint '{}' {what}", j.name);
    let limits = |unit: &str| -> ChainResult<(f64, f64)> {
        let (lo, hi) = (j.limit.lower, j.limit.upper);
        if lo >= hi {
            return Err(cx.invalid(elem("<limit>"), format!("{} joint needs lower < upper in {unit} (got {lo} >= {hi})", type_name(&j.joint_type))));
        }
        Ok((lo, hi))
    };
    let kind = match j.joint_type {
        urdf_rs::JointType::Revolute => {
            let (lower, upper) = limits("rad")?;
            ChainJointKind::Revolute { lower, upper }
        }
        urdf_rs::JointType::Prismatic => {
            let (lower, upper) = limits("m")?;
            ChainJointKind::Prismatic { lower, upper }
        }
        _ => ChainJointKind::Continuous,
    };
    let (damping, friction) = j.dynamics.as_ref().map(|d| (d.damping, d.friction)).unwrap_or((0.0, 0.0));
    if damping < 0.0 || friction < 0.0 {
        return Err(cx.invalid(elem("<dynamics>"), format!("damping and friction must be >= 0 (got damping {damping}, friction {friction})")));
    }
    if j.limit.effort < 0.0 || j.limit.velocity < 0.0 {
        return Err(cx.invalid(elem("<limit>"), format!("effort and velocity must be >= 0 (got effort {}, velocity {})", j.limit.effort, j.limit.velocity)));
    }
    Ok(ChainJoint {
        name: j.name.clone(),
        kind,
        origin,
        axis: unit_axis(j, cx)?,
        effort: j.limit.effort,
        velocity: j.limit.velocity,
        damping,
        friction,
        body: Body { link: j.child.link.clone(), mass: 0.0, com: Vector3::zeros(), inertia: Matrix3::zeros() },
    })
}

fn unit_axis(j: &urdf_rs::Joint, cx: &Ctx) -> ChainResult<Vector3<f64>> {
    let a = Vector3::from(j.axis.xyz.0);
    let n = a.norm();
    if n < TOL {
        return Err(cx.invalid(format!("joint '{}' <axis>", j.name), "zero-length axis"));
    }
    Ok(a / n)
}

/// The value a movable joint off the chain is welded at: its lock, or zero clamped into its
/// limits (with a notice when clamped).
fn weld_value(j: &urdf_rs::Joint, lock: Option<f64>, notices: &mut Vec<String>) -> f64 {
    if let Some(v) = lock {
        return v;
    }
    let limited = !matches!(j.joint_type, urdf_rs::JointType::Continuous) && j.limit.lower < j.limit.upper;
    if limited && !(j.limit.lower..=j.limit.upper).contains(&0.0) {
        let v = 0.0f64.clamp(j.limit.lower, j.limit.upper);
        notices.push(format!("joint '{}' welded at {v} (0 is outside its limits [{}, {}])", j.name, j.limit.lower, j.limit.upper));
        return v;
    }
    0.0
}

/// The motion of a movable joint at `value` (rad or m), in its joint frame.
fn joint_motion(j: &urdf_rs::Joint, value: f64, cx: &Ctx) -> ChainResult<Pose> {
    let axis = unit_axis(j, cx)?;
    Ok(match j.joint_type {
        urdf_rs::JointType::Prismatic => Pose::translation(&axis, value),
        _ => Pose::rotation(&axis, value),
    })
}

/// Every number in the URDF is finite (inertials, joints, and visual and collision geometry).
fn check_values(robot: &urdf_rs::Robot, cx: &Ctx) -> ChainResult<()> {
    let bad = |elem: String, what: &str, v: &[f64]| -> ChainResult<()> {
        match v.iter().find(|x| !x.is_finite()) {
            Some(x) => Err(cx.invalid(elem, format!("{what} contains a non-finite number ({x})"))),
            None => Ok(()),
        }
    };
    for l in &robot.links {
        let i = &l.inertial;
        let e = || format!("link '{}' <inertial>", l.name);
        bad(e(), "origin", &[i.origin.xyz.0, i.origin.rpy.0].concat())?;
        bad(e(), "mass", &[i.mass.value])?;
        let t = &i.inertia;
        bad(e(), "inertia", &[t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz])?;
        // The geometry too: the log draws the visuals, and the paper's family takes link 2's
        // reach from them.
        for v in &l.visual {
            let e = format!("link '{}' <visual>", l.name);
            bad(e.clone(), "origin", &[v.origin.xyz.0, v.origin.rpy.0].concat())?;
            bad(e, "geometry", &geometry_numbers(&v.geometry))?;
        }
        for c in &l.collision {
            let e = format!("link '{}' <collision>", l.name);
            bad(e.clone(), "origin", &[c.origin.xyz.0, c.origin.rpy.0].concat())?;
            bad(e, "geometry", &geometry_numbers(&c.geometry))?;
        }
    }
    for j in &robot.joints {
        let e = format!("joint '{}'", j.name);
        bad(e.clone(), "<origin>", &[j.origin.xyz.0, j.origin.rpy.0].concat())?;
        bad(e.clone(), "<axis>", &j.axis.xyz.0)?;
        bad(e.clone(), "<limit>", &[j.limit.lower, j.limit.upper, j.limit.effort, j.limit.velocity])?;
        if let Some(d) = &j.dynamics {
            bad(e, "<dynamics>", &[d.damping, d.friction])?;
        }
    }
    Ok(())
}

/// The numbers of a geometry element (a mesh's scale, if it has one).
fn geometry_numbers(g: &urdf_rs::Geometry) -> Vec<f64> {
    use urdf_rs::Geometry::*;
    match g {
        Box { size } => size.0.to_vec(),
        Cylinder { radius, length } | Capsule { radius, length } => vec![*radius, *length],
        Sphere { radius } => vec![*radius],
        Mesh { scale, .. } => scale.as_ref().map(|s| s.0.to_vec()).unwrap_or_default(),
    }
}
