//! rapier's multibody step on a bare serial chain, loaded as armlab loads its plants
//! (`armlab::plant::engine::load`: rapier3d-urdf, fixed root, no colliders), for profiling the
//! engine's cost by DoF count (issue 12).
//!
//! `cargo run --release --example engine_profile -- DOF ITERATIONS LIMITS STEPS`
//! e.g. `... -- 7 6 on 20000`. It prints the median cost per step of 5 repeats. The chain has
//! uniform 1 kg, 0.3 m links along +x, joint axes alternating z and y, and (with LIMITS `on`)
//! position limits of +-2.5 rad; it swings under gravity from a bent start, so no limit is hit.
//! Run it under `valgrind --tool=callgrind` to see where the step spends its instructions.
//!
//! `cargo run --release --example engine_profile -- study [STEPS REPEATS DURATION]` instead
//! runs `armlab::plant::engine_study` on the shipped arms (two_link, three_link, ur5, panda):
//! per engine configuration, the plant step's median µs over REPEATS runs of STEPS steps and
//! the open-loop error against the RK4 twin over DURATION s, as a Markdown table
//! (issue 12; BENCHMARKS.md).
//!
//! `... -- arm FILE ITERATIONS LIMITS STEPS` (LIMITS: always, near, off, or lean = near with no
//! unbiased pass and no CCD) steps one shipped arm through `ChainRapierPlant` under the study's
//! torque profile, 5 x STEPS steps, for callgrind
//! (`--toggle-collect='*ChainRapierPlant::step'` counts the plant step alone).

use armlab::chain::Chain;
use armlab::plant::engine::{EngineConfig, LimitMode};
use armlab::plant::engine_study;
use rapier3d::prelude::*;
use std::time::Instant;

fn chain_urdf(dof: usize, limits: bool) -> String {
    let mut s = String::from("<robot name=\"chain\">\n<link name=\"base\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n");
    for i in 1..=dof {
        s += &format!(
            "<link name=\"l{i}\"><inertial><origin xyz=\"0.15 0 0\"/><mass value=\"1\"/><inertia ixx=\"0.001\" iyy=\"0.0075\" izz=\"0.0075\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n"
        );
        let parent = if i == 1 { "base".to_string() } else { format!("l{}", i - 1) };
        let x = if i == 1 { 0.0 } else { 0.3 };
        let axis = if i % 2 == 1 { "0 0 1" } else { "0 1 0" };
        let (kind, limit) = if limits {
            ("revolute", "<limit lower=\"-2.5\" upper=\"2.5\" effort=\"100\" velocity=\"10\"/>")
        } else {
            ("continuous", "")
        };
        s += &format!(
            "<joint name=\"j{i}\" type=\"{kind}\"><parent link=\"{parent}\"/><child link=\"l{i}\"/><origin xyz=\"{x} 0 0\"/><axis xyz=\"{axis}\"/>{limit}</joint>\n"
        );
    }
    s + "</robot>\n"
}

fn build(dof: usize, iterations: usize, limits: bool) -> PhysicsWorld {
    let robot = rapier3d_urdf::urdf_rs::read_from_string(&chain_urdf(dof, limits)).expect("chain URDF");
    // armlab's own loading (no colliders, fixed root, mass properties merged).
    let engine = armlab::plant::engine::load(&robot, std::path::Path::new("."), 1e-3, iterations);
    let first = engine.joints.first().and_then(|(_, h)| h.joint);
    let mut world = engine.world;
    // Bend every joint a little so that the chain swings.
    if let Some(h) = first {
        world.step();
        if let Some((mb, _)) = world.multibody_joints.get_mut(h) {
            let disp: Vec<Real> = (0..mb.ndofs()).map(|k| 0.3 * if k % 2 == 0 { 1.0 } else { -1.0 }).collect();
            mb.apply_displacements(&disp);
            mb.damping_mut().fill(0.0);
        }
    }
    world
}

fn configs() -> Vec<EngineConfig> {
    let near = LimitMode::Near { margin: 0.01 };
    let it = |n: usize, limits: LimitMode| EngineConfig { solver_iterations: n, limits, ..EngineConfig::default() };
    vec![
        EngineConfig::default(),
        it(6, near),
        it(4, near),
        it(3, near),
        it(2, near),
        it(1, LimitMode::Always),
        it(1, near),
        EngineConfig { solver_iterations: 1, stabilization_iterations: 0, limits: near, ..EngineConfig::default() },
    ]
}

