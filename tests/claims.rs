//! The comparison's claims section on synthetic runs, expected values by hand: a claim holds
//! only with the margin (the 95% interval of the per-seed paired difference below zero); a
//! claim about a controller with failed runs is not ticked; a settling time that never
//! happened is `> T` and leaves the improvement "not defined".

#[path = "support/scratch.rs"]
mod scratch;
use scratch::Scratch;
use armlab::compare::{claims, paired};
use armlab::metrics::Metrics;
use armlab::run::RunReport;
use armlab::scenario::{ControllerKind as K, Scenario};

fn report(c: K, seed: u64, ise: [f64; 2], settle: Option<[f64; 2]>, failed: bool) -> RunReport {
    RunReport {
        kind: armlab::run::RUN_REPORT_KIND.into(),
        preset_why: String::new(),
        armlab_version: "test".into(),
        controller: c.as_str().into(),
        urdf: "u".into(),
        urdf_sha256: "0".repeat(64),
        plant: "rapier".into(),
        seed,
        duration_s: 20.0,
        dt_s: 0.001,
        steps: 20_000,
        status: if failed { "diverged".into() } else { "ok".into() },
        failure: failed.then(|| "diverged".to_string()),
        metrics: Metrics {
            ise: ise.to_vec(),
            settle_s: settle.unwrap_or([20.0, 20.0]).to_vec(),
            settled: vec![settle.is_some(), settle.is_some()],
            ..Default::default()
        },
        weights_sha256: None,
        train_seed: None,
        scenario: Scenario { controller: c, ..Scenario::default() },
        identity: String::new(),
        chain: Default::default(),
        notices: Vec::new(),
        warnings: Vec::new(),
        wall_s: 0.0,
    }
}

#[test]
fn the_margin_is_the_student_t_interval_of_paired_differences() {
    let seeds = [1, 2, 3];
    // A = 1, 2, 3; B = 2, 4, 6: differences -1, -2, -3: mean -2, sd 1, t(2) = 4.303,
    // half width 4.303 / sqrt(3) = 2.4843: interval [-4.4843, 0.4843] contains 0.
    let mut runs = Vec::new();
    for (i, &k) in seeds.iter().enumerate() {
        let v = (i + 1) as f64;
        runs.push(report(K::Annsmc, k, [v, v], Some([1.0, 1.0]), false));
        runs.push(report(K::Nnsmc, k, [2.0 * v, v + 2.0], Some([2.0, 3.0]), false));
    }
    let d = paired(&runs, &seeds, K::Annsmc, K::Nnsmc, armlab::metrics::Measure::Ise, 2);
    assert_eq!(d.per_seed[0], vec![-1.0, -2.0, -3.0]);
    assert!((d.mean_difference[0] + 2.0).abs() < 1e-12);
    assert!((d.ci95[0][0] + 4.484_3).abs() < 1e-3 && (d.ci95[0][1] - 0.484_3).abs() < 1e-3, "{:?}", d.ci95[0]);
    assert!(!d.a_below(0), "an interval that contains 0 is no margin");
    // Joint 2: differences all -2, sd 0: interval [-2, -2]: below zero.
    assert_eq!(d.ci95[1], [-2.0, -2.0]);
    assert!(d.a_below(1));
    let c = claims(&runs, &seeds, 2);
    let first = &c[0];
    assert_eq!(first.claim, "ISE(annsmc) < ISE(nnsmc) on both joints");
    assert!(!first.holds, "joint 1 has no margin");
    assert_eq!(first.numbers["per_seed"][0][2].as_f64(), Some(-3.0));
    // Settling: 1 vs 2 and 1 vs 3 on every seed: held, improvement (2-1)/2 = 50%.
    let settle = c.iter().find(|x| x.claim.starts_with("annsmc settles faster")).unwrap();
    assert!(settle.holds);
    assert_eq!(settle.numbers["mean_b"][1].as_f64(), Some(3.0));
}

