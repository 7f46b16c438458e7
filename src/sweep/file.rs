//! A study's results file: a plain CSV (the header, then one row per run) and beside it its
//! study file (`runs.study.json`: the study's fingerprint, the shard it holds and the CSV's
//! SHA-256). Rows hold no wall-clock value and
//! print floats shortest-round-trip, so they reproduce and read back bit for bit. Files are
//! written whole and renamed into place, so a reader never sees half a file. (Bookkeeping; no
//! paper equation.)

use super::shard::Shard;
use super::study::Study;
use crate::error::{Error, Result};
use crate::metrics::Measure;
use crate::run::RunReport;
use std::path::{Path, PathBuf};

/// The CSV columns of a study of two-joint arms (the paper's), in order. `settled_j` is
/// `true` when joint j's error ended inside the settling band, `false` when it never settled
/// (its `settle_s_j` is then the run's length T, which is not a settling time).
pub const CSV_HEADER: &str = "index,urdf,urdf_sha256,arm,controller,seed,status,steps,ise_1,ise_2,settle_s_1,settle_s_2,rms_late_1,rms_late_2,max_abs_e_tail_1,max_abs_e_tail_2,tv_per_s_1,tv_per_s_2,max_abs_tau_1,max_abs_tau_2,saturated_fraction_1,saturated_fraction_2,settled_1,settled_2,failure";

/// The metric columns summarised: every per-joint measure of a run's `Metrics`.
pub const METRICS: [Measure; 7] = Measure::ALL;

/// The CSV columns of a study whose arms have at most `joints` joints: every metric per joint
/// (`ise_1` ... `ise_J`); a row of an arm with fewer joints leaves the rest empty.
pub fn csv_header(joints: usize) -> String {
    let mut h = String::from("index,urdf,urdf_sha256,arm,controller,seed,status,steps");
    for m in METRICS {
        for j in 1..=joints {
            h += &format!(",{m}_{j}");
        }
    }
    for j in 1..=joints {
        h += &format!(",settled_{j}");
    }
    h + ",failure"
}

/// The joint count of a CSV header written by [`csv_header`], if it is one.
pub fn header_joints(line: &str) -> Option<usize> {
    let j = line.split(',').filter(|c| c.starts_with("ise_")).count();
    (j > 0 && csv_header(j) == line).then_some(j)
}

/// One CSV row: the run's identity and every measure (no wall-clock value: rows reproduce).
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub index: usize,
    pub urdf: String,
    pub urdf_sha256: String,
    /// The arm's label (the study file's `name`, else the URDF's path): two arms of one URDF
    /// with different tips are two labels.
    pub arm: String,
    pub controller: String,
    pub seed: u64,
    pub status: String,
    pub steps: usize,
    /// Per metric of [`METRICS`], one value per joint of the run's arm.
    pub values: Vec<Vec<f64>>,
    /// Per joint: whether its error ended inside the settling band (`settled_j`).
    pub settled: Vec<bool>,
    pub failure: String,
}

impl Row {
    pub(crate) fn from_report(index: usize, arm: &str, r: &RunReport) -> Self {
        let m = &r.metrics;
        Row {
            index,
            urdf: r.urdf.clone(),
            urdf_sha256: r.urdf_sha256.clone(),
            arm: arm.to_string(),
            controller: r.controller.clone(),
            seed: r.seed,
            status: r.status.clone(),
            steps: r.steps,
            values: METRICS.iter().map(|k| m.get(*k).to_vec()).collect(),
            settled: m.settled.clone(),
            failure: r.failure.clone().unwrap_or_default(),
        }
    }

    /// Joints of the run's arm.
    pub fn joints(&self) -> usize {
        self.values.first().map_or(0, Vec::len)
    }

    /// The CSV line (no newline) for a file of `joints` joint columns per metric. Floats print
    /// shortest-round-trip, so they read back exactly.
    pub fn to_csv(&self, joints: usize) -> String {
        let mut f = vec![
            self.index.to_string(),
            csv_field(&self.urdf),
            self.urdf_sha256.clone(),
            csv_field(&self.arm),
            self.controller.clone(),
            self.seed.to_string(),
            self.status.clone(),
            self.steps.to_string(),
        ];
        for v in &self.values {
            for j in 0..joints {
                f.push(v.get(j).map_or(String::new(), |x| x.to_string()));
            }
        }
        for j in 0..joints {
            f.push(self.settled.get(j).map_or(String::new(), |b| b.to_string()));
        }
        f.push(csv_field(&self.failure));
        f.join(",")
    }

