//! The command line's arguments (clap) and their mapping onto a [`Scenario`]: every flag
//! replaces the scenario file's (or the default's) value. No experiment logic here.

use anyhow::bail;
use armlab::plant::PlantKind;
use armlab::scenario::{ControllerKind, Scenario};
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser)]
#[command(name = "armlab", version, about = "A testbed for robot-arm control research: SMC and neural SMC of any serial arm (any joint count; the paper's two-link arm by default) on a rapier3d plant loaded from URDF")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand)]
pub enum Command {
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
pub struct LayoutArgs {
    /// URDF of the arm.
    #[arg(long)]
    pub urdf: PathBuf,
    /// The chain's tip link.
    #[arg(long)]
    pub tip: Option<String>,
    /// The link the chain starts at (default: the URDF's root).
    #[arg(long, value_name = "LINK")]
    pub root: Option<String>,
    /// Layout file to write.
    #[arg(long, default_value = "armlab-layout.json")]
    pub out: PathBuf,
    /// Overwrite an existing file.
    #[arg(long)]
    pub force: bool,
}


#[derive(Args, Debug)]
pub struct RerunArgs {
    /// report.json of `armlab compare`, or the metrics JSON of `armlab run`.
    pub report: PathBuf,
    /// Output directory for the rerun's files.
    #[arg(long, default_value = "runs/rerun")]
    pub out: PathBuf,
}

#[derive(Args, Debug)]
pub struct SweepArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// A study file of arms (TOML: `[[arm]]` tables, each a `urdf` with its own `name`, `tip`,
    /// `locks`, `reference` and `nominal`), instead of `--urdf A B`.
    #[arg(long, value_name = "FILE")]
    pub arms: Option<PathBuf>,
    /// Controllers (default: the paper's four).
    #[arg(long = "controllers", num_args = 1.., value_enum, value_name = "CONTROLLER")]
    pub controllers: Vec<ControllerKind>,
    /// Number of evaluation seeds (1..=N).
    #[arg(long, default_value_t = 10)]
    pub seeds: u64,
    /// Output directory (runs CSV, summary, weights cache).
    #[arg(long, default_value = "runs/sweep")]
    pub out: PathBuf,
    /// Worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub jobs: usize,
    /// Run only shard K of N of the work (1-based: K in 1..=N).
    #[arg(long, value_name = "K/N", conflicts_with_all = ["shard_index", "shard_count"])]
    pub shard: Option<String>,
    /// Run only shard I of --shard-count N, 0-based (I in 0..=N-1): a Slurm task ID of
    /// --array=0-(N-1), or a Kubernetes JOB_COMPLETION_INDEX.
    #[arg(long, value_name = "I", requires = "shard_count")]
    pub shard_index: Option<String>,
    /// The number of shards N, with --shard-index.
    #[arg(long, value_name = "N", requires = "shard_index")]
    pub shard_count: Option<String>,
    /// Write one MCAP per run.
    #[arg(long)]
    pub logs: bool,
    /// Overwrite existing outputs.
    #[arg(long)]
    pub force: bool,
}

#[derive(Args, Debug)]
pub struct MergeArgs {
    /// Shard CSVs or directories holding runs*.csv.
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Output directory for the merged runs.csv and summary.
    #[arg(long, default_value = "runs/merged")]
    pub out: PathBuf,
    /// Merge the shards that are there when some are missing; the summary lists the missing.
    #[arg(long)]
    pub allow_partial: bool,
    /// Overwrite existing outputs (an earlier merge of the same study is replaced without it).
    #[arg(long)]
    pub force: bool,
}

#[derive(Args, Debug)]
pub struct PlotArgs {
    /// Run logs written by armlab (several are overlaid, one colour per controller).
    #[arg(required = true)]
    pub logs: Vec<PathBuf>,
    /// Output directory for the PNG and SVG figures.
    #[arg(long, default_value = "plots")]
    pub out: PathBuf,
}

#[derive(Args, Debug)]
pub struct TrainArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Training episodes.
    #[arg(long)]
    pub episodes: Option<usize>,
    /// SGD learning rate.
    #[arg(long)]
    pub learning_rate: Option<f64>,
    /// Weights file to write.
    #[arg(long, default_value = "weights.json")]
    pub out: PathBuf,
    /// Overwrite an existing file.
    #[arg(long)]
    pub force: bool,
}

