//! The `armlab` command line: subcommands -> library calls, nothing else.

use anyhow::{bail, Context};
use armlab::plant::PlantKind;
use armlab::run::{self, LogOptions, RunReport};
use armlab::scenario::{ControllerKind, Scenario};
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

mod cli;
use cli::progress::Progress;

/// Printing that never panics. std's `println!` panics when stdout is a closed pipe
/// (`armlab merge ... | head -1`: "failed printing to stdout: Broken pipe", exit 101). The
/// macros below shadow std's for this whole file: a write that fails turns that stream off for
/// the rest of the process and the work goes on, so every result file is still written. A
/// closed pipe is the reader's choice and stays quiet (the exit status is the work's); any
/// other failure (a full disk behind `> file`) is remembered, and the process then ends with
/// an error that says so ([`out::failure`]). (Resetting SIGPIPE to its default instead would
/// kill the process at its first print, before the files that follow it are written, and
/// exists only on Unix.)
mod out {
    use std::io::Write;
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Mutex;

    static STDOUT_OFF: AtomicBool = AtomicBool::new(false);
    static STDERR_OFF: AtomicBool = AtomicBool::new(false);
    static FAILURE: Mutex<Option<String>> = Mutex::new(None);

    fn write(off: &AtomicBool, name: &str, w: &mut dyn Write, args: std::fmt::Arguments, newline: bool) {
        if off.load(Ordering::Relaxed) {
            return;
        }
        let r = w.write_fmt(args).and_then(|_| if newline { w.write_all(b"\n") } else { Ok(()) }).and_then(|_| w.flush());
        if let Err(e) = r {
            off.store(true, Ordering::Relaxed);
            if e.kind() != std::io::ErrorKind::BrokenPipe
                && let Ok(mut f) = FAILURE.lock()
            {
                f.get_or_insert_with(|| format!("writing to {name} failed: {e}"));
            }
        }
    }

    /// A write to stdout or stderr that failed for another reason than a closed pipe.
    pub fn failure() -> Option<String> {
        FAILURE.lock().ok().and_then(|f| f.clone())
    }

    pub fn stdout(args: std::fmt::Arguments, newline: bool) {
        write(&STDOUT_OFF, "stdout", &mut std::io::stdout().lock(), args, newline);
    }

    pub fn stderr(args: std::fmt::Arguments, newline: bool) {
        write(&STDERR_OFF, "stderr", &mut std::io::stderr().lock(), args, newline);
    }
}

macro_rules! println {
    () => { $crate::out::stdout(format_args!(""), true) };
    ($($t:tt)*) => { $crate::out::stdout(format_args!($($t)*), true) };
}
#[allow(unused_macros)] // for print! calls to come
macro_rules! print {
    ($($t:tt)*) => { $crate::out::stdout(format_args!($($t)*), false) };
}
macro_rules! eprintln {
    () => { $crate::out::stderr(format_args!(""), true) };
    ($($t:tt)*) => { $crate::out::stderr(format_args!($($t)*), true) };
}
#[allow(unused_macros)]
macro_rules! eprint {
    ($($t:tt)*) => { $crate::out::stderr(format_args!($($t)*), false) };
}

#[derive(Parser)]
#[command(name = "armlab", version, about = "A testbed for robot-arm control research: SMC and neural SMC of any serial arm (any joint count; the paper's two-link arm by default) on a rapier3d plant loaded from URDF")]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run one controller on one arm and report the paper's measures.
    Run(RunArgs),
    /// Train the network offline (backpropagation under NNSMC) and write a weights file.
    Train(TrainArgs),
    /// Run every controller (the paper's, the baselines, the ablations) on the same seeds: the
    /// paper's Table 1, the baselines, the ablations, and the claims decided on them.
    Compare(CompareArgs),
    /// Monte Carlo over plants x controllers x seeds on all cores, shardable across machines.
    Sweep(SweepArgs),
    /// Combine shard CSVs (files or directories) into the unsharded result and its summary.
    Merge(MergeArgs),
    /// Draw the paper's figures from one or more run logs (MCAP), read back from the files.
    Plot(PlotArgs),
    /// Rerun the configuration recorded in a report (compare's report.json or run's metrics
    /// JSON) and check that the results are identical.
    Rerun(RerunArgs),
    /// Measure the cost per step of the plant and the closed loop on this machine.
    Bench(BenchArgs),
    /// Choose the engine's substeps for an arm by closed-loop parity: SMC on the analytic RK4
    /// twin and on rapier at each candidate; the fewest substeps within the tolerance on every
    /// joint (optionally written as a scenario file).
    Parity(ParityArgs),
    /// Print the controlled chain of any URDF and its M(q), bias and G(q) at a state.
    Inspect(armlab::inspect::InspectArgs),
    /// Write the Foxglove layout for an arm (a plot per joint; the paper's layout for two
    /// joints), to import with Layouts -> Import from file.
    Layout(LayoutArgs),
}

#[derive(Args, Debug)]
struct LayoutArgs {
    /// URDF of the arm.
    #[arg(long)]
    urdf: PathBuf,
    /// The chain's tip link.
    #[arg(long)]
    tip: Option<String>,
    /// Layout file to write.
    #[arg(long, default_value = "armlab-layout.json")]
    out: PathBuf,
    /// Overwrite an existing file.
    #[arg(long)]
    force: bool,
}

fn cmd_layout(a: &LayoutArgs) -> anyhow::Result<bool> {
    let arm = armlab::arm::Arm::load(&a.urdf, a.tip.as_deref(), &[])?;
    armlab::log::check_output_path(&a.out, a.force)?;
    let text = if arm.is_paper_family() { armlab::log::LAYOUT_JSON.to_string() } else { serde_json::to_string_pretty(&armlab::log::layout::layout(arm.dof(), true, false))? + "\n" };
    std::fs::write(&a.out, text).with_context(|| format!("{}: writing the layout", a.out.display()))?;
    println!("{}: layout for {} ({} joints); import it in Foxglove with Layouts -> Import from file", a.out.display(), a.urdf.display(), arm.dof());
    Ok(true)
}

#[derive(Args, Debug)]
struct RerunArgs {
    /// report.json of `armlab compare`, or the metrics JSON of `armlab run`.
    report: PathBuf,
    /// Output directory for the rerun's files.
    #[arg(long, default_value = "runs/rerun")]
    out: PathBuf,
}

