//! Where a single run's files go when the user does not say (`armlab run`), checked before any
//! work starts, and the network a neural controller needs, trained first when none is given.
//!
//! - The log: `runs/<controller>-seed<k>.mcap` on the paper's arm (where the comparison,
//!   `cargo run --release`, also writes its logs), `runs/<arm>-<controller>-seed<k>.mcap` on
//!   any other (`<arm>` the URDF's file stem, so that two arms' runs do not collide), never
//!   overwritten without `force`, the default path included.
//! - The weights trained for the run: beside the metrics file (`m.json` -> `m.weights.json`),
//!   else beside the log, else `runs/[<arm>-]<controller>-seed<k>.weights.json`: never into the working
//!   directory, where the next run would find a file it refuses to overwrite.

use crate::error::{Error, Result};
use crate::log::check_output_path;
use crate::scenario::Scenario;
use crate::weights::WeightsFile;
use std::path::{Path, PathBuf};

/// The folder of the default outputs.
pub const RUNS_DIR: &str = "runs";

/// The files of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutputs {
    /// The MCAP log (`None`: no log).
    pub mcap: Option<PathBuf>,
    /// The metrics JSON, if asked for.
    pub metrics: Option<PathBuf>,
    /// Overwrite existing files.
    pub force: bool,
}

/// The default log of a run of `s`.
pub fn default_log(s: &Scenario) -> PathBuf {
    Path::new(RUNS_DIR).join(format!("{}.mcap", default_stem(s)))
}

/// `<controller>-seed<k>` on the paper's arm (the default URDF's file name), else
/// `<arm>-<controller>-seed<k>` with the URDF's file stem.
fn default_stem(s: &Scenario) -> String {
    let run = format!("{}-seed{}", s.controller.as_str(), s.seed);
    let paper = Scenario::default().urdf;
    match s.urdf.file_stem() {
        Some(stem) if Some(stem) != paper.file_stem() => format!("{}-{run}", stem.to_string_lossy()),
        _ => run,
    }
}

impl RunOutputs {
    /// The run's files: `log` (else the default, unless `no_log`) and `metrics`, every one
    /// checked writable (and not there already unless `force`) before the run; the default
    /// log's folder is created.
    pub fn resolve(s: &Scenario, log: Option<&Path>, no_log: bool, metrics: Option<&Path>, force: bool) -> Result<Self> {
        let mcap = match (log, no_log) {
            (_, true) => None,
            (Some(p), false) => Some(p.to_path_buf()),
            (None, false) => {
                std::fs::create_dir_all(RUNS_DIR).map_err(|e| Error::io(Path::new(RUNS_DIR), "creating the default output folder", e))?;
                let p = default_log(s);
                if p.exists() && !force {
                    return Err(Error::param(
                        "out",
                        p.display(),
                        "the default log path exists (perhaps the comparison's log): pass --out FILE for another, or --force to overwrite",
                    ));
                }
                Some(p)
            }
        };
        for p in mcap.as_deref().into_iter().chain(metrics) {
            check_output_path(p, force)?;
        }
        Ok(RunOutputs { mcap, metrics: metrics.map(Path::to_path_buf), force })
    }

    /// Where the weights trained for this run go (see the module's note).
    pub fn weights(&self, s: &Scenario) -> PathBuf {
        match (&self.metrics, &self.mcap) {
            (Some(m), _) => m.with_extension("weights.json"),
            (None, Some(log)) => log.with_extension("weights.json"),
            (None, None) => Path::new(RUNS_DIR).join(format!("{}.weights.json", default_stem(s))),
        }
    }

    /// When `s`'s controller needs a network and `s` names none: trains one on `setup` (`s`
    /// resolved; `progress(episode, loss)` after each episode), writes it to
    /// [`RunOutputs::weights`] and points `s` at it; returns that path. Nothing otherwise.
    pub fn ensure_weights(&self, setup: &crate::run::Setup, s: &mut Scenario, progress: &mut dyn FnMut(usize, f64)) -> Result<Option<PathBuf>> {
        if !s.controller.needs_weights() || s.weights.is_some() {
            return Ok(None);
        }
        let path = self.weights(s);
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "creating the weights' folder", e))?;
        }
        check_output_path(&path, self.force)?;
        let w: WeightsFile = crate::train::train_setup(setup, progress)?;
        w.save(&path, self.force)?;
        s.weights = Some(path.clone());
        Ok(Some(path))
    }
}
