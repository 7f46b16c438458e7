//! The paper's comparison (section 4, Table 1): train the network once (or load weights), run
//! SMC, NNSMC, ANNSMC and ANNSMC-literal on the same evaluation seeds, and summarise the
//! measures per controller (mean and spread over seeds), with the paper's claims checked:
//! the ISE ordering and ANNSMC's convergence-speed improvement over NNSMC ("41.13% / 40.15%").
//!
//! Runs are independent and go to a rayon pool; results are collected in job order, so the
//! report does not depend on the number of threads.

use crate::error::{Error, Result};
use crate::metrics;
use crate::run::{build_controller, run_arm, LogOptions, RunReport};
use crate::scenario::{ControllerKind, Scenario};
use crate::train::{train, WeightsFile};
use crate::urdf::ArmDescription;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The paper's Table 1 (its own MATLAB run): ISE e1, e2 for NNSMC, ANNSMC, SMC.
pub const PAPER_TABLE1: [(&str, [f64; 2]); 3] = [("nnsmc", [6.1398, 80.2373]), ("annsmc", [2.8940, 47.241]), ("smc", [9.6930, 108.6011])];
/// The paper's claimed convergence-speed improvement of ANNSMC over NNSMC (joint 1, joint 2).
pub const PAPER_IMPROVEMENT: [f64; 2] = [0.4113, 0.4015];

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
}

/// Mean and sample standard deviation per joint.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Stat {
    pub mean: [f64; 2],
    pub std: [f64; 2],
}

impl Stat {
    fn of(values: &[[f64; 2]]) -> Self {
        let n = values.len().max(1) as f64;
        let mut mean = [0.0; 2];
        let mut std = [0.0; 2];
        for j in 0..2 {
            mean[j] = values.iter().map(|v| v[j]).sum::<f64>() / n;
            std[j] = if values.len() > 1 {
                (values.iter().map(|v| (v[j] - mean[j]).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
            } else {
                0.0
            };
        }
        Stat { mean, std }
    }
}

/// One controller's measures over the seeds.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ControllerSummary {
    pub controller: String,
    pub runs: usize,
    pub failed: usize,
    pub ise: Stat,
    pub settle_s: Stat,
    pub rms_late: Stat,
    pub max_abs_e_tail: Stat,
    pub tv_per_s: Stat,
    pub max_abs_tau: Stat,
    pub saturated_fraction: Stat,
}

/// Where the network came from.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WeightsRef {
    pub path: String,
    pub sha256: String,
    /// Whether `compare` trained them in this invocation.
    pub trained_here: bool,
    pub file: WeightsFile,
}

/// A claim of the paper, checked on this run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Claim {
    pub claim: String,
    pub holds: bool,
}

/// Everything `compare` found, with what is needed to reproduce it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CompareReport {
    pub armlab_version: String,
    pub urdf_sha256: String,
    pub scenario: Scenario,
    pub seeds: Vec<u64>,
    pub weights: WeightsRef,
    pub summary: Vec<ControllerSummary>,
    /// `(settle_nnsmc - settle_annsmc) / settle_nnsmc` of the mean settling times, per joint.
    pub annsmc_vs_nnsmc_settling_improvement: [Option<f64>; 2],
    /// `1 - ISE_annsmc / ISE_nnsmc` of the mean ISEs, per joint.
    pub annsmc_vs_nnsmc_ise_reduction: [f64; 2],
    pub claims: Vec<Claim>,
    /// E.g. weights trained on another arm.
    #[serde(default)]
    pub warnings: Vec<String>,
    /// True when some runs did not complete (interrupted, diverged): the summary covers the
    /// completed ones only.
    #[serde(default)]
    pub partial: bool,
    #[serde(serialize_with = "runs_json")]
    pub runs: Vec<RunReport>,
    /// Figure files written (PNG and SVG).
    #[serde(default)]
    pub figures: Vec<String>,
    pub training_wall_s: f64,
    pub wall_s: f64,
}

impl CompareReport {
    /// The summary of one controller.
    pub fn get(&self, c: ControllerKind) -> Option<&ControllerSummary> {
        self.summary.iter().find(|s| s.controller == c.as_str())
    }
}

