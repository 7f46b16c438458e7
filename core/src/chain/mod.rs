//! URDF -> the controlled chain: the serial chain of actuated joints from the tree's root to a
//! tip link, with every other link welded into the moving body (or the fixed base) it hangs from.
//! This is what the true arm *is* for any serial arm (issue 11, item 1); [`crate::dynamics`]
//! turns it into the rigid-body model of eq. 1, `M(q) q'' + Vm(q, q') q' + G(q) = tau`, for n
//! joints.
//!
//! The rules, from ARMS.md and the URDF specification:
//! - any tree with one root; the chain runs from the root to the tip. The default tip is the
//!   leaf reached through the most movable joints. Leaves that tie behind the same movable
//!   joints (fixed tool and finger-tip frames on one wrist) give the same chain: the tip is
//!   the one named most like a tool frame (`tool0`, then `*_tcp`, then `ee*` or `*_ee*`, then
//!   `*end_effector*`), else the first in document order, with a notice naming the others; a
//!   tie between different movable chains is [`ChainError::AmbiguousTip`];
//! - a revolute or prismatic joint with `lower == upper` has no position limit, an effort or a
//!   velocity of 0 (or absent) is no such limit, as MuJoCo reads them (`limits`);
//! - revolute, continuous and prismatic joints on the chain are actuated;
//! - fixed joints are merged: the child's inertia is welded into the parent as a composite
//!   rigid body (masses add, the centre of mass is the mass-weighted mean, each inertia is
//!   rotated `R I R^T` into the body's axes and then shifted by the parallel-axis theorem);
//! - movable joints off the chain or beyond the tip are welded at zero (clamped into their
//!   limits) or at a `locks` value, so a gripper becomes payload;
//! - any unit axis (normalized; default `1 0 0`) and any origin rpy (`Rz Ry Rx`);
//! - `<transmission>` and `<gazebo>` are ignored with a one-line notice naming them; a
//!   `<mimic>` joint's notice says what armlab does with it (fixed, actuated alone, welded);
//!   mesh visuals are accepted without their files (the dynamics does not need them). Notices
//!   are returned as data ([`Chain::notices`]); the library prints nothing.
//!
//! Touches no physics engine and no controller.

mod choice;
mod error;
mod limits;
mod notices;
mod parse;
mod pose;
mod read;
mod select;
mod tree;
mod types;
mod urdf;
mod weld;

pub use choice::ChainChoice;
pub use error::{ChainError, ChainResult};
pub use parse::read_urdf;
pub use pose::{axis_angle, rpy_matrix, Pose};
pub use select::GRIPPER_MAX;
pub use types::{Body, Chain, ChainJoint, ChainJointKind, LockedJoint, WeldReason, WeldedLink};
pub use limits::{limit_or_infinity, no_effort_limit_notice, no_position_limit_notice, no_velocity_limit_notice, urdf_position_limits};
