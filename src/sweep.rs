//! Monte Carlo studies: the product plants x controllers x seeds, run in parallel, one CSV row
//! per run, and a summary (mean, standard deviation, 95% interval per metric per plant x
//! controller).
//!
//! Work is a fixed, ordered list ([`Study::items`]: plants by URDF hash, so neither argument
//! order nor locale changes it); `--shard K/N` takes every item whose index is K-1 modulo N,
//! so N machines (a Slurm job array, a Kubernetes Indexed Job) split a study without talking to
//! each other, and `merge` of their files is exactly the unsharded result. Every results file
//! records the study's fingerprint and its shard: a rerun shard replaces (or, when complete,
//! keeps) its own file and refuses another study's, and merge refuses missing shards and
//! shards of other studies. Rows are written in work order and hold no wall-clock value, so
//! they do not depend on the thread count. The network is trained once per plant and training
//! config and cached by their hash (under a lock, so concurrent shards train it once), so every
//! shard uses the same weights.

// The submodules import their siblings, never this module (it re-exports them): no module
// imports one that imports it.
mod arms;
mod cache;
mod file;
mod merge;
mod shard;
mod study;
mod summary;

pub use arms::{ArmEntry, ArmOptions};
pub use cache::{cached_weights, training_key, weights, Source};
pub use file::{csv_header, csv_name, read_csv, study_path, write_csv, FileHeader, ResultsFile, Row, CSV_HEADER, METRICS, STUDY_KIND};
pub use merge::{merge, shard_files, Merged};
pub use shard::Shard;
pub use study::{Item, Plant, Study};
pub use summary::{summarise, Cell, MetricSummary, Summary};

use crate::error::{Error, Result};
use crate::arm::Arm;
use crate::run::{LogOptions, Setup};
use crate::train::WeightsFile;
use crate::scenario::{ControllerKind, Scenario};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A study.
#[derive(Debug, Clone)]
pub struct SweepSpec {
    /// The base scenario (its `urdf`, `controller` and `seed` are replaced per run).
    pub base: Scenario,
    /// The plants, in any order: `--urdf` files ([`ArmEntry::plain`]) or a study file's arms.
    pub arms: Vec<ArmEntry>,
    pub controllers: Vec<ControllerKind>,
    /// Evaluation seeds.
    pub seeds: Vec<u64>,
    pub shard: Shard,
    /// Worker threads (0 = all cores).
    pub jobs: usize,
    pub out_dir: PathBuf,
    /// Write one MCAP per run.
    pub logs: bool,
    pub force: bool,
}

impl SweepSpec {
    /// The study (its fingerprint and work list) and its plants, read and validated.
    pub fn study(&self) -> Result<(Study, Vec<Arm>)> {
        self.base.validate()?;
        let (study, arms) = Study::new(&self.base, &self.arms, &self.controllers, &self.seeds)?;
        if self.logs {
            // Logs are named by each plant's folder name: two plants must not share one.
            let names: Vec<(String, String)> = study.plants.iter().map(|p| (p.entry().folder_name(), p.urdf.clone())).collect();
            if let Some((i, (n, u))) = names.iter().enumerate().find(|(i, (n, _))| names[..*i].iter().any(|(m, _)| m == n)) {
                let other = &names[..i].iter().find(|(m, _)| m == n).map_or(String::new(), |(_, u)| u.clone());
                return Err(Error::param("logs", n, format!("{other} and {u} would write logs of the same name: list them in a study file (--arms) with a distinct `name` each")));
            }
        }
        Ok((study, arms))
    }
}

/// What a sweep reports while it works (the `progress` of [`run_shard`] and [`run_sweep`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Event<'a> {
    /// The network of plant `arm` (its label) is being trained: `episode` of `episodes` done,
    /// with that episode's `loss`. Plants train in parallel; cached networks send none.
    Training { arm: &'a str, episode: usize, episodes: usize, loss: f64 },
    /// `done` of this shard's `total` runs completed.
    Ran { done: usize, total: usize },
}

/// Rows of a shard, and how its networks were obtained.
struct Rows {
    rows: Vec<Row>,
    trained: usize,
    cached: usize,
}

/// One run of a sweep; a neural controller's network is a weights file and its name.
fn sweep_run(s: &Scenario, arm: &Arm, weights: Option<&(WeightsFile, String)>, log: &LogOptions) -> Result<crate::run::RunReport> {
    let setup = Setup::new(s, arm.clone())?;
    let driver = match weights {
        Some((w, name)) => crate::execute::Driver::Weights(w, name),
        None => crate::execute::Driver::BuiltIn,
    };
    Ok(crate::execute::execute(&setup, driver, log)?.report)
}

