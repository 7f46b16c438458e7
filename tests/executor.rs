//! The executor's guards (issue 31, item 1: `src/execute.rs`), on the executor itself and on
//! the entry points that go through it: an evaluation seed among the network's training seeds
//! is refused (by `execute`; a sweep refuses it before any run), a network that does not fit
//! the arm or is given to a controller without one is refused (a scenario's weights file for
//! SMC too), a neural controller is not run without a network, a weights file's hash is
//! recorded (in a comparison's run reports too), a network held in memory is said to be
//! unchecked, and a controller armlab did not build is recorded as `custom`.

#[path = "support/scratch.rs"]
mod scratch;

use armlab::compare::CompareOptions;
use armlab::controller::Network;
use armlab::execute::{execute, Driver};
use armlab::run::{LogOptions, Setup};
use armlab::scenario::{ControllerKind, Scenario, TrainingConfig};
use armlab::weights::WeightsFile;
use scratch::Scratch;
use std::path::PathBuf;

fn urdf(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("urdf").join(name)
}

/// A short scenario on the paper's arm, with a 2-episode, 0.1 s training stage whose episodes
/// use seeds 500 and 501.
fn short(controller: ControllerKind, seed: u64) -> Scenario {
    let training = TrainingConfig { episodes: 2, seed_base: 500, episode_s: Some(0.1), ..TrainingConfig::default() };
    Scenario { urdf: urdf("two_link.urdf"), controller, seed, duration: 0.1, training, ..Scenario::default() }
}

fn trained(s: &Scenario) -> WeightsFile {
    armlab::train::train(s, &mut |_, _| {}).unwrap()
}

/// The error of a run that must be refused (`why` says why it must).
fn refused<T>(r: armlab::Result<T>, why: &str) -> String {
    match r {
        Ok(_) => panic!("ran, but {why}"),
        Err(e) => e.to_string(),
    }
}

fn quiet() -> LogOptions {
    LogOptions { record_tape: false, ..Default::default() }
}

#[test]
fn an_evaluation_seed_among_the_training_seeds_is_refused_and_another_runs() {
    let s = short(ControllerKind::Annsmc, 501);
    let file = trained(&s);
    assert_eq!(file.provenance.episode_seeds, vec![500, 501], "the training stage's own record");
    let setup = Setup::from_scenario(&s).unwrap();
    let e = refused(execute(&setup, Driver::Weights(&file, "w.json"), &quiet()), "seed 501 trained the network");
    assert!(e.contains("501") && e.contains("w.json"), "{e}");
    // Seed 502 is none of them: it runs, and the report records the file's hash.
    let out = execute(&setup.with_seed(502), Driver::Weights(&file, "w.json"), &quiet()).unwrap();
    assert!(out.report.ok(), "{:?}", out.report.failure);
    assert_eq!(out.report.weights_sha256.as_deref(), Some(file.hash().as_str()));
    assert_eq!(out.report.scenario.controller, ControllerKind::Annsmc);
    assert!(out.report.warnings.iter().all(|w| !w.contains("trained on")), "trained on this arm: {:?}", out.report.warnings);
}

#[test]
fn weights_trained_on_another_arm_run_with_a_warning_naming_both() {
    let s = short(ControllerKind::Nnsmc, 1);
    let file = trained(&s);
    let other = Scenario { urdf: urdf("two_link_payload.urdf"), ..s.clone() };
    let out = execute(&Setup::from_scenario(&other).unwrap(), Driver::Weights(&file, "w.json"), &quiet()).unwrap();
    let w = out.report.warnings.iter().find(|w| w.contains("trained on")).expect("a warning that the network was trained elsewhere");
    assert!(w.starts_with("w.json: ") && w.contains("two_link.urdf") && w.contains("two_link_payload.urdf"), "{w}");
}

#[test]
fn a_network_that_does_not_fit_or_has_no_controller_to_drive_is_refused() {
    let three = Scenario { urdf: urdf("arms/three_link.urdf"), ..short(ControllerKind::Annsmc, 1) };
    let setup = Setup::from_scenario(&three).unwrap();
    let two = Network::random(2, 1, 0.5, 0.5, 5).unwrap();
    let e = refused(execute(&setup, Driver::Network(&two), &quiet()), "2 outputs on 3 joints");
    assert!(e.contains("a network of 2 outputs") && e.contains("3 joints"), "{e}");
    let smc = setup.with_controller(ControllerKind::Smc);
    let three_net = Network::random(3, 1, 0.5, 0.5, 7).unwrap();
    let e = refused(execute(&smc, Driver::Network(&three_net), &quiet()), "SMC has no network");
    assert!(e.contains("controller smc, which has none"), "{e}");
}

#[test]
fn a_neural_controller_without_a_network_is_refused_and_a_built_in_runs() {
    let setup = Setup::from_scenario(&short(ControllerKind::Nnsmc, 1)).unwrap();
    let e = refused(execute(&setup, Driver::BuiltIn, &quiet()), "NNSMC needs a network");
    assert!(e.contains("nnsmc needs network weights"), "{e}");
    let out = execute(&setup.with_controller(ControllerKind::Ctc), Driver::BuiltIn, &quiet()).unwrap();
    assert_eq!(out.report.controller, "ctc");
    assert_eq!((out.report.steps, out.report.weights_sha256.as_deref()), (100, None));
}

