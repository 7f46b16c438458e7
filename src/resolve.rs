//! The resolver: a [`Scenario`] resolved once for its arm into a [`Setup`], the one type that
//! holds every value a run uses, typed and sized for the arm's joints: the preset and why, the
//! nominal model the controller believes (the paper's closed form, eqs. 1-4, or the chain's
//! recursive algorithms), the reference (the paper's sines or per-joint ones) and initial
//! state, the sliding gains (eqs. 8-13), the disturbance, the engine, the limits; and the
//! experiment's values as a [`Resolved`], in which no default is left open, whose record is the
//! scenario the report records and the identity hashes.
//! [`Setup::new`] is the resolver, one step per value; the executor (`crate::execute`) runs a
//! `Setup`, and `crate::run` holds its loop.

use crate::arm::Arm;
use crate::chain::Chain;
use crate::controller::nominal::Nominal;
use crate::controller::{CtcGains, Network, Sliding, SlidingGains, StsmcGains};
use crate::dynamics::Model;
use crate::error::{Error, Result};
use crate::joints::PerJoint;
use crate::plant::JointState;
use crate::plant::engine::EngineConfig;
use crate::preset::{Applied, Choice, ResolvedNominal};
use crate::resolved::{PidPlaced, Resolved};
use crate::reference::{PaperReference, Reference, Sines, Trajectory};
use crate::scenario::{ControllerKind, Scenario, TrainingConfig};
use crate::weights::untrained_network;
use nalgebra::DVector;

/// A scenario resolved for an arm: everything a run needs, typed and sized for its joints.
/// `resolved` holds every value as chosen; its record ([`Setup::scenario`]: every per-joint value
/// explicit, the arm's defaults filled in) is what the report records, so that a rerun does not
/// depend on the defaults of a later armlab. The loop's vectors (`initial`, `disturbance`,
/// `trajectory`, `gains`, `nominal`) are built from the same values once: change in `resolved`
/// only what they do not hold (the seed and the controller, as [`Setup::with_seed`] and
/// [`Setup::with_controller`] do; the training plan, the weights file, the duration).
#[derive(Debug, Clone)]
pub struct Setup {
    /// Every value of the experiment, resolved (its [`Resolved::record`] is the scenario the
    /// report records and the identity hashes).
    pub resolved: Resolved,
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
    /// What the default-centre rules did (`crate::singular`: default centres moved off
    /// aligned axes; `crate::static_torque`: moved to where gravity needs at most half of each
    /// joint's effort), for the report's notices.
    pub reference_notices: Vec<String>,
    /// What they found and could not mend (centres on aligned axes that no joint between can
    /// part, a reference along which gravity alone needs more than a joint's effort; given
    /// centres are only warned about), for the report's warnings.
    pub reference_warnings: Vec<String>,
    /// What a nominal file longer than the true arm lost at the true tip
    /// ([`Chain::nominal_cut_notice`]), for the header and the report.
    pub nominal_notice: Option<String>,
}

