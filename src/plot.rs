//! The paper's figures as PNG and SVG, with no system library (plotters' bitmap and SVG
//! backends, and a DejaVu Sans font shipped in `assets/fonts`): joint positions against the
//! reference (Figures 2-3), torques (4-5), tracking errors (8-9), and the network's estimate
//! zeta_hat against the measured gap zeta, one panel per joint (stacked up to three joints, a
//! two-column grid beyond, so that seven stay readable); and the tip's Cartesian tracking error
//! `|p(q) - p(q_d)|`, which is what a user of a 6- or 7-joint arm looks at first.
//!
//! A [`Trace`] is what one run's figure needs; it is read back from an MCAP's
//! `/controller/state` ([`Trace::from_mcap`], so the plots show what the log holds) or taken
//! from a tape ([`Trace::from_tape`]).

use crate::error::{Error, Result};
use crate::kinematics::Kinematics;
use crate::sim::Tape;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Samples kept per trace (decimated evenly): enough for a 1400-pixel-wide figure.
const MAX_POINTS: usize = 4000;

static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

fn ensure_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The font is shipped with the crate; if it failed to parse, text would be missing,
        // not the plot, so the error is ignored.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// One run's signals, per joint (outer index), over time.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    pub controller: String,
    pub t: Vec<f64>,
    pub q: Vec<Vec<f64>>,
    pub q_ref: Vec<Vec<f64>>,
    pub e: Vec<Vec<f64>>,
    pub tau: Vec<Vec<f64>>,
    pub zeta_hat: Vec<Vec<f64>>,
    pub zeta_measured: Vec<Vec<f64>>,
    /// The tip's Cartesian distance from the desired tip (m).
    pub tip_error: Vec<f64>,
}

impl Trace {
    /// An empty trace of `joints` joints.
    pub fn new(controller: &str, joints: usize) -> Self {
        let z = vec![Vec::new(); joints];
        Trace {
            controller: controller.to_string(),
            t: Vec::new(),
            q: z.clone(),
            q_ref: z.clone(),
            e: z.clone(),
            tau: z.clone(),
            zeta_hat: z.clone(),
            zeta_measured: z,
            tip_error: Vec::new(),
        }
    }

    /// Joints.
    pub fn joints(&self) -> usize {
        self.q.len()
    }

    fn push(&mut self, t: f64, tip_error: f64, f: impl Fn(usize) -> [f64; 6]) {
        self.t.push(t);
        self.tip_error.push(tip_error);
        for j in 0..self.q.len() {
            let [q, q_ref, e, tau, zh, zm] = f(j);
            self.q[j].push(q);
            self.q_ref[j].push(q_ref);
            self.e[j].push(e);
            self.tau[j].push(tau);
            self.zeta_hat[j].push(zh);
            self.zeta_measured[j].push(zm);
        }
    }

    /// From a recorded tape; `kin` gives the tip's position.
    pub fn from_tape(controller: &str, tape: &Tape, kin: &Kinematics) -> Self {
        let stride = tape.len().div_ceil(MAX_POINTS).max(1);
        let mut tr = Trace::new(controller, tape.dof());
        for r in tape.records().step_by(stride) {
            let e = r.error();
            let tip = (kin.tip(r.truth.q.as_slice()) - kin.tip(r.reference.q.as_slice())).norm();
            tr.push(r.t, tip, |j| [r.truth.q[j], r.reference.q[j], e[j], r.tau[j], r.out.zeta_hat[j], r.zeta_measured[j]]);
        }
        tr
    }

