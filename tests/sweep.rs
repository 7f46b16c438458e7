//! Sweeps are independent of parallelism and sharding: `--jobs 1` and `--jobs 2` give identical
//! rows; the shards of a study, merged, give exactly the unsharded rows and summary; CSV rows
//! read back bit for bit; bad shards and conflicting duplicates are named errors.

mod common;
use armlab::scenario::{ControllerKind, Scenario};
use armlab::sweep::{merge, read_csv, run_sweep, summarise, write_csv, Row, Shard, SweepSpec};
use common::urdf_path;
use std::path::PathBuf;

fn spec(dir: &std::path::Path, jobs: usize, shard: Shard) -> SweepSpec {
    SweepSpec {
        base: Scenario { duration: 2.0, ..Scenario::default() },
        urdfs: vec![urdf_path("two_link.urdf"), urdf_path("two_link_high_friction.urdf")],
        controllers: vec![ControllerKind::Smc, ControllerKind::Annsmc],
        seeds: vec![1, 2, 3],
        shard,
        jobs,
        out_dir: dir.to_path_buf(),
        logs: false,
        force: true,
    }
}

#[test]
fn rows_do_not_depend_on_threads_or_shards() {
    let dir = std::env::temp_dir().join(format!("armlab-sweep-{}", std::process::id()));
    let one = run_sweep(&spec(&dir, 1, Shard::ALL), &|_, _| {}).unwrap();
    let two = run_sweep(&spec(&dir, 2, Shard::ALL), &|_, _| {}).unwrap();
    assert_eq!(one.len(), 12);
    assert_eq!(one, two, "--jobs 1 and --jobs 2 differ");
    assert!(one.iter().all(|r| r.status == "ok"));
    assert!(one.windows(2).all(|w| w[0].index + 1 == w[1].index), "rows in work order");

    // Three shards, written and merged, are the unsharded study.
    let mut files = Vec::new();
    for k in 1..=3 {
        let shard = Shard { k, n: 3 };
        let rows = run_sweep(&spec(&dir, 2, shard), &|_, _| {}).unwrap();
        assert_eq!(rows.len(), 4);
        let f = dir.join(armlab::sweep::csv_name(shard));
        write_csv(&f, &rows, true).unwrap();
        files.push(f);
    }
    let merged = merge(&files).unwrap();
    assert_eq!(merged, one);
    assert_eq!(summarise(&merged), summarise(&one));
    // Byte-identical CSVs.
    write_csv(&dir.join("all.csv"), &one, true).unwrap();
    write_csv(&dir.join("merged.csv"), &merged, true).unwrap();
    assert_eq!(std::fs::read(dir.join("all.csv")).unwrap(), std::fs::read(dir.join("merged.csv")).unwrap());
    // The weights were trained once per plant and cached by hash.
    let cached: Vec<PathBuf> = std::fs::read_dir(dir.join("cache")).unwrap().map(|e| e.unwrap().path()).collect();
    assert_eq!(cached.len(), 2, "{cached:?}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn csv_round_trips_and_summary_is_sane() {
    let dir = std::env::temp_dir().join(format!("armlab-csv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mk = |index: usize, seed: u64, ise: f64, status: &str| Row {
        index,
        urdf: "urdf/a, with comma.urdf".into(),
        urdf_sha256: "ab".into(),
        controller: "smc".into(),
        seed,
        status: status.into(),
        steps: 10,
        values: [[ise, 0.1 + 1e-17], [1.0, 2.0], [0.0, 1e-300], [3.0, 4.0], [5.0, 6.0], [7.0, 8.0], [0.0, 0.5]],
        failure: if status == "ok" { String::new() } else { "diverged, \"badly\"".into() },
    };
    let rows = vec![mk(0, 1, 1.0, "ok"), mk(1, 2, 2.0, "ok"), mk(2, 3, 3.0, "ok"), mk(3, 4, 1e9, "failed")];
    write_csv(&dir.join("runs.csv"), &rows, true).unwrap();
    assert_eq!(read_csv(&dir.join("runs.csv")).unwrap(), rows);
    let cells = summarise(&rows);
    assert_eq!(cells.len(), 1);
    let c = &cells[0];
    assert_eq!((c.runs, c.failed), (4, 1));
    let ise = &c.metrics["ise"];
    assert_eq!(ise.mean[0], 2.0, "failed runs are not averaged");
    assert!((ise.std[0] - 1.0).abs() < 1e-12);
    // t(0.975, 2) = 4.303: half-width 4.303 / sqrt(3).
    assert!((ise.ci95[0][1] - (2.0 + 4.303 / 3f64.sqrt())).abs() < 1e-9);
    // Conflicting duplicates are refused.
    let mut other = rows.clone();
    other[1].values[0][0] = 9.0;
    write_csv(&dir.join("runs-b.csv"), &other, true).unwrap();
    let e = merge(&[dir.join("runs.csv"), dir.join("runs-b.csv")]).unwrap_err();
    assert!(e.to_string().contains("run 1 differs"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_shards_are_named() {
    for bad in ["0/3", "4/3", "1/0", "a/2", "3"] {
        let e = Shard::parse(bad).unwrap_err();
        assert!(e.to_string().contains("shard") && e.to_string().contains(bad), "{bad}: {e}");
    }
    let s = Shard::parse("2/3").unwrap();
    assert_eq!((0..9).filter(|&i| s.owns(i)).collect::<Vec<_>>(), vec![1, 4, 7]);
}
