//! The resolved experiment (issue 31, item 1: `src/resolved.rs`): each preset's choices (the
//! nominal model, the engine, the disturbance, the start), its record writing every choice
//! explicitly (no `auto`, the engine whole, the tip and welded joints named, every per-joint
//! value one per joint, the network's width), and resolving the record again giving the same
//! experiment, field for field, on the paper's arm and on arms outside its family, with the
//! defaults and with given values.

use armlab::joints::PerJoint;
use armlab::model::ArmParams;
use armlab::plant::engine::EngineConfig;
use armlab::preset::{Applied, Preset, ResolvedNominal};
use armlab::reference::{Reference, Sines};
use armlab::run::Setup;
use armlab::scenario::{chain_engine_default, NominalSpec, Scenario};
use armlab::ArmDynamics;
use std::path::PathBuf;

fn urdf(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("urdf").join(name)
}

fn scenario(name: &str) -> Scenario {
    Scenario { urdf: urdf(name), duration: 0.5, ..Scenario::default() }
}

/// Whether a per-joint value gives exactly `n` values (not one for all).
fn each_of(v: &PerJoint, n: usize) -> bool {
    v.values().len() == n
}

#[test]
fn a_record_writes_every_choice_and_resolves_to_the_same_experiment() {
    let cases = [
        ("two_link.urdf", Applied::Paper),
        ("arms/three_link.urdf", Applied::Urdf),
        ("arms/ur5.urdf", Applied::Urdf),
        ("arms/panda_hand.urdf", Applied::Urdf),
    ];
    for (name, preset) in cases {
        let setup = Setup::from_scenario(&scenario(name)).unwrap();
        let n = setup.dof();
        let r = &setup.resolved;
        assert_eq!(r.preset, preset, "{name}: the preset auto chose");
        // Each preset's own nominal model and engine (PLANT.md: 6 solver iterations, limits
        // always on, for the paper's; the chain default for any other arm).
        let (nominal, base) = match preset {
            Applied::Paper => (ResolvedNominal::Params(ArmParams::paper()), EngineConfig::default()),
            Applied::Urdf => (ResolvedNominal::Urdf, chain_engine_default()),
        };
        assert_eq!(r.nominal, nominal, "{name}: the preset's nominal model");
        assert_eq!(r.engine, base, "{name}: the preset's engine");
        let record = setup.scenario();
        assert_eq!(record.preset, preset.preset(), "{name}: the record's preset is the one chosen, never auto");
        assert_eq!(record.nominal, nominal.spec(), "{name}: the record's nominal model is the resolved one");
        let engine = record.engine.clone().expect("the record's engine");
        assert!(
            engine.solver_iterations.is_some() && engine.pgs_iterations.is_some() && engine.stabilization_iterations.is_some() && engine.limits.is_some(),
            "{name}: every engine field written: {engine:?}"
        );
        assert_eq!(engine.over(&armlab::plant::engine::EngineConfig::default()), r.engine, "{name}: the record's engine is the one resolved");
        assert_eq!(record.tip.as_deref(), Some(setup.arm.chain.tip.as_str()), "{name}: the tip named");
        assert_eq!(record.locks, setup.arm.chain.lock_values(), "{name}: every welded joint's value written");
        if name.ends_with("panda_hand.urdf") {
            assert!(record.locks.len() >= 2, "the hand's fingers are welded, and written: {:?}", record.locks);
        }
        assert_eq!(record.training.hidden, Some(2 * n + 1), "{name}: the network's width as trained (2n + 1) when no weights file is given");
        let q = record.initial.q.clone().expect("the record's initial q");
        assert!(each_of(&q, n) && each_of(&record.initial.qd, n), "{name}: q0 and q'0 one per joint");
        assert_eq!(q.values(), setup.initial.q.as_slice(), "{name}: the record's q0 is the one the loop starts from");
        let pid = [&record.pid.kp, &record.pid.ki, &record.pid.kd];
        assert!(pid.iter().all(|g| g.as_ref().is_some_and(|g| each_of(g, n))), "{name}: the PID's gains one per joint: {:?}", record.pid);
        assert!(each_of(&record.gains.beta, n) && each_of(&record.gains.k, n), "{name}: the sliding gains one per joint");
        assert!(each_of(&record.ctc.omega, n) && each_of(&record.stsmc.l, n), "{name}: the baselines' gains one per joint");
        if let Some(Reference::Sines(s)) = &record.reference {
            for v in [&s.center, &s.amplitude, &s.omega, &s.phase] {
                assert!(v.as_ref().is_some_and(|v| each_of(v, n)), "{name}: every sine field one per joint: {s:?}");
            }
        }
        // The record resolved again: the same experiment, and the same record.
        let again = Setup::from_scenario(&record).unwrap();
        assert_eq!(&again.resolved, r, "{name}: the record resolves to the same experiment");
        assert_eq!(again.scenario(), record, "{name}: and records itself");
    }
}

