//! The network of section 3.2: `y = Wk^T sigma(Wj^T x_bar)`, a sigmoid hidden layer and a linear
//! output of `N`, the arm's joint count (the estimates zeta_hat_i of eq. 12). It knows nothing of control: forward
//! pass, backpropagation of a squared error, seeded initialisation.
//!
//! **READING:** the input is `x_bar = [q1, q1', q2, q2', ..., qN, qN', 1]`, the state plus a bias
//! input (the paper says "state input variables"), so `Wj` is (2N+1) x H and `Wk` is H x N. The
//! paper's arm has H = 5 (a square `Wj`); any arm defaults to H = 2N + 1, the same rule: one
//! hidden unit per input (see [`default_hidden`]).
//!
//! The weights are `DMatrix` (N and H are run-time values); the passes below write their
//! intermediate vectors into stack buffers of at most [`MAX_HIDDEN`] units (and the output into
//! a vector the caller sized) and sum in the order nalgebra's fixed-size products do, so the
//! two-link network keeps the bits it had as 5 x 5 and 5 x 2 static matrices, and no pass
//! allocates.

use crate::error::{Error, Result};
use crate::rng::{SeededRng, Stream};
use nalgebra::{DMatrix, DVector};

/// The largest hidden layer armlab accepts (the stack buffers' size).
pub const MAX_HIDDEN: usize = 64;

/// Refuses a hidden width outside 1..=[`MAX_HIDDEN`], or no joints, naming the value.
pub fn check_hidden(n: usize, hidden: usize) -> Result<()> {
    if n == 0 {
        return Err(Error::param("network", n, "joints: a network needs at least one output"));
    }
    if hidden == 0 || hidden > MAX_HIDDEN {
        return Err(Error::param("training.hidden", hidden, format!("hidden units must be 1 to {MAX_HIDDEN}")));
    }
    Ok(())
}

/// The default hidden width for `n` joints: one unit per input, `2n + 1` (5 on two joints, the
/// paper's), at most [`MAX_HIDDEN`] (from 32 joints on), so that every arm has a default.
pub fn default_hidden(n: usize) -> usize {
    (2 * n + 1).min(MAX_HIDDEN)
}

/// The network's input `x_bar = [q1, q1', ..., qN, qN', 1]`, flat (owned, or in a buffer the
/// caller keeps: [`Input::in_buffer`], which allocates nothing once the buffer has its size).
#[derive(Debug, Clone, PartialEq)]
pub struct Input<'a> {
    x: std::borrow::Cow<'a, [f64]>,
}

/// The number of inputs of a network for `n` joints, bias included.
pub const fn input_len(n: usize) -> usize {
    2 * n + 1
}

fn fill_input(q: &DVector<f64>, qd: &DVector<f64>, out: &mut Vec<f64>) {
    let n = q.len();
    out.resize(input_len(n), 0.0);
    let (q, qd) = (q.as_slice(), &qd.as_slice()[..n]);
    for (pair, (a, b)) in out.chunks_exact_mut(2).zip(q.iter().zip(qd)) {
        pair[0] = *a;
        pair[1] = *b;
    }
    out[2 * n] = 1.0;
}

impl<'a> Input<'a> {
    /// `x_bar` of a state, written into `buf` (cleared first).
    pub fn in_buffer(q: &DVector<f64>, qd: &DVector<f64>, buf: &'a mut Vec<f64>) -> Self {
        fill_input(q, qd, buf);
        Input { x: std::borrow::Cow::Borrowed(buf.as_slice()) }
    }

    /// The number of inputs, bias included.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Never empty (the bias input is always there).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Input `i` (0-based).
    pub fn get(&self, i: usize) -> f64 {
        self.x[i]
    }

    /// All of them, in order.
    pub fn as_slice(&self) -> &[f64] {
        &self.x
    }
}

/// `x_bar` of a state (a new vector; the controllers use [`Input::in_buffer`]).
pub fn input(q: &DVector<f64>, qd: &DVector<f64>) -> Input<'static> {
    let mut v = Vec::with_capacity(input_len(q.len()));
    fill_input(q, qd, &mut v);
    Input { x: std::borrow::Cow::Owned(v) }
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
pub struct Network {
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

impl Network {
    /// Seeded initialisation for `n` joints and `hidden` units (at most [`MAX_HIDDEN`]; more
    /// are refused with the value named): `Wj ~ N(0, sj^2)`, `Wk ~ N(0, sk^2)` (CONTROL.md: 0.5
    /// and 0.1), drawn column by column.
    pub fn random(n: usize, seed: u64, sj: f64, sk: f64, hidden: usize) -> Result<Self> {
        check_hidden(n, hidden)?;
        let mut rng = SeededRng::new(seed, Stream::Network);
        let wj = DMatrix::from_fn(input_len(n), hidden, |_, _| sj * rng.normal());
        let wk = DMatrix::from_fn(hidden, n, |_, _| sk * rng.normal());
        Ok(Network { wj, wk })
    }

