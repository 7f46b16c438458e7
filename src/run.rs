//! One run's resolution and loop: a [`Scenario`] resolved for its arm ([`Arm`]) into a
//! [`Setup`] (the nominal model, gains, reference, initial state, disturbance and engine, sized
//! for its joints, and the resolved scenario that records them), and the loop a `Setup` runs
//! with the logger watching, the measures computed and the log finalized, into a
//! [`RunReport`]. A run that fails part way (divergence, a log write error) still returns its
//! report, with the failure stated and the log finalized with every step up to it. The
//! executor ([`crate::execute`]) builds the controller and runs the loop, after its guards.
//!
//! The joint count is a run-time value, known once the URDF is read: one joint or many, the
//! same code (every per-joint vector is sized once per run).

use crate::arm::Arm;
use crate::chain::Chain;
use crate::controller::nominal::Nominal;
use crate::controller::{Controller, Network, Sliding};
use crate::dynamics::Model;
use crate::error::{Error, Result};
use crate::joints::PerJoint;
use crate::log::{RunInfo, RunLogger, DEFAULT_T0_NS};
use crate::metrics::Metrics;
use crate::plant::{JointState, Plant};
use crate::reference::{PaperReference, Reference, Sines, Trajectory};
use crate::preset::{Preset, ResolvedNominal};
use crate::scenario::{ControllerKind, Scenario};
use crate::sim::{self, LoopConfig, NoObserver, Observer, Tape};
use crate::weights::untrained_network;
use nalgebra::DVector;
use std::path::PathBuf;
use std::time::Instant;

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
    /// SHA-256 of the weights file the controller started from (set by [`run`] and `compare`).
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
    /// Things the user should know about this run (e.g. weights trained on another arm).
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

/// A scenario resolved for an arm: everything a run needs, typed and sized for its joints. `scenario` is
/// the resolved form (every per-joint value explicit, the arm's defaults filled in), which the
/// report records so that a rerun does not depend on the defaults of a later armlab.
#[derive(Debug, Clone)]
pub struct Setup {
    pub scenario: Scenario,
    /// Why the scenario's preset is the one it is (see [`crate::preset::choose`]).
    pub preset_why: String,
    pub arm: Arm,
    pub nominal: Nominal,
    pub gains: Sliding,
    pub trajectory: Trajectory,
    pub initial: JointState,
    pub effort: DVector<f64>,
    pub limits: Vec<Option<(f64, f64)>>,
    /// Disturbance amplitude per joint (N m or N).
    pub disturbance: DVector<f64>,
    /// Test hook (issue 22): (chain joint, factor) scales that joint's body in the engine, so
    /// that a test can show the start-of-run mass-matrix check refusing the run. `None` in
    /// every real run.
    #[doc(hidden)]
    pub engine_perturbation: Option<(usize, f64)>,
    /// What the singular-reference rule did or found (`crate::singular`), for the report.
    pub reference_notice: Option<String>,
    /// What a nominal file longer than the true arm lost at the true tip
    /// ([`Chain::nominal_cut_notice`]), for the header and the report.
    pub nominal_notice: Option<String>,
}

