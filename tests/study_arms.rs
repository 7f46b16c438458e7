//! A study file of arms (issue 22, item 5): `sweep --arms F` and `compare --arms F` run arms
//! that each need their own options in one study. Here one URDF twice, with different tips:
//! three_link whole (3 joints) and three_link to `link2` with joint 3 locked at 0.3 rad and its
//! own reference (2 joints). Each arm's rows must equal a plain `armlab run` with the same
//! options given as flags, an independent path through the command line.

mod common;
use common::scratch::Scratch;
#[allow(unused_imports)]
use common::CappedOutput;

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> Scratch {
    Scratch::new(&format!("study-arms-{name}"))
}

fn armlab(args: &[&str], paths: &[&Path]) -> std::process::Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_armlab"));
    c.current_dir(root()).args(args);
    for p in paths {
        c.arg(p);
    }
    c.output_capped()
}

/// The study file: relative URDF paths are taken from its folder, so the URDF is copied there.
fn study_file(dir: &Path) -> PathBuf {
    std::fs::copy(root().join("urdf/arms/three_link.urdf"), dir.join("three_link.urdf")).unwrap();
    let f = dir.join("arms.toml");
    std::fs::write(
        &f,
        r#"
[[arm]]
urdf = "three_link.urdf"
name = "whole"

[[arm]]
urdf = "three_link.urdf"
name = "elbow"
tip = "link2"
locks = [["joint3", 0.3]]
[arm.reference]
amplitude = [0.3, 0.2]
"#,
    )
    .unwrap();
    f
}

fn ise(fields: &[&str], header: &[&str], j: usize) -> String {
    fields[header.iter().position(|h| *h == format!("ise_{j}")).unwrap()].to_string()
}

#[test]
fn a_sweep_over_a_study_file_runs_each_arm_with_its_own_tip_locks_and_reference() {
    let dir = scratch("sweep");
    let f = study_file(&dir);
    let out = dir.join("out");
    let o = armlab(&["sweep", "--controllers", "smc", "--seeds", "2", "--duration", "1", "--jobs", "1", "--arms"], &[&f, Path::new("--out"), &out]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let rows: Vec<Vec<&str>> = lines[1..].iter().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 2 * 2, "2 arms x 1 controller x 2 seeds");
    for r in &rows {
        assert_eq!(r[col("status")], "ok", "{r:?}");
        // The elbow arm has two joints, the whole arm three.
        assert_eq!(r[col("ise_3")].is_empty(), r[col("arm")] == "elbow", "{r:?}");
    }
    let labels: std::collections::BTreeSet<&str> = rows.iter().map(|r| r[col("arm")]).collect();
    assert_eq!(labels.into_iter().collect::<Vec<_>>(), ["elbow", "whole"]);
    // Each arm's seed-2 row is the run with the same options as flags.
    let urdf = dir.join("three_link.urdf");
    for (arm, flags, joints) in [("whole", vec![], 3), ("elbow", vec!["--tip", "link2", "--lock", "joint3=0.3", "--ref-amplitude", "0.3,0.2"], 2)] {
        let metrics = dir.join(format!("{arm}.json"));
        let mut args = vec!["run", "--controller", "smc", "--seed", "2", "--duration", "1", "--no-log"];
        args.extend(flags);
        let o = armlab(&args, &[Path::new("--urdf"), &urdf, Path::new("--metrics"), &metrics]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let m: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&metrics).unwrap()).unwrap();
        let row = rows.iter().find(|r| r[col("arm")] == arm && r[col("seed")] == "2").unwrap();
        for j in 1..=joints {
            assert_eq!(ise(row, &header, j), m["ise"][j - 1].as_f64().unwrap().to_string(), "{arm} joint {j}");
        }
    }
    let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(summary.contains("| elbow | smc |") && summary.contains("| whole | smc |"), "{summary}");
    // The study file is part of the study: rerun, the complete file is kept.
    let again = armlab(&["sweep", "--controllers", "smc", "--seeds", "2", "--duration", "1", "--jobs", "1", "--arms"], &[&f, Path::new("--out"), &out]);
    assert!(again.status.success() && String::from_utf8_lossy(&again.stdout).contains("already complete"), "{}", String::from_utf8_lossy(&again.stdout));
}

