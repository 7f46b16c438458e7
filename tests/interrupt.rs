//! Ctrl-C loses nothing: SIGINT sent to a real `armlab` child during run, compare, sweep and
//! train; each exits 130 and every open log reads back with CRC checks. Interrupted after some
//! of its work completed, a command writes its results marked partial; interrupted before any
//! of it completed (no training episode, no run), it writes no result file and says so.
//!
//! Every wait is on something the child does (a line on stderr, a message in its log), never
//! on the clock: the moment of the SIGINT does not depend on how fast the machine is. The
//! durations (100 s and 400 s of simulated time) only make sure the work is still running when
//! the signal arrives, milliseconds after the line it waits for.

mod common;
use common::scratch::Scratch;
use common::{mcap_has_message, wait_until, Watched};
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> Scratch {
    Scratch::new(&format!("int-{name}"))
}

fn spawn(args: &[&str]) -> Watched {
    Watched::spawn(Path::new(env!("CARGO_MANIFEST_DIR")), args)
}

fn crc_read(path: &Path) -> Vec<mcap::Message<'static>> {
    let msgs = armlab::log::read::read_validated(path).expect("CRC-checked read");
    let bytes = std::fs::read(path).unwrap();
    assert!(mcap::Summary::read(&bytes).unwrap().is_some(), "{}: no summary (not finalized)", path.display());
    msgs
}

/// Every MCAP in `dir` reads back finalized; returns how many there are.
fn logs_read_back(dir: &Path) -> usize {
    let mut n = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "mcap") {
            crc_read(&p);
            n += 1;
        }
    }
    n
}

/// Weights for `compare --weights`, trained quickly.
fn quick_weights(d: &Path) -> PathBuf {
    let w = d.join("w.json");
    let (code, err) = spawn(&["train", "--duration", "1", "--out", w.to_str().unwrap()]).wait_exit();
    assert_eq!(code, 0, "{err}");
    w
}