impl Setup {
    /// Resolves `s` for `arm`, one value at a time. Errors name the field: a per-joint value of
    /// the wrong count, the paper's model or reference on another arm, a nominal URDF whose
    /// chain differs, a reference or an initial position outside the limits, an engine field
    /// that cannot act.
    pub fn new(s: &Scenario, arm: Arm) -> Result<Self> {
        s.validate()?;
        // The preset: a fact of the scenario (or, for `auto`, of the arm), never of the flags.
        let choice = crate::preset::choose(s.preset, &arm.family, &arm.source)?;
        let (nominal, resolved_nominal, nominal_notice) = resolve_nominal(s, &arm, choice.preset)?;
        let limits = arm.limits();
        let (trajectory, reference, centre_rules) = resolve_reference(s, &arm, &choice, &limits)?;
        let initial = resolve_initial(s, &arm, &choice, &trajectory, &limits)?;
        let (gains, g) = resolve_gains(s, arm.dof(), &nominal, &trajectory)?;
        let (disturbance, disturbance_spec) = resolve_disturbance(s, &arm, &choice, &trajectory)?;
        let engine = resolve_engine(s, &arm, &choice, &limits)?;
        let chain = &arm.chain;
        let resolved = Resolved {
            urdf: s.urdf.clone(),
            preset: choice.preset,
            plant: s.plant,
            controller: s.controller,
            gains: g.sliding,
            dt: s.dt,
            duration: s.duration,
            seed: s.seed,
            disturbance: disturbance_spec,
            measurement_noise: s.measurement_noise,
            initial_q: PerJoint::each(initial.q.as_slice().to_vec()),
            initial_qd: PerJoint::each(initial.qd.as_slice().to_vec()),
            reference,
            nominal: resolved_nominal,
            // What the chain chose, so that a rerun reads the same chain whatever a later
            // armlab's defaults: the root when it is not the URDF's, the tip, and every welded
            // joint's value (the automatic ones included).
            root: (chain.chain_root != chain.root).then(|| chain.chain_root.clone()),
            tip: chain.tip.clone(),
            locks: chain.lock_values(),
            package_paths: s.package_paths.clone(),
            settle_band: s.settle_band,
            max_velocity: s.max_velocity,
            engine,
            log_every: s.log_every,
            weights: s.weights.clone(),
            training: TrainingConfig { hidden: g.hidden, ..s.training },
            adaptive: s.adaptive,
            ctc: g.ctc,
            pid: g.pid,
            stsmc: g.stsmc,
        };
        let effort = DVector::from_column_slice(&arm.effort());
        Ok(Setup {
            resolved,
            preset_why: choice.why,
            disturbance,
            limits,
            arm,
            nominal,
            gains,
            trajectory,
            initial,
            effort,
            engine_perturbation: None,
            reference_notices: centre_rules.iter().filter_map(|f| f.notice.clone()).collect(),
            reference_warnings: centre_rules.iter().filter_map(|f| f.warning.clone()).collect(),
            nominal_notice,
        })
    }

    /// The scenario this setup records: every value explicit (the report's, the identity's).
    pub fn scenario(&self) -> Scenario {
        self.resolved.record()
    }

    /// Loads the scenario's arm and resolves the scenario for it.
    pub fn from_scenario(s: &Scenario) -> Result<Self> {
        Setup::new(s, load_arm(s)?)
    }

    /// The preset this run uses, why, and every value it set (for the run's header).
    pub fn preset_summary(&self) -> String {
        // The disturbance per joint, as the loop applies it (a scalar scenario value is one
        // amplitude for every joint).
        let s = Scenario { disturbance: Some(PerJoint::each(self.disturbance.as_slice().to_vec())), ..self.scenario() };
        crate::preset::describe(&s, &self.preset_why)
    }

    /// The network before any training episode, as the training stage initialises it (its
    /// weights file's `initial_network` is this one).
    pub fn untrained_network(&self) -> Result<Network> {
        untrained_network(self.dof(), &self.resolved.training)
    }

    /// The arm's joint count.
    pub fn dof(&self) -> usize {
        self.effort.len()
    }

    /// The disturbance amplitudes as the resolved scenario writes them.
    pub fn disturbance_spec(&self) -> PerJoint {
        self.resolved.disturbance.clone()
    }

    /// The same setup with another seed (training episodes, seed sweeps).
    pub fn with_seed(&self, seed: u64) -> Setup {
        let mut s = self.clone();
        s.resolved.seed = seed;
        s
    }

    /// The same setup with another controller.
    pub fn with_controller(&self, c: ControllerKind) -> Setup {
        let mut s = self.clone();
        s.resolved.controller = c;
        s
    }
}

