//! Sweeps are independent of parallelism, sharding and argument order: `--jobs 1` and
//! `--jobs 2` give identical rows; a shuffled plant list gives the same work list (plants by
//! URDF hash, computed here independently) and the same rows; the shards of a study, merged,
//! give exactly the unsharded files. Merge refuses a missing shard, shards of two studies and a
//! shard repeated with different rows, each by name; `--allow-partial` labels its summary.
//! Rerunning a shard is idempotent; another study's file is refused. Two shards started at once
//! train each network once.

mod common;
use common::scratch::Scratch;
use armlab::scenario::{ControllerKind, Scenario};
use armlab::sweep::{merge, ArmEntry, read_csv, run_shard, run_sweep, study_path, summarise, write_csv, Action, FileHeader, Row, Shard, Study, Summary, SweepSpec};
use common::urdf_path;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

fn spec(dir: &Path, jobs: usize, shard: Shard) -> SweepSpec {
    SweepSpec {
        base: Scenario { duration: 2.0, ..Scenario::default() },
        arms: vec![ArmEntry::plain(urdf_path("two_link.urdf")), ArmEntry::plain(urdf_path("two_link_high_friction.urdf"))],
        controllers: vec![ControllerKind::Smc, ControllerKind::Annsmc],
        seeds: vec![1, 2, 3],
        shard,
        jobs,
        out_dir: dir.to_path_buf(),
        logs: false,
        force: true,
    }
}

/// A cheap study: SMC only (no training), 1 s runs, three plants.
fn smc_spec(dir: &Path, shard: Shard, seeds: Vec<u64>) -> SweepSpec {
    SweepSpec {
        base: Scenario { duration: 1.0, ..Scenario::default() },
        arms: ["two_link.urdf", "two_link_heavy2.urdf", "two_link_payload.urdf"].iter().map(|n| ArmEntry::plain(urdf_path(n))).collect(),
        controllers: vec![ControllerKind::Smc],
        seeds,
        shard,
        jobs: 1,
        out_dir: dir.to_path_buf(),
        logs: false,
        force: false,
    }
}

fn tmp(name: &str) -> Scratch {
    Scratch::new(&format!("sweep-{name}"))
}