fn study(args: &[String]) {
    let arg = |i: usize, d: &str| args.get(i).cloned().unwrap_or_else(|| d.to_string());
    let steps: usize = arg(2, "2000").parse().expect("STEPS");
    let repeats: usize = arg(3, "9").parse().expect("REPEATS");
    let duration: f64 = arg(4, "2").parse().expect("DURATION");
    let configs = configs();
    println!("engine study: dt = 1 ms, plant step median of {repeats} runs of {steps} steps (configurations interleaved), open loop over {duration} s against RK4");
    println!();
    println!("| DoF | arm | configuration | plant step µs, median [min, max] | / today | open loop max err (rad) | at (s) | compared (s) |");
    println!("|---|---|---|---|---|---|---|---|");
    for file in ["urdf/two_link.urdf", "urdf/arms/three_link.urdf", "urdf/arms/ur5.urdf", "urdf/arms/panda.urdf"] {
        let text = std::fs::read_to_string(file).expect("read the arm");
        let chain = match Chain::from_urdf_str(&text, file, None, &[]) {
            Ok(c) => c,
            Err(e) => {
                println!("| | {file} | not a chain: {e} | | | | | |");
                continue;
            }
        };
        let rows = match engine_study::study(&text, &chain, 1e-3, &configs, duration, steps, repeats) {
            Ok(r) => r,
            Err(e) => {
                println!("| {} | {file} | study failed: {e} | | | | | |", chain.dof());
                continue;
            }
        };
        let today = rows[0].cost.median_us;
        for r in &rows {
            println!(
                "| {} | {} | {} | {:.2} [{:.2}, {:.2}] | {:.2} | {:.2e} | {:.3} | {:.3} |",
                chain.dof(),
                file.rsplit('/').next().unwrap_or(file),
                r.config.label(),
                r.cost.median_us,
                r.cost.min_us,
                r.cost.max_us,
                r.cost.median_us / today,
                r.open_loop.max_error,
                r.open_loop.at,
                r.open_loop.compared
            );
        }
    }
}

fn arm(args: &[String]) {
    let arg = |i: usize, d: &str| args.get(i).cloned().unwrap_or_else(|| d.to_string());
    let file = arg(2, "urdf/arms/panda.urdf");
    let iterations: usize = arg(3, "6").parse().expect("ITERATIONS");
    let mode = arg(4, "always");
    let limits = match mode.as_str() {
        "near" | "lean" => LimitMode::Near { margin: 0.01 },
        "off" => LimitMode::Off,
        _ => LimitMode::Always,
    };
    let steps: usize = arg(5, "2000").parse().expect("STEPS");
    let text = std::fs::read_to_string(&file).expect("read the arm");
    let chain = engine_study::study_chain(&Chain::from_urdf_str(&text, &file, None, &[]).expect("a chain"));
    let mut config = EngineConfig { solver_iterations: iterations, limits, ..EngineConfig::default() };
    if mode == "lean" {
        // No unbiased pass (CCD is always at rapier's default of 1: no colliders).
        config.stabilization_iterations = 0;
    }
    let cost = engine_study::step_cost(&text, &chain, 1e-3, &config, steps, 5).expect("the study");
    println!("{file}, {}: median {:.2} us/step (min {:.2}, max {:.2})", config.label(), cost.median_us, cost.min_us, cost.max_us);
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    match args.get(1).map(String::as_str) {
        Some("study") => return study(&args),
        Some("arm") => return arm(&args),
        _ => {}
    }
    let arg = |i: usize, d: &str| args.get(i).cloned().unwrap_or_else(|| d.to_string());
    let dof: usize = arg(1, "7").parse().expect("DOF");
    let iterations: usize = arg(2, "6").parse().expect("ITERATIONS");
    let limits = arg(3, "on") == "on";
    let steps: usize = arg(4, "20000").parse().expect("STEPS");
    let mut per_step = Vec::new();
    for _ in 0..5 {
        let mut world = build(dof, iterations, limits);
        let t = Instant::now();
        for _ in 0..steps {
            world.step();
        }
        per_step.push(t.elapsed().as_secs_f64() / steps as f64 * 1e6);
    }
    per_step.sort_by(f64::total_cmp);
    println!("{dof} DoF, {iterations} solver iterations, limits {}: median {:.2} us/step (min {:.2}, max {:.2})", if limits { "on" } else { "off" }, per_step[2], per_step[0], per_step[4]);
}
