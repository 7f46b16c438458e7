//! The summary of a study's rows: per plant x controller, the mean, sample standard deviation
//! and Student-t 95% interval of the mean of every measure (CONTROL.md's measures), with failed
//! runs counted, not averaged; the runs that never settled counted per joint (the Markdown's
//! settling cell is then `> T (k of n never)`, never a mean that takes T for a settling time);
//! and, for a partial merge, which shards are missing.

use super::file::{Row, METRICS};
use super::shard::Shard;
use super::study::Study;
use crate::error::{Error, Result};
use crate::stats;
use std::collections::BTreeMap;
use std::path::Path;

/// Mean, sample standard deviation and 95% interval of a metric over runs, per joint.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MetricSummary {
    pub mean: Vec<f64>,
    pub std: Vec<f64>,
    /// Student-t 95% interval of the mean: [lower, upper] per joint.
    pub ci95: Vec<[f64; 2]>,
}

/// One plant x controller cell of the summary.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Cell {
    pub urdf: String,
    pub urdf_sha256: String,
    /// The arm's label (see [`Row::arm`]).
    pub arm: String,
    pub controller: String,
    pub runs: usize,
    pub failed: usize,
    /// Per joint, the completed runs whose error never settled into the band (their
    /// `settle_s` is the run's length, which `metrics.settle_s` then averages in).
    #[serde(default)]
    pub never_settled: Vec<usize>,
    pub metrics: BTreeMap<String, MetricSummary>,
}

