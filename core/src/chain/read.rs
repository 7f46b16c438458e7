//! URDF text -> [`Chain`]: parse, check every number, validate the tree and choose the chain
//! (`select`: root and tip), check the locks, then walk the tree from the URDF's root, starting
//! a body at each chain joint and welding every other link into the body (or the fixed base) it
//! hangs from; each welded movable joint is recorded with its value and why
//! ([`WeldReason`]). A link welded to the fixed base cannot affect the dynamics: an inertial
//! no body could have is a warning there, never a refusal.

use super::error::{ChainError, ChainResult};
use super::limits::{equal_limits, no_effort_limit_notice, no_position_limit_notice, no_velocity_limit_notice, urdf_position_limits};
use super::notices::{ignored_notices, mesh_notice, mimic_notice};
use super::pose::Pose;
use super::tree::Tree;
use super::types::{Body, Chain, ChainJoint, ChainJointKind, LockedJoint, WeldReason, WeldedLink};
use super::urdf::{is_movable, type_name, Ctx, TOL};
use super::weld::{add_inertial, weld_value, Composite};
use nalgebra::{Matrix3, Vector3};
use rapier3d_urdf::urdf_rs;
use std::collections::{HashMap, HashSet, VecDeque};
use std::path::Path;

impl Chain {
    /// Reads a URDF file. `tip`: the tip link (default: see the module note). `locks`: values
    /// (rad or m) of movable joints off the chain.
    pub fn from_file(path: impl AsRef<Path>, tip: Option<&str>, locks: &[(String, f64)]) -> ChainResult<Chain> {
        Chain::from_file_rooted(path, None, tip, locks)
    }

    /// [`Chain::from_file`] with the chain starting at link `root` (`--root`; the URDF's root
    /// when `None`): the movable joints above it are welded like the locks'.
    pub fn from_file_rooted(path: impl AsRef<Path>, root: Option<&str>, tip: Option<&str>, locks: &[(String, f64)]) -> ChainResult<Chain> {
        build_file(path.as_ref(), Select { root, tip, locks, lenient: false })
    }

    /// The chain of another description of `truth`'s arm (a nominal model, `--nominal PATH`,
    /// e.g. the arm without its payload or its hand), started at `truth`'s root and ended at
    /// its tip where the file has those links, else at the file's own default. Of `locks`, only
    /// the joints the file has are applied: a lock of a joint it lacks welds a body it does not
    /// describe (so a run's resolved scenario, which records the locks armlab chose for the
    /// true arm, reruns with such a model). Whether the joints are the true chain's is
    /// [`Chain::check_nominal`]'s to say.
    pub fn nominal_of(path: impl AsRef<Path>, truth: &Chain, locks: &[(String, f64)]) -> ChainResult<Chain> {
        build_file(path.as_ref(), Select { root: Some(&truth.chain_root), tip: Some(&truth.tip), locks, lenient: true })
    }

    /// Reads URDF text; `source` names it in errors. Relative mesh paths are not checked.
    pub fn from_urdf_str(text: &str, source: &str, tip: Option<&str>, locks: &[(String, f64)]) -> ChainResult<Chain> {
        Chain::from_urdf_str_rooted(text, source, None, tip, locks)
    }

    /// [`Chain::from_urdf_str`] with the chain starting at link `root`.
    pub fn from_urdf_str_rooted(text: &str, source: &str, root: Option<&str>, tip: Option<&str>, locks: &[(String, f64)]) -> ChainResult<Chain> {
        build(text, source, None, Select { root, tip, locks, lenient: false })
    }
}

/// What the caller chose: the chain's root and tip links, and the locks. `lenient`: a root or
/// tip link the file lacks is the file's default, and a lock of a joint it lacks is dropped.
struct Select<'a> {
    root: Option<&'a str>,
    tip: Option<&'a str>,
    locks: &'a [(String, f64)],
    lenient: bool,
}

/// [`build`] from the file at `path` (its meshes looked up beside it).
fn build_file(path: &Path, select: Select) -> ChainResult<Chain> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| ChainError::Read { file: file.clone(), reason: e.to_string() })?;
    build(&text, &file, Some(path.parent().unwrap_or(Path::new("."))), select)
}

