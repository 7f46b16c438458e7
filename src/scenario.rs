//! A [`Scenario`] fully describes one run: which arm (URDF) on which plant, which controller
//! with which gains, the step, the duration, the seed, the disturbance, the measurement noise,
//! the initial state, the reference and the nominal model the controller believes in.
//! Defaults are the paper's scenario (section 4, with CONTROL.md's readings); a TOML file can
//! override any field (`--scenario`), and the command line overrides the file.

use crate::controller::{AdaptiveConfig, CtcGains, PidGains, SlidingGains, StsmcGains};
use crate::error::{Error, Result};
use crate::joints::PerJoint;
use crate::model::ArmParams;
use crate::plant::PlantKind;
use crate::reference::Reference;
use std::path::{Path, PathBuf};

pub use crate::sim::MeasurementNoise;

/// Top-level fields of an older armlab's scenario that this one no longer reads, and where
/// each value lives now. A scenario (TOML, or the resolved scenario of a report) that has one
/// is refused by name: read with a default, it would run another experiment than it says.
pub const RETIRED_FIELDS: [(&str, &str); 1] = [(
    "solver_iterations",
    "the engine's substeps are `[engine] solver_iterations` now, the scenario's one engine field (in a report's JSON `\"engine\": {\"solver_iterations\": N, ...}`); move the value there",
)];

/// An error naming the first of [`RETIRED_FIELDS`] that `has` (a scenario's top-level keys)
/// holds; `source` names the file.
pub fn check_retired(has: impl Fn(&str) -> bool, source: &str) -> Result<()> {
    match RETIRED_FIELDS.iter().find(|(k, _)| has(k)) {
        Some((k, why)) => Err(Error::ScenarioParse { file: source.to_string(), reason: format!("top-level `{k}` is a field of an older armlab's scenario: {why}") }),
        None => Ok(()),
    }
}

/// Settings of the offline stage (`train`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainingConfig {
    /// Training episodes (each a run of the task, [`TrainingConfig::episode_s`] long).
    pub episodes: usize,
    /// Length of each training episode (s); absent: the scenario's `duration`, the run's own
    /// length (what every training did before this field). The weights file records the
    /// length used (`provenance.duration`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub episode_s: Option<f64>,
    /// SGD learning rate.
    pub learning_rate: f64,
    /// Seed of the initial weights.
    pub init_seed: u64,
    /// Standard deviations of the initial Wj and Wk.
    pub init_std_wj: f64,
    pub init_std_wk: f64,
    /// Episode e uses disturbance seed `seed_base + e`; evaluation seeds must be below it.
    pub seed_base: u64,
    /// Hidden units of the network; absent: `2n + 1` for n joints (5 on the paper's arm, see
    /// `controller::nn::default_hidden`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hidden: Option<usize>,
}

impl Default for TrainingConfig {
    fn default() -> Self {
        TrainingConfig {
            episodes: 5,
            episode_s: None,
            learning_rate: 0.002,
            init_seed: 0,
            init_std_wj: 0.5,
            init_std_wk: 0.1,
            seed_base: 1_000_000,
            hidden: None,
        }
    }
}

impl TrainingConfig {
    /// Checks the domains.
    pub fn validate(&self) -> Result<()> {
        if self.episodes == 0 || self.episodes > 10_000 {
            return Err(Error::param("training.episodes", self.episodes, "must be between 1 and 10000"));
        }
        if let Some(t) = self.episode_s
            && !(t.is_finite() && t > 0.0)
        {
            return Err(Error::param("training.episode_s", t, "must be a positive finite number of seconds"));
        }
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0) {
            return Err(Error::param("training.learning_rate", self.learning_rate, "must be > 0"));
        }
        for (f, v) in [("training.init_std_wj", self.init_std_wj), ("training.init_std_wk", self.init_std_wk)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::param(f, v, "must be >= 0"));
            }
        }
        if let Some(h) = self.hidden
            && !(1..=crate::controller::nn::MAX_HIDDEN).contains(&h)
        {
            return Err(Error::param("training.hidden", h, format!("must be between 1 and {}", crate::controller::nn::MAX_HIDDEN)));
        }
        Ok(())
    }

    /// The training seeds of `armlab train --seed S`: initial weights from `S`, episodes from
    /// `(1 + S) x 10^6`, always disjoint from evaluation seeds (below 10^6).
    /// The training configuration of a comparison's training seed `t` (1..=K): seed 1 is this
    /// one; seed t starts the network from `init_seed + t - 1` and draws its episodes'
    /// disturbances from `seed_base + (t - 1) * 1_000_000`, still above every evaluation seed.
    pub fn for_train_seed(&self, t: u64) -> Self {
        let k = t.saturating_sub(1);
        TrainingConfig { init_seed: self.init_seed.wrapping_add(k), seed_base: self.seed_base.saturating_add(k.saturating_mul(1_000_000)), ..*self }
    }

    pub fn seeded(self, seed: u64) -> Self {
        TrainingConfig { init_seed: seed, seed_base: 1_000_000u64.saturating_mul(seed.saturating_add(1)), ..self }
    }

    /// The length of a training episode (s) for a scenario of `duration` s.
    pub fn episode_length(&self, duration: f64) -> f64 {
        self.episode_s.unwrap_or(duration)
    }

    /// Hidden units for `n` joints: the configured width, or the default `2n + 1`.
    pub fn hidden_for(&self, n: usize) -> usize {
        self.hidden.unwrap_or_else(|| crate::controller::nn::default_hidden(n))
    }
}

