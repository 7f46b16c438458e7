//! A comparison's report: the markdown tables (the paper's Table 1 beside the measured one, the
//! baselines, the ablations, the claims with their intervals) and the two report files,
//! `report.md` and `report.json`, which say their kind ([`COMPARE_REPORT_KIND`]).

use super::types::{Claim, CompareReport, ControllerSummary, PairedDifference, Stat, COMPARE_REPORT_KIND, PAPER_TABLE1};
use crate::arm::short_hash;
use crate::error::{Error, Result};
use crate::scenario::ControllerKind;
use crate::stats::sig;
use std::path::{Path, PathBuf};

/// The report files of a comparison into `dir`.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportFiles {
    pub md: PathBuf,
    pub json: PathBuf,
}

impl ReportFiles {
    /// Checks that both can be written (not there, unless `force`); with `force`, removes the
    /// old ones at once, so that an interrupted comparison never leaves them beside the new
    /// logs, looking current.
    pub fn prepare(dir: &Path, force: bool) -> Result<Self> {
        let files = ReportFiles { md: dir.join("report.md"), json: dir.join("report.json") };
        for p in [&files.md, &files.json] {
            crate::log::check_output_path(p, force)?;
            if force && p.is_file() {
                std::fs::remove_file(p).map_err(|e| Error::io(p, "removing the old report", e))?;
            }
        }
        Ok(files)
    }
}

/// Writes `r` as markdown (headed by `command`) and JSON into `files`; returns the markdown.
pub fn write_reports(r: &CompareReport, files: &ReportFiles, command: &str) -> Result<String> {
    debug_assert_eq!(r.kind, COMPARE_REPORT_KIND);
    let md = markdown(r, command);
    std::fs::write(&files.md, &md).map_err(|e| Error::io(&files.md, "writing report", e))?;
    let json = serde_json::to_string_pretty(r).map_err(|e| Error::param("report", files.json.display(), e.to_string()))?;
    std::fs::write(&files.json, json + "\n").map_err(|e| Error::io(&files.json, "writing report", e))?;
    Ok(md)
}

/// A number, or "not defined" for NaN (a summary of no completed run).
fn cell(v: f64) -> String {
    if v.is_nan() { "not defined".into() } else { sig(v) }
}

/// Mean ± standard deviation over `n` completed runs; one run has no spread to show, so its
/// cell says `n = 1`.
fn pm(s: &Stat, j: usize, n: usize) -> String {
    if s.mean[j].is_nan() {
        return "not defined (no completed run)".into();
    }
    if n == 1 {
        return format!("{} (n = 1)", sig(s.mean[j]));
    }
    format!("{} ± {}", sig(s.mean[j]), sig(s.std[j]))
}

/// A settling cell: mean ± sd, or `> T` when some completed run never settled.
fn settle_cell(c: &ControllerSummary, j: usize, duration: f64) -> String {
    match c.never_settled[j] {
        _ if c.runs == c.failed => pm(&c.settle_s, j, c.runs - c.failed),
        0 => pm(&c.settle_s, j, c.runs - c.failed),
        k => crate::metrics::never_settled_text(duration, k, c.runs - c.failed),
    }
}

/// Above this many joints a table has one row per joint (about 130 columns at any joint count)
/// instead of a column per joint and measure (18 columns at 6 joints).
const WIDE_MAX_JOINTS: usize = 3;

fn table(md: &mut String, r: &CompareReport, kinds: &[ControllerKind], paper_columns: bool) {
    let duration = r.scenario.duration;
    let n = r.summary.first().map_or(2, |c| c.ise.mean.len());
    if n > WIDE_MAX_JOINTS {
        return long_table(md, r, kinds, n);
    }
    let per_joint = |name: &str, unit: &str| (1..=n).map(|j| format!(" {name} e{j}{unit} |")).collect::<String>();
    *md += "| controller |";
    *md += &per_joint("ISE", "");
    if paper_columns {
        *md += &per_joint("paper", "");
    }
    *md += &per_joint("settling", " (s)");
    let tail = r.runs.iter().find(|x| x.ok()).map_or(crate::metrics::DEFAULT_TAIL_S, |x| x.metrics.tail_s);
    *md += &format!(" RMS e late (rad) | max abs e, {} (rad) | chattering TV (N m/s) | max abs tau (N m) | saturated fraction | failed runs |\n|---|", crate::metrics::tail_label(tail, duration));
    let columns = n * (2 + paper_columns as usize) + 6;
    *md += &"---|".repeat(columns);
    *md += "\n";
    let joined = |s: &Stat| s.mean.iter().map(|v| cell(*v)).collect::<Vec<_>>().join(" / ");
    for k in kinds {
        let Some(c) = r.get(*k) else { continue };
        *md += &format!("| {} |", c.controller);
        for j in 0..n {
            *md += &format!(" {} |", pm(&c.ise, j, c.runs - c.failed));
        }
        if paper_columns {
            let paper = PAPER_TABLE1.iter().find(|(name, _)| *name == c.controller);
            for j in 0..n {
                *md += &format!(" {} |", paper.and_then(|(_, v)| v.get(j)).map_or("—".into(), |v| sig(*v)));
            }
        }
        for j in 0..n {
            *md += &format!(" {} |", settle_cell(c, j, duration));
        }
        *md += &format!(
            " {} | {} | {} | {} | {} | {} of {} |\n",
            joined(&c.rms_late),
            joined(&c.max_abs_e_tail),
            joined(&c.tv_per_s),
            joined(&c.max_abs_tau),
            joined(&c.saturated_fraction),
            c.failed,
            c.runs
        );
    }
    *md += &format!("\n{}\n\n", spread_note(r, kinds));
}

