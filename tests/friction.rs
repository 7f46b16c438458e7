//! The URDF's `<dynamics damping friction>` reach the engine (rapier3d-urdf ignores them), and
//! rapier's default 0.1 damping per angular DoF does not leak in: by the engine's own vectors,
//! and by behaviour (damped motion matches the damped analytic model; stiction holds a torque
//! below the dry-friction level). The engine is each arm's chain built as the paper's preset
//! builds it (`EngineConfig::default()`); the model is RK4 of the paper's closed form with the
//! damping written here by hand (`common::ClosedForm`).

mod common;
use armlab::model::ArmParams;
use armlab::plant::{JointState, Plant};
use common::{arm, paper_text, ClosedForm, Engine2};
use nalgebra::{DVector, Vector2};

/// A two-entry vector of the new API.
fn dv(a: f64, b: f64) -> DVector<f64> {
    DVector::from_column_slice(&[a, b])
}

/// A shipped arm's engine at `dt`.
fn engine_of(file: &str, dt: f64) -> Engine2 {
    let arm = arm(file);
    Engine2::new(&arm.text, &arm.chain, dt)
}

#[test]
fn engine_vectors_hold_the_urdf_values() {
    let cases = [
        ("two_link.urdf", [0.5, 0.5], [0.3, 0.3]),
        ("two_link_ideal.urdf", [0.0, 0.0], [0.0, 0.0]),
        ("two_link_high_friction.urdf", [2.0, 2.0], [1.5, 1.5]),
    ];
    for (file, damping, friction) in cases {
        let Engine2(plant, _) = engine_of(file, 1e-3);
        let d = plant.engine_damping();
        let f = plant.engine_friction();
        assert_eq!((d.len(), f.len()), (2, 2), "{file}");
        for j in 0..2 {
            assert!((d[j] - damping[j]).abs() < 1e-6, "{file}: engine damping {d:?}, URDF says {damping:?}");
            assert!((f[j] - friction[j]).abs() < 1e-6, "{file}: engine friction {f:?}, URDF says {friction:?}");
        }
    }
}

fn hanging() -> JointState {
    JointState {
        q: dv(-std::f64::consts::FRAC_PI_2, 0.0),
        qd: dv(2.0, -3.0),
    }
}

#[test]
fn viscous_damping_acts_as_in_the_model() {
    // Damping only (no dry friction): the engine must follow the damped analytic model, and
    // visibly differ from the undamped one.
    let text = paper_text().replace(r#"damping="0.5" friction="0.3""#, r#"damping="2.0" friction="0""#);
    let damped = common::chain_of(&text, "damped.urdf");
    assert!(damped.joints.iter().all(|j| j.damping == 2.0 && j.friction == 0.0));
    let dt = 1e-3;
    let mut engine = Engine2::new(&text, &damped, dt);
    // The paper's arm is the paper's uniform rods (tests/urdf_loading.rs checks its parameters).
    let mut model = ClosedForm::new(ArmParams::paper(), [2.0; 2], [0.0; 2], dt);
    let mut free = ClosedForm::new(ArmParams::paper(), [0.0; 2], [0.0; 2], dt);
    for p in [&mut engine as &mut dyn Plant, &mut model, &mut free] {
        p.set_state(&hanging());
    }
    let (mut vs_model, mut vs_free): (f64, f64) = (0.0, 0.0);
    for _ in 0..1000 {
        for p in [&mut engine as &mut dyn Plant, &mut model, &mut free] {
            p.step(&DVector::zeros(2));
        }
        vs_model = vs_model.max((engine.state().q - model.state().q).abs().max());
        vs_free = vs_free.max((engine.state().q - free.state().q).abs().max());
    }
    println!("damped engine vs damped model {vs_model:.2e} rad, vs undamped model {vs_free:.2e} rad");
    // Measured 9.76e-5 rad against the damped model, 0.561 rad against the undamped one.
    assert!(vs_model < 5e-3, "engine does not follow the damped model ({vs_model:.2e} rad)");
    assert!(vs_free > 10.0 * vs_model, "damping made no visible difference");
}

#[test]
fn no_default_damping_leaks_in() {
    // The frictionless arm swinging freely conserves energy in the engine as in the model; a
    // leaked 0.1 damping would show as a clear loss.
    let ideal = arm("two_link_ideal.urdf");
    let p = ArmParams { l2: 1.0, ..ArmParams::paper() };
    assert!(common::params_close(&common::closed_form_params(&ideal), &p), "the ideal arm is the paper's rods");
    let energy = |s: &JointState| {
        let (q, qd) = (Vector2::new(s.q[0], s.q[1]), Vector2::new(s.qd[0], s.qd[1]));
        0.5 * (qd.transpose() * p.mass_matrix(&q) * qd)[0]
            + p.g * (p.m1 * p.lc1 * s.q[0].sin() + p.m2 * (p.l1 * s.q[0].sin() + p.lc2 * (s.q[0] + s.q[1]).sin()))
    };
    let mut engine = Engine2::new(&ideal.text, &ideal.chain, 1e-3);
    let start = JointState { q: dv(-1.2, 0.3), qd: dv(1.0, 0.0) };
    engine.set_state(&start);
    let e0 = energy(&engine.state());
    for _ in 0..1000 {
        engine.step(&DVector::zeros(2));
    }
    let loss = e0 - energy(&engine.state());
    // Damping 0.1 on both joints would dissipate about 0.1 * integral(qd^2) ~ 0.1 J or more here.
    println!("energy change of the frictionless arm over 1 s: {loss:.3e} J (from {e0:.3} J)");
    // Measured 2.05e-4 J.
    assert!(loss.abs() < 0.02, "frictionless arm lost {loss:.3e} J in 1 s");
}

#[test]
fn dry_friction_holds_a_torque_below_its_level() {
    // Hanging at rest (no gravity torque), a 1.0 N m torque on joint 2: held by 1.5 N m of dry
    // friction, free to move without it.
    let still = JointState {
        q: dv(-std::f64::consts::FRAC_PI_2, 0.0),
        qd: DVector::zeros(2),
    };
    let tau = dv(0.0, 1.0);
    let mut held = engine_of("two_link_high_friction.urdf", 1e-3);
    let mut free = engine_of("two_link_ideal.urdf", 1e-3);
    held.set_state(&still);
    free.set_state(&still);
    for _ in 0..500 {
        held.step(&tau);
        free.step(&tau);
    }
    let moved_held = (held.state().q - &still.q).abs().max();
    let moved_free = (free.state().q - &still.q).abs().max();
    println!("0.5 s of 1 N m: moved {moved_held:.2e} rad with 1.5 N m dry friction, {moved_free:.2e} rad without");
    // Measured 3.57e-4 rad held, 0.536 rad free.
    assert!(moved_held < 1e-3, "dry friction did not hold: moved {moved_held:.2e} rad");
    assert!(moved_free > 0.05, "the torque should move the frictionless arm");
}
