//! Engine parity on the 3-, 6- and 7-DoF arms (issue 11): the rapier multibody that
//! rapier3d-urdf builds from the URDF, driven through the chain's joints, against the chain's
//! own recursive algorithms (an independent implementation of the same rigid-body model):
//! the engine's mass matrix against CRBA at random configurations within the limits, and an
//! open-loop run under sinusoidal torques against the RK4 plant. Dry friction is set to zero
//! here (an open-loop comparison of the integrators; both plants' friction is exact Coulomb,
//! checked in closed loop by `chain_closed_loop.rs` and `coulomb_twin.rs`); damping stays.

use armlab::chain::{Chain, ChainJointKind};
use armlab::dynamics::{crba, ChainPlant, Data, Model};
use armlab::plant::ChainRapierPlant;

mod common;
use common::TestRng;

fn arm(file: &str) -> (String, Chain) {
    let path = common::urdf_path(file);
    let text = std::fs::read_to_string(&path).unwrap();
    // Dry friction off (see the module note).
    let text = regex_free_zero_friction(&text);
    let chain = Chain::from_urdf_str(&text, file, None, &[]).unwrap();
    assert!(chain.joints.iter().all(|j| j.friction == 0.0));
    (text, chain)
}

/// Sets every `friction="..."` attribute to 0.
fn regex_free_zero_friction(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find("friction=\"") {
        out.push_str(&rest[..i + 10]);
        let after = &rest[i + 10..];
        let end = after.find('"').unwrap();
        out.push('0');
        rest = &after[end..];
    }
    out.push_str(rest);
    out
}

/// A configuration within each joint's limits (a margin of 10% of the range), or in [-pi, pi].
fn random_q(chain: &Chain, rng: &mut TestRng) -> Vec<f64> {
    chain
        .joints
        .iter()
        .map(|j| match j.kind {
            ChainJointKind::Revolute { lower, upper } | ChainJointKind::Prismatic { lower, upper } => {
                let m = 0.1 * (upper - lower);
                rng.range(lower + m, upper - m)
            }
            ChainJointKind::Continuous => rng.range(-std::f64::consts::PI, std::f64::consts::PI),
        })
        .collect()
}

const ARMS: [&str; 3] = ["arms/three_link.urdf", "arms/ur5.urdf", "arms/panda.urdf"];

#[test]
fn engine_mass_matrix_equals_crba_on_the_shipped_arms() {
    let mut rng = TestRng(17);
    for file in ARMS {
        let (text, chain) = arm(file);
        let model = Model::from_chain(&chain);
        let mut data = Data::new(&model);
        let mut engine = ChainRapierPlant::with_config(&text, &chain, 1e-3, &EngineConfig::default()).unwrap();
        let n = chain.dof();
        let mut worst: f64 = 0.0;
        for _ in 0..50 {
            let q = random_q(&chain, &mut rng);
            engine.set_state(&q, &vec![0.0; n]);
            let (mut got_q, mut got_qd) = (vec![0.0; n], vec![0.0; n]);
            engine.state(&mut got_q, &mut got_qd);
            for i in 0..n {
                assert!((got_q[i] - q[i]).abs() < 1e-5, "{file}: joint {i} placed at {} for {}", got_q[i], q[i]);
            }
            let m_engine = engine.mass_matrix().unwrap();
            let m = crba(&model, &mut data, &q).clone();
            let rel = (&m_engine - &m).norm() / m.norm();
            worst = worst.max(rel);
        }
        println!("{file}: engine M vs CRBA, worst relative difference over 50 configurations {worst:.3e}");
        assert!(worst < 1e-4, "{file}: {worst}");
    }
}

