//! The analytic twin's exact Coulomb friction against an exact case (issue 32, item 1): a
//! light joint with 1 N m of dry friction that SMC never commands 0.1 N m (the arm of
//! `run_report.rs`, in a horizontal plane, so gravity loads neither joint). The joint cannot
//! move, so its error is the reference's own swing about the start, and its ISE has a closed
//! form: with e(t) = a sin(w t + phi) (the start is the centre c), the integral over [0, T] is
//! a^2 (T / 2 - (sin(2 w T + 2 phi) - sin(2 phi)) / (4 w)). The twin's regularised tanh
//! friction let such a joint creep (2.9% off on a trial's humanoid arm); exact sticking holds it.

mod common;

use armlab::execute::{execute, Driver};
use armlab::plant::PlantKind;
use armlab::reference::Reference;
use armlab::run::{LogOptions, Setup};
use armlab::scenario::Scenario;


#[test]
fn a_joint_its_friction_holds_has_the_closed_form_ise_on_the_twin_and_on_the_engine() {
    let (_arm, path, _dir) = common::arm_from_text(common::HELD_BY_FRICTION, "held.urdf");
    let s = Scenario { urdf: path, plant: PlantKind::Analytic, ..Scenario::default() };
    let setup = Setup::from_scenario(&s).unwrap();
    let Some(Reference::Sines(r)) = &setup.scenario().reference else { panic!("sines") };
    let (c, a, w, phi) = (r.center.as_ref().unwrap().values()[1], r.amplitude.as_ref().unwrap().values()[1], r.omega.as_ref().unwrap().values()[1], r.phase.as_ref().unwrap().values()[1]);
    assert_eq!(setup.initial.q[1], c, "the arm starts at the centre");
    let t = s.duration;
    let exact = a * a * (t / 2.0 - ((2.0 * w * t + 2.0 * phi).sin() - (2.0 * phi).sin()) / (4.0 * w));
    let twin = execute(&setup, Driver::BuiltIn, &LogOptions::default()).unwrap();
    assert!(twin.report.ok(), "{:?}", twin.report.failure);
    // Precondition: SMC never commands the joint near its friction.
    assert!(twin.report.metrics.max_abs_tau[1] < 0.1, "{:?}", twin.report.metrics.max_abs_tau);
    // Held exactly: the joint never leaves its start on the twin.
    let q = twin.tape.matrix("q").expect("the tape's q");
    let moved = (0..q.nrows()).map(|k| (q[(k, 1)] - c).abs()).fold(0.0, f64::max);
    assert_eq!(moved, 0.0, "the held joint moved {moved} rad");
    let ise = twin.report.metrics.ise[1];
    // The measure sums e^2 dt at the steps; the closed form integrates: they differ by O(dt)
    // (measured -0.0016%).
    assert!((ise / exact - 1.0).abs() < 5e-5, "twin ISE {ise} against the closed form {exact}");
    // The engine (rapier's friction: a velocity constraint bounded by the friction, per substep).
    let engine = execute(&Setup::from_scenario(&Scenario { plant: PlantKind::Rapier, ..s.clone() }).unwrap(), Driver::BuiltIn, &LogOptions::default()).unwrap();
    let e = engine.report.metrics.ise[1];
    assert!((e / exact - 1.0).abs() < 5e-5, "engine ISE {e} against the closed form {exact}");
    eprintln!("joint j2 ISE: closed form {exact:.6}, twin {ise:.6} ({:+.4}%), engine {e:.6} ({:+.4}%)", 100.0 * (ise / exact - 1.0), 100.0 * (e / exact - 1.0));
}
