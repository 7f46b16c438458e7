//! The measures of CONTROL.md section 8 on tiny synthetic tapes, each expected value worked out
//! by hand in the test (not by the code under test): ISE scales with dt; the settling index;
//! total variation divided by the run's length; the second-half window of the RMS; the tail
//! window; the clipped fraction.

use armlab::metrics::Metrics;
use armlab::sim::{StepRecord, Tape};
use nalgebra::DVector;

/// The measures of a tape (settling band `band`, tail `tail_s`).
fn compute(tape: &Tape, band: f64, tail_s: f64) -> Metrics {
    tape.metrics(band, tail_s)
}

/// A tape whose true error is `e[k]` (reference at 0), applied torque `tau[k]`, clipped flags
/// `sat[k]`.
fn tape(dt: f64, e: &[[f64; 2]], tau: &[[f64; 2]], sat: &[[bool; 2]]) -> Tape {
    let mut tape = Tape::new(dt, 2, e.len());
    for (k, ek) in e.iter().enumerate() {
        let mut rec = StepRecord::zeros(2);
        rec.step = k;
        rec.t = k as f64 * dt;
        rec.truth.q = DVector::from_column_slice(ek);
        rec.tau = DVector::from_column_slice(&tau.get(k).copied().unwrap_or([0.0; 2]));
        rec.saturated = sat.get(k).copied().unwrap_or([false; 2]).to_vec();
        tape.push(&rec);
    }
    tape
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + b.abs())
}

#[test]
fn ise_is_the_sum_of_squares_times_dt_and_scales_with_dt() {
    // Four steps of e = (0.1, -0.2), (0.3, 0): sum e1^2 = 2*0.01 + 2*0.09 = 0.2; sum e2^2 = 2*0.04 = 0.08.
    let e = [[0.1, -0.2], [0.3, 0.0], [0.1, -0.2], [0.3, 0.0]];
    let m = compute(&tape(0.01, &e, &[], &[]), 1.0, 0.0);
    assert!(close(m.ise[0], 0.2 * 0.01) && close(m.ise[1], 0.08 * 0.01), "{:?}", m.ise);
    let m2 = compute(&tape(0.02, &e, &[], &[]), 1.0, 0.0);
    assert!(close(m2.ise[0], 0.2 * 0.02) && close(m2.ise[1], 0.08 * 0.02), "doubling dt doubles the ISE: {:?}", m2.ise);
}

#[test]
fn settling_is_the_first_time_after_the_last_sample_outside_the_band() {
    // Band 0.05, dt 0.5. Joint 1 is last outside at step 3 (t = 1.5): settled from t = 2.0.
    // Joint 2 never leaves the band: 0. A third case below ends outside: the run's length.
    let e = [[0.1, 0.01], [0.1, 0.0], [0.01, 0.0], [-0.1, 0.04], [0.01, 0.0], [0.0, 0.0], [0.02, 0.0], [0.01, 0.0]];
    let m = compute(&tape(0.5, &e, &[], &[]), 0.05, 0.0);
    assert_eq!(m.settle_s, [2.0, 0.0]);
    assert_eq!(m.settled, [true, true]);
    let ends_out = [[0.0, 0.0], [0.0, 0.0], [0.0, 0.2]];
    let m = compute(&tape(0.5, &ends_out, &[], &[]), 0.05, 0.0);
    assert_eq!(m.settle_s, [0.0, 1.5], "never settled: the run's length 3 x 0.5 s");
    assert_eq!(m.settled, [true, false]);
    // On the band's edge is inside it (|e| <= band): joint 1 ends at exactly 0.5 with band 0.5,
    // out only at step 0, so settled from t = 0.5; joint 2 ends just above it, never settled.
    let edge = [[1.0, 0.0], [0.5, 0.0], [0.5, 0.0], [-0.5, 0.5 + 1e-12]];
    let m = compute(&tape(0.5, &edge, &[], &[]), 0.5, 0.0);
    assert_eq!(m.settle_s, [0.5, 2.0]);
    assert_eq!(m.settled, [true, false]);
}