fn build(text: &str, file: &str, mesh_dir: Option<&Path>, select: Select) -> ChainResult<Chain> {
    let cx = Ctx { file };
    if !text.contains("<robot") {
        return Err(ChainError::Parse { file: file.into(), reason: "no <robot> element".into() });
    }
    let (robot, read_notices) = super::parse::read_urdf(text).map_err(|reason| ChainError::Parse { file: file.into(), reason })?;
    check_values(&robot, &cx)?;
    let tree = Tree::new(&robot, &cx)?;
    let kept: Vec<(String, f64)>;
    let (root, tip, locks) = if select.lenient {
        let has_link = |l: &str| robot.links.iter().any(|k| k.name == l);
        kept = select.locks.iter().filter(|(j, _)| robot.joints.iter().any(|k| k.name == *j)).cloned().collect();
        (select.root.filter(|l| has_link(l)), select.tip.filter(|l| has_link(l)), kept.as_slice())
    } else {
        (select.root, select.tip, select.locks)
    };
    let sel = tree.select(root, tip, &cx)?;
    let tip_name = robot.links[sel.tip].name.clone();
    let above: HashSet<usize> = tree.path_to(sel.root).into_iter().collect();
    let on_chain: HashSet<usize> = tree.movable_between(sel.root, sel.tip).into_iter().collect();
    if on_chain.is_empty() {
        return Err(ChainError::NoActuatedJoints { file: file.into(), tip: tip_name });
    }
    for &j in tree.path_to(sel.tip).iter().filter(|j| !above.contains(j)) {
        let jt = &robot.joints[j];
        if !is_movable(&jt.joint_type) && jt.joint_type != urdf_rs::JointType::Fixed {
            return Err(cx.invalid(
                format!("joint '{}'", jt.name),
                format!("{} joint on the chain to tip '{tip_name}': armlab controls revolute, continuous and prismatic joints", type_name(&jt.joint_type)),
            ));
        }
    }
    let lock_value = check_locks(&robot, locks, &on_chain, &tip_name, &cx)?;
    let gripper: HashSet<usize> = sel.gripper.iter().flat_map(|g| g.joints.iter().copied()).collect();
    let reason = |ji: usize| {
        if lock_value.contains_key(robot.joints[ji].name.as_str()) {
            WeldReason::Lock
        } else if gripper.contains(&ji) {
            WeldReason::GripperBranch
        } else if above.contains(&ji) {
            WeldReason::AboveRoot
        } else if tree.is_below(tree.parent(ji), sel.tip) {
            WeldReason::BeyondTip
        } else {
            WeldReason::OffChain
        }
    };

    // Walk the tree from the root, parents before children: each link either starts a new body
    // (the child of a chain joint) or is welded, with its joint at its weld value, to the body
    // (or base) its parent belongs to.
    let mut notices: Vec<String> = Vec::new();
    let mut warnings: Vec<String> = Vec::new();
    let n_links = robot.links.len();
    let mut owner: Vec<(Option<usize>, Pose)> = vec![(None, Pose::IDENTITY); n_links];
    let mut bodies: Vec<Composite> = Vec::new();
    let mut base = Composite::empty();
    let mut joints: Vec<ChainJoint> = Vec::new();
    let mut welded = Vec::new();
    let mut locked = Vec::new();
    add_to_base(&robot.links[tree.root], &Pose::IDENTITY, &mut base, &mut warnings, &cx)?;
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
                    locked.push(LockedJoint { joint: j.name.clone(), value, reason: reason(ji) });
                    joint_motion(j, value, &cx)?
                } else {
                    if j.joint_type != urdf_rs::JointType::Fixed {
                        notices.push(format!("{} joint '{}' is off the chain: welded at its origin", type_name(&j.joint_type), j.name));
                    }
                    Pose::IDENTITY
                };
                let at = origin.compose(&motion);
                match body {
                    Some(k) => add_inertial(&robot.links[c], &at, &mut bodies[k], &cx).map_err(|e| on_moving_body(e, &tree, c, &joints[k].name, sel.tip))?,
                    None => add_to_base(&robot.links[c], &at, &mut base, &mut warnings, &cx)?,
                }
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
    let tip_choice = match &sel.gripper {
        Some(g) => Some(gripper_notice(&robot.links[g.hand].name, g.named.as_ref(), &tip_name, joints.len(), &locked)),
        None => sel.tip_notice,
    };
    let chain_root = robot.links[sel.root].name.clone();
    let above_root: Vec<&LockedJoint> = locked.iter().filter(|l| robot.joints.iter().position(|j| j.name == l.joint).is_some_and(|ji| above.contains(&ji))).collect();
    let mut front: Vec<String> = root_notice(&chain_root, &robot.links[tree.root].name, &above_root).into_iter().collect();
    front.extend(tip_choice.iter().cloned());
    notices.splice(0..0, front);
    let chain_names: Vec<&str> = joints.iter().map(|j| j.name.as_str()).collect();
    notices.extend(mimic_notice(&robot, &chain_names, &locked));
    notices.extend(read_notices);
    notices.extend(ignored_notices(text));
    notices.extend(mesh_notice(&robot, mesh_dir));
    Ok(Chain {
        source: file.into(),
        robot_name: robot.name.clone(),
        root: robot.links[tree.root].name.clone(),
        chain_root,
        tip: tip_name,
        base: base.body(&robot.links[tree.root].name),
        joints,
        welded,
        locked,
        notices,
        tip_choice,
        warnings,
    })
}

