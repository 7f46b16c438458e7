//! Closed-loop SMC (eq. 13 with zeta_hat = 0) on the frictionless, noiseless uniform arm: the
//! nominal model is then exact, and the tracking error must be below 0.01 rad on both joints
//! after 3 s. Also: the sliding law's terms against a hand computation from the paper's printed
//! entries, and on the nominal model itself it gives S' = -k sat(S/delta).

mod common;
use armlab::controller::{sliding_law, ControlOutput, Measurement, Nominal, SlidingGains};
use armlab::joints::PerJoint;
use armlab::model::ArmParams;
use armlab::plant::PlantKind;
use armlab::reference::PaperReference;
use armlab::run::LogOptions;
use armlab::execute::run_full;
use armlab::scenario::Scenario;
use common::urdf_path;
use nalgebra::{DVector, Matrix2, Vector2};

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
        // And within 1.5x what it measured on this revision (9.85e-5 rad on the engine, 9.82e-5
        // on the analytic plant), so that a defect far inside the centiradian still fails.
        let measured = if plant == PlantKind::Rapier { 9.85e-5 } else { 9.82e-5 };
        assert!(worst <= 1.5 * measured, "{plant:?}: |e| reached {worst:.3e} rad after 3 s (measured {measured:.2e}, bound {:.3e})", 1.5 * measured);
        // It did have to work: the initial error is pi/6 on joint 1.
        assert!(out.tape.get(0).error()[0].abs() > 0.5);
    }
}

#[test]
fn sliding_law_terms_add_up_and_cancel_the_nominal_dynamics() {
    let p = ArmParams::paper();
    let g = SlidingGains::default().resolve(2).unwrap();
    let r = PaperReference::default().at(1.3);
    let m = Measurement { t: 1.3, q: &r.q + DVector::from_column_slice(&[0.004, -0.02]), qd: &r.qd + DVector::from_column_slice(&[-0.01, 0.03]) };
    let mut out = ControlOutput::zeros(2);
    sliding_law(&mut Nominal::paper(p, 2).unwrap(), &g, &m, &r, &DVector::zeros(2), &mut out);
    // Each term by hand, from the paper's printed entries (m = l = 1, g = 9.81; section 2, with
    // the M11 reading), not from the model's code: with zeta_hat = 0 and f_n = -M^-1 (Vm q' + G),
    // tau_nominal = M (q_d'' - beta e') + Vm q' + G and tau_switching = -M k sat(S/delta).
    let (q, qd) = (v2(&m.q), v2(&m.qd));
    let (c2, s2) = (q[1].cos(), q[1].sin());
    let mm = Matrix2::new(1.0 / 3.0 + 4.0 / 3.0 + c2, 1.0 / 3.0 + c2 / 2.0, 1.0 / 3.0 + c2 / 2.0, 1.0 / 3.0);
    let vm = Matrix2::new(-0.5 * qd[1] * s2, -0.5 * (qd[0] + qd[1]) * s2, 0.5 * qd[0] * s2, 0.0);
    let gv = Vector2::new(9.81 * q[0].cos() + 9.81 / 2.0 * q[0].cos() + 9.81 / 2.0 * (q[0] + q[1]).cos(), 9.81 / 2.0 * (q[0] + q[1]).cos());
    let (e, de) = (q - v2(&r.q), qd - v2(&r.qd));
    let (beta, k) = (v2(&g.beta), v2(&g.k));
    let sv = de + beta.component_mul(&e);
    let want_nominal = mm * (v2(&r.qdd) - beta.component_mul(&de)) + vm * qd + gv;
    let want_switching = -(mm * Vector2::from_fn(|j, _| k[j] * (sv[j] / g.delta).clamp(-1.0, 1.0)));
    assert!((v2(&out.s) - sv).norm() < 1e-12, "S = {} by hand {sv}", out.s);
    assert!((v2(&out.tau_nominal) - want_nominal).norm() < 1e-9, "tau_nominal {} by hand {want_nominal}", out.tau_nominal);
    assert!((v2(&out.tau_switching) - want_switching).norm() < 1e-9, "tau_switching {} by hand {want_switching}", out.tau_switching);
    assert!((v2(&out.tau) - want_nominal - want_switching).norm() < 1e-9, "tau {} by hand {}", out.tau, want_nominal + want_switching);
    // The state is inside the boundary layer on one joint and outside on the other, so both
    // branches of sat are taken.
    assert!(sv.iter().any(|x| x.abs() < g.delta) && sv.iter().any(|x| x.abs() > g.delta), "S = {sv}");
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