#[test]
fn chattering_is_total_variation_divided_by_the_duration() {
    // tau1 = 0, 1, -1, 2: |1| + |-2| + |3| = 6 N m over T = 4 x 0.5 = 2 s -> 3 N m/s.
    // tau2 = 5, 5, 5, 4: 1 N m over 2 s -> 0.5 N m/s.
    let tau = [[0.0, 5.0], [1.0, 5.0], [-1.0, 5.0], [2.0, 4.0]];
    let m = compute(&tape(0.5, &[[0.0; 2]; 4], &tau, &[]), 1.0, 0.0);
    assert!(close(m.tv_per_s[0], 3.0) && close(m.tv_per_s[1], 0.5), "{:?}", m.tv_per_s);
    assert_eq!(m.max_abs_tau, [2.0, 5.0]);
}

#[test]
fn rms_late_uses_the_second_half_and_the_tail_the_last_seconds() {
    // Nine steps, e1 = k: the second half starts at step 9/2 = 4, so RMS over k = 4..8 is
    // sqrt((16 + 25 + 36 + 49 + 64) / 5) = sqrt(38). e2 = 1 before step 4, 0.5 after: 0.5.
    let e: Vec<[f64; 2]> = (0..9).map(|k| [k as f64, if k < 4 { 1.0 } else { 0.5 }]).collect();
    // Tail of 1 s at dt 0.5: the last two samples, |e1| max 8; and for e2, 0.5.
    let m = compute(&tape(0.5, &e, &[], &[]), 100.0, 1.0);
    assert!(close(m.rms_late[0], 38f64.sqrt()) && close(m.rms_late[1], 0.5), "{:?}", m.rms_late);
    assert_eq!(m.max_abs_e_tail, [8.0, 0.5]);
    // A large error before the tail does not count: e1 = 9 at step 0 only.
    let mut e2 = vec![[0.0, 0.0]; 6];
    e2[0] = [9.0, 0.0];
    e2[5] = [0.25, -0.75];
    let m = compute(&tape(0.5, &e2, &[], &[]), 100.0, 1.0);
    assert_eq!(m.max_abs_e_tail, [0.25, 0.75]);
}

#[test]
fn saturated_fraction_counts_clipped_steps() {
    // Joint 1 clipped on steps 0 and 3 of 4: 0.5; joint 2 on step 3 only: 0.25.
    let sat = [[true, false], [false, false], [false, false], [true, true]];
    let m = compute(&tape(0.001, &[[0.0; 2]; 4], &[], &sat), 1.0, 0.0);
    assert_eq!(m.saturated_fraction, [0.5, 0.25]);
}

#[test]
fn the_tail_window_starts_at_its_first_step_and_is_the_whole_run_when_longer() {
    // Six steps of 0.5 s, a tail of 1 s: its first step is step 6 - 2 = 4. The error is 3 at
    // step 4 only (then 0), so the tail's max is 3: a window that began one step late says 0.
    let mut e = vec![[0.0, 0.0]; 6];
    e[3] = [7.0, 7.0];
    e[4] = [3.0, -2.0];
    let m = compute(&tape(0.5, &e, &[], &[]), 100.0, 1.0);
    assert_eq!(m.max_abs_e_tail, [3.0, 2.0]);
    assert_eq!(m.tail_s, 1.0);
    // A tail of 5 s on a 3 s run (six steps of 0.5 s) covers every step, and records the
    // window it used, 3 s, not the 5 s asked for.
    let m = compute(&tape(0.5, &e, &[], &[]), 100.0, 5.0);
    assert_eq!(m.max_abs_e_tail, [7.0, 7.0]);
    assert_eq!(m.tail_s, 3.0);
    assert_eq!(armlab::metrics::tail_label(m.tail_s, 3.0), "last 3 s (the whole run)");
    assert_eq!(armlab::metrics::tail_label(5.0, 20.0), "last 5 s");
}

