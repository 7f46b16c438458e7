//! Monte Carlo studies: the product plants x controllers x seeds, run in parallel, one CSV row
//! per run, and a summary (mean, standard deviation, 95% interval per metric per plant x
//! controller).
//!
//! Work is a fixed, ordered list; `--shard K/N` takes every item whose index is K-1 modulo N,
//! so N machines (a Slurm job array, a Kubernetes Indexed Job) split a study without talking to
//! each other, and [`merge`] of their CSVs is exactly the unsharded result. Rows are written in
//! work order and hold no wall-clock value, so they do not depend on the thread count. The
//! network is trained once per plant and training config and cached by their hash, so every
//! shard trains (or finds) the same weights.

use crate::controller::Network;
use crate::error::{Error, Result};
use crate::run::{build_controller, run_arm, LogOptions, RunReport};
use crate::scenario::{ControllerKind, Scenario};
use crate::train::{train, WeightsFile};
use crate::urdf::{hex, ArmDescription};
use rayon::prelude::*;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// `K/N`: this is shard K of N (1-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub k: usize,
    pub n: usize,
}

impl Shard {
    /// The whole study.
    pub const ALL: Shard = Shard { k: 1, n: 1 };

    /// Parses `K/N` with 1 <= K <= N.
    pub fn parse(text: &str) -> Result<Self> {
        let bad = |why: &str| Error::param("shard", text, why.to_string());
        let (k, n) = text.split_once('/').ok_or_else(|| bad("expected K/N, e.g. 2/8"))?;
        let k: usize = k.trim().parse().map_err(|_| bad("K is not a whole number"))?;
        let n: usize = n.trim().parse().map_err(|_| bad("N is not a whole number"))?;
        if n == 0 || k == 0 || k > n {
            return Err(bad("need 1 <= K <= N"));
        }
        Ok(Shard { k, n })
    }

    /// Whether work item `i` belongs to this shard.
    pub fn owns(&self, i: usize) -> bool {
        i % self.n == self.k - 1
    }
}

/// A study.
#[derive(Debug, Clone)]
pub struct SweepSpec {
    /// The base scenario (its `urdf`, `controller` and `seed` are replaced per run).
    pub base: Scenario,
    pub urdfs: Vec<PathBuf>,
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

/// One work item.
#[derive(Debug, Clone, PartialEq)]
pub struct Item {
    pub index: usize,
    pub urdf: PathBuf,
    pub controller: ControllerKind,
    pub seed: u64,
}

impl SweepSpec {
    /// Every item of the study in its fixed order (plant-major, then controller, then seed).
    pub fn items(&self) -> Vec<Item> {
        let mut out = Vec::new();
        for u in &self.urdfs {
            for &c in &self.controllers {
                for &seed in &self.seeds {
                    out.push(Item {
                        index: out.len(),
                        urdf: u.clone(),
                        controller: c,
                        seed,
                    });
                }
            }
        }
        out
    }
}

/// The CSV columns, in order.
pub const CSV_HEADER: &str = "index,urdf,urdf_sha256,controller,seed,status,steps,ise_1,ise_2,settle_s_1,settle_s_2,rms_late_1,rms_late_2,max_abs_e_tail_1,max_abs_e_tail_2,tv_per_s_1,tv_per_s_2,max_abs_tau_1,max_abs_tau_2,saturated_fraction_1,saturated_fraction_2,failure";

/// The metric columns summarised.
pub const METRICS: [&str; 7] = ["ise", "settle_s", "rms_late", "max_abs_e_tail", "tv_per_s", "max_abs_tau", "saturated_fraction"];

/// One CSV row: the run's identity and every measure (no wall-clock value: rows reproduce).
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub index: usize,
    pub urdf: String,
    pub urdf_sha256: String,
    pub controller: String,
    pub seed: u64,
    pub status: String,
    pub steps: usize,
    /// Per metric of [`METRICS`], joint 1 and 2.
    pub values: [[f64; 2]; 7],
    pub failure: String,
}

impl Row {
    fn from_report(index: usize, r: &RunReport) -> Self {
        let m = &r.metrics;
        Row {
            index,
            urdf: r.urdf.clone(),
            urdf_sha256: r.urdf_sha256.clone(),
            controller: r.controller.clone(),
            seed: r.seed,
            status: r.status.clone(),
            steps: r.steps,
            values: [m.ise, m.settle_s, m.rms_late, m.max_abs_e_tail, m.tv_per_s, m.max_abs_tau, m.saturated_fraction],
            failure: r.failure.clone().unwrap_or_default(),
        }
    }