#[test]
fn failed_runs_and_unsettled_runs_are_not_ticked() {
    // Four seeds, so that the three pairs left without the failed one would have a margin.
    let seeds = [1, 2, 3, 4];
    let make = |failed_seed: Option<u64>| {
        let mut runs = Vec::new();
        for &k in &seeds {
            // ANNSMC far better than NNSMC on both joints (differences -4.9 on every seed).
            runs.push(report(K::Annsmc, k, [0.1, 0.1 + k as f64 * 0.01], Some([1.0, 1.0]), false));
            runs.push(report(K::Nnsmc, k, [5.0, 5.0 + k as f64 * 0.01], None, Some(k) == failed_seed));
        }
        runs
    };
    // The control: without a failed run the claim holds.
    assert!(claims(&make(None), &seeds, 2)[0].holds, "the margin is there without the failed run");
    let runs = make(Some(2));
    let c = claims(&runs, &seeds, 2);
    let ise = &c[0];
    assert!(!ise.holds, "a claim about a controller with a failed run is not ticked");
    assert_eq!(ise.numbers["failed"][1].as_u64(), Some(1));
    // NNSMC never settled on the three seeds that did not fail: the settling claim is not
    // decided, the count is recorded.
    let settle = c.iter().find(|x| x.claim.starts_with("annsmc settles faster")).unwrap();
    assert!(!settle.holds);
    assert_eq!(settle.numbers["never_settled"][1][0].as_u64(), Some(3));
}

