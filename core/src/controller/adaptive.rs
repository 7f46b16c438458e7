//! ANNSMC (Theorem 2): the sliding law of eq. 13 with `zeta_hat = NN(x)`, the offline weights
//! injected and then adapted online by the Lyapunov laws of eq. 17 with the projection of
//! eq. 19, one Euler step per control step.
//!
//! Error signal `r = -B^T P s_err`, `h = sigma(Wj^T x_bar)`:
//! - `dWk/dt = eta1 h r^T` (H x N; 5 x 2 on the paper's arm),
//! - `dWj/dt = eta2 x_bar (h (1 - h) * (Wk r))^T` ((2N+1) x H; 5 x 5). **READING:** the paper's dWj (eq. 17) is
//!   not dimensionally consistent; this is the standard two-layer tuning law it abbreviates.
//!
//! Projection, for each of `(Wk, MB)` and `(Wj, MB2)` with Frobenius norms: keep `dW` if
//! `|W| < bound` or `<W, dW> <= 0`, else use `dW - (<W, dW>/|W|^2) W`; a weight that crosses the
//! bound from inside is scaled back onto it, and one outside it never moves further out.
//!
//! Two readings ship (CONTROL.md section 7):
//! - default (`annsmc`), **READING:** `s_err = S` and bounds `MB = max(1.35, 1.5 |Wk0|)`,
//!   `MB2 = max(2, 1.5 |Wj0|)` from the injected weights: with `e'` alone the position error is
//!   unobserved by the adaptation and drifts, and backprop weights of a real plant are far larger
//!   than 1.35, so the printed bounds do not hold the injected network: the projection shrinks
//!   and rotates Wk onto its bound within the first second (it does not freeze it), while |Wj|,
//!   injected far outside MB2 = 2, is only kept from growing (about 9.8 for all 20 s);
//! - literal (`annsmc-literal`): `s_err = e'` and `MB = 1.35`, `MB2 = 2` exactly as printed.
//!
//! Three ablations isolate the ingredients (issue 10, CONTROL.md section 9):
//! - `annsmc-untrained`: the network's initial weights (before any training episode) under the
//!   bound *values* `annsmc` computes from the trained weights;
//! - `annsmc-printed-bounds`: `s_err = S` with the printed bounds 1.35 and 2;
//! - `annsmc-wk-only`: `annsmc` with `eta2 = 0` (only the output layer adapts).

use super::nn::{Hidden, Input, Network};
use super::law::{sliding_law, Adaptation, ControlOutput, Controller, Measurement, NetworkView, Sliding};
use super::nominal::Nominal;
use crate::error::{Error, Result};
use crate::reference::RefPoint;
use nalgebra::{DMatrix, DVector};

/// What the adaptation law is driven by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ErrorSignal {
    /// The sliding variable `S = e' + beta e` (default reading).
    Sliding,
    /// The velocity error `e'` (as printed in eq. 17).
    VelocityError,
}

/// How the projection bounds are chosen.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundRule {
    /// `max(printed, scale * |W0|)` of the injected weights (default reading).
    FromInjected { scale: f64 },
    /// The printed constants `MB`, `MB2` as they are.
    Printed,
    /// Given values `(MB on |Wk|, MB2 on |Wj|)`.
    Given { wk: f64, wj: f64 },
}

impl BoundRule {
    /// The bounds `(on |Wk|, on |Wj|)` this rule sets for `injected` under `cfg`.
    pub fn bounds(self, cfg: &AdaptiveConfig, injected: &Network) -> (f64, f64) {
        match self {
            BoundRule::FromInjected { scale } => (cfg.mb.max(scale * injected.wk.norm()), cfg.mb2.max(scale * injected.wj.norm())),
            BoundRule::Printed => (cfg.mb, cfg.mb2),
            BoundRule::Given { wk, wj } => (wk, wj),
        }
    }
}

/// The default reading's bound rule.
pub const DEFAULT_BOUND_RULE: BoundRule = BoundRule::FromInjected { scale: 1.5 };