#[test]
fn open_loop_engine_follows_the_recursive_algorithms() {
    let dt = 1e-3;
    for file in ARMS {
        let (text, chain) = arm(file);
        let n = chain.dof();
        let mut engine = ChainRapierPlant::with_config(&text, &chain, dt, &EngineConfig::default()).unwrap();
        let mut rk4 = ChainPlant::new(Model::from_chain(&chain), dt);
        // Mid-range start, at rest, then torques that give each joint an acceleration of about
        // 0.5 rad/s^2 on top of gravity (scaled by its diagonal inertia, not its effort: a
        // wrist's effort would spin it at thousands of rad/s^2).
        let q0: Vec<f64> = chain
            .joints
            .iter()
            .map(|j| match j.kind {
                ChainJointKind::Revolute { lower, upper } | ChainJointKind::Prismatic { lower, upper } => 0.5 * (lower + upper) + 0.1,
                ChainJointKind::Continuous => 0.3,
            })
            .collect();
        engine.set_state(&q0, &vec![0.0; n]);
        rk4.set_state(&q0, &vec![0.0; n]);
        let m0 = crba(&Model::from_chain(&chain), &mut Data::new(&Model::from_chain(&chain)), &q0).clone();
        let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
        let mut worst: f64 = 0.0;
        // Compared until the free-falling arm comes within 0.05 rad of a limit: the engine
        // enforces the limits, the RK4 plant does not.
        let near_limit = |q: &[f64]| {
            chain.joints.iter().zip(q).any(|(j, &x)| match j.kind {
                ChainJointKind::Revolute { lower, upper } | ChainJointKind::Prismatic { lower, upper } => x < lower + 0.05 || x > upper - 0.05,
                ChainJointKind::Continuous => false,
            })
        };
        let mut steps = 0;
        for k in 0..500 {
            let t = k as f64 * dt;
            let tau: Vec<f64> = (0..n).map(|i| 0.5 * m0[(i, i)] * (3.0 * t + i as f64).sin()).collect();
            engine.step(&tau);
            rk4.step(&tau).unwrap();
            if near_limit(rk4.q().as_slice()) {
                break;
            }
            engine.state(&mut q, &mut qd);
            worst = q.iter().zip(rk4.q().iter()).fold(worst, |w, (a, b)| w.max((a - b).abs()));
            steps = k + 1;
        }
        println!("{file}: open loop {} s, max |q_engine - q_rk4| = {worst:.3e} rad", steps as f64 * dt);
        assert!(steps >= 200, "{file}: only {steps} steps before a limit");
        assert!(worst < 1e-2, "{file}: {worst}");
    }
}

// ---- issue 12: the engine's configuration -------------------------------------------------

use armlab::plant::engine::{EngineConfig, LimitMode};
use armlab::plant::engine_study::{self, study_chain, TorqueProfile};

const NEAR: LimitMode = LimitMode::Near { margin: 0.01 };

fn config(iterations: usize, limits: LimitMode) -> EngineConfig {
    EngineConfig { solver_iterations: iterations, limits, ..EngineConfig::default() }
}

/// The lean configuration: one substep, limits near, no unbiased pass, no CCD.
fn lean() -> EngineConfig {
    EngineConfig { solver_iterations: 1, stabilization_iterations: 0, limits: NEAR, ..EngineConfig::default() }
}

/// The shipped arm as the study reads it (the URDF text as shipped; the study zeroes the dry
/// friction in the chain, which is where both plants read it).
fn shipped(file: &str) -> (String, armlab::chain::Chain) {
    let path = common::urdf_path(file);
    let text = std::fs::read_to_string(&path).unwrap();
    let chain = Chain::from_urdf_str(&text, file, None, &[]).unwrap();
    (text, chain)
}

/// The open-loop bound of the n-DoF parity (the bound of `open_loop_engine_follows_the_recursive_algorithms`).
const OPEN_LOOP_BOUND: f64 = 1e-2;

#[test]
fn the_chosen_low_cost_configs_meet_the_open_loop_bound() {
    // The candidates of BENCHMARKS.md ("The engine's configuration by DoF").
    let chosen: [(&str, Vec<EngineConfig>); 3] = [
        ("arms/three_link.urdf", vec![config(3, NEAR)]),
        ("arms/ur5.urdf", vec![config(1, NEAR), lean()]),
        ("arms/panda.urdf", vec![config(1, NEAR), lean()]),
    ];
    for (file, configs) in chosen {
        let (text, chain) = shipped(file);
        let chain = study_chain(&chain);
        for c in configs {
            let r = engine_study::open_loop(&text, &chain, 1e-3, &c, 2.0).unwrap();
            println!("{file}, {}: max |q_engine - q_rk4| = {:.3e} rad at {:.3} s (joint {}), compared {:.3} s", c.label(), r.max_error, r.at, r.joint, r.compared);
            assert!(r.compared >= 0.7, "{file}: compared only {} s", r.compared);
            assert!(r.max_error < OPEN_LOOP_BOUND, "{file}, {}: {}", c.label(), r.max_error);
        }
    }
}