#[test]
fn a_short_comparison_reports_never_settled_as_beyond_t_and_every_controller() {
    // In 1 s, SMC's joint 2 (1.1 rad of lag on this arm) cannot settle within 0.02 rad.
    let dir = Scratch::new("claims");
    let s = Scenario { duration: 1.0, ..Scenario::default() };
    let opts = armlab::compare::CompareOptions { logs: false, force: true, figures: false, ..armlab::compare::CompareOptions::new(vec![1, 2], dir.to_path_buf()) };
    let r = armlab::compare::compare(&s, &opts, &|_, _, _| {}).unwrap();
    let names: Vec<&str> = r.summary.iter().map(|c| c.controller.as_str()).collect();
    assert_eq!(names, K::ALL.iter().map(|k| k.as_str()).collect::<Vec<_>>(), "one summary entry per controller");
    assert_eq!(r.runs.len(), 20);
    let smc = r.get(K::Smc).unwrap();
    assert_eq!(smc.never_settled[1], 2);
    let md = armlab::compare::markdown(&r, "test");
    let row = md.lines().find(|l| l.starts_with("| smc |")).unwrap();
    assert!(row.contains("> 1.000 (2 of 2 never)"), "{row}");
    assert!(md.contains("## 2. Baselines") && md.contains("## 3. Ablations of ANNSMC"));
    let json = serde_json::to_value(&r).unwrap();
    for c in json["claims"].as_array().unwrap() {
        assert!(c["claim"].is_string() && c["holds"].is_boolean() && c["numbers"]["mean_difference"].is_array(), "{c}");
    }
    // NNSMC's joint 2 does not settle in 20 s (README), let alone in 1 s: the improvement over
    // it is not defined, and the claim is not ticked.
    assert_eq!(r.get(K::Nnsmc).unwrap().never_settled[1], 2);
    assert_eq!(r.annsmc_vs_nnsmc_settling_improvement[1], None, "not defined when a run never settled");
    assert!(md.contains("joint 2 not defined"), "the report says so");
    assert!(!r.claims.iter().find(|c| c.claim.starts_with("annsmc settles faster")).unwrap().holds);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn one_seed_is_labelled_n_1_its_claims_are_not_decided_and_the_report_reads_back() {
    // 3 s on the paper's arm: on joint 1 both ANNSMC (about 0.7 s) and NNSMC (about 2.2 s)
    // settle, so the paper's convergence-speed improvement is defined there.
    let dir = Scratch::new("claims-one");
    let s = Scenario { duration: 3.0, ..Scenario::default() };
    let opts = armlab::compare::CompareOptions { logs: false, force: true, figures: false, ..armlab::compare::CompareOptions::new(vec![1], dir.to_path_buf()) };
    let r = armlab::compare::compare(&s, &opts, &|_, _, _| {}).unwrap();
    // The improvement is (settle_NNSMC - settle_ANNSMC) / settle_NNSMC of the two means.
    let (ann, nn) = (r.get(K::Annsmc).unwrap(), r.get(K::Nnsmc).unwrap());
    assert_eq!((ann.never_settled[0], nn.never_settled[0]), (0, 0));
    let (a, b) = (ann.settle_s.mean[0], nn.settle_s.mean[0]);
    assert!(a > 0.0 && b > a, "ANNSMC {a} s, NNSMC {b} s");
    assert_eq!(r.annsmc_vs_nnsmc_settling_improvement[0], Some((b - a) / b));
    let md = armlab::compare::markdown(&r, "test");
    assert!(md.contains(&format!("joint 1 {:.2}%", 100.0 * (b - a) / b)), "{md}");
    // One seed: a value and n = 1, never "± 0"; every claim not decided, with its numbers.
    let row = md.lines().find(|l| l.starts_with("| smc |")).unwrap();
    assert!(row.contains("(n = 1)") && !row.contains("± 0"), "{row}");
    let claims: Vec<&str> = md.lines().filter(|l| l.starts_with("- [")).collect();
    assert_eq!(claims.len(), r.claims.len());
    for c in &claims {
        assert!(c.starts_with("- [?] ") && c.contains("not decided: 1 seed (2 or more needed)"), "{c}");
    }
    assert!(md.contains("no 95% CI with one seed") && md.contains("per seed ["), "the means and per-seed differences stay");
    // The JSON (its intervals NaN, written as null) reads back as the same report.
    let json = serde_json::to_string(&r).unwrap();
    // One run has no spread to estimate: 0 (the tables print `n = 1` instead).
    for c in &r.summary {
        assert!(c.ise.std.iter().chain(&c.settle_s.std).all(|x| *x == 0.0), "{}: {:?}", c.controller, c.ise.std);
    }
    // A finite mean is a JSON number, a NaN interval (one seed) is null.
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["summary"][0]["ise"]["mean"][0].as_f64(), Some(r.summary[0].ise.mean[0]), "{}", v["summary"][0]["ise"]);
    assert!(v["claims"][0]["numbers"]["ci95"][0][0].is_null(), "{}", v["claims"][0]["numbers"]["ci95"]);
    let back: armlab::compare::CompareReport = serde_json::from_str(&json).expect("report.json reads back");
    assert_eq!(back.claims.len(), r.claims.len());
    assert_eq!(serde_json::to_string(&back).unwrap(), json);

    // The same report at 6 joints (every per-joint summary array widened from 2 to 6 entries,
    // joint j + 2 a copy of joint j): one row per controller and joint, each table line within
    // about 120 columns, where one column per joint and measure made 18 columns.
    let mut wide: serde_json::Value = serde_json::from_str(&json).unwrap();
    fn widen(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Array(a) if a.len() == 2 && a.iter().all(|x| !x.is_object()) => {
                let copy = a.clone();
                a.extend(copy.iter().cloned().chain(copy.iter().cloned()));
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(widen),
            serde_json::Value::Object(m) => m.values_mut().for_each(widen),
            _ => {}
        }
    }
    widen(&mut wide["summary"]);
    let six: armlab::compare::CompareReport = serde_json::from_value(wide).unwrap();
    assert_eq!(six.get(K::Smc).unwrap().ise.mean.len(), 6);
    let md6 = armlab::compare::markdown(&six, "test");
    let table: Vec<&str> = md6.lines().filter(|l| l.starts_with("| ")).collect();
    for c in &six.summary {
        let name = c.controller.as_str();
        let rows: Vec<&str> = md6.lines().skip_while(|l| !l.starts_with(&format!("| {name} |"))).take(6).collect();
        for (j, row) in rows.iter().enumerate() {
            let first = format!("| {name} | 1 |");
            assert!(row.starts_with(if j == 0 { first.as_str() } else { "|  | " }) && row.contains(&format!("| {} | ", j + 1)), "{name} row {}: {row}", j + 1);
        }
        assert_eq!(rows.len(), 6, "{name}: one row per joint");
    }
    let smc: Vec<&str> = md6.lines().skip_while(|l| !l.starts_with("| smc |")).take(6).collect();
    assert!(md6.contains("one row per joint"), "the measures' note says how the table reads");
    let widest = table.iter().map(|l| l.chars().count()).max().unwrap();
    assert!(widest <= 140, "a 6-joint table line of {widest} characters:\n{}", table.iter().max_by_key(|l| l.len()).unwrap());
    println!("6 joints: {} table lines, the widest {widest} characters (measured 132)\n{}", table.len(), smc.join("\n"));
    std::fs::remove_dir_all(&dir).ok();
}

