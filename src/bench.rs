//! Headline cost figures for a user's machine (`armlab bench`), with the targets of the
//! project: medians over repeats (shared machines are noisy), ratios from the same run.
//!
//! - the plant step alone (on the closed loop's own torques, replayed), and the closed-loop step
//!   (ANNSMC) without and with the MCAP log: target closed-loop-with-log / plant <= 1.15;
//! - a 20 s paper run end to end (ANNSMC, MCAP log): target <= 0.2 s (100x real time);
//! - a sweep's throughput with 1 and 2 workers: target ratio >= 1.7;
//! - the comparison as `cargo run --release` runs it (training, 30 runs, logs,
//!   figures): target <= 5 s, peak memory <= 200 MB.
//!
//! `cargo bench` (criterion, `benches/armlab.rs`) has the finer-grained benchmarks.

use crate::compare::{compare, CompareOptions};
use crate::controller::Network;
use crate::error::Result;
use crate::run::{LogOptions, Setup};
use crate::scenario::{ControllerKind, Scenario};
use crate::sweep::{run_sweep, Shard, SweepSpec};
use nalgebra::DVector;
use std::path::Path;
use std::time::Instant;

/// One measured figure: median and spread (min, max) over repeats, in `unit`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Figure {
    pub name: String,
    pub unit: &'static str,
    pub median: f64,
    pub min: f64,
    pub max: f64,
    pub repeats: usize,
}

fn figure(name: &str, unit: &'static str, mut samples: Vec<f64>) -> Figure {
    samples.sort_by(f64::total_cmp);
    Figure {
        name: name.to_string(),
        unit,
        median: samples[samples.len() / 2],
        min: samples[0],
        max: samples[samples.len() - 1],
        repeats: samples.len(),
    }
}

/// A target and whether this run met it.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Target {
    pub what: String,
    pub value: f64,
    pub limit: String,
    pub met: bool,
}

/// What `armlab bench` reports.
#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchReport {
    pub figures: Vec<Figure>,
    pub targets: Vec<Target>,
    /// The measures of the loop that was timed (ANNSMC with its random network, on the
    /// scenario as given): what says that the bench ran the scenario it was asked for.
    pub timed: crate::metrics::Metrics,
    /// The size of the logged loop's MCAP log (bytes; deterministic): what its log options
    /// (`--log-every`, the meshes) made it carry.
    pub log_bytes: u64,
}

fn time<T>(f: impl FnOnce() -> Result<T>) -> Result<(f64, T)> {
    let t = Instant::now();
    let v = f()?;
    Ok((t.elapsed().as_secs_f64(), v))
}

/// Peak resident memory of this process so far (MB), from /proc (Linux); `None` elsewhere.
pub fn peak_rss_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// The per-step figures of one arm under `s`: the plant step alone, the closed loop
/// (ANNSMC with a random network) without and with the MCAP log, and the whole run with the
/// log; `repeats` times each, interleaved, medians; per step of the steps each run took (a run
/// that stops early is not divided by the steps it did not take).
///
/// The plant step alone replays the torques the closed loop applied (command after saturation,
/// plus the disturbance), from the same initial state: the engine then moves through exactly
/// the states it moves through in the closed loop (it is deterministic), so the ratio of the two
/// is the cost of everything that is not the plant. (A made-up open-loop command would drive
/// the arm elsewhere, e.g. onto its limits, where the engine's step costs something else.)
pub fn arm_figures(s: &Scenario, setup: &Setup, repeats: usize, scratch: &Path) -> Result<([Figure; 4], crate::metrics::Metrics, u64)> {
    let ann = setup.with_controller(ControllerKind::Annsmc);
    let n = setup.dof();
    let net = Network::random(n, 1, 0.5, 0.5, s.training.hidden_for(n))?;
    let log_path = scratch.join("armlab-bench.mcap");
    let (mut plant_us, mut loop_us, mut logged_us, mut run_s) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    // The closed loop's own torques, once (a run that keeps its tape).
    // Through the executor, as every run (building the controller is part of each timed run).
    let run = |log: &LogOptions| crate::execute::execute(&ann, crate::execute::Driver::Network(&net), log);
    let taped = run(&LogOptions::default())?;
    let torques: Vec<DVector<f64>> = taped.tape.records().map(|r| &r.tau + &r.disturbance).collect();
    for _ in 0..repeats.max(1) {
        let mut plant = setup.plant()?;
        plant.set_state(&setup.initial);
        let (t, _) = time(|| {
            for tau in &torques {
                plant.step(tau);
            }
            Ok(())
        })?;
        plant_us.push(t * 1e6 / torques.len().max(1) as f64);

        // As `armlab run` runs: the measures step by step, no tape kept.
        let (t, out) = time(|| run(&LogOptions { record_tape: false, ..Default::default() }))?;
        loop_us.push(t * 1e6 / out.report.steps.max(1) as f64);

        let log = LogOptions { mcap: Some(log_path.clone()), force: true, record_tape: false, live: None };
        let (t, out) = time(|| run(&log))?;
        logged_us.push(t * 1e6 / out.report.steps.max(1) as f64);
        run_s.push(t);
    }
    let log_bytes = std::fs::metadata(&log_path).map_or(0, |m| m.len());
    std::fs::remove_file(&log_path).ok();
    Ok((
        [
            figure(&format!("plant step ({}, the loop's torques replayed)", s.plant.as_str()), "us", plant_us),
            figure("closed-loop step, annsmc, no log", "us", loop_us),
            figure("closed-loop step, annsmc, MCAP log", "us", logged_us),
            figure(&format!("{} s run end to end (annsmc, MCAP log)", s.duration), "s", run_s),
        ],
        taped.report.metrics,
        log_bytes,
    ))
}

