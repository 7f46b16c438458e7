//! No panic on a closed pipe: `armlab ... | head -1` closes armlab's stdout early. Real child
//! processes get a stdout (and, once, a stderr) whose reading end is already closed, so every
//! print fails with EPIPE; each command still does all its work (its files are written), exits
//! with its normal status and prints no panic. Without the handling, std's println! panics
//! ("failed printing to stdout: Broken pipe", exit 101).

#[path = "support/scratch.rs"]
mod scratch;
use scratch::Scratch;
use std::path::Path;
use std::process::{Command, Output, Stdio};

fn tmp(name: &str) -> Scratch {
    Scratch::new(&format!("pipe-{name}"))
}

/// Runs armlab with `args`; stdout (and stderr when `close_stderr`) is a pipe nobody reads.
fn armlab_closed(args: &[&str], close_stderr: bool) -> Output {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_armlab"));
    cmd.current_dir(env!("CARGO_MANIFEST_DIR")).args(args).stdin(Stdio::null()).stdout(writer);
    if close_stderr {
        let (r2, w2) = std::io::pipe().unwrap();
        drop(r2);
        cmd.stderr(w2);
    } else {
        cmd.stderr(Stdio::piped());
    }
    cmd.output().unwrap()
}

fn armlab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_armlab")).current_dir(env!("CARGO_MANIFEST_DIR")).args(args).stdin(Stdio::null()).output().unwrap()
}

fn ok_quietly(o: &Output, what: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked") && !err.contains("Broken pipe"), "{what}: {err}");
    assert_eq!(o.status.code(), Some(0), "{what}: {err}");
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn closed_stdout_is_not_a_panic_and_loses_nothing() {
    let d = tmp("all");
    // merge | head -1, the reported case, on two shards (0-based --shard-index).
    let study = d.join("study");
    for i in ["0", "1"] {
        let o = armlab(&["sweep", "--controllers", "smc", "--seeds", "2", "--duration", "0.2", "--shard-index", i, "--shard-count", "2", "--out", s(&study)]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    assert!(study.join("runs-shard-1-of-2.csv").is_file() && study.join("runs-shard-2-of-2.csv").is_file());
    let merged = study.join("merged");
    let o = armlab_closed(&["merge", s(&study), "--out", s(&merged)], false);
    ok_quietly(&o, "merge");
    assert_eq!(std::fs::read_to_string(merged.join("runs.csv")).unwrap().lines().count(), 1 + 2, "the header and 2 rows");
    assert!(merged.join("runs.study.json").is_file());
    assert!(merged.join("summary.md").is_file());

    // run prints its report before writing the metrics file: the file is still written.
    let m = d.join("m.json");
    let o = armlab_closed(&["run", "--controller", "smc", "--duration", "0.2", "--no-log", "--metrics", s(&m)], false);
    ok_quietly(&o, "run");
    assert!(std::fs::read_to_string(&m).unwrap().contains("\"status\": \"ok\""));
    // Both streams closed (`2>&1 | head -1`), on an unsharded sweep that also writes its summary.
    let w = d.join("whole");
    let o = armlab_closed(&["sweep", "--controllers", "smc", "--seeds", "1", "--duration", "0.2", "--out", s(&w)], true);
    assert_eq!(o.status.code(), Some(0));
    assert!(w.join("runs.csv").is_file() && w.join("summary.json").is_file());
    // An error message to a closed stderr: still the error's exit status, no panic.
    let o = armlab_closed(&["merge", s(&d.join("nowhere"))], true);
    assert_eq!(o.status.code(), Some(2));
    // clap's own output (--help).
    let o = armlab_closed(&["--help"], false);
    ok_quietly(&o, "--help");
    std::fs::remove_dir_all(&d).ok();
}
