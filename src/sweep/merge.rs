//! Merging the shard files of one study into the whole: the rows of every shard, in work order,
//! exactly the unsharded result. Refused, with the files named: a results file without its study file,
//! shards of different studies or shard counts, a shard present twice with different rows, rows
//! that are not the shard's work items, and (unless partial merges are allowed) missing shards,
//! missing runs or interrupted runs (a task stopped by its time limit). (Bookkeeping; no paper
//! equation.)

use super::file::{csv_name, read_csv, Row};
use super::shard::Shard;
use super::study::Study;
use crate::error::{Error, Result};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The result of a merge.
#[derive(Debug, Clone, PartialEq)]
pub struct Merged {
    pub study: Study,
    /// N of the shards' K/N.
    pub shard_count: usize,
    /// The rows found, by index.
    pub rows: Vec<Row>,
    /// Shards to rerun: no file was given, or its file lacks runs or holds interrupted ones
    /// (whose rows are left out). Empty unless partial merges are allowed.
    pub missing_shards: Vec<Shard>,
    /// The shard files read.
    pub files: Vec<PathBuf>,
}

impl Merged {
    /// Whether every run of the study has its row.
    pub fn complete(&self) -> bool {
        self.rows.len() == self.study.len()
    }
}

fn is_shard_name(name: &str) -> bool {
    name.strip_prefix("runs-shard-")
        .and_then(|r| r.strip_suffix(".csv"))
        .and_then(|r| r.split_once("-of-"))
        .is_some_and(|(k, n)| k.parse::<usize>().is_ok() && n.parse::<usize>().is_ok())
}

/// The shard files named by `inputs`: files as given, directories by their
/// `runs-shard-K-of-N.csv` files.
pub fn shard_files(inputs: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for p in inputs {
        if p.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(|e| Error::io(p, "listing", e))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.file_name().and_then(|n| n.to_str()).is_some_and(is_shard_name))
                .collect();
            found.sort();
            if found.is_empty() {
                return Err(Error::param("merge", p.display(), "directory holds no runs-shard-K-of-N.csv"));
            }
            files.extend(found);
        } else {
            files.push(p.clone());
        }
    }
    if files.is_empty() {
        return Err(Error::param("merge", "none", "no shard file given"));
    }
    Ok(files)
}

/// Checks that `rows` of file `f` are exactly work items of `shard` of `study`, each once.
fn check_rows(f: &Path, rows: &[Row], study: &Study, shard: Shard) -> Result<()> {
    let items = study.items();
    let mut seen = BTreeSet::new();
    for r in rows {
        let bad = |why: String| Err(Error::param("merge", f.display(), format!("run {}: {why}", r.index)));
        let Some(item) = items.get(r.index) else {
            return bad(format!("the study has only {} runs", items.len()));
        };
        if !shard.owns(r.index) {
            return bad(format!("does not belong to shard {}/{}", shard.k, shard.n));
        }
        if r.urdf_sha256 != item.urdf_sha256 || r.arm != study.plants[item.plant].label() || r.controller != item.controller.as_str() || r.seed != item.seed {
            return bad(format!(
                "is {} (arm {}) {} seed {} in the file but {} (arm {}) {} seed {} in the study",
                r.urdf,
                r.arm,
                r.controller,
                r.seed,
                item.urdf.display(),
                study.plants[item.plant].label(),
                item.controller.as_str(),
                item.seed
            ));
        }
        if !seen.insert(r.index) {
            return bad("appears twice".into());
        }
    }
    Ok(())
}

