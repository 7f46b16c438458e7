//! The desired trajectory of the paper's task (section 4):
//! `x1d = pi/2 - (pi/3) cos(0.5 t)`, `x3d = (pi/3) sin(0.5 t)`, with analytic velocities and
//! accelerations (the controller's `q_d'` and `q_d''`, eq. 13).

use nalgebra::Vector2;
use std::f64::consts::PI;

/// Desired position (rad), velocity (rad/s) and acceleration (rad/s^2) at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RefPoint {
    pub q: Vector2<f64>,
    pub qd: Vector2<f64>,
    pub qdd: Vector2<f64>,
}

/// The paper's sinusoidal reference, with its amplitude, frequency and offset overridable.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Reference {
    /// Joint-1 centre (rad), pi/2 in the paper.
    pub offset1: f64,
    /// Amplitude of both joints (rad), pi/3 in the paper.
    pub amplitude: f64,
    /// Angular frequency (rad/s), 0.5 in the paper.
    pub omega: f64,
}

impl Default for Reference {
    fn default() -> Self {
        Reference {
            offset1: PI / 2.0,
            amplitude: PI / 3.0,
            omega: 0.5,
        }
    }
}

impl Reference {
    /// The reference at time `t` (s).
    pub fn at(&self, t: f64) -> RefPoint {
        let (a, w) = (self.amplitude, self.omega);
        let (s, c) = (w * t).sin_cos();
        RefPoint {
            q: Vector2::new(self.offset1 - a * c, a * s),
            qd: Vector2::new(a * w * s, a * w * c),
            qdd: Vector2::new(a * w * w * c, -a * w * w * s),
        }
    }
}
