//! The recursive algorithms of `armlab::dynamics` (issue 11, "The algorithms"), on every arm
//! shipped in urdf/arms and on the paper's family in urdf/:
//! - M(q) symmetric positive definite;
//! - CRBA's M equals RNEA's, column by column: `M e_i = ID(q, 0, e_i) - G(q)`;
//! - `M' - 2C` skew, with C built from Christoffel symbols of finite-differenced M (the method:
//!   central differences of CRBA's M, h = 1e-6), and that C's `C q'` equals RNEA's velocity
//!   terms `bias - G`, so the check fails if either algorithm is wrong;
//! - frictionless free motion keeps its energy on the analytic chain plant (RK4);
//! - the paper's closed form (core/src/model.rs) reproduced on the paper's arm to 1e-12;
//! - forward dynamics inverts RNEA; the chain plant matches RK4 of the paper's closed form with
//!   the same friction (`common::ClosedForm`).

mod common;

use armlab::chain::Chain;
use armlab::dynamics::{bias, crba, forward_dynamics, gravity, kinetic_energy, mass_and_bias, rnea, ChainPlant, Data, Model};
use armlab::model::ArmParams;
use armlab::plant::{JointState, Plant};
use common::TestRng;
use nalgebra::{DMatrix, DVector, Vector2};
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The tip each shipped arm is used with (the default, except where two fingers tie).
fn tip_of(file: &str) -> Option<&'static str> {
    file.ends_with("panda_hand.urdf").then_some("panda_hand_tcp")
}

/// Every URDF under urdf/arms (read from the folder, so a new arm is covered) plus the paper's
/// family in urdf/.
fn all_arms() -> Vec<(String, Chain)> {
    let mut files: Vec<PathBuf> = Vec::new();
    for dir in ["urdf/arms", "urdf"] {
        for e in std::fs::read_dir(root().join(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "urdf") {
                files.push(p);
            }
        }
    }
    files.sort();
    assert!(files.len() >= 13, "expected the 7 shipped arms and the paper's 6 URDFs, found {}", files.len());
    files
        .iter()
        .map(|p| {
            let name = p.display().to_string();
            let chain = Chain::from_file(p, tip_of(&name), &[]).unwrap_or_else(|e| panic!("{name}: {e}"));
            (name, chain)
        })
        .collect()
}

fn arm(name: &str) -> Chain {
    Chain::from_file(root().join("urdf/arms").join(name), tip_of(name), &[]).unwrap()
}

/// A configuration inside the joint limits (continuous joints in [-pi, pi]).
fn random_q(model: &Model, rng: &mut TestRng) -> Vec<f64> {
    model
        .limits
        .iter()
        .map(|l| match l {
            Some((lo, hi)) => rng.range(*lo, *hi),
            None => rng.range(-std::f64::consts::PI, std::f64::consts::PI),
        })
        .collect()
}

