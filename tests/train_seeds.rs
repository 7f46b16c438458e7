//! `compare --train-seeds K` (issue 20, item 5): K networks, each neural controller run with
//! each on every evaluation seed, and claims about a network decided over training seed x
//! evaluation seed. The interval is recomputed here from the runs alone (the K per-training-
//! seed means of the paired difference, Student-t with K - 1 degrees of freedom, the quantile
//! typed from a table), so it is checked against an independent computation, not against the
//! code that made it. K = 1 gives exactly the one-network comparison; `--weights` with K > 1
//! is refused; a K = 2 report reruns identically.

use armlab::compare::{compare, CompareOptions, PairedDifference};
use armlab::scenario::{ControllerKind as K, Scenario};
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("armlab-train-seeds-{}-{name}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    d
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
    [f64::NAN, 12.706, 4.303, 3.182][df]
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
    // The claim ANNSMC < SMC, recomputed from the runs: per training seed, the mean over the
    // evaluation seeds of ISE(annsmc, t, k) - ISE(smc, k); then mean +- t(2) sd / sqrt(3).
    let claim = r.claims.iter().find(|c| c.claim.starts_with("ISE(annsmc) < ISE(smc)")).unwrap();
    let d: PairedDifference = serde_json::from_value(claim.numbers.clone()).unwrap();
    assert!(d.interval.contains("3 per-training-seed means") && d.interval.contains("2 degrees of freedom"), "{}", d.interval);
    let ise = |c: K, k: u64, t: Option<u64>| r.runs.iter().find(|x| x.controller == c.as_str() && x.seed == k && x.train_seed == t).unwrap().metrics.ise.clone();
    for j in 0..2 {
        let means: Vec<f64> = (1..=3).map(|t| (ise(K::Annsmc, 1, Some(t))[j] - ise(K::Smc, 1, None)[j] + ise(K::Annsmc, 2, Some(t))[j] - ise(K::Smc, 2, None)[j]) / 2.0).collect();
        let m = means.iter().sum::<f64>() / 3.0;
        let sd = (means.iter().map(|x| (x - m).powi(2)).sum::<f64>() / 2.0).sqrt();
        let half = t975(2) * sd / 3f64.sqrt();
        for (got, want) in d.ci95[j].iter().zip([m - half, m + half]) {
            assert!((got - want).abs() <= 1e-3 * half.abs() + 1e-15, "joint {}: {:?} vs {}", j + 1, d.ci95[j], want);
        }
        assert_eq!(d.per_train_seed[j].len(), 3);
        // The interval is centred on the mean of the per-training-seed means.
        assert!(((d.ci95[j][0] + d.ci95[j][1]) / 2.0 - m).abs() <= 1e-12 * m.abs().max(1e-300), "joint {}", j + 1);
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
    // Claims over one training seed are the per-seed paired claims.
    let again = armlab::compare::claims(&r.runs, &[1, 2], 2);
    assert_eq!(again, r.claims);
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