    /// From an MCAP log's `/controller/state` channel, read with CRC validation.
    pub fn from_mcap(path: &Path) -> Result<Self> {
        let bad = |reason: String| Error::Log {
            path: path.to_path_buf(),
            reason,
        };
        let rows: Vec<_> = crate::log::read::read_validated(path)?
            .into_iter()
            .filter(|m| m.channel.topic == "/controller/state")
            .collect();
        if rows.is_empty() {
            return Err(bad("no /controller/state messages: not an armlab run log".into()));
        }
        let stride = rows.len().div_ceil(MAX_POINTS).max(1);
        let t0 = rows[0].log_time;
        let first: serde_json::Value = serde_json::from_slice(&rows[0].data).map_err(|e| bad(format!("/controller/state: {e}")))?;
        let joints = (0..).take_while(|&j| first.get(crate::log::schema::joint_key(j)).is_some()).count();
        if joints == 0 {
            return Err(bad("/controller/state has no joint1: not an armlab run log".into()));
        }
        let mut tr = Trace::new(first["controller"].as_str().unwrap_or("?"), joints);
        for m in rows.iter().step_by(stride) {
            let v: serde_json::Value = serde_json::from_slice(&m.data).map_err(|e| bad(format!("/controller/state: {e}")))?;
            let field = |j: usize, f: &str| v[crate::log::schema::joint_key(j)][f].as_f64().unwrap_or(f64::NAN);
            let tip = v["tip_error"].as_f64().unwrap_or(f64::NAN);
            tr.push((m.log_time - t0) as f64 * 1e-9, tip, |j| {
                [field(j, "q"), field(j, "q_ref"), field(j, "e"), field(j, "tau"), field(j, "zeta_hat"), field(j, "zeta_measured")]
            });
        }
        Ok(tr)
    }
}

/// The colour of a controller in every figure (the paper's: ANNSMC green, NNSMC blue, SMC black).
fn color(controller: &str, k: usize) -> RGBColor {
    match controller {
        "annsmc" => RGBColor(30, 160, 60),
        "nnsmc" => RGBColor(40, 90, 220),
        "smc" => RGBColor(20, 20, 20),
        "annsmc-literal" => RGBColor(230, 140, 20),
        c if c.starts_with("measured zeta,") => RGBColor(90, 90, 90),
        c if c.starts_with("measured zeta") => RGBColor(200, 200, 200),
        _ => {
            let c = Palette99::pick(k + 3).to_rgba();
            RGBColor(c.0, c.1, c.2)
        }
    }
}

/// One figure: two stacked panels (joint 1, joint 2) of one signal for every trace.
struct Figure<'a> {
    name: &'a str,
    title: &'a str,
    unit: &'a str,
    signal: fn(&Trace, usize) -> &[f64],
    /// Draw the reference (dashed red) from the first trace.
    with_reference: bool,
    /// Panel captions (default: the title and the joint).
    panels: Option<[&'a str; 2]>,
    /// One panel (a signal of the whole arm, in `signal(trace, 0)`), not one per joint.
    single: bool,
}

fn range(traces: &[&Trace], f: &dyn Fn(&Trace) -> Vec<f64>) -> (f64, f64) {
    let vals: Vec<f64> = traces.iter().flat_map(|t| f(t)).filter(|v| v.is_finite()).collect();
    let lo = vals.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() || !hi.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-6);
    (lo - pad, hi + pad)
}