    /// The CSV line (no newline). Floats print shortest-round-trip, so they read back exactly.
    pub fn to_csv(&self) -> String {
        let mut f = vec![
            self.index.to_string(),
            csv_field(&self.urdf),
            self.urdf_sha256.clone(),
            self.controller.clone(),
            self.seed.to_string(),
            self.status.clone(),
            self.steps.to_string(),
        ];
        for v in &self.values {
            f.push(v[0].to_string());
            f.push(v[1].to_string());
        }
        f.push(csv_field(&self.failure));
        f.join(",")
    }

    /// Parses [`Row::to_csv`]'s output; `at` names the line in errors.
    pub fn from_csv(line: &str, at: &str) -> Result<Self> {
        let bad = |why: String| Error::param("csv", at, why);
        let f = split_csv(line);
        if f.len() != 22 {
            return Err(bad(format!("{} columns, expected 22", f.len())));
        }
        let num = |i: usize| -> Result<f64> { f[i].parse::<f64>().map_err(|_| bad(format!("column {} is not a number: {}", i + 1, f[i]))) };
        let mut values = [[0.0; 2]; 7];
        for (k, v) in values.iter_mut().enumerate() {
            *v = [num(7 + 2 * k)?, num(8 + 2 * k)?];
        }
        Ok(Row {
            index: f[0].parse().map_err(|_| bad("index".into()))?,
            urdf: f[1].clone(),
            urdf_sha256: f[2].clone(),
            controller: f[3].clone(),
            seed: f[4].parse().map_err(|_| bad("seed".into()))?,
            status: f[5].clone(),
            steps: f[6].parse().map_err(|_| bad("steps".into()))?,
            values,
            failure: f[21].clone(),
        })
    }
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\"").replace('\n', " "))
    } else {
        s.to_string()
    }
}

fn split_csv(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// Mean, sample standard deviation and 95% interval of a metric over runs, per joint.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MetricSummary {
    pub mean: [f64; 2],
    pub std: [f64; 2],
    /// Student-t 95% interval of the mean: [lower, upper] per joint.
    pub ci95: [[f64; 2]; 2],
}

/// One plant x controller cell of the summary.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Cell {
    pub urdf: String,
    pub urdf_sha256: String,
    pub controller: String,
    pub runs: usize,
    pub failed: usize,
    pub metrics: BTreeMap<String, MetricSummary>,
}

/// Two-sided 97.5% quantile of Student's t with `df` degrees of freedom.
pub fn t975(df: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110,
        2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042,
    ];
    match df {
        0 => f64::NAN,
        d if d <= 30 => T[d - 1],
        d if d <= 60 => 2.0 + 1.2 / d as f64,
        _ => 1.96,
    }
}

