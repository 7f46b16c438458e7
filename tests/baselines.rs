//! The baselines of CONTROL.md section 9, each against a hand computation: computed torque's
//! error follows the critically damped closed form on an exactly modelled arm; PID's torque is
//! `G_n - Kp e - Ki int(e) - Kd e'` and its integral is frozen while the command is clipped;
//! super-twisting's switching term is `M_n (-k1 |S|^(1/2) sign S + v)` with `v' = -k2 sign S`;
//! the documented default gains are the stated rules.
// Expected values are written out by hand, per joint.
#![allow(clippy::needless_range_loop)]

mod common;
use armlab::controller::{ControlOutput, Controller, Measurement, Nominal, Pid, PidGains, Stsmc, StsmcGains};
use armlab::joints::PerJoint;
use armlab::model::ArmParams;
use armlab::plant::PlantKind;
use armlab::reference::{PaperReference, RefPoint};
use armlab::run::{LogOptions, Setup};
use armlab::execute::run_full;
use armlab::scenario::{ControllerKind, InitialState, Scenario};
use nalgebra::{DVector, Vector2};
use std::f64::consts::PI;

/// The paper's nominal model as a controller's.
fn paper_nominal() -> Nominal {
    Nominal::paper(ArmParams::paper(), 2).unwrap()
}

/// A two-entry vector of the new API.
fn dv(a: f64, b: f64) -> DVector<f64> {
    DVector::from_column_slice(&[a, b])
}

/// A two-entry DVector as the closed form's `Vector2`.
fn v2(d: &DVector<f64>) -> Vector2<f64> {
    Vector2::new(d[0], d[1])
}

/// A per-joint gain as the two values it resolves to on the paper arm.
fn two(g: &Option<PerJoint>) -> Vec<f64> {
    g.as_ref().expect("gain resolved").for_joints(2, "gain").unwrap().values().to_vec()
}

#[test]
fn ctc_error_follows_the_critically_damped_closed_form_on_an_exact_model() {
    // Ideal arm (no friction) on the analytic plant = the nominal model exactly; no disturbance;
    // start on the reference with e0 = (0.05, -0.05), e0' = 0. Then e'' + 2w e' + w^2 e = 0:
    // e(t) = e0 (1 + w t) exp(-w t), with w = 10 rad/s.
    let r0 = PaperReference::default().at(0.0);
    let e0 = [0.05, -0.05];
    let s = Scenario {
        urdf: common::urdf_path("two_link_ideal.urdf"),
        plant: PlantKind::Analytic,
        controller: ControllerKind::Ctc,
        duration: 0.6,
        disturbance: Some(PerJoint::all(0.0)),
        initial: InitialState { q: Some(PerJoint::each([r0.q[0] + e0[0], r0.q[1] + e0[1]])), qd: PerJoint::each([r0.qd[0], r0.qd[1]]) },
        ..Scenario::default()
    };
    assert_eq!(s.ctc.omega.for_joints(2, "ctc.omega").unwrap().values(), &[10.0, 10.0]);
    let out = run_full(&s, &LogOptions::default()).unwrap();
    let w = 10.0;
    let mut worst = 0.0f64;
    for r in out.tape.records() {
        assert!(!r.saturated[0] && !r.saturated[1], "t = {}: saturated", r.t);
        for j in 0..2 {
            let want = e0[j] * (1.0 + w * r.t) * (-w * r.t).exp();
            worst = worst.max((r.error()[j] - want).abs());
        }
    }
    println!("worst deviation from the closed form over 0.6 s: {worst:.2e} rad");
    // The zero-order hold at dt = 1 ms (w dt = 0.01) perturbs the closed form by ~1% of e0.
    assert!(worst < 1e-3, "CTC error departs from the closed form by {worst} rad");
    // And it is not trivially small: at t = 0.1 s the closed form is 0.05 * 2 / e = 0.0368.
    let at = &out.tape.get(100);
    assert!((at.error()[0] - 0.05 * 2.0 * (-1.0f64).exp()).abs() < 1e-3, "e1(0.1) = {}", at.error()[0]);
}

