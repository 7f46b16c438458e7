//! What the readers of a URDF share (the chain's builder, `tree` and `weld`): the file context
//! their errors name ([`Ctx`]), which joint types move and their URDF names, and the tolerance
//! for zero.

use super::error::ChainError;
use rapier3d_urdf::urdf_rs;

/// Tolerance for "zero" in lengths, axis norms and masses.
pub(super) const TOL: f64 = 1e-12;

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

pub(super) fn type_name(t: &urdf_rs::JointType) -> &'static str {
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