#[test]
fn the_open_loop_error_is_the_engines_discretization() {
    // If the two plants modelled different arms (gravity, damping, friction, start), the error
    // would not shrink with the engine's substeps; rapier's integrator is first order in its
    // substep, so 8 substeps should give about a quarter of the error of 2. The RK4 reference
    // itself is converged: at dt / 10 it moves by far less than the engine's error.
    for file in ARMS {
        let (text, chain) = shipped(file);
        let chain = study_chain(&chain);
        let e2 = engine_study::open_loop(&text, &chain, 1e-3, &config(2, NEAR), 2.0).unwrap();
        let e8 = engine_study::open_loop(&text, &chain, 1e-3, &config(8, NEAR), 2.0).unwrap();
        let ratio = e2.max_error / e8.max_error;
        // RK4 at 1 ms against RK4 at 0.1 ms over the window the engine was compared on.
        let n = chain.dof();
        let q0 = engine_study::start_pose(&chain);
        let mut coarse = ChainPlant::new(Model::from_chain(&chain), 1e-3);
        let mut fine = ChainPlant::new(Model::from_chain(&chain), 1e-4);
        coarse.set_state(&q0, &vec![0.0; n]);
        fine.set_state(&q0, &vec![0.0; n]);
        let mut profile = TorqueProfile::new(&chain, &q0);
        let mut tau = vec![0.0; n];
        let mut rk4_gap: f64 = 0.0;
        for k in 0..(e8.compared.min(e2.compared) / 1e-3).round() as usize {
            profile.torque(k as f64 * 1e-3, &mut tau);
            coarse.step(&tau).unwrap();
            for _ in 0..10 {
                fine.step(&tau).unwrap();
            }
            rk4_gap = coarse.q().iter().zip(fine.q().iter()).fold(rk4_gap, |w, (a, b)| w.max((a - b).abs()));
        }
        println!("{file}: open loop 2 substeps {:.3e}, 8 substeps {:.3e} rad (ratio {ratio:.2}); RK4 1 ms vs 0.1 ms {rk4_gap:.1e} rad", e2.max_error, e8.max_error);
        assert!(ratio > 2.5, "{file}: ratio {ratio}");
        assert!(rk4_gap < 1e-3 * e8.max_error, "{file}: RK4 gap {rk4_gap}");
    }
}

/// Drives joint 3 of the three-link arm into its upper limit (3.1 rad) at its full effort
/// (20 N m) from the horizontal pose, the others free under gravity, for 1 s; returns the
/// largest overshoot past any limit (rad), the path, the steps with some limit not handed to
/// rapier, the steps with joint 3's limit handed to it, the engine's misses, and the largest
/// speed (rad/s).
fn drive_into_the_limit(c: &EngineConfig) -> (f64, Vec<Vec<f64>>, usize, usize, u64, f64) {
    let (text, chain) = shipped("arms/three_link.urdf");
    let chain = study_chain(&chain);
    let mut engine = ChainRapierPlant::with_config(&text, &chain, 1e-3, c).unwrap();
    engine.set_state(&[0.0, 0.0, 2.0], &[0.0; 3]);
    let (mut q, mut qd) = ([0.0; 3], [0.0; 3]);
    let mut over: f64 = 0.0;
    let mut path = Vec::new();
    let mut gated_steps = 0;
    let mut driven_on = 0;
    let mut speed: f64 = 0.0;
    for _ in 0..1000 {
        gated_steps += engine.limits_handed_over().iter().any(|on| !on) as usize;
        driven_on += engine.limits_handed_over()[2] as usize;
        engine.step(&[0.0, 0.0, 20.0]);
        engine.state(&mut q, &mut qd);
        speed = qd.iter().fold(speed, |w, v| w.max(v.abs()));
        for (j, x) in chain.joints.iter().zip(q) {
            let (lo, hi) = j.kind.limits().unwrap();
            over = over.max(x - hi).max(lo - x);
        }
        path.push(q.to_vec());
    }
    (over, path, gated_steps, driven_on, engine.limit_misses(), speed)
}

