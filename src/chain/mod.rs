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
mod pose;

pub use error::ChainError;
pub use pose::{axis_angle, rpy_matrix, Pose};

use nalgebra::{Matrix3, Vector3};
use rapier3d_urdf::urdf_rs;
use std::collections::{HashMap, HashSet};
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
        let text = std::fs::read_to_string(path).map_err(|e| ChainError::Parse { file: file.clone(), reason: format!("cannot read: {e}") })?;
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

/// Accumulates rigid bodies in one frame: mass, first moment `sum m c` and inertia about the
/// frame origin.
#[derive(Debug, Clone, Copy)]
struct Composite {
    mass: f64,
    first_moment: Vector3<f64>,
    inertia_origin: Matrix3<f64>,
}

impl Composite {
    fn empty() -> Self {
        Composite { mass: 0.0, first_moment: Vector3::zeros(), inertia_origin: Matrix3::zeros() }
    }

    /// Adds a body of mass `m` whose centre of mass is at `c` and whose inertia about it is
    /// `ic`, both already expressed in this frame.
    fn add(&mut self, m: f64, c: Vector3<f64>, ic: Matrix3<f64>) {
        self.mass += m;
        self.first_moment += c * m;
        self.inertia_origin += ic + parallel_axis(m, &c);
    }

    fn body(&self, link: &str) -> Body {
        let (com, inertia) = if self.mass > TOL {
            let com = self.first_moment / self.mass;
            (com, self.inertia_origin - parallel_axis(self.mass, &com))
        } else {
            (Vector3::zeros(), self.inertia_origin)
        };
        Body { link: link.to_string(), mass: self.mass, com, inertia: (inertia + inertia.transpose()) * 0.5 }
    }
}

/// `m (|d|^2 I - d d^T)`: the inertia a point mass `m` at `d` adds about the origin.
fn parallel_axis(m: f64, d: &Vector3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * m
}

struct Ctx<'a> {
    file: &'a str,
}

impl Ctx<'_> {
    fn invalid(&self, element: impl Into<String>, reason: impl Into<String>) -> ChainError {
        ChainError::Invalid { file: self.file.to_string(), element: element.into(), reason: reason.into() }
    }
}