fn sweep_rows(spec: &SweepSpec, study: &Study, arms: &[Arm], log_force: bool, progress: &(dyn Fn(Event) + Sync)) -> Result<Rows> {
    let mine: Vec<Item> = study.items().into_iter().filter(|i| spec.shard.owns(i.index)).collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(spec.jobs)
        .build()
        .map_err(|e| Error::param("jobs", spec.jobs, e.to_string()))?;
    let cache = spec.out_dir.join("cache");
    // Each plant's scenario: the base with its arm and the study file's options for it.
    let scenarios: Vec<Scenario> = study.plants.iter().map(|p| p.scenario(&spec.base)).collect();
    pool.install(|| {
        // Train (or find) once per plant that this shard needs a network for, plants in parallel.
        let mut need: Vec<usize> = (0..arms.len()).filter(|&k| mine.iter().any(|i| i.plant == k && i.controller.needs_weights())).collect();
        // Shards that start together begin with different plants, so they train in parallel
        // instead of queueing on the same lock.
        if !need.is_empty() {
            let first = (spec.shard.k - 1) % need.len();
            need.rotate_left(first);
        }
        let nets: Vec<(usize, WeightsFile, Source)> = need
            .par_iter()
            .map(|&k| {
                let (arm, episodes) = (study.plants[k].label(), scenarios[k].training.episodes);
                let (net, src) = weights(&scenarios[k].urdf, &arms[k], &scenarios[k], &cache, &spec.seeds, &mut |e, loss| {
                    progress(Event::Training { arm: &arm, episode: e + 1, episodes, loss });
                })?;
                Ok((k, net, src))
            })
            .collect::<Result<_>>()?;
        let trained = nets.iter().filter(|n| n.2 == Source::Trained).count();
        let cached = nets.len() - trained;
        // Each network with the name of its cache file (what a refusal of it names).
        let nets: BTreeMap<usize, (WeightsFile, String)> = nets
            .into_iter()
            .map(|(k, n, _)| Ok((k, (n, cache::weights_path(&cache, &arms[k], &scenarios[k])?.display().to_string()))))
            .collect::<Result<_>>()?;
        let done = std::sync::atomic::AtomicUsize::new(0);
        let rows = mine
            .par_iter()
            .map(|item| {
                let s = Scenario { controller: item.controller, seed: item.seed, ..scenarios[item.plant].clone() };
                let plant = &study.plants[item.plant];
                let name = plant.entry().folder_name();
                let log = LogOptions {
                    mcap: spec.logs.then(|| spec.out_dir.join(format!("{name}-{}-seed{}.mcap", item.controller.as_str(), item.seed))),
                    force: log_force,
                    live: None,
                    record_tape: false,
                };
                let weights = if item.controller.needs_weights() { nets.get(&item.plant) } else { None };
                let report = sweep_run(&s, &arms[item.plant], weights, &log)?;
                // Progress counts completed runs only (an interrupted one is not done).
                if report.status != "interrupted" {
                    progress(Event::Ran { done: done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1, total: mine.len() });
                }
                Ok(Row::from_report(item.index, &plant.label(), &report))
            })
            .collect::<Result<Vec<Row>>>()?;
        Ok(Rows { rows, trained, cached })
    })
}

/// Runs this shard of the study, writing nothing but the weights cache (and the MCAP logs when
/// asked); `progress` after each training episode and each run. Returns its rows in index
/// order.
pub fn run_sweep(spec: &SweepSpec, progress: &(dyn Fn(Event) + Sync)) -> Result<Vec<Row>> {
    let (study, arms) = spec.study()?;
    if !spec.out_dir.is_dir() {
        std::fs::create_dir_all(&spec.out_dir).map_err(|e| Error::io(&spec.out_dir, "creating output directory", e))?;
    }
    Ok(sweep_rows(spec, &study, &arms, spec.force, progress)?.rows)
}

/// What [`run_shard`] did with the shard's file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// No file was there: ran and wrote it.
    Ran,
    /// The file held this shard of this study, incomplete (or `force` was given): ran and
    /// replaced it.
    Replaced,
    /// The file held this shard of this study, complete: kept as it is, nothing ran.
    Skipped,
}

/// One shard run by [`run_shard`].
#[derive(Debug, Clone)]
pub struct ShardRun {
    pub study: Study,
    /// The shard's results file.
    pub csv: PathBuf,
    pub rows: Vec<Row>,
    pub action: Action,
    /// Networks trained by this shard, and found in the cache.
    pub trained: usize,
    pub cached: usize,
    /// For the whole study: the summary written (`summary.json`, `summary.md`) as Markdown.
    pub summary_md: Option<String>,
}

/// The title of a sweep's summary.
pub const SUMMARY_TITLE: &str = "armlab sweep summary";

