//! The online laws of eq. 17 on a hand-sized example, and the ablations' constructions.
//!
//! With `Wj = 0` every hidden unit is `sigma(0) = 1/2`; with `P = -50 I`, `B = I`,
//! `s_err = (0.1, -0.2)`: `r = -B^T P s_err = 50 s_err = (5, -10)`;
//! `dWk = eta1 h r^T = 6 * 1/2 * (5, -10) = (15, -30)` in every row;
//! with every row of `Wk` = (1, 0), `Wk r = 5` per unit, `h (1 - h) = 1/4`, so
//! `dWj = eta2 x (1/4 * 5)^T = 1.5 * 1.25 x = 1.875 x` in every column.

use armlab::controller::adaptive::{adaptation_rates, AdaptiveConfig};
use armlab::controller::nn::{input, Input};
use armlab::controller::{Annsmc, ControlOutput, Controller, Measurement, Network, Nominal, Sliding, SlidingGains};
use armlab::model::ArmParams;
use armlab::reference::RefPoint;
use nalgebra::{DMatrix, DVector};

/// A two-joint vector.
fn v2(a: f64, b: f64) -> DVector<f64> {
    DVector::from_column_slice(&[a, b])
}

/// The paper arm's shapes: `Wj` 5 x 5 (inputs x hidden), `Wk` 5 x 2 (hidden x outputs).
fn wj_zeros() -> DMatrix<f64> {
    DMatrix::zeros(5, 5)
}

fn wk_from_fn(f: impl FnMut(usize, usize) -> f64) -> DMatrix<f64> {
    DMatrix::from_fn(5, 2, f)
}

fn hand_net() -> Network {
    Network::from_weights(2, wj_zeros(), wk_from_fn(|_, c| if c == 0 { 1.0 } else { 0.0 })).unwrap()
}

/// The rates of eq. 17 into fresh matrices: `(r, dWk, dWj)`.
fn rates(net: &Network, cfg: &AdaptiveConfig, x: &Input, s_err: &DVector<f64>) -> (DVector<f64>, DMatrix<f64>, DMatrix<f64>) {
    let mut dwk = DMatrix::zeros(net.wk.nrows(), net.wk.ncols());
    let mut dwj = DMatrix::zeros(net.wj.nrows(), net.wj.ncols());
    let mut r = DVector::zeros(net.dof());
    adaptation_rates(net, cfg, x, s_err, &mut dwk, &mut dwj, &mut r);
    (r, dwk, dwj)
}

fn nominal() -> Nominal {
    Nominal::paper(ArmParams::paper(), 2).unwrap()
}

fn sliding() -> Sliding {
    SlidingGains::default().resolve(2).unwrap()
}

#[test]
fn rates_have_the_hand_computed_sign_and_value() {
    let cfg = AdaptiveConfig::default();
    assert_eq!((cfg.eta1, cfg.eta2, cfg.p, cfg.b), (6.0, 1.5, -50.0, 1.0));
    let (xq, xqd) = (v2(1.0, 2.0), v2(0.0, -1.0));
    let x = input(&xq, &xqd); // (q1, q1', q2, q2', 1) = (1, 0, 2, -1, 1)
    let (r, dwk, dwj) = rates(&hand_net(), &cfg, &x, &v2(0.1, -0.2));
    assert!((&r - v2(5.0, -10.0)).norm() < 1e-12, "r = {r}");
    for i in 0..5 {
        assert!((dwk[(i, 0)] - 15.0).abs() < 1e-12 && (dwk[(i, 1)] + 30.0).abs() < 1e-12, "dWk row {i}: {}", dwk.row(i));
    }
    let xv = [1.0, 0.0, 2.0, -1.0, 1.0];
    for a in 0..5 {
        for u in 0..5 {
            assert!((dwj[(a, u)] - 1.875 * xv[a]).abs() < 1e-12, "dWj[{a},{u}] = {}", dwj[(a, u)]);
        }
    }
    // eta2 = 0 (the wk-only ablation) stops the hidden layer, not the output layer.
    let (_, dwk0, dwj0) = rates(&hand_net(), &AdaptiveConfig { eta2: 0.0, ..cfg }, &x, &v2(0.1, -0.2));
    assert_eq!(dwk0, dwk);
    assert_eq!(dwj0, wj_zeros());
}