#[test]
fn sigint_during_run_finalizes_the_log_and_marks_metrics_partial() {
    let d = tmp("run");
    let (log, met) = (d.join("long.mcap"), d.join("long.json"));
    let child = spawn(&["run", "--duration", "400", "--out", log.to_str().unwrap(), "--metrics", met.to_str().unwrap()]);
    // The run has stepped: its log already holds joint states in a chunk written whole.
    wait_until("the run's log to hold /joint_states", || mcap_has_message(&log, "/joint_states"));
    let (code, err) = child.interrupt();
    assert_eq!(code, 130, "{err}");
    let msgs = crc_read(&log);
    assert!(msgs.iter().any(|m| m.channel.topic == "/joint_states"));
    let last_event = msgs.iter().rfind(|m| m.channel.topic == "/log").unwrap();
    let text = <foxglove::messages::Log as foxglove::Decode>::decode(&last_event.data[..]).unwrap().message;
    assert!(text.contains("interrupted"), "{text}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&met).unwrap()).unwrap();
    assert_eq!(v["status"], "interrupted");
    assert_eq!(v["partial"], true);
    assert!(v["steps"].as_u64().unwrap() < 400_000 && v.get("ise").is_none());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn sigint_during_compare_after_a_run_completed_writes_a_partial_report() {
    let d = tmp("cmp-some");
    let w = quick_weights(&d);
    let cmp = d.join("cmp");
    let mut child = spawn(&["compare", "--weights", w.to_str().unwrap(), "--duration", "100", "--seeds", "2", "--no-figures", "--out", cmp.to_str().unwrap()]);
    child.wait_for_line("armlab compare: run 1 of");
    let (code, err) = child.interrupt();
    assert_eq!(code, 130, "{err}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(cmp.join("report.json")).unwrap()).unwrap();
    assert_eq!(v["partial"], true);
    let runs = v["runs"].as_array().unwrap();
    assert!(runs.iter().any(|r| r["status"] == "interrupted"), "no run interrupted");
    assert!(runs.iter().any(|r| r["status"] == "ok"), "no run completed, though one said so before the SIGINT");
    assert!(std::fs::read_to_string(cmp.join("report.md")).unwrap().contains("PARTIAL RESULT"));
    assert!(logs_read_back(&cmp) >= 2);
    assert!(err.contains("what has completed is written, marked partial"), "{err}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn sigint_during_compare_before_any_run_completed_writes_no_report() {
    let d = tmp("cmp-none");
    let w = quick_weights(&d);
    let cmp = d.join("cmp");
    // An earlier comparison's report, which --force replaces: it must not survive beside the
    // new logs, looking current.
    std::fs::create_dir_all(&cmp).unwrap();
    for f in ["report.json", "report.md"] {
        std::fs::write(cmp.join(f), "an earlier comparison's report").unwrap();
    }
    let mut child = spawn(&["compare", "--weights", w.to_str().unwrap(), "--duration", "400", "--seeds", "2", "--no-figures", "--force", "--out", cmp.to_str().unwrap()]);
    let n = armlab::scenario::ControllerKind::ALL.len() * 2;
    child.wait_for_line(&format!("armlab compare: {n} runs"));
    let (code, err) = child.interrupt();
    assert_eq!(code, 130, "{err}");
    assert!(err.contains(&format!("no report written: interrupted before any of the {n} runs completed")), "{err}");
    for f in ["report.json", "report.md"] {
        assert!(!cmp.join(f).exists(), "{f} written by a comparison with no completed run");
    }
    // The runs that had started have their logs finalized with what they hold.
    assert!(logs_read_back(&cmp) >= 1);

    // Without --weights it trains first: interrupted before the first episode completed,
    // nothing is written either, and the error names the training.
    let cmp = d.join("cmp-train");
    let mut child = spawn(&["compare", "--duration", "400", "--seeds", "2", "--no-figures", "--out", cmp.to_str().unwrap()]);
    child.wait_for_line(&format!("armlab compare: {n} runs"));
    let (code, err) = child.interrupt();
    assert_eq!(code, 130, "{err}");
    assert!(err.contains("no report written: interrupted before the first of"), "{err}");
    assert!(!cmp.join("report.json").exists() && !cmp.join("weights.json").exists());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn sigint_during_sweep_writes_partial_rows_or_nothing() {
    let d = tmp("sweep");
    // After a run completed: a row for every run, the interrupted ones marked so.
    let sw = d.join("some");
    let mut child = spawn(&["sweep", "--controllers", "smc", "--seeds", "6", "--duration", "100", "--out", sw.to_str().unwrap()]);
    child.wait_for_line("armlab sweep: run 1 of 6 done");
    let (code, err) = child.interrupt();
    assert_eq!(code, 130, "{err}");
    let csv = std::fs::read_to_string(sw.join("runs.csv")).unwrap();
    assert_eq!(csv.lines().count(), 7, "the header and a row for every run");
    assert!(csv.contains(",interrupted,"), "{csv}");
    assert!(csv.contains(",ok,"), "{csv}");
    assert!(std::fs::read_to_string(sw.join("summary.md")).unwrap().contains("PARTIAL"));

    // Before any run completed: no results file, and the error says so.
    let sw = d.join("none");
    let mut child = spawn(&["sweep", "--controllers", "smc", "--seeds", "6", "--duration", "400", "--logs", "--out", sw.to_str().unwrap()]);
    child.wait_for_line("armlab sweep: shard 1/1");
    let (code, err) = child.interrupt();
    assert_eq!(code, 130, "{err}");
    assert!(err.contains("no results written: interrupted before any of the shard's 6 runs completed"), "{err}");
    for f in ["runs.csv", "summary.md", "summary.json"] {
        assert!(!sw.join(f).exists(), "{f} written by a sweep with no completed run");
    }
    assert!(logs_read_back(&sw) >= 1, "the interrupted runs' logs are finalized");

    // A sweep with a neural controller trains first: interrupted there, nothing is written.
    let sw = d.join("training");
    let mut child = spawn(&["sweep", "--controllers", "annsmc", "--seeds", "2", "--duration", "400", "--out", sw.to_str().unwrap()]);
    child.wait_for_line("armlab sweep: shard 1/1");
    let (code, err) = child.interrupt();
    assert_eq!(code, 130, "{err}");
    assert!(err.contains("no results written: interrupted before the first of"), "{err}");
    assert!(!sw.join("runs.csv").exists());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn sigint_during_train_keeps_the_completed_episodes_or_writes_nothing() {
    let d = tmp("train");
    // After an episode completed: the weights of the episodes done, marked partial.
    let wp = d.join("partial.json");
    let mut child = spawn(&["train", "--duration", "40", "--episodes", "50", "--out", wp.to_str().unwrap()]);
    child.wait_for_line("armlab train: training episode 1 of 50 done");
    let (code, err) = child.interrupt();
    assert_eq!(code, 130, "{err}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&wp).unwrap()).unwrap();
    assert_eq!(v["provenance"]["partial"], true);
    let n = v["provenance"]["loss_per_episode"].as_array().unwrap().len();
    assert!((1..50).contains(&n), "{n} episodes");

    // At once, before the first episode completed: no file, and the error says so.
    let wn = d.join("none.json");
    let mut child = spawn(&["train", "--duration", "400", "--episodes", "50", "--out", wn.to_str().unwrap()]);
    child.wait_for_line("armlab train: 50 episodes of 400 s");
    let (code, err) = child.interrupt();
    assert_eq!(code, 130, "{err}");
    let want = format!("{}: no weights written: interrupted before the first of 50 training episodes completed", wn.display());
    assert!(err.contains(&want), "{err}");
    assert!(!wn.exists(), "a weights file written with no completed episode");
    std::fs::remove_dir_all(&d).ok();
}