/// The engine configuration of an arm outside the paper's family, when the scenario gives
/// none: the fewest substeps at which SMC's ISE on the engine stays within 2% of the analytic
/// plant's on every joint of every shipped arm at its default reference, seeds 1-3 over 20 s
/// (measured in BENCHMARKS.md, asserted by `tests/chain_closed_loop.rs`), with joint limits
/// handed to rapier only near them. It was 2 until issue 22 moved the Panda's default centre
/// off its aligned axes, where 2 substeps miss on all three Pandas (2.12-2.20% against the 2%).
pub fn chain_engine_default() -> crate::plant::engine::EngineConfig {
    use crate::plant::engine::{EngineConfig, LimitMode};
    EngineConfig { solver_iterations: CHAIN_SOLVER_ITERATIONS, limits: LimitMode::Near { margin: 0.01 }, ..EngineConfig::default() }
}

/// Substeps of [`chain_engine_default`].
pub const CHAIN_SOLVER_ITERATIONS: usize = 3;

/// A named set of defaults for what a scenario leaves out (see [`crate::preset`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    /// `paper` on the paper's two-link family, `urdf` on any other arm.
    #[default]
    Auto,
    /// The paper's setup (two-link family only).
    Paper,
    /// The URDF's own defaults (any arm).
    Urdf,
}

impl Preset {
    pub fn as_str(self) -> &'static str {
        match self {
            Preset::Auto => "auto",
            Preset::Paper => "paper",
            Preset::Urdf => "urdf",
        }
    }

    /// The engine configuration this preset gives when the scenario names none.
    pub fn engine(self) -> crate::plant::engine::EngineConfig {
        match self {
            Preset::Paper => crate::plant::engine::EngineConfig::default(),
            Preset::Auto | Preset::Urdf => chain_engine_default(),
        }
    }
}

/// What the controller believes the arm is (`--nominal`).
#[derive(Debug, Clone, PartialEq)]
pub enum NominalSpec {
    /// `paper` for the paper's two-link family, `urdf` for any other arm (the default).
    Auto,
    /// The paper's closed form with these parameters (`paper`: [`ArmParams::paper`]).
    Params(ArmParams),
    /// The true URDF's rigid-body part, without friction (`urdf`).
    Urdf,
    /// Another URDF's rigid-body part (e.g. the arm without its payload).
    Path(PathBuf),
}

impl NominalSpec {
    /// From the command line's word: `paper`, `urdf`, `auto` or a path.
    pub fn parse(s: &str) -> NominalSpec {
        match s {
            "paper" => NominalSpec::Params(ArmParams::paper()),
            "urdf" => NominalSpec::Urdf,
            "auto" => NominalSpec::Auto,
            p => NominalSpec::Path(PathBuf::from(p)),
        }
    }
}

impl serde::Serialize for NominalSpec {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            NominalSpec::Auto => s.serialize_str("auto"),
            NominalSpec::Params(p) => p.serialize(s),
            NominalSpec::Urdf => s.serialize_str("urdf"),
            NominalSpec::Path(p) => s.serialize_str(&p.display().to_string()),
        }
    }
}

impl<'de> serde::Deserialize<'de> for NominalSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        #[derive(serde::Deserialize)]
        #[serde(untagged)]
        enum Form {
            Params(ArmParams),
            Word(String),
        }
        Ok(match Form::deserialize(d)? {
            Form::Params(p) => NominalSpec::Params(p),
            Form::Word(w) => NominalSpec::parse(&w),
        })
    }
}

