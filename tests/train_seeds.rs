//! `compare --train-seeds K` (issue 20, item 5): K networks, each neural controller run with
//! each on every evaluation seed, and claims about a network decided over training seed x
//! evaluation seed. The interval is recomputed here from the runs alone (the crossed two-way
//! interval of the K x S grid of paired differences: the spread of its row and column means,
//! Satterthwaite's degrees of freedom, the quantile typed from a table), so it is checked
//! against an independent computation, not against the code that made it. K = 1 gives the
//! paired Student-t interval over the evaluation seeds, recomputed here too; `--weights` with K > 1
//! is refused; a K = 2 report reruns identically.

#[path = "support/scratch.rs"]
mod scratch;
use scratch::Scratch;
use armlab::compare::{compare, CompareOptions, PairedDifference};
use armlab::scenario::{ControllerKind as K, Scenario};
use std::path::Path;

fn tmp(name: &str) -> Scratch {
    Scratch::new(&format!("train-seeds-{name}"))
}

fn short() -> Scenario {
    let mut s = Scenario { duration: 2.0, ..Scenario::default() };
    s.training.episodes = 2;
    s
}

fn opts(dir: &Path, k: usize) -> CompareOptions {
    CompareOptions { logs: false, figures: false, force: true, train_seeds: k, ..CompareOptions::new(vec![1, 2], dir.to_path_buf()) }
}

/// Student-t 0.975 quantiles, from a printed table, by degrees of freedom.
fn t975(df: usize) -> f64 {
    [f64::NAN, 12.706, 4.303, 3.182, 2.776][df]
}

