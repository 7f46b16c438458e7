//! The paper's measures and a few more (CONTROL.md section 8), accumulated step by step from
//! the true tracking error and the applied torque (`sim::Tape::metrics` runs them over a tape).
//! All are per joint and computed on the *true* tracking error `e = q - q_d`, not the measured.
//!
//! - ISE_i = sum_k e_i(k)^2 dt (eq. 20).
//! - Settling time_i: the first t after which |e_i| <= band until the end (the run's length if
//!   the last sample is outside the band). A run that never settled is printed `> T`, never as
//!   a settling time of T ([`never_settled_text`], the one wording of every table).
//! - Chattering: total variation of the applied torque per second, sum_k |u_{k+1} - u_k| / T.
//! - max |tau|, RMS error over the second half, max |e| over the last `tail_s` seconds,
//!   fraction of steps at the torque limit.

/// Measures of one run, per joint (one entry per joint, in the chain's order).
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct Metrics {
    /// Integral of squared error (rad^2 s).
    pub ise: Vec<f64>,
    /// Settling time into the band (s).
    pub settle_s: Vec<f64>,
    /// Whether the error ended inside the band.
    pub settled: Vec<bool>,
    /// Torque total variation per second (N m / s).
    pub tv_per_s: Vec<f64>,
    /// Largest applied torque magnitude (N m).
    pub max_abs_tau: Vec<f64>,
    /// RMS error over the second half of the run (rad).
    pub rms_late: Vec<f64>,
    /// Largest |e| over the last `tail_s` seconds (rad).
    pub max_abs_e_tail: Vec<f64>,
    /// The tail window used (s): the window asked for ([`DEFAULT_TAIL_S`]), or the whole run
    /// when the run is shorter than it.
    pub tail_s: f64,
    /// Fraction of steps whose command was clipped at the effort limit.
    pub saturated_fraction: Vec<f64>,
}

/// A per-joint real-valued measure of [`Metrics`], by its JSON key: the one list of them that a
/// sweep's CSV columns, its summary and a comparison's claims are written from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Measure {
    Ise,
    SettleS,
    RmsLate,
    MaxAbsETail,
    TvPerS,
    MaxAbsTau,
    SaturatedFraction,
}

impl Measure {
    /// Every measure, in the sweep CSV's column order.
    pub const ALL: [Measure; 7] =
        [Measure::Ise, Measure::SettleS, Measure::RmsLate, Measure::MaxAbsETail, Measure::TvPerS, Measure::MaxAbsTau, Measure::SaturatedFraction];

    /// Its key in a report's JSON (the field of [`Metrics`]).
    pub fn key(self) -> &'static str {
        match self {
            Measure::Ise => "ise",
            Measure::SettleS => "settle_s",
            Measure::RmsLate => "rms_late",
            Measure::MaxAbsETail => "max_abs_e_tail",
            Measure::TvPerS => "tv_per_s",
            Measure::MaxAbsTau => "max_abs_tau",
            Measure::SaturatedFraction => "saturated_fraction",
        }
    }
}

impl std::fmt::Display for Measure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.key())
    }
}

impl Metrics {
    /// The values of measure `m`, per joint.
    pub fn get(&self, m: Measure) -> &[f64] {
        match m {
            Measure::Ise => &self.ise,
            Measure::SettleS => &self.settle_s,
            Measure::RmsLate => &self.rms_late,
            Measure::MaxAbsETail => &self.max_abs_e_tail,
            Measure::TvPerS => &self.tv_per_s,
            Measure::MaxAbsTau => &self.max_abs_tau,
            Measure::SaturatedFraction => &self.saturated_fraction,
        }
    }

    /// The keys of [`Metrics`] in a report's JSON, read off its serialization (so that a field
    /// added to it is among them).
    pub fn keys() -> Vec<String> {
        match serde_json::to_value(Metrics::default()) {
            Ok(serde_json::Value::Object(map)) => map.keys().cloned().collect(),
            _ => Vec::new(),
        }
    }
}

/// The default tail window for `max_abs_e_tail` (s).
pub const DEFAULT_TAIL_S: f64 = 5.0;

/// The measures computed step by step, so that a run need not keep its tape (sweeps).
/// `planned` is the run's number of steps: it places the second half and the tail window.
/// For a run that stops early those windows are those of the planned run (its measures are
/// then partial and not reported as results). Its buffers are sized once; `push` allocates
/// nothing.
#[derive(Debug, Clone)]
pub struct Accumulator {
    dt: f64,
    band: f64,
    tail_s: f64,
    half: usize,
    tail_start: usize,
    k: usize,
    ise: Vec<f64>,
    last_out: Vec<Option<usize>>,
    last_e_out: Vec<bool>,
    tv: Vec<f64>,
    prev_u: Vec<f64>,
    max_tau: Vec<f64>,
    late_sq: Vec<f64>,
    late_n: usize,
    tail_max: Vec<f64>,
    saturated: Vec<usize>,
}