/// The constants of the online stage (section 4 of the paper, CONTROL.md section 7).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AdaptiveConfig {
    /// Output-layer adaptation rate eta1 (paper: 6).
    pub eta1: f64,
    /// Hidden-layer adaptation rate eta2 (paper: 1.5).
    pub eta2: f64,
    /// `P = p I` (paper: -50, from J = 100 I and A = I through J = -(A^T P + P A), eq. 18).
    pub p: f64,
    /// `B = b I` (paper: 1).
    pub b: f64,
    /// Printed bound on |Wk| (paper: 1.35).
    pub mb: f64,
    /// Printed bound on |Wj| (paper: 2).
    pub mb2: f64,
}

impl Default for AdaptiveConfig {
    fn default() -> Self {
        AdaptiveConfig {
            eta1: 6.0,
            eta2: 1.5,
            p: -50.0,
            b: 1.0,
            mb: 1.35,
            mb2: 2.0,
        }
    }
}

impl AdaptiveConfig {
    /// Checks the domains: rates >= 0, bounds > 0, everything finite.
    pub fn validate(&self) -> Result<()> {
        for (f, v) in [("adaptive.eta1", self.eta1), ("adaptive.eta2", self.eta2)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::param(f, v, "adaptation rate must be >= 0"));
            }
        }
        for (f, v) in [("adaptive.mb", self.mb), ("adaptive.mb2", self.mb2)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::param(f, v, "projection bound must be > 0"));
            }
        }
        for (f, v) in [("adaptive.p", self.p), ("adaptive.b", self.b)] {
            if !v.is_finite() {
                return Err(Error::param(f, v, "must be finite"));
            }
        }
        Ok(())
    }
}

/// One projected Euler step of eq. 19 on `w` with rate `dw` and `bound`; returns whether the
/// projection changed the update. In place, entry by entry, over the column-major storage; the
/// norms and the inner product are summed in exactly nalgebra's order (`norm`, `dot`), so the
/// weights are bit for bit what `w.norm()` and `w.dot(dw)` gave (NaN payloads aside), at a
/// fraction of the cost (their per-column views and generic iterators dominated the 7-DoF step).
pub fn projected_step(w: &mut DMatrix<f64>, dw: &DMatrix<f64>, bound: f64, dt: f64) -> bool {
    debug_assert_eq!(w.shape(), dw.shape(), "a weight matrix and its rate");
    let rows = w.nrows();
    let norm = norm_squared(w.as_slice(), rows).sqrt();
    let inner = dot(w.as_slice(), dw.as_slice(), rows);
    let projected = !(norm < bound || inner <= 0.0);
    let c = inner / (norm * norm);
    let ws = w.as_mut_slice();
    if projected {
        for (we, de) in ws.iter_mut().zip(dw.as_slice()) {
            *we += (de - *we * c) * dt;
        }
    } else {
        for (we, de) in ws.iter_mut().zip(dw.as_slice()) {
            *we += de * dt;
        }
    }
    // Once inside (the bound included), never outside; and from outside (injected weights
    // larger than the bound), never further out: the Euler step along the tangent would
    // otherwise creep outward by a second-order term `dt^2 |dW|^2` every step, which with
    // large rates (a large S at the start) is not small.
    let was_within = norm <= bound * (1.0 + 1e-12);
    let now = norm_squared(w.as_slice(), rows).sqrt();
    if was_within && now > bound {
        *w *= bound / now;
    } else if !was_within && now > norm {
        *w *= norm / now;
    }
    projected
}

/// One column's products added onto `res` in nalgebra's `dotx` order: eight accumulators over
/// the blocks of eight rows, folded in pairs (0+4, 1+5, 2+6, 3+7), then the rest one by one.
/// With fewer than eight rows the folded accumulators are `+0.0`, and adding `+0.0` leaves any
/// sum that is not `-0.0` unchanged; these sums start at `+0.0` and never reach `-0.0` (a sum of
/// finite numbers that is exactly zero is `+0.0`), so the short case skips them.
#[inline(always)]
fn dot_column_onto(mut res: f64, a: &[f64], b: &[f64]) -> f64 {
    let (mut ia, mut ib) = (a.chunks_exact(8), b.chunks_exact(8));
    if a.len() >= 8 {
        let mut acc = [0.0f64; 8];
        for (ca, cb) in (&mut ia).zip(&mut ib) {
            for k in 0..8 {
                acc[k] += ca[k] * cb[k];
            }
        }
        res += acc[0] + acc[4];
        res += acc[1] + acc[5];
        res += acc[2] + acc[6];
        res += acc[3] + acc[7];
    }
    for (x, y) in ia.remainder().iter().zip(ib.remainder()) {
        res += x * y;
    }
    res
}

