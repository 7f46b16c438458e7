//! A run's MCAP log read back ([`armlab::read_run_log`]) holds the run's tape: with a sample
//! every step, each array equals the [`armlab::RunResult`]'s bit for bit (the run keeps its
//! tape in memory: an independent path), the joint names and the resolved scenario too; with
//! the default `log_every` it holds every 20th row. A file that is no run log is a named error.

#[path = "support/scratch.rs"]
mod scratch;
use scratch::Scratch;
use armlab::{read_run_log, ControllerKind, Error, Experiment, Scenario};
use std::path::PathBuf;

/// A scratch folder of the test's own, and the file `name` in it.
fn temp(name: &str) -> (Scratch, PathBuf) {
    let dir = Scratch::new(&format!("log-tape-{name}"));
    let path = dir.join(name);
    (dir, path)
}

#[test]
fn a_log_of_every_step_reads_back_as_the_runs_tape() {
    let (_dir, log) = temp("every.mcap");
    let s = Scenario { urdf: PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("urdf/arms/three_link.urdf"), duration: 0.2, log_every: 1, seed: 9, ..Scenario::default() };
    let r = Experiment::from_scenario(s).controller(ControllerKind::Smc).log(&log).run().unwrap();
    assert!(r.ok());
    let back = read_run_log(&log).unwrap();
    assert_eq!(back.joint_names, r.joint_names);
    assert_eq!(back.controller, "smc");
    assert_eq!(&back.scenario, r.scenario());
    assert_eq!(back.t, r.t);
    for (name, a, b) in [("q", &back.q, &r.q), ("qd", &back.qd, &r.qd), ("q_ref", &back.q_ref, &r.q_ref), ("qd_ref", &back.qd_ref, &r.qd_ref), ("tau", &back.tau, &r.tau), ("e", &back.e, &r.e)] {
        assert_eq!((a.nrows(), a.ncols()), (200, 3), "{name}");
        assert_eq!(a, b, "{name}");
    }
}

#[test]
fn under_measurement_noise_the_logs_e_is_the_true_error_and_the_controllers_is_e_measured() {
    // One name per signal: `e` is q - q_d from the true state in the log and in the result;
    // the controller's error, from the noisy measurement, is `e_measured` and differs from it.
    let (_dir, log) = temp("noisy.mcap");
    let noise = armlab::scenario::MeasurementNoise { q_std: 0.01, qd_std: 0.0 };
    let s = Scenario { urdf: PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("urdf/two_link.urdf"), duration: 0.05, log_every: 1, measurement_noise: noise, ..Scenario::default() };
    let r = Experiment::from_scenario(s).controller(ControllerKind::Smc).log(&log).run().unwrap();
    let back = read_run_log(&log).unwrap();
    let true_error = &back.q - &back.q_ref;
    assert_eq!(back.e, true_error, "the log's e is q - q_ref of the true state");
    assert_eq!(r.e, true_error);
    // The measured error is off by the noise: about 0.01 rad per sample, never all equal.
    let gap = (&r.e_measured - &r.e).abs().max();
    assert!(gap > 1e-3 && gap < 0.1, "measured vs true error differ by the noise (0.01 rad sd): {gap}");
    std::fs::remove_file(&log).ok();
}

#[test]
fn a_log_of_every_20th_step_holds_every_20th_row() {
    let (_dir, log) = temp("sampled.mcap");
    let s = Scenario { urdf: PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("urdf/two_link.urdf"), duration: 0.2, ..Scenario::default() };
    let r = Experiment::from_scenario(s).log(&log).run().unwrap();
    let back = read_run_log(&log).unwrap();
    assert_eq!(back.t.len(), 10);
    for (k, i) in (0..200).step_by(20).enumerate() {
        assert_eq!(back.t[k], r.t[i]);
        assert_eq!(back.qd[(k, 1)], r.qd[(i, 1)]);
    }
}

#[test]
fn a_file_that_is_no_run_log_is_a_named_error() {
    let (_dir, path) = temp("not-a-log.mcap");
    std::fs::write(&path, b"not an mcap file").unwrap();
    match read_run_log(&path) {
        Err(e @ Error::Log { .. }) => assert!(e.to_string().starts_with(&path.display().to_string()), "{e}"),
        other => panic!("expected a log error, got {other:?}"),
    }
    let (_absent_dir, absent) = temp("absent.mcap");
    match read_run_log(&absent) {
        Err(Error::Io { error, .. }) => assert_eq!(error.kind(), std::io::ErrorKind::NotFound),
        other => panic!("expected a not-found error, got {other:?}"),
    }
}