/// Merges the shard files named by `inputs` (files, or directories of shard files). Without
/// `allow_partial`, every shard of the study must be there, whole.
pub fn merge(inputs: &[PathBuf], allow_partial: bool) -> Result<Merged> {
    let files = shard_files(inputs)?;
    let mut reference: Option<(PathBuf, Study, usize)> = None;
    let mut shards: BTreeMap<usize, (PathBuf, Vec<Row>)> = BTreeMap::new();
    for f in &files {
        let file = read_csv(f)?;
        let Some(h) = file.header else {
            return Err(Error::param("merge", f.display(), format!("has no study file ({}) beside it: not a shard file of this armlab; rerun that shard", super::file::study_path(f).display())));
        };
        if !h.missing_shards.is_empty() {
            return Err(Error::param("merge", f.display(), "is a partial merge, not a shard: merge the shard files themselves"));
        }
        let shard = h.shard.unwrap_or(Shard::ALL);
        match &reference {
            None => reference = Some((f.clone(), h.study.clone(), shard.n)),
            Some((f0, s0, n0)) => {
                if *s0 != h.study {
                    return Err(Error::param(
                        "merge",
                        f.display(),
                        format!(
                            "is a shard of another study than {} (study {} vs {}; they differ in: {}): shards of different studies are never mixed",
                            f0.display(),
                            h.study.id(),
                            s0.id(),
                            s0.differences(&h.study).join(", ")
                        ),
                    ));
                }
                if shard.n != *n0 {
                    return Err(Error::param("merge", f.display(), format!("is shard {}/{} but {} is one of {n0} shards: different shard counts", shard.k, shard.n, f0.display())));
                }
            }
        }
        check_rows(f, &file.rows, &h.study, shard)?;
        match shards.get(&shard.k) {
            Some((f0, rows0)) if *rows0 != file.rows => {
                let at = rows0.iter().zip(&file.rows).find(|(a, b)| a != b).map_or_else(|| "a different number of runs".to_string(), |(a, _)| format!("run {}", a.index));
                return Err(Error::param("merge", f.display(), format!("shard {}/{} is also in {} with different rows (they differ at {at})", shard.k, shard.n, f0.display())));
            }
            Some(_) => {} // The same shard twice (a copy): counted once.
            None => {
                shards.insert(shard.k, (f.clone(), file.rows));
            }
        }
    }
    let Some((_, study, n)) = reference else {
        return Err(Error::param("merge", "none", "no shard file given"));
    };
    let mut missing_shards: Vec<Shard> = (1..=n).filter(|k| !shards.contains_key(k)).map(|k| Shard { k, n }).collect();
    if !allow_partial && !missing_shards.is_empty() {
        let ks: Vec<String> = missing_shards.iter().map(|s| format!("{}/{}", s.k, s.n)).collect();
        let names: Vec<String> = missing_shards.iter().map(|&s| csv_name(s)).collect();
        let idx: Vec<String> = missing_shards.iter().map(|s| (s.k - 1).to_string()).collect();
        return Err(Error::param(
            "merge",
            inputs.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(" "),
            format!(
                "missing {} of {n} shards: {} (files {}; --shard-index {} of --shard-count {n}); rerun them, or pass --allow-partial to merge what is there",
                ks.len(),
                ks.join(", "),
                names.join(", "),
                idx.join(", ")
            ),
        ));
    }
    // A shard file that lacks runs, or holds interrupted ones (a task stopped by its time
    // limit writes those), is a shard to rerun.
    let items = study.items();
    for (&k, (f, rows)) in shards.iter_mut() {
        let want = items.iter().filter(|i| Shard { k, n }.owns(i.index)).count();
        let interrupted = rows.iter().filter(|r| r.status == "interrupted").count();
        if rows.len() == want && interrupted == 0 {
            continue;
        }
        if !allow_partial {
            let what = if interrupted > 0 { format!("holds {interrupted} interrupted run(s)") } else { format!("holds {} of the {want} runs", rows.len()) };
            return Err(Error::param(
                "merge",
                f.display(),
                format!("{what} of shard {k}/{n}; rerun that shard (--shard-index {} of --shard-count {n}), or pass --allow-partial", k - 1),
            ));
        }
        rows.retain(|r| r.status != "interrupted");
        missing_shards.push(Shard { k, n });
    }
    missing_shards.sort_by_key(|s| s.k);
    let mut rows: Vec<Row> = shards.into_values().flat_map(|(_, r)| r).collect();
    rows.sort_by_key(|r| r.index);
    Ok(Merged { study, shard_count: n, rows, missing_shards, files })
}