/// The table of [`table`] with one row per controller and joint: the controller's name and its
/// failed runs on its first row.
fn long_table(md: &mut String, r: &CompareReport, kinds: &[ControllerKind], n: usize) {
    let duration = r.scenario.duration;
    let tail = r.runs.iter().find(|x| x.ok()).map_or(crate::metrics::DEFAULT_TAIL_S, |x| x.metrics.tail_s);
    // Short headers (the columns' meanings below the table), so that a row stays about 130
    // characters wide (132 at 6 joints, tests/claims.rs).
    *md += "| controller | joint | ISE | settling (s) | RMS late (rad) | max abs e (rad) | TV (N m/s) | max abs tau (N m) | saturated | failed |\n|---|---|---|---|---|---|---|---|---|---|\n";
    for k in kinds {
        let Some(c) = r.get(*k) else { continue };
        let done = c.runs - c.failed;
        for j in 0..n {
            let (name, failed) = if j == 0 { (c.controller.to_string(), format!("{} of {}", c.failed, c.runs)) } else { Default::default() };
            *md += &format!(
                "| {name} | {} | {} | {} | {} | {} | {} | {} | {} | {failed} |\n",
                j + 1,
                pm(&c.ise, j, done),
                settle_cell(c, j, duration),
                cell(c.rms_late.mean[j]),
                cell(c.max_abs_e_tail.mean[j]),
                cell(c.tv_per_s.mean[j]),
                cell(c.max_abs_tau.mean[j]),
                cell(c.saturated_fraction.mean[j]),
            );
        }
    }
    *md += &format!(
        "\nRMS late: over the second half; max abs e: over the {}; TV: chattering, the applied torque's total variation per second; saturated: the fraction of steps clipped at the effort limit; failed: runs that did not complete.  \n{}\n\n",
        crate::metrics::tail_label(tail, duration),
        spread_note(r, kinds)
    );
}

/// What the ± of a table covers.
fn spread_note(r: &CompareReport, kinds: &[ControllerKind]) -> String {
    let s = r.seeds.len();
    if s == 1 && (r.train_seeds == 1 || !kinds.iter().any(|c| c.needs_weights())) {
        "One seed: each cell is that run's value (n = 1), with no spread to show (`--seeds N` gives N).".to_string()
    } else if r.train_seeds > 1 && kinds.iter().any(|c| c.needs_weights()) {
        format!(
            "± is the standard deviation over each controller's runs: {} for a controller with a network ({} training seeds x {s} disturbance seeds: it covers both), {s} for one without.",
            r.train_seeds * s,
            r.train_seeds
        )
    } else if kinds.iter().any(|c| c.needs_weights()) {
        format!("± is the standard deviation over {s} disturbance seeds only: one trained network, so the variation between training seeds is not in it (`--train-seeds K` adds it).")
    } else {
        format!("± is the standard deviation over {s} disturbance seeds (these controllers have no network).")
    }
}