#[test]
fn compare_over_a_study_file_writes_one_report_per_arm() {
    let dir = scratch("compare");
    let f = study_file(&dir);
    let out = dir.join("out");
    let o = armlab(&["compare", "--seeds", "1", "--duration", "1", "--no-logs", "--no-figures", "--arms"], &[&f, Path::new("--out"), &out]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for (arm, joints, tip) in [("whole", 3, "link3"), ("elbow", 2, "link2")] {
        let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join(arm).join("report.json")).unwrap()).unwrap();
        let runs = report["runs"].as_array().unwrap();
        assert_eq!(runs.len(), 10, "{arm}: ten controllers, one seed");
        assert!(runs.iter().all(|r| r["ise"].as_array().unwrap().len() == joints), "{arm}");
        assert_eq!(report["scenario"]["tip"].as_str().unwrap_or("link3"), tip, "{arm}");
        assert!(report["scenario"]["urdf"].as_str().unwrap().ends_with("three_link.urdf"), "{arm}");
    }
    let elbow: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("elbow/report.json")).unwrap()).unwrap();
    assert_eq!(elbow["scenario"]["locks"], serde_json::json!([["joint3", 0.3]]));
}

#[test]
fn a_bad_study_file_is_refused_by_name() {
    let dir = scratch("bad");
    let f = study_file(&dir);
    let run = |args: &[&str], file: &Path| {
        let o = armlab(args, &[file, Path::new("--out"), &dir.join("out")]);
        assert!(!o.status.success());
        String::from_utf8_lossy(&o.stderr).to_string()
    };
    // Both --arms and --urdf.
    let e = run(&["sweep", "--urdf", "urdf/two_link.urdf", "--seeds", "1", "--arms"], &f);
    assert!(e.contains("--arms") && e.contains("--urdf"), "{e}");
    // A key no arm has.
    let typo = dir.join("typo.toml");
    std::fs::write(&typo, "[[arm]]\nurdf = \"three_link.urdf\"\ntpi = \"link2\"\n").unwrap();
    let e = run(&["sweep", "--seeds", "1", "--arms"], &typo);
    assert!(e.contains("typo.toml") && e.contains("tpi"), "{e}");
    // Two arms of one label.
    let twice = dir.join("twice.toml");
    std::fs::write(&twice, "[[arm]]\nurdf = \"three_link.urdf\"\nname = \"a\"\n[[arm]]\nurdf = \"three_link.urdf\"\nname = \"a\"\ntip = \"link2\"\nlocks = [[\"joint3\", 0.0]]\n").unwrap();
    let e = run(&["sweep", "--seeds", "1", "--arms"], &twice);
    assert!(e.contains("give each a `name`") && e.contains("`arms` = a"), "{e}");
    // No arm at all.
    let empty = dir.join("empty.toml");
    std::fs::write(&empty, "arm = []\n").unwrap();
    let e = run(&["compare", "--seeds", "1", "--arms"], &empty);
    assert!(e.contains("empty.toml") && e.contains("no [[arm]]"), "{e}");
}

#[test]
fn clashing_outputs_are_refused_before_anything_runs() {
    let dir = scratch("clash");
    // Two URDFs of one stem in two folders: their sweep logs would share names.
    for d in ["a", "b"] {
        std::fs::create_dir_all(dir.join(d)).unwrap();
        std::fs::copy(root().join("urdf/arms/three_link.urdf"), dir.join(d).join("arm.urdf")).unwrap();
    }
    std::fs::write(dir.join("b/arm.urdf"), std::fs::read_to_string(dir.join("a/arm.urdf")).unwrap().replace("0.2", "0.25")).unwrap();
    let o = armlab(&["sweep", "--controllers", "smc", "--seeds", "1", "--duration", "0.2", "--logs", "--urdf"], &[&dir.join("a/arm.urdf"), &dir.join("b/arm.urdf"), Path::new("--out"), &dir.join("sweep")]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("a/arm.urdf") && e.contains("b/arm.urdf") && e.contains("`name`"), "{e}");
    assert!(!dir.join("sweep/runs.csv").exists());
    // compare --arms: the second arm's folder holds a report; nothing runs, not even the first.
    let f = study_file(&dir);
    let out = dir.join("out");
    std::fs::create_dir_all(out.join("elbow")).unwrap();
    std::fs::write(out.join("elbow/report.md"), "an earlier report\n").unwrap();
    let o = armlab(&["compare", "--seeds", "1", "--duration", "0.2", "--no-logs", "--no-figures", "--arms"], &[&f, Path::new("--out"), &out]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("elbow/report.md"), "{e}");
    assert!(!out.join("whole/report.md").exists(), "the first arm ran before the clash was found");
    assert_eq!(std::fs::read_to_string(out.join("elbow/report.md")).unwrap(), "an earlier report\n");
}
