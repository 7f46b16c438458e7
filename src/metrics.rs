//! The paper's measures and a few more (CONTROL.md section 8), as pure functions of a [`Tape`].
//! All are per joint and computed on the *true* tracking error `e = q - q_d`, not the measured.
//!
//! - ISE_i = sum_k e_i(k)^2 dt (eq. 20).
//! - Settling time_i: the first t after which |e_i| <= band until the end (the run's length if
//!   the last sample is outside the band).
//! - Chattering: total variation of the applied torque per second, sum_k |u_{k+1} - u_k| / T.
//! - max |tau|, RMS error over the second half, max |e| over the last `tail_s` seconds,
//!   fraction of steps at the torque limit.

use crate::sim::Tape;

/// Measures of one run, per joint.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct Metrics {
    /// Integral of squared error (rad^2 s).
    pub ise: [f64; 2],
    /// Settling time into the band (s).
    pub settle_s: [f64; 2],
    /// Whether the error ended inside the band.
    pub settled: [bool; 2],
    /// Torque total variation per second (N m / s).
    pub tv_per_s: [f64; 2],
    /// Largest applied torque magnitude (N m).
    pub max_abs_tau: [f64; 2],
    /// RMS error over the second half of the run (rad).
    pub rms_late: [f64; 2],
    /// Largest |e| over the last `tail_s` seconds (rad).
    pub max_abs_e_tail: [f64; 2],
    /// The tail window used (s).
    pub tail_s: f64,
    /// Fraction of steps whose command was clipped at the effort limit.
    pub saturated_fraction: [f64; 2],
}

/// The default tail window for `max_abs_e_tail` (s).
pub const DEFAULT_TAIL_S: f64 = 5.0;

/// Computes every measure of a tape. `band` is the settling band (rad).
pub fn compute(tape: &Tape, band: f64, tail_s: f64) -> Metrics {
    let n = tape.records.len();
    let dt = tape.dt;
    let duration = n as f64 * dt;
    let mut m = Metrics {
        tail_s,
        ..Default::default()
    };
    if n == 0 {
        return m;
    }
    for j in 0..2 {
        let e: Vec<f64> = tape.records.iter().map(|r| r.error()[j]).collect();
        let u: Vec<f64> = tape.records.iter().map(|r| r.tau[j]).collect();
        m.ise[j] = e.iter().map(|x| x * x * dt).sum();
        let last_out = e.iter().rposition(|x| x.abs() > band);
        m.settled[j] = last_out != Some(n - 1);
        m.settle_s[j] = match last_out {
            None => 0.0,
            Some(k) if k == n - 1 => duration,
            Some(k) => (k + 1) as f64 * dt,
        };
        m.tv_per_s[j] = u.windows(2).map(|w| (w[1] - w[0]).abs()).sum::<f64>() / duration;
        m.max_abs_tau[j] = u.iter().fold(0.0, |a, x| a.max(x.abs()));
        let half = n / 2;
        let late = &e[half..];
        m.rms_late[j] = (late.iter().map(|x| x * x).sum::<f64>() / late.len() as f64).sqrt();
        let tail_start = n.saturating_sub((tail_s / dt).round() as usize);
        m.max_abs_e_tail[j] = e[tail_start..].iter().fold(0.0, |a, x| a.max(x.abs()));
        m.saturated_fraction[j] = tape.records.iter().filter(|r| r.saturated[j]).count() as f64 / n as f64;
    }
    m
}

/// Convergence-speed improvement of A over B, `(settle_B - settle_A) / settle_B` (the paper's
/// "41.13%"), as a fraction; `None` when B settled instantly.
pub fn improvement(settle_a: f64, settle_b: f64) -> Option<f64> {
    (settle_b > 0.0).then(|| (settle_b - settle_a) / settle_b)
}
