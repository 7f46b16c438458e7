//! URDF text -> [`Chain`]: parse, check every number, validate the tree and pick the tip, check
//! the locks, then walk the tree from the root, starting a body at each chain joint and welding
//! every other link into the body (or the base) it hangs from.

use super::error::{ChainError, ChainResult};
use super::limits::{equal_limits, no_effort_limit_notice, no_position_limit_notice, no_velocity_limit_notice, urdf_position_limits};
use super::notices::{ignored_notices, mesh_notice};
use super::pose::Pose;
use super::tree::Tree;
use super::types::{Body, Chain, ChainJoint, ChainJointKind, WeldedLink};
use super::urdf::{is_movable, type_name, Ctx, TOL};
use super::weld::{add_inertial, Composite};
use nalgebra::{Matrix3, Vector3};
use rapier3d_urdf::urdf_rs;
use std::collections::{HashMap, HashSet, VecDeque};
use std::path::Path;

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
}

fn build(text: &str, file: &str, mesh_dir: Option<&Path>, tip: Option<&str>, locks: &[(String, f64)]) -> ChainResult<Chain> {
    let cx = Ctx { file };
    if !text.contains("<robot") {
        return Err(ChainError::Parse { file: file.into(), reason: "no <robot> element".into() });
    }
    let robot = urdf_rs::read_from_string(text).map_err(|e| ChainError::Parse { file: file.into(), reason: e.to_string() })?;
    check_values(&robot, &cx)?;
    let tree = Tree::new(&robot, &cx)?;
    let (tip, tip_notice) = tree.tip(tip, &cx)?;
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
    let mut notices: Vec<String> = tip_notice.iter().cloned().collect();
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
                notices.extend(limit_notices(j));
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
        tip_choice: tip_notice,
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
        let (lo, hi) = match urdf_position_limits(j) {
            Ok(range) => range.unwrap_or((f64::NEG_INFINITY, f64::INFINITY)),
            Err(range) => range,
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

/// The notices of a chain joint's `<limit>` read as no limit (`super::limits`): equal position
/// limits, an effort or a velocity of 0 or absent.
fn limit_notices(j: &urdf_rs::Joint) -> Vec<String> {
    let mut out = Vec::new();
    if equal_limits(j) {
        out.push(no_position_limit_notice(&j.name));
    }
    if j.limit.effort == 0.0 {
        out.push(no_effort_limit_notice(&j.name));
    }
    if j.limit.velocity == 0.0 {
        out.push(no_velocity_limit_notice(&j.name));
    }
    out
}

/// The actuated joint as the chain stores it (its body is filled in later).
fn chain_joint(j: &urdf_rs::Joint, origin: Pose, cx: &Ctx) -> ChainResult<ChainJoint> {
    let elem = |what: &str| format!("joint '{}' {what}", j.name);
    // No position limit (lower == upper) is an infinite range: `ChainJointKind::limits` is None.
    let limits = |unit: &str| -> ChainResult<(f64, f64)> {
        match urdf_position_limits(j) {
            Ok(range) => Ok(range.unwrap_or((f64::NEG_INFINITY, f64::INFINITY))),
            Err((lo, hi)) => Err(cx.invalid(
                elem("<limit>"),
                format!("{} joint needs lower <= upper in {unit} (got {lo} > {hi}; lower == upper is read as no limit)", type_name(&j.joint_type)),
            )),
        }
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
    if let Ok(Some((lo, hi))) = urdf_position_limits(j)
        && !(lo..=hi).contains(&0.0)
    {
        let v = 0.0f64.clamp(lo, hi);
        notices.push(format!("joint '{}' welded at {v} (0 is outside its limits [{lo}, {hi}])", j.name));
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