/// The numbers of a claim as one line: per joint, mean A vs mean B, the mean paired
/// difference and its 95% interval.
fn claim_numbers(c: &Claim) -> String {
    let Ok(d) = serde_json::from_value::<PairedDifference>(c.numbers.clone()) else {
        return String::new();
    };
    let mut parts = Vec::new();
    for j in 0..d.joints() {
        let unsettled = d.never_settled[0][j] + d.never_settled[1][j];
        if unsettled > 0 {
            parts.push(format!("joint {}: not defined ({unsettled} run(s) never settled)", j + 1));
            continue;
        }
        let ratio = if d.measure == crate::metrics::Measure::SettleS {
            crate::metrics::improvement(d.mean_a[j], d.mean_b[j]).map_or(crate::metrics::IMPROVEMENT_AT_ZERO.to_string(), |v| format!("improvement {:.2}%", 100.0 * v))
        } else {
            format!("ratio {}", sig(d.mean_a[j] / d.mean_b[j]))
        };
        let ci = if d.ci95[j].iter().any(|x| x.is_nan()) { "no 95% CI with one seed".to_string() } else { format!("95% CI {}, {}", sig(d.ci95[j][0]), sig(d.ci95[j][1])) };
        parts.push(format!("joint {}: {} vs {} ({ratio}), difference {} [{ci}]", j + 1, sig(d.mean_a[j]), sig(d.mean_b[j]), sig(d.mean_difference[j])));
    }
    if c.group == "ablations" || d.undecidable().is_some() {
        for j in 0..d.joints() {
            parts.push(format!("joint {} per seed [{}]", j + 1, d.per_seed[j].iter().map(|v| sig(*v)).collect::<Vec<_>>().join(", ")));
        }
    }
    let failed = if d.failed != [0, 0] { format!("; failed runs: {} {}, {} {}", d.a, d.failed[0], d.b, d.failed[1]) } else { String::new() };
    if d.per_train_seed.is_empty() {
        return format!("{} over seeds {:?}: {}{failed}", d.measure, d.seeds, parts.join("; "));
    }
    let mut seeds = d.seeds.clone();
    seeds.sort_unstable();
    seeds.dedup();
    let k = d.per_train_seed.first().map_or(0, Vec::len);
    for j in 0..d.joints() {
        parts.push(format!("joint {} per training seed [{}]", j + 1, d.per_train_seed[j].iter().map(|v| sig(*v)).collect::<Vec<_>>().join(", ")));
    }
    format!("{} over {k} training seeds x seeds {seeds:?}: {}{failed}", d.measure, parts.join("; "))
}