/// Measures everything on scenario `s` (its URDF), `repeats` times each; files go to `scratch`.
/// The sweep and comparison figures are the paper's job and are measured on the paper's family
/// only.
pub fn headline(s: &Scenario, repeats: usize, scratch: &Path) -> Result<BenchReport> {
    let arm = crate::run::load_arm(s)?;
    let paper_family = arm.is_paper_family();
    let ([plant, bare, logged, run20], timed, log_bytes) = arm_figures(s, &Setup::new(s, arm)?, repeats, scratch)?;
    let ratio = logged.median / plant.median;
    let mut targets = vec![
        Target { what: "closed loop with log / plant step".into(), value: ratio, limit: "<= 1.15".into(), met: ratio <= 1.15 },
        // 100x real time (0.2 s for the 20 s scenario).
        Target { what: format!("{} s run wall time (s)", s.duration), value: run20.median, limit: format!("<= {}", s.duration / 100.0), met: run20.median <= s.duration / 100.0 },
    ];
    let mut figures = vec![plant, bare, logged, run20];
    if !paper_family {
        return Ok(BenchReport { figures, targets, timed, log_bytes });
    }

    // Sweep throughput: 8 runs of 5 s (SMC and ANNSMC), weights cached beforehand.
    let mut throughput = Vec::new();
    for jobs in [1usize, 2] {
        let spec = SweepSpec {
            base: Scenario { duration: 5.0, ..s.clone() },
            arms: vec![crate::sweep::ArmEntry::plain(&s.urdf)],
            controllers: vec![ControllerKind::Smc, ControllerKind::Annsmc],
            seeds: (1..=4).collect(),
            shard: Shard::ALL,
            jobs,
            out_dir: scratch.join("armlab-bench-sweep"),
            logs: false,
            force: true,
        };
        run_sweep(&spec, &|_| {})?;
        let mut rates = Vec::new();
        for _ in 0..repeats.clamp(1, 5) {
            let (t, rows) = time(|| run_sweep(&spec, &|_| {}))?;
            rates.push(rows.len() as f64 / t);
        }
        throughput.push(figure(&format!("sweep throughput, {jobs} worker(s)"), "runs/s", rates));
    }
    std::fs::remove_dir_all(scratch.join("armlab-bench-sweep")).ok();

    // The main job, as `cargo run --release` runs it.
    let out_dir = scratch.join("armlab-bench-compare");
    let opts = CompareOptions { force: true, ..CompareOptions::new(vec![1, 2, 3], out_dir.clone()) };
    let paper = Scenario { weights: None, ..s.clone() };
    let (compare_s, _) = time(|| compare(&paper, &opts, &|_, _, _| {}))?;
    std::fs::remove_dir_all(&out_dir).ok();
    let rss = peak_rss_mb().unwrap_or(f64::NAN);

    let speedup = throughput[1].median / throughput[0].median;
    targets.extend([
        Target { what: "sweep throughput, 2 workers / 1 worker".into(), value: speedup, limit: ">= 1.7".into(), met: speedup >= 1.7 },
        Target { what: "paper comparison wall time (s)".into(), value: compare_s, limit: "<= 5".into(), met: compare_s <= 5.0 },
        Target { what: "peak memory of this process (MB)".into(), value: rss, limit: "<= 200".into(), met: rss <= 200.0 },
    ]);
    figures.extend(throughput);
    figures.push(figure(&format!("comparison (train, {} runs, logs, figures)", ControllerKind::ALL.len() * 3), "s", vec![compare_s]));
    Ok(BenchReport { figures, targets, timed, log_bytes })
}
