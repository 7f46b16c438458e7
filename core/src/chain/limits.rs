//! A joint's `<limit>` as MuJoCo's URDF importer reads it (ARMS.md, issue 20): the one rule the
//! chain and the engine share.
//! - position: a revolute or prismatic joint with `lower < upper` is limited to that range;
//!   `lower == upper` (e.g. `lower="0" upper="0"`) is no position limit ("limit ignored"), with
//!   a notice naming the joint; `lower > upper` is an error (the caller names it). A continuous
//!   joint has none;
//! - effort: 0 or absent (urdf-rs reads an absent one as 0) is no effort limit;
//! - velocity: 0 or absent is no velocity limit.
//!
//! The notices are the chain's (returned as data; a run repeats the ones that change what it
//! does as warnings).

use rapier3d_urdf::urdf_rs;

/// A URDF joint's position limits as armlab reads them: `Ok(Some((lower, upper)))` for a
/// revolute or prismatic joint with `lower < upper`; `Ok(None)` for one without a position
/// limit (continuous, any other type, or `lower == upper`); `Err((lower, upper))` when
/// `lower > upper`. The engine hands rapier exactly the limits this gives.
pub fn urdf_position_limits(j: &urdf_rs::Joint) -> Result<Option<(f64, f64)>, (f64, f64)> {
    if !matches!(j.joint_type, urdf_rs::JointType::Revolute | urdf_rs::JointType::Prismatic) {
        return Ok(None);
    }
    let (lo, hi) = (j.limit.lower, j.limit.upper);
    if lo < hi {
        Ok(Some((lo, hi)))
    } else if lo == hi {
        Ok(None)
    } else {
        Err((lo, hi))
    }
}

/// True for a revolute or prismatic joint whose `lower == upper`: its range is read as no limit.
pub fn equal_limits(j: &urdf_rs::Joint) -> bool {
    matches!(j.joint_type, urdf_rs::JointType::Revolute | urdf_rs::JointType::Prismatic) && j.limit.lower == j.limit.upper
}

/// A limit value of 0 (or absent) read as no limit: `INFINITY`; otherwise the value.
pub fn limit_or_infinity(v: f64) -> f64 {
    if v > 0.0 { v } else { f64::INFINITY }
}

/// The notice of a chain joint whose `<limit lower>` equals its `upper`: no position limit.
pub fn no_position_limit_notice(joint: &str) -> String {
    format!("joint '{joint}' has equal lower and upper limits: no position limit, as MuJoCo reads it (limit ignored): it moves freely, in the model and the engine alike")
}

/// The notice of a chain joint whose `<limit effort>` is 0 or absent: no effort limit.
pub fn no_effort_limit_notice(joint: &str) -> String {
    format!("joint '{joint}' has no effort limit (<limit effort> is 0 or absent; read as MuJoCo reads it, no limit): its command is never saturated")
}

/// The notice of a chain joint whose `<limit velocity>` is 0 or absent: no velocity limit.
pub fn no_velocity_limit_notice(joint: &str) -> String {
    format!("joint '{joint}' has no velocity limit (<limit velocity> is 0 or absent; read as MuJoCo reads it, no limit)")
}