/// The controllers armlab ships.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// Sliding mode control with the nominal model (eq. 10/13, zeta_hat = 0).
    #[default]
    Smc,
    /// SMC plus the offline-trained network, frozen (Theorem 1).
    Nnsmc,
    /// NNSMC adapted online by the Lyapunov laws with projection (default reading, Theorem 2).
    Annsmc,
    /// ANNSMC with the paper's printed equations: e' drives adaptation, MB = 1.35, MB2 = 2.
    AnnsmcLiteral,
    /// Baseline: computed torque on the nominal model, critically damped PD outer loop.
    Ctc,
    /// Baseline: independent-joint PID with nominal gravity compensation and anti-windup.
    Pid,
    /// Baseline: super-twisting SMC on the same sliding surface.
    Stsmc,
    /// Ablation: ANNSMC from the untrained initial weights, under the trained run's bound values.
    AnnsmcUntrained,
    /// Ablation: ANNSMC driven by S with the printed bounds MB = 1.35, MB2 = 2.
    AnnsmcPrintedBounds,
    /// Ablation: ANNSMC with only the output layer adapting (eta2 = 0).
    AnnsmcWkOnly,
    /// A user's own controller (`Experiment::custom`, a `Control`): what a report of such a
    /// run records, so that it never names a built-in law it did not run. armlab cannot build
    /// it again, so a rerun of such a report is refused by name. Not a command-line value.
    #[value(skip)]
    Custom,
}

impl std::fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl ControllerKind {
    /// The name used in tables, file names and logs.
    pub fn as_str(self) -> &'static str {
        match self {
            ControllerKind::Smc => "smc",
            ControllerKind::Nnsmc => "nnsmc",
            ControllerKind::Annsmc => "annsmc",
            ControllerKind::AnnsmcLiteral => "annsmc-literal",
            ControllerKind::Ctc => "ctc",
            ControllerKind::Pid => "pid",
            ControllerKind::Stsmc => "stsmc",
            ControllerKind::AnnsmcUntrained => "annsmc-untrained",
            ControllerKind::AnnsmcPrintedBounds => "annsmc-printed-bounds",
            ControllerKind::AnnsmcWkOnly => "annsmc-wk-only",
            ControllerKind::Custom => "custom",
        }
    }

    /// The paper's controllers, in the order of its Table 1 (and the default sweep).
    pub const PAPER: [ControllerKind; 4] = [ControllerKind::Smc, ControllerKind::Nnsmc, ControllerKind::Annsmc, ControllerKind::AnnsmcLiteral];
    /// The baselines (not in the paper).
    pub const BASELINES: [ControllerKind; 3] = [ControllerKind::Ctc, ControllerKind::Pid, ControllerKind::Stsmc];
    /// The ablations of ANNSMC.
    pub const ABLATIONS: [ControllerKind; 3] = [ControllerKind::AnnsmcUntrained, ControllerKind::AnnsmcPrintedBounds, ControllerKind::AnnsmcWkOnly];

    /// Every controller, in the order of the comparison's three tables.
    pub const ALL: [ControllerKind; 10] = [
        ControllerKind::Smc,
        ControllerKind::Nnsmc,
        ControllerKind::Annsmc,
        ControllerKind::AnnsmcLiteral,
        ControllerKind::Ctc,
        ControllerKind::Pid,
        ControllerKind::Stsmc,
        ControllerKind::AnnsmcUntrained,
        ControllerKind::AnnsmcPrintedBounds,
        ControllerKind::AnnsmcWkOnly,
    ];

    /// Whether it needs network weights (the untrained ablation needs them for its bounds).
    pub fn needs_weights(self) -> bool {
        !matches!(self, ControllerKind::Smc | ControllerKind::Ctc | ControllerKind::Pid | ControllerKind::Stsmc | ControllerKind::Custom)
    }
}

/// Initial joint state.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InitialState {
    /// Positions (rad or m); absent: 0 on the paper's family (the paper starts there), the
    /// reference's centres on any other arm (inside its limits).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub q: Option<PerJoint>,
    /// Velocities (rad/s or m/s); the paper starts at 0.
    pub qd: PerJoint,
}

impl Default for InitialState {
    fn default() -> Self {
        InitialState { q: None, qd: PerJoint::all(0.0) }
    }
}

/// The steps of a run of `duration` seconds at step `dt` (a whole number: `validate` checks).
pub fn steps(duration: f64, dt: f64) -> usize {
    (duration / dt).round() as usize
}