/// The summary of rows, per plant x controller in first-seen order; failed runs are counted,
/// not averaged.
pub fn summarise(rows: &[Row]) -> Vec<Cell> {
    let mut keys: Vec<(String, String)> = Vec::new();
    for r in rows {
        let k = (r.urdf_sha256.clone(), r.controller.clone());
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    keys.into_iter()
        .map(|(hash, controller)| {
            let all: Vec<&Row> = rows.iter().filter(|r| r.urdf_sha256 == hash && r.controller == controller).collect();
            let ok: Vec<&&Row> = all.iter().filter(|r| r.status == "ok").collect();
            let n = ok.len();
            let metrics = METRICS
                .iter()
                .enumerate()
                .map(|(k, name)| {
                    let mut s = MetricSummary { mean: [f64::NAN; 2], std: [f64::NAN; 2], ci95: [[f64::NAN; 2]; 2] };
                    for j in 0..2 {
                        let v: Vec<f64> = ok.iter().map(|r| r.values[k][j]).collect();
                        if n == 0 {
                            continue;
                        }
                        let mean = v.iter().sum::<f64>() / n as f64;
                        let sd = if n > 1 { (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt() } else { 0.0 };
                        let half = if n > 1 { t975(n - 1) * sd / (n as f64).sqrt() } else { 0.0 };
                        s.mean[j] = mean;
                        s.std[j] = sd;
                        s.ci95[j] = [mean - half, mean + half];
                    }
                    (name.to_string(), s)
                })
                .collect();
            Cell {
                urdf: all[0].urdf.clone(),
                urdf_sha256: hash,
                controller,
                runs: all.len(),
                failed: all.len() - n,
                metrics,
            }
        })
        .collect()
}

/// Writes `rows` as CSV (header + rows in index order).
pub fn write_csv(path: &Path, rows: &[Row], force: bool) -> Result<()> {
    crate::log::check_output_path(path, force)?;
    let mut text = String::from(CSV_HEADER);
    text.push('\n');
    for r in rows {
        text += &r.to_csv();
        text.push('\n');
    }
    std::fs::write(path, text).map_err(|e| Error::io(path, "writing results", e))
}

/// Reads a CSV written by [`write_csv`].
pub fn read_csv(path: &Path) -> Result<Vec<Row>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "reading results", e))?;
    let mut lines = text.lines();
    if lines.next() != Some(CSV_HEADER) {
        return Err(Error::param("csv", path.display(), "not an armlab sweep CSV (header differs)"));
    }
    lines
        .enumerate()
        .filter(|(_, l)| !l.is_empty())
        .map(|(i, l)| Row::from_csv(l, &format!("{}:{}", path.display(), i + 2)))
        .collect()
}

/// Rows from several CSVs (or directories holding `runs*.csv`) combined into the unsharded
/// result: sorted by index, duplicates (the same run in two shards) must agree.
pub fn merge(inputs: &[PathBuf]) -> Result<Vec<Row>> {
    let mut files = Vec::new();
    for p in inputs {
        if p.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(|e| Error::io(p, "listing", e))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with("runs") && n.ends_with(".csv")))
                .collect();
            found.sort();
            if found.is_empty() {
                return Err(Error::param("merge", p.display(), "directory holds no runs*.csv"));
            }
            files.extend(found);
        } else {
            files.push(p.clone());
        }
    }
    let mut by_index: BTreeMap<usize, Row> = BTreeMap::new();
    for f in &files {
        for r in read_csv(f)? {
            if by_index.get(&r.index).is_some_and(|prev| *prev != r) {
                return Err(Error::param("merge", f.display(), format!("run {} differs from the same run in another file", r.index)));
            }
            by_index.insert(r.index, r);
        }
    }
    Ok(by_index.into_values().collect())
}

/// The summary as Markdown.
pub fn summary_markdown(cells: &[Cell], title: &str) -> String {
    let mut md = format!("# {title}\n\nMean ± standard deviation [95% interval of the mean], joint 1 / joint 2; failed runs are counted, not averaged.\n\n");
    let failed: usize = cells.iter().map(|c| c.failed).sum();
    if failed > 0 {
        md += &format!("**PARTIAL:** {failed} run(s) did not complete (see the status column of the CSV).\n\n");
    }
    md += "| plant | controller | runs | failed | ISE (rad² s) | settling (s) | RMS e late (rad) | max abs tau (N m) |\n|---|---|---|---|---|---|---|---|\n";
    let fmt = |s: &MetricSummary, j: usize| {
        format!("{} ± {} [{}, {}]", crate::compare::sig(s.mean[j]), crate::compare::sig(s.std[j]), crate::compare::sig(s.ci95[j][0]), crate::compare::sig(s.ci95[j][1]))
    };
    for c in cells {
        let m = |k: &str| c.metrics.get(k).map(|s| format!("{} / {}", fmt(s, 0), fmt(s, 1))).unwrap_or_default();
        md += &format!("| {} | {} | {} | {} | {} | {} | {} | {} |\n", c.urdf, c.controller, c.runs, c.failed, m("ise"), m("settle_s"), m("rms_late"), m("max_abs_tau"));
    }
    md
}

/// Hash of what determines trained weights: the URDF text and the training-relevant scenario.
pub fn training_key(arm: &ArmDescription, s: &Scenario) -> String {
    let key = serde_json::json!({
        "urdf": arm.hash(),
        "training": s.training,
        "dt": s.dt, "duration": s.duration, "disturbance": s.disturbance, "plant": s.plant.as_str(),
        "gains": s.gains, "nominal": s.nominal, "noise": s.measurement_noise, "reference": s.reference,
        "initial": s.initial, "solver_iterations": s.solver_iterations,
    });
    hex(&Sha256::digest(key.to_string().as_bytes()))[..16].to_string()
}

