//! The closed loop on the shipped arms of 3, 6 and 7 joints (issues 11 and 12), on the engine at
//! its default configuration (`scenario::chain_engine_default`: 3 substeps, limits handed over
//! near them):
//!
//! - closed-loop parity: SMC's ISE on the engine is within 2% of the analytic plant's on every
//!   joint, at each arm's default reference (the engine's open-loop figures are in
//!   `chain_engine_parity.rs`);
//! - tracking bounds: SMC and ANNSMC with the nominal model `urdf` keep |e| <= 0.05 rad over the
//!   last 5 s and ISE <= 0.05 rad^2 s on every joint of every arm, but for the known
//!   limitations (a `Known`: why, the measured values, held to 1.5x them). The payload variants
//!   run with the arm *without* its payload as the nominal model (the payload study):
//!   ANNSMC meets the bounds and its worst tail error is under a tenth of SMC's, whose worst
//!   joint is held to 1.5x its measured error.
//!
//! Every joint of every run is also held to 1.5x what it measured on this revision
//! (`MEASURED`), so that a defect far inside the requirement still fails.
//!
//! Measured on this revision (seed 1, max |e| last 5 s, worst joint; the Panda's bounds at its
//! range centres, see [`centred`]): SMC three_link 0.48 rad (joint 3, see below), ur5 0.005,
//! panda 0.032, the Panda with its hand 0.104 (joint 3, see below); ANNSMC three_link 0.006,
//! ur5 0.005, panda 0.037; with unknown payloads SMC 1.16 / 1.86 / 2.03 rad, ANNSMC 0.0051 /
//! 0.0048 / 0.0049 (three_link_payload at the centres of issue 32, joint 1 at -0.7302: 1.44 and
//! 0.0065 at its range centres). Parity, worst joint (the exact-Coulomb twin, issue 32's
//! default centres): three_link 0.13%, ur5 0.62%, panda 1.54%, the hand 1.52%, payloads
//! 0.37% / 0.61% / 1.64% (at the former default of 2 substeps the Pandas missed, 2.12-2.20% at
//! their default reference then, seeds 1-3: BENCHMARKS.md).

mod common;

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
    let trained = s.controller.needs_weights().then(|| armlab::train::train_setup(&setup, &mut |_, _| {}).unwrap());
    let driver = match &trained {
        Some(w) => armlab::execute::Driver::Weights(w, "trained"),
        None => armlab::execute::Driver::BuiltIn,
    };
    let out = armlab::execute::execute(&setup, driver, &LogOptions { record_tape: false, ..Default::default() }).unwrap();
    assert!(out.report.ok(), "{}: {:?}", s.urdf.display(), out.report.failure);
    out.report.metrics
}

/// The arm's default scenario (its default reference: on the Panda, joint 2's centre moved
/// to 1.0 rad off the alignment of joints 1 and 3, src/singular.rs, then to 1.1539, where
/// gravity needs half its effort, src/static_torque.rs).
fn scenario(name: &str, c: ControllerKind) -> Scenario {
    Scenario { urdf: arm(name), controller: c, ..Scenario::default() }
}

/// [`scenario`], with the Panda at its joints' range centres (joint 2 at 0, joints 1 and 3 on
/// one line): the harder case, where the tracking bounds below were measured.
fn centred(name: &str, c: ControllerKind) -> Scenario {
    let reference = name.starts_with("panda").then(common::panda_range_centres);
    Scenario { reference, ..scenario(name, c) }
}

/// SMC's ISE on the engine against the analytic plant's, joint by joint.
fn parity(n: usize, s: Scenario) {
    let engine = run(n, &s);
    let analytic = run(n, &Scenario { plant: PlantKind::Analytic, ..s.clone() });
    let worst = (0..n).map(|j| ((engine.ise[j] / analytic.ise[j] - 1.0).abs(), j)).fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
    println!("{}: worst |ISE ratio - 1| {:.2}% (joint {})", s.urdf.display(), 100.0 * worst.0, worst.1 + 1);
    for j in 0..n {
        let ratio = engine.ise[j] / analytic.ise[j];
        assert!((ratio - 1.0).abs() <= 0.02, "{} joint {}: ISE engine {:.4e} / analytic {:.4e} = {ratio:.4}", s.urdf.display(), j + 1, engine.ise[j], analytic.ise[j]);
    }
}

