//! The closed loop on the shipped arms of 3, 6 and 7 joints (issues 11 and 12), on the engine at
//! its default configuration (`scenario::chain_engine_default`: 2 substeps, limits handed over
//! near them):
//!
//! - closed-loop parity: SMC's ISE on the engine is within 2% of the analytic plant's on every
//!   joint (the engine's open-loop figures are in `chain_engine_parity.rs`);
//! - tracking bounds: SMC and ANNSMC with the nominal model `urdf` keep |e| <= 0.05 rad over the
//!   last 5 s and ISE <= 0.05 rad^2 s on every joint of every arm, except where a test says
//!   otherwise and why. The payload variants run with the arm *without* its payload as the
//!   nominal model (the payload study): there SMC fails the bound by design, ANNSMC
//!   meets it.
//!
//! Measured on this revision (seed 1, max |e| last 5 s, worst joint): SMC three_link 0.48 rad
//! (joint 3, see below), ur5 0.006, panda 0.035, the Panda with its hand 0.103 (joint 3, see
//! below); ANNSMC three_link 0.006, ur5 0.0065, panda
//! 0.032; with unknown payloads SMC 1.44 / 1.87 / 2.03 rad, ANNSMC 0.004 / 0.043 / 0.004.

use armlab::plant::PlantKind;
use armlab::run::{LogOptions, Setup};
use armlab::scenario::{ControllerKind, NominalSpec, Scenario};
use std::path::PathBuf;

fn arm(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/arms")).join(format!("{name}.urdf"))
}

/// A run's metrics (panics with the failure if it did not complete).
fn run(n: usize, s: &Scenario) -> armlab::metrics::Metrics {
    let setup = Setup::from_scenario(s).unwrap();
    assert_eq!(setup.dof(), n, "{}: joints", s.urdf.display());
    let net = s.controller.needs_weights().then(|| {
        let w = armlab::train::train_setup(&setup, &s.training, &mut |_, _| {}).unwrap();
        w.network("trained", n).unwrap()
    });
    let mut c = setup.controller(net.as_ref(), &setup.untrained_network().unwrap()).unwrap();
    let out = setup.run(c.as_mut(), &LogOptions { record_tape: false, ..Default::default() }).unwrap();
    assert!(out.report.ok(), "{}: {:?}", s.urdf.display(), out.report.failure);
    out.report.metrics
}

fn scenario(name: &str, c: ControllerKind) -> Scenario {
    Scenario { urdf: arm(name), controller: c, ..Scenario::default() }
}

/// SMC's ISE on the engine against the analytic plant's, joint by joint.
fn parity(n: usize, s: Scenario) {
    let engine = run(n, &s);
    let analytic = run(n, &Scenario { plant: PlantKind::Analytic, ..s.clone() });
    for j in 0..n {
        let ratio = engine.ise[j] / analytic.ise[j];
        assert!((ratio - 1.0).abs() <= 0.02, "{} joint {}: ISE engine {:.4e} / analytic {:.4e} = {ratio:.4}", s.urdf.display(), j + 1, engine.ise[j], analytic.ise[j]);
    }
}

#[test]
fn smc_on_the_engine_matches_the_analytic_plant_within_2_percent_three_link() {
    // Measured 1.86% on joint 3: the floor of the dry-friction models (rapier's exact Coulomb,
    // the RK4's tanh), which stays at 1.82% at 6 substeps.
    parity(3, scenario("three_link", ControllerKind::Smc));
}

#[test]
fn smc_on_the_engine_matches_the_analytic_plant_within_2_percent_ur5() {
    parity(6, scenario("ur5", ControllerKind::Smc));
}

#[test]
fn smc_on_the_engine_matches_the_analytic_plant_within_2_percent_on_the_payload_arms() {
    // Measured 1.18%, 0.91% and 1.61% (BENCHMARKS.md).
    parity(3, scenario("three_link_payload", ControllerKind::Smc));
    parity(6, scenario("ur5_payload", ControllerKind::Smc));
    parity(7, scenario("panda_payload", ControllerKind::Smc));
}

#[test]
fn smc_on_the_engine_matches_the_analytic_plant_within_2_percent_panda_and_its_welded_hand() {
    parity(7, scenario("panda", ControllerKind::Smc));
    // The gripper's fingers are welded at 0 (payload) in the engine as in the model.
    parity(7, Scenario { tip: Some("panda_hand_tcp".into()), ..scenario("panda_hand", ControllerKind::Smc) });
}

