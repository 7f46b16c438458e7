//! Parity of the engine plant with the paper's closed form (PLANT.md "Checks the plant must
//! pass"), on the frictionless, noiseless uniform arm (`two_link_ideal.urdf`) read into its
//! chain and built as the paper's preset builds it (`EngineConfig::default()`): the engine's
//! joint-space inertia against the closed form's M(q); a 2 s open-loop torque profile against
//! RK4 of the closed form (`common::ClosedForm`, independent of rapier and of the chain's
//! recursive algorithms); closed-loop SMC on the engine and on the analytic chain plant.

mod common;
use armlab::controller::{Nominal, SlidingGains, Smc};
use armlab::model::ArmParams;
use armlab::plant::{JointState, Plant};
use armlab::joints::PerJoint;
use armlab::run::{LogOptions, Setup};
use armlab::scenario::Scenario;
use armlab::plant::PlantKind;
use common::{arm, urdf_path, ClosedForm, Engine2, TestRng};
use nalgebra::{DVector, Matrix2, Vector2};

/// A closed-form `Vector2` as a vector of the new API.
fn dv(v: &Vector2<f64>) -> DVector<f64> {
    DVector::from_column_slice(v.as_slice())
}

/// The ideal arm, its engine at `dt`, and its closed-form twin (the paper's parameters, which
/// the URDF states: checked here).
fn ideal(dt: f64) -> (Engine2, ClosedForm) {
    let arm = arm("two_link_ideal.urdf");
    let read = common::closed_form_params(&arm);
    assert!(common::params_close(&read, &ArmParams { l2: 1.0, ..ArmParams::paper() }), "URDF parameters are the paper's: {read:?}");
    assert!(arm.chain.joints.iter().all(|j| j.damping == 0.0 && j.friction == 0.0), "the ideal arm is frictionless");
    (Engine2::new(&arm.text, &arm.chain, dt), ClosedForm::new(ArmParams::paper(), [0.0; 2], [0.0; 2], dt))
}

#[test]
fn engine_mass_matrix_matches_model() {
    let (Engine2(mut engine, _), twin) = ideal(1e-3);
    let model = twin.params;
    let mut rng = TestRng(3);
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        let q = Vector2::new(rng.range(-3.1, 3.1), rng.range(-3.1, 3.1));
        engine.set_state(q.as_slice(), &[0.0; 2]);
        let (mut read, mut qd) = (Vector2::zeros(), Vector2::zeros());
        engine.state(read.as_mut_slice(), qd.as_mut_slice());
        assert!((read - q).norm() < 1e-5, "set_state/state round trip: {read:?} vs {q:?}");
        let m = engine.mass_matrix().expect("engine mass matrix");
        let m_engine = Matrix2::from_fn(|r, c| m[(r, c)]);
        let m_model = model.mass_matrix(&q);
        let rel = (m_engine - m_model).abs().max() / m_model.abs().max();
        worst = worst.max(rel);
    }
    println!("mass matrix: worst relative difference over 200 configurations {worst:.2e}");
    // Measured 3.46e-6 on the chain's engine (as on the two-link engine plant it replaced).
    assert!(worst < 1e-4, "engine M differs from the model by {worst:.2e} (relative)");
}

/// Smooth torque profiles that keep the arm swinging through large angles (and free fall).
type Profile = fn(f64) -> Vector2<f64>;