#[derive(Args, Debug)]
struct SweepArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Controllers (default: the paper's four).
    #[arg(long = "controllers", num_args = 1.., value_enum, value_name = "CONTROLLER")]
    controllers: Vec<ControllerKind>,
    /// Number of evaluation seeds (1..=N).
    #[arg(long, default_value_t = 10)]
    seeds: u64,
    /// Output directory (runs CSV, summary, weights cache).
    #[arg(long, default_value = "runs/sweep")]
    out: PathBuf,
    /// Worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
    jobs: usize,
    /// Run only shard K of N of the work (1-based: K in 1..=N).
    #[arg(long, value_name = "K/N", conflicts_with_all = ["shard_index", "shard_count"])]
    shard: Option<String>,
    /// Run only shard I of --shard-count N, 0-based (I in 0..=N-1): a Slurm task ID of
    /// --array=0-(N-1), or a Kubernetes JOB_COMPLETION_INDEX.
    #[arg(long, value_name = "I", requires = "shard_count")]
    shard_index: Option<String>,
    /// The number of shards N, with --shard-index.
    #[arg(long, value_name = "N", requires = "shard_index")]
    shard_count: Option<String>,
    /// Write one MCAP per run.
    #[arg(long)]
    logs: bool,
    /// Overwrite existing outputs.
    #[arg(long)]
    force: bool,
}

#[derive(Args, Debug)]
struct MergeArgs {
    /// Shard CSVs or directories holding runs*.csv.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Output directory for the merged runs.csv and summary.
    #[arg(long, default_value = "runs/merged")]
    out: PathBuf,
    /// Merge the shards that are there when some are missing; the summary lists the missing.
    #[arg(long)]
    allow_partial: bool,
    /// Overwrite existing outputs (an earlier merge of the same study is replaced without it).
    #[arg(long)]
    force: bool,
}

#[derive(Args, Debug)]
struct PlotArgs {
    /// Run logs written by armlab (several are overlaid, one colour per controller).
    #[arg(required = true)]
    logs: Vec<PathBuf>,
    /// Output directory for the PNG and SVG figures.
    #[arg(long, default_value = "plots")]
    out: PathBuf,
}

#[derive(Args, Debug)]
struct TrainArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Training episodes.
    #[arg(long)]
    episodes: Option<usize>,
    /// SGD learning rate.
    #[arg(long)]
    learning_rate: Option<f64>,
    /// Weights file to write.
    #[arg(long, default_value = "weights.json")]
    out: PathBuf,
    /// Overwrite an existing file.
    #[arg(long)]
    force: bool,
}

#[derive(Args, Debug, Default)]
struct CompareArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Number of evaluation seeds (1..=N).
    #[arg(long, default_value_t = 3)]
    seeds: u64,
    /// Output directory for report.md, report.json, weights.json and the logs.
    #[arg(long, default_value = "runs")]
    out: PathBuf,
    /// Write no MCAP logs.
    #[arg(long)]
    no_logs: bool,
    /// Draw no figures.
    #[arg(long)]
    no_figures: bool,
    /// Overwrite existing outputs.
    #[arg(long)]
    force: bool,
}

#[derive(Args, Debug)]
struct BenchArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Repeats per figure (the median is reported).
    #[arg(long, default_value_t = 11)]
    repeats: usize,
}

