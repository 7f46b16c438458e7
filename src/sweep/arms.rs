//! A study file of arms (issue 22, item 5): a TOML list of the arms a study runs, each with the
//! options it needs (its root, tip, locks, reference and nominal model), so that arms with grippers
//! or torsos can be swept and compared together. `--urdf A B` is the same list with no options:
//! every arm then takes the base scenario's. (Bookkeeping; no paper equation.)
//!
//! ```toml
//! [[arm]]
//! urdf = "urdf/arms/panda_hand.urdf"   # relative to this file's folder
//! name = "panda-tcp"                   # the label in tables and log names (default: the URDF's path)
//! root = "panda_link0"                # optional, as --root
//! tip = "panda_hand_tcp"
//! locks = [["panda_finger_joint1", 0.02]]
//! nominal = "urdf"                      # paper | urdf | auto | a URDF path
//! [arm.reference]                       # as a scenario's [reference]
//! amplitude = 0.2
//! ```

use crate::error::{Error, Result};
use crate::reference::Reference;
use crate::scenario::{NominalSpec, Scenario};
use std::path::{Path, PathBuf};

/// The options one arm of a study sets over the base scenario (each absent keeps the base's).
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmOptions {
    /// Its label in tables and log names (default: the URDF's path).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The link the chain starts at (`--root`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub root: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub locks: Option<Vec<(String, f64)>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<Reference>,
    /// As a scenario's `nominal` (a relative URDF path is taken from the study file's folder).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nominal: Option<NominalSpec>,
}

/// One arm of a study: its URDF and its options.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmEntry {
    pub urdf: PathBuf,
    /// `None` for an arm given by `--urdf` (the base scenario's options).
    pub options: Option<ArmOptions>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Written {
    urdf: PathBuf,
    #[serde(flatten)]
    options: ArmOptions,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct ArmsFile {
    arm: Vec<Written>,
}

impl ArmEntry {
    /// An arm given by its URDF alone.
    pub fn plain(urdf: impl Into<PathBuf>) -> Self {
        ArmEntry { urdf: urdf.into(), options: None }
    }

    /// The arms of a study file; relative URDF paths are taken from the file's folder.
    pub fn read_file(path: &Path) -> Result<Vec<ArmEntry>> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "reading the study file of arms", e))?;
        let file: ArmsFile = toml::from_str(&text).map_err(|e| Error::ScenarioParse { file: path.display().to_string(), reason: e.to_string().trim().to_string() })?;
        if file.arm.is_empty() {
            return Err(Error::param("arms", path.display(), "the study file lists no [[arm]]"));
        }
        let dir = path.parent().unwrap_or(Path::new(""));
        let from_dir = |p: PathBuf| if p.is_absolute() { p } else { dir.join(p) };
        Ok(file
            .arm
            .into_iter()
            .map(|mut w| {
                if let Some(NominalSpec::Path(p)) = &mut w.options.nominal {
                    *p = from_dir(p.clone());
                }
                ArmEntry { urdf: from_dir(w.urdf), options: Some(w.options) }
            })
            .collect())
    }

    /// The base scenario with this arm and its options.
    pub fn scenario(&self, base: &Scenario) -> Scenario {
        let mut s = Scenario { urdf: self.urdf.clone(), ..base.clone() };
        if let Some(o) = &self.options {
            if o.root.is_some() {
                s.root = o.root.clone();
            }
            if o.tip.is_some() {
                s.tip = o.tip.clone();
            }
            if let Some(l) = &o.locks {
                s.locks = l.clone();
            }
            if o.reference.is_some() {
                s.reference = o.reference.clone();
            }
            if let Some(n) = &o.nominal {
                s.nominal = n.clone();
            }
        }
        s
    }

    /// The folder `compare --arms` writes its comparison into: the name given, else the
    /// URDF's file stem, with any character but letters, digits, `.`, `-` and `_` as `_`.
    pub fn folder_name(&self) -> String {
        let name = self.options.as_ref().and_then(|o| o.name.clone()).unwrap_or_else(|| self.urdf.file_stem().map_or_else(|| "arm".into(), |s| s.to_string_lossy().into_owned()));
        let clean: String = name.chars().map(|c| if c.is_ascii_alphanumeric() || "._-".contains(c) { c } else { '_' }).collect();
        // Never the output folder itself or its parent.
        if clean.chars().all(|c| c == '.') { format!("arm{}", clean.replace('.', "_")) } else { clean }
    }

    /// Its label: the name given, else the URDF's path.
    pub fn label(&self) -> String {
        self.options.as_ref().and_then(|o| o.name.clone()).unwrap_or_else(|| self.urdf.display().to_string())
    }
}