    /// Parses [`Row::to_csv`]'s output of a file of `joints` columns per metric; `at` names
    /// the line in errors.
    pub fn from_csv(line: &str, at: &str, joints: usize) -> Result<Self> {
        let bad = |why: String| Error::param("csv", at, why);
        let f = split_csv(line);
        // index, urdf, urdf_sha256, arm, controller, seed, status, steps; the metrics and
        // settled per joint; failure.
        const FIRST: usize = 8;
        let columns = FIRST + 1 + (METRICS.len() + 1) * joints;
        if f.len() != columns {
            return Err(bad(format!("{} columns, expected {columns}", f.len())));
        }
        let num = |i: usize| -> Result<f64> { f[i].parse::<f64>().map_err(|_| bad(format!("column {} is not a number: {}", i + 1, f[i]))) };
        // The run's joints: the cells of the first metric that are filled.
        let n = (0..joints).take_while(|&j| !f[FIRST + j].is_empty()).count();
        let mut values = Vec::with_capacity(METRICS.len());
        for k in 0..METRICS.len() {
            values.push((0..n).map(|j| num(FIRST + joints * k + j)).collect::<Result<Vec<f64>>>()?);
        }
        let at = FIRST + joints * METRICS.len();
        let settled = (0..n)
            .map(|j| match f[at + j].as_str() {
                "true" => Ok(true),
                "false" => Ok(false),
                other => Err(bad(format!("column {} (settled_{}) is not true or false: '{other}'", at + j + 1, j + 1))),
            })
            .collect::<Result<Vec<bool>>>()?;
        Ok(Row {
            index: f[0].parse().map_err(|_| bad("index".into()))?,
            urdf: f[1].clone(),
            urdf_sha256: f[2].clone(),
            arm: f[3].clone(),
            controller: f[4].clone(),
            seed: f[5].parse().map_err(|_| bad("seed".into()))?,
            status: f[6].clone(),
            steps: f[7].parse().map_err(|_| bad("steps".into()))?,
            values,
            settled,
            failure: f[columns - 1].clone(),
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

/// What the study file beside a results file says: which study, and which part of it (read
/// and written through `StudyFile`, this module's serialized form).
#[derive(Debug, Clone, PartialEq)]
pub struct FileHeader {
    pub study: Study,
    /// The shard this file holds; `None` for the whole study (unsharded, or merged).
    pub shard: Option<Shard>,
    /// A partial merge: the shards that were missing.
    pub missing_shards: Vec<Shard>,
}

/// The study file as written: the header, and the results file it belongs to with the
/// SHA-256 of its bytes (so a results file and a study file of two different writes are never
/// taken for a pair).
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    kind: String,
    results: String,
    results_sha256: String,
    study: Study,
    shard: Option<Shard>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    missing_shards: Vec<Shard>,
}

/// The `kind` of a study file.
pub const STUDY_KIND: &str = "armlab-study-file";

/// The study file of the results file at `csv`: `runs.csv` -> `runs.study.json`.
pub fn study_path(csv: &Path) -> PathBuf {
    csv.with_extension("study.json")
}

fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::{Digest, Sha256};
    crate::arm::hex(&Sha256::digest(bytes))
}

/// A results file read back.
#[derive(Debug, Clone, PartialEq)]
pub struct ResultsFile {
    /// `None` for a results file without its study file.
    pub header: Option<FileHeader>,
    pub rows: Vec<Row>,
}

/// Writes `rows` as a plain CSV (the header line, then one line per run, in the given order)
/// and its study file beside it ([`study_path`]); refuses to replace an existing file unless
/// `force`. Both are written to temporary files and renamed into place, the study file first.
pub fn write_csv(path: &Path, header: &FileHeader, rows: &[Row], force: bool) -> Result<()> {
    let side = study_path(path);
    crate::log::check_output_path(path, force)?;
    crate::log::check_output_path(&side, force)?;
    let joints = rows.iter().map(Row::joints).max().unwrap_or(2).max(2);
    let mut text = format!("{}\n", csv_header(joints));
    for r in rows {
        text += &r.to_csv(joints);
        text.push('\n');
    }
    let name = |p: &Path| p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let study = StudyFile {
        kind: STUDY_KIND.into(),
        results: name(path),
        results_sha256: sha256_hex(text.as_bytes()),
        study: header.study.clone(),
        shard: header.shard,
        missing_shards: header.missing_shards.clone(),
    };
    let json = serde_json::to_string_pretty(&study).map_err(|e| Error::param("csv", side.display(), format!("fingerprint: {e}")))? + "\n";
    let put = |p: &Path, bytes: &str| -> Result<()> {
        let tmp = p.with_file_name(format!(".{}.tmp{}", name(p), std::process::id()));
        std::fs::write(&tmp, bytes).map_err(|e| Error::io(&tmp, "writing results", e))?;
        std::fs::rename(&tmp, p).map_err(|e| Error::io(p, "writing results", e))
    };
    put(&side, &json)?;
    put(path, &text)
}

/// Reads a file written by [`write_csv`], with its study file if there is one beside it.
pub fn read_csv(path: &Path) -> Result<ResultsFile> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "reading results", e))?;
    let header = read_study_file(path, &text)?;
    let mut lines = text.lines().enumerate();
    let joints = match lines.next().and_then(|(_, l)| header_joints(l)) {
        Some(j) => j,
        None => {
            let why = if text.starts_with("# armlab-study ") {
                "written by an older armlab (its first line is a `# armlab-study` comment; this armlab writes the study beside it, in a .study.json): rerun it"
            } else if text.starts_with("index,urdf,") && !text.lines().next().unwrap_or_default().contains(",settled_1") {
                "written by an older armlab, without the settled_j columns (whether each joint settled): rerun it"
            } else {
                "not an armlab sweep CSV (header differs)"
            };
            return Err(Error::param("csv", path.display(), why));
        }
    };
    let rows = lines
        .filter(|(_, l)| !l.is_empty())
        .map(|(i, l)| Row::from_csv(l, &format!("{}:{}", path.display(), i + 1), joints))
        .collect::<Result<_>>()?;
    Ok(ResultsFile { header, rows })
}