#[derive(Args, Debug)]
struct ParityArgs {
    /// The arm, seed, duration, nominal model, ... (`--controller` defaults to smc here, the
    /// criterion of issue 12; `--plant` is ignored: both plants run).
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Seeds: parity must hold at each of SEED, SEED+1, ..., SEED+N-1 (`--seed`, default 1;
    /// N from 1 to 1000).
    #[arg(long, default_value_t = 3)]
    seeds: u64,
    /// Substep counts to try (comma-separated).
    #[arg(long, value_delimiter = ',', default_values_t = armlab::parity::DEFAULT_SUBSTEPS)]
    substeps: Vec<usize>,
    /// Largest |ISE on the engine / ISE on the analytic plant - 1| on any joint (0.02 = 2%).
    #[arg(long, default_value_t = armlab::parity::DEFAULT_TOLERANCE, allow_negative_numbers = true)]
    tolerance: f64,
    /// Write the scenario with the chosen engine here (TOML; `armlab run --scenario FILE`).
    #[arg(long, value_name = "FILE")]
    write: Option<PathBuf>,
    /// Overwrite an existing file.
    #[arg(long)]
    force: bool,
}

/// Scenario overrides: every flag replaces the scenario file's (or the default's) value.
#[derive(Args, Debug, Default)]
struct ScenarioArgs {
    /// TOML scenario file (fields as in `Scenario`; absent fields keep the paper's defaults).
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// URDF of the true arm (`sweep` takes several: `--urdf A B C`; `--urdfs` is an alias).
    #[arg(long, visible_alias = "urdfs", num_args = 1.., value_name = "URDF")]
    urdf: Vec<PathBuf>,
    /// The named defaults for what the scenario leaves out: `paper` (the paper's setup: its
    /// closed-form model, reference, q0 = 0, 1 N m disturbance, 6-iteration engine; its two-link
    /// family only), `urdf` (any arm's own defaults), or `auto` (default: paper on the paper's
    /// family, urdf otherwise; the choice is printed).
    #[arg(long, value_enum)]
    preset: Option<armlab::preset::Preset>,
    /// Controller.
    #[arg(long, value_enum)]
    controller: Option<ControllerKind>,
    /// Plant: the rapier engine, or the analytic RK4 twin of the same URDF.
    #[arg(long, value_enum)]
    plant: Option<PlantKind>,
    /// Run length (s).
    #[arg(long)]
    duration: Option<f64>,
    /// Control and plant step (s).
    #[arg(long)]
    dt: Option<f64>,
    /// Seed of the disturbance and noise streams.
    #[arg(long)]
    seed: Option<u64>,
    /// Disturbance amplitude a (N m): tau_d uniform in [-a, a] per joint per step (the paper's
    /// "random noise of unity").
    #[arg(long)]
    noise: Option<f64>,
    /// Gaussian measurement noise on q (rad, standard deviation).
    #[arg(long)]
    meas_noise_q: Option<f64>,
    /// Gaussian measurement noise on q' (rad/s, standard deviation).
    #[arg(long)]
    meas_noise_qd: Option<f64>,
    /// What the controller believes the arm is: `paper` (the paper's closed form, its
    /// two-link family only), `urdf` (the true URDF's rigid bodies, without friction), or a
    /// URDF path (e.g. the arm without its payload). Default: paper on the paper's family, urdf
    /// otherwise.
    #[arg(long, value_name = "paper|urdf|PATH")]
    nominal: Option<String>,
    /// A folder holding ROS packages, for `package://NAME/...` mesh URIs (repeatable; searched
    /// before ROS_PACKAGE_PATH and the folders above the URDF).
    #[arg(long = "package-path", value_name = "DIR")]
    package_paths: Vec<PathBuf>,
    /// The chain's tip link (default: the leaf reached through the most actuated joints).
    #[arg(long, value_name = "LINK")]
    tip: Option<String>,
    /// Weld a movable joint off the chain at a value (rad or m): NAME=VALUE; repeatable.
    #[arg(long = "lock", value_name = "NAME=VALUE")]
    locks: Vec<String>,
    /// Reference centres c_i of q_d,i = c_i + a_i sin(w_i t + phi_i): one value (every joint) or
    /// one per joint, comma-separated (rad or m).
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    ref_center: Option<Vec<f64>>,
    /// Reference amplitudes a_i (rad or m).
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    ref_amplitude: Option<Vec<f64>>,
    /// Reference angular frequencies w_i (rad/s).
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    ref_omega: Option<Vec<f64>>,
    /// Reference phases phi_i (rad).
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    ref_phase: Option<Vec<f64>>,
    /// Hidden units of the network (default 2n + 1 for n joints: 5 on the paper's arm).
    #[arg(long)]
    hidden: Option<usize>,
    /// Sliding-surface slopes beta (1/s): one value or one per joint.
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    beta: Option<Vec<f64>>,
    /// Boundary layer delta (rad/s).
    #[arg(long)]
    delta: Option<f64>,
    /// Switching gains k: one value or one per joint.
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    k: Option<Vec<f64>>,
    /// Weights file for the neural controllers (trained first when absent).
    #[arg(long)]
    weights: Option<PathBuf>,
    /// Steps between logged samples in the MCAP (1 = every step; the measures always use all).
    #[arg(long)]
    log_every: Option<usize>,
    /// Initial joint positions (rad or m): one value or one per joint (default: 0 on the
    /// paper's arm, the reference's centres otherwise).
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    q0: Option<Vec<f64>>,
    /// ANNSMC hidden-layer adaptation rate eta2 (paper: 1.5).
    #[arg(long)]
    eta2: Option<f64>,
    /// CTC bandwidth w per joint (rad/s): Kp = w^2, Kd = 2w.
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    ctc_omega: Option<Vec<f64>>,
    /// PID proportional gains per joint (N m/rad; default: pole placement).
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    pid_kp: Option<Vec<f64>>,
    /// PID integral gains per joint (N m/(rad s)).
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    pid_ki: Option<Vec<f64>>,
    /// PID derivative gains per joint (N m s/rad).
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    pid_kd: Option<Vec<f64>>,
    /// Super-twisting perturbation-rate bound L per joint (rad/s^3): k1 = 1.5 sqrt(L), k2 = 1.1 L.
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    stsmc_l: Option<Vec<f64>>,
}

#[derive(Args, Debug, Default)]
struct RunArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// MCAP log to write (default: runs/<controller>-seed<k>.mcap; an existing file, e.g. the
    /// comparison's log of that controller and seed, is kept unless --force).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Metrics JSON to write.
    #[arg(long)]
    metrics: Option<PathBuf>,
    /// Write no MCAP log.
    #[arg(long)]
    no_log: bool,
    /// Overwrite existing output files.
    #[arg(long)]
    force: bool,
    /// Serve the run live to the Foxglove app over WebSocket on 127.0.0.1.
    #[arg(long)]
    live: bool,
    /// Port of the live server.
    #[arg(long, default_value_t = 8765)]
    port: u16,
    /// Pace of the live run relative to real time (0 = as fast as possible).
    #[arg(long, default_value_t = 1.0)]
    rate: f64,
    /// With --live: the streaming topics' display rate, at most this many messages per second
    /// of wall time, on the grid of the logged samples; the run and its measures still use every
    /// step. Above 30 a Foxglove-compatible viewer may warn of high-frequency topics as it joins.
    #[arg(long, default_value_t = armlab::log::LIVE_DEFAULT_HZ)]
    live_hz: f64,
    /// With --live: exit when the run ends instead of serving until Ctrl-C.
    #[arg(long)]
    live_exit: bool,
}

#[cfg(feature = "live")]
type Live = armlab::log::live::LiveServer;

/// Without the `live` feature there is no server: a type with no values stands in for it.
#[cfg(not(feature = "live"))]
enum Live {}

#[cfg(not(feature = "live"))]
impl Live {
    fn stop(self, _timeout: std::time::Duration) -> bool {
        match self {}
    }
}

#[cfg(not(feature = "live"))]
impl armlab::log::LiveTarget for Live {
    fn sink(&self, _run_name: &str) -> armlab::Result<Box<dyn armlab::log::Sink>> {
        match *self {}
    }
}

#[cfg(feature = "live")]
fn start_live(a: &RunArgs) -> anyhow::Result<Option<std::sync::Arc<Live>>> {
    if !a.live {
        return Ok(None);
    }
    let server = armlab::log::live::LiveServer::start_with_hz(a.port, a.rate, a.live_hz)?;
    let (ws, app) = server.urls();
    eprintln!("live view: {ws} (rate {}x real time, streaming at {} Hz)", a.rate, a.live_hz);
    eprintln!("  open in Foxglove: Open connection -> Foxglove WebSocket -> {ws}, or {app}");
    eprintln!("  then Layouts -> Import from file -> foxglove/armlab-layout.json");
    Ok(Some(std::sync::Arc::new(server)))
}