/// Everything that determines a run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// The true arm.
    pub urdf: PathBuf,
    /// The named set of defaults for what this scenario leaves out ([`crate::preset`]):
    /// `paper` (the paper's setup, its two-link family only), `urdf` (any arm's own), or
    /// `auto` (`paper` on the family, `urdf` otherwise). A resolved scenario records the one
    /// used, never `auto`.
    pub preset: Preset,
    /// Which engine simulates it.
    pub plant: PlantKind,
    /// Which controller drives it.
    pub controller: ControllerKind,
    /// Sliding-surface and switching gains.
    pub gains: SlidingGains,
    /// Control and plant step (s); zero-order hold on the torque.
    pub dt: f64,
    /// Run length (s); must be a whole number of steps.
    pub duration: f64,
    /// Seed of every random stream of the run.
    pub seed: u64,
    /// Disturbance amplitude `a_i` (N m or N): `tau_d,i` uniform in `[-a_i, a_i]` per joint per
    /// step. Absent: the paper's "random noise with a value of unity" (1 N m on every joint) on
    /// its family; on any other arm `M_ii(c) x 1 rad/s^2` with the true arm's inertia at the
    /// reference's centre, so that every joint, a wrist of 1e-4 kg m^2 as a shoulder of
    /// 3 kg m^2, is shaken by the same acceleration (a 1 N m kick on such a wrist would be
    /// 10^4 rad/s^2, and no controller of the paper rejects that).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub disturbance: Option<PerJoint>,
    /// Measurement noise (default off).
    pub measurement_noise: MeasurementNoise,
    /// Initial state.
    pub initial: InitialState,
    /// The desired trajectory; absent: the paper's on its family, per-joint sines inside the
    /// limits on any other arm (`reference::Sines::defaults_for`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference: Option<Reference>,
    /// The model the controller believes in (`auto`: the paper's on its family, the URDF's
    /// rigid bodies otherwise).
    pub nominal: NominalSpec,
    /// The link the chain starts at (absent: the URDF's root); the movable joints above it are
    /// welded at 0 or their `locks` value.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub root: Option<String>,
    /// The tip link of the chain (absent: the default of `chain`: the leaf reached through the
    /// most actuated joints, a gripper's short branches welded). A resolved scenario records
    /// the tip chosen.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tip: Option<String>,
    /// Values (rad or m) of movable joints off the chain, which are welded (default 0, or the
    /// nearer limit when 0 is outside the limits). A resolved scenario records every welded
    /// joint's value, the automatic ones included.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub locks: Vec<(String, f64)>,
    /// Folders that hold ROS packages, for `package://NAME/...` mesh URIs (searched before
    /// `ROS_PACKAGE_PATH` and the URDF's own folders).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub package_paths: Vec<PathBuf>,
    /// Settling band for the settling-time measure (rad).
    pub settle_band: f64,
    /// A run whose joint speed exceeds this (rad/s) is declared diverged.
    pub max_velocity: f64,
    /// The engine's configuration, every field honoured on every arm or refused: each field
    /// absent takes the preset's (6 solver iterations with limits always on for `paper`,
    /// [`chain_engine_default`] for `urdf`, chosen by closed-loop parity, see BENCHMARKS.md). A
    /// resolved scenario records every field ([`Scenario::engine_config`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub engine: Option<crate::plant::engine::EngineSpec>,
    /// Steps between logged samples in the MCAP (20 = 50 Hz at dt = 1 ms; 1 = every step).
    /// Measures are always computed on every step.
    pub log_every: usize,
    /// Weights file for the neural controllers (trained first when absent).
    pub weights: Option<PathBuf>,
    /// The offline stage's settings.
    pub training: TrainingConfig,
    /// The online stage's constants.
    pub adaptive: AdaptiveConfig,
    /// Computed-torque baseline's bandwidth.
    pub ctc: CtcGains,
    /// PID baseline's gains.
    pub pid: PidGains,
    /// Super-twisting baseline's gains.
    pub stsmc: StsmcGains,
}

impl Default for Scenario {
    fn default() -> Self {
        Scenario {
            urdf: PathBuf::from("urdf/two_link.urdf"),
            preset: Preset::Auto,
            plant: PlantKind::Rapier,
            controller: ControllerKind::Smc,
            gains: SlidingGains::default(),
            dt: 0.001,
            duration: 20.0,
            seed: 1,
            disturbance: None,
            measurement_noise: MeasurementNoise::default(),
            initial: InitialState::default(),
            reference: None,
            nominal: NominalSpec::Auto,
            root: None,
            tip: None,
            locks: Vec::new(),
            package_paths: Vec::new(),
            settle_band: 0.02,
            max_velocity: 100.0,
            engine: None,
            log_every: 20,
            weights: None,
            training: TrainingConfig::default(),
            adaptive: AdaptiveConfig::default(),
            ctc: CtcGains::default(),
            pid: PidGains::default(),
            stsmc: StsmcGains::default(),
        }
    }
}