/// `Matrix::dot` of two column-major matrices of `rows` rows: one running sum over the columns.
fn dot(a: &[f64], b: &[f64], rows: usize) -> f64 {
    if rows == 0 {
        return 0.0;
    }
    a.chunks_exact(rows).zip(b.chunks_exact(rows)).fold(0.0, |res, (ca, cb)| dot_column_onto(res, ca, cb))
}

/// `Matrix::norm_squared`: each column's sum from zero, then added to the total.
fn norm_squared(a: &[f64], rows: usize) -> f64 {
    if rows == 0 {
        return 0.0;
    }
    a.chunks_exact(rows).fold(0.0, |total, c| total + dot_column_onto(0.0, c, c))
}

/// The rates of eq. 17 before projection, for network `net`, input `x` and error signal
/// `s_err`, written into `dwk` (H x N) and `dwj` ((2N+1) x H), and `r = -B^T P s_err`
/// (`B^T P = b p I`) into `r`.
pub fn adaptation_rates(net: &Network, cfg: &AdaptiveConfig, x: &Input, s_err: &DVector<f64>, dwk: &mut DMatrix<f64>, dwj: &mut DMatrix<f64>, r: &mut DVector<f64>) {
    adaptation_rates_at(net, cfg, x, &net.hidden(x), s_err, dwk, dwj, r)
}

/// [`adaptation_rates`] with the hidden activations `h = sigma(Wj^T x_bar)` already computed
/// (the control step computed them for the same input and weights).
#[allow(clippy::too_many_arguments)]
pub fn adaptation_rates_at(
    net: &Network,
    cfg: &AdaptiveConfig,
    x: &Input,
    h: &Hidden,
    s_err: &DVector<f64>,
    dwk: &mut DMatrix<f64>,
    dwj: &mut DMatrix<f64>,
    r: &mut DVector<f64>,
) {
    let bp = cfg.b * cfg.p;
    // The diagonal product `(b p I) s_err`, summed as the 2 x 2 product did (the off-diagonal
    // zeros add nothing).
    for k in 0..r.len() {
        r[k] = -(s_err[k] * bp);
    }
    // Column by column over the column-major storage (what `dwk[(j, k)]` and `dwj[(i, j)]`
    // index), the same products.
    let rows = dwk.nrows();
    for (col, rk) in dwk.as_mut_slice().chunks_exact_mut(rows).zip(r.iter()) {
        for (d, hj) in col.iter_mut().zip(h.as_slice()) {
            *d = (hj * rk) * cfg.eta1;
        }
    }
    let dh = net.back_to_hidden(r, h);
    let rows = dwj.nrows();
    for (col, dhj) in dwj.as_mut_slice().chunks_exact_mut(rows).zip(dh.as_slice()) {
        for (d, xi) in col.iter_mut().zip(x.as_slice()) {
            *d = (xi * dhj) * cfg.eta2;
        }
    }
}

/// ANNSMC: NNSMC plus online Lyapunov adaptation with projection.
#[derive(Debug, Clone)]
pub struct Annsmc {
    name: &'static str,
    nominal: Nominal,
    gains: Sliding,
    cfg: AdaptiveConfig,
    signal: ErrorSignal,
    injected: Network,
    net: Network,
    /// Bounds on |Wk| and |Wj| in force.
    bounds: (f64, f64),
    dt: f64,
    /// The error signal of the last control step, used by `observe`.
    last_err: DVector<f64>,
    /// The network's output (zeta_hat) and `r` of the rates, of the arm's size, and the
    /// network's input buffer.
    zeta_hat: DVector<f64>,
    r: DVector<f64>,
    x: Vec<f64>,
    projecting: (bool, bool),
    /// Workspaces of the rates (H x N and (2N+1) x H), allocated once.
    dwk: DMatrix<f64>,
    dwj: DMatrix<f64>,
    /// The last control step's network input (q, q') and hidden activations (the weights have
    /// not moved since): `observe` at the same input reuses them instead of evaluating them again.
    last_q: DVector<f64>,
    last_qd: DVector<f64>,
    last_hidden: Option<Hidden>,
}

