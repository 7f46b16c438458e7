//! [`armlab::ArmDynamics`] on the paper's arm equals the closed form worked by hand from its
//! URDF's inertials (two uniform rods: m = 1 kg, l = 1 m, centre of mass at l/2, I = 1/12
//! kg m^2 about the joint axis through it; CONTROL.md's M(q) with these values):
//! `M11 = 5/3 + cos q2`, `M12 = 1/3 + cos q2 / 2`, `M22 = 1/3`;
//! `G1 = g (1.5 cos q1 + 0.5 cos(q1 + q2))`, `G2 = 0.5 g cos(q1 + q2)`;
//! bias = `G + (-h (2 q1' q2' + q2'^2), h q1'^2)`, `h = m2 l1 lc2 sin q2 = 0.5 sin q2`.
//! Bad states are named errors, never panics.

use armlab::{ArmDynamics, Error};
use std::path::PathBuf;

const G: f64 = 9.81;

fn paper_arm() -> ArmDynamics {
    ArmDynamics::load(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("urdf/two_link.urdf"), None, &[]).unwrap()
}

#[test]
fn the_paper_arm_has_the_hand_closed_form() {
    let mut arm = paper_arm();
    assert_eq!(arm.dof(), 2);
    assert_eq!(arm.joint_names(), ["joint1", "joint2"]);
    assert_eq!(arm.effort_limits(), [100.0, 100.0]);
    for (q1, q2, qd1, qd2) in [(0.0, 0.0, 0.0, 0.0), (0.3, -1.1, 0.7, -2.0), (-2.0, 2.5, -1.5, 0.4)] {
        let m = arm.mass_matrix(&[q1, q2]).unwrap();
        let want = [[5.0 / 3.0 + q2.cos(), 1.0 / 3.0 + 0.5 * q2.cos()], [1.0 / 3.0 + 0.5 * q2.cos(), 1.0 / 3.0]];
        for i in 0..2 {
            for j in 0..2 {
                assert!((m[(i, j)] - want[i][j]).abs() < 1e-12, "M({q1}, {q2})[{i}{j}] = {} vs {}", m[(i, j)], want[i][j]);
            }
        }
        let g = arm.gravity(&[q1, q2]).unwrap();
        let gw = [G * (1.5 * q1.cos() + 0.5 * (q1 + q2).cos()), 0.5 * G * (q1 + q2).cos()];
        let b = arm.bias(&[q1, q2], &[qd1, qd2]).unwrap();
        let h = 0.5 * q2.sin();
        let bw = [gw[0] - h * (2.0 * qd1 * qd2 + qd2 * qd2), gw[1] + h * qd1 * qd1];
        for i in 0..2 {
            assert!((g[i] - gw[i]).abs() < 1e-12, "G[{i}] = {} vs {}", g[i], gw[i]);
            assert!((b[i] - bw[i]).abs() < 1e-12, "bias[{i}] = {} vs {}", b[i], bw[i]);
        }
    }
}

#[test]
fn bad_states_are_named_errors() {
    let mut arm = paper_arm();
    match arm.mass_matrix(&[0.0]) {
        Err(Error::InvalidParameter { field, value, .. }) => assert_eq!((field.as_str(), value.as_str()), ("q", "1 values")),
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
    match arm.bias(&[0.0, 0.0], &[0.0, f64::INFINITY]) {
        Err(e @ Error::InvalidParameter { .. }) => assert!(e.to_string().contains("joint 'joint2'"), "{e}"),
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
    match ArmDynamics::load(&PathBuf::from("no/such/arm.urdf"), None, &[]) {
        Err(Error::Io { error, .. }) => assert_eq!(error.kind(), std::io::ErrorKind::NotFound),
        other => panic!("expected a not-found error, got {other:?}"),
    }
}