impl Setup {
    /// Resolves `s` for `arm`. Errors name the field: a per-joint value of the wrong count, the
    /// paper's model or reference on another arm, a nominal URDF whose chain differs, a
    /// reference or an initial position outside the limits.
    pub fn new(s: &Scenario, arm: Arm) -> Result<Self> {
        s.validate()?;
        let n = arm.dof();
        let mut r = s.clone();
        let names = arm.joint_names();
        let name_refs: Vec<&str> = names.iter().map(String::as_str).collect();

        // The preset: a fact of the scenario (or, for `auto`, of the arm), never of the flags.
        let choice = crate::preset::choose(s.preset, &arm.family, &arm.source)?;
        let paper = choice.preset == Preset::Paper;
        r.preset = choice.preset;

        // What the controller believes.
        let resolved = crate::preset::nominal_for(&s.nominal, choice.preset);
        r.nominal = resolved.spec();
        let mut nominal_notice = None;
        let nominal = match &resolved {
            ResolvedNominal::Params(p) => {
                if let Err(why) = &arm.family {
                    return Err(Error::param(
                        "nominal",
                        "paper",
                        format!("the paper's closed form is valid only for its planar two-link family, and {} is not one: {why} (use --nominal urdf or a URDF path)", arm.source),
                    ));
                }
                Nominal::paper(*p, n)?
            }
            ResolvedNominal::Urdf => Nominal::chain_for(Model::from_chain(&arm.chain.without_friction()), n)?,
            ResolvedNominal::Path(p) => {
                let nominal_chain = Chain::nominal_of(p, &arm.chain, &s.locks)?;
                arm.chain.check_nominal(&nominal_chain)?;
                nominal_notice = arm.chain.nominal_cut_notice(&nominal_chain);
                Nominal::chain_for(Model::from_chain(&nominal_chain.without_friction()), n)?
            }
        };

        // The reference, with the arm's defaults: on the paper's family its own (scalar
        // amplitude and frequency alone keep the paper's form), on any other arm per-joint
        // sines inside the limits.
        let mut reference = match &s.reference {
            None if paper => Reference::Paper(PaperReference::default()),
            None => Reference::Sines(Sines::default().defaults_for(&arm.joint_ranges())),
            Some(Reference::Sines(sines)) if paper && sines.is_paper_form() => {
                let p = PaperReference::default();
                let one = |v: &Option<PerJoint>, d: f64| v.as_ref().map_or(d, |x| x.get(0));
                Reference::Paper(PaperReference { amplitude: one(&sines.amplitude, p.amplitude), omega: one(&sines.omega, p.omega), ..p })
            }
            Some(Reference::Sines(sines)) if paper => Reference::Sines(sines.or(&Sines::paper())),
            Some(Reference::Sines(sines)) => Reference::Sines(sines.or(&Sines::default()).defaults_for(&arm.joint_ranges())),
            Some(other) => other.clone(),
        };
        // Default centres off aligned joint axes (src/singular.rs); given ones are kept.
        let centre_given = matches!(&s.reference, Some(Reference::Sines(x)) if x.center.is_some());
        let singular_notice = match &mut reference {
            Reference::Sines(sines) if !paper => crate::singular::apply(sines, !centre_given, &arm.chain),
            _ => None,
        };
        let trajectory = reference.trajectory(n)?;
        let limits = arm.limits();
        trajectory.check_limits(&limits, &name_refs, s.duration, s.dt)?;
        if let Reference::Sines(sn) = &reference {
            // Record every per-joint value explicitly.
            let full = |v: &PerJoint, f: &str| v.for_joints(n, f);
            let get = |v: &Option<PerJoint>, d: f64| v.clone().unwrap_or(PerJoint::all(d));
            r.reference = Some(Reference::Sines(Sines {
                center: Some(full(&get(&sn.center, 0.0), "reference.center")?),
                amplitude: Some(full(&get(&sn.amplitude, 0.0), "reference.amplitude")?),
                omega: Some(full(&get(&sn.omega, crate::reference::DEFAULT_OMEGA), "reference.omega")?),
                phase: Some(full(&get(&sn.phase, 0.0), "reference.phase")?),
            }));
        } else {
            r.reference = Some(reference.clone());
        }
        let center = trajectory.center();

        // The initial state: the paper starts at rest at 0; any other arm at rest at the
        // reference's centres.
        let q0 = match &s.initial.q {
            Some(q) => q.vector(n, "initial.q")?,
            None if paper => DVector::zeros(n),
            None => center.clone(),
        };
        let qd0 = s.initial.qd.vector(n, "initial.qd")?;
        for (i, lim) in limits.iter().enumerate() {
            if let Some((lo, hi)) = lim
                && !(q0[i] >= *lo && q0[i] <= *hi)
            {
                return Err(Error::param("initial.q", q0[i], format!("is outside joint '{}' limits [{lo}, {hi}]", names[i])));
            }
        }
        r.initial.q = Some(PerJoint::each(q0.as_slice().to_vec()));
        r.initial.qd = PerJoint::each(qd0.as_slice().to_vec());

        // Per-joint gains, explicit; the PID's placed on the nominal inertia at the centre.
        let gains = s.gains.resolve(n)?;
        // The network's width as trained (`2n + 1` when not given): given or not, one
        // experiment. A weights file brings its own width, so the scenario's stays as given.
        if s.weights.is_none() {
            r.training.hidden = Some(s.training.hidden_for(n));
        }
        r.gains.beta = s.gains.beta.for_joints(n, "gains.beta")?;
        r.gains.k = s.gains.k.for_joints(n, "gains.k")?;
        r.ctc.omega = s.ctc.omega.for_joints(n, "ctc.omega")?;
        r.stsmc.l = s.stsmc.l.for_joints(n, "stsmc.l")?;
        let mut nominal_for_pid = nominal.clone();
        let pid = s.pid.resolve(&mut nominal_for_pid, &center);
        r.pid = crate::controller::PidGains {
            kp: pid.kp.map(|v| v.for_joints(n, "pid.kp")).transpose()?,
            ki: pid.ki.map(|v| v.for_joints(n, "pid.ki")).transpose()?,
            kd: pid.kd.map(|v| v.for_joints(n, "pid.kd")).transpose()?,
        };
        // The disturbance: the paper's 1 N m on its family, M_ii(c) x 1 rad/s^2 otherwise.
        r.disturbance = Some(match &s.disturbance {
            Some(d) => d.clone(),
            None if paper => PerJoint::all(1.0),
            None => {
                let model = Model::from_chain(&arm.chain);
                let mut data = crate::dynamics::Data::new(&model);
                let m = crate::dynamics::crba(&model, &mut data, center.as_slice());
                PerJoint::each((0..n).map(|i| m[(i, i)] * DEFAULT_DISTURBANCE_ACCEL).collect::<Vec<_>>())
            }
        });
        let disturbance = r.disturbance.as_ref().map_or(Ok(DVector::zeros(n)), |d| d.vector(n, "disturbance"))?;
        // The engine, field by field over the preset's; a changed field that cannot act on this
        // arm is refused, never recorded and ignored.
        let base = choice.preset.engine();
        if let Some(spec) = &s.engine {
            spec.check_applies(&base, limits.iter().any(Option::is_some), &arm.source)?;
        }
        r.engine = Some(s.engine.as_ref().map_or_else(|| base.clone(), |e| e.over(&base)).into());
        record_chain_choice(&mut r, &arm.chain);
        let effort = DVector::from_column_slice(&arm.effort());
        Ok(Setup {
            preset_why: choice.why,
            disturbance,
            scenario: r,
            limits,
            arm,
            nominal,
            gains,
            trajectory,
            initial: JointState { q: q0, qd: qd0 },
            effort,
            engine_perturbation: None,
            reference_notice: singular_notice,
            nominal_notice,
        })
    }

