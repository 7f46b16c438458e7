//! Issue 22, item 4: a run that never settled was written to `runs.csv` as `settle_s = T` with
//! no column saying so, and `summary.md` averaged it as a settling time (`2.000 ± 0`). Now
//! `runs.csv` has a `settled_j` column per joint and the summary counts the runs that never
//! settled (`> T (k of n never)`), with the count per joint in `summary.json`.
//!
//! The expectations come from the settling band alone: with a band of 1e-9 rad no run of the
//! paper's arm under a 1 N m random disturbance ends inside it (the error starts at pi/6 and
//! the disturbance keeps it moving); with a band of 10 rad every error (at most pi/6 at t = 0 on
//! joint 1, and SMC keeps it there) is inside from the first step, so each joint settles at 0.

mod common;
use common::scratch::Scratch;
use armlab::scenario::{ControllerKind, Scenario};
use armlab::sweep::{run_shard, Shard, SweepSpec};
use common::urdf_path;
use std::path::Path;

fn tmp(name: &str) -> Scratch {
    Scratch::new(&format!("settled-{name}"))
}

/// SMC on the paper's arm, seeds 1 and 2, 0.5 s runs, settling band `band` (rad).
fn sweep(dir: &Path, band: f64) -> (Vec<Vec<String>>, String, serde_json::Value) {
    sweep_seeds(dir, band, vec![1, 2])
}

/// [`sweep`] on `seeds`.
fn sweep_seeds(dir: &Path, band: f64, seeds: Vec<u64>) -> (Vec<Vec<String>>, String, serde_json::Value) {
    let spec = SweepSpec {
        base: Scenario { duration: 0.5, settle_band: band, ..Scenario::default() },
        arms: vec![armlab::sweep::ArmEntry::plain(urdf_path("two_link.urdf"))],
        controllers: vec![ControllerKind::Smc],
        seeds,
        shard: Shard::ALL,
        jobs: 1,
        out_dir: dir.to_path_buf(),
        logs: false,
        force: true,
    };
    run_shard(&spec, &|_| {}).unwrap();
    let csv = std::fs::read_to_string(dir.join("runs.csv")).unwrap();
    let rows: Vec<Vec<String>> = csv.lines().map(|l| l.split(',').map(str::to_string).collect()).collect();
    let md = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    (rows, md, json)
}

/// The cells of column `name` in the data rows.
fn column<'a>(rows: &'a [Vec<String>], name: &str) -> Vec<&'a str> {
    let k = rows[0].iter().position(|c| c == name).unwrap_or_else(|| panic!("no column {name} in {:?}", rows[0]));
    rows[1..].iter().map(|r| r[k].as_str()).collect()
}

#[test]
fn runs_that_never_settled_are_a_column_and_a_count() {
    let dir = tmp("never");
    let (rows, md, json) = sweep(&dir, 1e-9);
    assert_eq!(rows.len(), 3, "header and two runs");
    for j in ["1", "2"] {
        assert_eq!(column(&rows, &format!("settled_{j}")), ["false", "false"], "joint {j}");
        // The settling time written is the run's length, which the settled column qualifies.
        assert_eq!(column(&rows, &format!("settle_s_{j}")), ["0.5", "0.5"], "joint {j}");
    }
    assert_eq!(json["cells"][0]["never_settled"], serde_json::json!([2, 2]), "{json}");
    // One row per joint: the cell's first row names it, the next is its joint 2.
    let cell: Vec<&str> = md.lines().skip_while(|l| !l.contains("| smc |")).take(2).collect();
    for (j, row) in cell.iter().enumerate() {
        assert!(row.contains(&format!(" | {} | ", j + 1)) && row.contains("| > 0.5000 (2 of 2 never) |"), "joint {}: {row}\n{md}", j + 1);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn runs_that_settled_are_averaged_and_marked_settled() {
    let dir = tmp("settled");
    let (rows, md, json) = sweep(&dir, 10.0);
    for j in ["1", "2"] {
        assert_eq!(column(&rows, &format!("settled_{j}")), ["true", "true"], "joint {j}");
        assert_eq!(column(&rows, &format!("settle_s_{j}")), ["0", "0"], "joint {j}");
    }
    assert_eq!(json["cells"][0]["never_settled"], serde_json::json!([0, 0]), "{json}");
    let cell: Vec<&str> = md.lines().skip_while(|l| !l.contains("| smc |")).take(2).collect();
    for (j, row) in cell.iter().enumerate() {
        assert!(!row.contains("never") && row.contains(&format!(" | {} | ", j + 1)) && row.contains("| 0 ± 0 [0, 0] |"), "joint {}: {row}\n{md}", j + 1);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn one_seed_is_labelled_n_1_not_a_zero_spread() {
    // One run per cell: its value and n = 1, never "± 0 [x, x]" (a spread and an interval
    // that one run does not have).
    let dir = tmp("one");
    let (rows, md, _) = sweep_seeds(&dir, 10.0, vec![1]);
    assert_eq!(rows.len(), 2, "header and one run");
    let cell: Vec<&str> = md.lines().skip_while(|l| !l.contains("| smc |")).take(2).collect();
    for (j, row) in cell.iter().enumerate() {
        assert!(row.contains("(n = 1)") && !row.contains("±"), "joint {}: {row}\n{md}", j + 1);
    }
}
