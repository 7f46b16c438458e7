//! The first-run parity check (issue 22, item 1): the first time an arm configuration runs
//! (the [`crate::identity`] of the check's resolved probe scenario: its URDF's and nominal
//! URDF's bytes, root, tip, locks, preset, and the engine configuration and step it runs at,
//! with the build of armlab), the engine is checked against the arm's analytic
//! RK4 twin by closed-loop parity, as `armlab parity` does for one candidate: SMC (CONTROL.md
//! eq. 13) with that nominal model, under the arm's default reference and disturbance at seed 1
//! ([`probe`]: nothing else of the run's scenario), for [`CHECK_S`] seconds on both plants;
//! parity is kept when each joint's ISE on the engine is within 2% of the analytic plant's. The verdict is cached, one small JSON file per configuration, in the cache folder
//! ([`cache_dir`]), so later runs of the same configuration only read it. A configuration that
//! misses parity is a warning in the run's header that names `armlab parity`; the run itself is
//! unchanged (the check's runs are separate, and no number of the run depends on them).

use super::{percent, study, DEFAULT_TOLERANCE};
use crate::resolve::Setup;
use crate::plant::PlantKind;
use crate::scenario::{ControllerKind, Scenario};
use std::path::{Path, PathBuf};

/// How much of the run the check simulates (s).
pub const CHECK_S: f64 = 2.0;

/// The environment variable that names the cache folder.
pub const CACHE_ENV: &str = "ARMLAB_CACHE_DIR";

/// The check's verdict on one arm configuration.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Verdict {
    /// What identifies the configuration: the [`crate::identity`] of the check's resolved
    /// probe scenario ([`probe`]).
    pub key: String,
    /// The configuration in words: URDF hash, root, tip, locks, engine, dt.
    pub configuration: String,
    /// The engine's substeps per step.
    pub substeps: usize,
    /// Per joint, ISE on the engine / ISE on the analytic plant (empty when the engine's run
    /// stopped early).
    pub ratios: Vec<f64>,
    /// The joints' names, root to tip.
    pub joints: Vec<String>,
    pub tolerance: f64,
    /// Whether every joint is within the tolerance.
    pub kept: bool,
    /// Why parity is missed, in `armlab parity`'s words (empty when kept).
    pub why: String,
}

impl Verdict {
    /// The joint whose ratio is farthest from 1, and that ratio (`None` when the engine's run
    /// stopped early and there are no ratios).
    pub fn worst(&self) -> Option<(&str, f64)> {
        self.ratios.iter().zip(&self.joints).max_by(|a, b| (a.0 - 1.0).abs().total_cmp(&(b.0 - 1.0).abs())).map(|(r, j)| (j.as_str(), *r))
    }
}


/// What the check found for a run.
#[derive(Debug, Clone, PartialEq)]
pub enum FirstRun {
    /// The plant is the analytic model itself: nothing to check.
    NoEngine,
    /// Checked now (and cached in the file, when it could be written) or earlier (read from it).
    Checked { verdict: Verdict, cached: bool, file: Option<PathBuf> },
    /// The check could not run (the reason); the run goes on.
    NotChecked(String),
}

impl FirstRun {
    /// The warning for the run's header, if there is one.
    pub fn warning(&self, s: &Scenario) -> Option<String> {
        match self {
            FirstRun::Checked { verdict, .. } if !verdict.kept => {
                let worst = verdict
                    .worst()
                    .map(|(j, r)| format!("joint '{j}' has {r:.4}x the analytic plant's ISE"))
                    .unwrap_or_else(|| "the engine's closed loop stopped early".into());
                let mut command = format!("armlab parity --urdf {}", s.urdf.display());
                if let Some(r) = &s.root {
                    command += &format!(" --root {r}");
                }
                if let Some(t) = &s.tip {
                    command += &format!(" --tip {t}");
                }
                for (j, v) in &s.locks {
                    command += &format!(" --lock {j}={v}");
                }
                Some(format!(
                    "the engine misses closed-loop parity on this arm configuration ({worst}; tolerance {}% at {} substep(s), {CHECK_S} s under SMC at the arm's default reference, seed 1): {}; `{command}` chooses an engine configuration that keeps it",
                    percent(verdict.tolerance),
                    verdict.substeps,
                    verdict.why,
                ))
            }
            FirstRun::NotChecked(why) => Some(format!("the engine's closed-loop parity was not checked: {why}")),
            _ => None,
        }
    }
}

/// The cache folder: `$ARMLAB_CACHE_DIR`, else `$XDG_CACHE_HOME/armlab`, else
/// `$HOME/.cache/armlab`.
pub fn cache_dir() -> Option<PathBuf> {
    let var = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty()).map(PathBuf::from);
    var(CACHE_ENV).or_else(|| var("XDG_CACHE_HOME").map(|d| d.join("armlab"))).or_else(|| var("HOME").map(|h| h.join(".cache").join("armlab")))
}