impl Scenario {
    /// Reads a scenario from TOML; absent fields keep their defaults.
    pub fn from_toml_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "reading scenario", e))?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// Parses scenario TOML; `source` names it in errors.
    pub fn from_toml_str(text: &str, source: &str) -> Result<Self> {
        if let Ok(table) = text.parse::<toml::Table>() {
            check_retired(|k| table.contains_key(k), source)?;
        }
        let s: Scenario = toml::from_str(text).map_err(|e| Error::ScenarioParse {
            file: source.to_string(),
            reason: e.to_string().trim().to_string(),
        })?;
        s.validate()?;
        Ok(s)
    }

    /// The number of control steps.
    pub fn steps(&self) -> usize {
        steps(self.duration, self.dt)
    }

    /// Checks every field's domain; the error names the field and the value.
    pub fn validate(&self) -> Result<()> {
        let pos = |field: &str, v: f64| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::param(field, v, "must be a positive finite number"))
            }
        };
        let nonneg = |field: &str, v: f64| -> Result<()> {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(Error::param(field, v, "must be >= 0 and finite"))
            }
        };
        pos("dt", self.dt)?;
        pos("duration", self.duration)?;
        let n = self.duration / self.dt;
        if (n - n.round()).abs() > 1e-6 * n.max(1.0) || n.round() < 1.0 {
            return Err(Error::param(
                "dt",
                self.dt,
                format!("must divide the duration {} s into a whole number of steps (got {n})", self.duration),
            ));
        }
        if n > 1e9 {
            return Err(Error::param("duration", self.duration, format!("{n:.0} steps is more than armlab will record")));
        }
        if let Some(d) = &self.disturbance {
            d.check("disturbance", |v| v.is_finite() && v >= 0.0, "must be >= 0 and finite")?;
        }
        nonneg("measurement_noise.q_std", self.measurement_noise.q_std)?;
        nonneg("measurement_noise.qd_std", self.measurement_noise.qd_std)?;
        pos("settle_band", self.settle_band)?;
        pos("max_velocity", self.max_velocity)?;
        if self.log_every == 0 {
            return Err(Error::param("log_every", self.log_every, "must be at least 1 (1 = log every step)"));
        }
        if let Some(q) = &self.initial.q {
            q.check("initial.q", f64::is_finite, "must be finite")?;
        }
        self.initial.qd.check("initial.qd", f64::is_finite, "must be finite")?;
        if let Some(r) = &self.reference {
            r.validate()?;
        }
        for (name, v) in &self.locks {
            if !v.is_finite() {
                return Err(Error::param(format!("locks.{name}"), v, "must be finite"));
            }
        }
        if let Some(e) = &self.engine {
            e.validate()?;
        }
        if let NominalSpec::Params(p) = &self.nominal {
            Self::validate_params(p)?;
        }
        self.training.validate()?;
        if let Some(t) = self.training.episode_s {
            let k = t / self.dt;
            if (k - k.round()).abs() > 1e-6 * k.max(1.0) || k.round() < 1.0 {
                return Err(Error::param("training.episode_s", t, format!("must be a whole number of steps of dt = {} s (got {k})", self.dt)));
            }
        }
        self.adaptive.validate()?;
        self.ctc.validate()?;
        self.pid.validate()?;
        self.stsmc.validate()?;
        self.gains.validate()
    }

    /// The engine this scenario runs: its `[engine]` fields over its preset's engine.
    pub fn engine_config(&self) -> crate::plant::engine::EngineConfig {
        let base = self.preset.engine();
        self.engine.as_ref().map_or_else(|| base.clone(), |e| e.over(&base))
    }

    fn validate_params(p: &ArmParams) -> Result<()> {
        let pos = |field: &str, v: f64| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::param(field, v, "must be a positive finite number"))
            }
        };
        for (f, v) in [
            ("nominal.m1", p.m1),
            ("nominal.m2", p.m2),
            ("nominal.l1", p.l1),
            ("nominal.l2", p.l2),
            ("nominal.i1", p.i1),
            ("nominal.i2", p.i2),
        ] {
            pos(f, v)?;
        }
        if !(p.g.is_finite() && p.g >= 0.0) {
            return Err(Error::param("nominal.g", p.g, "must be >= 0 and finite"));
        }
        for (f, v) in [("nominal.lc1", p.lc1), ("nominal.lc2", p.lc2)] {
            if !v.is_finite() {
                return Err(Error::param(f, v, "must be finite"));
            }
        }
        Ok(())
    }
}
