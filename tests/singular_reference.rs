//! The default reference keeps away from aligned joint axes (issue 22, item 6). At its range
//! centres the 7-joint Panda has joint 2 at 0, which puts joints 1 and 3 on one line; the rule
//! of src/singular.rs moves joint 2's centre by min(2 a, h - a) = min(2 x 0.5, 1.7628 - 0.5) =
//! 1.0 rad towards its upper limit. Checked against an independent Jacobian: central
//! differences of the log's forward kinematics (core/src/kinematics.rs, the URDF composed joint by
//! joint as Foxglove does), not the dynamics' frames the rule uses.

mod common;

use armlab::arm::Arm;
use armlab::joints::PerJoint;
use armlab::reference::{Reference, Sines};
use armlab::run::Setup;
use armlab::scenario::{ControllerKind, Scenario};
use nalgebra::{DMatrix, DVector};

fn setup(name: &str, reference: Option<Reference>) -> Setup {
    let s = Scenario { urdf: common::urdf_path(name), controller: ControllerKind::Smc, duration: 1.0, reference, ..Scenario::default() };
    Setup::from_scenario(&s).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The tip's 6 x n Jacobian by central differences of the log's kinematics: linear velocity of
/// the tip link's origin, then angular velocity (from R(q + h) R(q - h)^T).
fn fd_jacobian(arm: &Arm, q: &[f64]) -> DMatrix<f64> {
    let k = arm.kinematics();
    let h = 1e-6;
    let n = q.len();
    let mut j = DMatrix::zeros(6, n);
    for i in 0..n {
        let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
        qp[i] += h;
        qm[i] -= h;
        let (p, m) = (k.tip_pose(&qp), k.tip_pose(&qm));
        let v = (p.translation.vector - m.translation.vector) / (2.0 * h);
        let w = (p.rotation * m.rotation.inverse()).scaled_axis() / (2.0 * h);
        for r in 0..3 {
            j[(r, i)] = v[r];
            j[(r + 3, i)] = w[r];
        }
    }
    j
}

fn sigma_min(j: &DMatrix<f64>) -> f64 {
    j.clone().singular_values().iter().copied().fold(f64::INFINITY, f64::min)
}

#[test]
fn the_pandas_joint_2_centre_moves_off_the_alignment_of_joints_1_and_3() {
    let s = setup("arms/panda.urdf", None);
    let c = s.trajectory.center();
    // Range centres (lower + upper) / 2 from the URDF, joint 2 moved by the rule to 1.0; then
    // gravity's share of its effort (53% there) moves it on, further from the alignment, to
    // where it is 50% (src/static_torque.rs; tests/static_torque.rs checks that rule).
    let expected = [0.0, 1.0, 0.0, 0.5 * (-3.0718 - 0.0698), 0.0, 0.5 * (-0.0175 + 3.7525), 0.0];
    for (i, (a, b)) in c.iter().zip(expected).enumerate() {
        if i == 1 {
            assert!(*a > 1.1 && *a < 1.2, "joint 2: centre {a}, expected 1.0 then moved on by gravity's share to 1.15");
        } else {
            assert!((a - b).abs() < 1e-12, "joint {}: centre {a}, expected {b}", i + 1);
        }
    }
    // The old centre is singular: joints 1 and 3 give the same twist (equal Jacobian columns),
    // and the smallest singular value is 0; at the new one the columns differ and it is not.
    let mut old = c.as_slice().to_vec();
    old[1] = 0.0;
    let (j_old, j_new) = (fd_jacobian(&s.arm, &old), fd_jacobian(&s.arm, c.as_slice()));
    assert!((j_old.column(0) - j_old.column(2)).amax() < 1e-6, "{j_old}");
    assert!((j_new.column(0) - j_new.column(2)).amax() > 0.1, "{j_new}");
    // The pair's two columns: rank 1 before (smallest singular value 0), rank 2 after.
    let pair = |j: &DMatrix<f64>| sigma_min(&j.select_columns(&[0, 2]));
    let (before, after) = (pair(&j_old), pair(&j_new));
    assert!(before < 1e-6 && after > 0.1, "sigma_min {before} -> {after}");
    eprintln!("the pair's Jacobian columns by central differences: smallest singular value {before:.3e} -> {after:.4}");
    // The run says what moved, with the centres and the conditioning before and after.
    let n = s.reference_notices.first().map(String::as_str).expect("a notice");
    for word in ["'panda_joint1' and 'panda_joint3' are collinear", "'panda_joint2' moved 0.0000 -> 1.0000", "smallest singular value 0.0000 -> ", "condition number"] {
        assert!(n.contains(word), "the notice lacks {word}: {n}");
    }
    // The resolved scenario records the moved centre, so a rerun starts there too.
    let Some(Reference::Sines(r)) = &s.scenario().reference else { panic!("sines") };
    assert_eq!(r.center.as_ref().unwrap().values()[1], c[1]);
    let gravity = s.reference_notices.get(1).expect("the gravity rule's notice");
    assert!(gravity.contains("the centre of 'panda_joint2' moved 1.0000 -> 1.15"), "{gravity}");
    // The initial state is the (moved) centre.
    assert_eq!(s.initial.q, c);
}

#[test]
fn arms_without_aligned_axes_keep_their_range_centres() {
    // three_link: three parallel axes on different lines; ur5: no two axes on one line at 0.
    for (name, n) in [("arms/three_link.urdf", 3), ("arms/ur5.urdf", 6)] {
        let s = setup(name, None);
        let ranges: Vec<f64> = s.arm.limits().iter().map(|l| l.map_or(0.0, |(lo, hi)| 0.5 * (lo + hi))).collect();
        assert_eq!(s.trajectory.center(), DVector::from_vec(ranges), "{name}");
        assert_eq!(s.trajectory.center().len(), n);
        assert!(s.reference_notices.is_empty() && s.reference_warnings.is_empty(), "{name}: {:?} {:?}", s.reference_notices, s.reference_warnings);
    }
}

#[test]
fn given_centres_on_an_alignment_are_kept_with_a_warning() {
    let given = vec![0.0, 0.0, 0.0, -1.5, 0.0, 1.8675, 0.0];
    let r = Reference::Sines(Sines { center: Some(PerJoint::each(given.clone())), ..Sines::default() });
    let s = setup("arms/panda.urdf", Some(r));
    assert_eq!(s.trajectory.center().as_slice(), given.as_slice());
    let n = s.reference_warnings.first().map(String::as_str).expect("a warning");
    assert!(s.reference_notices.is_empty(), "{:?}", s.reference_notices);
    assert!(n.contains("'panda_joint1' and 'panda_joint3' are collinear at the reference's given centres"), "{n}");
}

#[test]
fn a_partial_reference_without_centres_still_moves_them_off_the_alignment() {
    // Only amplitudes given (a reference without `center`): the centres are still the arm's
    // defaults, so the rule applies to them as to no reference at all: joint 2 moves by
    // min(2 a, h - a) = min(2 x 0.2, 1.7628 - 0.2) = 0.4 rad.
    let r = Reference::Sines(Sines { amplitude: Some(PerJoint::all(0.2)), ..Sines::default() });
    let s = setup("arms/panda.urdf", Some(r));
    let c = s.trajectory.center();
    assert!((c[1] - 0.4).abs() < 1e-12, "joint 2's centre {} (the singular 0 kept?)", c[1]);
    let n = s.reference_notices.first().map(String::as_str).expect("a notice");
    assert!(n.contains("'panda_joint2' moved 0.0000 -> "), "{n}");
}
