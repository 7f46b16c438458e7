//! Conventional sliding mode control (eq. 10, written in the form of eq. 13 with
//! `zeta_hat = 0`): the nominal model's equivalent control plus a boundary-layer switching term.

use super::{sliding_law, ControlOutput, Controller, Measurement, Nominal, Sliding};
use crate::reference::RefPoint;
use nalgebra::SVector;

/// SMC with the nominal model and no estimate of the unknown dynamics.
#[derive(Debug, Clone)]
pub struct Smc<const N: usize> {
    nominal: Nominal<N>,
    gains: Sliding<N>,
}

impl<const N: usize> Smc<N> {
    /// An SMC using `nominal` as its model of the arm.
    pub fn new(nominal: Nominal<N>, gains: Sliding<N>) -> Self {
        Smc { nominal, gains }
    }
}

impl<const N: usize> Controller<N> for Smc<N> {
    fn name(&self) -> &str {
        "smc"
    }

    fn control(&mut self, m: &Measurement<N>, r: &RefPoint<N>) -> ControlOutput<N> {
        sliding_law(&mut self.nominal, &self.gains, m, r, &SVector::zeros())
    }
}
