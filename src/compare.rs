//! The comparison (section 4, Table 1, and issue 10): train the network once (or load weights),
//! run every controller on the same evaluation seeds, and summarise the measures per controller
//! (mean and spread over seeds) in three tables: the paper's controllers (SMC, NNSMC, ANNSMC,
//! ANNSMC-literal), the baselines (CTC, PID, STSMC), the ablations of ANNSMC (untrained,
//! printed bounds, Wk only). The claims section decides, from this run's numbers, the paper's
//! claims (the ISE ordering of Table 1 and the "41.13% / 40.15%" convergence speed-up), ANNSMC
//! against each baseline, and what each ingredient of ANNSMC contributes.
//!
//! A claim "A < B" holds when no run of A or B failed and, on every joint, the Student-t 95%
//! interval of the per-seed paired difference `A - B` lies below zero (the margin is the
//! interval's upper end). Settling claims also need every run of both to have settled.
//!
//! Runs are independent and go to a rayon pool (the controllers without a network run while
//! the network trains); results are collected in job order, so the report does not depend on
//! the number of threads.

use crate::error::{Error, Result};
use crate::metrics::{self, Measure};
use crate::stats;
use crate::run::{LogOptions, RunReport, Setup};
use crate::scenario::{ControllerKind, Scenario};
use crate::train::{train_setup, WeightsFile};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One run of the comparison: its report, and its trace when a figure needs it.
type RunResult = Result<(RunReport, Option<crate::plot::Trace>)>;
/// One pair's training seed, evaluation seed, and values (A, B) of a measure, per joint.
type SeedPair = (u64, u64, Vec<f64>, Vec<f64>);

/// What to compare and where to write it.
#[derive(Debug, Clone)]
pub struct CompareOptions {
    /// Evaluation seeds (each below the training seed base).
    pub seeds: Vec<u64>,
    /// Output directory (created if absent).
    pub out_dir: PathBuf,
    /// Write one MCAP per run.
    pub logs: bool,
    /// Overwrite existing outputs.
    pub force: bool,
    /// Draw the paper's figures (seed 1 of every controller) into `out_dir/figures`.
    pub figures: bool,
    /// Training seeds K (>= 1): K networks are trained (training seed 1 is the scenario's
    /// training configuration, seed t its `TrainingConfig::for_train_seed(t)`), every
    /// controller with a network runs with each, and claims about them are decided over
    /// training seed x evaluation seed.
    pub train_seeds: usize,
    /// Weights files for training seeds 2..=K, loaded instead of trained (`rerun`); empty to
    /// train them. Training seed 1's is the scenario's `weights`, or `first_weights`.
    pub more_weights: Vec<PathBuf>,
    /// Training seed 1's network, loaded instead of trained while the scenario says it is
    /// trained (`rerun` of a comparison that trained it: the file is what its training wrote,
    /// so the rerun's runs are the report's experiments, identities included).
    pub first_weights: Option<PathBuf>,
}

impl CompareOptions {
    /// The options for `seeds` into `out_dir`: with logs and figures, one training seed.
    pub fn new(seeds: Vec<u64>, out_dir: PathBuf) -> Self {
        CompareOptions { seeds, out_dir, logs: true, force: false, figures: true, train_seeds: 1, more_weights: Vec::new(), first_weights: None }
    }
}

/// Where an interrupted command's run logs are, for its message (empty without logs).
pub(crate) fn logs_note(logs: bool, dir: &std::path::Path) -> String {
    if logs { format!(" (the runs' logs, finalized with what they hold, are in {})", dir.display()) } else { String::new() }
}

/// Progress callbacks: `(phase, done, total)`; `done` counts completed runs or episodes.
pub type Progress<'a> = &'a (dyn Fn(&str, usize, usize) + Sync);

