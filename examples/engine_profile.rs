//! rapier's multibody step on a bare serial chain, loaded as armlab loads its plants
//! (`armlab::plant::engine::load`: rapier3d-urdf, fixed root, no colliders), for profiling the
//! engine's cost by DoF count (issue 12).
//!
//! `cargo run --release --example engine_profile -- DOF ITERATIONS LIMITS STEPS`
//! e.g. `... -- 7 6 on 20000`. It prints the median cost per step of 5 repeats. The chain has
//! uniform 1 kg, 0.3 m links along +x, joint axes alternating z and y, and (with LIMITS `on`)
//! position limits of +-2.5 rad; it swings under gravity from a bent start, so no limit is hit.
//! Run it under `valgrind --tool=callgrind` to see where the step spends its instructions.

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

fn main() {
    let args: Vec<String> = std::env::args().collect();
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