/// Progress callbacks: `(phase, done, total)`.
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
    if !opts.out_dir.is_dir() {
        std::fs::create_dir_all(&opts.out_dir).map_err(|e| Error::io(&opts.out_dir, "creating output directory", e))?;
    }
    let arm = ArmDescription::from_file(&s.urdf)?;

    let t_train = Instant::now();
    let weights = match &s.weights {
        Some(path) => {
            let (file, _) = WeightsFile::load(path)?;
            WeightsRef {
                path: path.display().to_string(),
                sha256: file.hash(),
                trained_here: false,
                file,
            }
        }
        None => {
            let total = s.training.episodes;
            let file = train(s, &s.training, &mut |e, _| progress("training", e + 1, total))?;
            let path = opts.out_dir.join("weights.json");
            file.save(&path, true)?;
            WeightsRef {
                path: path.display().to_string(),
                sha256: file.hash(),
                trained_here: true,
                file,
            }
        }
    };
    let training_wall_s = t_train.elapsed().as_secs_f64();
    if weights.file.provenance.partial {
        return Err(Error::Interrupted { t: 0.0, step: 0 });
    }
    let warnings: Vec<String> = weights.file.mismatch_warning(&arm).map(|w| format!("{}: {w}", weights.path)).into_iter().collect();
    let net = weights.file.network(&weights.path)?;

    let jobs: Vec<(ControllerKind, u64)> =
        ControllerKind::ALL.iter().flat_map(|&c| opts.seeds.iter().map(move |&k| (c, k))).collect();
    for &(c, seed) in &jobs {
        if opts.logs {
            crate::log::check_output_path(&log_path(&opts.out_dir, c, seed), opts.force)?;
        }
    }
    let done = std::sync::atomic::AtomicUsize::new(0);
    let first_seed = opts.seeds[0];
    let runs: Vec<Result<(RunReport, Option<crate::plot::Trace>)>> = jobs
        .par_iter()
        .map(|&(c, seed)| {
            let sc = Scenario { controller: c, seed, ..s.clone() };
            let mut ctl = build_controller(&sc, Some(&net))?;
            let log = LogOptions {
                mcap: opts.logs.then(|| log_path(&opts.out_dir, c, seed)),
                force: opts.force,
                live: None,
                // Only the figures' seed needs its steps kept.
                record_tape: seed == first_seed && opts.figures,
            };
            let out = run_arm(&sc, &arm, ctl.as_mut(), &log)?;
            let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress("runs", n, jobs.len());
            let trace = (seed == first_seed).then(|| crate::plot::Trace::from_tape(c.as_str(), &out.tape));
            let mut report = out.report;
            if c.needs_weights() {
                report.weights_sha256 = Some(weights.sha256.clone());
            }
            Ok((report, trace))
        })
        .collect();
    let runs: Vec<(RunReport, Option<crate::plot::Trace>)> = runs.into_iter().collect::<Result<_>>()?;
    let (runs, traces): (Vec<RunReport>, Vec<Option<crate::plot::Trace>>) = runs.into_iter().unzip();
    let traces: Vec<crate::plot::Trace> = traces.into_iter().flatten().collect();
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
        .map(|c| summarise(c.as_str(), runs.iter().filter(|r| r.controller == c.as_str())))
        .collect();
    let find = |c: ControllerKind| summary.iter().find(|x| x.controller == c.as_str());
    let (nn, ann, smc) = match (find(ControllerKind::Nnsmc), find(ControllerKind::Annsmc), find(ControllerKind::Smc)) {
        (Some(a), Some(b), Some(c)) => (a, b, c),
        _ => return Err(Error::param("controllers", "?", "comparison lost a controller")),
    };
    let improvement = [0, 1].map(|j| metrics::improvement(ann.settle_s.mean[j], nn.settle_s.mean[j]));
    let ise_reduction = [0, 1].map(|j| 1.0 - ann.ise.mean[j] / nn.ise.mean[j]);
    let lt = |a: &ControllerSummary, b: &ControllerSummary, j: usize| a.ise.mean[j] < b.ise.mean[j];
    let claims = vec![
        Claim { claim: "ISE(ANNSMC) < ISE(NNSMC) on both joints".into(), holds: lt(ann, nn, 0) && lt(ann, nn, 1) },
        Claim { claim: "ISE(ANNSMC) < ISE(SMC) on both joints".into(), holds: lt(ann, smc, 0) && lt(ann, smc, 1) },
        Claim { claim: "ISE(NNSMC) < ISE(SMC) on both joints".into(), holds: lt(nn, smc, 0) && lt(nn, smc, 1) },
        Claim {
            claim: "ANNSMC settles faster than NNSMC on both joints (paper: 41.13% / 40.15%)".into(),
            holds: improvement.iter().all(|i| i.is_some_and(|v| v > 0.0)),
        },
    ];
    Ok(CompareReport {
        armlab_version: env!("CARGO_PKG_VERSION").into(),
        urdf_sha256: arm.hash(),
        scenario: s.clone(),
        seeds: opts.seeds.clone(),
        weights,
        summary,
        annsmc_vs_nnsmc_settling_improvement: improvement,
        annsmc_vs_nnsmc_ise_reduction: ise_reduction,
        claims,
        warnings,
        partial: runs.iter().any(|r| !r.ok()),
        runs,
        figures,
        training_wall_s,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

fn runs_json<S: serde::Serializer>(runs: &[RunReport], s: S) -> std::result::Result<S::Ok, S::Error> {
    use serde::ser::SerializeSeq;
    let mut seq = s.serialize_seq(Some(runs.len()))?;
    for r in runs {
        seq.serialize_element(&r.to_json())?;
    }
    seq.end()
}

/// The MCAP path of one run of the comparison.
pub fn log_path(dir: &Path, c: ControllerKind, seed: u64) -> PathBuf {
    dir.join(format!("{}-seed{seed}.mcap", c.as_str()))
}

fn summarise<'a>(name: &str, runs: impl Iterator<Item = &'a RunReport>) -> ControllerSummary {
    let runs: Vec<&RunReport> = runs.collect();
    let ok: Vec<&&RunReport> = runs.iter().filter(|r| r.failure.is_none()).collect();
    let stat = |f: fn(&RunReport) -> [f64; 2]| Stat::of(&ok.iter().map(|r| f(r)).collect::<Vec<_>>());
    ControllerSummary {
        controller: name.to_string(),
        runs: runs.len(),
        failed: runs.len() - ok.len(),
        ise: stat(|r| r.metrics.ise),
        settle_s: stat(|r| r.metrics.settle_s),
        rms_late: stat(|r| r.metrics.rms_late),
        max_abs_e_tail: stat(|r| r.metrics.max_abs_e_tail),
        tv_per_s: stat(|r| r.metrics.tv_per_s),
        max_abs_tau: stat(|r| r.metrics.max_abs_tau),
        saturated_fraction: stat(|r| r.metrics.saturated_fraction),
    }
}

fn pm(s: &Stat, j: usize) -> String {
    format!("{} ± {}", sig(s.mean[j]), sig(s.std[j]))
}

/// Four significant digits, scientific when small or large.
pub fn sig(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if !(1e-3..1e4).contains(&v.abs()) {
        format!("{v:.3e}")
    } else {
        let digits = (3 - v.abs().log10().floor() as i32).max(0) as usize;
        format!("{v:.digits$}")
    }
}

/// The report as Markdown: Table 1's shape next to the paper's, then the other measures.
pub fn markdown(r: &CompareReport, command: &str) -> String {
    let mut md = String::new();
    let s = &r.scenario;
    md += "# armlab comparison\n\n";
    md += &format!("Command: `{command}`  \narmlab {}; URDF `{}` (sha256 `{}`); plant {}; {} s at dt = {} s; disturbance uniform ±{} N m; seeds {:?}.  \n",
        r.armlab_version, s.urdf.display(), &r.urdf_sha256[..12], s.plant.as_str(), s.duration, s.dt, s.disturbance, r.seeds);
    md += &format!("Weights: `{}` (sha256 `{}`), {} on {} episodes, loss per episode {:?}.  \nWall time: {:.2} s ({:.2} s training).\n\n",
        r.weights.path, &r.weights.sha256[..12], if r.weights.trained_here { "trained here" } else { "loaded" },
        r.weights.file.provenance.training.episodes,
        r.weights.file.provenance.loss_per_episode.iter().map(|v| (v * 1000.0).round() / 1000.0).collect::<Vec<_>>(),
        r.wall_s, r.training_wall_s);
    for w in &r.warnings {
        md += &format!("**Warning:** {w}\n\n");
    }
    if r.partial {
        let bad: Vec<String> = r.runs.iter().filter(|x| !x.ok()).map(|x| format!("{} seed {} ({})", x.controller, x.seed, x.status)).collect();
        md += &format!("**PARTIAL RESULT:** {} run(s) did not complete: {}. The tables cover completed runs only.\n\n", bad.len(), bad.join(", "));
    }
    md += "## ISE (eq. 20), rad² s: mean ± standard deviation over seeds, next to the paper's Table 1\n\n";
    md += "| controller | ISE e1 | ISE e2 | paper e1 | paper e2 |\n|---|---|---|---|---|\n";
    for c in &r.summary {
        let paper = PAPER_TABLE1.iter().find(|(n, _)| *n == c.controller);
        let (p1, p2) = paper.map_or(("—".into(), "—".into()), |(_, v)| (sig(v[0]), sig(v[1])));
        md += &format!("| {} | {} | {} | {p1} | {p2} |\n", c.controller, pm(&c.ise, 0), pm(&c.ise, 1));
    }
    md += "\n## Other measures (mean ± sd over seeds)\n\n";
    md += "| controller | settling e1 (s) | settling e2 (s) | RMS e late (rad) | max abs e, last 5 s (rad) | chattering TV (N m/s) | max abs tau (N m) | failed runs |\n|---|---|---|---|---|---|---|---|\n";
    for c in &r.summary {
        md += &format!("| {} | {} | {} | {} / {} | {} / {} | {} / {} | {} / {} | {} of {} |\n", c.controller,
            pm(&c.settle_s, 0), pm(&c.settle_s, 1), sig(c.rms_late.mean[0]), sig(c.rms_late.mean[1]),
            sig(c.max_abs_e_tail.mean[0]), sig(c.max_abs_e_tail.mean[1]), sig(c.tv_per_s.mean[0]), sig(c.tv_per_s.mean[1]),
            sig(c.max_abs_tau.mean[0]), sig(c.max_abs_tau.mean[1]), c.failed, c.runs);
    }
    let pct = |v: Option<f64>| v.map_or("n/a (NNSMC settled at once)".into(), |v| format!("{:.2}%", 100.0 * v));
    md += &format!("\nSettling: first time after which |e| <= {} rad until the end (the run's length if never).  \n", s.settle_band);
    md += &format!("Convergence-speed improvement of ANNSMC over NNSMC (paper: 41.13% / 40.15%): joint 1 {}, joint 2 {}.  \n",
        pct(r.annsmc_vs_nnsmc_settling_improvement[0]), pct(r.annsmc_vs_nnsmc_settling_improvement[1]));
    md += &format!("ISE reduction of ANNSMC over NNSMC: joint 1 {:.2}%, joint 2 {:.2}%.\n\n",
        100.0 * r.annsmc_vs_nnsmc_ise_reduction[0], 100.0 * r.annsmc_vs_nnsmc_ise_reduction[1]);
    let pngs: Vec<&String> = r.figures.iter().filter(|f| f.ends_with(".png")).collect();
    if !pngs.is_empty() {
        md += &format!("## Figures (seed {})\n\n", r.seeds[0]);
        for f in pngs {
            let name = Path::new(f).file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            md += &format!("![{name}](figures/{name})\n");
        }
        md += "\n";
    }
    md += "## The paper's claims on this run\n\n";
    for c in &r.claims {
        md += &format!("- [{}] {}\n", if c.holds { "x" } else { " " }, c.claim);
    }
    md
}
