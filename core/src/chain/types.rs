//! The controlled chain as data: [`Chain`], its actuated joints ([`ChainJoint`], of a
//! [`ChainJointKind`]), the rigid bodies they move ([`Body`]) and the links welded to them
//! ([`WeldedLink`]), with the queries on a chain. Reading one from a URDF is `read`'s job.

use super::error::{ChainError, ChainResult};
use super::pose::Pose;
use nalgebra::{Matrix3, Vector3};

/// An actuated joint's type.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ChainJointKind {
    /// Rotation within `[lower, upper]` rad; `[-inf, inf]` when the URDF gives `lower ==
    /// upper`, read as no limit (use [`ChainJointKind::limits`], which is then `None`).
    Revolute { lower: f64, upper: f64 },
    /// Unlimited rotation.
    Continuous,
    /// Translation along the axis within `[lower, upper]` m; `[-inf, inf]` for no limit, as
    /// for [`ChainJointKind::Revolute`].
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

    /// Position limits (rad or m), `None` for a continuous joint and for a revolute or
    /// prismatic joint without a position limit (the URDF's `lower == upper`).
    pub fn limits(self) -> Option<(f64, f64)> {
        match self {
            ChainJointKind::Revolute { lower, upper } | ChainJointKind::Prismatic { lower, upper } => {
                (lower.is_finite() && upper.is_finite()).then_some((lower, upper))
            }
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
    /// `<limit effort>` as written: N m (revolute) or N (prismatic); 0 when absent. 0 is no
    /// limit: see [`ChainJoint::effort_limit`].
    pub effort: f64,
    /// `<limit velocity>` as written: rad/s or m/s; 0 when absent, no limit
    /// ([`ChainJoint::velocity_limit`]).
    pub velocity: f64,
    /// `<dynamics damping>`: N m s/rad or N s/m.
    pub damping: f64,
    /// `<dynamics friction>` (dry): N m or N.
    pub friction: f64,
    /// The body this joint moves; its frame is the joint's child link frame.
    pub body: Body,
}

impl ChainJoint {
    /// The effort limit (N m or N): `INFINITY` when `<limit effort>` is 0 or absent, as MuJoCo
    /// reads it.
    pub fn effort_limit(&self) -> f64 {
        super::limits::limit_or_infinity(self.effort)
    }

    /// True for a revolute or prismatic joint whose URDF range was read as no limit
    /// (`lower == upper`).
    pub fn limits_ignored(&self) -> bool {
        !matches!(self.kind, ChainJointKind::Continuous) && self.kind.limits().is_none()
    }

    /// The velocity limit (rad/s or m/s): `INFINITY` when `<limit velocity>` is 0 or absent.
    pub fn velocity_limit(&self) -> f64 {
        super::limits::limit_or_infinity(self.velocity)
    }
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

/// Why a movable joint is welded instead of actuated (issue 22, items 2 and 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum WeldReason {
    /// In the subtree of the tip.
    #[serde(rename = "beyond the tip")]
    BeyondTip,
    /// Between the URDF's root and the chain's root (`--root`).
    #[serde(rename = "above the root")]
    AboveRoot,
    /// A short branch (at most 2 movable joints) of the default chain's gripper.
    #[serde(rename = "gripper branch")]
    GripperBranch,
    /// On another branch of the tree (another arm, a head, a wheel).
    #[serde(rename = "off the chain")]
    OffChain,
    /// Named by `--lock` (its value is the user's).
    #[serde(rename = "--lock")]
    Lock,
}

impl WeldReason {
    /// The words a header or a notice prints.
    pub fn as_str(self) -> &'static str {
        match self {
            WeldReason::BeyondTip => "beyond the tip",
            WeldReason::AboveRoot => "above the root",
            WeldReason::GripperBranch => "gripper branch",
            WeldReason::OffChain => "off the chain",
            WeldReason::Lock => "--lock",
        }
    }
}

impl std::fmt::Display for WeldReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A movable joint the chain welds: at `value` (rad or m), for `reason`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LockedJoint {
    pub joint: String,
    pub value: f64,
    pub reason: WeldReason,
}

/// The controlled chain of a URDF.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// Where it came from (a path, or a label for text).
    pub source: String,
    /// The robot's name attribute.
    pub robot_name: String,
    /// The URDF's root link (the fixed base frame; gravity is (0, 0, -9.81) in it).
    pub root: String,
    /// The link the chain starts at (`--root`): its first joint is the first movable joint
    /// below it; everything above it is welded to the fixed base. The URDF's root by default.
    pub chain_root: String,
    /// The tip link.
    pub tip: String,
    /// The fixed base: the root with the links welded to it.
    pub base: Body,
    /// Actuated joints, root to tip.
    pub joints: Vec<ChainJoint>,
    /// Every link welded to a body or the base, in tree order.
    pub welded: Vec<WeldedLink>,
    /// Movable joints welded off the chain, in tree order: the value (rad or m) each is welded
    /// at, and why.
    pub locked: Vec<LockedJoint>,
    /// One-line notices: what was ignored, where a default was clamped, missing mesh files,
    /// limits read as none, how the tip was chosen.
    pub notices: Vec<String>,
    /// The notice of a default tip chosen among leaves tied behind the same movable joints
    /// (also in `notices`); `None` when the tip was named or the only candidate.
    pub tip_choice: Option<String>,
    /// What a run repeats as a warning: a link welded to the fixed base whose inertia no body
    /// could have (it cannot affect the dynamics, so it is accepted).
    pub warnings: Vec<String>,
}

impl Chain {
    /// Number of actuated joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Actuated joint names, root to tip.
    pub fn joint_names(&self) -> Vec<&str> {
        self.joints.iter().map(|j| j.name.as_str()).collect()
    }

    /// The welded movable joints and their values (rad or m), as `--lock` takes them.
    pub fn lock_values(&self) -> Vec<(String, f64)> {
        self.locked.iter().map(|l| (l.joint.clone(), l.value)).collect()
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

    /// What [`Chain::nominal_of`] cut, as a notice: the movable joints of a nominal file
    /// (`nominal`) beyond this chain's tip that this arm does not have, welded there (at 0 or
    /// their nearer limit) into the tip's body, since the controller drives this chain's joints
    /// only. `None` when the file ends where this arm does.
    pub fn nominal_cut_notice(&self, nominal: &Chain) -> Option<String> {
        let ours = |name: &str| self.joints.iter().any(|j| j.name == name) || self.locked.iter().any(|l| l.joint == name);
        let cut: Vec<String> =
            nominal.locked.iter().filter(|l| l.reason == WeldReason::BeyondTip && !ours(&l.joint)).map(|l| format!("{} = {}", l.joint, l.value)).collect();
        (!cut.is_empty()).then(|| {
            format!(
                "the nominal model {} is longer than the true arm: cut at the true tip '{}', its {} movable joint(s) beyond it welded into the tip's body ({})",
                nominal.source,
                self.tip,
                cut.len(),
                cut.join(", ")
            )
        })
    }
}