#[derive(Args, Debug, Default)]
pub struct CompareArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Number of evaluation seeds (1..=N).
    #[arg(long, default_value_t = 3)]
    pub seeds: u64,
    /// Number of training seeds K (1..): K networks are trained, each neural controller runs
    /// with each on every evaluation seed, and the claims' intervals cover both sources
    /// (the default, 1, covers disturbance seeds only and says so).
    #[arg(long, default_value_t = 1)]
    pub train_seeds: usize,
    /// Output directory for report.md, report.json, weights.json and the logs.
    #[arg(long, default_value = "runs")]
    pub out: PathBuf,
    /// A study file of arms (TOML `[[arm]]` tables, as for `sweep --arms`): one comparison per
    /// arm, each in `<out>/<name>/` (the arm's `name`, else its URDF's file stem).
    #[arg(long, value_name = "FILE")]
    pub arms: Option<PathBuf>,
    /// Write no MCAP logs.
    #[arg(long)]
    pub no_logs: bool,
    /// Draw no figures.
    #[arg(long)]
    pub no_figures: bool,
    /// Overwrite existing outputs.
    #[arg(long)]
    pub force: bool,
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Repeats per figure (the median is reported).
    #[arg(long, default_value_t = 11)]
    pub repeats: usize,
}

#[derive(Args, Debug)]
pub struct ParityArgs {
    /// The arm, seed, duration, nominal model, ... (`--controller` defaults to smc here, the
    /// criterion of issue 12; `--plant` is refused: both plants run).
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Seeds: parity must hold at each of SEED, SEED+1, ..., SEED+N-1 (`--seed`, default 1;
    /// N from 1 to 1000).
    #[arg(long, default_value_t = 3)]
    pub seeds: u64,
    /// Substep counts to try (comma-separated).
    #[arg(long, value_delimiter = ',', default_values_t = armlab::parity::DEFAULT_SUBSTEPS)]
    pub substeps: Vec<usize>,
    /// Largest |ISE on the engine / ISE on the analytic plant - 1| on any joint (0.02 = 2%).
    #[arg(long, default_value_t = armlab::parity::DEFAULT_TOLERANCE, allow_negative_numbers = true)]
    pub tolerance: f64,
    /// Write the scenario with the chosen engine here (TOML; `armlab run --scenario FILE`).
    #[arg(long, value_name = "FILE")]
    pub write: Option<PathBuf>,
    /// Overwrite an existing file.
    #[arg(long)]
    pub force: bool,
}

/// Scenario overrides: every flag replaces the scenario file's (or the default's) value.
#[derive(Args, Debug, Default)]
pub struct ScenarioArgs {
    /// TOML scenario file (fields as in `Scenario`; absent fields keep the paper's defaults).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// URDF of the true arm (`sweep` takes several: `--urdf A B C`; `--urdfs` is an alias).
    #[arg(long, visible_alias = "urdfs", num_args = 1.., value_name = "URDF")]
    pub urdf: Vec<PathBuf>,
    /// The named defaults for what the scenario leaves out: `paper` (the paper's setup: its
    /// closed-form model, reference, q0 = 0, 1 N m disturbance, 6-iteration engine; its two-link
    /// family only), `urdf` (any arm's own defaults), or `auto` (default: paper on the paper's
    /// family, urdf otherwise; the choice is printed).
    #[arg(long, value_enum)]
    pub preset: Option<armlab::preset::Preset>,
    /// Controller.
    #[arg(long, value_enum)]
    pub controller: Option<ControllerKind>,
    /// Plant: the rapier engine, or the analytic RK4 twin of the same URDF.
    #[arg(long, value_enum)]
    pub plant: Option<PlantKind>,
    /// Run length (s).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Control and plant step (s).
    #[arg(long)]
    pub dt: Option<f64>,
    /// Seed of the disturbance and noise streams.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Disturbance amplitude a (N m): tau_d uniform in [-a, a] per joint per step (the paper's
    /// "random noise of unity").
    #[arg(long)]
    pub noise: Option<f64>,
    /// Gaussian measurement noise on q (rad, standard deviation).
    #[arg(long)]
    pub meas_noise_q: Option<f64>,
    /// Gaussian measurement noise on q' (rad/s, standard deviation).
    #[arg(long)]
    pub meas_noise_qd: Option<f64>,
    /// What the controller believes the arm is: `paper` (the paper's closed form, its
    /// two-link family only), `urdf` (the true URDF's rigid bodies, without friction), or a
    /// URDF path (e.g. the arm without its payload). Default: paper on the paper's family, urdf
    /// otherwise.
    #[arg(long, value_name = "paper|urdf|PATH")]
    pub nominal: Option<String>,
    /// A folder holding ROS packages, for `package://NAME/...` mesh URIs (repeatable; searched
    /// before ROS_PACKAGE_PATH and the folders above the URDF).
    #[arg(long = "package-path", value_name = "DIR")]
    pub package_paths: Vec<PathBuf>,
    /// The chain's tip link (default: the leaf reached through the most actuated joints; a
    /// gripper's short branches are welded, not arm joints).
    #[arg(long, value_name = "LINK")]
    pub tip: Option<String>,
    /// The link the chain starts at (default: the URDF's root): the movable joints above it
    /// (a torso, a mobile base) are welded at 0 or their --lock value.
    #[arg(long, value_name = "LINK")]
    pub root: Option<String>,
    /// Weld a movable joint off the chain at a value (rad or m): NAME=VALUE; repeatable.
    #[arg(long = "lock", value_name = "NAME=VALUE")]
    pub locks: Vec<String>,
    /// Reference centres c_i of q_d,i = c_i + a_i sin(w_i t + phi_i): one value (every joint) or
    /// one per joint, comma-separated (rad or m).
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    pub ref_center: Option<Vec<f64>>,
    /// Reference amplitudes a_i (rad or m).
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    pub ref_amplitude: Option<Vec<f64>>,
    /// Reference angular frequencies w_i (rad/s).
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    pub ref_omega: Option<Vec<f64>>,
    /// Reference phases phi_i (rad).
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    pub ref_phase: Option<Vec<f64>>,
    /// Hidden units of the network (default 2n + 1 for n joints: 5 on the paper's arm).
    #[arg(long)]
    pub hidden: Option<usize>,
    /// Sliding-surface slopes beta (1/s): one value or one per joint.
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    pub beta: Option<Vec<f64>>,
    /// Boundary layer delta (rad/s).
    #[arg(long)]
    pub delta: Option<f64>,
    /// Switching gains k: one value or one per joint.
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    pub k: Option<Vec<f64>>,
    /// Weights file for the neural controllers (trained first when absent).
    #[arg(long)]
    pub weights: Option<PathBuf>,
    /// Steps between logged samples in the MCAP (1 = every step; the measures always use all).
    #[arg(long)]
    pub log_every: Option<usize>,
    /// Initial joint positions (rad or m): one value or one per joint (default: 0 on the
    /// paper's arm, the reference's centres otherwise).
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    pub q0: Option<Vec<f64>>,
    /// ANNSMC hidden-layer adaptation rate eta2 (paper: 1.5).
    #[arg(long)]
    pub eta2: Option<f64>,
    /// CTC bandwidth w per joint (rad/s): Kp = w^2, Kd = 2w.
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    pub ctc_omega: Option<Vec<f64>>,
    /// PID proportional gains per joint (N m/rad; default: pole placement).
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    pub pid_kp: Option<Vec<f64>>,
    /// PID integral gains per joint (N m/(rad s)).
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    pub pid_ki: Option<Vec<f64>>,
    /// PID derivative gains per joint (N m s/rad).
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    pub pid_kd: Option<Vec<f64>>,
    /// Super-twisting perturbation-rate bound L per joint (rad/s^3): k1 = 1.5 sqrt(L), k2 = 1.1 L.
    #[arg(long, value_delimiter = ',', num_args = 1.., allow_negative_numbers = true)]
    pub stsmc_l: Option<Vec<f64>>,
}

#[derive(Args, Debug, Default)]
pub struct RunArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// MCAP log to write (default: runs/<controller>-seed<k>.mcap; an existing file, e.g. the
    /// comparison's log of that controller and seed, is kept unless --force).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Metrics JSON to write.
    #[arg(long)]
    pub metrics: Option<PathBuf>,
    /// Write no MCAP log.
    #[arg(long)]
    pub no_log: bool,
    /// Overwrite existing output files.
    #[arg(long)]
    pub force: bool,
    /// Serve the run live to the Foxglove app over WebSocket on 127.0.0.1.
    #[arg(long)]
    pub live: bool,
    /// Port of the live server.
    #[arg(long, default_value_t = 8765)]
    pub port: u16,
    /// Pace of the live run relative to real time (0 = as fast as possible).
    #[arg(long, default_value_t = 1.0)]
    pub rate: f64,
    /// With --live: the streaming topics' display rate, at most this many messages per second
    /// of wall time, on the grid of the logged samples; the run and its measures still use every
    /// step. Above 30 a Foxglove-compatible viewer may warn of high-frequency topics as it joins.
    #[arg(long, default_value_t = armlab::log::LIVE_DEFAULT_HZ)]
    pub live_hz: f64,
    /// With --live: exit when the run ends instead of serving until Ctrl-C.
    #[arg(long)]
    pub live_exit: bool,
}

/// A per-joint flag's values: one (every joint) or one per joint; the count is checked against
/// the arm when the run resolves its scenario.
pub fn per_joint(name: &str, v: &[f64]) -> anyhow::Result<armlab::joints::PerJoint> {
    if v.is_empty() {
        bail!("--{name} needs a value");
    }
    Ok(if v.len() == 1 { armlab::joints::PerJoint::all(v[0]) } else { armlab::joints::PerJoint::each(v.to_vec()) })
}

/// `NAME=VALUE` of `--lock`.
pub fn lock(spec: &str) -> anyhow::Result<(String, f64)> {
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
    pub fn resolve(&self) -> anyhow::Result<Scenario> {
        if self.urdf.len() > 1 {
            bail!("--urdf: {} files given; this command runs one arm (`armlab sweep --urdf A B ...` runs several)", self.urdf.len());
        }
        self.resolve_base()
    }

    /// The scenario with the first `--urdf` (if any); a sweep reads the whole list itself.
    pub fn resolve_base(&self) -> anyhow::Result<Scenario> {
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
        if let Some(v) = &self.root {
            s.root = Some(v.clone());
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
