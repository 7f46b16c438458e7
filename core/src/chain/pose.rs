//! A rigid transform between two frames, as URDF states them (`<origin xyz rpy>`): the child
//! frame's axes (`rot`) and origin (`pos`) expressed in the parent frame, so that a point
//! `x_child` is `rot * x_child + pos` in the parent. No paper equation; the URDF convention of
//! ARMS.md: `R = Rz(yaw) Ry(pitch) Rx(roll)`.

use nalgebra::{Matrix3, Vector3};

/// Child frame in parent frame: `x_parent = rot * x_child + pos` (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    pub rot: Matrix3<f64>,
    pub pos: Vector3<f64>,
}

impl Default for Pose {
    fn default() -> Self {
        Pose::IDENTITY
    }
}

impl Pose {
    pub const IDENTITY: Pose = Pose {
        rot: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        pos: Vector3::new(0.0, 0.0, 0.0),
    };

    /// URDF `<origin xyz rpy>`: fixed-axis roll about X, then pitch about Y, then yaw about Z.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
        Pose { rot: rpy_matrix(rpy), pos: Vector3::from(xyz) }
    }

    /// `self * other`: `other` is a frame expressed in `self`'s child frame.
    pub fn compose(&self, other: &Pose) -> Pose {
        Pose { rot: self.rot * other.rot, pos: self.pos + self.rot * other.pos }
    }

    /// A rotation by `angle` (rad) about the unit `axis`, no translation.
    pub fn rotation(axis: &Vector3<f64>, angle: f64) -> Pose {
        Pose { rot: axis_angle(axis, angle), pos: Vector3::zeros() }
    }

    /// A translation by `dist` (m) along the unit `axis`.
    pub fn translation(axis: &Vector3<f64>, dist: f64) -> Pose {
        Pose { rot: Matrix3::identity(), pos: axis * dist }
    }
}

/// `Rz(yaw) Ry(pitch) Rx(roll)`.
pub fn rpy_matrix([r, p, y]: [f64; 3]) -> Matrix3<f64> {
    let (sr, cr) = r.sin_cos();
    let (sp, cp) = p.sin_cos();
    let (sy, cy) = y.sin_cos();
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cr, -sr, 0.0, sr, cr);
    let ry = Matrix3::new(cp, 0.0, sp, 0.0, 1.0, 0.0, -sp, 0.0, cp);
    let rz = Matrix3::new(cy, -sy, 0.0, sy, cy, 0.0, 0.0, 0.0, 1.0);
    rz * ry * rx
}

/// Rodrigues' formula for a unit axis: `cos(a) I + sin(a) [k]x + (1 - cos(a)) k k^T`.
pub fn axis_angle(k: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    Matrix3::identity() * c + k.cross_matrix() * s + k * k.transpose() * (1.0 - c)
}
