//! Headline cost figures for a user's machine (`armlab bench`): the median cost per step of the
//! plant alone, and of the closed loop without and with the MCAP log, over repeated 20 s paper
//! runs. Medians over repeats, because shared machines are noisy; ratios from the same run.

use crate::controller::Smc;
use crate::error::Result;
use crate::plant::{JointState, PlantKind};
use crate::run::{run_arm, LogOptions};
use crate::scenario::Scenario;
use crate::urdf::ArmDescription;
use nalgebra::Vector2;
use std::path::Path;
use std::time::Instant;

/// One measured figure: median and spread (min, max) of the per-step cost over repeats.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Figure {
    pub name: String,
    pub median_us: f64,
    pub min_us: f64,
    pub max_us: f64,
    pub repeats: usize,
}

fn figure(name: &str, mut samples_us: Vec<f64>) -> Figure {
    samples_us.sort_by(f64::total_cmp);
    Figure {
        name: name.to_string(),
        median_us: samples_us[samples_us.len() / 2],
        min_us: samples_us[0],
        max_us: samples_us[samples_us.len() - 1],
        repeats: samples_us.len(),
    }
}

/// Measures the headline figures on scenario `s` (its URDF), `repeats` times each. Logs go to
/// `scratch` (a directory), one file overwritten per repeat.
pub fn headline(s: &Scenario, repeats: usize, scratch: &Path) -> Result<Vec<Figure>> {
    let arm = ArmDescription::from_file(&s.urdf)?;
    let steps = s.steps();
    let mut plant_us = Vec::new();
    let mut loop_us = Vec::new();
    let mut logged_us = Vec::new();
    let log_path = scratch.join("armlab-bench.mcap");
    for _ in 0..repeats.max(1) {
        let mut plant = PlantKind::Rapier.build(&arm, s.dt, s.solver_iterations)?;
        plant.set_state(&JointState::default());
        let start = Instant::now();
        for k in 0..steps {
            let t = k as f64 * s.dt;
            plant.step(&Vector2::new(20.0 * (t).cos(), 3.0 * (2.0 * t).sin()));
        }
        plant_us.push(start.elapsed().as_secs_f64() * 1e6 / steps as f64);

        let mut c = Smc::new(s.nominal, s.gains);
        let start = Instant::now();
        run_arm(s, &arm, &mut c, &LogOptions::default())?;
        loop_us.push(start.elapsed().as_secs_f64() * 1e6 / steps as f64);

        let mut c = Smc::new(s.nominal, s.gains);
        let start = Instant::now();
        run_arm(s, &arm, &mut c, &LogOptions { mcap: Some(log_path.clone()), force: true, ..Default::default() })?;
        logged_us.push(start.elapsed().as_secs_f64() * 1e6 / steps as f64);
    }
    std::fs::remove_file(&log_path).ok();
    Ok(vec![
        figure("plant step (rapier, alone)", plant_us),
        figure("closed loop step, smc, no log", loop_us),
        figure("closed loop step, smc, MCAP log", logged_us),
    ])
}