/// The report as Markdown: the three tables (the paper's Table 1 beside the first), then the
/// claims with the numbers they were decided on.
pub fn markdown(r: &CompareReport, command: &str) -> String {
    let mut md = String::new();
    let s = &r.scenario;
    md += "# armlab comparison\n\n";
    md += &format!("Command: `{command}`  \narmlab {}; URDF `{}` (sha256 `{}`); plant {}; {} s at dt = {} s; disturbance uniform ±{} N m; seeds {:?}.  \n",
        r.armlab_version, s.urdf.display(), short_hash(&r.urdf_sha256), s.plant.as_str(), s.duration, s.dt,
        s.disturbance.as_ref().map_or("?".into(), |d| d.values().iter().map(|v| if *v == v.round() { format!("{v}") } else { sig(*v) }).collect::<Vec<_>>().join(" / ")), r.seeds);
    md += &format!("Weights: `{}` (sha256 `{}`), {} on {} episodes (seeds {:?}), loss per episode {:?}.  \nWall time: {:.2} s ({:.2} s training, while the controllers without a network ran).\n\n",
        r.weights.path, short_hash(&r.weights.sha256), if r.weights.trained_here { "trained here" } else { "loaded" },
        r.weights.file.provenance.training.episodes, r.weights.file.provenance.episode_seeds,
        r.weights.file.provenance.loss_per_episode.iter().map(|v| (v * 1000.0).round() / 1000.0).collect::<Vec<_>>(),
        r.wall_s, r.training_wall_s);
    if !r.more_weights.is_empty() {
        let more: Vec<String> = r.more_weights.iter().enumerate().map(|(i, w)| format!("training seed {}: `{}` (sha256 `{}`)", i + 2, w.path, short_hash(&w.sha256))).collect();
        md += &format!("Training seeds: {} networks, one per training seed (training seed 1 above); {}.\n\n", r.train_seeds, more.join(", "));
    }
    for n in &r.notices {
        md += &format!("Notice: {n}\n\n");
    }
    for w in &r.warnings {
        md += &format!("**Warning:** {w}\n\n");
    }
    // A joint that did not follow in a run (`crate::following`), named with the run.
    for run in &r.runs {
        for w in run.warnings.iter().filter(|w| crate::following::is_not_following(w)) {
            let train = run.train_seed.map_or(String::new(), |t| format!(" (training seed {t})"));
            md += &format!("**Warning:** {} seed {}{train}: {w}\n\n", run.controller, run.seed);
        }
    }
    if r.partial {
        let bad: Vec<String> = r.runs.iter().filter(|x| !x.ok()).map(|x| format!("{} seed {} ({})", x.controller, x.seed, x.status)).collect();
        md += &format!("**PARTIAL RESULT:** {} run(s) did not complete: {}. The tables cover completed runs only.\n\n", bad.len(), bad.join(", "));
    }
    md += &format!("Measures: ISE (eq. 20, rad² s) and settling time, mean ± standard deviation over seeds; the other columns are means ({}). Settling: first time after which |e| <= {} rad until the end; `> T` when a run never settled.\n\n",
        if r.summary.first().map_or(2, |c| c.ise.mean.len()) > WIDE_MAX_JOINTS { "one row per joint" } else { "joint 1 / joint 2 / ..." }, s.settle_band);
    md += "## 1. The paper's controllers, next to its Table 1\n\n";
    // The paper's Table 1 columns only beside the paper's own arm and model.
    let paper_arm = matches!(s.nominal, crate::scenario::NominalSpec::Params(_));
    table(&mut md, r, &ControllerKind::PAPER, paper_arm);
    md += "## 2. Baselines (not in the paper; same nominal model and measurements)\n\n";
    table(&mut md, r, &ControllerKind::BASELINES, false);
    md += "## 3. Ablations of ANNSMC\n\n";
    let mut ablation = vec![ControllerKind::Annsmc];
    ablation.extend(ControllerKind::ABLATIONS);
    table(&mut md, r, &ablation, false);
    let joints = |v: Vec<String>| v.iter().enumerate().map(|(j, x)| format!("joint {} {x}", j + 1)).collect::<Vec<_>>().join(", ");
    md += &format!("Convergence-speed improvement of ANNSMC over NNSMC (paper: 41.13% / 40.15%): {}.  \n",
        joints(r.annsmc_vs_nnsmc_settling_improvement.iter().enumerate().map(|(j, v)| improvement_cell(r, j, *v)).collect()));
    md += &format!("ISE reduction of ANNSMC over NNSMC: {}.\n\n",
        joints(r.annsmc_vs_nnsmc_ise_reduction.iter().map(|v| v.map_or("not defined (no completed run of one of them)".into(), |v| format!("{:.2}%", 100.0 * v))).collect()));
    let pngs: Vec<&String> = r.figures.iter().filter(|f| f.ends_with(".png")).collect();
    if !pngs.is_empty() {
        md += &format!("## Figures (the paper's controllers, seed {})\n\n", r.seeds[0]);
        for f in pngs {
            let name = Path::new(f).file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            md += &format!("![{name}](figures/{name})\n");
        }
        md += "\n";
    }
    md += "## Claims on this run\n\n";
    md += "A claim \"A < B\" is ticked when no run of A or B failed and, on each joint, the 95% interval of the mean paired difference A - B lies below zero; a settling claim also needs every run of both to have settled.  \n";
    md += &format!("Intervals of claims involving a network: {}.\n\n", if r.interval.is_empty() { "paired Student-t over evaluation seeds" } else { &r.interval });
    for (group, title) in [("paper", "The paper's claims"), ("baselines", "ANNSMC against each baseline"), ("ablations", "Which ingredient of ANNSMC does the work")] {
        md += &format!("### {title}\n\n");
        for c in r.claims.iter().filter(|c| c.group == group) {
            let undecided = serde_json::from_value::<PairedDifference>(c.numbers.clone()).ok().and_then(|d| d.undecidable());
            match undecided {
                Some(why) => md += &format!("- [?] {} ({why})  \n  {}\n", c.claim, claim_numbers(c)),
                None => md += &format!("- [{}] {}  \n  {}\n", if c.holds { "x" } else { " " }, c.claim, claim_numbers(c)),
            }
        }
        md += "\n";
    }
    md
}

/// The settling improvement of ANNSMC over NNSMC on joint `j` as the report prints it: the
/// percentage, or "not defined" with the reason read off the two summaries.
fn improvement_cell(r: &CompareReport, j: usize, v: Option<f64>) -> String {
    if let Some(v) = v {
        return format!("{:.2}%", 100.0 * v);
    }
    let find = |c: ControllerKind| r.summary.iter().find(|x| x.controller == c);
    match (find(ControllerKind::Annsmc), find(ControllerKind::Nnsmc)) {
        (Some(a), Some(b)) if a.runs == a.failed || b.runs == b.failed => "not defined (no completed run of one of them)".into(),
        (Some(a), Some(b)) if a.never_settled[j] + b.never_settled[j] > 0 => {
            format!("not defined ({} run(s) never settled)", a.never_settled[j] + b.never_settled[j])
        }
        _ => crate::metrics::IMPROVEMENT_AT_ZERO.to_string(),
    }
}
