//! Conventional sliding mode control (eq. 10, written in the form of eq. 13 with
//! `zeta_hat = 0`): the nominal model's equivalent control plus a boundary-layer switching term.

use super::{sliding_law, ControlOutput, Controller, Measurement, SlidingGains};
use crate::model::ArmParams;
use crate::reference::RefPoint;
use nalgebra::Vector2;

/// SMC with the nominal model and no estimate of the unknown dynamics.
#[derive(Debug, Clone)]
pub struct Smc {
    nominal: ArmParams,
    gains: SlidingGains,
}

impl Smc {
    /// An SMC using `nominal` as its model of the arm.
    pub fn new(nominal: ArmParams, gains: SlidingGains) -> Self {
        Smc { nominal, gains }
    }
}

impl Controller for Smc {
    fn name(&self) -> &str {
        "smc"
    }

    fn control(&mut self, m: &Measurement, r: &RefPoint) -> ControlOutput {
        sliding_law(&self.nominal, &self.gains, m, r, &Vector2::zeros())
    }
}