    /// A network of given weights for `n` joints; the error names what is wrong with their
    /// shapes.
    pub fn from_weights(n: usize, wj: DMatrix<f64>, wk: DMatrix<f64>) -> Result<Self> {
        let h = wj.ncols();
        if n == 0 || wj.nrows() != input_len(n) || wk.nrows() != h || wk.ncols() != n || h == 0 || h > MAX_HIDDEN {
            return Err(Error::param(
                "network",
                format!("Wj {}x{}, Wk {}x{}", wj.nrows(), wj.ncols(), wk.nrows(), wk.ncols()),
                format!("an arm of {n} joints needs Wj {}xH and Wk Hx{n} with 1 <= H <= {MAX_HIDDEN}", input_len(n)),
            ));
        }
        Ok(Network { wj, wk })
    }

    /// The joint count it estimates for (its outputs).
    pub fn dof(&self) -> usize {
        self.wk.ncols()
    }

    /// Hidden units.
    pub fn hidden_len(&self) -> usize {
        self.wj.ncols()
    }

    /// Hidden activations `h = sigma(Wj^T x_bar)`: each column of `Wj` (contiguous) against
    /// `x_bar`, summed in order.
    pub fn hidden(&self, x: &Input) -> Hidden {
        let mut out = Hidden { h: [0.0; MAX_HIDDEN], len: self.hidden_len() };
        let xs = x.as_slice();
        for (hj, col) in out.h.iter_mut().zip(self.wj.as_slice().chunks_exact(self.wj.nrows())) {
            let mut acc = xs[0] * col[0];
            for (xi, wi) in xs[1..].iter().zip(&col[1..]) {
                acc += xi * wi;
            }
            *hj = sigmoid(acc);
        }
        out
    }

    /// `Wk^T h`, into `y` (of [`Network::dof`] entries): each column of `Wk` against `h`.
    fn output(&self, h: &Hidden, y: &mut DVector<f64>) {
        let hs = h.as_slice();
        for (yk, col) in y.iter_mut().zip(self.wk.as_slice().chunks_exact(self.wk.nrows())) {
            let mut acc = hs[0] * col[0];
            for (hj, wj) in hs[1..].iter().zip(&col[1..]) {
                acc += hj * wj;
            }
            *yk = acc;
        }
    }

    /// `Wk v` for a vector `v` of outputs, times `h (1 - h)` (the backward pass through the
    /// output layer and the sigmoid).
    pub fn back_to_hidden(&self, v: &DVector<f64>, h: &Hidden) -> Hidden {
        let mut out = Hidden { h: [0.0; MAX_HIDDEN], len: h.len };
        for j in 0..h.len {
            let mut acc = v[0] * self.wk[(j, 0)];
            for k in 1..self.dof() {
                acc += v[k] * self.wk[(j, k)];
            }
            let hj = h.h[j];
            out.h[j] = acc * (hj * (1.0 - hj));
        }
        out
    }

    /// The output `Wk^T h`, written into `y` (of [`Network::dof`] entries), and the hidden
    /// activations it came from.
    pub fn forward_into(&self, x: &Input, y: &mut DVector<f64>) -> Hidden {
        let h = self.hidden(x);
        self.output(&h, y);
        h
    }

    /// The output `Wk^T h` (a new vector) and the hidden activations it came from.
    pub fn forward(&self, x: &Input) -> (DVector<f64>, Hidden) {
        let mut y = DVector::zeros(self.dof());
        let h = self.forward_into(x, &mut y);
        (y, h)
    }

    /// Backpropagation of `L = |y(x) - target|^2`: returns `L` and its gradients.
    pub fn gradients(&self, x: &Input, target: &DVector<f64>) -> (f64, Gradients) {
        let (y, h) = self.forward(x);
        let err = y - target;
        let dy = 2.0 * &err; // dL/dy
        let wk = DMatrix::from_fn(h.len, self.dof(), |j, k| h.h[j] * dy[k]);
        let dh = self.back_to_hidden(&dy, &h);
        let wj = DMatrix::from_fn(x.len(), h.len, |i, j| x.get(i) * dh.h[j]);
        (err.norm_squared(), Gradients { wj, wk })
    }

    /// One SGD step of rate `lr` on `|y(x) - target|^2`, with `work` (of [`Network::dof`]
    /// entries) as scratch; returns the loss before the step. In place: the gradients are
    /// applied entry by entry, nothing is allocated.
    pub fn sgd_step(&mut self, x: &Input, target: &DVector<f64>, lr: f64, work: &mut DVector<f64>) -> f64 {
        let h = self.forward_into(x, work);
        // work = dy = 2 (y - target); the loss is |y - target|^2, summed as `norm_squared`.
        for k in 0..work.len() {
            work[k] -= target[k];
        }
        let loss = work.norm_squared();
        for k in 0..work.len() {
            work[k] *= 2.0;
        }
        let dy = &*work;
        let dh = self.back_to_hidden(dy, &h);
        let rows = self.wj.nrows();
        for (col, dhj) in self.wj.as_mut_slice().chunks_exact_mut(rows).zip(dh.as_slice()) {
            for (w, xi) in col.iter_mut().zip(x.as_slice()) {
                *w -= (xi * dhj) * lr;
            }
        }
        let rows = self.wk.nrows();
        for (col, dyk) in self.wk.as_mut_slice().chunks_exact_mut(rows).zip(dy.iter()) {
            for (w, hj) in col.iter_mut().zip(h.as_slice()) {
                *w -= (hj * dyk) * lr;
            }
        }
        loss
    }

    /// Whether every weight is finite.
    pub fn is_finite(&self) -> bool {
        self.wj.iter().chain(self.wk.iter()).all(|v| v.is_finite())
    }
}
