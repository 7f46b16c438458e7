//! The guards of issue 31, item 1, on every entry point that runs a law armlab did not build:
//! a controller written outside (`Experiment::custom`) and an episode stepped from outside
//! (`Episode`) are recorded as `custom`, so that a rerun of their report is refused by name and
//! never runs another law (it ran ANNSMC before: ISE 0.0314 -> 0.0588); and `Experiment`
//! refuses an evaluation seed its in-memory network was trained on, as the command line does.

#[path = "support/scratch.rs"]
mod scratch;

use armlab::scenario::ControllerKind;
use armlab::{Control, Episode, Experiment, Scenario, Target};
use scratch::Scratch;
use std::path::PathBuf;

fn paper_arm() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("urdf/two_link.urdf")
}

struct Pd;
impl Control for Pd {
    fn control(&mut self, _t: f64, q: &[f64], qd: &[f64], r: &Target, tau: &mut [f64]) {
        for i in 0..q.len() {
            tau[i] = -100.0 * (q[i] - r.q[i]) - 20.0 * (qd[i] - r.qd[i]);
        }
    }
}

/// `armlab::rerun::rerun` of `report` written to a file: its error's text, or `None` when it
/// reran.
fn rerun_error(dir: &Scratch, report: &armlab::RunReport) -> Option<String> {
    let f = dir.join("report.json");
    std::fs::write(&f, serde_json::to_string_pretty(&report.to_json()).unwrap()).unwrap();
    armlab::rerun::rerun(&f, &dir.join("out"), &|_, _| {}).err().map(|e| e.to_string())
}

#[test]
fn a_custom_controllers_report_records_custom_and_its_rerun_is_refused_by_name() {
    let dir = Scratch::new("custom-recorded");
    // The scenario asked for ANNSMC: the run was the PD's, and says so.
    let r = Experiment::new(paper_arm()).controller(ControllerKind::Annsmc).custom(Pd).duration(0.2).run().unwrap();
    assert!(r.ok(), "{:?}", r.report.failure);
    assert_eq!(r.scenario().controller, ControllerKind::Custom);
    assert_eq!(r.report.scenario.controller, ControllerKind::Custom);
    let e = rerun_error(&dir, &r.report).expect("a custom run's report is not rerun");
    assert!(e.contains("custom") && e.contains("armlab cannot build it again"), "{e}");
    // A built-in's report reruns.
    let smc = Experiment::new(paper_arm()).controller(ControllerKind::Smc).duration(0.2).run().unwrap();
    assert_eq!(rerun_error(&dir, &smc.report), None);
}

#[test]
fn an_episodes_report_records_custom_and_its_rerun_is_refused_by_name() {
    let dir = Scratch::new("episode-recorded");
    let s = Scenario { urdf: paper_arm(), duration: 0.01, controller: ControllerKind::Smc, ..Scenario::default() };
    let (mut ep, mut obs) = Episode::start(&s, None).unwrap();
    let result = loop {
        let tau: Vec<f64> = obs.q.iter().map(|q| -10.0 * q).collect();
        let out = ep.step(&tau).unwrap();
        obs = out.observation;
        if let Some(r) = out.ended {
            break r;
        }
    };
    assert!(result.ok(), "{:?}", result.report.failure);
    assert_eq!(result.report.scenario.controller, ControllerKind::Custom, "the torques were the caller's, not SMC's");
    let e = rerun_error(&dir, &result.report).expect("an episode's report is not rerun");
    assert!(e.contains("custom") && e.contains("armlab cannot build it again"), "{e}");
}

#[test]
fn experiment_refuses_an_evaluation_seed_its_network_was_trained_on() {
    // The network is trained here on the training episodes' seeds 1000000..; evaluating on the
    // first of them is refused by name, as `armlab run --seed 1000000` is.
    let e = Experiment::new(paper_arm()).controller(ControllerKind::Nnsmc).seed(1_000_000).duration(0.2).run().unwrap_err().to_string();
    assert!(e.contains("1000000") && e.contains("seed"), "{e}");
    assert!(Experiment::new(paper_arm()).controller(ControllerKind::Nnsmc).seed(1).duration(0.2).run().unwrap().ok());
}