fn is_movable(t: &urdf_rs::JointType) -> bool {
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

    // Names and references.
    let mut link_index = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if l.name.is_empty() {
            return Err(cx.invalid("link", "empty name"));
        }
        if link_index.insert(l.name.as_str(), i).is_some() {
            return Err(cx.invalid(format!("link '{}'", l.name), "duplicate link name"));
        }
    }
    let mut joint_names = HashSet::new();
    for j in &robot.joints {
        if !joint_names.insert(j.name.as_str()) {
            return Err(cx.invalid(format!("joint '{}'", j.name), "duplicate joint name"));
        }
        for l in [&j.parent.link, &j.child.link] {
            if !link_index.contains_key(l.as_str()) {
                return Err(cx.invalid(format!("joint '{}'", j.name), format!("refers to unknown link '{l}'")));
            }
        }
        if j.parent.link == j.child.link {
            return Err(ChainError::Loop { file: file.into(), links: vec![j.parent.link.clone(), j.child.link.clone()] });
        }
    }
    if robot.links.is_empty() {
        return Err(cx.invalid("robot", "no links"));
    }

    // Tree structure: one parent joint per link, no cycle, one root.
    let n_links = robot.links.len();
    let mut parent_joint: Vec<Option<usize>> = vec![None; n_links];
    for (ji, j) in robot.joints.iter().enumerate() {
        let c = link_index[j.child.link.as_str()];
        if let Some(other) = parent_joint[c] {
            let mut joints = vec![robot.joints[other].name.clone(), j.name.clone()];
            joints.extend(robot.joints.iter().skip(ji + 1).filter(|k| k.child.link == j.child.link).map(|k| k.name.clone()));
            return Err(ChainError::MultipleParents { file: file.into(), link: j.child.link.clone(), joints });
        }
        parent_joint[c] = Some(ji);
    }
    let parent_link = |l: usize| parent_joint[l].map(|j| link_index[robot.joints[j].parent.link.as_str()]);
    for start in 0..n_links {
        let mut seen = vec![start];
        let mut at = start;
        while let Some(p) = parent_link(at) {
            if let Some(pos) = seen.iter().position(|&s| s == p) {
                let mut links: Vec<String> = seen[pos..].iter().rev().map(|&i| robot.links[i].name.clone()).collect();
                links.push(robot.links[p].name.clone());
                return Err(ChainError::Loop { file: file.into(), links });
            }
            seen.push(p);
            at = p;
        }
    }
    let roots: Vec<usize> = (0..n_links).filter(|&l| parent_joint[l].is_none()).collect();
    if roots.len() != 1 {
        return Err(ChainError::Roots { file: file.into(), roots: roots.iter().map(|&l| robot.links[l].name.clone()).collect() });
    }
    let root = roots[0];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n_links];
    for (ji, j) in robot.joints.iter().enumerate() {
        children[link_index[j.parent.link.as_str()]].push(ji);
    }

    // The path from the root to a link, as joint indices root-first.
    let path_to = |l: usize| {
        let mut path = Vec::new();
        let mut at = l;
        while let Some(j) = parent_joint[at] {
            path.push(j);
            at = link_index[robot.joints[j].parent.link.as_str()];
        }
        path.reverse();
        path
    };
    let movable_on = |path: &[usize]| path.iter().filter(|&&j| is_movable(&robot.joints[j].joint_type)).count();

    // The tip.
    let leaves: Vec<usize> = (0..n_links).filter(|&l| children[l].is_empty()).collect();
    let tip = match tip {
        Some(name) => *link_index.get(name).ok_or_else(|| ChainError::UnknownTip {
            file: file.into(),
            tip: name.into(),
            leaves: leaves.iter().map(|&l| robot.links[l].name.clone()).collect(),
        })?,
        None => {
            let counts: Vec<usize> = leaves.iter().map(|&l| movable_on(&path_to(l))).collect();
            let best = counts.iter().copied().max().unwrap_or(0);
            let candidates: Vec<usize> = leaves.iter().zip(&counts).filter(|(_, c)| **c == best).map(|(l, _)| *l).collect();
            if candidates.len() > 1 {
                return Err(ChainError::AmbiguousTip {
                    file: file.into(),
                    joints: best,
                    candidates: candidates.iter().map(|&l| robot.links[l].name.clone()).collect(),
                });
            }
            candidates.first().copied().unwrap_or(root)
        }
    };
    let tip_name = robot.links[tip].name.clone();
    let path = path_to(tip);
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

    // Locks.
    let mut lock_value: HashMap<&str, f64> = HashMap::new();
    for (name, value) in locks {
        let Some(ji) = robot.joints.iter().position(|j| &j.name == name) else {
            return Err(ChainError::UnknownLockJoint { file: file.into(), joint: name.clone() });
        };
        let j = &robot.joints[ji];
        if !is_movable(&j.joint_type) {
            return Err(ChainError::LockNotMovable { file: file.into(), joint: name.clone(), kind: type_name(&j.joint_type).into() });
        }
        if on_chain.contains(&ji) {
            return Err(ChainError::LockOnChain { file: file.into(), joint: name.clone(), tip: tip_name.clone() });
        }
        let (lo, hi) = match j.joint_type {
            urdf_rs::JointType::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
            _ => (j.limit.lower, j.limit.upper),
        };
        if !(value.is_finite() && *value >= lo && *value <= hi) {
            return Err(ChainError::LockOutsideLimits { file: file.into(), joint: name.clone(), value: *value, lower: lo, upper: hi });
        }
        if lock_value.insert(name.as_str(), *value).is_some() {
            return Err(ChainError::DuplicateLock { file: file.into(), joint: name.clone() });
        }
    }

    // Walk the tree from the root, parents before children: each link either starts a new body
    // (the child of a chain joint) or is welded to its parent's body.
    let mut notices = Vec::new();
    let mut owner: Vec<Option<(Option<usize>, Pose)>> = vec![None; n_links];
    owner[root] = Some((None, Pose::IDENTITY));
    let mut bodies: Vec<Composite> = Vec::new();
    let mut base = Composite::empty();
    let mut joints: Vec<ChainJoint> = Vec::new();
    let mut welded = Vec::new();
    let mut locked = Vec::new();
    let mut queue = std::collections::VecDeque::from([root]);
    add_inertial(&robot.links[root], &Pose::IDENTITY, &mut base, &cx)?;
    while let Some(l) = queue.pop_front() {
        let Some((body, pose)) = owner[l] else { continue };
        for &ji in &children[l] {
            let j = &robot.joints[ji];
            let c = link_index[j.child.link.as_str()];
            let origin = pose.compose(&Pose::from_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0));
            if on_chain.contains(&ji) {
                let k = joints.len();
                joints.push(chain_joint(j, origin, &cx)?);
                bodies.push(Composite::empty());
                add_inertial(&robot.links[c], &Pose::IDENTITY, &mut bodies[k], &cx)?;
                owner[c] = Some((Some(k), Pose::IDENTITY));
            } else {
                let motion = if is_movable(&j.joint_type) {
                    let value = weld_value(j, lock_value.get(j.name.as_str()).copied(), &mut notices);
                    locked.push((j.name.clone(), value));
                    joint_motion(j, value, &cx)?
                } else {
                    if !matches!(j.joint_type, urdf_rs::JointType::Fixed) {
                        notices.push(format!("{} joint '{}' is off the chain: welded at its origin", type_name(&j.joint_type), j.name));
                    }
                    Pose::IDENTITY
                };
                let at = origin.compose(&motion);
                match body {
                    Some(k) => add_inertial(&robot.links[c], &at, &mut bodies[k], &cx)?,
                    None => add_inertial(&robot.links[c], &at, &mut base, &cx)?,
                }
                welded.push(WeldedLink { link: j.child.link.clone(), body, pose: at });
                owner[c] = Some((body, at));
            }
            queue.push_back(c);
        }
    }
    // Joints were pushed in breadth-first order; a serial chain is visited root to tip.
    for (k, j) in joints.iter_mut().enumerate() {
        j.body = bodies[k].body(&j.body.link);
        if j.body.mass <= TOL {
            return Err(ChainError::MovingLinkWithoutInertia { file: file.into(), link: j.body.link.clone(), joint: j.name.clone(), mass: j.body.mass });
        }
    }

    notices.extend(ignored_notices(text, &robot));
    if let Some(n) = mesh_notice(&robot, mesh_dir) {
        notices.push(n);
    }
    Ok(Chain {
        source: file.into(),
        robot_name: robot.name.clone(),
        root: robot.links[root].name.clone(),
        tip: tip_name,
        base: base.body(&robot.links[root].name),
        joints,
        welded,
        locked,
        notices,
    })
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

