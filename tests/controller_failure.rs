//! A user's controller that cannot go on ([`Control::failure`]) stops the run there: the report
//! says failed, with the controller's reason and the step; the tape and the log keep every
//! step before it, and the log reads back ([`armlab::read_run_log`]).

#[path = "support/scratch.rs"]
mod scratch;
use scratch::Scratch;
use armlab::{Control, Experiment, Scenario, Target};
use std::path::PathBuf;

/// Holds still with a PD law, then fails at step `at`.
struct FailsAt {
    at: usize,
    calls: usize,
    failure: Option<String>,
}

impl Control for FailsAt {
    fn control(&mut self, _t: f64, q: &[f64], qd: &[f64], r: &Target, tau: &mut [f64]) {
        if self.calls == self.at {
            self.failure = Some("the user's callback raised ZeroDivisionError".into());
        }
        self.calls += 1;
        for i in 0..q.len() {
            tau[i] = -50.0 * (q[i] - r.q[i]) - 5.0 * qd[i];
        }
    }

    fn failure(&mut self) -> Option<String> {
        self.failure.take()
    }

    fn name(&self) -> &str {
        "fails-at"
    }
}

#[test]
fn a_failing_controller_stops_the_run_and_its_log_reads_back() {
    let dir = Scratch::new("controller-failure");
    let log = dir.join("failed.mcap");
    let s = Scenario { urdf: PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("urdf/two_link.urdf"), duration: 0.1, log_every: 1, ..Scenario::default() };
    let r = Experiment::from_scenario(s).custom(FailsAt { at: 7, calls: 0, failure: None }).log(&log).run().unwrap();
    assert_eq!(r.report.status, "failed");
    assert_eq!(r.report.steps, 7);
    let failure = r.report.failure.clone().unwrap();
    assert_eq!(failure, "controller fails-at failed at t = 0.0070 s (step 7): the user's callback raised ZeroDivisionError");
    assert_eq!(r.t.len(), 7, "the failing step is not recorded: it has no command");
    let back = armlab::read_run_log(&log).unwrap();
    assert_eq!(back.t, r.t);
    assert_eq!(back.tau, r.tau);
    let events: Vec<String> = armlab::log::read::read_validated(&log)
        .unwrap()
        .into_iter()
        .filter(|m| m.channel.topic == "/metrics")
        .map(|m| String::from_utf8_lossy(&m.data).into_owned())
        .collect();
    assert!(events.last().unwrap().contains("ZeroDivisionError"), "the final /metrics message carries the failure: {:?}", events.last());
    std::fs::remove_dir_all(&dir).unwrap();
}
