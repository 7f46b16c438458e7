//! The resolved experiment (issue 31, item 1: `src/resolved.rs`): its record writes every
//! choice explicitly (no `auto`, the engine whole, the tip named, every per-joint value one
//! per joint), and resolving the record again gives the same experiment, field for field, on
//! the paper's arm and on arms outside its family, with the defaults and with given values.

use armlab::joints::PerJoint;
use armlab::preset::{Applied, ResolvedNominal};
use armlab::reference::Reference;
use armlab::run::Setup;
use armlab::scenario::{NominalSpec, Scenario};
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
        let record = setup.scenario();
        assert_eq!(record.preset, preset.preset(), "{name}: the record's preset is the one chosen, never auto");
        assert_ne!(record.nominal, NominalSpec::Auto, "{name}: the record's nominal model is resolved");
        let engine = record.engine.clone().expect("the record's engine");
        assert!(
            engine.solver_iterations.is_some() && engine.pgs_iterations.is_some() && engine.stabilization_iterations.is_some() && engine.limits.is_some(),
            "{name}: every engine field written: {engine:?}"
        );
        assert_eq!(engine.over(&armlab::plant::engine::EngineConfig::default()), r.engine, "{name}: the record's engine is the one resolved");
        assert_eq!(record.tip.as_deref(), Some(setup.arm.chain.tip.as_str()), "{name}: the tip named");
        let q = record.initial.q.clone().expect("the record's initial q");
        assert!(each_of(&q, n) && each_of(&record.initial.qd, n), "{name}: q0 and q'0 one per joint");
        assert_eq!(q.values(), setup.initial.q.as_slice(), "{name}: the record's q0 is the one the loop starts from");
        let pid = [&record.pid.kp, &record.pid.ki, &record.pid.kd];
        assert!(pid.iter().all(|g| g.as_ref().is_some_and(|g| each_of(g, n))), "{name}: the PID's gains one per joint: {:?}", record.pid);
        assert!(each_of(&record.gains.beta, n) && each_of(&record.gains.k, n), "{name}: the sliding gains one per joint");
        assert!(record.disturbance.is_some() && record.reference.is_some(), "{name}: disturbance and reference written");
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
fn given_values_are_resolved_as_given() {
    // The paper's arm with a nominal file, a reference centre, gains and a disturbance given:
    // each is the resolved value, and the record resolves to the same experiment.
    let mut s = scenario("two_link.urdf");
    s.nominal = NominalSpec::Path(urdf("two_link_ideal.urdf"));
    s.disturbance = Some(PerJoint::each(vec![0.5, 0.25]));
    s.gains.k = PerJoint::each(vec![2.0, 3.0]);
    s.pid.kp = Some(PerJoint::all(40.0));
    let setup = Setup::from_scenario(&s).unwrap();
    let r = &setup.resolved;
    assert_eq!(r.nominal, ResolvedNominal::Path(urdf("two_link_ideal.urdf")));
    assert_eq!(r.disturbance.values(), [0.5, 0.25]);
    assert_eq!(setup.disturbance.as_slice(), [0.5, 0.25], "the loop's amplitudes are the given ones");
    assert_eq!(r.gains.k.values(), [2.0, 3.0]);
    assert_eq!(r.pid.kp.values(), [40.0, 40.0], "a given PID gain, one per joint");
    // The gains not given are placed on the nominal inertia at the reference's centre (the
    // paper's arm starts at its centre q = 0): Ki = M_ii w^3, Kd = 3 M_ii w.
    let mut nominal = setup.nominal.clone();
    let m = nominal.mass_matrix(&setup.trajectory.center());
    let w = armlab::controller::PID_DEFAULT_OMEGA;
    for i in 0..2 {
        assert!((r.pid.ki.values()[i] - m[(i, i)] * w.powi(3)).abs() < 1e-9 * m[(i, i)] * w.powi(3), "Ki[{i}]");
        assert!((r.pid.kd.values()[i] - 3.0 * m[(i, i)] * w).abs() < 1e-9 * m[(i, i)] * w, "Kd[{i}]");
    }
    let again = Setup::from_scenario(&setup.scenario()).unwrap();
    assert_eq!(&again.resolved, r, "the record resolves to the same experiment");
}
