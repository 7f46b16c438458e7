//! Welding links into one rigid body (a composite rigid body): the masses add, the centre of
//! mass is the mass-weighted mean, and each link's inertia is rotated into the body's axes
//! (`R I R^T`) and then shifted by the parallel-axis theorem. An inertial is checked first: no
//! negative mass, a positive semi-definite tensor whose principal moments obey the triangle
//! inequality. A movable joint off the chain is welded at its lock, or at 0, or at its nearer
//! limit when 0 is outside its range ([`weld_value`]).

use super::error::ChainResult;
use super::limits::urdf_position_limits;
use super::pose::Pose;
use super::types::Body;
use super::urdf::{Ctx, TOL};
use nalgebra::{Matrix3, Vector3};
use rapier3d_urdf::urdf_rs;

/// Accumulates rigid bodies in one frame: mass, first moment `sum m c` and inertia about the
/// frame origin.
#[derive(Debug, Clone, Copy)]
pub(super) struct Composite {
    mass: f64,
    first_moment: Vector3<f64>,
    inertia_origin: Matrix3<f64>,
}

impl Composite {
    pub fn empty() -> Self {
        Composite { mass: 0.0, first_moment: Vector3::zeros(), inertia_origin: Matrix3::zeros() }
    }

    /// Adds a body of mass `m` whose centre of mass is at `c` and whose inertia about it is
    /// `ic`, both already expressed in this frame.
    pub fn add(&mut self, m: f64, c: Vector3<f64>, ic: Matrix3<f64>) {
        self.mass += m;
        self.first_moment += c * m;
        self.inertia_origin += ic + parallel_axis(m, &c);
    }

    pub fn body(&self, link: &str) -> Body {
        let (com, inertia) = if self.mass > TOL {
            let com = self.first_moment / self.mass;
            (com, self.inertia_origin - parallel_axis(self.mass, &com))
        } else {
            (Vector3::zeros(), self.inertia_origin)
        };
        Body { link: link.to_string(), mass: self.mass, com, inertia: (inertia + inertia.transpose()) * 0.5 }
    }
}

/// `m (|d|^2 I - d d^T)`: the inertia a point mass `m` at `d` adds about the origin.
fn parallel_axis(m: f64, d: &Vector3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * m
}

/// Welds a link's `<inertial>` into `acc`, the link frame being at `at` in `acc`'s frame.
pub(super) fn add_inertial(link: &urdf_rs::Link, at: &Pose, acc: &mut Composite, cx: &Ctx) -> ChainResult<()> {
    let i = &link.inertial;
    let m = i.mass.value;
    let elem = || format!("link '{}' <inertial>", link.name);
    if m < 0.0 {
        return Err(cx.invalid(elem(), format!("negative mass ({m} kg)")));
    }
    let t = &i.inertia;
    let local = Matrix3::new(t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz);
    let eig = local.symmetric_eigenvalues();
    let scale = local.abs().max().max(1.0);
    if eig.iter().any(|&e| e < -1e-12 * scale) {
        return Err(cx.invalid(
            elem(),
            format!("inertia is not positive semi-definite (ixx {} ixy {} ixz {} iyy {} iyz {} izz {})", t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz),
        ));
    }
    // A rigid body's principal moments obey the triangle inequality (each at most the sum of
    // the other two), as MuJoCo's compiler checks; a tensor that breaks it is no body's, and the
    // engine and the model then disagree about it.
    let (a, b, c) = (eig[0], eig[1], eig[2]);
    let slack = 1e-9 * scale;
    if a + b < c - slack || b + c < a - slack || a + c < b - slack {
        return Err(cx.invalid(
            elem(),
            format!(
                "inertia is not a rigid body's: its principal moments {a:e}, {b:e}, {c:e} break the triangle inequality (each must be at most the sum of the other two) (ixx {} ixy {} ixz {} iyy {} iyz {} izz {})",
                t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz
            ),
        ));
    }
    if m == 0.0 && local.abs().max() == 0.0 {
        return Ok(());
    }
    let frame = at.compose(&Pose::from_xyz_rpy(i.origin.xyz.0, i.origin.rpy.0));
    acc.add(m, frame.pos, frame.rot * local * frame.rot.transpose());
    Ok(())
}

