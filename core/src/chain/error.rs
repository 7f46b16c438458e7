//! The named errors of reading a URDF into a controlled chain ([`super::Chain`]): each says which
//! file, and which link, joint or value is wrong and why. Nothing in the chain module panics on
//! user input; every refusal is one of these values.

/// Result of the chain module.
pub type ChainResult<T> = std::result::Result<T, ChainError>;

/// Everything that can be wrong with a URDF, a tip or a lock when building the controlled chain.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ChainError {
    /// The file could not be read.
    #[error("{file}: cannot read the URDF: {reason}")]
    Read { file: String, reason: String },

    /// Not well-formed XML, or not a `<robot>`.
    #[error("{file}: not a valid URDF: {reason}")]
    Parse { file: String, reason: String },

    /// A value the URDF states is outside its domain (a zero axis, lower >= upper, a negative
    /// damping, a non-finite number, a joint to an unknown link, ...).
    #[error("{file}: {element}: {reason}")]
    Invalid { file: String, element: String, reason: String },

    /// `--tip` names no link of the URDF.
    #[error("{file}: unknown tip link '{tip}'; the leaves of this tree are: {}", leaves.join(", "))]
    UnknownTip { file: String, tip: String, leaves: Vec<String> },

    /// No `--tip`, and the tree branches at link `at` into two or more arms (branches of 2 or
    /// more movable joints; or, where none has 2, branches of 1 that no gripper rule takes):
    /// `candidates[i]` is branch i's tip, `chains[i]` the movable joints from the chain's root
    /// to it.
    #[error(
        "{file}: ambiguous tip: the tree branches into {} arms at link '{at}': {}; choose one with --tip LINK (the others are then welded, and listed)",
        candidates.len(),
        candidates.iter().zip(chains).map(|(c, j)| format!("{c} through {}", j.join(", "))).collect::<Vec<_>>().join("; ")
    )]
    AmbiguousTip { file: String, at: String, candidates: Vec<String>, chains: Vec<Vec<String>> },

    /// `--root` names no link of the URDF.
    #[error("{file}: unknown root link '{root}' (--root names the link the chain starts at)")]
    UnknownRoot { file: String, root: String },

    /// The tip is not below the chain's root.
    #[error("{file}: tip '{tip}' is not below root '{root}': the chain runs from --root down to --tip")]
    TipNotBelowRoot { file: String, tip: String, root: String },

    /// A link is the child of more than one joint (a closed loop, or a graph that is not a tree).
    #[error("{file}: link '{link}' has more than one parent joint ({}): a URDF must be a tree", joints.join(", "))]
    MultipleParents { file: String, link: String, joints: Vec<String> },

    /// The joints form a cycle (each link in it has one parent, but following the parents comes
    /// back to where it started).
    #[error("{file}: loop in the tree: {}", links.join(" -> "))]
    Loop { file: String, links: Vec<String> },

    /// The tree has no root, or several (disconnected pieces).
    #[error("{file}: expected one root link (a link that is no joint's child), found {}: {}", roots.len(), roots.join(", "))]
    Roots { file: String, roots: Vec<String> },

    /// The chain from the root to the tip has no revolute, continuous or prismatic joint.
    #[error("{file}: no actuated joint between the root and tip '{tip}': nothing to control")]
    NoActuatedJoints { file: String, tip: String },

    /// A moving body (a link after its fixed children are welded to it) has no mass.
    #[error(
        "{file}: link '{link}' moves with joint '{joint}' but has no inertia (mass {mass} kg): give it an <inertial>, or weld it to a link that has one through a fixed joint"
    )]
    MovingLinkWithoutInertia { file: String, link: String, joint: String, mass: f64 },

    /// `--lock` names no joint of the URDF.
    #[error("{file}: --lock: unknown joint '{joint}'")]
    UnknownLockJoint { file: String, joint: String },

    /// `--lock` names a joint that does not move (fixed) or that armlab cannot weld.
    #[error("{file}: --lock: joint '{joint}' is {kind}, not a revolute, continuous or prismatic joint")]
    LockNotMovable { file: String, joint: String, kind: String },

    /// `--lock` names a joint of the controlled chain itself.
    #[error(
        "{file}: --lock: joint '{joint}' is actuated on the chain to tip '{tip}'; only joints off the chain, above the root or beyond the tip are welded (choose a nearer --tip, or a --root below it, to weld it)"
    )]
    LockOnChain { file: String, joint: String, tip: String },

    /// `--lock` value outside the joint's limits, or not a finite number.
    #[error("{file}: --lock: joint '{joint}' = {value} is outside its limits [{lower}, {upper}]")]
    LockOutsideLimits { file: String, joint: String, value: f64, lower: f64, upper: f64 },

    /// The same joint locked twice.
    #[error("{file}: --lock: joint '{joint}' is locked twice")]
    DuplicateLock { file: String, joint: String },

    /// A nominal URDF whose chain is not the true one's (names, count or joint types).
    #[error("nominal URDF {nominal}: its chain differs from the true arm's ({truth}): {reason}")]
    NominalMismatch { nominal: String, truth: String, reason: String },
}
