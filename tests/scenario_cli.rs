//! Scenarios load from TOML with the paper's defaults for absent fields; impossible values are
//! refused with the field and value named; the CLI exits non-zero with a clear message and no
//! panic on bad input, and writes the metrics JSON with the documented keys.

mod common;
use common::scratch::Scratch;
#[allow(unused_imports)]
use common::CappedOutput;
use armlab::scenario::Scenario;
use armlab::Error;
use std::process::Command;

#[test]
fn toml_overrides_and_defaults() {
    let s = Scenario::from_toml_str("duration = 5.0\nseed = 7\n[gains]\nbeta = [4.0, 6.0]\n", "t.toml").unwrap();
    assert_eq!((s.duration, s.seed, s.gains.beta.values()), (5.0, 7, &[4.0, 6.0][..]));
    // Absent fields keep defaults: k = 1.5 on every joint (one value for all).
    assert_eq!(s.gains.k.for_joints(2, "gains.k").unwrap().values(), [1.5, 1.5], "absent fields keep defaults");
    assert_eq!(s.dt, 0.001);
    // Round trip: a serialized scenario reads back identical.
    let text = toml::to_string(&s).unwrap();
    assert_eq!(Scenario::from_toml_str(&text, "rt.toml").unwrap(), s);
}

#[test]
fn bad_scenarios_name_field_and_value() {
    let cases: &[(&str, &str)] = &[
        ("dt = 0.0", "`dt` = 0"),
        ("dt = -0.001", "`dt` = -0.001"),
        ("dt = 0.003", "whole number of steps"),
        ("duration = -1.0", "`duration` = -1"),
        ("disturbance = -0.5", "`disturbance` = -0.5"),
        ("[measurement_noise]\nq_std = -1.0", "measurement_noise.q_std"),
        ("[gains]\nbeta = [5.0, -1.0]", "gains.beta[1]"),
        ("[gains]\ndelta = 0.0", "gains.delta"),
        ("[gains]\nk = [-1.0, 1.0]", "gains.k[0]"),
        ("[engine]\nsolver_iterations = 0", "engine.solver_iterations"),
        ("[engine]\nsolver_iterations = 1001", "engine.solver_iterations"),
    ];
    for (text, needle) in cases {
        let e = Scenario::from_toml_str(text, "bad.toml").unwrap_err();
        assert!(matches!(e, Error::InvalidParameter { .. }), "{text}: {e:?}");
        assert!(e.to_string().contains(needle), "{text}: {e}");
    }
    let e = Scenario::from_toml_str("dtt = 0.001", "typo.toml").unwrap_err();
    assert!(matches!(e, Error::ScenarioParse { .. }) && e.to_string().contains("typo.toml") && e.to_string().contains("dtt"), "{e}");
    let e = Scenario::from_toml_str("controller = \"lqr\"", "ctl.toml").unwrap_err();
    assert!(e.to_string().contains("lqr"), "{e}");
    // Per-joint values are one for every joint or one per joint: a single-element list is the
    // former; a count that is neither is refused when the scenario is resolved for its arm.
    let one = Scenario::from_toml_str("[gains]\nbeta = [5.0]", "dim.toml").unwrap();
    assert_eq!(one.gains.beta.for_joints(2, "gains.beta").unwrap().values(), [5.0, 5.0]);
    let three = Scenario::from_toml_str("[gains]\nbeta = [5.0, 4.0, 3.0]", "dim.toml").unwrap();
    let e = armlab::run::Setup::from_scenario(&three).unwrap_err();
    assert!(matches!(e, Error::InvalidParameter { .. }), "{e:?}");
    assert!(e.to_string().contains("gains.beta") && e.to_string().contains("3 values") && e.to_string().contains("2 joints"), "{e}");
}

fn armlab(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_armlab"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output_capped()
}

#[test]
fn cli_bad_inputs_exit_nonzero_without_panic() {
    let cases: &[(&[&str], &str)] = &[
        (&["run", "--urdf", "urdf/missing.urdf", "--no-log"], "urdf/missing.urdf"),
        (&["run", "--dt", "0", "--no-log"], "`dt` = 0"),
        (&["run", "--beta", "-1", "--no-log"], "`gains.beta` = -1"),
        (&["run", "--beta", "5,-1", "--no-log"], "`gains.beta[1]` = -1"),
        (&["run", "--k", "1,2,3", "--no-log"], "`gains.k` = [1.0, 2.0, 3.0]: has 3 values for an arm of 2 joints"),
        (&["run", "--controller", "lqr", "--no-log"], "lqr"),
        (&["run", "--out", "/nonexistent-dir/x.mcap"], "/nonexistent-dir"),
        (&["run", "--scenario", "nowhere.toml"], "nowhere.toml"),
        (&["run", "--out", "Cargo.toml/x.mcap"], "Cargo.toml is not a directory"),
        (&["run", "--metrics", "/nonexistent-dir/m.json", "--no-log"], "output directory /nonexistent-dir does not exist"),
        (&["sweep", "--shard", "3/2", "--seeds", "1"], "`shard` = 3/2"),
        (&["compare", "--seeds", "0", "--no-logs", "--out", "/tmp/armlab-cli-seeds0"], "`seeds` = 0"),
        (&["run", "--log-every", "0", "--out", "/tmp/armlab-cli-log-every-0.mcap"], "`log_every` = 0"),
        (&["run", "--log-every", "5", "--no-log"], "--log-every is refused: --no-log writes no log"),
        (&["compare", "--seed", "7", "--seeds", "1", "--no-logs", "--out", "/tmp/armlab-cli-seed7"], "--seed is refused: compare runs the evaluation seeds 1..=N"),
        (&["run", "--controller", "annsmc", "--weights", "nowhere.json", "--no-log"], "nowhere.json"),
        (&["sweep", "--weights", "w.json", "--seeds", "1", "--out", "/tmp/armlab-cli-sweep-weights"], "a sweep does not take a weights file"),
    ];
    for (args, needle) in cases {
        let out = armlab(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
        assert!(err.contains(needle), "{args:?}: stderr lacks {needle:?}: {err}");
    }
}

#[test]
fn cli_run_writes_metrics_json() {
    let dir = Scratch::new("cli");
    let metrics = dir.join("m.json");
    let log = dir.join("r.mcap");
    let out = armlab(&[
        "run", "--urdf", "urdf/two_link.urdf", "--controller", "smc", "--duration", "2", "--dt", "0.001", "--seed", "1",
        "--noise", "1.0", "--out", log.to_str().unwrap(), "--metrics", metrics.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&metrics).unwrap()).unwrap();
    for key in ["controller", "urdf", "seed", "duration_s", "dt_s", "steps", "ise", "settle_s", "tv_per_s", "max_abs_tau", "rms_late", "saturated_fraction", "wall_s"] {
        assert!(!v[key].is_null(), "metrics JSON lacks {key}");
    }
    assert_eq!(v["steps"], 2000);
    assert_eq!(v["ise"].as_array().unwrap().len(), 2);
    assert!(log.is_file());
    // A second run to the same files is refused without --force.
    let again = armlab(&["run", "--duration", "1", "--out", log.to_str().unwrap()]);
    assert!(!again.status.success() && String::from_utf8_lossy(&again.stderr).contains("--force"));
    std::fs::remove_dir_all(&dir).ok();
}
