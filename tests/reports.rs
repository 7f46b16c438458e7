//! Report files say what they are, and the command line's defaults put files where a user
//! expects them: `rerun` reads a report's `kind` (it guesses nothing from other fields), refuses
//! a file without one by name, does not panic on short hashes; `run` of a neural controller
//! without weights writes the network it trains beside its log, not into the working directory.

mod common;
use common::scratch::Scratch;

use common::CappedOutput;
use std::path::Path;
use std::process::Command;

fn tmp(name: &str) -> Scratch {
    Scratch::new(&format!("reports-{name}"))
}

/// Runs armlab in `cwd`; exit code, stdout, stderr.
fn armlab(cwd: &Path, args: &[&str]) -> (i32, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_armlab")).current_dir(cwd).args(args).output_capped();
    (o.status.code().unwrap_or(-1), String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
}

fn paper_urdf() -> String {
    common::urdf_path("two_link.urdf").display().to_string()
}

#[test]
fn a_run_report_says_its_kind_and_one_without_it_is_refused_by_name() {
    let dir = tmp("kind");
    let m = dir.join("m.json");
    let (code, _, err) = armlab(&dir, &["run", "--urdf", &paper_urdf(), "--duration", "0.5", "--no-log", "--metrics", m.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&m).unwrap()).unwrap();
    assert_eq!(v["kind"], "armlab-run-report");
    let (code, out, err) = armlab(&dir, &["rerun", m.to_str().unwrap(), "--out", dir.join("re").to_str().unwrap()]);
    assert!(code == 0 && out.contains("identical to the report"), "exit {code}: {out} {err}");

    // Without its kind (as written before reports said it), or of another kind: refused, named.
    let old = dir.join("old.json");
    v.as_object_mut().unwrap().remove("kind");
    std::fs::write(&old, v.to_string()).unwrap();
    let (code, _, err) = armlab(&dir, &["rerun", old.to_str().unwrap(), "--out", dir.join("re2").to_str().unwrap()]);
    assert!(code == 2 && err.contains("old.json") && err.contains("no `kind` field") && !err.contains("panicked"), "exit {code}: {err}");
    v["kind"] = "armlab-sweep-summary".into();
    std::fs::write(&old, v.to_string()).unwrap();
    let (code, _, err) = armlab(&dir, &["rerun", old.to_str().unwrap(), "--out", dir.join("re3").to_str().unwrap()]);
    assert!(code == 2 && err.contains("old.json") && err.contains("'armlab-sweep-summary'"), "exit {code}: {err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_comparison_report_reruns_with_short_hashes_without_panicking() {
    let dir = tmp("compare");
    let out = dir.join("cmp");
    let (code, _, err) = armlab(&dir, &["compare", "--urdf", &paper_urdf(), "--duration", "0.3", "--seeds", "1", "--no-logs", "--no-figures", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let report = out.join("report.json");
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(v["kind"], "armlab-compare-report");
    // Hashes shorter than the 12 characters the messages show (armlab 0.1.0 at 37eaf59
    // panicked here, exit 101).
    v["urdf_sha256"] = "abc12".into();
    v["weights"]["sha256"] = "ff".into();
    // A report written before `train_seeds` existed: one training seed.
    v.as_object_mut().unwrap().remove("train_seeds");
    std::fs::write(&report, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let (code, stdout, err) = armlab(&dir, &["rerun", report.to_str().unwrap(), "--out", dir.join("re").to_str().unwrap()]);
    assert!(code == 0 && stdout.contains("sha256 abc12") && stdout.contains("10 of 10 identical"), "exit {code}: {stdout} {err}");
    // Each run's recorded identity is checked too: the same experiments.
    assert!(stdout.contains("the same experiments (10 identities match)"), "{stdout}");
    // A run whose recorded identity is another experiment's is named.
    v["runs"][0]["identity"] = "0".repeat(64).into();
    std::fs::write(&report, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let (code, stdout, err) = armlab(&dir, &["rerun", report.to_str().unwrap(), "--out", dir.join("re2").to_str().unwrap()]);
    assert!(code == 0 && stdout.contains("NOT the report's experiments: 1 of 10 runs' identities differ") && stdout.contains(&format!("has changed): {} seed 1", v["runs"][0]["controller"].as_str().unwrap())), "exit {code}: {stdout} {err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_neural_run_without_weights_trains_them_beside_its_log() {
    let dir = tmp("weights");
    let args = ["run", "--urdf", &paper_urdf(), "--controller", "annsmc", "--duration", "0.3"];
    let (code, _, err) = armlab(&dir, &args);
    assert_eq!(code, 0, "{err}");
    assert!(dir.join("runs/annsmc-seed1.mcap").is_file(), "{err}");
    assert!(dir.join("runs/annsmc-seed1.weights.json").is_file(), "{err}");
    assert!(!dir.join("weights.json").exists(), "a network written into the working directory");
    assert!(err.contains("runs/annsmc-seed1.weights.json"), "{err}");
    // A second run refuses to overwrite them, naming the log; with --force it replaces both.
    let (code, _, err) = armlab(&dir, &args);
    assert!(code == 2 && err.contains("annsmc-seed1.mcap") && err.contains("--force"), "exit {code}: {err}");
    let mut forced = args.to_vec();
    forced.push("--force");
    let (code, _, err) = armlab(&dir, &forced);
    assert_eq!(code, 0, "{err}");
    // With --metrics, beside the metrics file.
    let m = dir.join("m.json");
    let (code, _, err) = armlab(&dir, &["run", "--urdf", &paper_urdf(), "--controller", "nnsmc", "--duration", "0.3", "--no-log", "--metrics", m.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(dir.join("m.weights.json").is_file(), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_controller_with_no_completed_run_is_not_defined_anywhere_in_the_report() {
    // Every ANNSMC run diverges (huge adaptation rates; a low speed bound). Before, its row read
    // `0 ± 0` and "ISE reduction of ANNSMC over NNSMC: 100.00%".
    let dir = tmp("none");
    let scenario = dir.join("diverge.toml");
    std::fs::write(
        &scenario,
        format!("urdf = {:?}\nduration = 2.0\nmax_velocity = 4.0\n[adaptive]\neta1 = 1e6\neta2 = 1e6\np = -1e6\nmb = 1e9\nmb2 = 1e9\n", paper_urdf()),
    )
    .unwrap();
    let out = dir.join("cmp");
    let (code, _, err) = armlab(&dir, &["compare", "--scenario", scenario.to_str().unwrap(), "--seeds", "2", "--no-logs", "--no-figures", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 1, "a comparison with failed runs exits 1: {err}");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let row = md.lines().find(|l| l.starts_with("| annsmc |")).unwrap_or_else(|| panic!("{md}"));
    assert!(row.contains("not defined (no completed run)") && row.ends_with("2 of 2 |") && !row.contains(" 0 ± 0 "), "{row}");
    let line = md.lines().find(|l| l.starts_with("ISE reduction of ANNSMC over NNSMC")).unwrap();
    assert!(line.contains("not defined") && !line.contains('%'), "{line}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let ann = v["summary"].as_array().unwrap().iter().find(|c| c["controller"] == "annsmc").unwrap();
    assert!(ann["ise"]["mean"].as_array().unwrap().iter().all(|m| m.is_null()), "{}", ann["ise"]);
    assert!(ann["ise"]["std"].as_array().unwrap().iter().all(|m| m.is_null()), "a spread of no run is not defined either: {}", ann["ise"]);
    assert!(v["annsmc_vs_nnsmc_ise_reduction"].as_array().unwrap().iter().all(|m| m.is_null()));
    // The controllers that completed still have their numbers.
    let smc = md.lines().find(|l| l.starts_with("| smc |")).unwrap();
    assert!(!smc.contains("not defined") && smc.ends_with("0 of 2 |"), "{smc}");
    // And the report reads back (NaN is written as null and read as not defined).
    let (code, stdout, err) = armlab(&dir, &["rerun", out.join("report.json").to_str().unwrap(), "--out", dir.join("re").to_str().unwrap()]);
    assert!(stdout.contains("20 of 20 identical"), "exit {code}: {stdout} {err}");
    std::fs::remove_dir_all(&dir).ok();
}