/// Welds a link's `<inertial>` into `acc`, the link frame being at `at` in `acc`'s frame.
fn add_inertial(link: &urdf_rs::Link, at: &Pose, acc: &mut Composite, cx: &Ctx) -> ChainResult<()> {
    let i = &link.inertial;
    let m = i.mass.value;
    let elem = || format!("link '{}' <inertial>", link.name);
    if m < 0.0 {
        return Err(cx.invalid(elem(), format!("negative mass ({m} kg)")));
    }
    let t = &i.inertia;
    let local = Matrix3::new(t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz);
    let eig = local.symmetric_eigenvalues();
    let scale = local.abs().max().max(1.0);
    if eig.iter().any(|&e| e < -1e-12 * scale) {
        return Err(cx.invalid(
            elem(),
            format!("inertia is not positive semi-definite (ixx {} ixy {} ixz {} iyy {} iyz {} izz {})", t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz),
        ));
    }
    if m == 0.0 && local.abs().max() == 0.0 {
        return Ok(());
    }
    let frame = at.compose(&Pose::from_xyz_rpy(i.origin.xyz.0, i.origin.rpy.0));
    acc.add(m, frame.pos, frame.rot * local * frame.rot.transpose());
    Ok(())
}

/// Every number in the URDF is finite.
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