const TAIL_BOUND: f64 = 0.05;
const ISE_BOUND: f64 = 0.05;

/// Checks the bounds on every joint but those in `except` (which must fail them).
fn bounds(m: &armlab::metrics::Metrics, what: &str, except: &[usize]) {
    for j in 0..m.ise.len() {
        let within = m.max_abs_e_tail[j] <= TAIL_BOUND && m.ise[j] <= ISE_BOUND;
        if except.contains(&j) {
            assert!(!within, "{what} joint {}: expected outside the bound, got |e| {:.4} rad, ISE {:.4e}", j + 1, m.max_abs_e_tail[j], m.ise[j]);
        } else {
            assert!(within, "{what} joint {}: |e| over the last 5 s {:.4} rad (bound {TAIL_BOUND}), ISE {:.4e} (bound {ISE_BOUND})", j + 1, m.max_abs_e_tail[j], m.ise[j]);
        }
    }
}

#[test]
fn three_link_tracking_bounds() {
    // SMC misses the bound on joint 3 with its defaults: the joint's dry friction (0.1 N m)
    // and damping over its small inertia ask for more than the switching gain k = 1.5 rad/s^2
    // and the nominal model (no friction) give; the network learns it.
    bounds(&run(3, &scenario("three_link", ControllerKind::Smc)), "three_link smc", &[2]);
    bounds(&run(3, &scenario("three_link", ControllerKind::Annsmc)), "three_link annsmc", &[]);
}

#[test]
fn ur5_tracking_bounds() {
    bounds(&run(6, &scenario("ur5", ControllerKind::Smc)), "ur5 smc", &[]);
    bounds(&run(6, &scenario("ur5", ControllerKind::Annsmc)), "ur5 annsmc", &[]);
}

#[test]
fn panda_tracking_bounds() {
    let smc = run(7, &scenario("panda", ControllerKind::Smc));
    let annsmc = run(7, &scenario("panda", ControllerKind::Annsmc));
    bounds(&smc, "panda smc", &[]);
    bounds(&annsmc, "panda annsmc", &[]);
    // The bounds alone do not tell the two apart here; the adaptation does its work: ANNSMC's
    // summed ISE is below half of SMC's (seeds 1-3: 0.00586 against 0.0230).
    let (a, s): (f64, f64) = (annsmc.ise.iter().sum(), smc.ise.iter().sum());
    assert!(a < 0.5 * s, "panda: ISE annsmc {a:.4e}, smc {s:.4e}");
    let hand = Scenario { tip: Some("panda_hand_tcp".into()), ..scenario("panda_hand", ControllerKind::Smc) };
    // With the hand, SMC misses the bound on joint 3 (measured |e| 0.103 rad over the last 5 s):
    // the hand's inertia, far out, enlarges the default disturbance (M_ii(c) x 1 rad/s^2) and
    // couples it onto joint 3 through M^-1 beyond what k = 1.5 rad/s^2 rejects; ANNSMC meets it.
    bounds(&run(7, &hand), "panda_hand smc", &[2]);
    bounds(&run(7, &Scenario { controller: ControllerKind::Annsmc, ..hand }), "panda_hand annsmc", &[]);
}

fn payload(name: &str, c: ControllerKind) -> Scenario {
    Scenario { nominal: NominalSpec::Path(arm(name)), ..scenario(&format!("{name}_payload"), c) }
}

#[test]
fn an_unknown_payload_defeats_smc_and_annsmc_learns_it() {
    // SMC fails the bound on these joints (measured |e| up to 1.44, 1.87 and 2.03 rad); ANNSMC
    // meets it on every joint.
    bounds(&run(3, &payload("three_link", ControllerKind::Smc)), "three_link_payload smc", &[0, 1, 2]);
    bounds(&run(3, &payload("three_link", ControllerKind::Annsmc)), "three_link_payload annsmc", &[]);
    bounds(&run(6, &payload("ur5", ControllerKind::Smc)), "ur5_payload smc", &[0, 1, 2, 3, 4, 5]);
    bounds(&run(6, &payload("ur5", ControllerKind::Annsmc)), "ur5_payload annsmc", &[]);
    bounds(&run(7, &payload("panda", ControllerKind::Smc)), "panda_payload smc", &[0, 1, 2, 3, 4, 5, 6]);
    bounds(&run(7, &payload("panda", ControllerKind::Annsmc)), "panda_payload annsmc", &[]);
}
