//! The identity of a study (its fingerprint) and its fixed work list. Plants are identified by
//! content: they are ordered by the SHA-256 of their URDF text, then by path, so the work list
//! does not depend on the order of `--urdfs` nor on the locale a shell sorted `urdf/*.urdf`
//! in. Controllers and seeds are put in a canonical order too. Every results file records the
//! fingerprint, so that shards of different studies are never merged. (Bookkeeping; no paper
//! equation.)

use crate::error::{Error, Result};
use crate::scenario::{ControllerKind, Scenario};
use crate::arm::Arm;
use crate::arm::hex;
use sha2::{Digest, Sha256};
use std::path::PathBuf;

/// One work item.
#[derive(Debug, Clone, PartialEq)]
pub struct Item {
    pub index: usize,
    pub urdf: PathBuf,
    pub urdf_sha256: String,
    pub controller: ControllerKind,
    pub seed: u64,
}

/// One plant of a study: the SHA-256 of its URDF text and the path it was read from.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plant {
    pub sha256: String,
    pub urdf: String,
}

/// Everything that determines a study's rows: the fingerprint every results file carries.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Study {
    pub armlab_version: String,
    /// The build: a hash of the source armlab was built from (`build.rs`), so that shards of
    /// two builds of the same version are not one study. Required: a results file written
    /// before it existed is refused, not read with a default.
    pub armlab_build: String,
    /// In work order: by URDF hash, then path.
    pub plants: Vec<Plant>,
    /// In canonical order (that of [`ControllerKind::ALL`]).
    pub controllers: Vec<ControllerKind>,
    /// Evaluation seeds, ascending.
    pub seeds: Vec<u64>,
    /// The resolved base scenario; `urdf`, `controller` and `seed` (set per run) are blanked,
    /// and `weights` too (a sweep trains or finds its own, by hash).
    pub scenario: Scenario,
}

/// Position of a controller in the canonical order.
fn rank(c: ControllerKind) -> (usize, &'static str) {
    (ControllerKind::ALL.iter().position(|&k| k == c).unwrap_or(usize::MAX), c.as_str())
}

impl Study {
    /// The study of `base` over these plants, controllers and seeds (in any order; a path given
    /// twice counts once), with the plants read and validated, in work order.
    pub fn new(base: &Scenario, urdfs: &[PathBuf], controllers: &[ControllerKind], seeds: &[u64]) -> Result<(Study, Vec<Arm>)> {
        if urdfs.is_empty() || controllers.is_empty() || seeds.is_empty() {
            return Err(Error::param("sweep", "empty", "need at least one URDF, one controller and one seed"));
        }
        let mut arms: Vec<(String, Arm)> = Vec::new();
        for u in urdfs {
            let arm = Arm::load_rooted(u, base.root.as_deref(), base.tip.as_deref(), &base.locks)?;
            if !arms.iter().any(|(_, a)| a.source == arm.source) {
                arms.push((arm.hash(), arm));
            }
        }
        arms.sort_by(|(ha, a), (hb, b)| (ha, &a.source).cmp(&(hb, &b.source)));
        if let Some(w) = arms.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(Error::param(
                "urdfs",
                format!("{} {}", w[0].1.source, w[1].1.source),
                format!("the two files have the same content (sha256 {}): a plant is listed twice", &w[0].0[..12]),
            ));
        }
        let mut controllers = controllers.to_vec();
        controllers.sort_by_key(|&c| rank(c));
        controllers.dedup();
        let mut seeds = seeds.to_vec();
        seeds.sort_unstable();
        seeds.dedup();
        let study = Study {
            armlab_version: env!("CARGO_PKG_VERSION").into(),
            armlab_build: env!("ARMLAB_BUILD").into(),
            plants: arms.iter().map(|(h, a)| Plant { sha256: h.clone(), urdf: a.source.clone() }).collect(),
            controllers,
            seeds,
            scenario: Scenario { urdf: PathBuf::new(), controller: ControllerKind::default(), seed: 0, weights: None, ..base.clone() },
        };
        Ok((study, arms.into_iter().map(|(_, a)| a).collect()))
    }

    /// Every item of the study in its fixed order (plant-major, then controller, then seed).
    pub fn items(&self) -> Vec<Item> {
        let mut out = Vec::new();
        for p in &self.plants {
            for &controller in &self.controllers {
                for &seed in &self.seeds {
                    out.push(Item { index: out.len(), urdf: PathBuf::from(&p.urdf), urdf_sha256: p.sha256.clone(), controller, seed });
                }
            }
        }
        out
    }

    /// Number of runs.
    pub fn len(&self) -> usize {
        self.plants.len() * self.controllers.len() * self.seeds.len()
    }

    /// Whether the study has no run.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// A short identifier: the first 16 hex digits of the SHA-256 of the fingerprint's JSON.
    pub fn id(&self) -> String {
        let json = serde_json::to_string(self).unwrap_or_default();
        hex(&Sha256::digest(json.as_bytes()))[..16].to_string()
    }

    /// The fields in which `other` differs from this study (`scenario.<field>` for the scenario).
    pub fn differences(&self, other: &Study) -> Vec<String> {
        let mut out = Vec::new();
        if self.armlab_version != other.armlab_version {
            out.push(format!("armlab_version ({} vs {})", self.armlab_version, other.armlab_version));
        }
        if self.armlab_build != other.armlab_build {
            out.push(format!("armlab_build ({} vs {}: another build of armlab)", self.armlab_build, other.armlab_build));
        }
        if self.plants != other.plants {
            out.push("plants".into());
        }
        if self.controllers != other.controllers {
            out.push("controllers".into());
        }
        if self.seeds != other.seeds {
            out.push("seeds".into());
        }
        let (a, b) = (serde_json::to_value(&self.scenario).ok(), serde_json::to_value(&other.scenario).ok());
        if let (Some(serde_json::Value::Object(a)), Some(serde_json::Value::Object(b))) = (&a, &b) {
            out.extend(a.iter().filter(|(k, v)| b.get(*k) != Some(*v)).map(|(k, _)| format!("scenario.{k}")));
        } else if self.scenario != other.scenario {
            out.push("scenario".into());
        }
        out
    }
}