/// What the controller believes: the paper's closed form (its family only), the arm's own
/// URDF without friction, or a nominal file's chain (checked against the arm's, and cut at
/// the true tip with a notice when it is longer).
fn resolve_nominal(s: &Scenario, arm: &Arm, preset: Applied) -> Result<(Nominal, ResolvedNominal, Option<String>)> {
    let n = arm.dof();
    let resolved = crate::preset::nominal_for(&s.nominal, preset);
    let (nominal, notice) = match &resolved {
        ResolvedNominal::Params(p) => {
            if let Err(why) = &arm.family {
                return Err(Error::param(
                    "nominal",
                    "paper",
                    format!("the paper's closed form is valid only for its planar two-link family, and {} is not one: {why} (use --nominal urdf or a URDF path)", arm.source),
                ));
            }
            (Nominal::paper(*p, n)?, None)
        }
        ResolvedNominal::Urdf => (Nominal::chain_for(Model::from_chain(&arm.chain.without_friction()), n)?, None),
        ResolvedNominal::Path(p) => {
            let nominal_chain = Chain::nominal_of(p, &arm.chain, &s.locks)?;
            arm.chain.check_nominal(&nominal_chain)?;
            let notice = arm.chain.nominal_cut_notice(&nominal_chain);
            (Nominal::chain_for(Model::from_chain(&nominal_chain.without_friction()), n)?, notice)
        }
    };
    Ok((nominal, resolved, notice))
}

/// The reference, with the arm's defaults: on the paper's family its own (scalar amplitude and
/// frequency alone keep the paper's form), on any other arm per-joint sines inside the limits,
/// their default centres off aligned joint axes (`crate::singular`) and then where gravity
/// needs at most half of each joint's effort (`crate::static_torque`); given centres are kept.
/// Checked against the limits over the run; every per-joint value recorded explicitly.
fn resolve_reference(s: &Scenario, arm: &Arm, choice: &Choice, limits: &[Option<(f64, f64)>]) -> Result<(Trajectory, Reference, [crate::singular::Findings; 2])> {
    let n = arm.dof();
    let paper = choice.preset == Applied::Paper;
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
    let centre_given = matches!(&s.reference, Some(Reference::Sines(x)) if x.center.is_some());
    let findings = match &mut reference {
        Reference::Sines(sines) if !paper => {
            let (singular, moved) = crate::singular::apply(sines, !centre_given, &arm.chain);
            [singular, crate::static_torque::apply(sines, !centre_given, &arm.chain, &moved)]
        }
        _ => Default::default(),
    };
    let trajectory = reference.trajectory(n)?;
    let names = arm.joint_names();
    let name_refs: Vec<&str> = names.iter().map(String::as_str).collect();
    trajectory.check_limits(limits, &name_refs, s.duration, s.dt)?;
    let recorded = match &reference {
        Reference::Sines(sn) => {
            let full = |v: &PerJoint, f: &str| v.for_joints(n, f);
            let get = |v: &Option<PerJoint>, d: f64| v.clone().unwrap_or(PerJoint::all(d));
            Reference::Sines(Sines {
                center: Some(full(&get(&sn.center, 0.0), "reference.center")?),
                amplitude: Some(full(&get(&sn.amplitude, 0.0), "reference.amplitude")?),
                omega: Some(full(&get(&sn.omega, crate::reference::DEFAULT_OMEGA), "reference.omega")?),
                phase: Some(full(&get(&sn.phase, 0.0), "reference.phase")?),
            })
        }
        other => other.clone(),
    };
    Ok((trajectory, recorded, findings))
}

/// The initial state: the paper starts at rest at 0; any other arm at rest at the reference's
/// centres. A given position outside a joint's limits is refused.
fn resolve_initial(s: &Scenario, arm: &Arm, choice: &Choice, trajectory: &Trajectory, limits: &[Option<(f64, f64)>]) -> Result<JointState> {
    let n = arm.dof();
    let q0 = match &s.initial.q {
        Some(q) => q.vector(n, "initial.q")?,
        None if choice.preset == Applied::Paper => DVector::zeros(n),
        None => trajectory.center(),
    };
    let qd0 = s.initial.qd.vector(n, "initial.qd")?;
    let names = arm.joint_names();
    for (i, lim) in limits.iter().enumerate() {
        if let Some((lo, hi)) = lim
            && !(q0[i] >= *lo && q0[i] <= *hi)
        {
            return Err(Error::param("initial.q", q0[i], format!("is outside joint '{}' limits [{lo}, {hi}]", names[i])));
        }
    }
    Ok(JointState { q: q0, qd: qd0 })
}