#[test]
fn a_joint_limit_holds_when_it_is_hit() {
    // rapier pushes a limit back once the joint is past it at the start of a substep, so a
    // joint may pass its limit by what it travels in one substep: the bound is 1.5 times the
    // largest speed times the substep (plus 0.1 mrad), at most 15 mrad here (10 rad/s, 1 ms).
    let bound = |c: &EngineConfig, speed: f64| 1.5 * speed * 1e-3 / c.solver_iterations as f64 + 1e-4;
    let off_config = config(6, LimitMode::Off);
    let (off, _, _, _, _, off_speed) = drive_into_the_limit(&off_config);
    println!("limits off: the joint passes its limit by {off:.3} rad (bound if it were on {:.2e})", bound(&off_config, off_speed));
    assert!(off > 0.5, "without limits the driven joint should pass 3.1 rad: {off}");
    for c in [EngineConfig::default(), config(6, NEAR), config(3, NEAR), config(1, NEAR), config(1, LimitMode::Always), lean()] {
        let (over, _, _, driven_on, misses, speed) = drive_into_the_limit(&c);
        let b = bound(&c, speed);
        println!("{}: largest overshoot past a limit {over:.2e} rad (bound {b:.2e}, top speed {speed:.2} rad/s); joint 3's limit handed over in {driven_on} of 1000 steps, {misses} misses", c.label());
        assert!(over < b, "{}: {over} >= {b}", c.label());
        assert!(over < 15e-3, "{}: {over}", c.label());
        assert_eq!(misses, 0, "{}", c.label());
    }
}

#[test]
fn limits_near_move_the_arm_as_limits_always_do() {
    for iterations in [1, 6] {
        let (_, always, gated_always, _, _, _) = drive_into_the_limit(&config(iterations, LimitMode::Always));
        let (_, near, gated_near, driven_on, _, _) = drive_into_the_limit(&config(iterations, NEAR));
        let gap = always.iter().flatten().zip(near.iter().flatten()).fold(0.0f64, |w, (a, b)| w.max((a - b).abs()));
        println!("{iterations} substeps: limits near vs always, max |dq| over 1 s = {gap:.1e} rad; some limit off in {gated_near} of 1000 steps, joint 3's on in {driven_on}");
        assert_eq!(gated_always, 0);
        // The gating must actually have turned limits off (or this compares a mode with itself),
        // and joint 3's on for the hit, but not from the start.
        assert!(gated_near > 500, "{gated_near}");
        assert!(driven_on > 100 && driven_on < 1000, "{driven_on}");
        assert!(gap <= 1e-6, "{iterations}: {gap}");
    }
}

#[test]
fn engine_config_reads_back_and_refuses_bad_values() {
    let c = EngineConfig { solver_iterations: 2, limits: LimitMode::Near { margin: 0.02 }, ..EngineConfig::default() };
    let text = serde_json::to_string(&c).unwrap();
    assert_eq!(serde_json::from_str::<EngineConfig>(&text).unwrap(), c);
    // Today's behaviour is the default, and an empty table is the default.
    assert_eq!(EngineConfig::default(), config(6, LimitMode::Always));
    assert_eq!(serde_json::from_str::<EngineConfig>("{}").unwrap(), EngineConfig::default());
    // As a scenario file would write it.
    let toml_text = "solver_iterations = 1\nlimits = { near = { margin = 0.01 } }\n";
    assert_eq!(toml::from_str::<EngineConfig>(toml_text).unwrap(), config(1, NEAR));
    assert_eq!(toml::from_str::<EngineConfig>("limits = \"off\"").unwrap(), config(6, LimitMode::Off));
    assert!(toml::from_str::<EngineConfig>("limits = { near = { margin = 0.01, slack = 1 } }").is_err());
    let unknown = serde_json::from_str::<EngineConfig>(r#"{"solver_iteration": 2}"#).unwrap_err().to_string();
    assert!(unknown.contains("solver_iteration"), "{unknown}");
    let (text, chain) = shipped("arms/three_link.urdf");
    for bad in [config(0, NEAR), config(1, LimitMode::Near { margin: -1.0 }), config(1, LimitMode::Near { margin: f64::NAN })] {
        let e = ChainRapierPlant::with_config(&text, &chain, 1e-3, &bad).err().expect("refused").to_string();
        assert!(e.contains("engine."), "{e}");
    }
}
