//! The network of section 3.2: `y = Wk^T sigma(Wj^T x_bar)`, a sigmoid hidden layer and a linear
//! output of `N` (the estimates zeta_hat_i of eq. 12). It knows nothing of control: forward
//! pass, backpropagation of a squared error, seeded initialisation.
//!
//! **READING:** the input is `x_bar = [q1, q1', q2, q2', ..., qN, qN', 1]`, the state plus a bias
//! input (the paper says "state input variables"), so `Wj` is (2N+1) x H and `Wk` is H x N. The
//! paper's arm has H = 5 (a square `Wj`); any arm defaults to H = 2N + 1, the same rule: one
//! hidden unit per input (see [`default_hidden`]).
//!
//! The weights are `DMatrix` (H is a run-time setting); the passes below write their
//! intermediate vectors into stack buffers of at most [`MAX_HIDDEN`] units and sum in the order
//! nalgebra's fixed-size products do, so the two-link network keeps the bits it had as 5 x 5
//! and 5 x 2 static matrices, and no pass allocates.

use crate::error::{Error, Result};
use crate::rng::{SeededRng, Stream};
use nalgebra::{DMatrix, SVector};

/// The largest hidden layer armlab accepts (the stack buffers' size).
pub const MAX_HIDDEN: usize = 64;

/// The default hidden width for `n` joints: one unit per input, `2n + 1` (5 on two joints, the
/// paper's).
pub fn default_hidden(n: usize) -> usize {
    2 * n + 1
}

/// The network's input `x_bar = [q1, q1', ..., qN, qN', 1]`, read without copying.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Input<const N: usize> {
    pub q: SVector<f64, N>,
    pub qd: SVector<f64, N>,
}

impl<const N: usize> Input<N> {
    /// The number of inputs, bias included.
    pub const LEN: usize = 2 * N + 1;

    /// Input `i` (0-based).
    pub fn get(&self, i: usize) -> f64 {
        if i == 2 * N {
            1.0
        } else if i.is_multiple_of(2) {
            self.q[i / 2]
        } else {
            self.qd[i / 2]
        }
    }
}

/// `x_bar` of a state.
pub fn input<const N: usize>(q: &SVector<f64, N>, qd: &SVector<f64, N>) -> Input<N> {
    Input { q: *q, qd: *qd }
}

/// The hidden activations (the first `len` entries are in use).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hidden {
    pub h: [f64; MAX_HIDDEN],
    pub len: usize,
}

impl Hidden {
    pub fn as_slice(&self) -> &[f64] {
        &self.h[..self.len]
    }
}

/// The two weight matrices: the network's whole adaptive state.
#[derive(Debug, Clone, PartialEq)]
pub struct Network<const N: usize> {
    /// Input-to-hidden weights ((2N+1) x H).
    pub wj: DMatrix<f64>,
    /// Hidden-to-output weights (H x N).
    pub wk: DMatrix<f64>,
}

/// Gradients of a loss with respect to both weight matrices.
#[derive(Debug, Clone, PartialEq)]
pub struct Gradients {
    pub wj: DMatrix<f64>,
    pub wk: DMatrix<f64>,
}

/// The logistic sigmoid.
pub fn sigmoid(s: f64) -> f64 {
    1.0 / (1.0 + (-s).exp())
}

impl<const N: usize> Network<N> {
    /// Seeded initialisation of `hidden` units: `Wj ~ N(0, sj^2)`, `Wk ~ N(0, sk^2)`
    /// (CONTROL.md: 0.5 and 0.1), drawn column by column.
    pub fn random(seed: u64, sj: f64, sk: f64, hidden: usize) -> Self {
        let mut rng = SeededRng::new(seed, Stream::Network);
        let wj = DMatrix::from_fn(Input::<N>::LEN, hidden, |_, _| sj * rng.normal());
        let wk = DMatrix::from_fn(hidden, N, |_, _| sk * rng.normal());
        Network { wj, wk }
    }

