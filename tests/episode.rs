//! A run stepped from outside ([`armlab::Episode`]) is the crate's loop: driven with a PD law's
//! torques it gives the run of the same PD as a [`Control`] (an independent path: the batch
//! loop), step for step and bit for bit; stopped early it is a failed run whose log reads back;
//! a command of the wrong length is an error and the episode goes on; a non-finite command
//! ends it as diverged.

#[path = "support/scratch.rs"]
mod scratch;
use scratch::Scratch;
use armlab::episode::STOPPED;
use armlab::{Control, Episode, Error, Experiment, Observation, Scenario, Target};
use std::path::PathBuf;

fn urdf(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("urdf").join(name)
}

const KP: f64 = 60.0;
const KD: f64 = 8.0;

fn pd(q: &[f64], qd: &[f64], q_ref: &[f64], qd_ref: &[f64], tau: &mut [f64]) {
    for i in 0..q.len() {
        tau[i] = -KP * (q[i] - q_ref[i]) - KD * (qd[i] - qd_ref[i]);
    }
}

struct Pd;
impl Control for Pd {
    fn control(&mut self, _t: f64, q: &[f64], qd: &[f64], r: &Target, tau: &mut [f64]) {
        pd(q, qd, r.q, r.qd, tau);
    }
}

fn scenario(arm: &str, duration: f64) -> Scenario {
    Scenario { urdf: urdf(arm), duration, seed: 4, ..Scenario::default() }
}

fn command(o: &Observation) -> Vec<f64> {
    let mut tau = vec![0.0; o.q.len()];
    pd(&o.q, &o.qd, &o.q_ref, &o.qd_ref, &mut tau);
    tau
}

#[test]
fn an_episode_driven_by_a_pd_is_the_pd_run_bit_for_bit() {
    for arm in ["two_link.urdf", "arms/three_link.urdf"] {
        let s = scenario(arm, 0.3);
        let batch = Experiment::from_scenario(s.clone()).custom(Pd).run().unwrap();
        let (mut ep, mut obs) = Episode::start(&s, None).unwrap();
        assert_eq!(obs.t, 0.0);
        let mut steps = 0;
        let result = loop {
            let out = ep.step(&command(&obs)).unwrap();
            steps += 1;
            obs = out.observation;
            assert_eq!(obs.t, steps as f64 * s.dt, "{arm}: the observation after step {steps}");
            if let Some(r) = out.ended {
                break r;
            }
        };
        assert_eq!(steps, 300, "{arm}");
        assert!(result.ok(), "{arm}: {:?}", result.report.failure);
        assert_eq!(result.t, batch.t, "{arm}");
        for (name, a, b) in [("q", &result.q, &batch.q), ("qd", &result.qd, &batch.qd), ("tau", &result.tau, &batch.tau), ("e", &result.e, &batch.e), ("q_ref", &result.q_ref, &batch.q_ref)] {
            assert_eq!(a, b, "{arm}: {name}");
        }
        assert_eq!(result.report.metrics, batch.report.metrics, "{arm}");
        // The last observation is the state the plant reached after the last step.
        let last = batch.q.nrows() - 1;
        assert_ne!(obs.q[0], batch.q[(last, 0)], "{arm}: the observation is after the last recorded step");
    }
}

#[test]
fn an_episode_stopped_early_is_a_failed_run_whose_log_reads_back() {
    let dir = Scratch::new("episode");
    let log = dir.join("stopped.mcap");
    let s = Scenario { log_every: 1, ..scenario("two_link.urdf", 1.0) };
    let (mut ep, mut obs) = Episode::start(&s, Some(log.clone())).unwrap();
    for _ in 0..10 {
        obs = ep.step(&command(&obs)).unwrap().observation;
    }
    let r = ep.stop().unwrap();
    assert_eq!(r.report.status, "failed");
    assert_eq!(r.report.steps, 10);
    assert!(r.report.failure.as_deref().unwrap().contains(STOPPED), "{:?}", r.report.failure);
    let back = armlab::read_run_log(&log).unwrap();
    assert_eq!(back.t.len(), 10);
    assert_eq!(back.q, r.q);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_command_of_the_wrong_length_is_an_error_and_the_episode_goes_on() {
    let (mut ep, obs) = Episode::start(&scenario("two_link.urdf", 0.01), None).unwrap();
    match ep.step(&[1.0, 2.0, 3.0]) {
        Err(Error::InvalidParameter { field, value, .. }) => assert_eq!((field.as_str(), value.as_str()), ("action", "3 values")),
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
    let out = ep.step(&command(&obs)).unwrap();
    assert!(out.ended.is_none());
    assert_eq!(out.observation.t, 0.001);
}

#[test]
fn a_non_finite_command_ends_the_episode_as_diverged() {
    let (mut ep, obs) = Episode::start(&scenario("two_link.urdf", 0.01), None).unwrap();
    let out = ep.step(&[f64::NAN, 0.0]).unwrap();
    let r = out.ended.expect("the run ended");
    assert_eq!(r.report.status, "diverged");
    assert_eq!(r.report.steps, 0);
    assert_eq!(out.observation, obs, "no step was taken: the state is the one before it");
    assert!(matches!(ep.step(&[0.0, 0.0]), Err(Error::InvalidParameter { .. })), "an ended episode refuses commands");
}