/// Notices for what the URDF states and armlab ignores: `<mimic>`, `<transmission>`, `<gazebo>`.
fn ignored_notices(text: &str, robot: &urdf_rs::Robot) -> Vec<String> {
    let mut out = Vec::new();
    let mimic: Vec<String> = robot
        .joints
        .iter()
        .filter_map(|j| j.mimic.as_ref().map(|m| format!("{} (follows {})", j.name, m.joint)))
        .collect();
    if !mimic.is_empty() {
        out.push(format!("ignored <mimic> on joint(s) {}: each is treated as an independent joint", mimic.join(", ")));
    }
    let text = strip_comments(text);
    for tag in ["transmission", "gazebo"] {
        let names = top_level_blocks(&text, tag);
        if !names.is_empty() {
            out.push(format!("ignored {} <{tag}> block(s): {}", names.len(), names.join(", ")));
        }
    }
    out
}

/// The text without `<!-- ... -->` comments.
fn strip_comments(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(start) = rest.find("<!--") {
        out.push_str(&rest[..start]);
        rest = match rest[start..].find("-->") {
            Some(end) => &rest[start + end + 3..],
            None => "",
        };
    }
    out.push_str(rest);
    out
}

/// Each opening `<tag ...>` element, named by its `name` or `reference` attribute (or
/// "unnamed").
fn top_level_blocks(text: &str, tag: &str) -> Vec<String> {
    let open = format!("<{tag}");
    let mut names = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find(&open) {
        let after = &rest[i + open.len()..];
        let boundary = after.chars().next().is_some_and(|c| c.is_whitespace() || c == '>' || c == '/');
        if boundary {
            let head = &after[..after.find('>').unwrap_or(after.len())];
            let name = ["name", "reference"].iter().find_map(|a| attribute(head, a)).unwrap_or_else(|| "unnamed".into());
            names.push(name);
        }
        rest = after;
    }
    names
}

fn attribute(head: &str, name: &str) -> Option<String> {
    for quote in ['"', '\''] {
        let key = format!("{name}={quote}");
        if let Some(i) = head.find(&key) {
            let v = &head[i + key.len()..];
            return v.find(quote).map(|e| v[..e].to_string());
        }
    }
    None
}

/// One notice listing the mesh files of visuals and collisions that are not found: accepted,
/// since the dynamics does not need them. `package://` URIs are not resolved here.
fn mesh_notice(robot: &urdf_rs::Robot, dir: Option<&Path>) -> Option<String> {
    let mut missing = Vec::new();
    for l in &robot.links {
        let geoms = l.visual.iter().map(|v| &v.geometry).chain(l.collision.iter().map(|c| &c.geometry));
        for g in geoms {
            if let urdf_rs::Geometry::Mesh { filename, .. } = g {
                let found = !filename.starts_with("package://")
                    && dir.is_some_and(|d| d.join(filename.strip_prefix("file://").unwrap_or(filename)).is_file());
                if !found && !missing.contains(filename) {
                    missing.push(filename.clone());
                }
            }
        }
    }
    (!missing.is_empty()).then(|| {
        format!("{} mesh file(s) not loaded (not needed for the dynamics; package:// is not resolved): {}", missing.len(), missing.join(", "))
    })
}