impl Annsmc {
    /// The default reading (`annsmc`): `s_err = S`, bounds from the injected weights.
    pub fn new(nominal: Nominal, gains: Sliding, cfg: AdaptiveConfig, injected: Network, dt: f64) -> Self {
        Self::build("annsmc", nominal, gains, cfg, ErrorSignal::Sliding, DEFAULT_BOUND_RULE, injected, dt)
    }

    /// `annsmc-untrained`: starts from `initial` (the weights before training) under the bound
    /// values that `annsmc` computes from `trained`.
    pub fn untrained(nominal: Nominal, gains: Sliding, cfg: AdaptiveConfig, trained: &Network, initial: Network, dt: f64) -> Self {
        let (wk, wj) = DEFAULT_BOUND_RULE.bounds(&cfg, trained);
        Self::build("annsmc-untrained", nominal, gains, cfg, ErrorSignal::Sliding, BoundRule::Given { wk, wj }, initial, dt)
    }

    /// `annsmc-printed-bounds`: `s_err = S` with the printed `MB = 1.35`, `MB2 = 2`.
    pub fn printed_bounds(nominal: Nominal, gains: Sliding, cfg: AdaptiveConfig, injected: Network, dt: f64) -> Self {
        Self::build("annsmc-printed-bounds", nominal, gains, cfg, ErrorSignal::Sliding, BoundRule::Printed, injected, dt)
    }

    /// `annsmc-wk-only`: the default reading with `eta2 = 0`.
    pub fn wk_only(nominal: Nominal, gains: Sliding, cfg: AdaptiveConfig, injected: Network, dt: f64) -> Self {
        let cfg = AdaptiveConfig { eta2: 0.0, ..cfg };
        Self::build("annsmc-wk-only", nominal, gains, cfg, ErrorSignal::Sliding, DEFAULT_BOUND_RULE, injected, dt)
    }

    /// The printed equations (`annsmc-literal`): `s_err = e'`, `MB = 1.35`, `MB2 = 2`.
    pub fn literal(nominal: Nominal, gains: Sliding, cfg: AdaptiveConfig, injected: Network, dt: f64) -> Self {
        Self::build("annsmc-literal", nominal, gains, cfg, ErrorSignal::VelocityError, BoundRule::Printed, injected, dt)
    }

    /// Any combination of error signal and bound rule.
    #[allow(clippy::too_many_arguments)]
    pub fn build(
        name: &'static str,
        nominal: Nominal,
        gains: Sliding,
        cfg: AdaptiveConfig,
        signal: ErrorSignal,
        rule: BoundRule,
        injected: Network,
        dt: f64,
    ) -> Self {
        let bounds = rule.bounds(&cfg, &injected);
        let n = nominal.dof();
        Annsmc {
            zeta_hat: DVector::zeros(n),
            r: DVector::zeros(n),
            x: Vec::with_capacity(crate::controller::nn::input_len(n)),
            last_q: DVector::zeros(n),
            last_qd: DVector::zeros(n),
            name,
            nominal,
            gains,
            cfg,
            signal,
            dwk: DMatrix::zeros(injected.wk.nrows(), injected.wk.ncols()),
            dwj: DMatrix::zeros(injected.wj.nrows(), injected.wj.ncols()),
            last_hidden: None,
            net: injected.clone(),
            injected,
            bounds,
            dt,
            last_err: DVector::zeros(n),
            projecting: (false, false),
        }
    }

    /// The current weights.
    pub fn network(&self) -> &Network {
        &self.net
    }

    /// The bounds on |Wk| and |Wj| in force.
    pub fn bounds(&self) -> (f64, f64) {
        self.bounds
    }
}

impl Controller for Annsmc {
    fn name(&self) -> &str {
        self.name
    }