/// The summary of rows, per plant x controller in first-seen order; failed runs are counted,
/// not averaged.
pub fn summarise(rows: &[Row]) -> Vec<Cell> {
    let mut keys: Vec<(String, String, String)> = Vec::new();
    for r in rows {
        let k = (r.urdf_sha256.clone(), r.arm.clone(), r.controller.clone());
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    keys.into_iter()
        .map(|(hash, arm, controller)| {
            let all: Vec<&Row> = rows.iter().filter(|r| r.urdf_sha256 == hash && r.arm == arm && r.controller == controller).collect();
            let ok: Vec<&&Row> = all.iter().filter(|r| r.status == "ok").collect();
            let n = ok.len();
            let joints = all.iter().map(|r| r.joints()).max().unwrap_or(0);
            let metrics = METRICS
                .iter()
                .enumerate()
                .map(|(k, name)| {
                    let mut s = MetricSummary { mean: vec![f64::NAN; joints], std: vec![f64::NAN; joints], ci95: vec![[f64::NAN; 2]; joints] };
                    for j in 0..joints {
                        let v: Vec<f64> = ok.iter().map(|r| r.values[k][j]).collect();
                        if n == 0 {
                            continue; // No completed run: NaN (null in summary.json), not 0.
                        }
                        let mean = stats::mean(&v);
                        // One run: shown with spread 0 and a zero-width interval (compare's
                        // paired interval is NaN there instead).
                        let (sd, half) = if n > 1 { (stats::sample_sd(&v), stats::ci95_half_width(&v)) } else { (0.0, 0.0) };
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
                arm,
                controller,
                runs: all.len(),
                failed: all.len() - n,
                never_settled: (0..joints).map(|j| ok.iter().filter(|r| !r.settled.get(j).copied().unwrap_or(true)).count()).collect(),
                metrics,
            }
        })
        .collect()
}

/// What `summary.json` holds.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Summary {
    pub study: Study,
    /// Runs in the study, and how many of them have a row here.
    pub runs_expected: usize,
    pub runs_present: usize,
    /// Shards absent from a partial merge (`--allow-partial`); empty when whole.
    pub missing_shards: Vec<Shard>,
    pub cells: Vec<Cell>,
}

impl Summary {
    /// The summary of `rows` of `study`.
    pub fn new(study: &Study, rows: &[Row], missing_shards: &[Shard]) -> Self {
        Summary {
            study: study.clone(),
            runs_expected: study.len(),
            runs_present: rows.len(),
            missing_shards: missing_shards.to_vec(),
            cells: summarise(rows),
        }
    }

    /// The summary as Markdown.
    pub fn markdown(&self, title: &str) -> String {
        let mut md = format!(
            "# {title}\n\nStudy {} (armlab {}). Mean ± standard deviation [95% interval of the mean], one row per joint; failed runs are counted, not averaged; settling is `> T (k of n never)` when k of the n completed runs never settled.\n\n",
            self.study.id(),
            self.study.armlab_version
        );
        if !self.missing_shards.is_empty() || self.runs_present < self.runs_expected {
            let list: Vec<String> = self.missing_shards.iter().map(|s| format!("{}/{}", s.k, s.n)).collect();
            md += &format!(
                "**PARTIAL:** {} of {} runs present; missing shards: {}.\n\n",
                self.runs_present,
                self.runs_expected,
                if list.is_empty() { "none (runs missing from shard files)".into() } else { list.join(", ") }
            );
        }
        let failed: usize = self.cells.iter().map(|c| c.failed).sum();
        if failed > 0 {
            md += &format!("**PARTIAL:** {failed} run(s) did not complete (see the status column of the CSV).\n\n");
        }
        // One row per joint of each cell, so that a table stays about 120 columns wide at any
        // joint count (a cell of "joint 1 / joint 2 / ..." is 7 intervals wide at 7 joints).
        md += "| plant | controller | runs | failed | joint | ISE (rad² s) | settling (s) | RMS e late (rad) | max abs tau (N m) |\n|---|---|---|---|---|---|---|---|---|\n";
        // One completed run has no spread and no interval to show: its value and `n = 1`.
        let fmt = |s: &MetricSummary, j: usize, n: usize| {
            if n == 1 {
                return format!("{} (n = 1)", crate::stats::sig(s.mean[j]));
            }
            format!("{} ± {} [{}, {}]", crate::stats::sig(s.mean[j]), crate::stats::sig(s.std[j]), crate::stats::sig(s.ci95[j][0]), crate::stats::sig(s.ci95[j][1]))
        };
        let duration = self.study.scenario.duration;
        for c in &self.cells {
            let m = |k: &str, j: usize| c.metrics.get(k).filter(|s| j < s.mean.len()).map(|s| fmt(s, j, c.runs - c.failed)).unwrap_or_default();
            let joints = c.metrics.get("ise").map_or(0, |s| s.mean.len());
            for j in 0..joints.max(1) {
                let settle = match c.never_settled.get(j).copied().unwrap_or(0) {
                    0 => m("settle_s", j),
                    k => crate::metrics::never_settled_text(duration, k, c.runs - c.failed),
                };
                let (arm, controller, runs, failed) =
                    if j == 0 { (c.arm.clone(), c.controller.clone(), c.runs.to_string(), c.failed.to_string()) } else { Default::default() };
                md += &format!(
                    "| {arm} | {controller} | {runs} | {failed} | {} | {} | {settle} | {} | {} |\n",
                    if joints == 0 { "—".to_string() } else { (j + 1).to_string() },
                    m("ise", j),
                    m("rms_late", j),
                    m("max_abs_tau", j)
                );
            }
        }
        md
    }

    /// Writes `summary.json` and `summary.md` into `dir` (refused over existing files unless
    /// `force`); returns the Markdown.
    pub fn write(&self, dir: &Path, title: &str, force: bool) -> Result<String> {
        let (json_path, md_path) = (dir.join("summary.json"), dir.join("summary.md"));
        for p in [&json_path, &md_path] {
            crate::log::check_output_path(p, force)?;
        }
        let json = serde_json::to_string_pretty(self).map_err(|e| Error::param("summary", dir.display(), e.to_string()))?;
        std::fs::write(&json_path, json + "\n").map_err(|e| Error::io(&json_path, "writing summary", e))?;
        let md = self.markdown(title);
        std::fs::write(&md_path, &md).map_err(|e| Error::io(&md_path, "writing summary", e))?;
        Ok(md)
    }

    /// The study recorded in an existing `summary.json`, if it parses.
    pub fn study_of(path: &Path) -> Option<Study> {
        let text = std::fs::read_to_string(path).ok()?;
        serde_json::from_str::<Summary>(&text).ok().map(|s| s.study)
    }
}
