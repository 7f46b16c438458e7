//! Ctrl-C loses nothing: SIGINT sent to a real `armlab` child during run, compare, sweep and
//! train; each exits 130, every open log reads back with CRC checks, and the results written
//! are marked partial.

mod common;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("armlab-int-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_armlab"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits until `ready` holds (or 20 s), sends SIGINT, and waits (bounded) for the exit code.
fn interrupt(mut child: Child, ready: impl Fn() -> bool) -> (i32, String) {
    let start = Instant::now();
    while !ready() && start.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_millis(300));
    let st = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(st.success());
    let deadline = Instant::now() + Duration::from_secs(30);
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
            return (status.code().unwrap_or(-1), err);
        }
        if Instant::now() > deadline {
            child.kill().ok();
            panic!("child did not stop within 30 s of SIGINT");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn crc_read(path: &Path) -> Vec<mcap::Message<'static>> {
    let msgs = armlab::log::read::read_validated(path).expect("CRC-checked read");
    let bytes = std::fs::read(path).unwrap();
    assert!(mcap::Summary::read(&bytes).unwrap().is_some(), "{}: no summary (not finalized)", path.display());
    msgs
}

#[test]
fn sigint_during_run_finalizes_the_log_and_marks_metrics_partial() {
    let d = tmp("run");
    let (log, met) = (d.join("long.mcap"), d.join("long.json"));
    let child = spawn(&["run", "--duration", "400", "--out", log.to_str().unwrap(), "--metrics", met.to_str().unwrap()]);
    let (code, err) = interrupt(child, || log.is_file());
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
fn sigint_during_compare_sweep_and_train_writes_partial_results() {
    let d = tmp("multi");
    // Weights for compare, trained quickly.
    let w = d.join("w.json");
    let o = Command::new(env!("CARGO_BIN_EXE_armlab"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["train", "--duration", "1", "--out", w.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let cmp = d.join("cmp");
    let child = spawn(&["compare", "--weights", w.to_str().unwrap(), "--duration", "100", "--seeds", "2", "--no-figures", "--out", cmp.to_str().unwrap()]);
    let (code, err) = interrupt(child, || cmp.join("smc-seed1.mcap").is_file());
    assert_eq!(code, 130, "{err}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(cmp.join("report.json")).unwrap()).unwrap();
    assert_eq!(v["partial"], true);
    assert!(v["runs"].as_array().unwrap().iter().any(|r| r["status"] == "interrupted"));
    assert!(std::fs::read_to_string(cmp.join("report.md")).unwrap().contains("PARTIAL RESULT"));
    for e in std::fs::read_dir(&cmp).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "mcap") {
            crc_read(&p);
        }
    }

    let sw = d.join("sweep");
    let child = spawn(&["sweep", "--controllers", "smc", "--seeds", "6", "--duration", "100", "--out", sw.to_str().unwrap()]);
    let (code, err) = interrupt(child, || sw.is_dir());
    assert_eq!(code, 130, "{err}");
    let csv = std::fs::read_to_string(sw.join("runs.csv")).unwrap();
    assert_eq!(csv.lines().count(), 8, "the study line, the header and a row for every run");
    assert!(csv.contains(",interrupted,"), "{csv}");
    assert!(std::fs::read_to_string(sw.join("summary.md")).unwrap().contains("PARTIAL"));

    let wp = d.join("partial.json");
    let child = spawn(&["train", "--duration", "40", "--episodes", "50", "--out", wp.to_str().unwrap()]);
    let start = Instant::now();
    // Let at least one 40 s episode (about 0.4 s) complete.
    let (code, err) = interrupt(child, || start.elapsed() > Duration::from_millis(1500));
    assert_eq!(code, 130, "{err}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&wp).unwrap()).unwrap();
    assert_eq!(v["provenance"]["partial"], true);
    let n = v["provenance"]["loss_per_episode"].as_array().unwrap().len();
    assert!((1..50).contains(&n), "{n} episodes");
    std::fs::remove_dir_all(&d).ok();
}
