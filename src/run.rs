//! What a run is given and what it returns: where it logs ([`LogOptions`]), its report
//! ([`RunReport`], the measures with everything that decided them) and its tape
//! ([`RunOutput`]); and what the loop takes from a resolved experiment ([`Setup`], from
//! `crate::resolve`): its plant (the chain's rapier engine, checked against the model, or its
//! analytic twin), the loop's settings, the log's facts and the arm's meshes. The executor
//! (`crate::execute`) runs the loop.
//!
//! The joint count is a run-time value, known once the URDF is read: one joint or many, the
//! same code (every per-joint vector is sized once per run).

use crate::controller::Controller;
use crate::error::Result;
use crate::log::{RunInfo, DEFAULT_T0_NS};
use crate::metrics::Metrics;
use crate::plant::Plant;
use crate::preset::Applied;
use crate::scenario::Scenario;
use crate::sim::{LoopConfig, Tape};
use std::path::PathBuf;

pub use crate::resolve::{load_arm, Setup, DEFAULT_DISTURBANCE_ACCEL};

/// Where a run writes its log, and whether it keeps its tape.
#[derive(Clone)]
pub struct LogOptions {
    /// MCAP output path; `None` for no log.
    pub mcap: Option<PathBuf>,
    /// Overwrite an existing file.
    pub force: bool,
    /// Also serve the run live (the same channels), e.g. `log::live::LiveServer`.
    pub live: Option<std::sync::Arc<dyn crate::log::LiveTarget>>,
    /// Keep every step in `RunOutput::tape` (default true; sweeps turn it off: the measures
    /// are computed step by step either way).
    pub record_tape: bool,
}

impl Default for LogOptions {
    fn default() -> Self {
        LogOptions {
            mcap: None,
            force: false,
            live: None,
            record_tape: true,
        }
    }
}

impl std::fmt::Debug for LogOptions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LogOptions").field("mcap", &self.mcap).field("force", &self.force).field("live", &self.live.is_some()).finish()
    }
}

/// The `kind` of a run's report (the metrics JSON): what `armlab rerun` reads to know it.
pub const RUN_REPORT_KIND: &str = "armlab-run-report";

/// The outcome of one run, as written to the metrics JSON.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunReport {
    /// What this file is: [`RUN_REPORT_KIND`].
    #[serde(default)]
    pub kind: String,
    /// The armlab that produced it.
    #[serde(default)]
    pub armlab_version: String,
    pub controller: String,
    pub urdf: String,
    pub urdf_sha256: String,
    pub plant: String,
    pub seed: u64,
    pub duration_s: f64,
    pub dt_s: f64,
    /// Steps actually run (fewer than planned if the run failed).
    pub steps: usize,
    /// "ok", or why it stopped early: "diverged", "interrupted", "failed" (e.g. the log).
    pub status: String,
    /// Why the run stopped early, if it did.
    pub failure: Option<String>,
    /// The measures. For a run that stopped early they cover the steps it ran and are not
    /// written to its JSON (see [`RunReport::to_json`]).
    #[serde(flatten, default)]
    pub metrics: Metrics,
    /// SHA-256 of the weights file the controller started from (set by the executor, `crate::execute`, for a run on a weights file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights_sha256: Option<String>,
    /// The comparison's training seed (1..=K) whose network the controller used, when the
    /// comparison trained more than one (`compare --train-seeds K`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub train_seed: Option<u64>,
    /// The resolved scenario: everything needed to rerun it (`armlab rerun`).
    pub scenario: Scenario,
    /// The experiment's identity ([`crate::identity`]: the build, the bytes of the files it
    /// read and every resolved value), hex SHA-256; a rerun says when it is not the report's.
    #[serde(default)]
    pub identity: String,
    /// The chain's root and tip and every welded joint with its value and why (the scenario
    /// records the same root, tip and values as `root`, `tip` and `locks`).
    #[serde(default)]
    pub chain: crate::chain::ChainChoice,
    /// Information: which default the run took where the scenario left a choice open (the tip
    /// among tied leaves or before a gripper, a joint read as unlimited, the reference centres
    /// moved off a singularity, a nominal file cut at the true tip). Nothing here is a fault.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notices: Vec<String>,
    /// What may be wrong with what the run measured: a joint that does not follow its
    /// reference, weights trained on another arm, a mesh not found, an inertia no body could
    /// have (left out on the fixed base), the engine's parity missed on this arm.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
    /// Why the run's preset is the one `scenario.preset` records (e.g. chosen by `auto`).
    #[serde(default)]
    pub preset_why: String,
    /// Wall-clock time of the loop (s); the only non-deterministic field.
    pub wall_s: f64,
}

impl RunReport {
    /// Whether the run completed.
    pub fn ok(&self) -> bool {
        self.failure.is_none()
    }