/// Welds a link into the fixed base. An inertial no body could have (a negative mass, a tensor
/// that is not positive semi-definite or breaks the triangle inequality) cannot affect the
/// dynamics there: it is left out, with a warning naming the link, never refused.
fn add_to_base(link: &urdf_rs::Link, at: &Pose, base: &mut Composite, warnings: &mut Vec<String>, cx: &Ctx) -> ChainResult<()> {
    if let Err(e) = add_inertial(link, at, base, cx) {
        warnings.push(format!("{e}: accepted, since link '{}' is welded to the fixed base, where it cannot affect the dynamics (its inertial is left out of the base)", link.name));
    }
    Ok(())
}

/// An inertial no body could have, on link `c` welded to the moving body of chain joint
/// `joint`: the error says that the link moves with the chain, where its inertial changes the
/// dynamics, and, when it is on a branch with movable joints of its own that leaves the chain
/// with movable joints still between it and the tip (another arm on a humanoid's torso), that
/// starting the chain there (`--root`)
/// makes it part of the fixed base, where it is accepted with a warning (issue 32, item 3).
fn on_moving_body(e: ChainError, tree: &Tree, c: usize, joint: &str, tip: usize) -> ChainError {
    let ChainError::Invalid { file, element, reason } = e else { return e };
    let tip_path = tree.path_to(tip);
    let Some(off) = tree.path_to(c).into_iter().find(|j| !tip_path.contains(j)) else {
        return ChainError::Invalid { file, element, reason };
    };
    let at = tree.parent(off);
    let left = tree.movable_between(at, tip).len();
    let link = tree.name(c);
    // A branch with joints of its own (another arm) is one a user may leave off the chain's
    // root; a fixed attachment (a camera on a link) is not: no --root for it, which would cut
    // the chain's own joints off.
    let limb = (0..tree.robot.joints.len()).any(|j| tree.movable(j) && tree.is_below(tree.child(j), tree.child(off)));
    let how = if left > 0 && limb {
        format!(
            "; link '{link}' is off the chain, welded to the moving body of joint '{joint}', where its inertial changes the dynamics, so it is refused; --root {} starts the chain where its branch leaves (keeping the {left} movable joint(s) from there to tip '{}'), which makes the link part of the fixed base, where it is accepted with a warning",
            tree.name(at),
            tree.name(tip)
        )
    } else {
        format!("; link '{link}' is welded to the moving body of joint '{joint}', where its inertial changes the dynamics, so it is refused")
    };
    ChainError::Invalid { file, element, reason: reason + &how }
}

/// The notice of a chain started below the URDF's root (`None` when it is not).
fn root_notice(chain_root: &str, urdf_root: &str, above_root: &[&LockedJoint]) -> Option<String> {
    if chain_root == urdf_root {
        return None;
    }
    let above: Vec<String> = above_root.iter().map(|l| format!("'{}' at {} ({})", l.joint, l.value, l.reason)).collect();
    let welded = if above.is_empty() { "no movable joint".to_string() } else { format!("joint(s) {}", above.join(", ")) };
    Some(format!("chain starts at root '{chain_root}': {welded} between the URDF's root '{urdf_root}' and it welded to the fixed base (--lock NAME=VALUE for another value)"))
}

/// The notice of a default chain that stops before a gripper (`named`: the name and gripper
/// word that made a lone branch a jaw).
fn gripper_notice(hand: &str, named: Option<&(String, &str)>, tip: &str, dof: usize, locked: &[LockedJoint]) -> String {
    let branch: Vec<String> = locked.iter().filter(|l| l.reason == WeldReason::GripperBranch).map(|l| format!("'{}' at {}", l.joint, l.value)).collect();
    let max = super::select::GRIPPER_MAX;
    let why = match named {
        None => format!("the branches below '{hand}' reach at most {max} movable joint(s) each"),
        Some((name, word)) => format!(
            "the one branch below '{hand}' is a single movable joint, no tool frame lies beyond it, and '{name}' is named as a gripper part ('{word}')"
        ),
    };
    format!(
        "default chain: the trunk of {dof} joint(s) to tip '{tip}'; {why}, read as a gripper, not arm joints: joint(s) {} locked (gripper branch; 0, or the nearer limit when 0 is outside the limits); --tip LINK into a branch to control it, --lock NAME=VALUE for another value",
        branch.join(", ")
    )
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