#[test]
fn the_default_disturbance_is_the_papers_on_its_preset_and_an_acceleration_elsewhere() {
    // The paper's preset: 1 N m on each joint (a scalar, as the paper gives it).
    let paper = Setup::from_scenario(&scenario("two_link.urdf")).unwrap();
    assert_eq!(paper.resolved.disturbance, PerJoint::all(1.0));
    assert_eq!(paper.disturbance.as_slice(), [1.0, 1.0]);
    // The same arm under the URDF's preset: M_ii(c) x 1 rad/s^2 at the reference's centre,
    // M from the paper's closed form (eq. 2), the arm's URDF being the paper's.
    let s = Scenario { preset: Preset::Urdf, ..scenario("two_link.urdf") };
    let setup = Setup::from_scenario(&s).unwrap();
    let c = setup.trajectory.center();
    let m = ArmParams::paper().mass_matrix(&nalgebra::Vector2::new(c[0], c[1]));
    for i in 0..2 {
        let d = setup.resolved.disturbance.values()[i];
        assert!((d - m[(i, i)]).abs() < 1e-9 * m[(i, i)], "joint {i}: {d} N m against M_ii(c) = {}", m[(i, i)]);
        assert_eq!(setup.disturbance[i], d, "the loop's amplitude is the recorded one");
    }
}

#[test]
fn given_values_are_resolved_as_given() {
    // The paper's arm with a nominal file (link 2 twice as heavy), a reference centre off the
    // start (the paper's preset starts at q = 0), gains, a disturbance and a weights file
    // given: each is the resolved value, and the record resolves to the same experiment.
    let mut s = scenario("two_link.urdf");
    s.nominal = NominalSpec::Path(urdf("two_link_heavy2.urdf"));
    s.disturbance = Some(PerJoint::each(vec![0.5, 0.25]));
    s.gains.k = PerJoint::each(vec![2.0, 3.0]);
    s.pid.kp = Some(PerJoint::all(40.0));
    s.reference = Some(Reference::Sines(Sines { center: Some(PerJoint::each(vec![0.3, 0.8])), ..Sines::default() }));
    s.weights = Some(PathBuf::from("given-weights.json"));
    let setup = Setup::from_scenario(&s).unwrap();
    let r = &setup.resolved;
    assert_eq!(r.nominal, ResolvedNominal::Path(urdf("two_link_heavy2.urdf")));
    assert_eq!(setup.trajectory.center().as_slice(), [0.3, 0.8], "the given centre");
    assert_eq!(r.initial_q.values(), [0.0, 0.0], "the paper's start, not the centre");
    assert_eq!(r.training.hidden, None, "a weights file brings its own width");
    assert_eq!(r.disturbance.values(), [0.5, 0.25]);
    assert_eq!(setup.disturbance.as_slice(), [0.5, 0.25], "the loop's amplitudes are the given ones");
    assert_eq!(r.gains.k.values(), [2.0, 3.0]);
    assert_eq!(r.pid.kp.values(), [40.0, 40.0], "a given PID gain, one per joint");
    // The gains not given are placed on the nominal's inertia at the reference's centre
    // (Ki = M_ii w^3, Kd = 3 M_ii w), M read from the nominal file by ArmDynamics.
    let mut heavy = ArmDynamics::load(&urdf("two_link_heavy2.urdf"), None, &[]).unwrap();
    let m = heavy.mass_matrix(&[0.3, 0.8]).unwrap();
    let w = armlab::controller::PID_DEFAULT_OMEGA;
    for i in 0..2 {
        assert!((r.pid.ki.values()[i] - m[(i, i)] * w.powi(3)).abs() < 1e-9 * m[(i, i)] * w.powi(3), "Ki[{i}]");
        assert!((r.pid.kd.values()[i] - 3.0 * m[(i, i)] * w).abs() < 1e-9 * m[(i, i)] * w, "Kd[{i}]");
    }
    let again = Setup::from_scenario(&setup.scenario()).unwrap();
    assert_eq!(&again.resolved, r, "the record resolves to the same experiment");
}
