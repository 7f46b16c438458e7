//! Conventional sliding mode control (eq. 10, written in the form of eq. 13 with
//! `zeta_hat = 0`): the nominal model's equivalent control plus a boundary-layer switching term.

use super::law::{sliding_law, ControlOutput, Controller, Measurement, Sliding};
use super::nominal::Nominal;
use crate::reference::RefPoint;
use nalgebra::DVector;

/// SMC with the nominal model and no estimate of the unknown dynamics.
#[derive(Debug, Clone)]
pub struct Smc {
    nominal: Nominal,
    gains: Sliding,
    /// `zeta_hat = 0`, of the arm's size.
    zero: DVector<f64>,
}

impl Smc {
    /// An SMC using `nominal` as its model of the arm.
    pub fn new(nominal: Nominal, gains: Sliding) -> Self {
        let zero = DVector::zeros(nominal.dof());
        Smc { nominal, gains, zero }
    }
}

impl Controller for Smc {
    fn name(&self) -> &str {
        "smc"
    }

    fn control(&mut self, m: &Measurement, r: &RefPoint, out: &mut ControlOutput) {
        sliding_law(&mut self.nominal, &self.gains, m, r, &self.zero, out);
    }
}