/// Three networks (training seeds) on one disturbance seed are three pairs but one seed: the
/// disturbance's variation is in no interval, so no claim is decided (was: 3 pairs counted as
/// 3 seeds, and the claim decided on one disturbance seed).
#[test]
fn three_networks_on_one_seed_do_not_decide_a_claim() {
    let mut runs = Vec::new();
    for t in 1..=3u64 {
        let mut r = report(K::Annsmc, 1, [t as f64, 1.0], Some([1.0, 1.0]), false);
        r.train_seed = Some(t);
        runs.push(r);
    }
    runs.push(report(K::Smc, 1, [5.0, 5.0], Some([1.0, 1.0]), false));
    let d = armlab::compare::paired_over(&runs, &[1], 3, K::Annsmc, K::Smc, armlab::metrics::Measure::Ise, 2);
    assert_eq!(d.seeds, vec![1, 1, 1], "three pairs, one per network");
    assert_eq!(d.per_seed[0], vec![-4.0, -3.0, -2.0]);
    assert_eq!(d.undecidable().as_deref(), Some("not decided: 1 seed (2 or more needed)"));
}

/// A pair in which either run failed is no pair: its partial measures enter no difference (the
/// failure is counted instead, and no claim on it is ticked).
#[test]
fn a_failed_run_leaves_its_pair_out_of_the_differences() {
    let seeds = [1, 2, 3];
    let mut runs = Vec::new();
    for &k in &seeds {
        runs.push(report(K::Annsmc, k, [1.0, 1.0], Some([1.0, 1.0]), k == 2));
        runs.push(report(K::Nnsmc, k, [3.0, 2.0 + k as f64], Some([2.0, 2.0]), false));
    }
    let d = paired(&runs, &seeds, K::Annsmc, K::Nnsmc, armlab::metrics::Measure::Ise, 2);
    assert_eq!(d.seeds, vec![1, 3], "seed 2's pair is left out");
    assert_eq!(d.per_seed[1], vec![-2.0, -4.0]);
    assert_eq!(d.failed, [1, 0]);
}

/// A summary's mean ± standard deviation are those of its runs' values, computed here from the
/// runs alone: over two seeds the sample standard deviation is |a - b| / sqrt(2).
#[test]
fn a_summary_is_the_mean_and_sample_sd_of_its_runs() {
    let dir = Scratch::new("claims-summary");
    let s = Scenario { duration: 0.3, ..Scenario::default() };
    let opts = armlab::compare::CompareOptions { logs: false, force: true, figures: false, ..armlab::compare::CompareOptions::new(vec![1, 2], dir.to_path_buf()) };
    let r = armlab::compare::compare(&s, &opts, &|_, _, _| {}).unwrap();
    for k in [K::Smc, K::Annsmc, K::Pid] {
        let c = r.get(k).unwrap();
        let runs: Vec<&RunReport> = r.runs.iter().filter(|x| x.scenario.controller == k).collect();
        assert_eq!(runs.len(), 2, "{k}");
        for j in 0..2 {
            let (a, b) = (runs[0].metrics.ise[j], runs[1].metrics.ise[j]);
            assert!(a != b, "{k} joint {}: two seeds, two values", j + 1);
            assert!((c.ise.mean[j] - (a + b) / 2.0).abs() <= 1e-15 * a.abs().max(b.abs()), "{k} joint {}: mean {} of {a}, {b}", j + 1, c.ise.mean[j]);
            let sd = (a - b).abs() / 2f64.sqrt();
            assert!((c.ise.std[j] - sd).abs() <= 1e-12 * sd, "{k} joint {}: sd {} for {sd}", j + 1, c.ise.std[j]);
        }
    }
}

/// The decision's two edges: two seeds are enough to decide (one is not), and an interval whose
/// upper end is exactly 0 does not put A below B (the margin is strict).
#[test]
fn two_seeds_decide_and_an_interval_touching_zero_does_not() {
    let seeds = [1, 2];
    let mut runs = Vec::new();
    for (i, &k) in seeds.iter().enumerate() {
        runs.push(report(K::Annsmc, k, [1.0, 1.0], Some([1.0, 1.0]), false));
        runs.push(report(K::Nnsmc, k, [2.0 + i as f64, 3.0], Some([2.0, 2.0]), false));
    }
    let mut d = paired(&runs, &seeds, K::Annsmc, K::Nnsmc, armlab::metrics::Measure::Ise, 2);
    assert_eq!(d.undecidable(), None, "two seeds");
    assert!(d.a_below(1), "joint 2: differences -2, -2: an interval of zero width below 0: {:?}", d.ci95[1]);
    d.ci95[1] = [-1.0, 0.0];
    assert!(!d.a_below(1), "an upper end of exactly 0 is not below 0");
    d.ci95[1] = [-1.0, -1e-300];
    assert!(d.a_below(1));
}