#[test]
fn pid_default_gains_are_the_stated_pole_placement() {
    // m = M_n(q2 = 0) diagonal: 1/12 + 1/4 + 1/12 + 1 + 1/4 + 2 * 0.5 = 8/3 and 1/12 + 1/4 = 1/3;
    // w = 5: Kp = 3 m w^2, Ki = m w^3, Kd = 3 m w. The defaults are absent until placed on the
    // nominal inertia at the reference's centre q_c = (pi/2, 0) (M_n depends on q2 only).
    assert_eq!(PidGains::default(), PidGains { kp: None, ki: None, kd: None });
    let m = [8.0 / 3.0, 1.0 / 3.0];
    let placed = PidGains::default().resolve(&mut paper_nominal(), &dv(PI / 2.0, 0.0));
    // And a run of the paper scenario records the same placement in its resolved scenario.
    let s = Scenario { controller: ControllerKind::Pid, ..Scenario::default() };
    let recorded = Setup::from_scenario(&s).unwrap().scenario().pid;
    for g in [&placed, &recorded] {
        let (kp, ki, kd) = (two(&g.kp), two(&g.ki), two(&g.kd));
        for j in 0..2 {
            assert!((kp[j] - 75.0 * m[j]).abs() < 1e-9, "kp {kp:?}");
            assert!((ki[j] - 125.0 * m[j]).abs() < 1e-9, "ki {ki:?}");
            assert!((kd[j] - 15.0 * m[j]).abs() < 1e-9, "kd {kd:?}");
        }
    }
}

#[test]
fn pid_torque_formula_and_conditional_integration() {
    let p = ArmParams::paper();
    let gains = PidGains { kp: Some(PerJoint::each([10.0, 20.0])), ki: Some(PerJoint::each([100.0, 200.0])), kd: Some(PerJoint::each([1.0, 2.0])) };
    let mut c = Pid::new(Nominal::paper(p, 2).unwrap(), &gains, &dv(PI / 2.0, 0.0), 0.01).unwrap();
    // q = 0 (arm horizontal), q' = (0.5, 0); reference (-0.1, 0.2) at rest: e = (0.1, -0.2), e' = (0.5, 0).
    let m = Measurement { t: 0.0, q: DVector::zeros(2), qd: dv(0.5, 0.0) };
    let r = RefPoint { q: dv(-0.1, 0.2), qd: DVector::zeros(2), qdd: DVector::zeros(2) };
    // G_n(0) = ((m1 lc1 + m2 l1) g + m2 lc2 g, m2 lc2 g) = (2 * 9.81, 0.5 * 9.81).
    let g = [2.0 * 9.81, 0.5 * 9.81];
    let mut out = ControlOutput::zeros(2);
    c.control(&m, &r, &mut out);
    assert!((out.tau[0] - (g[0] - 10.0 * 0.1 - 1.0 * 0.5)).abs() < 1e-12, "{}", out.tau[0]);
    assert!((out.tau[1] - (g[1] + 20.0 * 0.2)).abs() < 1e-12, "{}", out.tau[1]);
    // Three unclipped steps: int(e) = 3 * 0.01 * e = (0.003, -0.006).
    for _ in 0..3 {
        let mut out = ControlOutput::zeros(2);
        c.control(&m, &r, &mut out);
        c.observe(&m, &out.tau, &m);
    }
    assert!((c.integral() - dv(0.003, -0.006)).norm() < 1e-15, "{}", c.integral());
    let mut out = ControlOutput::zeros(2);
    c.control(&m, &r, &mut out);
    assert!((out.tau[0] - (g[0] - 1.0 - 0.5 - 100.0 * 0.003)).abs() < 1e-12);
    assert!((out.tau[1] - (g[1] + 4.0 + 200.0 * 0.006)).abs() < 1e-12);
    // Joint 1 clipped (applied less than commanded): its integral is frozen, joint 2's is not.
    let applied = dv(out.tau[0] - 5.0, out.tau[1]);
    c.observe(&m, &applied, &m);
    assert!((c.integral() - dv(0.003, -0.008)).norm() < 1e-15, "{}", c.integral());
    c.reset();
    assert_eq!(c.integral(), &DVector::<f64>::zeros(2));
}

