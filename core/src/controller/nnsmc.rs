//! NNSMC (Theorem 1, eq. 13): the sliding law with `zeta_hat = NN(x)`. With frozen weights this
//! is the paper's non-adaptive controller; with a learning rate it is the offline stage's
//! trainer (section 6): after every step one SGD step on `|NN(x_k) - zeta_k|^2`, where `zeta_k`
//! is the measured gap of the step (`Nominal::measured_gap`), never the engine's internals.

use super::nn::{Input, Network};
use super::law::{sliding_law, ControlOutput, Controller, Measurement, NetworkView, Sliding};
use super::nominal::Nominal;
use crate::reference::RefPoint;
use nalgebra::DVector;

/// Sliding mode control with a neural estimate of the unknown dynamics.
#[derive(Debug, Clone)]
pub struct NnSmc {
    nominal: Nominal,
    gains: Sliding,
    /// The weights as injected (restored by `reset`).
    initial: Network,
    /// The weights in use.
    net: Network,
    /// SGD learning rate; `None` = frozen (NNSMC proper).
    learning_rate: Option<f64>,
    dt: f64,
    /// Sum of per-step losses and their count since the last `take_loss`.
    loss_sum: f64,
    loss_n: usize,
    /// The network's output (zeta_hat) and the SGD step's scratch, of the arm's size.
    zeta_hat: DVector<f64>,
    work: DVector<f64>,
    /// The network's input buffer.
    x: Vec<f64>,
}

impl NnSmc {
    /// NNSMC with frozen weights.
    pub fn frozen(nominal: Nominal, gains: Sliding, net: Network) -> Self {
        Self::new(nominal, gains, net, None, 0.0)
    }

    /// The training controller: NNSMC whose weights follow SGD at `lr`, for a loop of step `dt`.
    pub fn learning(nominal: Nominal, gains: Sliding, net: Network, lr: f64, dt: f64) -> Self {
        Self::new(nominal, gains, net, Some(lr), dt)
    }

    fn new(nominal: Nominal, gains: Sliding, net: Network, learning_rate: Option<f64>, dt: f64) -> Self {
        let n = nominal.dof();
        NnSmc {
            zeta_hat: DVector::zeros(n),
            work: DVector::zeros(n),
            x: Vec::with_capacity(super::nn::input_len(n)),
            nominal,
            gains,
            initial: net.clone(),
            net,
            learning_rate,
            dt,
            loss_sum: 0.0,
            loss_n: 0,
        }
    }

    /// The current weights.
    pub fn network(&self) -> &Network {
        &self.net
    }

    /// Mean training loss since the last call (rad^2/s^4), and resets it.
    pub fn take_loss(&mut self) -> f64 {
        let m = if self.loss_n > 0 { self.loss_sum / self.loss_n as f64 } else { 0.0 };
        self.loss_sum = 0.0;
        self.loss_n = 0;
        m
    }

    /// Keeps the learned weights as the new starting point (between training episodes).
    pub fn commit(&mut self) {
        self.initial.clone_from(&self.net);
    }
}

impl Controller for NnSmc {
    fn name(&self) -> &str {
        "nnsmc"
    }

    fn control(&mut self, m: &Measurement, r: &RefPoint, out: &mut ControlOutput) {
        self.net.forward_into(&Input::in_buffer(&m.q, &m.qd, &mut self.x), &mut self.zeta_hat);
        sliding_law(&mut self.nominal, &self.gains, m, r, &self.zeta_hat, out);
    }

    fn observe(&mut self, prev: &Measurement, applied: &DVector<f64>, next: &Measurement) {
        if let Some(lr) = self.learning_rate {
            let zeta = self.nominal.measured_gap(&prev.q, &prev.qd, applied, &next.qd, self.dt);
            self.loss_sum += self.net.sgd_step(&Input::in_buffer(&prev.q, &prev.qd, &mut self.x), zeta, lr, &mut self.work);
            self.loss_n += 1;
        }
    }

    fn reset(&mut self) {
        self.net.clone_from(&self.initial);
    }

    fn network(&self) -> Option<NetworkView<'_>> {
        Some(NetworkView { net: &self.net, adaptive: None })
    }
}
