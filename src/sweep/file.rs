//! A study's results file: one line naming the study (`# armlab-study {fingerprint JSON}`, with
//! the shard it holds), the CSV header, and one row per run. Rows hold no wall-clock value and
//! print floats shortest-round-trip, so they reproduce and read back bit for bit. Files are
//! written whole and renamed into place, so a reader never sees half a file. (Bookkeeping; no
//! paper equation.)

use super::{Shard, Study};
use crate::error::{Error, Result};
use crate::run::RunReport;
use std::path::Path;

/// What opens every results file, before the fingerprint's JSON.
pub const STUDY_LINE: &str = "# armlab-study ";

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
    pub(crate) fn from_report(index: usize, r: &RunReport) -> Self {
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

/// The first line of a results file: which study, and which part of it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FileHeader {
    pub study: Study,
    /// The shard this file holds; `None` for the whole study (unsharded, or merged).
    pub shard: Option<Shard>,
    /// A partial merge: the shards that were missing.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub missing_shards: Vec<Shard>,
}

/// A results file read back.
#[derive(Debug, Clone, PartialEq)]
pub struct ResultsFile {
    /// `None` for a file without the study line (written by an older armlab).
    pub header: Option<FileHeader>,
    pub rows: Vec<Row>,
}

/// Writes the study line, the CSV header and `rows` in the given order; refuses to replace an
/// existing file unless `force`. Written to a temporary file and renamed into place.
pub fn write_csv(path: &Path, header: &FileHeader, rows: &[Row], force: bool) -> Result<()> {
    crate::log::check_output_path(path, force)?;
    let json = serde_json::to_string(header).map_err(|e| Error::param("csv", path.display(), format!("fingerprint: {e}")))?;
    let mut text = format!("{STUDY_LINE}{json}\n{CSV_HEADER}\n");
    for r in rows {
        text += &r.to_csv();
        text.push('\n');
    }
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp{}", std::process::id()));
    std::fs::write(&tmp, text).map_err(|e| Error::io(&tmp, "writing results", e))?;
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, "writing results", e))
}

/// Reads a file written by [`write_csv`] (or, without the study line, by an older armlab).
pub fn read_csv(path: &Path) -> Result<ResultsFile> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "reading results", e))?;
    let mut lines = text.lines().enumerate().peekable();
    let header = match lines.peek() {
        Some((_, l)) if l.starts_with(STUDY_LINE) => {
            let h: FileHeader = serde_json::from_str(&l[STUDY_LINE.len()..]).map_err(|e| {
                Error::param("csv", format!("{}:1", path.display()), format!("the study line is not one this armlab reads: {e}"))
            })?;
            if !h.shard.iter().chain(&h.missing_shards).all(Shard::is_valid) {
                return Err(Error::param("csv", format!("{}:1", path.display()), "the study line names a shard outside 1 <= K <= N"));
            }
            lines.next();
            Some(h)
        }
        _ => None,
    };
    match lines.next() {
        Some((_, l)) if l == CSV_HEADER => {}
        _ => return Err(Error::param("csv", path.display(), "not an armlab sweep CSV (header differs)")),
    }
    let rows = lines
        .filter(|(_, l)| !l.is_empty())
        .map(|(i, l)| Row::from_csv(l, &format!("{}:{}", path.display(), i + 1)))
        .collect::<Result<_>>()?;
    Ok(ResultsFile { header, rows })
}