    /// The report as JSON. A run that stopped early records its failure instead of numbers:
    /// the metric keys are left out, `partial` is true.
    pub fn to_json(&self) -> serde_json::Value {
        let mut v = serde_json::to_value(self).unwrap_or(serde_json::Value::Null);
        if let (false, Some(map)) = (self.ok(), v.as_object_mut()) {
            // The metric keys (flattened into the report), read off `Metrics` itself.
            for k in crate::metrics::Metrics::keys() {
                map.remove(&k);
            }
            map.insert("partial".into(), true.into());
        }
        v
    }
}

/// A run's report and its tape.
#[derive(Debug)]
pub struct RunOutput {
    pub report: RunReport,
    pub tape: Tape,
}

impl Setup {
    /// The plant the scenario names, for every arm the same: the chain's engine or its
    /// analytic twin, with the resolved engine configuration. The engine is checked first:
    /// its mass matrix at the initial state against the chain's model
    /// (`plant::mass_check`), an error naming the worst joint when it is not the URDF's arm.
    pub fn plant(&self) -> Result<Box<dyn Plant>> {
        let s = &self.resolved;
        let q0 = self.initial.q.as_slice();
        crate::plant::build_checked_plant(s.plant, &self.arm.text, &self.arm.chain, s.dt, &s.engine, q0, self.engine_perturbation)
    }

    /// The loop's settings.
    pub fn loop_config(&self, record_tape: bool) -> LoopConfig {
        let s = &self.resolved;
        LoopConfig {
            steps: s.steps(),
            seed: s.seed,
            disturbance: self.disturbance.clone(),
            noise: s.measurement_noise,
            initial: self.initial.clone(),
            reference: self.trajectory.clone(),
            effort: self.effort.clone(),
            limits: self.limits.clone(),
            max_velocity: s.max_velocity,
            nominal: self.nominal.clone(),
            settle_band: s.settle_band,
            record_tape,
        }
    }

    /// The run's notices (issue 32, item 4): the chain's ([`crate::arm::Arm::run_notices`]),
    /// the default-centre rules' (singular axes, gravity's share of the effort) and the nominal
    /// file's cut; the same for every run of the setup, so a comparison reports them once.
    pub fn notices(&self) -> Vec<String> {
        let mut out = self.arm.run_notices();
        out.extend(self.reference_notices.iter().cloned());
        out.extend(self.nominal_notice.clone());
        out
    }

    /// The setup's own warnings, before any run: the chain's ([`crate::arm::Arm::run_warnings`])
    /// and a reference the centre rules could not mend (aligned axes no joint can part, gravity
    /// beyond a joint's effort); each of its runs carries them.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = self.arm.run_warnings();
        out.extend(self.reference_warnings.iter().cloned());
        out
    }

    /// The arm's mesh visuals, loaded for the log, and a warning per mesh that could not be
    /// found or read (`package://` through the scenario's package paths, `ROS_PACKAGE_PATH` and
    /// the folders above the URDF).
    pub fn meshes(&self) -> (Vec<crate::mesh::LinkMesh>, Vec<String>) {
        let ros = std::env::var("ROS_PACKAGE_PATH").ok();
        let search = crate::mesh::PackageSearch::new(&self.resolved.urdf, &self.resolved.package_paths, ros.as_deref());
        let (meshes, problems) = crate::mesh::visual_meshes(&self.arm.robot, &search);
        (meshes, problems.iter().map(|p| format!("{p} (the run goes on; the 3D view lacks it)")).collect())
    }

    /// The URDF for the viewer's URDF layer: the arm's text, or without its mesh visuals when it
    /// has any (the log embeds the meshes it could load).
    pub fn viewer_urdf(&self) -> String {
        use rapier3d_urdf::urdf_rs::Geometry;
        let has_mesh = self.arm.robot.links.iter().any(|l| l.visual.iter().any(|v| matches!(v.geometry, Geometry::Mesh { .. })));
        if !has_mesh {
            return self.arm.text.clone();
        }
        let mut robot = self.arm.robot.clone();
        for l in &mut robot.links {
            l.visual.retain(|v| !matches!(v.geometry, Geometry::Mesh { .. }));
            l.collision.clear();
        }
        rapier3d_urdf::urdf_rs::write_to_string(&robot).unwrap_or_else(|_| self.arm.text.clone())
    }

    /// The provenance and layout facts a run's log needs.
    pub fn run_info(&self, controller: &dyn Controller) -> RunInfo {
        let s = &self.resolved;
        let nn = controller.network().map(crate::log::NnState::of);
        RunInfo {
            meshes: Vec::new(),
            paper_family: s.preset == Applied::Paper,
            viewer_urdf: self.viewer_urdf(),
            controller: controller.name().to_string(),
            joint_names: self.arm.joint_names(),
            urdf_path: self.arm.source.clone(),
            urdf_text: self.arm.text.clone(),
            urdf_hash: self.arm.hash(),
            scenario_json: serde_json::to_string(&self.scenario()).unwrap_or_default(),
            t0_ns: DEFAULT_T0_NS,
            has_nn: nn.is_some(),
            nn_weights: nn.map_or(0, |s| s.wj.len() + s.wk.len()),
            kinematics: self.arm.kinematics(),
            reference: self.trajectory.clone(),
            duration: s.duration,
            log_every: s.log_every,
        }
    }


}