    /// A network of given weights; the error names what is wrong with their shapes.
    pub fn from_weights(wj: DMatrix<f64>, wk: DMatrix<f64>) -> Result<Self> {
        let h = wj.ncols();
        if wj.nrows() != Input::<N>::LEN || wk.nrows() != h || wk.ncols() != N || h == 0 || h > MAX_HIDDEN {
            return Err(Error::param(
                "network",
                format!("Wj {}x{}, Wk {}x{}", wj.nrows(), wj.ncols(), wk.nrows(), wk.ncols()),
                format!("an arm of {N} joints needs Wj {}xH and Wk Hx{N} with 1 <= H <= {MAX_HIDDEN}", Input::<N>::LEN),
            ));
        }
        Ok(Network { wj, wk })
    }

    /// Hidden units.
    pub fn hidden_len(&self) -> usize {
        self.wj.ncols()
    }

    /// Hidden activations `h = sigma(Wj^T x_bar)`.
    pub fn hidden(&self, x: &Input<N>) -> Hidden {
        let mut out = Hidden { h: [0.0; MAX_HIDDEN], len: self.hidden_len() };
        for j in 0..out.len {
            let mut acc = x.get(0) * self.wj[(0, j)];
            for i in 1..Input::<N>::LEN {
                acc += x.get(i) * self.wj[(i, j)];
            }
            out.h[j] = sigmoid(acc);
        }
        out
    }

    /// `Wk^T h`.
    fn output(&self, h: &Hidden) -> SVector<f64, N> {
        SVector::from_fn(|k, _| {
            let mut acc = h.h[0] * self.wk[(0, k)];
            for j in 1..h.len {
                acc += h.h[j] * self.wk[(j, k)];
            }
            acc
        })
    }

    /// `Wk v` for a vector `v` of outputs, times `h (1 - h)` (the backward pass through the
    /// output layer and the sigmoid).
    pub fn back_to_hidden(&self, v: &SVector<f64, N>, h: &Hidden) -> Hidden {
        let mut out = Hidden { h: [0.0; MAX_HIDDEN], len: h.len };
        for j in 0..h.len {
            let mut acc = v[0] * self.wk[(j, 0)];
            for k in 1..N {
                acc += v[k] * self.wk[(j, k)];
            }
            let hj = h.h[j];
            out.h[j] = acc * (hj * (1.0 - hj));
        }
        out
    }

    /// The output `Wk^T h` and the hidden activations it came from.
    pub fn forward(&self, x: &Input<N>) -> (SVector<f64, N>, Hidden) {
        let h = self.hidden(x);
        (self.output(&h), h)
    }

    /// Backpropagation of `L = |y(x) - target|^2`: returns `L` and its gradients.
    pub fn gradients(&self, x: &Input<N>, target: &SVector<f64, N>) -> (f64, Gradients) {
        let (y, h) = self.forward(x);
        let err = y - target;
        let dy = 2.0 * err; // dL/dy
        let wk = DMatrix::from_fn(h.len, N, |j, k| h.h[j] * dy[k]);
        let dh = self.back_to_hidden(&dy, &h);
        let wj = DMatrix::from_fn(Input::<N>::LEN, h.len, |i, j| x.get(i) * dh.h[j]);
        (err.norm_squared(), Gradients { wj, wk })
    }

    /// One SGD step of rate `lr` on `|y(x) - target|^2`; returns the loss before the step.
    /// In place: the gradients are applied entry by entry, nothing is allocated.
    pub fn sgd_step(&mut self, x: &Input<N>, target: &SVector<f64, N>, lr: f64) -> f64 {
        let (y, h) = self.forward(x);
        let err = y - target;
        let dy = 2.0 * err;
        let dh = self.back_to_hidden(&dy, &h);
        for j in 0..h.len {
            for i in 0..Input::<N>::LEN {
                self.wj[(i, j)] -= (x.get(i) * dh.h[j]) * lr;
            }
        }
        for k in 0..N {
            for j in 0..h.len {
                self.wk[(j, k)] -= (h.h[j] * dy[k]) * lr;
            }
        }
        err.norm_squared()
    }

    /// Whether every weight is finite.
    pub fn is_finite(&self) -> bool {
        self.wj.iter().chain(self.wk.iter()).all(|v| v.is_finite())
    }
}
