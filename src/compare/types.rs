//! What a comparison reports, as data: the per-controller summaries ([`ControllerSummary`] of
//! [`Stat`]s), the paired differences ([`PairedDifference`]) the claims ([`Claim`]) are decided
//! on, the network's provenance ([`WeightsRef`]), the whole [`CompareReport`] and its file's
//! kind ([`COMPARE_REPORT_KIND`]), and the paper's own numbers it is set against.

use crate::run::RunReport;
use crate::scenario::{ControllerKind, Scenario};
use crate::stats;
use crate::train::WeightsFile;

/// The paper's Table 1 (its own MATLAB run): ISE e1, e2 for NNSMC, ANNSMC, SMC.
pub const PAPER_TABLE1: [(ControllerKind, [f64; 2]); 3] =
    [(ControllerKind::Nnsmc, [6.1398, 80.2373]), (ControllerKind::Annsmc, [2.8940, 47.241]), (ControllerKind::Smc, [9.6930, 108.6011])];
/// The paper's claimed convergence-speed improvement of ANNSMC over NNSMC (joint 1, joint 2).
pub const PAPER_IMPROVEMENT: [f64; 2] = [0.4113, 0.4015];

/// Mean and sample standard deviation per joint, over the completed runs; NaN (written `null`
/// in JSON) when no run completed: a summary of nothing is not defined, never 0.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Stat {
    #[serde(with = "nan_as_null")]
    pub mean: Vec<f64>,
    #[serde(with = "nan_as_null")]
    pub std: Vec<f64>,
}

/// `Vec<f64>` with NaN written as JSON `null` (serde_json writes NaN as `null` and cannot read
/// it back into an `f64`).
mod nan_as_null {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        v.iter().map(|x| (!x.is_nan()).then_some(*x)).collect::<Vec<Option<f64>>>().serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        Ok(Vec::<Option<f64>>::deserialize(d)?.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
    }
}

/// [`nan_as_null`] for intervals `[low, high]`.
mod nan_pairs_as_null {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &[[f64; 2]], s: S) -> Result<S::Ok, S::Error> {
        v.iter().map(|p| p.map(|x| (!x.is_nan()).then_some(x))).collect::<Vec<[Option<f64>; 2]>>().serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<[f64; 2]>, D::Error> {
        Ok(Vec::<[Option<f64>; 2]>::deserialize(d)?.into_iter().map(|p| p.map(|x| x.unwrap_or(f64::NAN))).collect())
    }
}

impl Stat {
    /// The statistics of per-run values (`values[run][joint]`), joint by joint.
    pub(super) fn of(values: &[Vec<f64>], joints: usize) -> Self {
        let columns: Vec<Vec<f64>> = (0..joints).map(|j| values.iter().map(|v| v[j]).collect()).collect();
        Stat { mean: columns.iter().map(|c| Self::mean(c)).collect(), std: columns.iter().map(|c| Self::std(c)).collect() }
    }

    /// The mean; NaN (not defined) over no completed run.
    fn mean(column: &[f64]) -> f64 {
        stats::mean(column)
    }

    /// One run has no spread to estimate: the tables show 0 for it; none, not defined.
    fn std(column: &[f64]) -> f64 {
        match column.len() {
            0 => f64::NAN,
            1 => 0.0,
            _ => stats::sample_sd(column),
        }
    }
}

/// One controller's measures over the seeds.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ControllerSummary {
    pub controller: ControllerKind,
    pub runs: usize,
    pub failed: usize,
    /// Completed runs whose error did not end inside the settling band, per joint: their
    /// settling time never happened (shown as `> T`; the settling statistics then cover no
    /// meaningful value).
    #[serde(default)]
    pub never_settled: Vec<usize>,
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

/// A claim, decided on this run's numbers.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Claim {
    /// "paper", "baselines" or "ablations".
    #[serde(default)]
    pub group: String,
    pub claim: String,
    pub holds: bool,
    /// The numbers it was decided on (see [`PairedDifference`]).
    #[serde(default)]
    pub numbers: serde_json::Value,
}

