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
    let mut acc = Accumulator::new(tape.dt, tape.records.len(), band, tail_s);
    for r in &tape.records {
        acc.push(r);
    }
    acc.finish()
}

/// The same measures computed step by step, so that a run need not keep its tape (sweeps).
/// `planned` is the run's number of steps: it places the second half and the tail window.
/// For a run that stops early those windows are those of the planned run (its measures are
/// then partial and not reported as results).
#[derive(Debug, Clone)]
pub struct Accumulator {
    dt: f64,
    band: f64,
    tail_s: f64,
    half: usize,
    tail_start: usize,
    k: usize,
    ise: [f64; 2],
    last_out: [Option<usize>; 2],
    last_e_out: [bool; 2],
    tv: [f64; 2],
    prev_u: Option<[f64; 2]>,
    max_tau: [f64; 2],
    late_sq: [f64; 2],
    late_n: usize,
    tail_max: [f64; 2],
    saturated: [usize; 2],
}

impl Accumulator {
    /// For a run of `planned` steps of `dt` (s), settling band `band` (rad), tail `tail_s` (s).
    pub fn new(dt: f64, planned: usize, band: f64, tail_s: f64) -> Self {
        Accumulator {
            dt,
            band,
            tail_s,
            half: planned / 2,
            tail_start: planned.saturating_sub((tail_s / dt).round() as usize),
            k: 0,
            ise: [0.0; 2],
            last_out: [None; 2],
            last_e_out: [false; 2],
            tv: [0.0; 2],
            prev_u: None,
            max_tau: [0.0; 2],
            late_sq: [0.0; 2],
            late_n: 0,
            tail_max: [0.0; 2],
            saturated: [0; 2],
        }
    }

    /// Adds one step.
    pub fn push(&mut self, r: &crate::sim::StepRecord) {
        let e = r.error();
        let k = self.k;
        for j in 0..2 {
            self.ise[j] += e[j] * e[j] * self.dt;
            let out = e[j].abs() > self.band;
            if out {
                self.last_out[j] = Some(k);
            }
            self.last_e_out[j] = out;
            if let Some(p) = self.prev_u {
                self.tv[j] += (r.tau[j] - p[j]).abs();
            }
            self.max_tau[j] = self.max_tau[j].max(r.tau[j].abs());
            if k >= self.half {
                self.late_sq[j] += e[j] * e[j];
            }
            if k >= self.tail_start {
                self.tail_max[j] = self.tail_max[j].max(e[j].abs());
            }
            if r.saturated[j] {
                self.saturated[j] += 1;
            }
        }
        if k >= self.half {
            self.late_n += 1;
        }
        self.prev_u = Some([r.tau[0], r.tau[1]]);
        self.k += 1;
    }

    /// Steps pushed so far.
    pub fn steps(&self) -> usize {
        self.k
    }

    /// The measures of the steps pushed so far.
    pub fn finish(&self) -> Metrics {
        let n = self.k;
        let mut m = Metrics {
            tail_s: self.tail_s,
            ..Default::default()
        };
        if n == 0 {
            return m;
        }
        let duration = n as f64 * self.dt;
        for j in 0..2 {
            m.ise[j] = self.ise[j];
            m.settled[j] = !self.last_e_out[j];
            m.settle_s[j] = match self.last_out[j] {
                None => 0.0,
                Some(k) if k == n - 1 => duration,
                Some(k) => (k + 1) as f64 * self.dt,
            };
            m.tv_per_s[j] = self.tv[j] / duration;
            m.max_abs_tau[j] = self.max_tau[j];
            m.rms_late[j] = if self.late_n > 0 { (self.late_sq[j] / self.late_n as f64).sqrt() } else { 0.0 };
            m.max_abs_e_tail[j] = self.tail_max[j];
            m.saturated_fraction[j] = self.saturated[j] as f64 / n as f64;
        }
        m
    }
}

/// Convergence-speed improvement of A over B, `(settle_B - settle_A) / settle_B` (the paper's
/// "41.13%"), as a fraction; `None` when B settled instantly.
pub fn improvement(settle_a: f64, settle_b: f64) -> Option<f64> {
    (settle_b > 0.0).then(|| (settle_b - settle_a) / settle_b)
}
