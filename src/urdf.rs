//! URDF text or file -> [`ArmDescription`]: what the true arm *is* (links, inertials, joint
//! origins and axes, friction, effort limits), validated before anything is simulated.
//!
//! armlab simulates the paper's kind of robot (eq. 1): a planar serial chain of exactly two
//! revolute or continuous joints hanging from a fixed base, moving in the vertical x-z plane.
//! Anything else is refused with an [`Error::UrdfInvalid`] that names the file, the element and
//! what is wrong. Conventions (REP-103, CONTROL.md section 1): z up, links extend along +x of their
//! frame, joint axis `0 -1 0` so that positive q lifts the arm.
//!
//! This module touches no physics engine: the rapier plant and the analytic plant are both built
//! from the same `ArmDescription`, the single source of truth for the true arm.

use crate::error::{Error, Result};
use crate::model::ArmParams;
use nalgebra::{Matrix3, Rotation3, Vector3};
use rapier3d_urdf::urdf_rs;
use sha2::{Digest, Sha256};
use std::collections::HashSet;
use std::path::{Path, PathBuf};

/// Tolerance for "this number is zero" in geometric checks (metres, unit-vector components).
const GEOM_TOL: f64 = 1e-9;

/// The kind of a movable joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointKind {
    /// Unlimited rotation.
    Continuous,
    /// Rotation limited to `[lower, upper]` rad.
    Revolute { lower: f64, upper: f64 },
}

/// One movable joint of the arm, as the URDF states it.
#[derive(Debug, Clone, PartialEq)]
pub struct JointDesc {
    pub name: String,
    pub parent: String,
    pub child: String,
    pub kind: JointKind,
    /// Joint origin in the parent link frame (m).
    pub origin_xyz: [f64; 3],
    /// Joint origin rotation (rad, URDF roll-pitch-yaw). armlab requires zero.
    pub origin_rpy: [f64; 3],
    /// Unit rotation axis in the joint frame; armlab requires `0 -1 0`.
    pub axis: [f64; 3],
    /// Viscous damping (N m s/rad), from `<dynamics damping>`; 0 when absent.
    pub damping: f64,
    /// Dry (Coulomb) friction, the largest friction torque (N m), from `<dynamics friction>`.
    pub friction: f64,
    /// Effort limit (N m), from `<limit effort>`: commanded torque is saturated at it.
    pub effort: f64,
}

/// The inertial data of one moving link, expressed in its own link frame.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkDesc {
    pub name: String,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the link frame (m).
    pub com: [f64; 3],
    /// Inertia tensor about the centre of mass, in link-frame axes (kg m^2).
    pub inertia: Matrix3<f64>,
    /// Distance from the joint to the link's far end along +x (m), from its visual geometry;
    /// used for the tip position only (kinematics, logs), never for dynamics.
    pub reach: f64,
}

/// A validated two-link arm.
#[derive(Debug, Clone)]
pub struct ArmDescription {
    /// Where it came from (a path, or a label for text loaded from memory).
    pub source: String,
    /// The URDF text exactly as read (logged to `/robot_description`, hashed for provenance).
    pub text: String,
    /// The robot's name attribute.
    pub robot_name: String,
    /// The fixed root link.
    pub base_link: String,
    /// Link 1 (shoulder to elbow) and link 2 (elbow to tip).
    pub links: [LinkDesc; 2],
    /// Joint 1 (base -> link 1) and joint 2 (link 1 -> link 2).
    pub joints: [JointDesc; 2],
    /// The parsed URDF, for the engine loader.
    pub robot: urdf_rs::Robot,
    /// Directory that mesh file names are relative to.
    pub mesh_dir: PathBuf,
}