#[test]
fn three_training_seeds_give_three_networks_and_an_interval_over_them() {
    let dir = tmp("k3");
    let r = compare(&short(), &opts(&dir, 3), &|_, _, _| {}).unwrap();
    assert_eq!(r.train_seeds, 3);
    let hashes: Vec<&String> = std::iter::once(&r.weights).chain(&r.more_weights).map(|w| &w.sha256).collect();
    assert_eq!(hashes.len(), 3);
    assert!(hashes[0] != hashes[1] && hashes[1] != hashes[2] && hashes[0] != hashes[2], "three different networks: {hashes:?}");
    for t in 2..=3 {
        assert!(dir.join(format!("weights-train{t}.json")).is_file());
    }
    // Neural controllers ran K x S times, each with its training seed; the others S times.
    for c in K::ALL {
        let runs: Vec<_> = r.runs.iter().filter(|x| x.controller == c.as_str()).collect();
        if c.needs_weights() {
            assert_eq!(runs.len(), 6, "{}", c.as_str());
            let mut ts: Vec<u64> = runs.iter().map(|x| x.train_seed.unwrap()).collect();
            ts.sort_unstable();
            assert_eq!(ts, [1, 1, 2, 2, 3, 3]);
            assert_eq!(r.get(c).unwrap().runs, 6);
        } else {
            assert_eq!(runs.len(), 2, "{}", c.as_str());
            assert!(runs.iter().all(|x| x.train_seed.is_none()));
        }
    }
    // The claim ANNSMC < SMC, recomputed from the runs: the 3 x 2 grid of differences
    // ISE(annsmc, t, k) - ISE(smc, k); the variance of the grand mean from the spread of the
    // row (training seed) means and the column (evaluation seed) means; Satterthwaite's
    // degrees of freedom, rounded down; t from a printed table.
    let claim = r.claims.iter().find(|c| c.claim.starts_with("ISE(annsmc) < ISE(smc)")).unwrap();
    let d: PairedDifference = serde_json::from_value(claim.numbers.clone()).unwrap();
    assert!(d.interval.contains("3 training seeds x 2 evaluation seed(s)") && d.interval.contains("Satterthwaite"), "{}", d.interval);
    let ise = |c: K, k: u64, t: Option<u64>| r.runs.iter().find(|x| x.controller == c.as_str() && x.seed == k && x.train_seed == t).unwrap().metrics.ise.clone();
    let var = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64
    };
    for j in 0..2 {
        let grid: Vec<[f64; 2]> = (1..=3).map(|t| [1, 2].map(|k| ise(K::Annsmc, k, Some(t))[j] - ise(K::Smc, k, None)[j])).collect();
        let rows: Vec<f64> = grid.iter().map(|r| (r[0] + r[1]) / 2.0).collect();
        let cols: Vec<f64> = (0..2).map(|k| grid.iter().map(|r| r[k]).sum::<f64>() / 3.0).collect();
        let m = rows.iter().sum::<f64>() / 3.0;
        let (a, b) = (var(&rows) / 3.0, var(&cols) / 2.0);
        let df = ((a + b).powi(2) / (a * a / 2.0 + b * b / 1.0)).floor() as usize;
        let half = t975(df) * (a + b).sqrt();
        for (got, want) in d.ci95[j].iter().zip([m - half, m + half]) {
            assert!((got - want).abs() <= 1e-9 * half.abs() + 1e-15, "joint {} (df {df}): {:?} vs {}", j + 1, d.ci95[j], want);
        }
        assert_eq!(d.per_train_seed[j].len(), 3);
        for (got, want) in d.per_train_seed[j].iter().zip(&rows) {
            assert!((got - want).abs() <= 1e-12 * want.abs().max(1e-300));
        }
        let rows_only = t975(2) * (var(&rows) / 3.0).sqrt();
        println!("joint {}: grid {grid:?}; interval {:?} (df {df}); training-seed-means-only half-width {rows_only:e}", j + 1, d.ci95[j]);
    }
    // The report says what its tables' spread covers.
    let md = armlab::compare::markdown(&r, "test");
    assert!(md.contains("3 training seeds x 2 disturbance seeds: it covers both"), "{md}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn one_training_seed_is_the_one_network_comparison_and_says_so() {
    let dir = tmp("k1");
    let r = compare(&short(), &opts(&dir, 1), &|_, _, _| {}).unwrap();
    assert!(r.more_weights.is_empty() && r.runs.iter().all(|x| x.train_seed.is_none()));
    // With one training seed, a claim's interval is the paired Student-t interval over the
    // evaluation seeds, recomputed here: differences d_k, mean +- t(1) sd / sqrt(2).
    let ise = |c: K, k: u64| r.runs.iter().find(|x| x.controller == c.as_str() && x.seed == k).unwrap().metrics.ise.clone();
    for (a, b, name) in [(K::Annsmc, K::Smc, "ISE(annsmc) < ISE(smc)"), (K::Annsmc, K::Nnsmc, "ISE(annsmc) < ISE(nnsmc)")] {
        let claim = r.claims.iter().find(|c| c.claim.starts_with(name)).unwrap();
        let d: PairedDifference = serde_json::from_value(claim.numbers.clone()).unwrap();
        assert!(d.per_train_seed.is_empty() && d.train_seeds.is_empty());
        for j in 0..2 {
            let diffs = [1, 2].map(|k| ise(a, k)[j] - ise(b, k)[j]);
            let m = (diffs[0] + diffs[1]) / 2.0;
            let sd = ((diffs[0] - m).powi(2) + (diffs[1] - m).powi(2)).sqrt();
            let half = t975(1) * sd / 2f64.sqrt();
            for (got, want) in d.ci95[j].iter().zip([m - half, m + half]) {
                assert!((got - want).abs() <= 1e-9 * half.abs() + 1e-15, "{name} joint {}: {:?} vs {want}", j + 1, d.ci95[j]);
            }
            assert!(!claim.holds || m + half < 0.0, "{name} is ticked with an interval reaching {}", m + half);
        }
    }
    let md = armlab::compare::markdown(&r, "test");
    assert!(md.contains("over 2 disturbance seeds only: one trained network"), "{md}");
    assert!(md.contains("covers disturbance seeds only"), "{md}");
    // A weights file with K > 1 is refused: it would be one network for K seeds.
    let s = Scenario { weights: Some(dir.join("weights.json")), ..short() };
    let e = compare(&s, &opts(&dir, 3), &|_, _, _| {}).unwrap_err().to_string();
    assert!(e.contains("train_seeds") && e.contains("--weights"), "{e}");
    let e = compare(&short(), &opts(&dir, 0), &|_, _, _| {}).unwrap_err().to_string();
    assert!(e.contains("train_seeds") && e.contains("at least one"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_report_of_two_training_seeds_reruns_identically() {
    let dir = tmp("rerun");
    let r = compare(&short(), &opts(&dir, 2), &|_, _, _| {}).unwrap();
    let report = dir.join("report.json");
    std::fs::write(&report, serde_json::to_string_pretty(&r).unwrap()).unwrap();
    let re = armlab::rerun::rerun(&report, &dir.join("re"), &|_, _| {}).unwrap();
    assert_eq!((re.identical, re.total), (r.runs.len(), r.runs.len()), "{}", re.summary);
    assert!(dir.join("re/weights-train2.json").is_file());
    std::fs::remove_dir_all(&dir).ok();
}
