//! The offline stage (CONTROL.md section 6): episodes of the paper's task on the true plant,
//! under NNSMC whose network takes one SGD step per control step on the measured gap
//! `zeta_k = (q'_{k+1} - q'_k)/dt - f_n(x_k) - g_n(x_k) u_k` (backpropagation, section 3.2),
//! then a versioned weights file that records what produced it.
//!
//! Each episode is `training.episode_s` long (the run's `duration` when absent).
//!
//! Training episodes draw their disturbance from seeds `seed_base + episode`, disjoint from
//! evaluation seeds (which must stay below `seed_base`), so no evaluation run has been seen in
//! training.

use crate::error::{Error, Result};
use crate::run::{self, LogOptions, Setup};
use crate::scenario::Scenario;

pub use crate::scenario::TrainingConfig;
pub use crate::weights::{untrained_network, Provenance, WeightsFile, WEIGHTS_FORMAT, WEIGHTS_VERSION};

/// Runs the offline stage of scenario `s` (its `training`) on its arm and plant.
/// `progress(episode, loss)` is called after each episode.
pub fn train(s: &Scenario, progress: &mut dyn FnMut(usize, f64)) -> Result<WeightsFile> {
    let arm = run::load_arm(s)?;
    train_setup(&Setup::new(s, arm)?, progress)
}

/// The offline stage on a resolved setup: its training plan (`resolved.training`: episodes,
/// seeds, learning rate, the network's initial weights).
pub fn train_setup(setup: &Setup, progress: &mut dyn FnMut(usize, f64)) -> Result<WeightsFile> {
    let cfg = &setup.resolved.training;
    cfg.validate()?;
    let s = &setup.resolved;
    let length = cfg.episode_length(s.duration);
    let mut episode_setup = setup.clone();
    if length != s.duration {
        // Another length than the run's: the reference's limits are checked over it.
        let names = setup.arm.joint_names();
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        setup.trajectory.check_limits(&setup.limits, &names, length, s.dt)?;
        episode_setup.resolved.duration = length;
    }
    // The one definition of the initial weights, which `annsmc-untrained` also uses.
    let net = untrained_network(setup.dof(), cfg)?;
    let mut ctl = crate::controller::NnSmc::learning(setup.nominal.clone(), setup.gains.clone(), net, cfg.learning_rate, s.dt);
    let mut seeds = Vec::with_capacity(cfg.episodes);
    let mut losses = Vec::with_capacity(cfg.episodes);
    for episode in 0..cfg.episodes {
        let seed = cfg.seed_base + episode as u64;
        // A training episode on its own seed, with the learning controller the executor did
        // not build (so recorded as custom; the report is not kept).
        let out = crate::execute::execute(&episode_setup.with_seed(seed), crate::execute::Driver::Custom(&mut ctl), &LogOptions::default())?;
        if out.report.status == "interrupted" {
            if episode == 0 {
                let t = out.report.steps as f64 * s.dt;
                let what = format!("the first of {} training episodes completed (it stopped at t = {t:.3} s of {length} s)", cfg.episodes);
                return Err(Error::InterruptedEarly { what });
            }
            // Keep the episodes that completed; the file says it is partial.
            break;
        }
        if let Some(f) = &out.report.failure {
            return Err(Error::Diverged {
                t: out.tape.last().map_or(0.0, |r| r.t),
                step: out.report.steps,
                what: format!("training episode {episode} (seed {seed}): {f}"),
            });
        }
        if !ctl.network().is_finite() {
            return Err(Error::param("training.learning_rate", cfg.learning_rate, "training produced non-finite weights; lower it"));
        }
        let loss = ctl.take_loss();
        ctl.commit();
        seeds.push(seed);
        losses.push(loss);
        progress(episode, loss);
    }
    let partial = losses.len() < cfg.episodes;
    let provenance = Provenance {
        partial,
        urdf: setup.arm.source.clone(),
        urdf_sha256: setup.arm.hash(),
        plant: s.plant.as_str().into(),
        armlab_version: env!("CARGO_PKG_VERSION").into(),
        // The width recorded as used: a default left out and the same width given are one
        // training.
        training: TrainingConfig { hidden: Some(cfg.hidden_for(setup.dof())), ..*cfg },
        episode_seeds: seeds,
        loss_per_episode: losses,
        dt: s.dt,
        duration: length,
        disturbance: setup.disturbance_spec(),
    };
    Ok(WeightsFile::new(ctl.network(), provenance))
}
