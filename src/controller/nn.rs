//! The network of section 3.2: `y = Wk^T sigma(Wj^T x_bar)`, a sigmoid hidden layer of 5 units
//! and a linear output of 2 (the estimates zeta_hat_1, zeta_hat_2 of eq. 12). It knows nothing
//! of control: forward pass, backpropagation of a squared error, seeded initialisation.
//!
//! **READING:** the input is `x_bar = [q1, q1', q2, q2', 1]`, the state plus a bias input (the
//! paper says "state input variables"), so `Wj` is 5x5 and `Wk` is 5x2.

use crate::rng::{SeededRng, Stream};
use nalgebra::{SMatrix, SVector, Vector2};

/// Hidden units.
pub const HIDDEN: usize = 5;
/// Inputs, bias included.
pub const INPUTS: usize = 5;

/// Input-to-hidden weights (inputs x hidden).
pub type Wj = SMatrix<f64, INPUTS, HIDDEN>;
/// Hidden-to-output weights (hidden x outputs).
pub type Wk = SMatrix<f64, HIDDEN, 2>;
/// The input vector.
pub type Input = SVector<f64, INPUTS>;
/// The hidden activations.
pub type Hidden = SVector<f64, HIDDEN>;

/// The two weight matrices: the network's whole adaptive state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Network {
    pub wj: Wj,
    pub wk: Wk,
}

/// Gradients of a loss with respect to both weight matrices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gradients {
    pub wj: Wj,
    pub wk: Wk,
}

/// The logistic sigmoid.
pub fn sigmoid(s: f64) -> f64 {
    1.0 / (1.0 + (-s).exp())
}

/// `x_bar = [q1, q1', q2, q2', 1]`.
pub fn input(q: &Vector2<f64>, qd: &Vector2<f64>) -> Input {
    Input::new(q[0], qd[0], q[1], qd[1], 1.0)
}

impl Network {
    /// Seeded initialisation: `Wj ~ N(0, sj^2)`, `Wk ~ N(0, sk^2)` (CONTROL.md: 0.5 and 0.1).
    pub fn random(seed: u64, sj: f64, sk: f64) -> Self {
        let mut rng = SeededRng::new(seed, Stream::Network);
        let wj = Wj::from_fn(|_, _| sj * rng.normal());
        let wk = Wk::from_fn(|_, _| sk * rng.normal());
        Network { wj, wk }
    }

    /// Hidden activations `h = sigma(Wj^T x_bar)`.
    pub fn hidden(&self, x: &Input) -> Hidden {
        (self.wj.transpose() * x).map(sigmoid)
    }

    /// The output `Wk^T h` and the hidden activations it came from.
    pub fn forward(&self, x: &Input) -> (Vector2<f64>, Hidden) {
        let h = self.hidden(x);
        (self.wk.transpose() * h, h)
    }

    /// Backpropagation of `L = |y(x) - target|^2`: returns `L` and its gradients.
    pub fn gradients(&self, x: &Input, target: &Vector2<f64>) -> (f64, Gradients) {
        let (y, h) = self.forward(x);
        let err = y - target;
        let dy = 2.0 * err; // dL/dy
        let wk = h * dy.transpose();
        // dL/dh = Wk dL/dy; through the sigmoid: h (1 - h).
        let dh = (self.wk * dy).component_mul(&h.map(|v| v * (1.0 - v)));
        let wj = x * dh.transpose();
        (err.norm_squared(), Gradients { wj, wk })
    }

    /// One SGD step of rate `lr` on `|y(x) - target|^2`; returns the loss before the step.
    pub fn sgd_step(&mut self, x: &Input, target: &Vector2<f64>, lr: f64) -> f64 {
        let (loss, g) = self.gradients(x, target);
        self.wj -= g.wj * lr;
        self.wk -= g.wk * lr;
        loss
    }

    /// Whether every weight is finite.
    pub fn is_finite(&self) -> bool {
        self.wj.iter().chain(self.wk.iter()).all(|v| v.is_finite())
    }
}