#[test]
fn stsmc_gains_and_switching_term() {
    // Default L = 10: k1 = 1.5 sqrt(10) = 4.743416, k2 = 11.
    let st = StsmcGains::default();
    let (k1, k2) = st.k1_k2(2).unwrap();
    assert!((k1[0] - 4.743416490252569).abs() < 1e-12 && (k2[1] - 11.0).abs() < 1e-12);
    let p = ArmParams::paper();
    let gains = armlab::controller::SlidingGains::default().resolve(2).unwrap();
    let dt = 0.001;
    let mut c = Stsmc::new(Nominal::paper(p, 2).unwrap(), &gains, &st, dt).unwrap();
    // q = (0, 0), q' = 0; reference (-0.008, 0.018) at rest: e = (0.008, -0.018), e' = 0,
    // S = 5 e = (0.04, -0.09), |S|^(1/2) = (0.2, 0.3).
    let m = Measurement { t: 0.0, q: DVector::zeros(2), qd: DVector::zeros(2) };
    let r = RefPoint { q: dv(-0.008, 0.018), qd: DVector::zeros(2), qdd: DVector::zeros(2) };
    let mut out = ControlOutput::zeros(2);
    c.control(&m, &r, &mut out);
    assert!((v2(&out.s) - Vector2::new(0.04, -0.09)).norm() < 1e-12);
    let mn = p.mass_matrix(&v2(&m.q));
    let want = mn * Vector2::new(-k1[0] * 0.2, k1[1] * 0.3);
    assert!((v2(&out.tau_switching) - want).norm() < 1e-12, "{} vs {}", out.tau_switching, want);
    // Equivalent control: M_n (-f_n) = G_n at rest (beta e' = 0, q''_d = 0).
    assert!((v2(&out.tau_nominal) - p.gravity(&v2(&m.q))).norm() < 1e-9);
    // v' = -k2 sign(S): after one step v = (-11 dt, +11 dt).
    c.observe(&m, &out.tau, &m);
    assert!((v2(c.v()) - Vector2::new(-11.0 * dt, 11.0 * dt)).norm() < 1e-15, "{}", c.v());
    let mut out2 = ControlOutput::zeros(2);
    c.control(&m, &r, &mut out2);
    let want2 = mn * Vector2::new(-k1[0] * 0.2 - 11.0 * dt, k1[1] * 0.3 + 11.0 * dt);
    assert!((v2(&out2.tau_switching) - want2).norm() < 1e-12);
}

#[test]
fn baseline_gains_are_in_the_scenario_toml() {
    let s = Scenario::from_toml_str("controller = \"pid\"\n[pid]\nkp = [1.0, 2.0]\n[ctc]\nomega = [3.0, 4.0]\n[stsmc]\nl = [5.0, 6.0]\n", "t.toml").unwrap();
    assert_eq!(s.controller, ControllerKind::Pid);
    assert_eq!(s.pid.kp, Some(PerJoint::each([1.0, 2.0])));
    assert_eq!(s.pid.ki, PidGains::default().ki, "absent fields keep their defaults");
    assert_eq!(s.ctc.omega, PerJoint::each([3.0, 4.0]));
    assert_eq!(s.stsmc.l, PerJoint::each([5.0, 6.0]));
    // The absent PID gains are then placed (Ki = 125 m_i), the given one kept.
    let resolved = Setup::from_scenario(&s).unwrap().scenario().pid;
    assert_eq!(two(&resolved.kp), vec![1.0, 2.0]);
    let ki = two(&resolved.ki);
    assert!((ki[0] - 125.0 * 8.0 / 3.0).abs() < 1e-9 && (ki[1] - 125.0 / 3.0).abs() < 1e-9, "ki {ki:?}");
    for (text, field) in [("[ctc]\nomega = [0.0, 1.0]\n", "ctc.omega[0]"), ("[pid]\nki = [1.0, -1.0]\n", "pid.ki[1]"), ("[stsmc]\nl = [-1.0, 1.0]\n", "stsmc.l[0]")] {
        let e = Scenario::from_toml_str(text, "bad.toml").unwrap_err().to_string();
        assert!(e.contains(field), "{text}: {e}");
    }
}