#[test]
fn a_controller_armlab_did_not_build_is_recorded_as_custom() {
    let setup = Setup::from_scenario(&short(ControllerKind::Smc, 1)).unwrap();
    // The same law armlab builds, built outside: the numbers are SMC's, the record says custom.
    let mut outside = armlab::execute::controller(&setup, None).unwrap();
    let out = execute(&setup, Driver::Custom(outside.as_mut()), &quiet()).unwrap();
    let built = execute(&setup, Driver::BuiltIn, &quiet()).unwrap();
    assert_eq!(out.report.metrics, built.report.metrics);
    // The kind recorded is custom (what a rerun reads); the name is the controller's own.
    assert_eq!(out.report.scenario.controller, ControllerKind::Custom);
    assert_eq!(out.report.controller, "smc");
    assert_eq!(built.report.scenario.controller, ControllerKind::Smc);
}

#[test]
fn a_weights_file_for_a_controller_without_a_network_is_refused_not_ignored() {
    let dir = Scratch::new("executor-smc-weights");
    let s = short(ControllerKind::Nnsmc, 1);
    let path = dir.join("w.json");
    trained(&s).save(&path, true).unwrap();
    let smc = Scenario { controller: ControllerKind::Smc, weights: Some(path.clone()), ..s.clone() };
    let e = refused(armlab::execute::run(&smc, &quiet()), "SMC reads no network");
    assert!(e.contains("w.json") && e.contains("controller smc, which has no network"), "{e}");
    // The same file for NNSMC runs, and its hash is recorded.
    let nn = armlab::execute::run(&Scenario { weights: Some(path), ..s }, &quiet()).unwrap();
    assert!(nn.ok() && nn.weights_sha256.is_some(), "{:?}", nn.failure);
}

#[test]
fn a_network_held_in_memory_runs_and_its_report_says_its_seeds_were_not_checked() {
    let setup = Setup::from_scenario(&short(ControllerKind::Annsmc, 1)).unwrap();
    let net = Network::random(2, 1, 0.5, 0.5, 5).unwrap();
    let out = execute(&setup, Driver::Network(&net), &quiet()).unwrap();
    assert!(out.report.ok(), "{:?}", out.report.failure);
    assert!(out.report.warnings.iter().any(|w| w == armlab::execute::NETWORK_UNCHECKED), "{:?}", out.report.warnings);
    assert_eq!(out.report.weights_sha256, None);
}

#[test]
fn a_comparisons_neural_runs_record_their_networks_hash() {
    let dir = Scratch::new("executor-compare");
    let s = Scenario { duration: 0.1, training: TrainingConfig { episodes: 1, ..TrainingConfig::default() }, ..Scenario::default() };
    let opts = CompareOptions { logs: false, force: true, figures: false, ..CompareOptions::new(vec![1], dir.to_path_buf()) };
    let r = armlab::compare::compare(&s, &opts, &|_, _, _| {}).unwrap();
    // The hash of the file the comparison wrote, read back and hashed here.
    let (file, _) = WeightsFile::load(&dir.join("weights.json"), 2).unwrap();
    assert_eq!(r.weights.sha256, file.hash());
    for run in &r.runs {
        let want = run.scenario.controller.needs_weights().then(|| file.hash());
        assert_eq!(run.weights_sha256, want, "{}", run.controller);
    }
    assert_eq!(r.runs.iter().filter(|r| r.weights_sha256.is_some()).count(), 6, "the six controllers with a network (NNSMC and the five ANNSMCs)");
    // Again on that file, given: every run's recorded scenario, resolved again, is the same
    // experiment (its identity the run's), the controllers without a network included (they
    // read no file, and record the width a run without one trains).
    let given = Scenario { weights: Some(dir.join("weights.json")), ..s };
    let again = armlab::compare::compare(&given, &CompareOptions { out_dir: dir.join("given"), ..opts }, &|_, _, _| {}).unwrap();
    for run in &again.runs {
        let re = Setup::from_scenario(&run.scenario).unwrap().scenario();
        assert_eq!(re, run.scenario, "{}: the record resolves to itself", run.controller);
        assert_eq!(armlab::identity::of(&re).unwrap().hash, run.identity, "{}: and to its identity", run.controller);
    }
}

/// The sweep's early refusal: before any run, the cached network's training seeds against all
/// the evaluation seeds (the executor would refuse each such run again).
#[test]
fn a_sweep_refuses_a_training_seed_among_its_evaluation_seeds() {
    let dir = Scratch::new("executor-sweep");
    // Training episodes on seeds 2 and 3; the sweep evaluates on seeds 1..=3.
    let base = Scenario { training: TrainingConfig { seed_base: 2, ..short(ControllerKind::Annsmc, 1).training }, ..short(ControllerKind::Annsmc, 1) };
    let spec = armlab::sweep::SweepSpec {
        base,
        arms: vec![armlab::sweep::ArmEntry::plain(urdf("two_link.urdf"))],
        controllers: vec![ControllerKind::Annsmc],
        seeds: vec![1, 2, 3],
        shard: armlab::sweep::Shard::ALL,
        jobs: 1,
        out_dir: dir.join("out"),
        logs: false,
        force: false,
    };
    let e = refused(armlab::sweep::run_sweep(&spec, &|_| {}), "seeds 2 and 3 trained the network");
    assert!(e.contains("`seed` = 2") && e.contains("trained on episode seeds [2, 3]"), "{e}");
}