/// Per-seed paired differences `A - B` of a measure, per joint, over the seeds where both ran.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PairedDifference {
    pub a: String,
    pub b: String,
    pub measure: crate::metrics::Measure,
    /// The evaluation seed of each pair.
    pub seeds: Vec<u64>,
    /// The training seed of each pair, when the interval is over training seeds (else empty).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub train_seeds: Vec<u64>,
    /// Per joint, per pair (in `seeds` order).
    pub per_seed: Vec<Vec<f64>>,
    /// Per joint, the mean difference of each training seed (empty with one).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub per_train_seed: Vec<Vec<f64>>,
    /// What `ci95` is and which variation it covers.
    #[serde(default)]
    pub interval: String,
    pub mean_a: Vec<f64>,
    pub mean_b: Vec<f64>,
    pub mean_difference: Vec<f64>,
    /// Student-t 95% interval of the mean difference, `[low, high]` per joint (NaN with one
    /// seed, written as JSON `null` and read back as NaN).
    #[serde(with = "nan_pairs_as_null")]
    pub ci95: Vec<[f64; 2]>,
    /// Failed runs of A and of B.
    pub failed: [usize; 2],
    /// Completed runs that never settled, of A and of B, per joint (settling only).
    pub never_settled: [Vec<usize>; 2],
}

impl PairedDifference {
    /// Joints.
    pub fn joints(&self) -> usize {
        self.mean_a.len()
    }

    /// Whether A is below B on joint `j` with the margin: the interval's upper end below zero,
    /// no failed run, and (for settling) every run settled.
    pub fn a_below(&self, j: usize) -> bool {
        self.failed == [0, 0] && self.never_settled[0][j] == 0 && self.never_settled[1][j] == 0 && self.ci95[j][1] < 0.0
    }

    /// Why no interval decides the claim: fewer than 2 evaluation seeds (`None` when there are
    /// enough). The seeds are counted, not the pairs: with K training seeds a pair is (training
    /// seed, evaluation seed), and K networks on one disturbance seed leave the disturbance's
    /// variation out of every interval.
    pub fn undecidable(&self) -> Option<String> {
        let mut seeds = self.seeds.clone();
        seeds.sort_unstable();
        seeds.dedup();
        let n = seeds.len();
        (n < 2).then(|| format!("not decided: {n} seed{} (2 or more needed)", if n == 1 { "" } else { "s" }))
    }

    /// Whether A is below B on every joint.
    pub fn a_below_everywhere(&self) -> bool {
        self.joints() > 0 && (0..self.joints()).all(|j| self.a_below(j))
    }
}

/// Everything `compare` found, with what is needed to reproduce it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CompareReport {
    /// What this file is: [`COMPARE_REPORT_KIND`].
    #[serde(default)]
    pub kind: String,
    pub armlab_version: String,
    pub urdf_sha256: String,
    pub scenario: Scenario,
    pub seeds: Vec<u64>,
    /// Training seeds K: networks trained (or loaded), each run with every evaluation seed.
    #[serde(default = "one")]
    pub train_seeds: usize,
    /// Training seed 1's network.
    pub weights: WeightsRef,
    /// Training seeds 2..=K's networks.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub more_weights: Vec<WeightsRef>,
    /// What the claims' and tables' intervals cover (see `compare::interval_method`).
    #[serde(default)]
    pub interval: String,
    pub summary: Vec<ControllerSummary>,
    /// `(settle_nnsmc - settle_annsmc) / settle_nnsmc` of the mean settling times, per joint.
    pub annsmc_vs_nnsmc_settling_improvement: Vec<Option<f64>>,
    /// `1 - ISE_annsmc / ISE_nnsmc` of the mean ISEs, per joint.
    /// `None` when either has no completed run (or NNSMC's mean ISE is 0).
    pub annsmc_vs_nnsmc_ise_reduction: Vec<Option<f64>>,
    pub claims: Vec<Claim>,
    /// The setup's notices, the same for each of its runs (`Setup::notices`: which default
    /// the comparison took, not a fault).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notices: Vec<String>,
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
        self.summary.iter().find(|s| s.controller == c)
    }
}

fn one() -> usize {
    1
}

/// The `kind` of a comparison's `report.json`: what `armlab rerun` reads to know it.
pub const COMPARE_REPORT_KIND: &str = "armlab-compare-report";

fn runs_json<S: serde::Serializer>(runs: &[RunReport], s: S) -> std::result::Result<S::Ok, S::Error> {
    use serde::ser::SerializeSeq;
    let mut seq = s.serialize_seq(Some(runs.len()))?;
    for r in runs {
        seq.serialize_element(&r.to_json())?;
    }
    seq.end()
}