#[cfg(not(feature = "live"))]
fn start_live(a: &RunArgs) -> anyhow::Result<Option<std::sync::Arc<Live>>> {
    if a.live {
        bail!("--live: this armlab was built without the `live` feature (cargo build --features live)");
    }
    Ok(None)
}

/// A per-joint flag's values: one (every joint) or one per joint; the count is checked against
/// the arm when the run resolves its scenario.
fn per_joint(name: &str, v: &[f64]) -> anyhow::Result<armlab::joints::PerJoint> {
    if v.is_empty() {
        bail!("--{name} needs a value");
    }
    Ok(if v.len() == 1 { armlab::joints::PerJoint::all(v[0]) } else { armlab::joints::PerJoint::each(v.to_vec()) })
}

/// `NAME=VALUE` of `--lock`.
fn lock(spec: &str) -> anyhow::Result<(String, f64)> {
    let Some((name, value)) = spec.split_once('=') else {
        bail!("--lock {spec}: expected NAME=VALUE (a joint name and its value in rad or m)");
    };
    let v: f64 = value.trim().parse().map_err(|_| anyhow::anyhow!("--lock {spec}: '{value}' is not a number"))?;
    if name.trim().is_empty() || !v.is_finite() {
        bail!("--lock {spec}: needs a joint name and a finite value");
    }
    Ok((name.trim().to_string(), v))
}

impl ScenarioArgs {
    /// The scenario of a one-arm command: at most one `--urdf`.
    fn resolve(&self) -> anyhow::Result<Scenario> {
        if self.urdf.len() > 1 {
            bail!("--urdf: {} files given; this command runs one arm (`armlab sweep --urdf A B ...` runs several)", self.urdf.len());
        }
        self.resolve_base()
    }

    /// The scenario with the first `--urdf` (if any); a sweep reads the whole list itself.
    fn resolve_base(&self) -> anyhow::Result<Scenario> {
        let mut s = match &self.scenario {
            Some(p) => Scenario::from_toml_file(p)?,
            None => Scenario::default(),
        };
        if let Some(v) = self.urdf.first() {
            s.urdf = v.clone();
        }
        if let Some(v) = self.controller {
            s.controller = v;
        }
        if let Some(v) = self.plant {
            s.plant = v;
        }
        if let Some(v) = self.duration {
            s.duration = v;
        }
        if let Some(v) = self.dt {
            s.dt = v;
        }
        if let Some(v) = self.seed {
            s.seed = v;
        }
        if let Some(v) = self.noise {
            s.disturbance = Some(armlab::joints::PerJoint::all(v));
        }
        if let Some(v) = self.meas_noise_q {
            s.measurement_noise.q_std = v;
        }
        if let Some(v) = self.meas_noise_qd {
            s.measurement_noise.qd_std = v;
        }
        if let Some(v) = &self.beta {
            s.gains.beta = per_joint("beta", v)?;
        }
        if let Some(v) = self.delta {
            s.gains.delta = v;
        }
        if let Some(v) = &self.k {
            s.gains.k = per_joint("k", v)?;
        }
        if let Some(v) = &self.weights {
            s.weights = Some(v.clone());
        }
        if let Some(v) = self.log_every {
            s.log_every = v;
        }
        if let Some(v) = &self.q0 {
            s.initial.q = Some(per_joint("q0", v)?);
        }
        if let Some(v) = self.eta2 {
            s.adaptive.eta2 = v;
        }
        if let Some(v) = &self.ctc_omega {
            s.ctc.omega = per_joint("ctc-omega", v)?;
        }
        if let Some(v) = &self.pid_kp {
            s.pid.kp = Some(per_joint("pid-kp", v)?);
        }
        if let Some(v) = &self.pid_ki {
            s.pid.ki = Some(per_joint("pid-ki", v)?);
        }
        if let Some(v) = &self.pid_kd {
            s.pid.kd = Some(per_joint("pid-kd", v)?);
        }
        if let Some(v) = &self.stsmc_l {
            s.stsmc.l = per_joint("stsmc-l", v)?;
        }
        if let Some(v) = self.preset {
            s.preset = v;
        }
        if let Some(v) = &self.nominal {
            s.nominal = armlab::scenario::NominalSpec::parse(v);
        }
        if let Some(v) = &self.tip {
            s.tip = Some(v.clone());
        }
        if !self.package_paths.is_empty() {
            s.package_paths = self.package_paths.clone();
        }
        if !self.locks.is_empty() {
            s.locks = self.locks.iter().map(|l| lock(l)).collect::<anyhow::Result<_>>()?;
        }
        if let Some(h) = self.hidden {
            s.training.hidden = Some(h);
        }
        if self.ref_center.is_some() || self.ref_amplitude.is_some() || self.ref_omega.is_some() || self.ref_phase.is_some() {
            use armlab::reference::{Reference, Sines};
            // Flags give per-joint sines; what they leave out keeps the scenario's sines, or the
            // arm's defaults (the paper's reference written as sines on its family).
            let mut sines = match &s.reference {
                Some(Reference::Sines(x)) => x.clone(),
                _ => Sines::default(),
            };
            if let Some(v) = &self.ref_center {
                sines.center = Some(per_joint("ref-center", v)?);
            }
            if let Some(v) = &self.ref_amplitude {
                sines.amplitude = Some(per_joint("ref-amplitude", v)?);
            }
            if let Some(v) = &self.ref_omega {
                sines.omega = Some(per_joint("ref-omega", v)?);
            }
            if let Some(v) = &self.ref_phase {
                sines.phase = Some(per_joint("ref-phase", v)?);
            }
            s.reference = Some(Reference::Sines(sines));
        }
        s.validate()?;
        Ok(s)
    }
}