/// Runs the comparison on scenario `s` (its `controller` field is ignored; `weights`, when set,
/// is loaded instead of training).
pub fn compare(s: &Scenario, opts: &CompareOptions, progress: Progress) -> Result<CompareReport> {
    let start = Instant::now();
    s.validate()?;
    if opts.seeds.is_empty() {
        return Err(Error::param("seeds", 0, "need at least one evaluation seed"));
    }
    if let Some(seed) = opts.seeds.iter().find(|&&k| k >= s.training.seed_base) {
        return Err(Error::param(
            "seeds",
            seed,
            format!("evaluation seeds must be below the training seed base {}", s.training.seed_base),
        ));
    }
    if opts.train_seeds == 0 {
        return Err(Error::param("train_seeds", 0, "need at least one training seed"));
    }
    if let (Some(w), Some(_)) = (&s.weights, &opts.first_weights) {
        return Err(Error::param("weights", w.display(), "is given twice: as the scenario's weights and as the first training seed's network (give one)"));
    }
    if opts.train_seeds > 1 && s.weights.is_some() && opts.more_weights.len() + 1 != opts.train_seeds {
        return Err(Error::param(
            "train_seeds",
            opts.train_seeds,
            "trains one network per training seed, and a weights file is given: drop --weights, or --train-seeds",
        ));
    }
    if !opts.out_dir.is_dir() {
        std::fs::create_dir_all(&opts.out_dir).map_err(|e| Error::io(&opts.out_dir, "creating output directory", e))?;
    }
    let arm = crate::run::load_arm(s)?;
    compare_setup(&Setup::new(s, arm)?, s, opts, progress, start)
}

