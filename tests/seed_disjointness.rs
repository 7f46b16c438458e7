//! No evaluation run may have been seen in training: `run`, `compare` and `sweep` refuse
//! evaluation seeds that a loaded weights file records among its training episode seeds,
//! with an error naming the seed and the file.

mod common;
use common::scratch::Scratch;
use armlab::compare::{compare, CompareOptions};
use armlab::controller::Network;
use armlab::run::LogOptions;
use armlab::execute::run;
use armlab::scenario::{ControllerKind, Scenario};
use armlab::sweep::{run_sweep, training_key, Shard, SweepSpec};
use armlab::train::{Provenance, TrainingConfig, WeightsFile};
use armlab::arm::Arm;

/// A weights file that says it was trained on episode seeds 2 and 5.
fn weights_trained_on(seeds: Vec<u64>) -> WeightsFile {
    let arm = common::arm("two_link.urdf");
    let p = Provenance {
        urdf: arm.source.clone(),
        urdf_sha256: arm.hash(),
        plant: "rapier".into(),
        armlab_version: "test".into(),
        training: TrainingConfig::default(),
        episode_seeds: seeds,
        loss_per_episode: vec![1.0, 1.0],
        dt: 0.001,
        duration: 20.0,
        disturbance: armlab::joints::PerJoint::all(1.0),
        partial: false,
    };
    WeightsFile::new(&Network::random(2, 3, 0.5, 0.1, TrainingConfig::default().hidden_for(2)).unwrap(), p)
}

fn dir(name: &str) -> Scratch {
    Scratch::new(&format!("seeds-{name}"))
}

#[test]
fn run_refuses_a_seed_the_weights_were_trained_on() {
    let d = dir("run");
    let path = d.join("w.json");
    weights_trained_on(vec![2, 5]).save(&path, true).unwrap();
    let s = Scenario { controller: ControllerKind::Annsmc, duration: 0.01, weights: Some(path.clone()), seed: 5, ..Scenario::default() };
    let e = run(&s, &LogOptions::default()).unwrap_err().to_string();
    assert!(e.contains("`seed` = 5") && e.contains("w.json") && e.contains("[2, 5]"), "{e}");
    // A disjoint seed runs.
    assert!(run(&Scenario { seed: 3, ..s.clone() }, &LogOptions::default()).is_ok());
    // SMC reads no network: a weights file given to it is refused by name, not ignored, and
    // without one it runs on seed 5.
    let e = run(&Scenario { controller: ControllerKind::Smc, ..s.clone() }, &LogOptions::default()).unwrap_err().to_string();
    assert!(e.contains("controller smc, which has no network") && e.contains("w.json"), "{e}");
    assert!(run(&Scenario { controller: ControllerKind::Smc, weights: None, ..s }, &LogOptions::default()).is_ok());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn compare_refuses_seeds_the_weights_were_trained_on() {
    let d = dir("compare");
    let path = d.join("w.json");
    weights_trained_on(vec![2, 5]).save(&path, true).unwrap();
    let s = Scenario { duration: 0.01, weights: Some(path), ..Scenario::default() };
    let opts = CompareOptions { logs: false, force: true, figures: false, ..CompareOptions::new(vec![1, 2, 3], d.to_path_buf()) };
    let e = compare(&s, &opts, &|_, _, _| {}).unwrap_err().to_string();
    assert!(e.contains("`seed` = 2") && e.contains("w.json"), "{e}");
    assert!(compare(&s, &CompareOptions { seeds: vec![1, 3], ..opts }, &|_, _, _| {}).is_ok());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn sweep_refuses_cached_weights_trained_on_its_seeds() {
    let d = dir("sweep");
    let base = Scenario { duration: 0.01, ..Scenario::default() };
    let urdf = common::urdf_path("two_link.urdf");
    let arm = Arm::load(&urdf, None, &[]).unwrap();
    // Plant a cache entry whose provenance says it was trained on seed 2.
    std::fs::create_dir_all(d.join("cache")).unwrap();
    let cached = d.join("cache").join(format!("weights-{}.json", training_key(&arm, &base).unwrap()));
    weights_trained_on(vec![2, 5]).save(&cached, true).unwrap();
    let spec = SweepSpec {
        base,
        arms: vec![armlab::sweep::ArmEntry::plain(urdf)],
        controllers: vec![ControllerKind::Annsmc],
        seeds: vec![1, 2],
        shard: Shard::ALL,
        jobs: 1,
        out_dir: d.to_path_buf(),
        logs: false,
        force: true,
    };
    let e = run_sweep(&spec, &|_| {}).unwrap_err().to_string();
    assert!(e.contains("`seed` = 2") && e.contains("weights-"), "{e}");
    assert!(run_sweep(&SweepSpec { seeds: vec![1, 3], ..spec }, &|_| {}).is_ok());
    std::fs::remove_dir_all(&d).ok();
}