#[test]
fn one_adaptive_step_moves_the_estimate_against_the_sliding_error() {
    // S > 0 on joint 1 (ahead of the reference): the law raises zeta_hat_1, which lowers the
    // commanded acceleration (tau = M_n(-(f_n + zeta_hat) ...)): the sign that reduces S.
    let dt = 0.001;
    let big = Network::from_weights(2, DMatrix::from_element(5, 5, 0.01), DMatrix::from_element(5, 2, 0.01)).unwrap();
    let mut c = Annsmc::new(nominal(), sliding(), AdaptiveConfig::default(), big, dt);
    // x = (1, 0, 2, 0, 1); e' = 0 and beta = 5: S = 5 e. e = (0.02, -0.04) gives S = (0.1, -0.2).
    let m = Measurement { t: 0.0, q: v2(1.0, 2.0), qd: DVector::zeros(2) };
    let r = RefPoint { q: v2(0.98, 2.04), qd: DVector::zeros(2), qdd: DVector::zeros(2) };
    let mut before = ControlOutput::zeros(2);
    c.control(&m, &r, &mut before);
    assert!((&before.s - v2(0.1, -0.2)).norm() < 1e-12);
    let w0 = c.network().clone();
    let (_, dwk, dwj) = rates(&w0, &AdaptiveConfig::default(), &input(&m.q, &m.qd), &before.s);
    c.observe(&m, &before.tau, &m);
    // Inside the bounds (|Wk| = 0.032 < 1.35, |Wj| = 0.05 < 2), the step is the plain Euler step.
    assert!((&c.network().wk - (&w0.wk + dwk * dt)).norm() < 1e-15);
    assert!((&c.network().wj - (&w0.wj + dwj * dt)).norm() < 1e-15);
    let mut after = ControlOutput::zeros(2);
    c.control(&m, &r, &mut after);
    assert!(after.zeta_hat[0] > before.zeta_hat[0] && after.zeta_hat[1] < before.zeta_hat[1], "{} -> {}", before.zeta_hat, after.zeta_hat);
}

#[test]
fn ablations_are_built_as_specified() {
    let (p, g) = (nominal(), sliding());
    let cfg = AdaptiveConfig::default();
    let trained = Network::random(2, 7, 3.0, 2.0, 5).unwrap();
    let initial = Network::random(2, 8, 0.5, 0.1, 5).unwrap();
    // annsmc's bounds: max(1.35, 1.5 |Wk0|), max(2, 1.5 |Wj0|) of the trained weights.
    let want = (1.35f64.max(1.5 * trained.wk.norm()), 2.0f64.max(1.5 * trained.wj.norm()));
    assert!(want.0 > 1.35 && want.1 > 2.0, "the example's weights are larger than the printed bounds");
    let ann = Annsmc::new(p.clone(), g.clone(), cfg, trained.clone(), 1e-3);
    assert_eq!(ann.bounds(), want);
    // untrained: the initial weights, under the trained run's bound values (not recomputed).
    let un = Annsmc::untrained(p.clone(), g.clone(), cfg, &trained, initial.clone(), 1e-3);
    assert_eq!(un.name(), "annsmc-untrained");
    assert_eq!(*un.network(), initial);
    assert_eq!(un.bounds(), want);
    assert!(un.bounds() != (1.35f64.max(1.5 * initial.wk.norm()), 2.0f64.max(1.5 * initial.wj.norm())));
    // printed bounds: 1.35 and 2 with the trained weights.
    let pb = Annsmc::printed_bounds(p.clone(), g.clone(), cfg, trained.clone(), 1e-3);
    assert_eq!((pb.name(), pb.bounds(), pb.network()), ("annsmc-printed-bounds", (1.35, 2.0), &trained));
    // wk only: Wj never moves.
    let mut wk = Annsmc::wk_only(p, g, cfg, trained.clone(), 1e-3);
    assert_eq!(wk.bounds(), want);
    let m = Measurement { t: 0.0, q: v2(0.3, 0.2), qd: v2(0.1, -0.4) };
    let r = RefPoint { q: v2(0.5, 0.0), qd: DVector::zeros(2), qdd: DVector::zeros(2) };
    let mut out = ControlOutput::zeros(2);
    for _ in 0..100 {
        wk.control(&m, &r, &mut out);
        wk.observe(&m, &out.tau, &m);
    }
    assert_eq!(wk.network().wj, trained.wj);
    assert!(wk.network().wk != trained.wk);
}

#[test]
fn from_outside_the_bound_large_rates_never_grow_the_norm() {
    // Injected weights of norm 7 under a bound of 1.35, rates of order 400 per entry at
    // dt = 1 ms (as at the start of a run, r = 50 S with S ~ 2.6): the tangent Euler step alone
    // would add dt^2 |dW|^2 ~ 0.16 to |W|^2 every step.
    let mut rng = 12345u64;
    let mut next = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut w = wk_from_fn(|_, _| next());
    w *= 7.0 / w.norm();
    for step in 0..2000 {
        let before = w.norm();
        let dw = wk_from_fn(|_, _| 400.0 * next());
        armlab::controller::adaptive::projected_step(&mut w, &dw, 1.35, 1e-3);
        // Outside: never further out; inside (after an inward step): never past the bound.
        assert!(w.norm() <= before.max(1.35) * (1.0 + 1e-12), "step {step}: |W| grew from {before} to {}", w.norm());
    }
}

