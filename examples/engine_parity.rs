//! Closed-loop parity of the engine with the analytic plant, by engine configuration (issue 12):
//! SMC with the URDF nominal model on each arm, the same seed and disturbance, on the analytic
//! RK4 plant and on rapier at 1, 2, 3, 4 and 6 substeps (limits handed over near them); it prints
//! each joint's ISE ratio engine/analytic and the wall time per step of the closed loop.
//!
//! `cargo run --release --example engine_parity -- [URDF ...]` (default: the shipped arms).

use armlab::plant::engine::{EngineConfig, LimitMode};
use armlab::plant::PlantKind;
use armlab::run::{LogOptions, Setup};
use armlab::scenario::{ControllerKind, Scenario};
use std::path::PathBuf;

fn run<const N: usize>(s: &Scenario) -> armlab::Result<(Vec<f64>, f64)> {
    let setup = Setup::<N>::from_scenario(s)?;
    let mut c = setup.controller(None, &setup.untrained_network())?;
    let out = setup.run(c.as_mut(), &LogOptions { record_tape: false, ..Default::default() })?;
    if let Some(f) = out.report.failure {
        return Err(armlab::Error::param("run", s.urdf.display(), f));
    }
    Ok((out.report.metrics.ise, out.report.wall_s / s.steps() as f64 * 1e6))
}

fn main() -> armlab::Result<()> {
    let args: Vec<PathBuf> = std::env::args().skip(1).map(PathBuf::from).collect();
    let arms = if args.is_empty() {
        ["three_link", "three_link_payload", "ur5", "ur5_payload", "panda", "panda_payload"].iter().map(|a| PathBuf::from(format!("urdf/arms/{a}.urdf"))).collect()
    } else {
        args
    };
    for urdf in arms {
        let base = Scenario { urdf: urdf.clone(), controller: ControllerKind::Smc, ..Scenario::default() };
        let n = armlab::run::load_arm(&base)?.dof();
        let analytic = Scenario { plant: PlantKind::Analytic, ..base.clone() };
        let (ise_a, us_a) = armlab::with_dof!(n, N => run::<N>(&analytic))?;
        println!("{} ({n} joints): analytic ISE {:?}, {:.2} us/step", urdf.display(), ise_a.iter().map(|v| format!("{v:.4e}")).collect::<Vec<_>>(), us_a);
        for it in [1usize, 2, 3, 4, 6] {
            let engine = EngineConfig { solver_iterations: it, limits: LimitMode::Near { margin: 0.01 }, ..EngineConfig::default() };
            let s = Scenario { engine: Some(engine), ..base.clone() };
            let (ise, us) = armlab::with_dof!(n, N => run::<N>(&s))?;
            let worst = ise.iter().zip(&ise_a).map(|(e, a)| (e / a - 1.0).abs()).fold(0.0, f64::max);
            println!(
                "  {it} substep(s): ratio engine/analytic {:?}, worst |ratio - 1| = {:.2}%, {:.2} us/step",
                ise.iter().zip(&ise_a).map(|(e, a)| format!("{:.4}", e / a)).collect::<Vec<_>>(),
                100.0 * worst,
                us
            );
        }
    }
    Ok(())
}
