//! The two plants of any serial chain behind the [`Plant`] trait: the engine
//! ([`ChainRapierPlant`]) and its analytic RK4 twin ([`ChainPlant`], CRBA + RNEA forward
//! dynamics with the URDF's damping and regularised dry friction). Both work on slices in the
//! chain's joint order; this file only moves values between those slices and the loop's
//! vectors (sized once per run), so the per-step path allocates nothing. A run's engine is
//! built by [`build_checked_plant`], which checks its mass matrix at the initial state
//! (`mass_check.rs`) before the first step.

use super::chain_rapier::ChainRapierPlant;
use super::interface::{JointState, Plant, PlantKind};
use crate::chain::Chain;
use crate::dynamics::{ChainPlant, Model};
use crate::error::{Error, Result};
use nalgebra::DVector;

/// The engine behind the trait, with its step.
struct EnginePlant {
    engine: ChainRapierPlant,
    dt: f64,
    dof: usize,
}

impl Plant for EnginePlant {
    fn dof(&self) -> usize {
        self.dof
    }

    fn dt(&self) -> f64 {
        self.dt
    }

    fn state_into(&self, s: &mut JointState) {
        self.engine.state(s.q.as_mut_slice(), s.qd.as_mut_slice());
    }

    fn set_state(&mut self, s: &JointState) {
        self.engine.set_state(s.q.as_slice(), s.qd.as_slice());
    }

    fn step(&mut self, tau: &DVector<f64>) {
        self.engine.step(tau.as_slice());
    }

    fn name(&self) -> &'static str {
        "rapier"
    }
}

/// The analytic twin behind the trait. A step whose mass matrix is not positive definite leaves
/// the state non-finite, which the loop reports as a divergence.
struct AnalyticChain {
    plant: ChainPlant,
    /// NaNs of the joint count, the state of a failed step.
    nan: Vec<f64>,
}

impl Plant for AnalyticChain {
    fn dof(&self) -> usize {
        self.nan.len()
    }

    fn dt(&self) -> f64 {
        self.plant.dt()
    }

    fn state_into(&self, s: &mut JointState) {
        s.q.copy_from(self.plant.q());
        s.qd.copy_from(self.plant.qd());
    }

    fn set_state(&mut self, s: &JointState) {
        self.plant.set_state(s.q.as_slice(), s.qd.as_slice());
    }

    fn step(&mut self, tau: &DVector<f64>) {
        if self.plant.step(tau.as_slice()).is_err() {
            self.plant.set_state(&self.nan, &self.nan);
        }
    }

    fn name(&self) -> &'static str {
        "analytic"
    }
}

/// Builds the plant of `kind` for `chain` (read from `urdf_text`) at step `dt` (s) with the
/// engine's configuration `engine`.
pub fn build_chain_plant(
    kind: PlantKind,
    urdf_text: &str,
    chain: &Chain,
    dt: f64,
    engine: &super::engine::EngineConfig,
) -> Result<Box<dyn Plant>> {
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(Error::param("dt", dt, "must be a positive number of seconds"));
    }
    engine.validate()?;
    let dof = chain.dof();
    Ok(match kind {
        PlantKind::Rapier => Box::new(EnginePlant { engine: ChainRapierPlant::with_config(urdf_text, chain, dt, engine)?, dt, dof }),
        PlantKind::Analytic => Box::new(AnalyticChain { plant: ChainPlant::new(Model::from_chain(chain), dt), nan: vec![f64::NAN; dof] }),
    })
}

/// [`build_chain_plant`] for a run: the engine is checked at the initial positions `q0`
/// against the chain's model (`super::mass_check::check`) and refused with a named error when
/// it is not the URDF's arm. `perturb` is a test hook: (chain joint, factor) scales that
/// joint's body in the engine before the check (`ChainRapierPlant::scale_body_mass`).
pub fn build_checked_plant(
    kind: PlantKind,
    urdf_text: &str,
    chain: &Chain,
    dt: f64,
    engine: &super::engine::EngineConfig,
    q0: &[f64],
    perturb: Option<(usize, f64)>,
) -> Result<Box<dyn Plant>> {
    if kind != PlantKind::Rapier {
        return build_chain_plant(kind, urdf_text, chain, dt, engine);
    }
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(Error::param("dt", dt, "must be a positive number of seconds"));
    }
    engine.validate()?;
    let mut plant = ChainRapierPlant::with_config(urdf_text, chain, dt, engine)?;
    if let Some((joint, factor)) = perturb
        && !plant.scale_body_mass(joint, factor)
    {
        return Err(Error::param("perturb", format!("({joint}, {factor})"), "names no joint of the chain, or a factor that is not positive"));
    }
    super::mass_check::check(&mut plant, chain, q0)?;
    Ok(Box::new(EnginePlant { engine: plant, dt, dof: chain.dof() }))
}