    /// The plant the scenario names, for every arm the same: the chain's engine or its
    /// analytic twin, with the resolved engine configuration. The engine is checked first:
    /// its mass matrix at the initial state against the chain's model
    /// (`plant::mass_check`), an error naming the worst joint when it is not the URDF's arm.
    pub fn plant(&self) -> Result<Box<dyn Plant>> {
        let s = &self.scenario;
        let engine = s.engine_config();
        let q0 = self.initial.q.as_slice();
        crate::plant::build_checked_plant(s.plant, &self.arm.text, &self.arm.chain, s.dt, &engine, q0, self.engine_perturbation)
    }

    /// The preset this run uses, why, and every value it set (for the run's header).
    pub fn preset_summary(&self) -> String {
        // The disturbance per joint, as the loop applies it (a scalar scenario value is one
        // amplitude for every joint).
        let s = Scenario { disturbance: Some(PerJoint::each(self.disturbance.as_slice().to_vec())), ..self.scenario.clone() };
        crate::preset::describe(&s, &self.preset_why)
    }

    /// The loop's settings.
    pub fn loop_config(&self, record_tape: bool) -> LoopConfig {
        let s = &self.scenario;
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

    /// The network before any training episode (what `annsmc-untrained` starts from).
    pub fn untrained_network(&self) -> Result<Network> {
        untrained_network(self.dof(), &self.scenario.training)
    }

    /// The arm's joint count.
    pub fn dof(&self) -> usize {
        self.effort.len()
    }

    /// The arm's mesh visuals, loaded for the log, and a warning per mesh that could not be
    /// found or read (`package://` through the scenario's package paths, `ROS_PACKAGE_PATH` and
    /// the folders above the URDF).
    pub fn meshes(&self) -> (Vec<crate::mesh::LinkMesh>, Vec<String>) {
        let ros = std::env::var("ROS_PACKAGE_PATH").ok();
        let search = crate::mesh::PackageSearch::new(&self.scenario.urdf, &self.scenario.package_paths, ros.as_deref());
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
        let s = &self.scenario;
        let nn = controller.network().map(crate::log::NnState::of);
        RunInfo {
            meshes: Vec::new(),
            paper_family: self.scenario.preset == Preset::Paper,
            viewer_urdf: self.viewer_urdf(),
            controller: controller.name().to_string(),
            joint_names: self.arm.joint_names(),
            urdf_path: self.arm.source.clone(),
            urdf_text: self.arm.text.clone(),
            urdf_hash: self.arm.hash(),
            scenario_json: serde_json::to_string(s).unwrap_or_default(),
            t0_ns: DEFAULT_T0_NS,
            has_nn: nn.is_some(),
            nn_weights: nn.map_or(0, |s| s.wj.len() + s.wk.len()),
            kinematics: self.arm.kinematics(),
            reference: self.trajectory.clone(),
            duration: s.duration,
            log_every: s.log_every,
        }
    }

    /// Runs the closed loop with `controller`, unguarded: only the executor
    /// ([`crate::execute::execute`], which builds the controller the scenario names or records
    /// another as `custom`) and the offline training stage (on its own training seeds) call it.
    pub(crate) fn run_loop(&self, controller: &mut dyn Controller, log: &LogOptions) -> Result<RunOutput> {
        let s = &self.scenario;
        let mut plant = self.plant()?;
        let cfg = self.loop_config(log.record_tape);
        let mut warnings = self.arm.run_warnings();
        warnings.extend(self.reference_notice.clone());
        warnings.extend(self.nominal_notice.clone());
        let mut logger = if log.mcap.is_some() || log.live.is_some() {
            let mut info = self.run_info(controller);
            let (meshes, problems) = self.meshes();
            info.meshes = meshes;
            warnings.extend(problems);
            let mut sinks: Vec<Box<dyn crate::log::Sink>> = Vec::new();
            if let Some(path) = &log.mcap {
                // Compression and I/O on a thread of their own, beside the loop.
                let file = crate::log::McapSink::create(path, log.force)?;
                sinks.push(Box::new(crate::log::BackgroundSink::spawn(Box::new(file), path)?));
            }
            if let Some(live) = &log.live {
                sinks.push(live.sink(controller.name())?);
            }
            let label = log.mcap.clone().unwrap_or_else(|| PathBuf::from("live view"));
            let writer = crate::log::LogWriter::new(sinks, DEFAULT_T0_NS, label);
            Some(RunLogger::create(writer, info, s.dt)?)
        } else {
            None
        };

        let start = Instant::now();
        let outcome = match logger.as_mut() {
            Some(l) => sim::simulate(plant.as_mut(), controller, &cfg, l as &mut dyn Observer),
            None => sim::simulate(plant.as_mut(), controller, &cfg, &mut NoObserver),
        };
        let wall_s = start.elapsed().as_secs_f64();

        let metrics = outcome.metrics.clone();
        let failure = outcome.failure.as_ref().map(Error::to_string);
        // A joint that did not follow its reference (a completed run only: a run that stopped
        // early says why it stopped).
        let not_following = match &outcome.failure {
            None => crate::following::warnings(&outcome.motion, &crate::following::JointFacts::of_chain(&self.arm.chain)),
            Some(_) => Vec::new(),
        };
        warnings.extend(not_following.iter().cloned());
        let status = match &outcome.failure {
            None => "ok",
            Some(Error::Diverged { .. }) => "diverged",
            Some(Error::Interrupted { .. }) => "interrupted",
            Some(_) => "failed",
        };
        // A log that failed during the run fails again here: the first error is the cause.
        if let Some(Err(e)) = logger.map(|l| l.finish(Some(&metrics), failure.as_deref(), &not_following)) {
            return Err(match outcome.failure {
                Some(first @ Error::Log { .. }) => first,
                _ => e,
            });
        }
        let report = RunReport {
            kind: RUN_REPORT_KIND.to_string(),
            armlab_version: env!("CARGO_PKG_VERSION").to_string(),
            controller: controller.name().to_string(),
            urdf: self.arm.source.clone(),
            urdf_sha256: self.arm.hash(),
            plant: s.plant.as_str().to_string(),
            seed: s.seed,
            duration_s: s.duration,
            dt_s: s.dt,
            steps: outcome.steps,
            status: status.to_string(),
            failure,
            metrics,
            weights_sha256: None,
            scenario: s.clone(),
            identity: crate::identity::of(s).map(|i| i.hash).unwrap_or_default(),
            chain: crate::chain::ChainChoice::of(&self.arm.chain),
            warnings,
            preset_why: self.preset_why.clone(),
            train_seed: None,
            wall_s,
        };
        Ok(RunOutput { report, tape: outcome.tape })
    }

    /// The disturbance amplitudes as the resolved scenario writes them.
    pub fn disturbance_spec(&self) -> PerJoint {
        self.scenario.disturbance.clone().unwrap_or_else(|| PerJoint::each(self.disturbance.as_slice().to_vec()))
    }

    /// The same setup with another seed (training episodes, seed sweeps).
    pub fn with_seed(&self, seed: u64) -> Setup {
        let mut s = self.clone();
        s.scenario.seed = seed;
        s
    }

    /// The same setup with another controller.
    pub fn with_controller(&self, c: ControllerKind) -> Setup {
        let mut s = self.clone();
        s.scenario.controller = c;
        s
    }
}

/// The acceleration (rad/s^2) the default disturbance of an arm outside the paper's family
/// imparts on each joint: its torque is `M_ii(c)` times this.
pub const DEFAULT_DISTURBANCE_ACCEL: f64 = 1.0;

impl Setup {
    /// Loads the scenario's arm and resolves the scenario for it.
    pub fn from_scenario(s: &Scenario) -> Result<Self> {
        Setup::new(s, load_arm(s)?)
    }
}

/// Records in the resolved scenario what the chain chose, so that a rerun reads the same chain
/// whatever a later armlab's defaults: the root when it is not the URDF's, the tip, and every
/// welded joint's value (the automatic ones included) as `locks`.
fn record_chain_choice(r: &mut Scenario, chain: &Chain) {
    r.root = (chain.chain_root != chain.root).then(|| chain.chain_root.clone());
    r.tip = Some(chain.tip.clone());
    r.locks = chain.lock_values();
}

/// Loads the scenario's arm (its URDF, root, tip and locks).
pub fn load_arm(s: &Scenario) -> Result<Arm> {
    Arm::load_rooted(&s.urdf, s.root.as_deref(), s.tip.as_deref(), &s.locks)
}