fn compare_setup(setup: &Setup, s: &Scenario, opts: &CompareOptions, progress: Progress, start: Instant) -> Result<CompareReport> {
    let k_train = opts.train_seeds;
    // A job: the controller, the evaluation seed, and the training seed (1..=K) of its network.
    let jobs: Vec<(ControllerKind, u64, u64)> = ControllerKind::ALL
        .iter()
        .flat_map(|&c| {
            let trains = if c.needs_weights() { k_train as u64 } else { 1 };
            opts.seeds.iter().flat_map(move |&k| (1..=trains).map(move |t| (c, k, t)))
        })
        .collect();
    for &(c, seed, t) in &jobs {
        if opts.logs {
            crate::log::check_output_path(&log_path_trained(&opts.out_dir, c, seed, t), opts.force)?;
        }
    }
    let done = std::sync::atomic::AtomicUsize::new(0);
    let first_seed = opts.seeds[0];
    let kin = setup.arm.kinematics();
    let one = |c: ControllerKind, seed: u64, t: u64, weights: Option<&WeightsRef>| -> Result<(RunReport, Option<crate::plot::Trace>)> {
        let mut sc = setup.with_controller(c).with_seed(seed);
        // A run on training seed t's network records the training that made it, so that its
        // resolved scenario (and identity) is that network's, not training seed 1's.
        if c.needs_weights() {
            sc.resolved.training = setup.resolved.training.for_train_seed(t);
        } else {
            // A controller without a network reads no weights file: its experiment names none,
            // and records the width a run without a weights file trains, as resolving its
            // record again gives (its identity is then that record's).
            sc.resolved.weights = None;
            sc.resolved.training.hidden = Some(sc.resolved.training.hidden_for(setup.dof()));
        }
        // Only the figures' seed of the paper's controllers needs its steps kept.
        let traced = seed == first_seed && t == 1 && ControllerKind::PAPER.contains(&c);
        let log = LogOptions {
            mcap: opts.logs.then(|| log_path_trained(&opts.out_dir, c, seed, t)),
            force: opts.force,
            live: None,
            record_tape: traced && opts.figures,
        };
        let driver = match weights {
            Some(w) => crate::execute::Driver::Weights(&w.file, &w.path),
            None => crate::execute::Driver::BuiltIn,
        };
        let out = crate::execute::execute(&sc, driver, &log)?;
        // Progress counts completed runs only (an interrupted one is not done).
        if out.report.status != "interrupted" {
            let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress("runs", n, jobs.len());
        }
        let trace = traced.then(|| crate::plot::Trace::from_tape(c.as_str(), &out.tape, &kin));
        Ok((out.report, trace))
    };

    // The controllers without a network run while it trains.
    let (plain, neural): (Vec<usize>, Vec<usize>) = (0..jobs.len()).partition(|&i| !jobs[i].0.needs_weights());
    let n = setup.dof();
    let t_train = Instant::now();
    let trained_episodes = std::sync::atomic::AtomicUsize::new(0);
    let (weights, plain_runs) = rayon::join(
        || -> Result<(Vec<WeightsRef>, f64)> {
            let ws = (1..=k_train as u64)
                .into_par_iter()
                .map(|t| -> Result<WeightsRef> {
                    let given = if t == 1 { opts.first_weights.clone().or_else(|| s.weights.clone()) } else { opts.more_weights.get(t as usize - 2).cloned() };
                    if let Some(path) = given {
                        let (file, _) = WeightsFile::load(&path, n)?;
                        // The executor refuses each run on a training seed; refused here first,
                        // for all the seeds at once, before any run starts.
                        file.check_disjoint(&opts.seeds, &path.display().to_string())?;
                        return Ok(WeightsRef { path: path.display().to_string(), sha256: file.hash(), trained_here: false, file });
                    }
                    let total = s.training.episodes * k_train;
                    // Training seed t's plan, as its runs record it.
                    let mut seeded = setup.clone();
                    seeded.resolved.training = setup.resolved.training.for_train_seed(t);
                    let file = train_setup(&seeded, &mut |_, _| {
                        let e = trained_episodes.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                        progress("training", e, total)
                    })?;
                    let path = opts.out_dir.join(weights_name(t));
                    file.save(&path, true)?;
                    Ok(WeightsRef { path: path.display().to_string(), sha256: file.hash(), trained_here: true, file })
                })
                .collect::<Result<Vec<_>>>()?;
            Ok((ws, t_train.elapsed().as_secs_f64()))
        },
        || plain.par_iter().map(|&i| one(jobs[i].0, jobs[i].1, 1, None)).collect::<Vec<_>>(),
    );
    let (all_weights, training_wall_s) = weights?;
    if let Some(partial) = all_weights.iter().find(|w| w.file.provenance.partial) {
        let (k, n) = (partial.file.provenance.loss_per_episode.len(), s.training.episodes);
        let plain_done = plain_runs.iter().filter(|r| r.as_ref().is_ok_and(|(r, _)| r.status != "interrupted")).count();
        let what = format!(
            "the network's training completed ({k} of {n} episodes; the partial weights are in {}); {plain_done} of the {} runs without a network completed{}",
            partial.path,
            plain.len(),
            logs_note(opts.logs, &opts.out_dir),
        );
        return Err(Error::InterruptedEarly { what });
    }
    let weights = all_weights[0].clone();
    let mut warnings = setup.warnings();
    warnings.extend(weights.file.mismatch_warning(&setup.arm).map(|w| format!("{}: {w}", weights.path)));
    let neural_runs: Vec<_> = neural
        .par_iter()
        .map(|&i| {
            let (c, seed, t) = jobs[i];
            one(c, seed, t, Some(&all_weights[t as usize - 1]))
        })
        .collect();

    let mut slots: Vec<Option<RunResult>> = (0..jobs.len()).map(|_| None).collect();
    for (i, r) in plain.iter().zip(plain_runs).chain(neural.iter().zip(neural_runs)) {
        slots[*i] = Some(r);
    }
    let mut runs = Vec::with_capacity(jobs.len());
    let mut traces = Vec::new();
    for (slot, &(c, _, t)) in slots.into_iter().zip(&jobs) {
        let (mut report, trace) = slot.ok_or_else(|| Error::param("runs", "?", "comparison lost a run"))??;
        // The executor recorded the network's hash; the training seed is compare's.
        if c.needs_weights() {
            report.train_seed = (k_train > 1).then_some(t);
        }
        runs.push(report);
        traces.extend(trace);
    }
    if crate::interrupt::requested() && runs.iter().all(|r| r.status == "interrupted") {
        let logs = logs_note(opts.logs, &opts.out_dir);
        return Err(Error::InterruptedEarly { what: format!("any of the {} runs completed{logs}", runs.len()) });
    }
    let figures = if opts.figures {
        progress("figures", 0, 1);
        let files = crate::plot::write_figures(&traces, &opts.out_dir.join("figures"))?;
        progress("figures", 1, 1);
        files.iter().map(|p| p.display().to_string()).collect()
    } else {
        Vec::new()
    };

    let summary: Vec<ControllerSummary> = ControllerKind::ALL
        .iter()
        .map(|c| summarise(*c, n, runs.iter().filter(|r| r.scenario.controller == *c)))
        .collect();
    let find = |c: ControllerKind| summary.iter().find(|x| x.controller == c);
    let (nn, ann) = match (find(ControllerKind::Nnsmc), find(ControllerKind::Annsmc)) {
        (Some(a), Some(b)) => (a, b),
        _ => return Err(Error::param("controllers", "?", "comparison lost a controller")),
    };
    // Defined only when both settled in every completed run on that joint.
    // Defined only when both completed some run, and settled in every completed run on that
    // joint (a summary of no run is not defined, never 0 or 100%).
    let completed = nn.runs > nn.failed && ann.runs > ann.failed;
    let improvement: Vec<Option<f64>> = (0..n).map(|j| {
        (completed && ann.never_settled[j] == 0 && nn.never_settled[j] == 0)
            .then(|| metrics::improvement(ann.settle_s.mean[j], nn.settle_s.mean[j]))
            .flatten()
    }).collect();
    let ise_reduction: Vec<Option<f64>> = (0..n).map(|j| (completed && nn.ise.mean[j] > 0.0).then(|| 1.0 - ann.ise.mean[j] / nn.ise.mean[j])).collect();
    let claims = claims_over(&runs, &opts.seeds, k_train, n);
    Ok(CompareReport {
        kind: COMPARE_REPORT_KIND.into(),
        armlab_version: env!("CARGO_PKG_VERSION").into(),
        urdf_sha256: setup.arm.hash(),
        scenario: setup.scenario(),
        seeds: opts.seeds.clone(),
        train_seeds: k_train,
        weights,
        more_weights: all_weights[1..].to_vec(),
        interval: interval_method(k_train, opts.seeds.len()),
        summary,
        annsmc_vs_nnsmc_settling_improvement: improvement,
        annsmc_vs_nnsmc_ise_reduction: ise_reduction,
        claims,
        notices: setup.notices(),
        warnings,
        partial: runs.iter().any(|r| !r.ok()),
        runs,
        figures,
        training_wall_s,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// The paired per-seed difference `A - B` of `measure` (ISE or the settling time) over `seeds`,
/// with one training seed. `joints` is the arm's joint count.
pub fn paired(runs: &[RunReport], seeds: &[u64], a: ControllerKind, b: ControllerKind, measure: Measure, joints: usize) -> PairedDifference {
    paired_over(runs, seeds, 1, a, b, measure, joints)
}

/// [`paired`] over `train_seeds` training seeds K. A pair is (training seed, evaluation seed):
/// a controller without a network is the same run for every training seed. With K = 1, or
/// when neither controller has a network, the interval is the paired Student-t interval over
/// the evaluation seeds. Otherwise the K x S differences form a crossed design (every
/// network meets the same disturbance seeds, so a seed's effect is shared by every training
/// seed's mean), and the interval is [`stats::crossed_ci95`]'s: the variance of the grand mean
/// from the spread of the K per-training-seed means and of the S per-evaluation-seed means,
/// Satterthwaite's degrees of freedom. It covers both sources.
pub fn paired_over(runs: &[RunReport], seeds: &[u64], train_seeds: usize, a: ControllerKind, b: ControllerKind, measure: Measure, joints: usize) -> PairedDifference {
    let trains = |c: ControllerKind| if c.needs_weights() { train_seeds as u64 } else { 1 };
    let k_pairs = trains(a).max(trains(b));
    let by_train = k_pairs > 1;
    let get = |c: ControllerKind, k: u64, t: u64| {
        let t = if c.needs_weights() && train_seeds > 1 { Some(t) } else { None };
        runs.iter().find(|r| r.scenario.controller == c && r.seed == k && r.train_seed == t)
    };
    let keys: Vec<(u64, u64)> = (1..=k_pairs).flat_map(|t| seeds.iter().map(move |&k| (t, k))).collect();
    let value = |r: &RunReport| r.metrics.get(measure).to_vec();
    let failed = [a, b].map(|c| (1..=trains(c)).flat_map(|t| seeds.iter().map(move |&k| (t, k))).filter(|&(t, k)| get(c, k, t).is_none_or(|r| !r.ok())).count());
    let never_settled = [a, b].map(|c| {
        (0..joints).map(|j| {
            if measure == Measure::SettleS {
                (1..=trains(c)).flat_map(|t| seeds.iter().map(move |&k| (t, k))).filter(|&(t, k)| get(c, k, t).is_some_and(|r| r.ok() && !r.metrics.settled[j])).count()
            } else {
                0
            }
        }).collect::<Vec<usize>>()
    });
    let pairs: Vec<SeedPair> = keys
        .iter()
        .filter_map(|&(t, k)| match (get(a, k, t), get(b, k, t)) {
            (Some(x), Some(y)) if x.ok() && y.ok() => Some((t, k, value(x), value(y))),
            _ => None,
        })
        .collect();
    // Per joint, the values of A and of B over the pairs where both completed, in pair order.
    let a_values: Vec<Vec<f64>> = (0..joints).map(|j| pairs.iter().map(|p| p.2[j]).collect()).collect();
    let b_values: Vec<Vec<f64>> = (0..joints).map(|j| pairs.iter().map(|p| p.3[j]).collect()).collect();
    let d: Vec<stats::Paired> = a_values.iter().zip(&b_values).map(|(x, y)| stats::paired(x, y)).collect();
    // Per joint, the mean difference of each training seed (over its evaluation seeds).
    let cell = |j: usize, t: u64, k: u64| pairs.iter().zip(&d[j].differences).find(|(p, _)| p.0 == t && p.1 == k).map(|(_, x)| *x);
    let per_train: Vec<Vec<f64>> = if by_train {
        (0..joints)
            .map(|j| {
                (1..=k_pairs)
                    .filter_map(|t| {
                        let v: Vec<f64> = seeds.iter().filter_map(|&k| cell(j, t, k)).collect();
                        (!v.is_empty()).then(|| stats::mean(&v))
                    })
                    .collect()
            })
            .collect()
    } else {
        Vec::new()
    };
    // Over training seeds, the crossed two-way interval of the grid of differences (defined
    // when every pair completed; a claim with a failed run fails anyway).
    let ci95: Vec<[f64; 2]> = if by_train {
        (0..joints)
            .map(|j| {
                let grid: Option<Vec<Vec<f64>>> = (1..=k_pairs).map(|t| seeds.iter().map(|&k| cell(j, t, k)).collect()).collect();
                grid.map_or([f64::NAN; 2], |g| stats::crossed_ci95(&g).0)
            })
            .collect()
    } else {
        d.iter().map(|d| d.ci95).collect()
    };
    PairedDifference {
        a: a.as_str().into(),
        b: b.as_str().into(),
        measure,
        seeds: pairs.iter().map(|p| p.1).collect(),
        train_seeds: if by_train { pairs.iter().map(|p| p.0).collect() } else { Vec::new() },
        mean_a: a_values.iter().map(|v| stats::mean(v)).collect(),
        mean_b: b_values.iter().map(|v| stats::mean(v)).collect(),
        mean_difference: d.iter().map(|d| d.mean).collect(),
        ci95,
        per_train_seed: per_train,
        interval: interval_method(k_pairs as usize, seeds.len()),
        per_seed: d.into_iter().map(|d| d.differences).collect(),
        failed,
        never_settled,
    }
}

/// What an interval over `train_seeds` training seeds and `seeds` evaluation seeds covers.
pub fn interval_method(train_seeds: usize, seeds: usize) -> String {
    if train_seeds > 1 {
        format!(
            "crossed two-way 95% interval over {train_seeds} training seeds x {seeds} evaluation seed(s): mean ± t(ν) sqrt(s_T²/{train_seeds} + s_E²/{seeds}), s_T² the variance of the per-training-seed means of the paired difference, s_E² of the per-evaluation-seed means, ν by Satterthwaite; it covers training-seed and disturbance-seed variation"
        )
    } else {
        format!("paired Student-t 95% interval over {seeds} evaluation seed(s): it covers disturbance seeds only, with one trained network (`--train-seeds K` trains K)")
    }
}

/// "both joints" on two joints, "all N joints" beyond.
pub fn every_joint(joints: usize) -> String {
    if joints == 2 { "both joints".into() } else { format!("all {joints} joints") }
}

/// Every claim of the comparison, decided on `runs` of an arm of `joints` joints, with one
/// training seed.
pub fn claims(runs: &[RunReport], seeds: &[u64], joints: usize) -> Vec<Claim> {
    claims_over(runs, seeds, 1, joints)
}

/// [`claims`] over `train_seeds` training seeds (see [`paired_over`]).
pub fn claims_over(runs: &[RunReport], seeds: &[u64], train_seeds: usize, joints: usize) -> Vec<Claim> {
    use ControllerKind as K;
    let less = |group: &str, claim: String, a: K, b: K, measure: Measure| {
        let d = paired_over(runs, seeds, train_seeds, a, b, measure, joints);
        Claim { group: group.into(), claim, holds: d.a_below_everywhere(), numbers: serde_json::to_value(&d).unwrap_or_default() }
    };
    let on = every_joint(joints);
    let ise = |a: K, b: K| format!("ISE({}) < ISE({}) on {on}", a.as_str(), b.as_str());
    let mut v = vec![
        less("paper", ise(K::Annsmc, K::Nnsmc), K::Annsmc, K::Nnsmc, Measure::Ise),
        less("paper", ise(K::Annsmc, K::Smc), K::Annsmc, K::Smc, Measure::Ise),
        less("paper", ise(K::Nnsmc, K::Smc), K::Nnsmc, K::Smc, Measure::Ise),
        less("paper", format!("annsmc settles faster than nnsmc on {on} (paper: 41.13% / 40.15%)"), K::Annsmc, K::Nnsmc, Measure::SettleS),
    ];
    for b in ControllerKind::BASELINES {
        v.push(less("baselines", ise(K::Annsmc, b), K::Annsmc, b, Measure::Ise));
    }
    v.push(less("ablations", format!("offline training improves ANNSMC: {}", ise(K::Annsmc, K::AnnsmcUntrained)), K::Annsmc, K::AnnsmcUntrained, Measure::Ise));
    v.push(less("ablations", format!("bounds from the injected weights beat the printed bounds: {}", ise(K::Annsmc, K::AnnsmcPrintedBounds)), K::Annsmc, K::AnnsmcPrintedBounds, Measure::Ise));
    v.push(less("ablations", format!("adapting the hidden layer helps: {}", ise(K::Annsmc, K::AnnsmcWkOnly)), K::Annsmc, K::AnnsmcWkOnly, Measure::Ise));
    v
}

/// The MCAP path of one run of the comparison.
pub fn log_path(dir: &Path, c: ControllerKind, seed: u64) -> PathBuf {
    log_path_trained(dir, c, seed, 1)
}

/// The MCAP path of one run with training seed `t`'s network (`-train<t>` from t = 2).
pub fn log_path_trained(dir: &Path, c: ControllerKind, seed: u64, t: u64) -> PathBuf {
    let train = if t > 1 { format!("-train{t}") } else { String::new() };
    dir.join(format!("{}-seed{seed}{train}.mcap", c.as_str()))
}

/// The weights file of training seed `t`: `weights.json`, then `weights-train<t>.json`.
pub fn weights_name(t: u64) -> String {
    if t > 1 { format!("weights-train{t}.json") } else { "weights.json".into() }
}

fn summarise<'a>(kind: ControllerKind, joints: usize, runs: impl Iterator<Item = &'a RunReport>) -> ControllerSummary {
    let runs: Vec<&RunReport> = runs.collect();
    let ok: Vec<&&RunReport> = runs.iter().filter(|r| r.failure.is_none()).collect();
    let stat = |f: fn(&RunReport) -> &Vec<f64>| Stat::of(&ok.iter().map(|r| f(r).clone()).collect::<Vec<_>>(), joints);
    ControllerSummary {
        controller: kind,
        runs: runs.len(),
        failed: runs.len() - ok.len(),
        never_settled: (0..joints).map(|j| ok.iter().filter(|r| !r.metrics.settled[j]).count()).collect(),
        ise: stat(|r| &r.metrics.ise),
        settle_s: stat(|r| &r.metrics.settle_s),
        rms_late: stat(|r| &r.metrics.rms_late),
        max_abs_e_tail: stat(|r| &r.metrics.max_abs_e_tail),
        tv_per_s: stat(|r| &r.metrics.tv_per_s),
        max_abs_tau: stat(|r| &r.metrics.max_abs_tau),
        saturated_fraction: stat(|r| &r.metrics.saturated_fraction),
    }
}

mod report;
mod types;
pub use report::{markdown, write_reports, ReportFiles};
pub use types::{Claim, CompareReport, ControllerSummary, PairedDifference, Stat, WeightsRef, COMPARE_REPORT_KIND, PAPER_IMPROVEMENT, PAPER_TABLE1};
