//! The identity of an experiment: one SHA-256 over the content of everything that decides its
//! numbers (ARCHITECTURE.md, "Identity is content"). It covers the armlab build (`build.rs`'s
//! hash of the source), the bytes of every file the scenario reads for the run (the true URDF,
//! a nominal URDF, a weights file) and every value of the scenario, as resolved for its arm.
//! File paths themselves are not part of it: a URDF moved or copied keeps its identity, and a
//! URDF edited in place gets a new one. Every cache and study keys on [`of`], each on the
//! projection of the scenario it depends on: the network cache on the training scenario
//! ([`training`]), the first-run parity verdict on the probe scenario, the sweep's study on
//! each plant's resolved scenario. (Bookkeeping; no paper equation.)

use crate::arm::hex;
use crate::error::{Error, Result};
use crate::scenario::{ControllerKind, NominalSpec, Scenario};
use sha2::{Digest, Sha256};
use std::path::Path;

/// An experiment's identity.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Identity {
    /// Hex SHA-256 of [`Identity::content`].
    pub hash: String,
    /// What was hashed (JSON): the build, the files by content and the resolved values.
    pub content: String,
}

impl Identity {
    /// The first `n` hex digits (file names, study ids).
    pub fn short(&self, n: usize) -> &str {
        self.hash.get(..n).unwrap_or(&self.hash)
    }
}

/// Hex SHA-256 of a file's bytes; the error names the file and `what` was being done.
pub fn file_sha256(path: &Path, what: &'static str) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, what, e))?;
    Ok(hex(&Sha256::digest(&bytes)))
}

/// A weights file by its content: the SHA-256 of its JSON written canonically (keys sorted,
/// no white space), so that the same network saved again, or reformatted, is the same file. A
/// file that is not JSON is hashed by its bytes (reading it later says why it is refused).
fn weights_sha256(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, "reading the weights file (for the experiment's identity)", e))?;
    Ok(match serde_json::from_slice::<serde_json::Value>(&bytes) {
        Ok(v) => hex(&Sha256::digest(v.to_string().as_bytes())),
        Err(_) => hex(&Sha256::digest(&bytes)),
    })
}

/// The identity of scenario `s` (resolve it first: `run::Setup::new(..).scenario()`, so that a
/// default filled in and the same value given explicitly are one experiment). Reads the files
/// it names; a file that cannot be read is an error naming it.
pub fn of(s: &Scenario) -> Result<Identity> {
    let mut v = serde_json::to_value(s).map_err(|e| Error::param("scenario", "(value)", format!("cannot be written as JSON: {e}")))?;
    let Some(map) = v.as_object_mut() else { return Err(Error::param("scenario", "(value)", "is not a JSON object")) };
    // The files by content, not by path.
    map.insert("urdf".into(), serde_json::json!({ "sha256": file_sha256(&s.urdf, "reading the URDF (for the experiment's identity)")? }));
    if let NominalSpec::Path(p) = &s.nominal {
        map.insert("nominal".into(), serde_json::json!({ "urdf_sha256": file_sha256(p, "reading the nominal URDF (for the experiment's identity)")? }));
    }
    if let Some(w) = &s.weights {
        map.insert("weights".into(), serde_json::json!({ "sha256": weights_sha256(w)? }));
    }
    // Where meshes are searched changes only the log's 3D view, never a number.
    map.remove("package_paths");
    let content = serde_json::json!({
        "armlab": env!("CARGO_PKG_VERSION"),
        "build": env!("ARMLAB_BUILD"),
        "scenario": v,
    })
    .to_string();
    Ok(Identity { hash: hex(&Sha256::digest(content.as_bytes())), content })
}

/// The projection of a resolved scenario that decides its trained network: the run's own
/// controller, evaluation seed, weights file and log spacing blanked (training runs NNSMC on
/// its own episode seeds, `TrainingConfig::seed_base + e`, and logs nothing). Every other
/// value stays, so a change of any of them trains anew rather than risk a stale network.
pub fn training(resolved: &Scenario) -> Scenario {
    Scenario {
        controller: ControllerKind::default(),
        seed: 0,
        weights: None,
        log_every: Scenario::default().log_every,
        ..resolved.clone()
    }
}