/// The file at `path`, if it holds results of `study` (as `shard`, `None` for the whole study);
/// `Ok(None)` if there is none; an error naming it if it holds anything else.
pub fn own_file(path: &Path, study: &Study, shard: Option<Shard>) -> Result<Option<ResultsFile>> {
    if !path.exists() {
        return Ok(None);
    }
    let refuse = |why: String| Err(Error::param("out", path.display(), format!("{why}; pass --force to overwrite it, or choose another --out")));
    let file = match read_csv(path) {
        Ok(f) => f,
        Err(e) => return refuse(format!("exists and is not a results file of armlab ({e})")),
    };
    match &file.header {
        None => refuse(format!("exists and has no study file ({}) beside it", study_path(path).display())),
        Some(h) if h.study != *study => refuse(format!("holds another study (study {}; this one is {}; they differ in: {})", h.study.id(), study.id(), study.differences(&h.study).join(", "))),
        Some(h) if h.shard != shard => {
            let part = |s: Option<Shard>| s.map_or("the whole study".to_string(), |s| format!("shard {}/{}", s.k, s.n));
            refuse(format!("holds {} of this study, not {}", part(h.shard), part(shard)))
        }
        Some(_) => Ok(Some(file)),
    }
}

/// Whether `rows` are every run of `shard` of `study`, each completed (not interrupted).
fn shard_complete(rows: &[Row], study: &Study, shard: Shard) -> bool {
    let items: Vec<Item> = study.items().into_iter().filter(|i| shard.owns(i.index)).collect();
    rows.len() == items.len()
        && rows.iter().zip(&items).all(|(r, i)| {
            r.index == i.index && r.urdf_sha256 == i.urdf_sha256 && r.controller == i.controller.as_str() && r.seed == i.seed && r.status != "interrupted"
        })
}

/// Runs this shard of the study into `out_dir`: its results file (`runs.csv` for the whole
/// study, with `summary.json` and `summary.md`; `runs-shard-K-of-N.csv` for a shard) and the
/// weights cache. Idempotent: a file of this shard of this study is kept when complete and
/// replaced when not; another study's file is refused unless `force` (which also reruns a
/// complete shard). Every check happens before any run.
pub fn run_shard(spec: &SweepSpec, progress: &(dyn Fn(Event) + Sync)) -> Result<ShardRun> {
    let (study, arms) = spec.study()?;
    let whole = spec.shard.n == 1;
    let shard = spec.shard;
    let header_shard = (!whole).then_some(shard);
    std::fs::create_dir_all(&spec.out_dir).map_err(|e| Error::io(&spec.out_dir, "creating output directory", e))?;
    let csv = spec.out_dir.join(csv_name(shard));
    let existing = if spec.force { None } else { own_file(&csv, &study, header_shard)? };
    let ours = existing.is_some();
    let existed = csv.exists();
    // The summary of a whole study belongs to its runs.csv: replaced with it, else refused
    // unless it is this study's.
    let summary_force = spec.force || ours || Summary::study_of(&spec.out_dir.join("summary.json")).as_ref() == Some(&study);
    if whole {
        for name in ["summary.json", "summary.md"] {
            crate::log::check_output_path(&spec.out_dir.join(name), summary_force)?;
        }
    }
    let (rows, action, trained, cached) = match existing {
        Some(f) if shard_complete(&f.rows, &study, shard) => (f.rows, Action::Skipped, 0, 0),
        _ => {
            if spec.force {
                // Forced, the shard's files are replaced: the old ones go now, so that an
                // interrupted sweep never leaves them beside the new logs, looking current.
                let mut old = vec![csv.clone(), study_path(&csv)];
                if whole {
                    old.extend(["summary.json", "summary.md"].map(|n| spec.out_dir.join(n)));
                }
                for p in old.iter().filter(|p| p.is_file()) {
                    std::fs::remove_file(p).map_err(|e| Error::io(p, "removing the old results", e))?;
                }
            }
            let r = sweep_rows(spec, &study, &arms, spec.force || ours, progress)?;
            if crate::interrupt::requested() && !r.rows.is_empty() && r.rows.iter().all(|r| r.status == "interrupted") {
                // Nothing to keep: an earlier file of this shard stays as it was.
                let logs = crate::compare::logs_note(spec.logs, &spec.out_dir);
                return Err(Error::InterruptedEarly { what: format!("any of the shard's {} runs completed{logs}", r.rows.len()) });
            }
            let header = FileHeader { study: study.clone(), shard: header_shard, missing_shards: Vec::new() };
            write_csv(&csv, &header, &r.rows, true)?;
            (r.rows, if existed { Action::Replaced } else { Action::Ran }, r.trained, r.cached)
        }
    };
    let summary_md = if whole { Some(Summary::new(&study, &rows, &[]).write(&spec.out_dir, SUMMARY_TITLE, true)?) } else { None };
    Ok(ShardRun { study, csv, rows, action, trained, cached, summary_md })
}