impl ArmDescription {
    /// Loads and validates a URDF file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "reading URDF", e))?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Self::from_str_in(&text, &path.display().to_string(), &dir)
    }

    /// Validates URDF text; `source` names it in errors. Mesh names resolve against the current
    /// directory.
    pub fn from_urdf_str(text: &str, source: &str) -> Result<Self> {
        Self::from_str_in(text, source, Path::new("."))
    }

    fn from_str_in(text: &str, source: &str, mesh_dir: &Path) -> Result<Self> {
        let file = source.to_string();
        let invalid = |element: String, reason: String| Error::UrdfInvalid {
            file: file.clone(),
            element,
            reason,
        };
        if !text.contains("<robot") {
            return Err(Error::UrdfParse {
                file,
                reason: "no <robot> element".into(),
            });
        }
        let robot = urdf_rs::read_from_string(text).map_err(|e| Error::UrdfParse {
            file: file.clone(),
            reason: e.to_string(),
        })?;

        check_names(&robot, &invalid)?;
        check_finite(&robot, &invalid)?;
        check_meshes(&robot, mesh_dir, &invalid)?;

        for j in &robot.joints {
            let elem = format!("joint '{}'", j.name);
            match j.joint_type {
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {}
                urdf_rs::JointType::Floating => {
                    return Err(invalid(elem, "floating joint: armlab simulates an arm on a fixed base".into()));
                }
                ref other => {
                    return Err(invalid(
                        elem,
                        format!("{other:?} joint is not supported: armlab simulates revolute/continuous joints only"),
                    ));
                }
            }
        }
        if robot.joints.len() != 2 {
            return Err(invalid(
                "robot".into(),
                format!(
                    "found {} joint(s); armlab simulates a serial chain of exactly two revolute/continuous joints",
                    robot.joints.len()
                ),
            ));
        }

        // The chain: one root, joint A from the root, joint B from A's child.
        let children: HashSet<&str> = robot.joints.iter().map(|j| j.child.link.as_str()).collect();
        let roots: Vec<&str> = robot
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|n| !children.contains(n))
            .collect();
        if roots.len() != 1 {
            return Err(invalid(
                "robot".into(),
                format!("expected one fixed root link, found {} ({})", roots.len(), roots.join(", ")),
            ));
        }
        let base = roots[0];
        for j in &robot.joints {
            for l in [&j.parent.link, &j.child.link] {
                if !robot.links.iter().any(|k| &k.name == l) {
                    return Err(invalid(format!("joint '{}'", j.name), format!("refers to unknown link '{l}'")));
                }
            }
        }
        let from_base: Vec<_> = robot.joints.iter().filter(|j| j.parent.link == base).collect();
        if from_base.len() != 1 {
            return Err(invalid(
                format!("link '{base}'"),
                format!("branching tree: {} joints leave the base; armlab needs a serial chain", from_base.len()),
            ));
        }
        let j1 = from_base[0];
        let j2 = robot
            .joints
            .iter()
            .find(|j| j.name != j1.name)
            .ok_or_else(|| invalid("robot".into(), "second joint missing".into()))?;
        if j2.parent.link != j1.child.link {
            return Err(invalid(
                format!("joint '{}'", j2.name),
                format!(
                    "branching tree: parent is '{}', expected '{}' (the child of '{}')",
                    j2.parent.link, j1.child.link, j1.name
                ),
            ));
        }
        if robot.links.len() != 3 {
            return Err(invalid(
                "robot".into(),
                format!("found {} links; a two-joint serial chain has exactly 3 (base, link 1, link 2)", robot.links.len()),
            ));
        }

        let joints = [joint_desc(j1, &invalid)?, joint_desc(j2, &invalid)?];
        let link_of = |name: &str| robot.links.iter().find(|l| l.name == name);
        let l1 = link_of(&j1.child.link).ok_or_else(|| invalid("robot".into(), "link 1 missing".into()))?;
        let l2 = link_of(&j2.child.link).ok_or_else(|| invalid("robot".into(), "link 2 missing".into()))?;
        let links = [link_desc(l1, &invalid)?, link_desc(l2, &invalid)?];

        // Planar geometry: joint 2 sits on link 1's +x axis.
        let [x, _, z] = joints[1].origin_xyz;
        if x <= GEOM_TOL {
            return Err(invalid(
                format!("joint '{}' <origin xyz>", joints[1].name),
                format!("zero-length link: joint 2 must sit at a positive x along link 1 (x = {x})"),
            ));
        }
        if z.abs() > GEOM_TOL {
            return Err(invalid(
                format!("joint '{}' <origin xyz>", joints[1].name),
                format!("z = {z}: joint 2 must lie on link 1's x axis (planar arm)"),
            ));
        }

        Ok(ArmDescription {
            source: file,
            text: text.to_string(),
            robot_name: robot.name.clone(),
            base_link: base.to_string(),
            links,
            joints,
            robot,
            mesh_dir: mesh_dir.to_path_buf(),
        })
    }

    /// SHA-256 of the URDF text, hex: identifies exactly which arm a result came from.
    pub fn hash(&self) -> String {
        hex(&Sha256::digest(self.text.as_bytes()))
    }

    /// The planar rigid-body parameters of this arm (for the analytic plant and kinematics).
    pub fn params(&self) -> ArmParams {
        let [a, b] = &self.links;
        ArmParams {
            m1: a.mass,
            m2: b.mass,
            l1: self.joints[1].origin_xyz[0],
            l2: b.reach,
            lc1: a.com[0],
            lc2: b.com[0],
            // Rotation about the link's y axis: the COM inertia's yy entry.
            i1: a.inertia[(1, 1)],
            i2: b.inertia[(1, 1)],
            g: crate::model::GRAVITY,
        }
    }

    /// Viscous damping per joint (N m s/rad).
    pub fn damping(&self) -> [f64; 2] {
        [self.joints[0].damping, self.joints[1].damping]
    }

    /// Dry friction per joint (N m).
    pub fn friction(&self) -> [f64; 2] {
        [self.joints[0].friction, self.joints[1].friction]
    }

    /// Effort limit per joint (N m).
    pub fn effort(&self) -> [f64; 2] {
        [self.joints[0].effort, self.joints[1].effort]
    }

    /// Joint names in chain order.
    pub fn joint_names(&self) -> [&str; 2] {
        [&self.joints[0].name, &self.joints[1].name]
    }
}

