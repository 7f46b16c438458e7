//! `armlab rerun`: a saved report (a run's metrics JSON or a comparison's `report.json`) run
//! again from the resolved scenario it records, and whether every number comes out the same.
//! The file says what it is (its `kind` field, [`RUN_REPORT_KIND`] or [`COMPARE_REPORT_KIND`]);
//! nothing is guessed from its other fields.

use crate::compare::{compare, CompareOptions, CompareReport, COMPARE_REPORT_KIND};
use crate::arm::short_hash;
use crate::error::{Error, Result};
use crate::run::{LogOptions, RunReport, RUN_REPORT_KIND};
use crate::execute::run;
use crate::scenario::Scenario;
use std::path::Path;

/// What a rerun found.
#[derive(Debug, Clone, PartialEq)]
pub struct Rerun {
    /// One line saying what was rerun and how it compares.
    pub summary: String,
    /// Runs whose status, steps and measures are identical to the report's, of `total`.
    pub identical: usize,
    pub total: usize,
    /// The armlab that made the report, when it is not this one.
    pub other_version: Option<String>,
}

impl Rerun {
    /// Whether every run reproduced.
    pub fn reproduced(&self) -> bool {
        self.identical == self.total
    }
}

/// Whether two runs give the same numbers: status, steps, and every measure; for a run that
/// stopped early (whose report records its failure instead of measures), the failure.
pub fn same_numbers(a: &RunReport, b: &RunReport) -> bool {
    let same_end = a.status == b.status && a.steps == b.steps;
    match (a.ok(), b.ok()) {
        (true, true) => same_end && a.metrics == b.metrics,
        _ => same_end && a.failure == b.failure,
    }
}

/// Reruns the report at `path`; a comparison writes its weights (carried whole in the report)
/// into `out`. `progress(done, total)` after each run of a comparison.
pub fn rerun(path: &Path, out: &Path, progress: &(dyn Fn(usize, usize) + Sync)) -> Result<Rerun> {
    let bad = |reason: String| Error::param("report", path.display(), reason);
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "reading report", e))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| bad(format!("is not JSON: {e}")))?;
    let kind = v.get("kind").and_then(|k| k.as_str()).unwrap_or_default().to_string();
    if let Some(scenario) = v.get("scenario").and_then(|s| s.as_object()) {
        crate::scenario::check_retired(|k| scenario.contains_key(k), &format!("{} (its scenario)", path.display()))?;
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, "creating output directory", e))?;
    match kind.as_str() {
        COMPARE_REPORT_KIND => {
            let old: CompareReport = serde_json::from_str(&text).map_err(|e| bad(format!("is not a readable comparison report: {}", without_position(&e))))?;
            rerun_compare(&old, out, progress)
        }
        RUN_REPORT_KIND => {
            let old: RunReport = serde_json::from_str(&text).map_err(|e| bad(format!("is not a readable run report: {}", without_position(&e))))?;
            rerun_run(&old, path)
        }
        "" => Err(bad(format!(
            "has no `kind` field: it is not an armlab report, or one made before reports said their kind ({RUN_REPORT_KIND} or {COMPARE_REPORT_KIND}); run its command again with this armlab"
        ))),
        other => Err(bad(format!("is of kind '{other}': armlab reruns {RUN_REPORT_KIND} and {COMPARE_REPORT_KIND} files"))),
    }
}

/// A serde_json error's message without the " at line L column C" that reading from text adds.
/// The report is read again from its text rather than from the parsed value (one deserializer per
/// report type instead of two, a smaller build), and its refusals keep the words they had.
fn without_position(e: &serde_json::Error) -> String {
    let text = e.to_string();
    let position = format!(" at line {} column {}", e.line(), e.column());
    text.strip_suffix(&position).map(str::to_string).unwrap_or(text)
}

fn version_note(made_by: &str) -> Option<String> {
    (made_by != env!("CARGO_PKG_VERSION")).then(|| made_by.to_string())
}