/// Per-joint gains, explicit: the sliding gains (eqs. 8-13), the baselines' (CTC, STSMC), the
/// PID's placed on the nominal inertia at the reference's centre; and the network's width as
/// trained (`2n + 1` when not given; a weights file brings its own, so the scenario's stays as
/// given).
fn resolve_gains(s: &Scenario, n: usize, nominal: &Nominal, trajectory: &Trajectory) -> Result<(Sliding, Gains)> {
    let gains = s.gains.resolve(n)?;
    let sliding = SlidingGains { beta: s.gains.beta.for_joints(n, "gains.beta")?, k: s.gains.k.for_joints(n, "gains.k")?, ..s.gains.clone() };
    let ctc = CtcGains { omega: s.ctc.omega.for_joints(n, "ctc.omega")? };
    let stsmc = StsmcGains { l: s.stsmc.l.for_joints(n, "stsmc.l")?, ..s.stsmc.clone() };
    let mut nominal_for_pid = nominal.clone();
    let placed = s.pid.resolve(&mut nominal_for_pid, &trajectory.center());
    let each = |g: Option<PerJoint>, f: &str| g.ok_or_else(|| Error::param(f, "none", "was not placed on the nominal inertia"))?.for_joints(n, f);
    let pid = PidPlaced { kp: each(placed.kp, "pid.kp")?, ki: each(placed.ki, "pid.ki")?, kd: each(placed.kd, "pid.kd")? };
    let hidden = if s.weights.is_none() { Some(s.training.hidden_for(n)) } else { s.training.hidden };
    Ok((gains, Gains { sliding, ctc, stsmc, pid, hidden }))
}

/// The gains of [`resolve_gains`], per joint, and the network's width.
struct Gains {
    sliding: SlidingGains,
    ctc: CtcGains,
    stsmc: StsmcGains,
    pid: PidPlaced,
    hidden: Option<usize>,
}

/// The disturbance amplitude per joint: the paper's 1 N m on its family,
/// `M_ii(c)` x [`DEFAULT_DISTURBANCE_ACCEL`] at the reference's centre `c` otherwise.
fn resolve_disturbance(s: &Scenario, arm: &Arm, choice: &Choice, trajectory: &Trajectory) -> Result<(DVector<f64>, PerJoint)> {
    let n = arm.dof();
    let spec = match &s.disturbance {
        Some(d) => d.clone(),
        None if choice.preset == Applied::Paper => PerJoint::all(1.0),
        None => {
            let model = Model::from_chain(&arm.chain);
            let mut data = crate::dynamics::Data::new(&model);
            let m = crate::dynamics::crba(&model, &mut data, trajectory.center().as_slice());
            PerJoint::each((0..n).map(|i| m[(i, i)] * DEFAULT_DISTURBANCE_ACCEL).collect::<Vec<_>>())
        }
    };
    let v = spec.vector(n, "disturbance")?;
    Ok((v, spec))
}

/// The engine, field by field over the preset's; a changed field that cannot act on this arm
/// is refused, never recorded and ignored.
fn resolve_engine(s: &Scenario, arm: &Arm, choice: &Choice, limits: &[Option<(f64, f64)>]) -> Result<EngineConfig> {
    let base = choice.preset.engine();
    if let Some(spec) = &s.engine {
        spec.check_applies(&base, limits.iter().any(Option::is_some), &arm.source)?;
    }
    Ok(s.engine.as_ref().map_or_else(|| base.clone(), |e| e.over(&base)))
}

/// The acceleration (rad/s^2) the default disturbance of an arm outside the paper's family
/// imparts on each joint: its torque is `M_ii(c)` times this.
pub const DEFAULT_DISTURBANCE_ACCEL: f64 = 1.0;

/// Loads the scenario's arm (its URDF, root, tip and locks).
pub fn load_arm(s: &Scenario) -> Result<Arm> {
    Arm::load_rooted(&s.urdf, s.root.as_deref(), s.tip.as_deref(), &s.locks)
}