/// The study file of the results file at `path` whose text is `text`: `None` if there is none,
/// an error naming it if it is unreadable or belongs to other results.
fn read_study_file(path: &Path, text: &str) -> Result<Option<FileHeader>> {
    let side = study_path(path);
    if !side.exists() {
        return Ok(None);
    }
    let bad = |why: String| Error::param("csv", side.display(), why);
    let json = std::fs::read_to_string(&side).map_err(|e| Error::io(&side, "reading the study file", e))?;
    let f: StudyFile = serde_json::from_str(&json).map_err(|e| bad(format!("not a study file this armlab reads: {e}")))?;
    if f.kind != STUDY_KIND {
        return Err(bad(format!("kind is {:?}, not {STUDY_KIND:?}", f.kind)));
    }
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    if f.results != name {
        return Err(bad(format!("is the study file of {:?}, not of {name:?}", f.results)));
    }
    if f.results_sha256 != sha256_hex(text.as_bytes()) {
        return Err(bad(format!(
            "belongs to another version of {}: the results' SHA-256 differs from the one it records (the CSV was edited or replaced after it was written); rerun, or restore the file",
            path.display()
        )));
    }
    let h = FileHeader { study: f.study, shard: f.shard, missing_shards: f.missing_shards };
    if !h.shard.iter().chain(&h.missing_shards).all(Shard::is_valid) {
        return Err(bad("names a shard outside 1 <= K <= N".into()));
    }
    Ok(Some(h))
}

/// The file name of a shard's results.
pub fn csv_name(shard: Shard) -> String {
    if shard.n == 1 {
        "runs.csv".into()
    } else {
        format!("runs-shard-{}-of-{}.csv", shard.k, shard.n)
    }
}