fn rerun_compare(old: &CompareReport, out: &Path, progress: &(dyn Fn(usize, usize) + Sync)) -> Result<Rerun> {
    // The report carries its weights files whole: rerun with exactly those weights.
    if old.more_weights.len() + 1 != old.train_seeds {
        return Err(Error::param("report", "train_seeds", format!("is {} but the report carries {} network(s)", old.train_seeds, old.more_weights.len() + 1)));
    }
    let mut paths = Vec::new();
    for (t, w) in std::iter::once(&old.weights).chain(&old.more_weights).enumerate() {
        let p = out.join(crate::compare::weights_name(t as u64 + 1));
        w.file.save(&p, true)?;
        paths.push(p);
    }
    // A network the comparison trained is loaded from the file its training wrote, and the
    // scenario still says it is trained (so each run is the report's experiment); a given
    // one stays given.
    let first = paths.remove(0);
    let (s, first_weights) = match old.scenario.weights {
        None => (old.scenario.clone(), Some(first)),
        Some(_) => (Scenario { weights: Some(first), ..old.scenario.clone() }, None),
    };
    let opts = CompareOptions {
        first_weights,
        logs: false,
        force: true,
        figures: false,
        train_seeds: old.train_seeds,
        more_weights: paths,
        ..CompareOptions::new(old.seeds.clone(), out.to_path_buf())
    };
    let new = compare(&s, &opts, &|phase, done, total| {
        if phase == "runs" {
            progress(done, total)
        }
    })?;
    let identical = old.runs.iter().zip(&new.runs).filter(|(x, y)| same_numbers(x, y)).count();
    let total = old.runs.len().max(new.runs.len());
    // Each run's identity says whether it is still the report's experiment (as for one run).
    let recorded = old.runs.iter().filter(|r| !r.identity.is_empty()).count();
    let other: Vec<String> = old
        .runs
        .iter()
        .zip(&new.runs)
        .filter(|(x, y)| !x.identity.is_empty() && x.identity != y.identity)
        .map(|(x, _)| format!("{} seed {}{}", x.controller, x.seed, x.train_seed.map_or(String::new(), |t| format!(" (training seed {t})"))))
        .collect();
    let identity = match (recorded, other.len()) {
        (0, _) => String::new(),
        (n, 0) => format!("; the same experiments ({n} identities match)"),
        (n, k) => format!(
            "; NOT the report's experiments: {k} of {n} runs' identities differ (a file they read, or the armlab build, has changed): {}{}",
            other.iter().take(5).cloned().collect::<Vec<_>>().join(", "),
            if k > 5 { ", ..." } else { "" }
        ),
    };
    let summary = format!(
        "{} runs of {} (URDF sha256 {}, weights sha256 {}, seeds {:?}): {identical} of {total} identical to the report{identity}",
        old.runs.len(),
        old.scenario.urdf.display(),
        short_hash(&old.urdf_sha256),
        short_hash(&old.weights.sha256),
        old.seeds
    );
    Ok(Rerun { summary, identical, total, other_version: version_note(&old.armlab_version) })
}

fn rerun_run(old: &RunReport, path: &Path) -> Result<Rerun> {
    let new = run(&old.scenario, &LogOptions { record_tape: false, ..Default::default() })?;
    if let (Some(want), Some(got)) = (&old.weights_sha256, &new.weights_sha256)
        && want != got
    {
        return Err(Error::param(
            "weights",
            old.scenario.weights.as_ref().map(|p| p.display().to_string()).unwrap_or_default(),
            format!("has changed since the report {} (sha256 {} now, {} then)", path.display(), short_hash(got), short_hash(want)),
        ));
    }
    let same = same_numbers(old, &new);
    // The identity says whether this is still the report's experiment (the files' bytes, the
    // build, every resolved value); the numbers say whether they came out the same.
    let identity = match old.identity.as_str() {
        "" => String::new(),
        id if id == new.identity => format!("; the same experiment (identity {})", short_hash(id)),
        id => format!("; NOT the report's experiment: identity {} then, {} now (a file it reads, or the armlab build, has changed)", short_hash(id), short_hash(&new.identity)),
    };
    let summary = format!("{} seed {} on {}: {}{identity}", old.controller, old.seed, old.urdf, if same { "identical to the report" } else { "DIFFERS from the report" });
    Ok(Rerun { summary, identical: usize::from(same), total: 1, other_version: version_note(&old.armlab_version) })
}
