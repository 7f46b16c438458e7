//! The offline stage (CONTROL.md section 6): episodes of the paper's task on the true plant,
//! under NNSMC whose network takes one SGD step per control step on the measured gap
//! `zeta_k = (q'_{k+1} - q'_k)/dt - f_n(x_k) - g_n(x_k) u_k` (backpropagation, section 3.2),
//! then a versioned weights file that records what produced it.
//!
//! Training episodes draw their disturbance from seeds `seed_base + episode`, disjoint from
//! evaluation seeds (which must stay below `seed_base`), so no evaluation run has been seen in
//! training.

use crate::controller::nn::{Network, HIDDEN, INPUTS};
use crate::controller::NnSmc;
use crate::error::{Error, Result};
use crate::run::{run_arm, LogOptions};
use crate::scenario::Scenario;
use crate::urdf::{hex, ArmDescription};
use sha2::{Digest, Sha256};
use std::path::Path;

/// Format tag and version of weights files.
pub const WEIGHTS_FORMAT: &str = "armlab-weights";
pub const WEIGHTS_VERSION: u32 = 1;

/// Settings of the offline stage.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainingConfig {
    /// Training episodes (each a full run of the task).
    pub episodes: usize,
    /// SGD learning rate.
    pub learning_rate: f64,
    /// Seed of the initial weights.
    pub init_seed: u64,
    /// Standard deviations of the initial Wj and Wk.
    pub init_std_wj: f64,
    pub init_std_wk: f64,
    /// Episode e uses disturbance seed `seed_base + e`; evaluation seeds must be below it.
    pub seed_base: u64,
}

impl Default for TrainingConfig {
    fn default() -> Self {
        TrainingConfig {
            episodes: 5,
            learning_rate: 0.002,
            init_seed: 0,
            init_std_wj: 0.5,
            init_std_wk: 0.1,
            seed_base: 1_000_000,
        }
    }
}

impl TrainingConfig {
    /// Checks the domains.
    pub fn validate(&self) -> Result<()> {
        if self.episodes == 0 || self.episodes > 10_000 {
            return Err(Error::param("training.episodes", self.episodes, "must be between 1 and 10000"));
        }
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0) {
            return Err(Error::param("training.learning_rate", self.learning_rate, "must be > 0"));
        }
        for (f, v) in [("training.init_std_wj", self.init_std_wj), ("training.init_std_wk", self.init_std_wk)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::param(f, v, "must be >= 0"));
            }
        }
        Ok(())
    }
}

/// What produced a weights file.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Provenance {
    pub urdf: String,
    pub urdf_sha256: String,
    pub plant: String,
    pub armlab_version: String,
    pub training: TrainingConfig,
    pub episode_seeds: Vec<u64>,
    /// Mean of |zeta_hat - zeta|^2 over each episode ((rad/s^2)^2).
    pub loss_per_episode: Vec<f64>,
    pub dt: f64,
    pub duration: f64,
    pub disturbance: f64,
    /// True when training was interrupted: fewer episodes than configured were completed.
    #[serde(default)]
    pub partial: bool,
}

/// A weights file: the network and its provenance.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WeightsFile {
    pub format: String,
    pub version: u32,
    /// Input names, in order.
    pub inputs: Vec<String>,
    pub hidden: usize,
    /// `Wj` as rows (inputs x hidden).
    pub wj: Vec<Vec<f64>>,
    /// `Wk` as rows (hidden x outputs).
    pub wk: Vec<Vec<f64>>,
    pub provenance: Provenance,
}

impl WeightsFile {
    /// Wraps a trained network.
    pub fn new(net: &Network, provenance: Provenance) -> Self {
        WeightsFile {
            format: WEIGHTS_FORMAT.into(),
            version: WEIGHTS_VERSION,
            inputs: ["q1", "q1_dot", "q2", "q2_dot", "bias"].map(String::from).to_vec(),
            hidden: HIDDEN,
            wj: net.wj.row_iter().map(|r| r.iter().copied().collect()).collect(),
            wk: net.wk.row_iter().map(|r| r.iter().copied().collect()).collect(),
            provenance,
        }
    }

    /// The network, after checking format, version, shapes and finiteness; `file` names the
    /// source in errors.
    pub fn network(&self, file: &str) -> Result<Network> {
        let bad = |reason: String| Error::Weights {
            file: file.to_string(),
            reason,
        };
        if self.format != WEIGHTS_FORMAT {
            return Err(bad(format!("format is '{}', expected '{WEIGHTS_FORMAT}'", self.format)));
        }
        if self.version != WEIGHTS_VERSION {
            return Err(bad(format!("version {} is not supported (this armlab reads version {WEIGHTS_VERSION})", self.version)));
        }
        let shape = |name: &str, m: &[Vec<f64>], rows: usize, cols: usize| -> Result<Vec<f64>> {
            if m.len() != rows || m.iter().any(|r| r.len() != cols) {
                let got: Vec<usize> = m.iter().map(Vec::len).collect();
                return Err(bad(format!("{name} must be {rows}x{cols}, got {} rows of lengths {got:?}", m.len())));
            }
            if let Some(v) = m.iter().flatten().find(|v| !v.is_finite()) {
                return Err(bad(format!("{name} holds a non-finite value ({v})")));
            }
            Ok(m.iter().flatten().copied().collect())
        };
        let wj = shape("wj", &self.wj, INPUTS, HIDDEN)?;
        let wk = shape("wk", &self.wk, HIDDEN, 2)?;
        Ok(Network {
            wj: nalgebra::SMatrix::from_row_slice(&wj),
            wk: nalgebra::SMatrix::from_row_slice(&wk),
        })
    }