/// The value a movable joint off the chain is welded at: its lock, or zero clamped into its
/// limits (with a notice when clamped).
pub(super) fn weld_value(j: &urdf_rs::Joint, lock: Option<f64>, notices: &mut Vec<String>) -> f64 {
    if let Some(v) = lock {
        return v;
    }
    if let Ok(Some((lo, hi))) = urdf_position_limits(j)
        && !(lo..=hi).contains(&0.0)
    {
        let v = 0.0f64.clamp(lo, hi);
        notices.push(format!("joint '{}' welded at {v} (0 is outside its limits [{lo}, {hi}])", j.name));
        return v;
    }
    0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_point_masses_weld_into_their_centre_and_its_inertia() {
        // 1 kg at x = 1 and 3 kg at x = -1, no inertia of their own: by hand, 4 kg at x = -0.5,
        // and about that point Iyy = Izz = 1 (1.5)^2 + 3 (0.5)^2 = 3, Ixx = 0.
        let mut c = Composite::empty();
        c.add(1.0, Vector3::new(1.0, 0.0, 0.0), Matrix3::zeros());
        c.add(3.0, Vector3::new(-1.0, 0.0, 0.0), Matrix3::zeros());
        let b = c.body("l");
        assert_eq!(b.mass, 4.0);
        assert!((b.com - Vector3::new(-0.5, 0.0, 0.0)).norm() < 1e-15, "{}", b.com);
        assert!((b.inertia - Matrix3::from_diagonal(&Vector3::new(0.0, 3.0, 3.0))).norm() < 1e-12, "{}", b.inertia);
    }

    #[test]
    fn a_body_of_at_most_the_tolerance_is_massless_and_has_no_centre() {
        // A mass of exactly TOL at x = 1 has no centre of mass (the zero vector, as for no mass
        // at all), and keeps the inertia it was given about the frame's origin.
        let mut c = Composite::empty();
        c.add(TOL, Vector3::new(1.0, 0.0, 0.0), Matrix3::zeros());
        let b = c.body("l");
        assert_eq!(b.com, Vector3::zeros());
        assert_eq!(b.inertia, Matrix3::from_diagonal(&Vector3::new(0.0, TOL, TOL)));
        assert_eq!(Composite::empty().body("l").com, Vector3::zeros());
    }

    /// A link of 1 kg with inertia tensor `(ixx, iyy, izz, ixy)` (the others 0).
    fn link(ixx: f64, iyy: f64, izz: f64, ixy: f64) -> urdf_rs::Link {
        link_of(1.0, ixx, iyy, izz, ixy)
    }

    /// A link of `m` kg, its centre of mass at x = 1, with inertia tensor `(ixx, iyy, izz, ixy)`.
    fn link_of(m: f64, ixx: f64, iyy: f64, izz: f64, ixy: f64) -> urdf_rs::Link {
        let xml = format!(
            r#"<robot name="r"><link name="l"><inertial><origin xyz="1 0 0"/><mass value="{m}"/><inertia ixx="{ixx}" iyy="{iyy}" izz="{izz}" ixy="{ixy}" ixz="0" iyz="0"/></inertial></link></robot>"#
        );
        urdf_rs::read_from_string(&xml).unwrap().links.remove(0)
    }

    #[test]
    fn a_point_mass_and_a_massless_inertia_each_weld_in() {
        // 2 kg at x = 1 with no inertia of its own: the mass and its centre kept, and about it
        // no inertia (parallel axis undone).
        let b = weld(&link_of(2.0, 0.0, 0.0, 0.0, 0.0)).unwrap().body("l");
        assert_eq!(b.mass, 2.0);
        assert!((b.com - Vector3::new(1.0, 0.0, 0.0)).norm() < 1e-15 && b.inertia.norm() < 1e-12, "{b:?}");
        // No mass, an inertia of 1 on each axis: the inertia kept.
        let b = weld(&link_of(0.0, 1.0, 1.0, 1.0, 0.0)).unwrap().body("l");
        assert_eq!((b.mass, b.inertia), (0.0, Matrix3::identity()));
        // Neither: nothing welded in.
        let b = weld(&link_of(0.0, 0.0, 0.0, 0.0, 0.0)).unwrap().body("l");
        assert_eq!((b.mass, b.inertia), (0.0, Matrix3::zeros()));
    }

    fn weld(l: &urdf_rs::Link) -> ChainResult<Composite> {
        let mut acc = Composite::empty();
        add_inertial(l, &Pose::from_xyz_rpy([0.0; 3], [0.0; 3]), &mut acc, &Ctx { file: "f.urdf" })?;
        Ok(acc)
    }

    #[test]
    fn a_tensor_with_a_negative_moment_is_named_not_positive_semi_definite() {
        // ixy = 5 with ixx = iyy = 1e-4: moments 1e-4 -+ 5, one negative (it breaks the triangle
        // inequality too; the first reason given is the sign).
        let e = weld(&link(1e-4, 1e-4, 1e-4, 5.0)).expect_err("refused").to_string();
        assert!(e.contains("link 'l' <inertial>") && e.contains("not positive semi-definite"), "{e}");
    }

    #[test]
    fn a_negative_moment_within_roundoff_of_the_tensors_scale_is_accepted() {
        // The tolerance is 1e-12 of the largest entry (at least 1): at entries of 100 a moment
        // of -1e-11 is roundoff (the bound is -1e-10); at entries of at most 1, a moment of
        // exactly -1e-12 is still accepted, and -2e-12 is not.
        assert!(weld(&link(100.0, 100.0, -1e-11, 0.0)).is_ok());
        assert!(weld(&link(0.5, 0.5, -1e-12, 0.0)).is_ok());
        let e = weld(&link(0.5, 0.5, -2e-12, 0.0)).expect_err("refused").to_string();
        assert!(e.contains("not positive semi-definite"), "{e}");
    }

    #[test]
    fn moments_that_break_the_triangle_inequality_beyond_roundoff_are_refused() {
        // 1 + 1 < 3: no rigid body's, whichever axis has the large moment.
        for (ixx, iyy, izz) in [(1.0, 1.0, 3.0), (1.0, 3.0, 1.0), (3.0, 1.0, 1.0)] {
            let e = weld(&link(ixx, iyy, izz, 0.0)).expect_err("refused").to_string();
            assert!(e.contains("break the triangle inequality"), "({ixx}, {iyy}, {izz}): {e}");
        }
        // The slack is 1e-9 of the largest entry (at least 1): at entries of 100, izz = 200 + 1e-8
        // is within it (1e-7), 200 + 1e-6 is not.
        assert!(weld(&link(100.0, 100.0, 200.0 + 1e-8, 0.0)).is_ok());
        assert!(weld(&link(100.0, 100.0, 200.0 + 1e-6, 0.0)).is_err());
    }
}