fn profiles() -> [(&'static str, Profile); 2] {
    [
        ("sinusoidal torques", |t| Vector2::new(5.0 * (2.0 * t).sin(), 1.5 * (3.0 * t).cos())),
        ("free fall from horizontal", |_| Vector2::zeros()),
    ]
}

#[test]
fn open_loop_profile_matches_analytic_for_two_seconds() {
    for (name, profile) in profiles() {
        open_loop_case(name, profile);
    }
}

fn open_loop_case(name: &str, profile: Profile) {
    let dt = 1e-3;
    let (mut engine, mut rk4) = ideal(dt);
    let start = JointState::zeros(2);
    engine.set_state(&start);
    rk4.set_state(&start);
    let mut worst: f64 = 0.0;
    let mut travel: f64 = 0.0;
    for k in 0..2000 {
        let tau = dv(&profile(k as f64 * dt));
        engine.step(&tau);
        rk4.step(&tau);
        let (a, b) = (engine.state(), rk4.state());
        worst = worst.max((&a.q - &b.q).abs().max());
        travel = travel.max(b.q.abs().max());
    }
    println!("open loop 2 s at dt = 1 ms, {name}: max angle difference {worst:.2e} rad (arm moved up to {travel:.2} rad)");
    assert!(travel > 0.5, "the profile must actually move the arm");
    // Measured 3.39e-3 (sinusoidal) and 3.60e-3 rad (free fall) on the chain's engine at the
    // preset's 6 solver iterations, the same as on the two-link engine plant it replaced.
    assert!(worst <= 5e-3, "engine and RK4 differ by {worst:.2e} rad");
}

#[test]
fn gravity_direction_and_sign_convention() {
    // Released horizontal (q = 0), the arm falls: q1 decreases (positive q is up).
    let (mut engine, twin) = ideal(1e-3);
    engine.set_state(&JointState::zeros(2));
    for _ in 0..100 {
        engine.step(&DVector::zeros(2));
    }
    let s = engine.state();
    assert!(s.q[0] < -0.01 && s.qd[0] < 0.0, "arm must fall under gravity: {s:?}");
    // Holding it with the model's gravity torque keeps it still.
    let (mut engine, _) = ideal(1e-3);
    let q = Vector2::new(0.4, -0.7);
    engine.set_state(&JointState { q: dv(&q), qd: DVector::zeros(2) });
    let g = dv(&twin.params.gravity(&q));
    for _ in 0..500 {
        engine.step(&g);
    }
    let drift = (engine.state().q - dv(&q)).abs().max();
    // The closed form's G is the engine's gravity but for f32 round-off: the engine holds
    // torques and states in f32, so the torque left over is at most 2^-24 |G| per joint, an
    // acceleration of at most |M^-1| (row sums) times that, which moves the arm by a t^2 / 2
    // in t = 0.5 s; plus the rounding of the angle itself, 2^-24 |q|.
    let eps = f32::EPSILON as f64 / 2.0;
    let minv = twin.params.mass_matrix(&q).try_inverse().unwrap();
    let row = (0..2).map(|i| minv[(i, 0)].abs() + minv[(i, 1)].abs()).fold(0.0, f64::max);
    let a = row * eps * g.abs().max();
    let bound = 0.5 * a * 0.5 * 0.5 + eps * q.abs().max();
    println!("gravity compensation by the closed form's G: drift {drift:.2e} rad in 0.5 s (f32 bound {bound:.2e})");
    // Measured 1.19e-8 rad.
    assert!(drift <= bound, "gravity compensation drifted {drift:.2e} rad in 0.5 s, more than f32 round-off allows ({bound:.2e})");
}

#[test]
fn closed_loop_smc_agrees_on_both_plants() {
    let mut s = Scenario { urdf: urdf_path("two_link_ideal.urdf"), disturbance: Some(PerJoint::all(0.0)), ..Scenario::default() };
    let mut results = Vec::new();
    for kind in [PlantKind::Rapier, PlantKind::Analytic] {
        s.plant = kind;
        let setup = Setup::from_scenario(&s).unwrap();
        let mut c = Smc::new(Nominal::paper(ArmParams::paper(), 2).unwrap(), SlidingGains::default().resolve(2).unwrap());
        results.push(armlab::execute::execute(&setup, armlab::execute::Driver::Custom(&mut c), &LogOptions::default()).unwrap());
    }
    let (a, b) = (results[0].tape.records(), results[1].tape.records());
    let worst = a
        .zip(b)
        .map(|(x, y)| (x.truth.q - y.truth.q).abs().max())
        .fold(0.0, f64::max);
    let (ma, mb) = (&results[0].report.metrics, &results[1].report.metrics);
    // The bound from the integrators' order. The engine integrates by semi-implicit Euler
    // (first order): a step of dt moves q by dt q'_{k+1} = dt q'_k + dt^2 q'', where the exact
    // motion (RK4, fourth order, its own error negligible) moves it by dt q'_k + dt^2 q''/2:
    // every step the engine's angle gains dt^2 |q''| / 2 over the analytic plant's. The closed
    // loop removes an angle error at the surface's rate beta (S = e' + beta e with |S| held in
    // the boundary layer, whose rate k/delta = 30/s is faster), so the gap settles where the
    // gain per second, dt |q''| / 2, meets the removal, beta x gap: gap <= dt max|q''| / (2 beta),
    // with q'' the analytic plant's largest acceleration (finite differences of its velocity).
    // f32 round-off (2^-24 |q| a step, removed in 1/(beta dt) = 200 steps) adds under 1e-5.
    let dt = s.dt;
    let beta = 5.0;
    let qdd_max = results[1].tape.records().collect::<Vec<_>>().windows(2).map(|w| ((&w[1].truth.qd - &w[0].truth.qd) / dt).abs().max()).fold(0.0, f64::max);
    let bound = dt * qdd_max / (2.0 * beta) + 1e-5;
    println!("closed loop SMC 20 s: max angle difference {worst:.2e} rad (bound {bound:.2e}, max |q''| {qdd_max:.2} rad/s^2); ISE rapier {:?} analytic {:?}", ma.ise, mb.ise);
    // Measured 9.93e-5 rad; the ISE differ by 0.03% (joint 1) and 0.2% (joint 2).
    assert!(worst <= bound, "closed-loop trajectories differ by {worst:.2e} rad, more than the first-order integrator gives ({bound:.2e})");
    for j in 0..2 {
        assert!((ma.ise[j] - mb.ise[j]).abs() <= 0.05 * mb.ise[j].max(1e-4), "ISE differs on joint {}", j + 1);
    }
}
