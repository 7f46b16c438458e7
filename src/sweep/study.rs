//! The identity of a study (its fingerprint) and its fixed work list. Plants are identified by
//! content (each records its experiment's [`crate::identity`], so a nominal URDF edited in place
//! is another study): they are ordered by the SHA-256 of their URDF text, then by path, so the work list
//! does not depend on the order of `--urdfs` nor on the locale a shell sorted `urdf/*.urdf`
//! in. Controllers and seeds are put in a canonical order too. Every results file records the
//! fingerprint, so that shards of different studies are never merged. (Bookkeeping; no paper
//! equation.)

use crate::error::{Error, Result};
use crate::scenario::{ControllerKind, Scenario};
use crate::arm::Arm;
use crate::arm::hex;
use super::arms::{ArmEntry, ArmOptions};
use sha2::{Digest, Sha256};
use std::path::PathBuf;

/// One work item.
#[derive(Debug, Clone, PartialEq)]
pub struct Item {
    pub index: usize,
    /// Its plant, by position in [`Study::plants`].
    pub plant: usize,
    pub urdf: PathBuf,
    pub urdf_sha256: String,
    pub controller: ControllerKind,
    pub seed: u64,
}

/// One plant of a study: the SHA-256 of its URDF text, the path it was read from, the options a
/// study file of arms gave it (none for `--urdf`: the base scenario's), and the identity of
/// its experiment ([`crate::identity`]: the URDF's and a nominal URDF's bytes, the build and
/// every resolved value but the per-run controller and seed).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plant {
    pub sha256: String,
    pub urdf: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub options: Option<ArmOptions>,
    /// Required: a results file written before it existed is refused, not read with a default.
    pub identity: String,
}

impl Plant {
    /// As the study file's entry.
    pub fn entry(&self) -> ArmEntry {
        ArmEntry { urdf: PathBuf::from(&self.urdf), options: self.options.clone() }
    }

    /// Its label in rows and tables.
    pub fn label(&self) -> String {
        self.entry().label()
    }

    /// The base scenario with this plant and its options.
    pub fn scenario(&self, base: &Scenario) -> Scenario {
        self.entry().scenario(base)
    }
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
    /// The study of `base` over these arms, controllers and seeds (in any order; an arm given
    /// twice counts once), with the plants read and validated, in work order.
    pub fn new(base: &Scenario, entries: &[ArmEntry], controllers: &[ControllerKind], seeds: &[u64]) -> Result<(Study, Vec<Arm>)> {
        if entries.is_empty() || controllers.is_empty() || seeds.is_empty() {
            return Err(Error::param("sweep", "empty", "need at least one URDF, one controller and one seed"));
        }
        // (hash, the options as JSON, plant, arm): the options order plants of one URDF.
        let mut arms: Vec<(String, String, Plant, Arm)> = Vec::new();
        for e in entries {
            let s = e.scenario(base);
            let arm = Arm::load_rooted(&s.urdf, s.root.as_deref(), s.tip.as_deref(), &s.locks)?;
            let options = serde_json::to_string(&e.options).unwrap_or_default();
            if !arms.iter().any(|(_, o, _, a)| a.source == arm.source && *o == options) {
                let resolved = crate::run::Setup::new(&Scenario { weights: None, ..s.clone() }, arm.clone())?.scenario();
                let identity = crate::identity::of(&crate::identity::training(&resolved))?.hash;
                let plant = Plant { sha256: arm.hash(), urdf: arm.source.clone(), options: e.options.clone(), identity };
                arms.push((arm.hash(), options, plant, arm));
            }
        }
        arms.sort_by(|(ha, oa, _, a), (hb, ob, _, b)| (ha, &a.source, oa).cmp(&(hb, &b.source, ob)));
        if let Some(w) = arms.windows(2).find(|w| w[0].0 == w[1].0 && w[0].1 == w[1].1) {
            return Err(Error::param(
                "urdfs",
                format!("{} {}", w[0].3.source, w[1].3.source),
                format!("the two files have the same content (sha256 {}) and options: a plant is listed twice", &w[0].0[..12]),
            ));
        }
        let mut labels: Vec<(String, &str)> = arms.iter().map(|(_, _, p, a)| (p.label(), a.source.as_str())).collect();
        labels.sort();
        if let Some(w) = labels.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(Error::param(
                "arms",
                &w[0].0,
                format!("two arms ({} and {}) have this label: give each a `name` in the study file", w[0].1, w[1].1),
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
            plants: arms.iter().map(|(_, _, p, _)| p.clone()).collect(),
            controllers,
            seeds,
            scenario: Scenario { urdf: PathBuf::new(), controller: ControllerKind::default(), seed: 0, weights: None, ..base.clone() },
        };
        Ok((study, arms.into_iter().map(|(_, _, _, a)| a).collect()))
    }

    /// Every item of the study in its fixed order (plant-major, then controller, then seed).
    pub fn items(&self) -> Vec<Item> {
        let mut out = Vec::new();
        for (plant, p) in self.plants.iter().enumerate() {
            for &controller in &self.controllers {
                for &seed in &self.seeds {
                    out.push(Item { index: out.len(), plant, urdf: PathBuf::from(&p.urdf), urdf_sha256: p.sha256.clone(), controller, seed });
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
            let paths = |s: &Study| s.plants.iter().map(|p| (p.urdf.clone(), p.options.clone())).collect::<Vec<_>>();
            out.push(if paths(self) == paths(other) {
                "plants (the same files and options, another content: a URDF or a nominal URDF was edited, or a value resolves differently)".into()
            } else {
                "plants".into()
            });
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