#[test]
fn rows_do_not_depend_on_threads_or_shards() {
    let dir = tmp("threads");
    let one = run_sweep(&spec(&dir, 1, Shard::ALL), &|_| {}).unwrap();
    let two = run_sweep(&spec(&dir, 2, Shard::ALL), &|_| {}).unwrap();
    assert_eq!(one.len(), 12);
    assert_eq!(one, two, "--jobs 1 and --jobs 2 differ");
    assert!(one.iter().all(|r| r.status == "ok"));
    assert!(one.windows(2).all(|w| w[0].index + 1 == w[1].index), "rows in work order");

    // Three shards, written and merged, are the unsharded study, file for file.
    let whole = run_shard(&spec(&dir.join("whole"), 2, Shard::ALL), &|_| {}).unwrap();
    assert_eq!(whole.rows, one);
    for k in 1..=3 {
        let r = run_shard(&spec(&dir, 2, Shard { k, n: 3 }), &|_| {}).unwrap();
        assert_eq!(r.rows.len(), 4);
    }
    let merged = merge(&[dir.to_path_buf()], false).unwrap();
    assert!(merged.complete() && merged.missing_shards.is_empty());
    assert_eq!(merged.rows, one);
    assert_eq!(summarise(&merged.rows), summarise(&one));
    let out = dir.join("merged");
    std::fs::create_dir_all(&out).unwrap();
    write_csv(&out.join("runs.csv"), &FileHeader { study: merged.study.clone(), shard: None, missing_shards: vec![] }, &merged.rows, false).unwrap();
    Summary::new(&merged.study, &merged.rows, &[]).write(&out, armlab::sweep::SUMMARY_TITLE, false).unwrap();
    for f in ["runs.csv", "summary.json", "summary.md"] {
        assert_eq!(std::fs::read(dir.join("whole").join(f)).unwrap(), std::fs::read(out.join(f)).unwrap(), "{f} differs");
    }
    // The weights were trained once per plant and cached by hash.
    let cached: Vec<PathBuf> = std::fs::read_dir(dir.join("cache")).unwrap().map(|e| e.unwrap().path()).collect();
    assert_eq!(cached.len(), 2, "{cached:?}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn shuffled_plants_give_the_same_work_list_and_rows() {
    let dir = tmp("shuffle");
    let a = smc_spec(&dir, Shard::ALL, vec![2, 1]);
    let mut b = smc_spec(&dir, Shard::ALL, vec![1, 2]);
    b.arms.reverse();
    b.arms.swap(0, 1);
    assert_ne!(a.arms, b.arms);
    let (sa, _) = a.study().unwrap();
    let (sb, _) = b.study().unwrap();
    assert_eq!(sa, sb);
    assert_eq!(sa.items(), sb.items());
    // The order is that of the SHA-256 of the file bytes, computed here.
    let mut want: Vec<(String, String)> = a
        .arms
        .iter()
        .map(|a| &a.urdf)
        .map(|p| (Sha256::digest(std::fs::read(p).unwrap()).iter().map(|b| format!("{b:02x}")).collect::<String>(), p.display().to_string()))
        .collect();
    want.sort();
    let got: Vec<(String, String)> = sa.plants.iter().map(|p| (p.sha256.clone(), p.urdf.clone())).collect();
    assert_eq!(got, want);
    assert_eq!(sa.seeds, vec![1, 2]);
    let ra = run_sweep(&a, &|_| {}).unwrap();
    let rb = run_sweep(&b, &|_| {}).unwrap();
    assert_eq!(ra, rb);
    assert_eq!(ra.iter().map(|r| r.urdf_sha256.clone()).collect::<Vec<_>>(), want.iter().flat_map(|(h, _)| [h.clone(), h.clone()]).collect::<Vec<_>>());
    // The same content under two names is one plant listed twice: refused, both named.
    let copy = dir.join("copy.urdf");
    std::fs::copy(urdf_path("two_link.urdf"), &copy).unwrap();
    let mut c = smc_spec(&dir, Shard::ALL, vec![1]);
    c.arms.push(ArmEntry::plain(&copy));
    let e = c.study().unwrap_err().to_string();
    assert!(e.contains("copy.urdf") && e.contains("two_link.urdf") && e.contains("same content"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn merge_refuses_missing_foreign_and_conflicting_shards() {
    let dir = tmp("merge");
    for k in 1..=3 {
        run_shard(&smc_spec(&dir, Shard { k, n: 3 }, vec![1, 2]), &|_| {}).unwrap();
    }
    let whole = merge(&[dir.to_path_buf()], false).unwrap();
    assert_eq!(whole.rows.len(), 6);

    // A missing shard: the error names it, its file and its 0-based index.
    let f2 = dir.join("runs-shard-2-of-3.csv");
    let saved = std::fs::read(&f2).unwrap();
    std::fs::remove_file(&f2).unwrap();
    let e = merge(&[dir.to_path_buf()], false).unwrap_err().to_string();
    assert!(e.contains("missing 1 of 3 shards: 2/3") && e.contains("runs-shard-2-of-3.csv") && e.contains("--shard-index 1"), "{e}");
    // --allow-partial merges what is there and the summary says what is missing.
    let part = merge(&[dir.to_path_buf()], true).unwrap();
    assert_eq!(part.missing_shards, vec![Shard { k: 2, n: 3 }]);
    assert_eq!(part.rows.len(), 4);
    assert!(!part.complete());
    let s = Summary::new(&part.study, &part.rows, &part.missing_shards);
    let md = s.markdown("t");
    assert!(md.contains("**PARTIAL:** 4 of 6 runs present; missing shards: 2/3."), "{md}");
    let json: serde_json::Value = serde_json::to_value(&s).unwrap();
    assert_eq!(json["missing_shards"], serde_json::json!([{ "k": 2, "n": 3 }]));
    assert_eq!((json["runs_expected"].as_u64(), json["runs_present"].as_u64()), (Some(6), Some(4)));
    std::fs::write(&f2, &saved).unwrap();

    // A shard of another study (other seeds): named, with what differs.
    let other = tmp("merge-other");
    run_shard(&smc_spec(&other, Shard { k: 2, n: 3 }, vec![1, 2, 3]), &|_| {}).unwrap();
    let e = merge(&[dir.join("runs-shard-1-of-3.csv"), other.join("runs-shard-2-of-3.csv"), dir.join("runs-shard-3-of-3.csv")], false).unwrap_err().to_string();
    assert!(e.contains("another study") && e.contains("seeds") && e.contains("merge-other"), "{e}");
    // Another shard count.
    run_shard(&smc_spec(&other, Shard { k: 1, n: 2 }, vec![1, 2]), &|_| {}).unwrap();
    let e = merge(&[dir.join("runs-shard-1-of-3.csv"), other.join("runs-shard-1-of-2.csv")], false).unwrap_err().to_string();
    assert!(e.contains("different shard counts"), "{e}");

    // A shard repeated: the same rows count once; different rows are refused, both files named.
    let copy = dir.join("copy");
    std::fs::create_dir_all(&copy).unwrap();
    std::fs::copy(&f2, copy.join("runs-shard-2-of-3.csv")).unwrap();
    std::fs::copy(study_path(&f2), study_path(&copy.join("runs-shard-2-of-3.csv"))).unwrap();
    assert_eq!(merge(&[dir.to_path_buf(), copy.clone()], false).unwrap().rows, whole.rows);
    let mut f = read_csv(&f2).unwrap();
    f.rows[0].values[0][0] += 1.0;
    write_csv(&copy.join("runs-shard-2-of-3.csv"), f.header.as_ref().unwrap(), &f.rows, true).unwrap();
    let e = merge(&[dir.to_path_buf(), copy.clone()], false).unwrap_err().to_string();
    assert!(e.contains("shard 2/3 is also in") && e.contains("different rows") && e.contains(&format!("run {}", f.rows[0].index)), "{e}");
    // Rows that are not the shard's work items are refused.
    let mut g = read_csv(&f2).unwrap();
    g.rows[0].seed = 9;
    write_csv(&copy.join("runs-shard-2-of-3.csv"), g.header.as_ref().unwrap(), &g.rows, true).unwrap();
    let e = merge(&[copy.join("runs-shard-2-of-3.csv")], true).unwrap_err().to_string();
    assert!(e.contains("seed 9 in the file"), "{e}");
    // A shard whose task was stopped (a Slurm time limit: its rows say `interrupted`) is a
    // shard to rerun: refused by name and index, and under --allow-partial left out and listed.
    let mut h = read_csv(&f2).unwrap();
    h.rows[1].status = "interrupted".into();
    write_csv(&copy.join("runs-shard-2-of-3.csv"), h.header.as_ref().unwrap(), &h.rows, true).unwrap();
    let parts = [dir.join("runs-shard-1-of-3.csv"), copy.join("runs-shard-2-of-3.csv"), dir.join("runs-shard-3-of-3.csv")];
    let e = merge(&parts, false).unwrap_err().to_string();
    assert!(e.contains("1 interrupted run(s) of shard 2/3") && e.contains("--shard-index 1") && e.contains("copy"), "{e}");
    let part = merge(&parts, true).unwrap();
    assert_eq!(part.missing_shards, vec![Shard { k: 2, n: 3 }]);
    assert_eq!(part.rows.len(), 5, "the interrupted row is left out");
    assert!(part.rows.iter().all(|r| r.status == "ok"));
    // Shards of another build of armlab (same version, other source): another study.
    let mut b = read_csv(&f2).unwrap();
    let mut header = b.header.take().unwrap();
    header.study.armlab_build = "0000000000000000".into();
    write_csv(&copy.join("runs-shard-2-of-3.csv"), &header, &b.rows, true).unwrap();
    let e = merge(&parts, false).unwrap_err().to_string();
    assert!(e.contains("another study") && e.contains("armlab_build") && e.contains("another build of armlab"), "{e}");
    // A study file written before the build was recorded is refused, not read with a default.
    std::fs::copy(&f2, copy.join("runs-shard-2-of-3.csv")).unwrap();
    let text = std::fs::read_to_string(study_path(&f2)).unwrap();
    let old = text.replacen(&format!("\"armlab_build\": \"{}\",", env!("ARMLAB_BUILD")), "", 1);
    assert_ne!(old, text, "the study file holds the build");
    std::fs::write(study_path(&copy.join("runs-shard-2-of-3.csv")), old).unwrap();
    let e = merge(&parts, false).unwrap_err().to_string();
    assert!(e.contains("armlab_build") && e.contains("copy/runs-shard-2-of-3.study.json"), "{e}");
    // A file without its study file is not a shard.
    let plain = copy.join("runs-shard-1-of-3.csv");
    std::fs::write(&plain, format!("{}\n", armlab::sweep::CSV_HEADER)).unwrap();
    let e = merge(&[plain], false).unwrap_err().to_string();
    assert!(e.contains("no study file") && e.contains("runs-shard-1-of-3.study.json"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
    std::fs::remove_dir_all(&other).ok();
}

/// A shard that owns no run (more shards than runs, as a Slurm array may have) completes with
/// its empty results file, and merge takes it: an empty shard is not an interrupted one.
#[test]
fn a_shard_with_no_runs_writes_its_empty_file() {
    let dir = tmp("empty");
    let mut files = Vec::new();
    for k in 1..=4 {
        let r = run_shard(&smc_spec(&dir, Shard { k, n: 4 }, vec![1]), &|_| {}).unwrap();
        assert_eq!(r.rows.len(), if k == 4 { 0 } else { 1 }, "shard {k}/4 of 3 runs");
        assert!(r.csv.is_file(), "{}", r.csv.display());
        files.push(r.csv);
    }
    assert_eq!(merge(&files, false).unwrap().rows.len(), 3);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn rerunning_a_shard_is_idempotent() {
    let dir = tmp("rerun");
    let shard = Shard { k: 2, n: 2 };
    let first = run_shard(&smc_spec(&dir, shard, vec![1, 2]), &|_| {}).unwrap();
    assert_eq!(first.action, Action::Ran);
    let f = dir.join("runs-shard-2-of-2.csv");
    let bytes = std::fs::read(&f).unwrap();
    // Complete: kept, nothing runs.
    let ran = std::sync::atomic::AtomicUsize::new(0);
    let again = run_shard(&smc_spec(&dir, shard, vec![1, 2]), &|_| {
        ran.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    })
    .unwrap();
    assert_eq!((again.action, ran.into_inner()), (Action::Skipped, 0));
    assert_eq!(again.rows, first.rows);
    assert_eq!(std::fs::read(&f).unwrap(), bytes);
    // Incomplete (a task killed with a run interrupted, another missing): rerun and replaced by
    // the same bytes.
    let mut cut = read_csv(&f).unwrap();
    cut.rows[0].status = "interrupted".into();
    cut.rows.pop();
    write_csv(&f, cut.header.as_ref().unwrap(), &cut.rows, true).unwrap();
    let fixed = run_shard(&smc_spec(&dir, shard, vec![1, 2]), &|_| {}).unwrap();
    assert_eq!(fixed.action, Action::Replaced);
    assert_eq!(std::fs::read(&f).unwrap(), bytes);
    // Another study's file at that path is refused, untouched, unless --force.
    let e = run_shard(&smc_spec(&dir, shard, vec![1, 2, 3]), &|_| {}).unwrap_err().to_string();
    assert!(e.contains("runs-shard-2-of-2.csv") && e.contains("another study") && e.contains("seeds") && e.contains("--force"), "{e}");
    assert_eq!(std::fs::read(&f).unwrap(), bytes);
    let forced = run_shard(&SweepSpec { force: true, ..smc_spec(&dir, shard, vec![1, 2, 3]) }, &|_| {}).unwrap();
    assert_eq!((forced.action, forced.rows.len()), (Action::Replaced, 4));
    // The whole study: rerun skips, and its summary is rewritten identically.
    let w = dir.join("whole");
    run_shard(&smc_spec(&w, Shard::ALL, vec![1]), &|_| {}).unwrap();
    let (csv, summary) = (std::fs::read(w.join("runs.csv")).unwrap(), std::fs::read(w.join("summary.json")).unwrap());
    let r = run_shard(&smc_spec(&w, Shard::ALL, vec![1]), &|_| {}).unwrap();
    assert_eq!(r.action, Action::Skipped);
    assert_eq!((std::fs::read(w.join("runs.csv")).unwrap(), std::fs::read(w.join("summary.json")).unwrap()), (csv, summary));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn two_shards_started_at_once_train_each_network_once() {
    let dir = tmp("lock");
    let mk = |k| SweepSpec {
        base: Scenario { duration: 1.0, ..Scenario::default() },
        arms: vec![ArmEntry::plain(urdf_path("two_link.urdf")), ArmEntry::plain(urdf_path("two_link_heavy2.urdf"))],
        controllers: vec![ControllerKind::Nnsmc],
        seeds: vec![1, 2],
        shard: Shard { k, n: 2 },
        jobs: 1,
        out_dir: dir.to_path_buf(),
        logs: false,
        force: false,
    };
    let barrier = std::sync::Barrier::new(2);
    let runs: Vec<_> = std::thread::scope(|s| {
        let hs: Vec<_> = [1, 2]
            .map(|k| {
                let (spec, barrier) = (mk(k), &barrier);
                s.spawn(move || {
                    barrier.wait();
                    run_shard(&spec, &|_| {}).unwrap()
                })
            })
            .into_iter()
            .collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    // Both shards need both plants' networks: 2 trained in all, the other 2 read from the cache.
    let trained: usize = runs.iter().map(|r| r.trained).sum();
    let cached: usize = runs.iter().map(|r| r.cached).sum();
    assert_eq!((trained, cached), (2, 2), "trained {trained}, cached {cached}");
    let mut names: Vec<String> = std::fs::read_dir(dir.join("cache")).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    assert_eq!(names.len(), 2, "{names:?}");
    assert!(names.iter().all(|n| n.starts_with("weights-") && n.ends_with(".json")), "{names:?}");
    let merged = merge(&[dir.to_path_buf()], false).unwrap();
    assert_eq!(merged.rows.len(), 4);
    assert!(merged.rows.iter().all(|r| r.status == "ok"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn csv_round_trips_and_summary_is_sane() {
    let dir = tmp("csv");
    let mk = |index: usize, seed: u64, ise: f64, status: &str| Row {
        index,
        urdf: "urdf/a, with comma.urdf".into(),
        urdf_sha256: "ab".into(),
        arm: "a, with comma".into(),
        controller: "smc".into(),
        seed,
        status: status.into(),
        steps: 10,
        values: vec![vec![ise, 0.1 + 1e-17], vec![1.0, 2.0], vec![0.0, 1e-300], vec![3.0, 4.0], vec![5.0, 6.0], vec![7.0, 8.0], vec![0.0, 0.5]],
        settled: vec![true, false],
        failure: if status == "ok" { String::new() } else { "diverged, \"badly\"".into() },
    };
    let rows = vec![mk(0, 1, 1.0, "ok"), mk(1, 2, 2.0, "ok"), mk(2, 3, 3.0, "ok"), mk(3, 4, 1e9, "failed")];
    let (study, _) = Study::new(&Scenario::default(), &[ArmEntry::plain(urdf_path("two_link.urdf"))], &[ControllerKind::Smc], &[1, 2, 3, 4]).unwrap();
    let header = FileHeader { study, shard: Some(Shard { k: 2, n: 5 }), missing_shards: vec![] };
    write_csv(&dir.join("runs.csv"), &header, &rows, true).unwrap();
    let back = read_csv(&dir.join("runs.csv")).unwrap();
    assert_eq!(back.rows, rows);
    assert_eq!(back.header, Some(header));
    let cells = summarise(&rows);
    assert_eq!(cells.len(), 1);
    let c = &cells[0];
    assert_eq!((c.runs, c.failed), (4, 1));
    let ise = &c.metrics["ise"];
    assert_eq!(ise.mean[0], 2.0, "failed runs are not averaged");
    assert!((ise.std[0] - 1.0).abs() < 1e-12);
    // t(0.975, 2) = 4.303: half-width 4.303 / sqrt(3).
    assert!((ise.ci95[0][1] - (2.0 + 4.303 / 3f64.sqrt())).abs() < 1e-9);
    // The CSV is plain: its first line is the header, and the study is beside it.
    let text = std::fs::read_to_string(dir.join("runs.csv")).unwrap();
    assert!(text.starts_with("index,urdf,urdf_sha256,arm,controller,seed,status,steps,ise_1,"), "{text}");
    let side = std::fs::read_to_string(study_path(&dir.join("runs.csv"))).unwrap();
    assert!(side.contains("\"kind\": \"armlab-study-file\"") && side.contains("\"results\": \"runs.csv\""), "{side}");
    // A study file naming an impossible shard is refused, not trusted.
    std::fs::copy(dir.join("runs.csv"), dir.join("bad.csv")).unwrap();
    // Another CSV's study file is not this one's, even with the same rows.
    std::fs::write(study_path(&dir.join("bad.csv")), &side).unwrap();
    let e = read_csv(&dir.join("bad.csv")).unwrap_err().to_string();
    assert!(e.contains("bad.study.json") && e.contains("not of \"bad.csv\""), "{e}");
    let bad = side.replace("\"n\": 5", "\"n\": 0").replace("\"results\": \"runs.csv\"", "\"results\": \"bad.csv\"");
    assert_ne!(bad, side);
    std::fs::write(study_path(&dir.join("bad.csv")), bad).unwrap();
    let e = read_csv(&dir.join("bad.csv")).unwrap_err().to_string();
    assert!(e.contains("bad.study.json") && e.contains("1 <= K <= N"), "{e}");
    // A CSV changed after it was written no longer pairs with its study file.
    std::fs::write(dir.join("runs.csv"), text.replacen(",ok,", ",failed,", 1)).unwrap();
    let e = read_csv(&dir.join("runs.csv")).unwrap_err().to_string();
    assert!(e.contains("runs.study.json") && e.contains("SHA-256 differs"), "{e}");
    // Without its study file, the rows still read; the header is unknown.
    std::fs::write(dir.join("runs.csv"), &text).unwrap();
    std::fs::remove_file(study_path(&dir.join("runs.csv"))).unwrap();
    let alone = read_csv(&dir.join("runs.csv")).unwrap();
    assert_eq!((alone.rows, alone.header), (rows.clone(), None));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn shard_numbers_are_checked_and_named() {
    for bad in ["0/3", "4/3", "1/0", "a/2", "3"] {
        let e = Shard::parse(bad).unwrap_err();
        assert!(e.to_string().contains("shard") && e.to_string().contains(bad), "{bad}: {e}");
    }
    // 0/8 (a 0-based task ID) points at the 0-based options.
    assert!(Shard::parse("0/8").unwrap_err().to_string().contains("--shard-index"));
    let s = Shard::parse("2/3").unwrap();
    assert_eq!((0..9).filter(|&i| s.owns(i)).collect::<Vec<_>>(), vec![1, 4, 7]);
    // 0-based index: 0 is K = 1, 7 of 8 is K = 8; 8 of 8 is refused naming the variable.
    let names = ("SLURM_ARRAY_TASK_ID", "--shard-count");
    assert_eq!(Shard::from_index("0", "8", names).unwrap(), Shard { k: 1, n: 8 });
    assert_eq!(Shard::from_index("7", "8", names).unwrap(), Shard { k: 8, n: 8 });
    for (i, n, needle) in [("8", "8", "`SLURM_ARRAY_TASK_ID` = 8"), ("x", "8", "`SLURM_ARRAY_TASK_ID` = x"), ("0", "0", "`--shard-count` = 0"), ("0", "", "`--shard-count` = ")] {
        let e = Shard::from_index(i, n, names).unwrap_err().to_string();
        assert!(e.contains(needle), "{i} {n}: {e}");
    }
}

/// A sweep reports its own training (issue 22, item 7): every episode of each plant it trains,
/// by the plant's label, before the first run; a network found in the cache reports none.
#[test]
fn a_sweep_reports_each_training_episode_then_each_run() {
    let dir = tmp("training-events");
    let mut s = SweepSpec {
        base: Scenario { duration: 1.0, ..Scenario::default() },
        arms: vec![ArmEntry::plain(urdf_path("two_link.urdf"))],
        controllers: vec![ControllerKind::Annsmc],
        seeds: vec![1, 2],
        ..spec(&dir, 1, Shard::ALL)
    };
    s.base.training.episodes = 3;
    let events = std::sync::Mutex::new(Vec::new());
    let record = |e: armlab::sweep::Event| {
        events.lock().unwrap().push(match e {
            armlab::sweep::Event::Training { arm, episode, episodes, loss } => {
                assert!(loss.is_finite() && loss >= 0.0, "loss {loss}");
                format!("train {} {episode}/{episodes}", Path::new(arm).file_name().unwrap().to_string_lossy())
            }
            armlab::sweep::Event::Ran { done, total } => format!("ran {done}/{total}"),
        })
    };
    run_sweep(&s, &record).unwrap();
    assert_eq!(*events.lock().unwrap(), ["train two_link.urdf 1/3", "train two_link.urdf 2/3", "train two_link.urdf 3/3", "ran 1/2", "ran 2/2"]);
    events.lock().unwrap().clear();
    run_sweep(&s, &record).unwrap();
    assert_eq!(*events.lock().unwrap(), ["ran 1/2", "ran 2/2"], "the cached network trains nothing");
}
