//! Engine parity on the 3-, 6- and 7-DoF arms (issue 11): the rapier multibody that
//! rapier3d-urdf builds from the URDF, driven through the chain's joints, against the chain's
//! own recursive algorithms (an independent implementation of the same rigid-body model):
//! the engine's mass matrix against CRBA at random configurations within the limits, and an
//! open-loop run under sinusoidal torques against the RK4 plant. Dry friction is set to zero
//! here (the engine's is exact Coulomb, the RK4 plant's a tanh regularization); damping stays.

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
        let mut engine = ChainRapierPlant::new(&text, &chain, 1e-3, 6).unwrap();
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
        let mut engine = ChainRapierPlant::new(&text, &chain, dt, 6).unwrap();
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