fn print_report(r: &RunReport) {
    println!("armlab run: {} on {} ({} plant), seed {}, {} s at dt = {} s, {} steps", r.controller, r.urdf, r.plant, r.seed, r.duration_s, r.dt_s, r.steps);
    for line in armlab::preset::describe(&r.scenario, &r.preset_why).lines() {
        println!("  {line}");
    }
    let m = &r.metrics;
    let joints = m.ise.len();
    let header: String = (1..=joints).map(|j| format!(" {:>12}", format!("joint {j}"))).collect();
    println!("  {:<26}{header}", "measure");
    let row = |name: &str, v: &[f64]| println!("  {:<26}{}", name, v.iter().map(|x| format!(" {x:>12.6}")).collect::<String>());
    row("ISE (rad^2 s)", &m.ise);
    row("settling time (s)", &m.settle_s);
    row("RMS e, second half (rad)", &m.rms_late);
    row(&format!("max |e|, last {} s (rad)", m.tail_s), &m.max_abs_e_tail);
    row("chattering TV (N m/s)", &m.tv_per_s);
    row("max |tau| (N m)", &m.max_abs_tau);
    row("saturated fraction", &m.saturated_fraction);
    println!("  status: {}{}   wall: {:.3} s", r.status, r.failure.as_deref().map(|f| format!(" ({f})")).unwrap_or_default(), r.wall_s);
}

fn cmd_run(a: &RunArgs) -> anyhow::Result<bool> {
    let s = a.scenario.resolve()?;
    // Every run logs: without --out, to runs/<controller>-seed<k>.mcap. No existing file is
    // overwritten without --force, the default path included: it is also where the comparison
    // (`cargo run --release`) puts its logs.
    let (mcap, mcap_force) = match (&a.out, a.no_log) {
        (_, true) => (None, false),
        (Some(p), false) => (Some(p.clone()), a.force),
        (None, false) => {
            std::fs::create_dir_all("runs").context("creating runs/")?;
            let p = PathBuf::from(format!("runs/{}-seed{}.mcap", s.controller.as_str(), s.seed));
            if p.exists() && !a.force {
                bail!("{}: the default log path exists (perhaps the comparison's log): pass --out FILE for another, or --force to overwrite", p.display());
            }
            (Some(p), a.force)
        }
    };
    let metrics = a.metrics.clone();
    let force = a.force;
    if let Some(p) = &mcap {
        armlab::log::check_output_path(p, mcap_force)?;
    }
    for p in metrics.iter() {
        armlab::log::check_output_path(p, force)?;
    }
    let mut s = s;
    if s.controller.needs_weights() && s.weights.is_none() {
        let path = metrics.as_ref().map_or_else(|| PathBuf::from("weights.json"), |m| m.with_extension("weights.json"));
        armlab::log::check_output_path(&path, force)?;
        eprintln!("{} needs network weights and none were given (--weights): training first", s.controller.as_str());
        let w = train_with_bar("run", &s)?;
        w.save(&path, force)?;
        eprintln!("  weights: {}", path.display());
        s.weights = Some(path);
    }
    let live = start_live(a)?;
    let live_target = live.clone().map(|l| l as std::sync::Arc<dyn armlab::log::LiveTarget>);
    let report = run::run(&s, &LogOptions { mcap: mcap.clone(), force: mcap_force, live: live_target, record_tape: false })?;
    let output = RunOutputView { report };
    for w in &output.report.warnings {
        eprintln!("armlab: warning: {w}");
    }
    print_report(&output.report);
    if let Some(p) = &mcap {
        println!("  log: {}", p.display());
    }
    if let Some(p) = &metrics {
        let json = serde_json::to_string_pretty(&output.report.to_json())?;
        std::fs::write(p, json + "\n").with_context(|| format!("{}: writing metrics", p.display()))?;
        println!("  metrics: {}", p.display());
    }
    if let Some(server) = live
        && !a.live_exit
        && !armlab::interrupt::requested()
    {
        eprintln!("run finished; the live view stays up until Ctrl-C");
        // Ending the finished run's view is the normal way out, not an interruption: the
        // handler says so, and the flag it sets is cleared once seen.
        armlab::interrupt::set_waiting(true);
        while !armlab::interrupt::requested() {
            std::thread::sleep(std::time::Duration::from_millis(100));
        }
        armlab::interrupt::clear();
        match std::sync::Arc::try_unwrap(server) {
            Ok(server) => {
                let ended = server.stop(std::time::Duration::from_secs(10));
                eprintln!("live view stopped{}", if ended { "" } else { " (its tasks did not end within 10 s; the exit ends them)" });
            }
            Err(_) => eprintln!("live view: the server is still in use elsewhere; leaving it to the exit"),
        }
    }
    Ok(output.report.ok())
}

/// What `cmd_run` prints from.
struct RunOutputView {
    report: RunReport,
}

fn cmd_bench(a: &BenchArgs) -> anyhow::Result<bool> {
    let s = a.scenario.resolve()?;
    println!("armlab bench: {} s runs on {} at dt = {} s ({} steps), {} repeats, {} cores", s.duration, s.urdf.display(), s.dt, s.steps(), a.repeats, rayon::current_num_threads());
    let b = bar(1, "bench");
    b.set_message("measuring (about a minute)");
    let r = armlab::bench::headline(&s, a.repeats, &std::env::temp_dir())?;
    b.finish_and_clear();
    println!("  {:<52} {:>10} {:>10} {:>10}", "figure", "median", "min", "max");
    for f in &r.figures {
        println!("  {:<52} {:>10.3} {:>10.3} {:>10.3}  {}", f.name, f.median, f.min, f.max, f.unit);
    }
    println!("  targets:");
    for t in &r.targets {
        println!("  {:<52} {:>10.3}  {:<8} {}", t.what, t.value, t.limit, if t.met { "met" } else { "NOT MET" });
    }
    Ok(true)
}