fn random_v(n: usize, scale: f64, rng: &mut TestRng) -> Vec<f64> {
    (0..n).map(|_| rng.range(-scale, scale)).collect()
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_on_every_arm() {
    let mut rng = TestRng(11);
    for (name, chain) in all_arms() {
        let model = Model::from_chain(&chain);
        let mut data = Data::new(&model);
        for _ in 0..50 {
            let q = random_q(&model, &mut rng);
            let m = crba(&model, &mut data, &q).clone();
            let scale = m.abs().max();
            assert!((&m - m.transpose()).abs().max() <= 1e-14 * scale, "{name}: M not symmetric at {q:?}");
            let eig = m.clone().symmetric_eigenvalues();
            let min = eig.min();
            assert!(min > 1e-9 * scale, "{name}: M not positive definite at {q:?}: eigenvalues {eig:?}");
            assert!(m.cholesky().is_some(), "{name}: Cholesky failed at {q:?}");
        }
    }
}

#[test]
fn crba_equals_rnea_column_by_column() {
    let mut rng = TestRng(12);
    for (name, chain) in all_arms() {
        let model = Model::from_chain(&chain);
        let n = model.nv();
        let mut data = Data::new(&model);
        for _ in 0..20 {
            let q = random_q(&model, &mut rng);
            let m = crba(&model, &mut data, &q).clone();
            let g = gravity(&model, &mut data, &q).clone();
            let zero = vec![0.0; n];
            for i in 0..n {
                let mut e = vec![0.0; n];
                e[i] = 1.0;
                let col = rnea(&model, &mut data, &q, &zero, &e) - &g;
                let err = (&col - m.column(i)).abs().max();
                assert!(err <= 1e-12 * m.abs().max(), "{name}: column {i} differs by {err:e} at {q:?}");
            }
        }
    }
}

/// The one-pass `mass_and_bias` (joint transforms computed once) gives CRBA's and the bias's
/// numbers bit for bit, from a workspace that last held another state (so that stale poses in
/// it would show).
#[test]
fn mass_and_bias_equals_crba_and_bias_bit_for_bit() {
    let mut rng = TestRng(31);
    for (name, chain) in all_arms() {
        let model = Model::from_chain(&chain);
        let n = model.nv();
        let (mut one, mut two) = (Data::new(&model), Data::new(&model));
        for _ in 0..20 {
            let (q, qd) = (random_q(&model, &mut rng), random_v(n, 2.0, &mut rng));
            let m = crba(&model, &mut two, &q).clone();
            let b = bias(&model, &mut two, &q, &qd).clone();
            let (m1, b1) = mass_and_bias(&model, &mut one, &q, &qd);
            assert!(m1.iter().zip(m.iter()).all(|(x, y)| x.to_bits() == y.to_bits()), "{name}: M differs at {q:?}");
            assert!(b1.iter().zip(b.iter()).all(|(x, y)| x.to_bits() == y.to_bits()), "{name}: bias differs at {q:?}");
            // Another state through `one` before the next comparison.
            let other = random_q(&model, &mut rng);
            gravity(&model, &mut one, &other);
        }
    }
}

/// `dM/dq_k` by central differences of CRBA.
fn dm_dq(model: &Model, data: &mut Data, q: &[f64], h: f64) -> Vec<DMatrix<f64>> {
    (0..model.nv())
        .map(|k| {
            let (mut a, mut b) = (q.to_vec(), q.to_vec());
            a[k] += h;
            b[k] -= h;
            let ma = crba(model, data, &a).clone();
            let mb = crba(model, data, &b).clone();
            (ma - mb) / (2.0 * h)
        })
        .collect()
}

#[test]
fn m_dot_minus_2c_is_skew_and_c_matches_rnea() {
    let mut rng = TestRng(13);
    for (name, chain) in all_arms() {
        let model = Model::from_chain(&chain);
        let n = model.nv();
        let mut data = Data::new(&model);
        for _ in 0..10 {
            let q = random_q(&model, &mut rng);
            let qd = random_v(n, 1.5, &mut rng);
            let d = dm_dq(&model, &mut data, &q, 1e-6);
            // Christoffel: C_ij = sum_k 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) qd_k.
            let c = DMatrix::from_fn(n, n, |i, j| (0..n).map(|k| 0.5 * (d[k][(i, j)] + d[j][(i, k)] - d[i][(j, k)]) * qd[k]).sum::<f64>());
            let mdot = (0..n).fold(DMatrix::zeros(n, n), |acc, k| acc + &d[k] * qd[k]);
            let skew = &mdot - 2.0 * &c;
            let scale = mdot.abs().max().max(c.abs().max()).max(1e-3);
            assert!((&skew + skew.transpose()).abs().max() <= 1e-6 * scale, "{name}: M' - 2C not skew at {q:?}");
            let h = bias(&model, &mut data, &q, &qd).clone() - gravity(&model, &mut data, &q);
            let cq = &c * DVector::from_column_slice(&qd);
            let err = (&cq - &h).abs().max();
            assert!(err <= 1e-6 * h.abs().max().max(1e-3), "{name}: C q' from M's derivatives differs from RNEA's by {err:e} at {q:?}");
        }
    }
}

#[test]
fn forward_dynamics_inverts_rnea() {
    let mut rng = TestRng(14);
    for (name, chain) in all_arms() {
        let model = Model::from_chain(&chain);
        let n = model.nv();
        let mut data = Data::new(&model);
        for _ in 0..20 {
            let q = random_q(&model, &mut rng);
            let qd = random_v(n, 1.0, &mut rng);
            let qdd = random_v(n, 3.0, &mut rng);
            let tau: Vec<f64> = rnea(&model, &mut data, &q, &qd, &qdd).iter().copied().collect();
            let back = forward_dynamics(&model, &mut data, &q, &qd, &tau).unwrap();
            let err = (back - DVector::from_column_slice(&qdd)).abs().max();
            assert!(err <= 1e-8, "{name}: q'' recovered to {err:e}");
        }
    }
}

#[test]
fn kinetic_energy_from_body_velocities_equals_half_qd_m_qd() {
    let mut rng = TestRng(15);
    for (name, chain) in all_arms() {
        let model = Model::from_chain(&chain);
        let n = model.nv();
        let mut data = Data::new(&model);
        let q = random_q(&model, &mut rng);
        let qd = random_v(n, 2.0, &mut rng);
        let t = kinetic_energy(&model, &mut data, &q, &qd);
        let v = DVector::from_column_slice(&qd);
        let t_m = 0.5 * v.dot(&(crba(&model, &mut data, &q) * &v));
        assert!((t - t_m).abs() <= 1e-12 * t_m.abs().max(1.0), "{name}: T = {t} vs 1/2 qd'M qd = {t_m}");
    }
}

/// Largest |E(t) - E(0)| over `steps` of frictionless free motion, and E's scale (the largest
/// kinetic energy seen).
fn energy_drift(chain: &Chain, steps: usize, dt: f64, seed: u64) -> (f64, f64) {
    let model = Model::from_chain(&chain.without_friction());
    let n = model.nv();
    let mut rng = TestRng(seed);
    let q0 = random_q(&model, &mut rng);
    let qd0 = random_v(n, 1.0, &mut rng);
    let mut plant = ChainPlant::new(model.clone(), dt);
    plant.set_state(&q0, &qd0);
    let e0 = plant.energy();
    let tau = vec![0.0; n];
    let mut data = Data::new(&model);
    let (mut drift, mut scale) = (0.0f64, 0.0f64);
    for _ in 0..steps {
        plant.step(&tau).unwrap();
        drift = drift.max((plant.energy() - e0).abs());
        let (q, qd) = (plant.q().clone(), plant.qd().clone());
        scale = scale.max(kinetic_energy(&model, &mut data, q.as_slice(), qd.as_slice()));
    }
    (drift, scale)
}

#[test]
fn frictionless_free_motion_conserves_energy() {
    // 2 s of free motion under gravity from a random state, RK4 at dt = 1 ms and 0.5 ms. The
    // energy error must be integration error only: below 1e-5 of the largest kinetic energy
    // reached at 1 ms (measured on this revision: 1.0e-6 for ur5, 2.1e-7 panda, 8.5e-8
    // panda_hand, 8.7e-9 three_link), and shrinking as dt^4 (ratio 16 when dt halves; measured
    // 15.1-16.5). A wrong Coriolis or gravity term drifts at any dt.
    for name in ["three_link.urdf", "ur5.urdf", "panda.urdf", "panda_hand.urdf"] {
        let (drift, scale) = energy_drift(&arm(name), 2000, 1e-3, 21);
        let (fine, _) = energy_drift(&arm(name), 4000, 5e-4, 21);
        assert!(scale > 1.0, "{name}: the arm barely moved (max kinetic energy {scale} J)");
        assert!(drift <= 1e-5 * scale, "{name}: energy drifted by {drift:e} J (max kinetic energy {scale:.3} J)");
        let ratio = drift / fine;
        assert!((12.0..=20.0).contains(&ratio), "{name}: drift {drift:e} at 1 ms, {fine:e} at 0.5 ms: ratio {ratio:.1}, not RK4's 16");
    }
}

#[test]
fn damping_and_friction_only_remove_energy() {
    let chain = arm("three_link.urdf");
    let model = Model::from_chain(&chain);
    assert!(model.damping.iter().all(|&d| d > 0.0) && model.friction.iter().all(|&f| f > 0.0));
    let mut plant = ChainPlant::new(model, 1e-3);
    plant.set_state(&[0.5, -0.3, 0.8], &[1.0, 0.0, -1.0]);
    let mut last = plant.energy();
    let e0 = last;
    for _ in 0..3000 {
        plant.step(&[0.0; 3]).unwrap();
        let e = plant.energy();
        assert!(e <= last + 1e-9, "energy rose from {last} to {e}");
        last = e;
    }
    assert!(last < e0 - 1.0, "3 s of damping removed only {} J", e0 - last);
}

/// The paper's arm: RNEA/CRBA on the URDF equal the closed form of core/src/model.rs.
#[test]
fn reproduces_the_papers_closed_form_to_1e_12() {
    let paper = ArmParams::paper();
    let mut rng = TestRng(16);
    for file in ["two_link_ideal.urdf", "two_link.urdf"] {
        let chain = Chain::from_file(root().join("urdf").join(file), None, &[]).unwrap();
        assert_eq!(chain.joint_names(), ["joint1", "joint2"]);
        let model = Model::from_chain(&chain.without_friction());
        let mut data = Data::new(&model);
        for _ in 0..200 {
            let q = [rng.range(-3.2, 3.2), rng.range(-3.2, 3.2)];
            let qd = [rng.range(-5.0, 5.0), rng.range(-5.0, 5.0)];
            let (q2, qd2) = (Vector2::from(q), Vector2::from(qd));
            let m = crba(&model, &mut data, &q).clone();
            let mp = paper.mass_matrix(&q2);
            for i in 0..2 {
                for j in 0..2 {
                    assert!((m[(i, j)] - mp[(i, j)]).abs() <= 1e-12, "{file}: M[{i}{j}] {} vs {}", m[(i, j)], mp[(i, j)]);
                }
            }
            let b = bias(&model, &mut data, &q, &qd).clone();
            let bp = paper.bias(&q2, &qd2);
            let g = gravity(&model, &mut data, &q).clone();
            let gp = paper.gravity(&q2);
            for i in 0..2 {
                assert!((b[i] - bp[i]).abs() <= 1e-12, "{file}: bias[{i}] {} vs {}", b[i], bp[i]);
                assert!((g[i] - gp[i]).abs() <= 1e-12, "{file}: G[{i}] {} vs {}", g[i], gp[i]);
            }
        }
    }
}

/// The chain plant on the paper's arm against RK4 of the paper's closed form
/// (`common::ClosedForm`: core/src/model.rs, no recursive algorithm), its parameters, damping
/// and friction written here from the URDF's comment: without dry friction, and with it while
/// both joints slide one way (no stop, so exact Coulomb friction is the sharp `-fc sign(q')`
/// of the twin). Sticking is tested by hand beside the plant (`dynamics/plant.rs`).
#[test]
fn chain_plant_matches_the_closed_form_twin() {
    let file = root().join("urdf/two_link.urdf");
    let chain = Chain::from_file(&file, None, &[]).unwrap();
    let (q0, qd0) = (Vector2::new(0.4, -0.7), Vector2::new(0.5, 1.0));
    type Case = (&'static str, [f64; 2], usize, fn(f64) -> Vector2<f64>);
    let cases: [Case; 2] = [
        ("no dry friction", [0.0; 2], 2000, |t| Vector2::new(15.0 * (2.0 * t).sin(), 4.0 * (3.0 * t).cos())),
        // Above gravity's largest torques (14.7 and 4.9 N m): both joints keep turning forward
        // for 0.5 s (joint 2 stops at 0.54 s, as joint 1 spins up).
        ("sliding", [0.3; 2], 500, |t| Vector2::new(30.0 + 5.0 * (2.0 * t).sin(), 10.0 + 2.0 * (3.0 * t).cos())),
    ];
    for (what, friction, steps, torque) in cases {
        let mut twin = common::ClosedForm::new(ArmParams::paper(), [0.5; 2], friction, 1e-3);
        twin.coulomb_v0 = 0.0;
        let mut model = Model::from_chain(&chain);
        model.friction = friction.to_vec();
        let mut plant = ChainPlant::new(model, 1e-3);
        twin.set_state(&JointState { q: DVector::from_column_slice(q0.as_slice()), qd: DVector::from_column_slice(qd0.as_slice()) });
        plant.set_state(q0.as_slice(), qd0.as_slice());
        for k in 0..steps {
            let tau = torque(k as f64 * 1e-3);
            twin.step(&DVector::from_column_slice(tau.as_slice()));
            plant.step(tau.as_slice()).unwrap();
            if friction[0] > 0.0 {
                assert!(plant.qd()[0] > 0.0 && plant.qd()[1] > 0.0, "{what}: a joint stopped at step {k}: {}", plant.qd());
            }
        }
        let s = twin.state();
        let dq = (plant.q()[0] - s.q[0]).abs().max((plant.q()[1] - s.q[1]).abs());
        let dv = (plant.qd()[0] - s.qd[0]).abs().max((plant.qd()[1] - s.qd[1]).abs());
        println!("{what}: chain plant vs closed-form twin after {steps} steps: |dq| = {dq:.1e} rad, |dqd| = {dv:.1e} rad/s");
        assert!(dq <= 1e-9 && dv <= 1e-8, "{what}: after {steps} steps: |dq| = {dq:e} rad, |dqd| = {dv:e} rad/s");
    }
}