impl Accumulator {
    /// For a run of `joints` joints and `planned` steps of `dt` (s), settling band `band`
    /// (rad), tail `tail_s` (s; the whole run when it is shorter, and the measures record the
    /// window used).
    pub fn new(joints: usize, dt: f64, planned: usize, band: f64, tail_s: f64) -> Self {
        let z = vec![0.0; joints];
        let tail_steps = ((tail_s / dt).round() as usize).min(planned);
        Accumulator {
            dt,
            band,
            tail_s: tail_steps as f64 * dt,
            half: planned / 2,
            tail_start: planned - tail_steps,
            k: 0,
            ise: z.clone(),
            last_out: vec![None; joints],
            last_e_out: vec![false; joints],
            tv: z.clone(),
            prev_u: z.clone(),
            max_tau: z.clone(),
            late_sq: z.clone(),
            late_n: 0,
            tail_max: z,
            saturated: vec![0; joints],
        }
    }

    /// Adds one step: the true tracking error `e` (rad), the applied torque `tau` (N m) and
    /// whether each command was clipped.
    pub fn push(&mut self, e: &[f64], tau: &[f64], saturated: &[bool]) {
        let k = self.k;
        for j in 0..self.ise.len() {
            self.ise[j] += e[j] * e[j] * self.dt;
            let out = e[j].abs() > self.band;
            if out {
                self.last_out[j] = Some(k);
            }
            self.last_e_out[j] = out;
            if k > 0 {
                self.tv[j] += (tau[j] - self.prev_u[j]).abs();
            }
            self.max_tau[j] = self.max_tau[j].max(tau[j].abs());
            if k >= self.half {
                self.late_sq[j] += e[j] * e[j];
            }
            if k >= self.tail_start {
                self.tail_max[j] = self.tail_max[j].max(e[j].abs());
            }
            if saturated[j] {
                self.saturated[j] += 1;
            }
            self.prev_u[j] = tau[j];
        }
        if k >= self.half {
            self.late_n += 1;
        }
        self.k += 1;
    }

    /// Steps pushed so far.
    pub fn steps(&self) -> usize {
        self.k
    }

    /// The measures of the steps pushed so far.
    pub fn finish(&self) -> Metrics {
        let n = self.k;
        let joints = self.ise.len();
        if n == 0 {
            let z = vec![0.0; joints];
            return Metrics {
                ise: z.clone(),
                settle_s: z.clone(),
                settled: vec![false; joints],
                tv_per_s: z.clone(),
                max_abs_tau: z.clone(),
                rms_late: z.clone(),
                max_abs_e_tail: z.clone(),
                tail_s: self.tail_s,
                saturated_fraction: z,
            };
        }
        let mut m = Metrics { tail_s: self.tail_s, ..Default::default() };
        let duration = n as f64 * self.dt;
        for j in 0..joints {
            m.ise.push(self.ise[j]);
            m.settled.push(!self.last_e_out[j]);
            // Settled at the step after the last one outside the band; a run whose last step
            // is outside gets (n - 1 + 1) dt, its length (`settled` says it never settled).
            m.settle_s.push(self.last_out[j].map_or(0.0, |k| (k + 1) as f64 * self.dt));
            m.tv_per_s.push(self.tv[j] / duration);
            m.max_abs_tau.push(self.max_tau[j]);
            m.rms_late.push(if self.late_n > 0 { (self.late_sq[j] / self.late_n as f64).sqrt() } else { 0.0 });
            m.max_abs_e_tail.push(self.tail_max[j]);
            m.saturated_fraction.push(self.saturated[j] as f64 / n as f64);
        }
        m
    }
}

/// The tail window's label in every table: `last 5 s`, or `last 1 s (the whole run)` when the
/// run was no longer than the window asked for.
pub fn tail_label(tail_s: f64, duration: f64) -> String {
    let t = (tail_s * 1e9).round() / 1e9;
    // The window used is the run's length itself when the run was shorter (`Accumulator`), so
    // a relative 1e-9 only absorbs the rounding of a window given as a decimal.
    if tail_s >= duration * (1.0 - 1e-9) {
        format!("last {t} s (the whole run)")
    } else {
        format!("last {t} s")
    }
}

/// The settling cell of `never` runs of `of` that never settled within a run of `duration` s:
/// `> T (never)` for one run, `> T (k of n never)` for several (T printed by
/// [`crate::stats::sig`]). Every table that shows a settling time (`run`'s, `compare`'s, a
/// sweep's summary) prints this instead of a number when a run never settled.
pub fn never_settled_text(duration: f64, never: usize, of: usize) -> String {
    let t = crate::stats::sig(duration);
    if of == 1 && never == 1 {
        format!("> {t} (never)")
    } else {
        format!("> {t} ({never} of {of} never)")
    }
}

/// Convergence-speed improvement of A over B, `(settle_B - settle_A) / settle_B` (the paper's
/// "41.13%"), as a fraction; `None` when either settled at 0 s (its error never left the band:
/// there was nothing to converge, and a ratio against it says nothing; see
/// [`IMPROVEMENT_AT_ZERO`]). The one formula of every table and claim.
pub fn improvement(settle_a: f64, settle_b: f64) -> Option<f64> {
    (settle_a > 0.0 && settle_b > 0.0).then(|| (settle_b - settle_a) / settle_b)
}

/// Why [`improvement`] is not defined when a controller settled at 0 s.
pub const IMPROVEMENT_AT_ZERO: &str = "not defined: a controller settled at 0 s (its error never left the band)";