fn cmd_parity(a: &ParityArgs) -> anyhow::Result<bool> {
    let mut s = a.scenario.resolve()?;
    if a.scenario.controller.is_none() {
        s.controller = ControllerKind::Smc;
    }
    let seeds = armlab::parity::seeds(s.seed, a.seeds)?;
    armlab::parity::validate(&s, &seeds, &a.substeps, a.tolerance)?;
    if let Some(p) = &a.write {
        armlab::log::check_output_path(p, a.force)?;
    }
    if a.scenario.plant.is_some() {
        eprintln!("armlab parity: --plant is ignored: the study runs both plants");
    }
    let b = bar(1, "parity");
    b.set_message(format!("{} closed loops of {} s", (armlab::parity::distinct(&a.substeps).len() + 1) * seeds.len(), s.duration));
    let study = armlab::parity::study(&s, &seeds, &a.substeps, a.tolerance)?;
    b.finish_and_clear();
    let fmt = |v: &[f64], f: &dyn Fn(f64) -> String| v.iter().map(|&x| f(x)).collect::<Vec<_>>().join(" ");
    println!(
        "armlab parity: {} ({} joints), {}, seeds {:?}, {} s at dt = {} s; parity = each joint's ISE within {}% of the analytic plant's at every seed",
        s.urdf.display(),
        study.dof,
        s.controller.as_str().to_uppercase(),
        study.seeds,
        s.duration,
        s.dt,
        armlab::parity::percent(a.tolerance)
    );
    for (seed, ise) in study.seeds.iter().zip(&study.analytic_ise) {
        println!("  analytic RK4 plant, seed {seed}: ISE per joint {} (rad^2 s)", fmt(ise, &|x| format!("{x:.4e}")));
    }
    println!("  analytic RK4 plant: {:.2} us/step", study.analytic_us_per_step);
    println!("  {:>8}  {:>12}  {:<48}  {:<30}  {:>8}", "substeps", "worst |r-1|", "ISE ratio engine/analytic per joint (worst seed)", "open loop vs RK4", "us/step");
    for c in &study.candidates {
        let worst = c.worst(&study.analytic_ise);
        let ratios = match &c.failure {
            Some(f) => format!("stopped early: {f}"),
            None => fmt(&c.ratios(&study.analytic_ise), &|x| format!("{x:.4}")),
        };
        let open = c.open_loop.map_or("(paper family: tests/parity.rs)".to_string(), |o| format!("{:.2e} rad (joint {}, over {:.2} s)", o.max_error, o.joint + 1, o.compared));
        let mark = if worst <= a.tolerance { " " } else { "x" };
        println!("  {:>8}  {:>11.2}%{mark}  {:<48}  {:<30}  {:>8.2}", c.substeps, 100.0 * worst, ratios, open, c.us_per_step);
    }
    println!("  (x: outside the tolerance; us/step are this machine's, noisy: read them as relative costs)");
    match study.chosen() {
        Some(c) => {
            println!(
                "  chosen: {} substep(s), worst {:.2}% (this scenario runs {}); {}",
                c.substeps,
                100.0 * c.worst(&study.analytic_ise),
                study.scenario_substeps(),
                format!("scenario [engine] solver_iterations = {}", c.substeps)
            );
            if let Some(p) = &a.write {
                let text = armlab::parity::scenario_toml(&study, c)?;
                std::fs::write(p, text).with_context(|| format!("{}: writing the scenario", p.display()))?;
                println!("  wrote {}: `armlab run --scenario {}` runs on this engine", p.display(), p.display());
            }
            Ok(true)
        }
        None => {
            if let Some(p) = &a.write {
                println!("  nothing written to {}", p.display());
            }
            bail!(study.why_no_parity())
        }
    }
}

fn bar(len: usize, what: &str) -> indicatif::ProgressBar {
    cli::progress::bar(len, what)
}

fn train_with_bar(command: &'static str, s: &Scenario) -> anyhow::Result<armlab::train::WeightsFile> {
    let n = s.training.episodes;
    let p = Progress::new(command, "training episode", "training", n);
    p.start(&format!("{n} episodes of {} s on {}", s.duration, s.urdf.display()));
    let w = armlab::train::train(s, &s.training, &mut |e, loss| p.step(e + 1, n, &format!("loss {loss:.4}")));
    p.finish();
    Ok(w?)
}

fn cmd_train(a: &TrainArgs) -> anyhow::Result<bool> {
    let mut s = a.scenario.resolve()?;
    // --seed S picks the training seeds: initial weights from S, episodes (1 + S) * 10^6 + e,
    // always disjoint from evaluation seeds (below 10^6).
    if let Some(seed) = a.scenario.seed {
        s.training.init_seed = seed;
        s.training.seed_base = 1_000_000u64.saturating_mul(seed.saturating_add(1));
    }
    if let Some(v) = a.episodes {
        s.training.episodes = v;
    }
    if let Some(v) = a.learning_rate {
        s.training.learning_rate = v;
    }
    s.validate()?;
    armlab::log::check_output_path(&a.out, a.force)?;
    // Interrupted before an episode completed, nothing is written, and the error says so.
    let w = train_with_bar("train", &s).with_context(|| format!("{}: no weights written", a.out.display()))?;
    w.save(&a.out, a.force)?;
    if w.provenance.partial {
        println!("armlab train: INTERRUPTED after {} of {} episodes; the weights file is marked partial", w.provenance.loss_per_episode.len(), s.training.episodes);
    }
    println!("armlab train: {} episodes on {} (seeds {:?}), learning rate {}", s.training.episodes, s.urdf.display(), w.provenance.episode_seeds, s.training.learning_rate);
    for (i, l) in w.provenance.loss_per_episode.iter().enumerate() {
        println!("  episode {:>3}: mean |zeta_hat - zeta|^2 = {l:.4}", i + 1);
    }
    println!("  weights: {}", a.out.display());
    Ok(!w.provenance.partial)
}