    fn control(&mut self, m: &Measurement, r: &RefPoint, out: &mut ControlOutput) {
        let h = self.net.forward_into(&Input::in_buffer(&m.q, &m.qd, &mut self.x), &mut self.zeta_hat);
        self.last_q.copy_from(&m.q);
        self.last_qd.copy_from(&m.qd);
        self.last_hidden = Some(h);
        sliding_law(&mut self.nominal, &self.gains, m, r, &self.zeta_hat, out);
        self.last_err.copy_from(match self.signal {
            ErrorSignal::Sliding => &out.s,
            ErrorSignal::VelocityError => &out.de,
        });
    }

    fn observe(&mut self, prev: &Measurement, _applied: &DVector<f64>, _next: &Measurement) {
        let x = Input::in_buffer(&prev.q, &prev.qd, &mut self.x);
        let h = match self.last_hidden.take() {
            Some(h) if self.last_q == prev.q && self.last_qd == prev.qd => h,
            _ => self.net.hidden(&x),
        };
        adaptation_rates_at(&self.net, &self.cfg, &x, &h, &self.last_err, &mut self.dwk, &mut self.dwj, &mut self.r);
        let pk = projected_step(&mut self.net.wk, &self.dwk, self.bounds.0, self.dt);
        let pj = projected_step(&mut self.net.wj, &self.dwj, self.bounds.1, self.dt);
        self.projecting = (pk, pj);
    }

    fn reset(&mut self) {
        self.net.clone_from(&self.injected);
        self.last_hidden = None;
        self.last_err.fill(0.0);
        self.projecting = (false, false);
    }

    fn network(&self) -> Option<NetworkView<'_>> {
        let (wk_bound, wj_bound) = self.bounds;
        Some(NetworkView { net: &self.net, adaptive: Some(Adaptation { wk_bound, wj_bound, projecting: self.projecting }) })
    }
}

#[cfg(test)]
mod sums {
    use super::*;
    use crate::rng::{SeededRng, Stream};

    /// The hand-written sums are nalgebra's, bit for bit, for every shape from 1 x 1 to 20 x 16
    /// (fewer and more than eight rows, and multiples of eight), on values of mixed sign and
    /// magnitude; and the projected step equals the one written with nalgebra's `norm`/`dot`.
    #[test]
    fn the_sums_are_nalgebras_bit_for_bit() {
        let mut rng = SeededRng::new(7, Stream::Disturbance);
        for rows in 1..=20 {
            for cols in 1..=16 {
                let a = DMatrix::<f64>::from_fn(rows, cols, |_, _| rng.symmetric(1.0) * 10f64.powf(rng.symmetric(3.0)));
                let b = DMatrix::<f64>::from_fn(rows, cols, |_, _| rng.symmetric(1.0) * 10f64.powf(rng.symmetric(3.0)));
                assert_eq!(norm_squared(a.as_slice(), rows).to_bits(), a.norm_squared().to_bits(), "{rows} x {cols}");
                assert_eq!(dot(a.as_slice(), b.as_slice(), rows).to_bits(), a.dot(&b).to_bits(), "{rows} x {cols}");
                // The step itself against the nalgebra-written one, inside and beyond the bound.
                for bound in [0.5 * a.norm(), 2.0 * a.norm()] {
                    let (mut mine, mut theirs) = (a.clone(), a.clone());
                    let p = projected_step(&mut mine, &b, bound, 1e-3);
                    let q = reference_step(&mut theirs, &b, bound, 1e-3);
                    assert_eq!(p, q);
                    assert!(mine.iter().zip(theirs.iter()).all(|(x, y)| x.to_bits() == y.to_bits()), "{rows} x {cols}");
                }
            }
        }
    }

    /// The step as written before, with nalgebra's `norm`, `dot` and iterators.
    fn reference_step(w: &mut DMatrix<f64>, dw: &DMatrix<f64>, bound: f64, dt: f64) -> bool {
        let norm = w.norm();
        let inner = w.dot(dw);
        let projected = !(norm < bound || inner <= 0.0);
        let c = inner / (norm * norm);
        for (we, de) in w.iter_mut().zip(dw.iter()) {
            let step = if projected { de - *we * c } else { *de };
            *we += step * dt;
        }
        let was_within = norm <= bound * (1.0 + 1e-12);
        let now = w.norm();
        if was_within && now > bound {
            *w *= bound / now;
        } else if !was_within && now > norm {
            *w *= norm / now;
        }
        projected
    }
}