/// Trained weights for `arm` under `s`, from `cache_dir` when present, else trained and stored;
/// refused when their recorded episode seeds meet the evaluation `seeds`.
pub fn cached_weights(arm_path: &Path, s: &Scenario, cache_dir: &Path, seeds: &[u64]) -> Result<Network> {
    let arm = ArmDescription::from_file(arm_path)?;
    let path = cache_dir.join(format!("weights-{}.json", training_key(&arm, s)));
    if path.is_file() {
        let (file, net) = WeightsFile::load(&path)?;
        file.check_disjoint(seeds, &path.display().to_string())?;
        return Ok(net);
    }
    let sc = Scenario { urdf: arm_path.to_path_buf(), ..s.clone() };
    let w = train(&sc, &s.training, &mut |_, _| {})?;
    w.check_disjoint(seeds, &path.display().to_string())?;
    std::fs::create_dir_all(cache_dir).map_err(|e| Error::io(cache_dir, "creating cache", e))?;
    // Write-then-rename so a concurrent shard on a shared disk never reads half a file.
    let tmp = path.with_extension(format!("tmp{}", std::process::id()));
    w.save(&tmp, true)?;
    std::fs::rename(&tmp, &path).map_err(|e| Error::io(&path, "storing weights", e))?;
    w.network(&path.display().to_string())
}

/// Runs this shard of the study; `progress(done, total)` after each run. Returns its rows in
/// index order.
pub fn run_sweep(spec: &SweepSpec, progress: &(dyn Fn(usize, usize) + Sync)) -> Result<Vec<Row>> {
    spec.base.validate()?;
    if spec.urdfs.is_empty() || spec.controllers.is_empty() || spec.seeds.is_empty() {
        return Err(Error::param("sweep", "empty", "need at least one URDF, one controller and one seed"));
    }
    if !spec.out_dir.is_dir() {
        std::fs::create_dir_all(&spec.out_dir).map_err(|e| Error::io(&spec.out_dir, "creating output directory", e))?;
    }
    let mine: Vec<Item> = spec.items().into_iter().filter(|i| spec.shard.owns(i.index)).collect();
    let arms: BTreeMap<PathBuf, ArmDescription> =
        spec.urdfs.iter().map(|u| Ok((u.clone(), ArmDescription::from_file(u)?))).collect::<Result<_>>()?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(spec.jobs)
        .build()
        .map_err(|e| Error::param("jobs", spec.jobs, e.to_string()))?;
    let cache = spec.out_dir.join("cache");
    pool.install(|| {
        // Train once per plant that this shard needs a network for (plants in parallel).
        let need: Vec<&PathBuf> = spec
            .urdfs
            .iter()
            .filter(|u| mine.iter().any(|i| &i.urdf == *u && i.controller.needs_weights()))
            .collect();
        let nets: BTreeMap<PathBuf, Network> = need
            .par_iter()
            .map(|u| Ok(((*u).clone(), cached_weights(u, &spec.base, &cache, &spec.seeds)?)))
            .collect::<Result<_>>()?;
        let done = std::sync::atomic::AtomicUsize::new(0);
        mine.par_iter()
            .map(|item| {
                let s = Scenario { urdf: item.urdf.clone(), controller: item.controller, seed: item.seed, ..spec.base.clone() };
                let mut c = build_controller(&s, nets.get(&item.urdf))?;
                let name = item.urdf.file_stem().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
                let log = LogOptions {
                    mcap: spec.logs.then(|| spec.out_dir.join(format!("{name}-{}-seed{}.mcap", item.controller.as_str(), item.seed))),
                    force: spec.force,
                    live: None,
                    record_tape: false,
                };
                let out = run_arm(&s, &arms[&item.urdf], c.as_mut(), &log)?;
                progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1, mine.len());
                Ok(Row::from_report(item.index, &out.report))
            })
            .collect::<Result<Vec<Row>>>()
    })
}

/// The CSV file name of a shard.
pub fn csv_name(shard: Shard) -> String {
    if shard == Shard::ALL {
        "runs.csv".into()
    } else {
        format!("runs-shard-{}-of-{}.csv", shard.k, shard.n)
    }
}