fn cmd_compare(a: &CompareArgs) -> anyhow::Result<bool> {
    let s = a.scenario.resolve()?;
    if a.seeds == 0 {
        return Err(armlab::Error::param("seeds", 0, "need at least one evaluation seed").into());
    }
    let opts = armlab::compare::CompareOptions {
        seeds: (1..=a.seeds).collect(),
        out_dir: a.out.clone(),
        logs: !a.no_logs,
        force: a.force,
        figures: !a.no_figures,
    };
    if !a.out.is_dir() {
        std::fs::create_dir_all(&a.out).with_context(|| format!("{}: creating output directory", a.out.display()))?;
    }
    let report_md = a.out.join("report.md");
    let report_json = a.out.join("report.json");
    for p in [&report_md, &report_json] {
        armlab::log::check_output_path(p, a.force)?;
        // Forced, the report is replaced: the old one goes now, so that an interrupted
        // comparison never leaves it beside the new logs, looking current.
        if a.force && p.is_file() {
            std::fs::remove_file(p).with_context(|| format!("{}: removing the old report", p.display()))?;
        }
    }
    let total = ControllerKind::ALL.len() * a.seeds as usize;
    let training = Progress::new("compare", "training episode", "training", s.training.episodes);
    let runs = Progress::new("compare", "run", "runs", total);
    runs.start(&format!("{total} runs ({} controllers x {} seeds) of {} s on {}", ControllerKind::ALL.len(), a.seeds, s.duration, s.urdf.display()));
    let progress = |phase: &str, done: usize, total: usize| match phase {
        "training" => training.step(done, total, ""),
        "runs" => runs.step(done, total, ""),
        _ => runs.note(if done == 0 { "drawing figures" } else { "" }),
    };
    // Interrupted before any run completed, no report is written, and the error says so.
    let r = armlab::compare::compare(&s, &opts, &progress);
    training.finish();
    runs.finish();
    let r = r.with_context(|| format!("{}: no report written", a.out.display()))?;
    let command: Vec<String> = std::env::args().collect();
    let command = if command.len() <= 1 { "cargo run --release".to_string() } else { format!("armlab {}", command[1..].join(" ")) };
    let md = armlab::compare::markdown(&r, &command);
    std::fs::write(&report_md, &md).with_context(|| format!("{}: writing report", report_md.display()))?;
    std::fs::write(&report_json, serde_json::to_string_pretty(&r)? + "\n").with_context(|| format!("{}: writing report", report_json.display()))?;
    println!("{md}");
    println!("report: {} and {}; logs: {}", report_md.display(), report_json.display(), if opts.logs { a.out.join("<controller>-seed<k>.mcap").display().to_string() } else { "none".into() });
    Ok(!r.partial)
}

fn cmd_sweep(a: &SweepArgs) -> anyhow::Result<bool> {
    use armlab::sweep::{Action, Shard};
    let base = a.scenario.resolve_base()?;
    if let Some(w) = &base.weights {
        // A sweep trains each plant's network itself (cached by hash, once across shards);
        // ignoring a given file silently would mislead.
        bail!("--weights {}: a sweep does not take a weights file: it trains each plant's network once and caches it in <out>/cache/ (use `armlab compare --weights` for a fixed network)", w.display());
    }
    let shard = match (&a.shard, &a.shard_index, &a.shard_count) {
        (Some(t), _, _) => Shard::parse(t)?,
        (None, Some(i), Some(n)) => Shard::from_index(i, n, ("--shard-index", "--shard-count"))?,
        _ => Shard::ALL,
    };
    let spec = armlab::sweep::SweepSpec {
        urdfs: if a.scenario.urdf.is_empty() { vec![base.urdf.clone()] } else { a.scenario.urdf.clone() },
        controllers: if a.controllers.is_empty() { ControllerKind::PAPER.to_vec() } else { a.controllers.clone() },
        seeds: (1..=a.seeds).collect(),
        shard,
        jobs: a.jobs,
        out_dir: a.out.clone(),
        logs: a.logs,
        force: a.force,
        base,
    };
    let b = Progress::new("sweep", "run", "sweep", 0);
    b.start(&format!("shard {}/{} of {} plant(s) x {} controller(s) x {} seed(s) of {} s, into {}", shard.k, shard.n, spec.urdfs.len(), spec.controllers.len(), a.seeds, spec.base.duration, a.out.display()));
    let start = std::time::Instant::now();
    // Interrupted before any run completed, no results file is written, and the error says so.
    let r = armlab::sweep::run_shard(&spec, &|done, total| b.step(done, total, ""));
    b.finish();
    let r = r.with_context(|| format!("{}: no results written", a.out.display()))?;
    let failed = r.rows.iter().filter(|r| r.status != "ok").count();
    let s = &r.study;
    if r.action == Action::Skipped {
        println!("armlab sweep: shard {}/{} of study {} is already complete in {}: nothing to run (--force reruns it)", shard.k, shard.n, s.id(), r.csv.display());
    } else {
        println!("armlab sweep: study {}, {} plants x {} controllers x {} seeds, shard {}/{}: {} runs ({failed} failed) in {:.2} s with {} workers; networks: {} trained, {} from the cache{}",
            s.id(), s.plants.len(), s.controllers.len(), s.seeds.len(), shard.k, shard.n, r.rows.len(), start.elapsed().as_secs_f64(),
            if a.jobs == 0 { rayon::current_num_threads() } else { a.jobs }, r.trained, r.cached,
            if r.action == Action::Replaced { "; replaced the earlier file of this shard" } else { "" });
    }
    println!("  rows: {}", r.csv.display());
    match &r.summary_md {
        Some(md) => println!("{md}"),
        None => println!("  (a shard: combine all shards with `armlab merge` for the summary)"),
    }
    Ok(failed == 0)
}

fn cmd_merge(a: &MergeArgs) -> anyhow::Result<bool> {
    use armlab::sweep::{FileHeader, Summary};
    let m = armlab::sweep::merge(&a.inputs, a.allow_partial)?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("{}: creating output directory", a.out.display()))?;
    let csv = a.out.join("runs.csv");
    // An earlier merge of this study is replaced; another study's files are refused unless --force.
    let ours = a.force || armlab::sweep::own_file(&csv, &m.study, None)?.is_some();
    let summary_force = ours || Summary::study_of(&a.out.join("summary.json")).as_ref() == Some(&m.study);
    for name in ["summary.json", "summary.md"] {
        armlab::log::check_output_path(&a.out.join(name), summary_force)?;
    }
    let header = FileHeader { study: m.study.clone(), shard: None, missing_shards: m.missing_shards.clone() };
    armlab::sweep::write_csv(&csv, &header, &m.rows, ours)?;
    println!("armlab merge: study {}: {} of {} runs from {} file(s) of {} shard(s) -> {}", m.study.id(), m.rows.len(), m.study.len(), m.files.len(), m.shard_count, csv.display());
    if !m.complete() {
        let list: Vec<String> = m.missing_shards.iter().map(|s| format!("{}/{}", s.k, s.n)).collect();
        eprintln!("armlab merge: PARTIAL (--allow-partial): {} of {} runs; missing shards: {}", m.rows.len(), m.study.len(), if list.is_empty() { "none".into() } else { list.join(", ") });
    }
    let md = Summary::new(&m.study, &m.rows, &m.missing_shards).write(&a.out, armlab::sweep::SUMMARY_TITLE, summary_force)?;
    println!("{md}");
    // The exit status says what the merge is, not how the runs went: 0 = the whole study
    // (runs that diverged or failed are results, counted in the rows and the summary), 3 = a
    // labelled partial merge (--allow-partial with shards to rerun), 2 = refused (missing,
    // foreign or conflicting shards: the error names them).
    let failed = m.rows.iter().filter(|r| r.status != "ok").count();
    if failed > 0 {
        eprintln!("armlab merge: {failed} of the {} runs present did not complete (their status is in runs.csv)", m.rows.len());
    }
    if !m.complete() || !m.missing_shards.is_empty() {
        std::process::exit(3);
    }
    Ok(true)
}