/// The scenario the check runs for a run of `s`: the arm configuration of `s` (URDF, root,
/// tip, locks, preset, nominal model, engine, dt, package paths), and every other field at
/// its default (SMC, seed 1, the arm's default reference and disturbance), for [`CHECK_S`] s.
pub fn probe(s: &Scenario) -> Scenario {
    Scenario {
        urdf: s.urdf.clone(),
        root: s.root.clone(),
        tip: s.tip.clone(),
        locks: s.locks.clone(),
        preset: s.preset,
        nominal: s.nominal.clone(),
        engine: s.engine.clone(),
        dt: s.dt,
        package_paths: s.package_paths.clone(),
        plant: PlantKind::Rapier,
        controller: ControllerKind::Smc,
        duration: CHECK_S,
        ..Scenario::default()
    }
}

/// The configuration of a probe's resolved `setup` ([`probe`]), in words (for the verdict file's
/// reader; the cache key is the probe's identity).
pub fn configuration(setup: &Setup) -> String {
    let (r, arm) = (&setup.resolved, &setup.arm);
    let engine = &r.engine;
    let locks: Vec<String> = r.locks.iter().map(|(j, v)| format!("{j}={v}")).collect();
    let nominal = serde_json::to_string(&r.nominal.spec()).unwrap_or_default();
    format!(
        "urdf sha256 {}, root {}, tip {}, locks [{}], preset {}, nominal {nominal}, engine {engine:?}, dt {} s, armlab {} build {}",
        arm.hash(),
        arm.chain.chain_root,
        arm.chain.tip,
        locks.join(", "),
        r.preset.preset().as_str(),
        r.dt,
        env!("CARGO_PKG_VERSION"),
        env!("ARMLAB_BUILD")
    )
}

/// The check for the run of `s`, from the cache in `dir` when it holds this configuration,
/// else run now and written there (`dir` = `None`: run, not cached).
pub fn check(s: &Scenario, dir: Option<&Path>) -> FirstRun {
    if s.plant != PlantKind::Rapier {
        return FirstRun::NoEngine;
    }
    let arm = match crate::run::load_arm(s) {
        Ok(a) => a,
        Err(e) => return FirstRun::NotChecked(e.to_string()),
    };
    let setup = match Setup::new(&probe(s), arm) {
        Ok(setup) => setup,
        Err(e) => return FirstRun::NotChecked(e.to_string()),
    };
    let configuration = configuration(&setup);
    // The key is the identity of the probe's resolved scenario (the build, the URDF's and a
    // nominal URDF's bytes, the engine, dt, root, tip, locks, preset: everything the check's
    // numbers depend on), never a path.
    let key = match crate::identity::of(&setup.scenario()) {
        Ok(id) => id.hash,
        Err(e) => return FirstRun::NotChecked(e.to_string()),
    };
    let file = dir.map(|d| d.join(format!("parity-{}.json", &key[..24])));
    if let Some(f) = &file
        && let Ok(text) = std::fs::read_to_string(f)
        && let Ok(verdict) = serde_json::from_str::<Verdict>(&text)
        && verdict.key == key
    {
        return FirstRun::Checked { verdict, cached: true, file: file.clone() };
    }
    let probe = probe(s);
    let substeps = setup.resolved.engine.solver_iterations;
    let st = match study(&probe, &[probe.seed], &[substeps], DEFAULT_TOLERANCE) {
        Ok(st) => st,
        Err(e) => return FirstRun::NotChecked(e.to_string()),
    };
    let Some(c) = st.candidates.first() else { return FirstRun::NotChecked("no engine candidate ran".into()) };
    let kept = c.worst(&st.analytic_ise) <= st.tolerance;
    let verdict = Verdict {
        key,
        configuration,
        substeps,
        ratios: c.ratios(&st.analytic_ise),
        joints: setup.arm.joint_names(),
        tolerance: st.tolerance,
        kept,
        why: if kept { String::new() } else { st.why_no_parity() },
    };
    let written = file.as_deref().and_then(|f| write(f, &verdict).ok().map(|_| f.to_path_buf()));
    FirstRun::Checked { verdict, cached: false, file: written }
}

/// Writes the verdict whole or not at all (a temporary file renamed over it), so runs in
/// parallel never read half a file.
fn write(file: &Path, verdict: &Verdict) -> std::io::Result<()> {
    if let Some(d) = file.parent() {
        std::fs::create_dir_all(d)?;
    }
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let tmp = file.with_extension(format!("tmp{}-{}", std::process::id(), NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)));
    std::fs::write(&tmp, serde_json::to_string_pretty(verdict).map_err(std::io::Error::other)? + "\n")?;
    std::fs::rename(&tmp, file)
}