    /// Reads a weights file (any problem is an [`Error::Weights`] or [`Error::Io`] naming it).
    pub fn load(path: &Path) -> Result<(Self, Network)> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "reading weights", e))?;
        let file = path.display().to_string();
        let w: WeightsFile = serde_json::from_str(&text).map_err(|e| Error::Weights {
            file: file.clone(),
            reason: format!("not a valid weights JSON: {e}"),
        })?;
        let net = w.network(&file)?;
        Ok((w, net))
    }

    /// Writes the file (pretty JSON); refuses to overwrite unless `force`.
    pub fn save(&self, path: &Path, force: bool) -> Result<()> {
        crate::log::check_output_path(path, force)?;
        let text = serde_json::to_string_pretty(self).map_err(|e| Error::Weights {
            file: path.display().to_string(),
            reason: e.to_string(),
        })?;
        std::fs::write(path, text + "\n").map_err(|e| Error::io(path, "writing weights", e))
    }

    /// SHA-256 of the weights' canonical JSON, for reports.
    pub fn hash(&self) -> String {
        hex(&Sha256::digest(serde_json::to_string(self).unwrap_or_default().as_bytes()))
    }

    /// The network these weights were trained from (before any episode), from the provenance.
    pub fn initial_network(&self) -> Network {
        crate::run::untrained_network(&self.provenance.training)
    }

    /// Refuses evaluation `seeds` that were used as training episode seeds of this file
    /// (`file` names it): an evaluation run must not have been seen in training.
    pub fn check_disjoint(&self, seeds: &[u64], file: &str) -> Result<()> {
        match seeds.iter().find(|k| self.provenance.episode_seeds.contains(k)) {
            Some(k) => Err(Error::param(
                "seed",
                k,
                format!("{file} was trained on episode seeds {:?}; evaluation seeds must be disjoint from them", self.provenance.episode_seeds),
            )),
            None => Ok(()),
        }
    }

    /// A warning if these weights were trained on another arm than `arm`.
    pub fn mismatch_warning(&self, arm: &ArmDescription) -> Option<String> {
        (self.provenance.urdf_sha256 != arm.hash()).then(|| {
            format!(
                "weights were trained on {} (sha256 {}), not on {} (sha256 {})",
                self.provenance.urdf,
                &self.provenance.urdf_sha256[..12.min(self.provenance.urdf_sha256.len())],
                arm.source,
                &arm.hash()[..12]
            )
        })
    }
}

/// Runs the offline stage on scenario `s`'s arm and plant. `progress(episode, loss)` is called
/// after each episode.
pub fn train(s: &Scenario, cfg: &TrainingConfig, progress: &mut dyn FnMut(usize, f64)) -> Result<WeightsFile> {
    cfg.validate()?;
    s.validate()?;
    let arm = ArmDescription::from_file(&s.urdf)?;
    // The one definition of the initial weights, which `annsmc-untrained` also uses.
    let net = crate::run::untrained_network(cfg);
    let mut ctl = NnSmc::learning(s.nominal, s.gains, net, cfg.learning_rate, s.dt);
    let mut seeds = Vec::with_capacity(cfg.episodes);
    let mut losses = Vec::with_capacity(cfg.episodes);
    for episode in 0..cfg.episodes {
        let seed = cfg.seed_base + episode as u64;
        let ep = Scenario { seed, ..s.clone() };
        let out = run_arm(&ep, &arm, &mut ctl, &LogOptions::default())?;
        if out.report.status == "interrupted" {
            if episode == 0 {
                return Err(Error::Interrupted { t: out.report.steps as f64 * s.dt, step: out.report.steps });
            }
            // Keep the episodes that completed; the file says it is partial.
            break;
        }
        if let Some(f) = &out.report.failure {
            return Err(Error::Diverged {
                t: out.tape.records.last().map_or(0.0, |r| r.t),
                step: out.report.steps,
                what: format!("training episode {episode} (seed {seed}): {f}"),
            });
        }
        if !ctl.network().is_finite() {
            return Err(Error::param("training.learning_rate", cfg.learning_rate, "training produced non-finite weights; lower it"));
        }
        let loss = ctl.take_loss();
        ctl.commit();
        seeds.push(seed);
        losses.push(loss);
        progress(episode, loss);
    }
    let partial = losses.len() < cfg.episodes;
    let provenance = Provenance {
        partial,
        urdf: arm.source.clone(),
        urdf_sha256: arm.hash(),
        plant: s.plant.as_str().into(),
        armlab_version: env!("CARGO_PKG_VERSION").into(),
        training: *cfg,
        episode_seeds: seeds,
        loss_per_episode: losses,
        dt: s.dt,
        duration: s.duration,
        disturbance: s.disturbance,
    };
    Ok(WeightsFile::new(ctl.network(), provenance))
}
