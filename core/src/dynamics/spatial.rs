//! Spatial (6-D) vector algebra of Featherstone, *Rigid Body Dynamics Algorithms* (2008),
//! chapter 2, in the structured form (pairs of 3-vectors, a 3x3 rotation and a 3-vector
//! translation) rather than 6x6 matrices, so each operation costs what it must and allocates
//! nothing.
//!
//! Conventions: a motion vector is `[w; v]` (angular velocity; velocity of the point at the
//! frame origin), a force vector is `[n; f]` (moment about the frame origin; force). A [`Pose`]
//! of a child frame in its parent (`x_parent = rot x_child + pos`) gives the Plucker transform
//! parent -> child, `X = [E 0; -E r x, E]` with `E = rot^T`, `r = pos`.

use crate::chain::Pose;
use nalgebra::{Matrix3, Vector3};

/// A spatial motion vector `[w; v]` (rad/s, m/s, or their derivatives).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    pub w: Vector3<f64>,
    pub v: Vector3<f64>,
}

/// A spatial force vector `[n; f]` (N m, N).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Force {
    pub n: Vector3<f64>,
    pub f: Vector3<f64>,
}

impl Motion {
    pub const ZERO: Motion = Motion { w: Vector3::new(0.0, 0.0, 0.0), v: Vector3::new(0.0, 0.0, 0.0) };

    /// `self x m` (Featherstone's `crm(v) m`).
    #[inline]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion { w: self.w.cross(&m.w), v: self.w.cross(&m.v) + self.v.cross(&m.w) }
    }

    /// `self x* f` (Featherstone's `crf(v) f`).
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force { n: self.w.cross(&f.n) + self.v.cross(&f.f), f: self.w.cross(&f.f) }
    }

    #[inline]
    pub fn add(&self, o: &Motion) -> Motion {
        Motion { w: self.w + o.w, v: self.v + o.v }
    }

    #[inline]
    pub fn scale(&self, s: f64) -> Motion {
        Motion { w: self.w * s, v: self.v * s }
    }

    /// The power pairing `m . f`.
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.w.dot(&f.n) + self.v.dot(&f.f)
    }
}

impl Force {
    pub const ZERO: Force = Force { n: Vector3::new(0.0, 0.0, 0.0), f: Vector3::new(0.0, 0.0, 0.0) };

    #[inline]
    pub fn add(&self, o: &Force) -> Force {
        Force { n: self.n + o.n, f: self.f + o.f }
    }
}

/// A motion vector in the parent frame -> the same motion in the child frame (`X m`).
#[inline]
pub fn motion_to_child(x: &Pose, m: &Motion) -> Motion {
    let et = x.rot.transpose();
    Motion { w: et * m.w, v: et * (m.v + m.w.cross(&x.pos)) }
}

/// A force in the child frame -> the same force in the parent frame (`X^T f`).
#[inline]
pub fn force_to_parent(x: &Pose, f: &Force) -> Force {
    let fp = x.rot * f.f;
    Force { n: x.rot * f.n + x.pos.cross(&fp), f: fp }
}

/// A rigid body's spatial inertia in some frame: mass `m`, first moment `h = m c` (c the centre
/// of mass) and rotational inertia `i` about the frame origin (kg, kg m, kg m^2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidInertia {
    pub m: f64,
    pub h: Vector3<f64>,
    pub i: Matrix3<f64>,
}

impl RigidInertia {
    /// From mass, centre of mass and inertia about the centre of mass, all in the frame.
    pub fn from_com(m: f64, com: &Vector3<f64>, ic: &Matrix3<f64>) -> Self {
        let i = ic + (Matrix3::identity() * com.norm_squared() - com * com.transpose()) * m;
        RigidInertia { m, h: com * m, i }
    }

    /// `I v`: the momentum of the body moving with `v`.
    #[inline]
    pub fn mul_motion(&self, v: &Motion) -> Force {
        Force { n: self.i * v.w + self.h.cross(&v.v), f: v.v * self.m - self.h.cross(&v.w) }
    }

    /// The same body expressed in the parent frame of `x` (`X^T I X`).
    pub fn to_parent(&self, x: &Pose) -> RigidInertia {
        let r = &x.rot;
        let p = &x.pos;
        let h = r * self.h;
        let i_rot = r * self.i * r.transpose();
        // Shift the reference point from the child origin (at p) to the parent origin.
        let i = i_rot + (Matrix3::identity() * p.norm_squared() - p * p.transpose()) * self.m
            + Matrix3::identity() * (2.0 * p.dot(&h))
            - p * h.transpose()
            - h * p.transpose();
        RigidInertia { m: self.m, h: h + p * self.m, i }
    }

    #[inline]
    pub fn add(&self, o: &RigidInertia) -> RigidInertia {
        RigidInertia { m: self.m + o.m, h: self.h + o.h, i: self.i + o.i }
    }
}