pub use crate::arm::hex;

type Invalid<'a> = dyn Fn(String, String) -> Error + 'a;

fn check_names(robot: &urdf_rs::Robot, invalid: &Invalid) -> Result<()> {
    let mut seen = HashSet::new();
    for l in &robot.links {
        if l.name.is_empty() {
            return Err(invalid("link".into(), "empty name".into()));
        }
        if !seen.insert(l.name.as_str()) {
            return Err(invalid(format!("link '{}'", l.name), "duplicate link name".into()));
        }
    }
    let mut seen = HashSet::new();
    for j in &robot.joints {
        if !seen.insert(j.name.as_str()) {
            return Err(invalid(format!("joint '{}'", j.name), "duplicate joint name".into()));
        }
    }
    Ok(())
}

fn check_finite(robot: &urdf_rs::Robot, invalid: &Invalid) -> Result<()> {
    let bad = |elem: String, what: &str, v: &[f64]| -> Result<()> {
        match v.iter().find(|x| !x.is_finite()) {
            Some(x) => Err(invalid(elem, format!("{what} contains a non-finite number ({x})"))),
            None => Ok(()),
        }
    };
    for l in &robot.links {
        let e = || format!("link '{}' <inertial>", l.name);
        let i = &l.inertial;
        bad(e(), "origin", &[i.origin.xyz.0, i.origin.rpy.0].concat())?;
        bad(e(), "mass", &[i.mass.value])?;
        let t = &i.inertia;
        bad(e(), "inertia", &[t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz])?;
        for v in &l.visual {
            bad(format!("link '{}' <visual>", l.name), "origin", &[v.origin.xyz.0, v.origin.rpy.0].concat())?;
            bad(format!("link '{}' <visual>", l.name), "geometry", &geometry_numbers(&v.geometry))?;
        }
        for c in &l.collision {
            bad(format!("link '{}' <collision>", l.name), "origin", &[c.origin.xyz.0, c.origin.rpy.0].concat())?;
            bad(format!("link '{}' <collision>", l.name), "geometry", &geometry_numbers(&c.geometry))?;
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

fn geometry_numbers(g: &urdf_rs::Geometry) -> Vec<f64> {
    use urdf_rs::Geometry::*;
    match g {
        Box { size } => size.0.to_vec(),
        Cylinder { radius, length } | Capsule { radius, length } => vec![*radius, *length],
        Sphere { radius } => vec![*radius],
        Mesh { scale, .. } => scale.as_ref().map(|s| s.0.to_vec()).unwrap_or_default(),
    }
}

fn check_meshes(robot: &urdf_rs::Robot, dir: &Path, invalid: &Invalid) -> Result<()> {
    for l in &robot.links {
        let geoms = l.visual.iter().map(|v| &v.geometry).chain(l.collision.iter().map(|c| &c.geometry));
        for g in geoms {
            if let urdf_rs::Geometry::Mesh { filename, .. } = g {
                let rel = filename.strip_prefix("file://").unwrap_or(filename);
                let p = dir.join(rel);
                if filename.starts_with("package://") || !p.is_file() {
                    return Err(invalid(
                        format!("link '{}' <mesh>", l.name),
                        format!("unknown mesh file '{filename}' (looked for {}); armlab URDFs use primitive geometry", p.display()),
                    ));
                }
            }
        }
    }
    Ok(())
}

fn joint_desc(j: &urdf_rs::Joint, invalid: &Invalid) -> Result<JointDesc> {
    let elem = |what: &str| format!("joint '{}' {what}", j.name);
    let kind = match j.joint_type {
        urdf_rs::JointType::Revolute => {
            if j.limit.lower >= j.limit.upper {
                return Err(invalid(
                    elem("<limit>"),
                    format!("revolute joint needs lower < upper (got {} >= {})", j.limit.lower, j.limit.upper),
                ));
            }
            JointKind::Revolute {
                lower: j.limit.lower,
                upper: j.limit.upper,
            }
        }
        _ => JointKind::Continuous,
    };
    let rpy = j.origin.rpy.0;
    if rpy.iter().any(|a| a.abs() > GEOM_TOL) {
        return Err(invalid(
            elem("<origin rpy>"),
            format!("rotated joint frames are not supported (rpy = {rpy:?}); the arm must be planar with rpy = 0 0 0"),
        ));
    }
    let a = Vector3::from(j.axis.xyz.0);
    let n = a.norm();
    if n < GEOM_TOL {
        return Err(invalid(elem("<axis>"), "zero-length axis".into()));
    }
    let a = a / n;
    if (a - Vector3::new(0.0, -1.0, 0.0)).norm() > 1e-6 {
        return Err(invalid(
            elem("<axis>"),
            format!(
                "axis {:?} is not supported: armlab's convention is axis 0 -1 0 (z up, positive q lifts the arm)",
                j.axis.xyz.0
            ),
        ));
    }
    let (damping, friction) = j.dynamics.as_ref().map(|d| (d.damping, d.friction)).unwrap_or((0.0, 0.0));
    if damping < 0.0 || friction < 0.0 {
        return Err(invalid(
            elem("<dynamics>"),
            format!("damping and friction must be >= 0 (got damping {damping}, friction {friction})"),
        ));
    }
    if j.limit.effort <= 0.0 {
        return Err(invalid(
            elem("<limit effort>"),
            format!("needs a positive effort limit in N m (got {}); armlab saturates torque at it", j.limit.effort),
        ));
    }
    Ok(JointDesc {
        name: j.name.clone(),
        parent: j.parent.link.clone(),
        child: j.child.link.clone(),
        kind,
        origin_xyz: j.origin.xyz.0,
        origin_rpy: rpy,
        axis: [a.x, a.y, a.z],
        damping,
        friction,
        effort: j.limit.effort,
    })
}

fn link_desc(l: &urdf_rs::Link, invalid: &Invalid) -> Result<LinkDesc> {
    let elem = format!("link '{}' <inertial>", l.name);
    let i = &l.inertial;
    if i.mass.value <= 0.0 {
        return Err(invalid(
            elem,
            format!("a moving link needs an <inertial> with positive mass (got {} kg)", i.mass.value),
        ));
    }
    let t = &i.inertia;
    let local = Matrix3::new(t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz);
    if nalgebra::Cholesky::new(local).is_none() {
        return Err(invalid(
            elem,
            format!(
                "inertia is not positive definite (ixx {} ixy {} ixz {} iyy {} iyz {} izz {})",
                t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz
            ),
        ));
    }
    let [r, p, y] = i.origin.rpy.0;
    let rot = Rotation3::from_euler_angles(r, p, y);
    let inertia = rot.matrix() * local * rot.matrix().transpose();
    let com = i.origin.xyz.0;
    if com[2].abs() > GEOM_TOL {
        return Err(invalid(
            format!("link '{}' <inertial><origin>", l.name),
            format!("centre of mass off the link's x axis (z = {}) is not supported", com[2]),
        ));
    }
    Ok(LinkDesc {
        name: l.name.clone(),
        mass: i.mass.value,
        com,
        inertia,
        reach: reach(l).unwrap_or(2.0 * com[0]),
    })
}

/// Far end of a link along +x from its boxes and cylinders (spheres mark payloads, not length).
fn reach(l: &urdf_rs::Link) -> Option<f64> {
    l.visual
        .iter()
        .filter_map(|v| {
            let x = v.origin.xyz.0[0];
            let pitch = v.origin.rpy.0[1];
            match &v.geometry {
                urdf_rs::Geometry::Box { size } => Some(x + size.0[0] / 2.0),
                urdf_rs::Geometry::Cylinder { length, .. } | urdf_rs::Geometry::Capsule { length, .. }
                    if (pitch.abs() - std::f64::consts::FRAC_PI_2).abs() < 1e-3 =>
                {
                    Some(x + length / 2.0)
                }
                _ => None,
            }
        })
        .reduce(f64::max)
}