/// A tick label with as many decimals as the axis span needs, and no "-0".
fn tick(v: f64, span: f64) -> String {
    let decimals = (2.0 - span.abs().max(1e-12).log10().floor()).clamp(0.0, 8.0) as usize;
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') { s.trim_start_matches('-').to_string() } else { s }
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, fig: &Figure, traces: &[&Trace], joint: usize) -> std::result::Result<(), String> {
    let t_max = traces.iter().filter_map(|t| t.t.last().copied()).fold(0.0, f64::max).max(1e-3);
    let scaled: Vec<&Trace> = traces.iter().copied().filter(|t| t.controller != RAW_MEASURED).collect();
    let (lo, hi) = range(if scaled.is_empty() { traces } else { &scaled }, &|t: &Trace| {
        let mut v = (fig.signal)(t, joint).to_vec();
        if fig.with_reference {
            v.extend_from_slice(&t.q_ref[joint]);
        }
        v
    });
    let caption = match fig.panels {
        Some(p) => p[joint].to_string(),
        None if fig.single => fig.title.to_string(),
        None => format!("{} — joint {}", fig.title, joint + 1),
    };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..t_max, lo..hi)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .y_label_formatter(&|v| tick(*v, hi - lo))
        .x_label_formatter(&|v| tick(*v, t_max))
        .x_desc("t (s)")
        .y_desc(fig.unit)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(|e| e.to_string())?;
    for (k, tr) in traces.iter().enumerate() {
        let c = color(&tr.controller, k);
        let pts: Vec<(f64, f64)> = tr.t.iter().copied().zip((fig.signal)(tr, joint).iter().copied()).filter(|p| p.1.is_finite() && p.1 >= lo && p.1 <= hi).collect();
        let width = if tr.controller == RAW_MEASURED { 1 } else { 2 };
        chart
            .draw_series(LineSeries::new(pts, c.stroke_width(width)))
            .map_err(|e| e.to_string())?
            .label(tr.controller.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    // The reference goes on top, dashed, so that it shows where a controller tracks it.
    if let Some(first) = traces.first().filter(|_| fig.with_reference) {
        let pts: Vec<(f64, f64)> = first.t.iter().copied().zip(first.q_ref[joint].iter().copied()).collect();
        chart
            .draw_series(DashedLineSeries::new(pts, 8, 6, RGBColor(220, 30, 30).stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label("reference")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RGBColor(220, 30, 30).stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// The panel grid (rows, columns) for `n` panels: stacked up to three, two columns beyond.
pub fn grid(n: usize) -> (usize, usize) {
    if n <= 3 { (n.max(1), 1) } else { (n.div_ceil(2), 2) }
}

/// The figure size for `n` panels (pixels): 450 high per row, the paper's 1400 x 900 at two.
pub fn figure_size(n: usize) -> (u32, u32) {
    let (rows, cols) = grid(n);
    (if cols == 1 { 1400 } else { 2000 }, (450 * rows as u32).max(450))
}

fn draw_figure<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, fig: &Figure, traces: &[&Trace]) -> std::result::Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let n = if fig.single { 1 } else { traces.iter().map(|t| t.joints()).max().unwrap_or(0) };
    let panels = root.split_evenly(grid(n));
    for (j, area) in panels.iter().enumerate().take(n) {
        draw_panel(area, fig, traces, j)?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Label of the raw measured gap in the zeta figure (drawn thin and light, not used for scale).
const RAW_MEASURED: &str = "measured zeta";

/// Centred moving average over `w` samples.
fn moving_average(v: &[f64], w: usize) -> Vec<f64> {
    let h = w / 2;
    (0..v.len())
        .map(|i| {
            let (a, b) = (i.saturating_sub(h), (i + h + 1).min(v.len()));
            v[a..b].iter().sum::<f64>() / (b - a) as f64
        })
        .collect()
}

/// The zeta figure's traces: the measured gap along the first neural run (raw, and its 50 ms
/// moving average), then each neural run's estimate.
fn zeta_traces(traces: &[Trace]) -> Vec<Trace> {
    let neural: Vec<&Trace> = traces.iter().filter(|t| t.zeta_hat.iter().flatten().any(|v| *v != 0.0)).collect();
    let Some(first) = neural.first() else { return Vec::new() };
    let dt = if first.t.len() > 1 { first.t[1] - first.t[0] } else { 1e-3 };
    let w = ((0.05 / dt).round() as usize).max(1);
    let mut raw = (*first).clone();
    raw.controller = RAW_MEASURED.into();
    raw.zeta_hat = first.zeta_measured.clone();
    let mut mean = (*first).clone();
    mean.controller = format!("measured zeta, 50 ms mean ({})", first.controller);
    mean.zeta_hat = first.zeta_measured.iter().map(|z| moving_average(z, w)).collect();
    let mut out = vec![raw, mean];
    out.extend(neural.iter().map(|t| (*t).clone()));
    out
}

/// Writes the figures for `traces` into `dir` as PNG and SVG; returns the files written.
pub fn write_figures(traces: &[Trace], dir: &Path) -> Result<Vec<PathBuf>> {
    ensure_font();
    if !dir.is_dir() {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "creating plot directory", e))?;
    }
    let joints = traces.iter().map(|t| t.joints()).max().unwrap_or(2);
    let figs = [
        Figure { name: "positions", title: if joints == 2 { "Angle response vs reference (paper Figs. 2-3)" } else { "Joint position vs reference" }, unit: "q (rad)", signal: |t, j| &t.q[j], with_reference: true, panels: None, single: false },
        Figure { name: "torques", title: if joints == 2 { "Control torque (paper Figs. 4-5)" } else { "Control torque" }, unit: "tau (N m)", signal: |t, j| &t.tau[j], with_reference: false, panels: None, single: false },
        Figure { name: "errors", title: if joints == 2 { "Tracking error e = q - q_ref (paper Figs. 8-9)" } else { "Tracking error e = q - q_ref" }, unit: "e (rad)", signal: |t, j| &t.e[j], with_reference: false, panels: None, single: false },
        Figure { name: "zeta", title: "Network estimate zeta_hat vs measured gap zeta", unit: "zeta (rad/s^2)", signal: |t, j| &t.zeta_hat[j], with_reference: false, panels: None, single: false },
        Figure { name: "tip_error", title: "Tip Cartesian tracking error |p(q) - p(q_ref)|", unit: "m", signal: |t, _| &t.tip_error, with_reference: false, panels: None, single: true },
    ];

    let zeta = zeta_traces(traces);

    // The figures are independent: drawn in parallel, listed in this order.
    use rayon::prelude::*;
    let written: Vec<Vec<PathBuf>> = figs
        .par_iter()
        .map(|fig| -> Result<Vec<PathBuf>> {
            let set: Vec<&Trace> = if fig.name == "zeta" { zeta.iter().collect() } else { traces.iter().collect() };
            // A log without the tip's error (written before armlab had it) has no such figure.
            if set.is_empty() || (fig.single && set.iter().all(|t| t.tip_error.iter().all(|v| !v.is_finite()))) {
                return Ok(Vec::new());
            }
            let size = if fig.single { (1400, 450) } else { figure_size(joints) };
            let png = dir.join(format!("{}.png", fig.name));
            let svg = dir.join(format!("{}.svg", fig.name));
            let fail = |p: &Path, e: String| Error::Log { path: p.to_path_buf(), reason: format!("plotting: {e}") };
            draw_figure(BitMapBackend::new(&png, size).into_drawing_area(), fig, &set).map_err(|e| fail(&png, e))?;
            draw_figure(SVGBackend::new(&svg, size).into_drawing_area(), fig, &set).map_err(|e| fail(&svg, e))?;
            Ok(vec![png, svg])
        })
        .collect::<Result<_>>()?;
    Ok(written.into_iter().flatten().collect())
}

/// A two-panel figure of any signals, for studies: each trace carries its signals in `q` (one
/// vector per panel) and its label in `controller`; `panels` are the captions, `unit` labels
/// the y axes. Written as `dir/name.png` (width x height pixels) and `dir/name.svg`.
pub fn write_signal_figure(traces: &[Trace], dir: &Path, name: &str, panels: [&str; 2], unit: &str, size: (u32, u32)) -> Result<Vec<PathBuf>> {
    ensure_font();
    if !dir.is_dir() {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "creating plot directory", e))?;
    }
    let fig = Figure { name, title: "", unit, signal: |t, j| &t.q[j], with_reference: false, panels: Some(panels), single: false };
    let set: Vec<&Trace> = traces.iter().collect();
    let png = dir.join(format!("{name}.png"));
    let svg = dir.join(format!("{name}.svg"));
    let fail = |p: &Path, e: String| Error::Log { path: p.to_path_buf(), reason: format!("plotting: {e}") };
    draw_figure(BitMapBackend::new(&png, size).into_drawing_area(), &fig, &set).map_err(|e| fail(&png, e))?;
    draw_figure(SVGBackend::new(&svg, size).into_drawing_area(), &fig, &set).map_err(|e| fail(&svg, e))?;
    Ok(vec![png, svg])
}