#[test]
fn the_settling_improvement_is_one_formula_and_not_defined_at_zero() {
    // (settle_B - settle_A) / settle_B: A at 1 s, B at 4 s is (4 - 1) / 4 = 0.75.
    assert_eq!(armlab::metrics::improvement(1.0, 4.0), Some(0.75));
    assert_eq!(armlab::metrics::improvement(4.0, 1.0), Some(-3.0));
    // Either at 0 s: nothing converged, no ratio.
    assert_eq!(armlab::metrics::improvement(0.0, 4.0), None);
    assert_eq!(armlab::metrics::improvement(1.0, 0.0), None);
}

/// The one list of measures (`Measure`) and the metric keys are `Metrics`' own fields: the keys
/// read off its serialization are the nine written here by hand (what a report's JSON holds and
/// a failed run's report drops), and each `Measure` reads the field its JSON key names (the
/// serde derive, an independent reading of the struct), on a `Metrics` whose every field holds
/// other values.
#[test]
fn the_metric_keys_and_measures_are_the_fields_of_metrics() {
    use armlab::metrics::{Measure, Metrics};
    let mut keys = Metrics::keys();
    keys.sort();
    let mut want = ["ise", "settle_s", "settled", "tv_per_s", "max_abs_tau", "rms_late", "max_abs_e_tail", "tail_s", "saturated_fraction"];
    want.sort();
    assert_eq!(keys, want);
    let m = Metrics {
        ise: vec![1.0, 2.0],
        settle_s: vec![3.0, 4.0],
        settled: vec![true, false],
        tv_per_s: vec![5.0, 6.0],
        max_abs_tau: vec![7.0, 8.0],
        rms_late: vec![9.0, 10.0],
        max_abs_e_tail: vec![11.0, 12.0],
        tail_s: 13.0,
        saturated_fraction: vec![14.0, 15.0],
    };
    let json = serde_json::to_value(&m).unwrap();
    assert_eq!(Measure::ALL.len(), 7, "every per-joint real-valued field");
    let mut distinct: Vec<&str> = Measure::ALL.iter().map(|k| k.key()).collect();
    distinct.sort_unstable();
    distinct.dedup();
    assert_eq!(distinct.len(), 7, "each measure once");
    for k in Measure::ALL {
        let field: Vec<f64> = serde_json::from_value(json[k.key()].clone()).unwrap();
        assert_eq!(m.get(k), field.as_slice(), "{k}");
        assert_eq!(k.to_string(), k.key());
        assert_eq!(serde_json::to_value(k).unwrap(), k.key(), "{k}: its JSON is its key");
    }
}

/// A run stopped before its second half (a failure: its measures are partial and not reported
/// as results) has no late samples: its RMS over the second half is 0, not 0/0.
#[test]
fn a_run_stopped_before_its_second_half_has_a_late_rms_of_zero() {
    let mut acc = armlab::metrics::Accumulator::new(2, 0.5, 10, 1.0, 1.0);
    for _ in 0..3 {
        acc.push(&[0.5, -0.25], &[1.0, 1.0], &[false, false]);
    }
    let m = acc.finish();
    assert_eq!(m.rms_late, [0.0, 0.0]);
    assert_eq!(m.ise, [3.0 * 0.25 * 0.5, 3.0 * 0.0625 * 0.5]);
}

/// The one wording of a settling cell whose runs never settled: "(never)" for the one run of
/// a cell, "(k of n never)" otherwise, with T to 4 significant digits.
#[test]
fn a_never_settled_cell_says_how_many_of_how_many() {
    use armlab::metrics::never_settled_text;
    assert_eq!(never_settled_text(20.0, 1, 1), "> 20.00 (never)");
    assert_eq!(never_settled_text(20.0, 1, 3), "> 20.00 (1 of 3 never)");
    assert_eq!(never_settled_text(0.5, 3, 3), "> 0.5000 (3 of 3 never)");
}