/// `observe` reuses the control step's hidden layer only for the same input: adapting at
/// another state than the one controlled (a caller may do so) gives the weights that the law
/// gives at that state, computed from the rates of eq. 17 by `adaptation_rates` (which
/// evaluates the hidden layer itself); at the same state, the reused layer gives them bit for bit.
#[test]
fn observe_reuses_the_hidden_layer_only_at_the_controlled_input() {
    let dt = 0.001;
    let net = Network::from_weights(2, DMatrix::from_fn(5, 5, |i, j| 0.1 * (i as f64) - 0.07 * (j as f64)), DMatrix::from_fn(5, 2, |i, j| 0.05 * (i + j) as f64)).unwrap();
    let cfg = AdaptiveConfig::default();
    // Close to the controlled state (S = e' + beta e = 5 (1e-3, -1e-3)): small rates, so the
    // step stays inside the bounds and is the plain Euler step.
    let r = RefPoint { q: v2(0.499, 0.401), qd: v2(0.2, -0.1), qdd: DVector::zeros(2) };
    let at = |q1: f64| Measurement { t: 0.0, q: v2(q1, 0.4), qd: v2(0.2, -0.1) };
    for (controlled, adapted) in [(at(0.5), at(0.5)), (at(0.5), at(-0.9))] {
        let mut c = Annsmc::new(nominal(), sliding(), cfg, net.clone(), dt);
        let mut out = ControlOutput::zeros(2);
        c.control(&controlled, &r, &mut out);
        let (_, dwk, dwj) = rates(&net, &cfg, &input(&adapted.q, &adapted.qd), &out.s);
        assert!(out.s.norm() < 0.01 && (&net.wk + &dwk * dt).norm() < 1.35 && (&net.wj + &dwj * dt).norm() < 2.0, "precondition: inside the bounds");
        c.observe(&adapted, &out.tau, &adapted);
        // Inside the bounds: the plain Euler step, entry by entry, to the last bit.
        let expect_wk = &net.wk + dwk * dt;
        let expect_wj = &net.wj + dwj * dt;
        assert!(c.network().wk.iter().zip(expect_wk.iter()).all(|(a, b)| a.to_bits() == b.to_bits()), "Wk, adapted at q1 = {}", adapted.q[0]);
        assert!(c.network().wj.iter().zip(expect_wj.iter()).all(|(a, b)| a.to_bits() == b.to_bits()), "Wj, adapted at q1 = {}", adapted.q[0]);
    }
}

/// The literal reading's defining difference (CONTROL.md section 7): it adapts on `e'` alone
/// (eq. 17 as printed), so at a state where the velocity error is zero and the position error
/// is not (`e' = 0`, `S = beta e != 0`), its rates `r = -B^T P e'` are zero and the weights do
/// not move; `annsmc-printed-bounds` (`s_err = S`, the same printed bounds) moves them at the
/// same state. With `e = (0.02, -0.04)`, `S = (0.1, -0.2)`, `r = 50 S = (5, -10)` and `Wj = 0`
/// (h = 1/2): `dWk = 6 x 1/2 x (5, -10) = (15, -30)` in every row, as in the hand example at
/// the top of this file, so printed-bounds' `Wk` moves by `dt` x 15 and x -30 per row.
#[test]
fn the_literal_reading_does_not_adapt_when_the_velocity_error_is_zero() {
    let dt = 0.001;
    // Wj = 0 (every h = 1/2), every row of Wk = (0.1, 0): |Wk| = 0.22, inside the bound 1.35.
    let net = Network::from_weights(2, wj_zeros(), wk_from_fn(|_, c| if c == 0 { 0.1 } else { 0.0 })).unwrap();
    let cfg = AdaptiveConfig::default();
    let m = Measurement { t: 0.0, q: v2(1.0, 2.0), qd: v2(0.3, -0.7) };
    // The same velocity as the reference: e' = 0; positions apart: S = beta e = (0.1, -0.2).
    let r = RefPoint { q: v2(0.98, 2.04), qd: v2(0.3, -0.7), qdd: DVector::zeros(2) };
    let mut lit = Annsmc::literal(nominal(), sliding(), cfg, net.clone(), dt);
    let mut pb = Annsmc::printed_bounds(nominal(), sliding(), cfg, net.clone(), dt);
    assert_eq!((lit.name(), lit.bounds()), ("annsmc-literal", (1.35, 2.0)));
    assert_eq!(pb.bounds(), lit.bounds(), "the two differ in their error signal only");
    let mut out = ControlOutput::zeros(2);
    for _ in 0..10 {
        lit.control(&m, &r, &mut out);
        assert!(out.de.iter().all(|d| *d == 0.0), "precondition: e' = 0, got {}", out.de);
        assert!((&out.s - v2(0.1, -0.2)).norm() < 1e-12, "precondition: S = (0.1, -0.2), got {}", out.s);
        lit.observe(&m, &out.tau, &m);
    }
    assert_eq!(lit.network(), &net, "annsmc-literal adapted with e' = 0 (S = {}): its error signal is not e'", out.s);
    // The reading it differs from: the same step moves printed-bounds' weights, by the hand values.
    pb.control(&m, &r, &mut out);
    pb.observe(&m, &out.tau, &m);
    for i in 0..5 {
        let (d0, d1) = (pb.network().wk[(i, 0)] - net.wk[(i, 0)], pb.network().wk[(i, 1)] - net.wk[(i, 1)]);
        assert!((d0 - 15.0 * dt).abs() < 1e-12 && (d1 + 30.0 * dt).abs() < 1e-12, "printed-bounds' Wk row {i} moved by ({d0}, {d1})");
    }
}
