//! The weights cache of a study: the network of each plant (trained by the offline stage,
//! CONTROL.md section 6) stored under the hash of what determines it, so every shard of a study
//! uses the same weights. Shards that start together do not all train: the first takes an
//! exclusive lock on `weights-<key>.lock` (an OS file lock, released by the kernel if the
//! process dies), trains and stores the file; the others wait for the lock and then load it.
//! Where the file system has no locking, each shard trains (same weights, only slower).

use crate::arm::Arm;
use crate::error::{Error, Result};
use crate::scenario::Scenario;
use crate::train::{train, WeightsFile};
use std::path::Path;

/// What determines trained weights: the [`crate::identity`] of the training projection of
/// `s` resolved for `arm` (the build, the URDF's and a nominal URDF's bytes, every resolved
/// value but the run's controller, seed, weights file and log spacing), in 16 hex digits.
pub fn training_key(arm: &Arm, s: &Scenario) -> Result<String> {
    let resolved = crate::run::Setup::new(&Scenario { weights: None, ..s.clone() }, arm.clone())?.scenario();
    Ok(crate::identity::of(&crate::identity::training(&resolved))?.short(16).to_string())
}

/// Where the weights come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// Trained by this call.
    Trained,
    /// Read from the cache (stored earlier, or by another shard while this one waited).
    Cached,
}

/// The cache file of the network trained for `s` on `arm`: named by its training key.
pub fn weights_path(cache_dir: &Path, arm: &Arm, s: &Scenario) -> Result<std::path::PathBuf> {
    Ok(cache_dir.join(format!("weights-{}.json", training_key(arm, s)?)))
}

/// Loads cached weights, refused when their recorded episode seeds meet the evaluation `seeds`
/// (the executor refuses each run on a training seed; refused here first, before any run).
fn load_disjoint(path: &Path, seeds: &[u64]) -> Result<WeightsFile> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "reading weights", e))?;
    let file: WeightsFile = serde_json::from_str(&text)
        .map_err(|e| Error::Weights { file: path.display().to_string(), reason: format!("not a valid weights JSON: {e}") })?;
    file.check_disjoint(seeds, &path.display().to_string())?;
    Ok(file)
}

/// Trained weights for `arm` (read from `arm_path`) under `s`, from `cache_dir` when present,
/// else trained and stored, with at most one trainer per network at a time across processes;
/// refused when their recorded episode seeds meet the evaluation `seeds`. `progress(episode,
/// loss)` after each training episode (never called for cached weights).
pub fn weights(arm_path: &Path, arm: &Arm, s: &Scenario, cache_dir: &Path, seeds: &[u64], progress: &mut dyn FnMut(usize, f64)) -> Result<(WeightsFile, Source)> {
    let path = weights_path(cache_dir, arm, s)?;
    if path.is_file() {
        return Ok((load_disjoint(&path, seeds)?, Source::Cached));
    }
    std::fs::create_dir_all(cache_dir).map_err(|e| Error::io(cache_dir, "creating cache", e))?;
    let lock_path = path.with_extension("lock");
    let lock = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&lock_path)
        .map_err(|e| Error::io(&lock_path, "opening the weights lock", e))?;
    let locked = loop {
        match lock.try_lock() {
            Ok(()) => break true,
            Err(std::fs::TryLockError::WouldBlock) => {
                if crate::interrupt::requested() {
                    return Err(Error::InterruptedEarly { what: format!("the network for {} was trained (this shard was waiting for another's training)", arm.source) });
                }
                std::thread::sleep(std::time::Duration::from_millis(100));
            }
            // No locking on this file system: train without it (the rename below stays safe).
            Err(std::fs::TryLockError::Error(_)) => break false,
        }
    };
    // Another shard may have stored the weights while this one waited.
    if path.is_file() {
        return Ok((load_disjoint(&path, seeds)?, Source::Cached));
    }
    let sc = Scenario { urdf: arm_path.to_path_buf(), ..s.clone() };
    let w = train(&sc, progress)?;
    if w.provenance.partial {
        // Interrupted: weights of fewer episodes must not be cached as the study's.
        let n = w.provenance.loss_per_episode.len();
        let what = format!("the network for {} was trained ({n} of {} episodes; partial weights are not cached)", arm.source, s.training.episodes);
        return Err(Error::InterruptedEarly { what });
    }
    w.check_disjoint(seeds, &path.display().to_string())?;
    // Write-then-rename so a concurrent reader on a shared disk never reads half a file.
    let tmp = path.with_extension(format!("tmp{}", std::process::id()));
    w.save(&tmp, true)?;
    std::fs::rename(&tmp, &path).map_err(|e| Error::io(&path, "storing weights", e))?;
    if locked {
        // Safe while holding the lock: a waiter on the old lock file finds the weights stored.
        std::fs::remove_file(&lock_path).ok();
    }
    drop(lock);
    Ok((w, Source::Trained))
}

/// Trained weights for `arm_path` under `s`, from `cache_dir` when present, else trained and
/// stored (see [`weights`]); refused when trained on any of the evaluation `seeds`.
pub fn cached_weights(arm_path: &Path, s: &Scenario, cache_dir: &Path, seeds: &[u64]) -> Result<WeightsFile> {
    let arm = Arm::load_rooted(arm_path, s.root.as_deref(), s.tip.as_deref(), &s.locks)?;
    Ok(weights(arm_path, &arm, s, cache_dir, seeds, &mut |_, _| {})?.0)
}