fn same_numbers(a: &armlab::run::RunReport, b: &armlab::run::RunReport) -> bool {
    a.status == b.status && a.steps == b.steps && a.metrics == b.metrics
}

fn cmd_rerun(a: &RerunArgs) -> anyhow::Result<bool> {
    let text = std::fs::read_to_string(&a.report).with_context(|| format!("{}: reading report", a.report.display()))?;
    let v: serde_json::Value = serde_json::from_str(&text).with_context(|| format!("{}: not JSON", a.report.display()))?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("{}: creating output directory", a.out.display()))?;
    if v.get("claims").is_some() {
        let old: armlab::compare::CompareReport = serde_json::from_value(v).with_context(|| format!("{}: not a compare report", a.report.display()))?;
        if old.armlab_version != env!("CARGO_PKG_VERSION") {
            eprintln!("armlab: warning: the report was made by armlab {}, this is {}", old.armlab_version, env!("CARGO_PKG_VERSION"));
        }
        // The report carries its weights file whole: rerun with exactly those weights.
        let weights = a.out.join("weights.json");
        old.weights.file.save(&weights, true)?;
        let s = armlab::scenario::Scenario { weights: Some(weights), ..old.scenario.clone() };
        let opts = armlab::compare::CompareOptions { seeds: old.seeds.clone(), out_dir: a.out.clone(), logs: false, force: true, figures: false };
        let b = Progress::new("rerun", "run", "rerun", ControllerKind::ALL.len() * old.seeds.len());
        let new = armlab::compare::compare(&s, &opts, &|phase, done, total| if phase == "runs" { b.step(done, total, "") });
        b.finish();
        let new = new?;
        let same = old.runs.iter().zip(&new.runs).filter(|(x, y)| same_numbers(x, y)).count();
        println!("armlab rerun: {} runs of {} (URDF sha256 {}, weights sha256 {}, seeds {:?}): {same} of {} identical to the report",
            old.runs.len(), old.scenario.urdf.display(), &old.urdf_sha256[..12], &old.weights.sha256[..12], old.seeds, old.runs.len());
        Ok(same == old.runs.len() && old.runs.len() == new.runs.len())
    } else {
        let old: armlab::run::RunReport = serde_json::from_value(v).with_context(|| format!("{}: not a run report", a.report.display()))?;
        let new = RunOutputView { report: run::run(&old.scenario, &LogOptions { record_tape: false, ..Default::default() })? };
        if let (Some(want), Some(got)) = (&old.weights_sha256, &new.report.weights_sha256)
            && want != got
        {
            bail!("{}: the weights file {} has changed since the report (sha256 {} now, {} then)", a.report.display(),
                old.scenario.weights.as_ref().map(|p| p.display().to_string()).unwrap_or_default(), &got[..12], &want[..12]);
        }
        let same = same_numbers(&old, &new.report);
        println!("armlab rerun: {} seed {} on {}: {}", old.controller, old.seed, old.urdf, if same { "identical to the report" } else { "DIFFERS from the report" });
        Ok(same)
    }
}

fn cmd_plot(a: &PlotArgs) -> anyhow::Result<bool> {
    let b = bar(a.logs.len() + 1, "plot");
    let mut traces = Vec::new();
    for p in &a.logs {
        b.set_message(p.display().to_string());
        traces.push(armlab::plot::Trace::from_mcap(p)?);
        b.inc(1);
    }
    b.set_message("drawing");
    let files = armlab::plot::write_figures(&traces, &a.out)?;
    b.finish_and_clear();
    println!("armlab plot: {} run(s) ({}) -> {} files", traces.len(), traces.iter().map(|t| t.controller.as_str()).collect::<Vec<_>>().join(", "), files.len());
    for f in files {
        println!("  {}", f.display());
    }
    Ok(true)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    armlab::interrupt::install_handler();
    let result = match &cli.command {
        Some(Command::Run(a)) => cmd_run(a),
        Some(Command::Bench(a)) => cmd_bench(a),
        Some(Command::Parity(a)) => cmd_parity(a),
        Some(Command::Layout(a)) => cmd_layout(a),
        Some(Command::Train(a)) => cmd_train(a),
        Some(Command::Compare(a)) => cmd_compare(a),
        Some(Command::Plot(a)) => cmd_plot(a),
        Some(Command::Sweep(a)) => cmd_sweep(a),
        Some(Command::Merge(a)) => cmd_merge(a),
        Some(Command::Rerun(a)) => cmd_rerun(a),
        Some(Command::Inspect(a)) => armlab::inspect::run(a).map(|out| print!("{out}")).map(|()| true).map_err(Into::into),
        // The main job: the paper's comparison with embedded defaults, into runs/.
        None => cmd_compare(&CompareArgs { seeds: 3, out: PathBuf::from("runs"), force: true, ..Default::default() }),
    };
    let interrupted = armlab::interrupt::requested();
    if let (Some(f), Ok(_)) = (out::failure(), &result) {
        // The work is done and its files written, but what it printed was lost.
        let _ = std::io::Write::write_fmt(&mut std::io::stderr(), format_args!("armlab: error: {f}\n"));
        return ExitCode::from(2);
    }
    match result {
        Ok(true) if !interrupted => ExitCode::SUCCESS,
        Ok(_) if interrupted => {
            eprintln!("armlab: interrupted; the logs were finalized and the results written are marked partial");
            ExitCode::from(130)
        }
        Ok(_) => {
            eprintln!("armlab: a run did not complete (see its status above); its log and results were kept");
            ExitCode::FAILURE
        }
        Err(e) => {
            eprintln!("armlab: error: {e:#}");
            ExitCode::from(if interrupted { 130 } else { 2 })
        }
    }
}