#[test]
fn smc_on_the_engine_matches_the_analytic_plant_within_2_percent_three_link() {
    // Measured 1.86% on joint 3 with the RK4 plant's former tanh friction (a floor: 1.82% at 6
    // substeps); with its exact Coulomb friction (issue 32) 0.57% at seed 1, worst 1.01% over
    // seeds 1-3 at 1 substep, 0.18% at 6.
    parity(3, scenario("three_link", ControllerKind::Smc));
}

#[test]
fn smc_on_the_engine_matches_the_analytic_plant_within_2_percent_ur5() {
    parity(6, scenario("ur5", ControllerKind::Smc));
}

#[test]
fn smc_on_the_engine_matches_the_analytic_plant_within_2_percent_on_the_payload_arms() {
    // Measured at seed 1: 1.06%, 0.61% and 1.45% (the module note).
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

/// A measured known limitation: a joint that misses the tracking bounds, why, what it measured,
/// and the bound it is held to instead, so that it cannot get worse unnoticed. The stated bound
/// is 1.5x the value measured on seed 1 (the seed these runs use): room for small changes of
/// the engine or of the defaults, while a miss that grows by half fails. A joint that comes
/// within the tracking bounds passes (the limitation is then gone: update the list).
struct Known {
    joint: usize,
    /// Measured max |e| over the last 5 s (rad) and ISE (rad^2 s), seed 1.
    measured_tail: f64,
    measured_ise: f64,
    why: &'static str,
}

impl Known {
    fn tail_bound(&self) -> f64 {
        1.5 * self.measured_tail
    }
    fn ise_bound(&self) -> f64 {
        1.5 * self.measured_ise
    }
}

/// What each run measured on this revision (seed 1), per joint: max |e| over the last 5 s (rad,
/// printed to 4 decimals) and ISE (rad^2 s). Every joint is held to 1.5x its value, so that a
/// change that makes any joint's tracking half again worse fails here even far inside the
/// requirement (dropping the chain nominal's Coriolis terms made the UR5's joint 4 seven
/// times worse and stayed inside 0.05 rad). An intended change of the numbers updates this
/// table from the test's own output (`--nocapture`).
const MEASURED: &[(&str, &[f64], &[f64])] = &[
    ("three_link smc", &[0.0040, 0.0274, 0.4835], &[1.4482e-4, 4.5928e-3, 2.1929e0]),
    ("three_link annsmc", &[0.0011, 0.0025, 0.0061], &[1.2736e-5, 1.1682e-4, 1.0032e-3]),
    ("ur5 smc", &[0.0007, 0.0019, 0.0049, 0.0048, 0.0022, 0.0025], &[3.7297e-5, 3.8642e-5, 2.4386e-4, 7.6940e-5, 4.7260e-5, 5.7798e-5]),
    ("ur5 annsmc", &[0.0007, 0.0019, 0.0052, 0.0043, 0.0021, 0.0022], &[2.9742e-5, 3.2432e-5, 1.7193e-4, 6.8707e-5, 3.8027e-5, 4.6006e-5]),
    ("panda smc", &[0.0231, 0.0018, 0.0318, 0.0030, 0.0058, 0.0054, 0.0058], &[7.3192e-3, 4.6245e-5, 1.1632e-2, 6.8499e-5, 1.0540e-4, 8.4281e-5, 9.5646e-5]),
    ("panda annsmc", &[0.0241, 0.0010, 0.0367, 0.0015, 0.0051, 0.0040, 0.0051], &[1.7755e-3, 3.9407e-5, 1.5115e-3, 4.8200e-5, 6.0849e-5, 5.0252e-5, 5.4744e-5]),
    ("panda_hand smc", &[0.0286, 0.0020, 0.1043, 0.0034, 0.0142, 0.0074, 0.0056], &[1.9382e-2, 4.8926e-5, 3.5295e-2, 8.0260e-5, 2.9069e-4, 1.2586e-4, 8.7117e-5]),
    ("panda_hand annsmc", &[0.0303, 0.0010, 0.0441, 0.0018, 0.0111, 0.0043, 0.0047], &[3.6768e-3, 4.0232e-5, 2.9290e-3, 5.0825e-5, 1.1183e-4, 5.6438e-5, 5.4227e-5]),
    // At the centres of issue 32 item 2 (joint 1 at -0.7302, where gravity needs half its effort).
    ("three_link_payload annsmc", &[0.0012, 0.0026, 0.0051], &[6.2723e-6, 8.4283e-5, 1.5334e-3]),
    ("ur5_payload annsmc", &[0.0006, 0.0014, 0.0027, 0.0048, 0.0009, 0.0025], &[5.1226e-6, 6.6372e-6, 1.7176e-4, 4.7190e-4, 1.8841e-3, 6.2569e-3]),
    ("panda_payload annsmc", &[0.0022, 0.0010, 0.0017, 0.0012, 0.0041, 0.0049, 0.0026], &[6.4534e-5, 2.8211e-6, 7.0336e-5, 8.6509e-6, 4.4553e-4, 6.3938e-4, 5.2398e-5]),
];

/// The measured margin: each joint of run `what` within 1.5x its [`MEASURED`] value (the tail
/// error's rounding to 4 decimals allowed for).
fn measured_bounds(m: &armlab::metrics::Metrics, what: &str) {
    let (_, tail, ise) = MEASURED.iter().find(|(w, _, _)| *w == what).unwrap_or_else(|| panic!("no measured values for {what}"));
    assert_eq!((tail.len(), ise.len()), (m.ise.len(), m.ise.len()), "{what}: joint count");
    for j in 0..m.ise.len() {
        let (t_bound, i_bound) = (1.5 * (tail[j] + 0.00005), 1.5 * ise[j]);
        assert!(
            m.max_abs_e_tail[j] <= t_bound && m.ise[j] <= i_bound,
            "{what} joint {}: |e| over the last 5 s {:.4} rad (measured {}, bound {t_bound:.5}), ISE {:.4e} (measured {:.4e}, bound {i_bound:.4e})",
            j + 1, m.max_abs_e_tail[j], tail[j], m.ise[j], ise[j]
        );
    }
}

/// Checks the bounds on every joint, a known limitation's joint against its own bound, then
/// every joint against its measured margin ([`measured_bounds`]).
fn bounds(m: &armlab::metrics::Metrics, what: &str, known: &[Known]) {
    for j in 0..m.ise.len() {
        println!("{what} joint {}: |e| last 5 s {:.4} rad, ISE {:.4e}", j + 1, m.max_abs_e_tail[j], m.ise[j]);
    }
    measured_bounds(m, what);
    for j in 0..m.ise.len() {
        match known.iter().find(|k| k.joint == j) {
            Some(k) => assert!(
                m.max_abs_e_tail[j] <= k.tail_bound() && m.ise[j] <= k.ise_bound(),
                "{what} joint {} (known limitation: {}): |e| over the last 5 s {:.4} rad (measured {}, bound {:.4}), ISE {:.4e} (measured {:.4e}, bound {:.4e})",
                j + 1, k.why, m.max_abs_e_tail[j], k.measured_tail, k.tail_bound(), m.ise[j], k.measured_ise, k.ise_bound()
            ),
            None => assert!(
                m.max_abs_e_tail[j] <= TAIL_BOUND && m.ise[j] <= ISE_BOUND,
                "{what} joint {}: |e| over the last 5 s {:.4} rad (bound {TAIL_BOUND}), ISE {:.4e} (bound {ISE_BOUND})",
                j + 1, m.max_abs_e_tail[j], m.ise[j]
            ),
        }
    }
}

/// The worst joint's max |e| over the last 5 s.
fn worst_tail(m: &armlab::metrics::Metrics) -> f64 {
    m.max_abs_e_tail.iter().copied().fold(0.0, f64::max)
}

#[test]
fn three_link_tracking_bounds() {
    let smc_joint3 = Known {
        joint: 2,
        measured_tail: 0.484,
        measured_ise: 2.19,
        why: "the joint's dry friction (0.1 N m) and damping over its small inertia ask for more than the switching gain \
              k = 1.5 rad/s^2 and the nominal model (no friction) give; the network learns it",
    };
    let smc = run(3, &scenario("three_link", ControllerKind::Smc));
    let annsmc = run(3, &scenario("three_link", ControllerKind::Annsmc));
    bounds(&smc, "three_link smc", &[smc_joint3]);
    bounds(&annsmc, "three_link annsmc", &[]);
}

#[test]
fn ur5_tracking_bounds() {
    bounds(&run(6, &scenario("ur5", ControllerKind::Smc)), "ur5 smc", &[]);
    bounds(&run(6, &scenario("ur5", ControllerKind::Annsmc)), "ur5 annsmc", &[]);
}

#[test]
fn panda_tracking_bounds() {
    let smc = run(7, &centred("panda", ControllerKind::Smc));
    let annsmc = run(7, &centred("panda", ControllerKind::Annsmc));
    bounds(&smc, "panda smc", &[]);
    bounds(&annsmc, "panda annsmc", &[]);
    // The bounds alone do not tell the two apart here; the adaptation does its work: ANNSMC's
    // summed ISE is below half of SMC's (seeds 1-3: 0.00586 against 0.0230).
    let (a, s): (f64, f64) = (annsmc.ise.iter().sum(), smc.ise.iter().sum());
    assert!(a < 0.5 * s, "panda: ISE annsmc {a:.4e}, smc {s:.4e}");
    let hand = Scenario { tip: Some("panda_hand_tcp".into()), ..centred("panda_hand", ControllerKind::Smc) };
    let hand_joint3 = Known {
        joint: 2,
        measured_tail: 0.103,
        measured_ise: 0.0352,
        why: "the hand's inertia, far out, enlarges the default disturbance (M_ii(c) x 1 rad/s^2) and couples it onto \
              joint 3 through M^-1 beyond what k = 1.5 rad/s^2 rejects; ANNSMC meets the bound",
    };
    bounds(&run(7, &hand), "panda_hand smc", &[hand_joint3]);
    bounds(&run(7, &Scenario { controller: ControllerKind::Annsmc, ..hand }), "panda_hand annsmc", &[]);
}

fn payload(name: &str, c: ControllerKind) -> Scenario {
    Scenario { nominal: NominalSpec::Path(arm(name)), ..centred(&format!("{name}_payload"), c) }
}

#[test]
fn an_unknown_payload_defeats_smc_and_annsmc_learns_it() {
    // The payload study: the nominal model is the arm without its payload. SMC has no term for
    // the missing load; ANNSMC's network learns it, meets the tracking bounds on every joint, and
    // its worst joint's tail error is under a tenth of SMC's. SMC's worst joint is a known
    // limitation held to 1.5x its measured value (seed 1).
    for (name, n, smc_measured) in [("three_link", 3, 1.16), ("ur5", 6, 1.87), ("panda", 7, 2.03)] {
        let smc = run(n, &payload(name, ControllerKind::Smc));
        let annsmc = run(n, &payload(name, ControllerKind::Annsmc));
        bounds(&annsmc, &format!("{name}_payload annsmc"), &[]);
        let (s, a) = (worst_tail(&smc), worst_tail(&annsmc));
        println!("{name}_payload: worst |e| last 5 s smc {s:.4} rad, annsmc {a:.4} rad");
        assert!(s <= 1.5 * smc_measured, "{name}_payload smc (known limitation: no model of the payload): worst |e| over the last 5 s {s:.4} rad (measured {smc_measured}, bound {})", 1.5 * smc_measured);
        assert!(a < 0.1 * s, "{name}_payload: annsmc's worst |e| {a:.4} rad is not under a tenth of smc's {s:.4}");
    }
}
