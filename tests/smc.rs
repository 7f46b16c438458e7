//! Closed-loop SMC (eq. 13 with zeta_hat = 0) on the frictionless, noiseless uniform arm: the
//! nominal model is then exact, and the tracking error must be below 0.01 rad on both joints
//! after 3 s. Also: the controller's torque decomposes as documented.

mod common;
use armlab::controller::{sliding_law, ControlOutput, Measurement, Nominal, SlidingGains};
use armlab::joints::PerJoint;
use armlab::model::ArmParams;
use armlab::plant::PlantKind;
use armlab::reference::PaperReference;
use armlab::run::{run_full, LogOptions};
use armlab::scenario::Scenario;
use common::urdf_path;
use nalgebra::{DVector, Vector2};

/// A two-entry DVector as the closed form's `Vector2`.
fn v2(d: &DVector<f64>) -> Vector2<f64> {
    Vector2::new(d[0], d[1])
}

#[test]
fn smc_tracks_the_ideal_arm_within_a_centiradian_after_three_seconds() {
    for plant in [PlantKind::Rapier, PlantKind::Analytic] {
        let s = Scenario {
            urdf: urdf_path("two_link_ideal.urdf"),
            disturbance: Some(PerJoint::all(0.0)),
            plant,
            ..Scenario::default()
        };
        let out = run_full(&s, &LogOptions::default()).unwrap();
        assert!(out.report.failure.is_none());
        let worst = out
            .tape
            .records()
            .filter(|r| r.t >= 3.0)
            .map(|r| r.error().abs().max())
            .fold(0.0, f64::max);
        println!("{:?}: max |e| after 3 s = {worst:.2e} rad", plant);
        assert!(worst <= 0.01, "{plant:?}: |e| reached {worst:.3e} rad after 3 s");
        // It did have to work: the initial error is pi/6 on joint 1.
        assert!(out.tape.get(0).error()[0].abs() > 0.5);
    }
}

#[test]
fn sliding_law_terms_add_up_and_cancel_the_nominal_dynamics() {
    let p = ArmParams::paper();
    let g = SlidingGains::default().resolve(2).unwrap();
    let r = PaperReference::default().at(1.3);
    let m = Measurement { t: 1.3, q: &r.q + DVector::from_column_slice(&[0.01, -0.02]), qd: &r.qd + DVector::from_column_slice(&[-0.1, 0.05]) };
    let mut out = ControlOutput::zeros(2);
    sliding_law(&mut Nominal::paper(p, 2).unwrap(), &g, &m, &r, &DVector::zeros(2), &mut out);
    assert!((&out.tau - &out.tau_nominal - &out.tau_switching).norm() < 1e-12);
    // Applied to the nominal model itself, the closed loop gives S' = -k sat(S/delta) exactly
    // (Theorem 1 with zeta = zeta_hat = 0): q'' = q_d'' - beta e' - k sat(S/delta).
    let qdd = p.forward_dynamics(&v2(&m.q), &v2(&m.qd), &v2(&out.tau)).unwrap();
    let beta = v2(&g.beta);
    let sdot = qdd - v2(&r.qdd) + beta.component_mul(&v2(&out.de));
    for j in 0..2 {
        let expect = -g.k[j] * (out.s[j] / g.delta).clamp(-1.0, 1.0);
        assert!((sdot[j] - expect).abs() < 1e-9, "joint {j}: S' = {} expected {expect}", sdot[j]);
    }
}
