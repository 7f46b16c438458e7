//! Weights files: a trained network and the provenance of its training (which arm, plant,
//! settings, episode seeds and losses), versioned and checked on load. Both the offline stage
//! (`train`, which writes them) and a run (`run`, which reads them) use this module; neither
//! imports the other for it.

use crate::arm::Arm;
use crate::controller::nn::{input_len, Network};
use crate::error::{Error, Result};
use crate::scenario::TrainingConfig;
use crate::arm::hex;
use sha2::{Digest, Sha256};
use std::path::Path;

/// The network before any training episode under `t`, for an arm of `n` joints (what
/// `annsmc-untrained` starts from).
pub fn untrained_network(n: usize, t: &TrainingConfig) -> Result<Network> {
    Network::random(n, t.init_seed, t.init_std_wj, t.init_std_wk, t.hidden_for(n))
}

/// Format tag and version of weights files.
pub const WEIGHTS_FORMAT: &str = "armlab-weights";
pub const WEIGHTS_VERSION: u32 = 1;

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
    pub disturbance: crate::joints::PerJoint,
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
        let mut inputs: Vec<String> = (1..=net.dof()).flat_map(|i| [format!("q{i}"), format!("q{i}_dot")]).collect();
        inputs.push("bias".into());
        WeightsFile {
            format: WEIGHTS_FORMAT.into(),
            version: WEIGHTS_VERSION,
            inputs,
            hidden: net.hidden_len(),
            wj: net.wj.row_iter().map(|r| r.iter().copied().collect()).collect(),
            wk: net.wk.row_iter().map(|r| r.iter().copied().collect()).collect(),
            provenance,
        }
    }

    /// The network for an arm of `n` joints, after checking format, version, shapes and
    /// finiteness; `file` names the source in errors.
    pub fn network(&self, file: &str, n: usize) -> Result<Network> {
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
        if self.hidden == 0 || self.hidden > crate::controller::nn::MAX_HIDDEN {
            return Err(bad(format!("hidden = {} is outside 1..={}", self.hidden, crate::controller::nn::MAX_HIDDEN)));
        }
        if self.wj.len() != input_len(n) {
            return Err(bad(format!(
                "the network takes {} inputs ({} joints), this arm has {n} joints ({} inputs)",
                self.wj.len(),
                self.wj.len().saturating_sub(1) / 2,
                input_len(n)
            )));
        }
        let wj = shape("wj", &self.wj, input_len(n), self.hidden)?;
        let wk = shape("wk", &self.wk, self.hidden, n)?;
        Network::from_weights(
            n,
            nalgebra::DMatrix::from_row_slice(input_len(n), self.hidden, &wj),
            nalgebra::DMatrix::from_row_slice(self.hidden, n, &wk),
        )
        .map_err(|e| bad(e.to_string()))
    }

    /// Reads a weights file for an arm of `n` joints (any problem is an [`Error::Weights`] or
    /// [`Error::Io`] naming it).
    pub fn load(path: &Path, n: usize) -> Result<(Self, Network)> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "reading weights", e))?;
        let file = path.display().to_string();
        let w: WeightsFile = serde_json::from_str(&text).map_err(|e| Error::Weights {
            file: file.clone(),
            reason: format!("not a valid weights JSON: {e}"),
        })?;
        let net = w.network(&file, n)?;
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
    pub fn initial_network(&self, n: usize) -> Result<Network> {
        Network::random(
            n,
            self.provenance.training.init_seed,
            self.provenance.training.init_std_wj,
            self.provenance.training.init_std_wk,
            self.hidden,
        )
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
    pub fn mismatch_warning(&self, arm: &Arm) -> Option<String> {
        (self.provenance.urdf_sha256 != arm.hash()).then(|| {
            format!(
                "weights were trained on {} (sha256 {}), not on {} (sha256 {})",
                self.provenance.urdf,
                crate::arm::short_hash(&self.provenance.urdf_sha256),
                arm.source,
                crate::arm::short_hash(&arm.hash())
            )
        })
    }
}

