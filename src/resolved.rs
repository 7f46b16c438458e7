//! The resolved experiment's values: a [`Scenario`] with every choice made for its arm. Where the
//! scenario's type leaves a choice open, this one cannot: the preset is `paper` or `urdf` (never
//! `auto`), the nominal model one of the three it resolves to (never `auto`), the engine a full
//! configuration (not fields over a preset's), the initial state, the reference and the PID's
//! gains given (not absent), the chain's tip named. What the type does not enforce, the resolver
//! does, and tests/resolved.rs checks: per-joint values written one per joint (a `PerJoint` can
//! hold one value for all), the sines' four fields all given. [`crate::resolve`] builds it, once
//! per run; [`Resolved::record`] writes it back as the scenario a report records and an identity
//! hashes (a rerun reads that record as it reads any scenario file). (Bookkeeping; the gains
//! are eqs. 8-13's.)

use crate::controller::{AdaptiveConfig, CtcGains, PidGains, SlidingGains, StsmcGains};
use crate::joints::PerJoint;
use crate::plant::engine::EngineConfig;
use crate::plant::PlantKind;
use crate::preset::{Applied, ResolvedNominal};
use crate::reference::Reference;
use crate::scenario::{ControllerKind, InitialState, MeasurementNoise, Scenario, TrainingConfig};
use std::path::PathBuf;

/// Every value a run uses, resolved for its arm (see the module note). The fields that stay
/// optional say something definite: `root` absent is the URDF's own root; `weights` absent is
/// a run whose network, if it has one, is handed to the executor (trained first by the caller,
/// as `run`, `compare` and `Experiment` do) or a controller without one; in `training`, an
/// absent `hidden` is the weights file's width (given only with a weights file), and an absent
/// `episode_s` the run's duration (kept as written, so that reports stay byte-identical).
#[derive(Debug, Clone, PartialEq)]
pub struct Resolved {
    pub urdf: PathBuf,
    pub preset: Applied,
    pub plant: PlantKind,
    pub controller: ControllerKind,
    /// The sliding gains, one value per joint.
    pub gains: SlidingGains,
    pub dt: f64,
    pub duration: f64,
    pub seed: u64,
    /// Disturbance amplitude (N m or N), as given or defaulted: the paper's preset writes its
    /// scalar 1 N m (one value for every joint), any other arm one value per joint.
    pub disturbance: PerJoint,
    pub measurement_noise: MeasurementNoise,
    /// Initial positions and velocities, one per joint.
    pub initial_q: PerJoint,
    pub initial_qd: PerJoint,
    /// The reference; per-joint sines have every field given for every joint.
    pub reference: Reference,
    pub nominal: ResolvedNominal,
    pub root: Option<String>,
    /// The chain's tip link, as chosen.
    pub tip: String,
    /// Every welded joint's value, the automatic ones included.
    pub locks: Vec<(String, f64)>,
    pub package_paths: Vec<PathBuf>,
    pub settle_band: f64,
    pub max_velocity: f64,
    pub engine: EngineConfig,
    pub log_every: usize,
    pub weights: Option<PathBuf>,
    pub training: TrainingConfig,
    pub adaptive: AdaptiveConfig,
    pub ctc: CtcGains,
    pub pid: PidPlaced,
    pub stsmc: StsmcGains,
}

/// The PID baseline's gains, every one given or placed on the nominal inertia.
#[derive(Debug, Clone, PartialEq)]
pub struct PidPlaced {
    pub kp: PerJoint,
    pub ki: PerJoint,
    pub kd: PerJoint,
}

impl PidPlaced {
    /// As the controller and the scenario take them.
    pub fn gains(&self) -> PidGains {
        PidGains { kp: Some(self.kp.clone()), ki: Some(self.ki.clone()), kd: Some(self.kd.clone()) }
    }
}

impl Resolved {
    /// The scenario this experiment records: every value written explicitly, so that a rerun
    /// of it does not depend on the defaults of a later armlab.
    pub fn record(&self) -> Scenario {
        let r = self.clone();
        Scenario {
            urdf: r.urdf,
            preset: r.preset.preset(),
            plant: r.plant,
            controller: r.controller,
            gains: r.gains,
            dt: r.dt,
            duration: r.duration,
            seed: r.seed,
            disturbance: Some(r.disturbance),
            measurement_noise: r.measurement_noise,
            initial: InitialState { q: Some(r.initial_q), qd: r.initial_qd },
            reference: Some(r.reference),
            nominal: r.nominal.spec(),
            root: r.root,
            tip: Some(r.tip),
            locks: r.locks,
            package_paths: r.package_paths,
            settle_band: r.settle_band,
            max_velocity: r.max_velocity,
            engine: Some(r.engine.into()),
            log_every: r.log_every,
            weights: r.weights,
            training: r.training,
            adaptive: r.adaptive,
            ctc: r.ctc,
            pid: r.pid.gains(),
            stsmc: r.stsmc,
        }
    }

    /// The number of steps of the run.
    pub fn steps(&self) -> usize {
        crate::scenario::steps(self.duration, self.dt)
    }
}
