//! The two plants of any serial chain behind the [`Plant`] trait of its joint count `N`: the
//! engine ([`ChainRapierPlant`]) and its analytic RK4 twin ([`ChainPlant`], CRBA + RNEA forward
//! dynamics with the URDF's damping and regularised dry friction). Both work on slices in the
//! chain's joint order; this file only moves values between those slices and `SVector<f64, N>`
//! on the stack, so the per-step path allocates nothing.

use super::{ChainRapierPlant, JointState, Plant, PlantKind};
use crate::chain::Chain;
use crate::dynamics::{ChainPlant, Model};
use crate::error::{Error, Result};
use nalgebra::SVector;

/// The engine behind the trait, with its step.
struct EnginePlant<const N: usize> {
    engine: ChainRapierPlant,
    dt: f64,
}

impl<const N: usize> Plant<N> for EnginePlant<N> {
    fn dt(&self) -> f64 {
        self.dt
    }

    fn state(&self) -> JointState<N> {
        let mut s = JointState::<N>::default();
        self.engine.state(s.q.as_mut_slice(), s.qd.as_mut_slice());
        s
    }

    fn set_state(&mut self, s: &JointState<N>) {
        self.engine.set_state(s.q.as_slice(), s.qd.as_slice());
    }

    fn step(&mut self, tau: &SVector<f64, N>) {
        self.engine.step(tau.as_slice());
    }

    fn name(&self) -> &'static str {
        "rapier"
    }
}

/// The analytic twin behind the trait. A step whose mass matrix is not positive definite leaves
/// the state non-finite, which the loop reports as a divergence.
struct AnalyticChain<const N: usize> {
    plant: ChainPlant,
}

impl<const N: usize> Plant<N> for AnalyticChain<N> {
    fn dt(&self) -> f64 {
        self.plant.dt()
    }

    fn state(&self) -> JointState<N> {
        JointState {
            q: SVector::from_column_slice(self.plant.q().as_slice()),
            qd: SVector::from_column_slice(self.plant.qd().as_slice()),
        }
    }

    fn set_state(&mut self, s: &JointState<N>) {
        self.plant.set_state(s.q.as_slice(), s.qd.as_slice());
    }

    fn step(&mut self, tau: &SVector<f64, N>) {
        if self.plant.step(tau.as_slice()).is_err() {
            let nan = [f64::NAN; N];
            self.plant.set_state(&nan, &nan);
        }
    }

    fn name(&self) -> &'static str {
        "analytic"
    }
}

/// Builds the plant of `kind` for `chain` (read from `urdf_text`) at step `dt` (s) with the
/// engine's configuration `engine`. The chain must have `N` joints.
pub fn build_chain_plant<const N: usize>(
    kind: PlantKind,
    urdf_text: &str,
    chain: &Chain,
    dt: f64,
    engine: &super::engine::EngineConfig,
) -> Result<Box<dyn Plant<N>>> {
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(Error::param("dt", dt, "must be a positive number of seconds"));
    }
    engine.validate()?;
    if chain.dof() != N {
        return Err(Error::param("dof", chain.dof(), format!("the plant was asked for {N} joints")));
    }
    Ok(match kind {
        PlantKind::Rapier => Box::new(EnginePlant::<N> { engine: ChainRapierPlant::with_config(urdf_text, chain, dt, engine)?, dt }),
        PlantKind::Analytic => Box::new(AnalyticChain::<N> { plant: ChainPlant::new(Model::from_chain(chain), dt) }),
    })
}
