//! Any joint count, one code path: a one-joint pendulum and a nine-joint spatial chain, written
//! here (not shipped), run from the public API ([`armlab::Experiment`]) on the engine under SMC and
//! ANNSMC, and track their references within the boundary layer's bound.
//!
//! The bound is the sliding-mode one, not a measured value: inside the boundary layer the
//! switching term is `-M_n k S/delta`, so once the model error (in acceleration units) is below
//! `k`, `|S| <= delta` is invariant, and on the surface `S = e' + beta e` that leaves
//! `|e| <= delta/beta` (= 0.05/5 = 0.01 rad with the default gains) after the transient, whose
//! time constant is `1/beta` = 0.2 s. Each joint's error over the second half of the run is held
//! to that bound. The arms' model error is their joint friction (not in the controllers' nominal
//! model) plus the default disturbance, `M_ii(c)` x 1 rad/s^2, below `k` = 1.5 rad/s^2.

#[path = "support/scratch.rs"]
mod scratch;
use scratch::Scratch;
use armlab::scenario::{ControllerKind, Scenario};
use armlab::Experiment;
use std::fmt::Write;
use std::path::PathBuf;

/// A serial chain of `n` revolute joints: joints 1, 4, 7, ... yaw about their z and the others
/// pitch about -y (when n > 1), so the chain is spatial; links along +x of 0.3 m and 1 kg, a
/// 0.1 m square section, with damping 0.005 N m s/rad and dry friction 0.002 N m.
/// A one-joint chain is a pendulum pitching under gravity. (No joint rolls about its link's own
/// axis: such a joint's inertia is that of the thin links alone, and the default disturbance,
/// `M_ii` x 1 rad/s^2 on each joint independently, then drives the well-coupled joints through
/// `M^-1` far beyond `k` (measured: 0.47 rad on a pitch joint of such a chain, with the exact
/// model as the plant).)
fn chain_urdf(n: usize) -> String {
    let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"chain\">\n  <link name=\"link0\"/>\n");
    let l = 0.3;
    for i in 1..=n {
        let m = 1.0;
        // A box of l x 0.1 x 0.1: I_xx = m (0.1^2 + 0.1^2)/12, I_yy = I_zz = m (l^2 + 0.1^2)/12.
        let (ixx, iyy) = (m * 0.02 / 12.0, m * (l * l + 0.01) / 12.0);
        let axis = if n > 1 && i % 3 == 1 { "0 0 1" } else { "0 -1 0" };
        let origin = if i == 1 { "0 0 0.5".to_string() } else { format!("{l} 0 0") };
        writeln!(
            s,
            "  <link name=\"link{i}\"><inertial><origin xyz=\"{c} 0 0\"/><mass value=\"{m}\"/>\
             <inertia ixx=\"{ixx}\" ixy=\"0\" ixz=\"0\" iyy=\"{iyy}\" iyz=\"0\" izz=\"{iyy}\"/></inertial></link>\n  \
             <joint name=\"j{i}\" type=\"revolute\"><origin xyz=\"{origin}\"/><parent link=\"link{p}\"/><child link=\"link{i}\"/>\
             <axis xyz=\"{axis}\"/><limit lower=\"-2.5\" upper=\"2.5\" effort=\"200\" velocity=\"10\"/>\
             <dynamics damping=\"0.005\" friction=\"0.002\"/></joint>",
            c = l / 2.0,
            p = i - 1
        )
        .unwrap();
    }
    s + "</robot>\n"
}

fn write_arm(n: usize) -> (Scratch, PathBuf) {
    let dir = Scratch::new(&format!("joint-counts-{n}"));
    let path = dir.join(format!("chain{n}.urdf"));
    std::fs::write(&path, chain_urdf(n)).unwrap();
    (dir, path)
}

/// The boundary layer's bound on |e| (rad) for the scenario's gains.
fn bound(s: &Scenario) -> f64 {
    let beta = s.gains.beta.values().iter().copied().fold(f64::INFINITY, f64::min);
    s.gains.delta / beta
}

/// The row sums `sum_j |M^-1_ij|` of the inverse mass matrix at the reference's centre, and
/// the worst-case acceleration `sum_j |M^-1_ij| (fc_j + b_j v)` of the URDF's dry friction and
/// damping at the reference's peak speed `v`: what the controller's model lacks (its nominal
/// model is the URDF's rigid bodies without friction). From the chain's CRBA, independently of
/// the controller.
fn inverse_inertia(s: &Scenario) -> (Vec<f64>, Vec<f64>) {
    let setup = armlab::run::Setup::from_scenario(s).unwrap();
    let chain = &setup.arm.chain;
    let model = armlab::dynamics::Model::from_chain(chain);
    let mut data = armlab::dynamics::Data::new(&model);
    let center = setup.trajectory.center();
    let m = armlab::dynamics::crba(&model, &mut data, center.as_slice()).clone();
    let minv = m.try_inverse().expect("M is invertible");
    let v = 0.5 * 0.5; // amplitude 0.5 rad at 0.5 rad/s (the defaults)
    let n = setup.dof();
    let rows = (0..n).map(|i| (0..n).map(|j| minv[(i, j)].abs()).sum()).collect();
    let friction = (0..n).map(|i| (0..n).map(|j| minv[(i, j)].abs() * (chain.joints[j].friction + chain.joints[j].damping * v)).sum()).collect();
    (rows, friction)
}

fn track(n: usize, controller: ControllerKind) -> Vec<f64> {
    let (_dir, path) = write_arm(n);
    let mut s = Scenario { urdf: path.clone(), controller, duration: 8.0, seed: 1, ..Scenario::default() };
    // A short offline stage for ANNSMC (trained in memory on the same arm).
    s.training.episodes = 3;
    // A switching gain of 4 rad/s^2 (the default is 1.5; k/delta dt = 0.08 keeps the discrete
    // boundary layer far from its stability limit of about 1), and the disturbance the bound
    // allows, the same on every joint: its worst-case acceleration plus the friction's at most
    // half of k (the inertia changes along the reference). (The default disturbance,
    // `M_ii(c)` x 1 rad/s^2 per joint, reaches tens to hundreds of rad/s^2 through `M^-1` on
    // a nine-joint chain: no such bound holds for it.)
    let k = 4.0;
    s.gains.k = armlab::joints::PerJoint::all(k);
    let (rows, friction) = inverse_inertia(&s);
    let a = (0..n).map(|i| (0.5 * k - friction[i]) / rows[i]).fold(f64::INFINITY, f64::min);
    assert!(a > 0.0, "{n} joints: the friction alone needs more than k/2: {friction:?} rad/s^2");
    eprintln!("{n} joints: friction's acceleration {friction:?} rad/s^2, disturbance +-{a} N m");
    s.disturbance = Some(armlab::joints::PerJoint::all(a));
    let b = bound(&s);
    let r = Experiment::from_scenario(s).run().unwrap_or_else(|e| panic!("{n} joints, {}: {e}", controller.as_str()));
    assert!(r.ok(), "{n} joints, {}: {:?}", controller.as_str(), r.report.failure);
    assert_eq!(r.joint_names.len(), n);
    assert_eq!((r.q.nrows(), r.q.ncols()), (8000, n), "one row per step, one column per joint");
    let late = r.max_abs_error_after(4.0);
    eprintln!("{n} joints, {}: max |e| after 4 s {late:?} rad (bound {b})", controller.as_str());
    for (j, e) in late.iter().enumerate() {
        assert!(*e <= b, "{n} joints, {}: joint {} error {e} rad after 4 s exceeds delta/beta = {b} rad", controller.as_str(), j + 1);
    }
    // And each joint within 1.5x what it measured on this revision (seed 1), so that a defect
    // far inside the boundary layer's bound still fails.
    let measured: &[f64] = match (n, controller) {
        (1, ControllerKind::Smc) => &[5.679e-4],
        (1, ControllerKind::Annsmc) => &[2.594e-4],
        (9, ControllerKind::Smc) => &[7.706e-6, 5.073e-5, 1.004e-4, 2.492e-5, 1.067e-4, 9.137e-5, 3.882e-5, 3.290e-4, 9.253e-4],
        (9, ControllerKind::Annsmc) => &[4.124e-6, 8.974e-6, 1.924e-5, 4.841e-6, 2.671e-5, 2.765e-5, 7.433e-6, 3.058e-5, 5.752e-5],
        _ => panic!("no measured values for {n} joints, {}", controller.as_str()),
    };
    assert_eq!(measured.len(), late.len(), "{n} joints, {}: a measured value per joint", controller.as_str());
    for (j, (e, m)) in late.iter().zip(measured).enumerate() {
        assert!(*e <= 1.5 * m, "{n} joints, {}: joint {} error {e:.4e} rad after 4 s (measured {m:.4e}, bound {:.4e})", controller.as_str(), j + 1, 1.5 * m);
    }
    // The reference moves (amplitude 0.5 rad on every joint): the bound is not met by standing still.
    let swing = (0..r.q_ref.nrows()).map(|i| r.q_ref[(i, n - 1)]).fold(f64::NEG_INFINITY, f64::max);
    assert!(swing > 0.4, "{n} joints: the last joint's reference reaches {swing} rad");
    late
}

/// Both controllers within the bound, and the network doing its share: ANNSMC's worst error is
/// under three quarters of SMC's (measured 0.46x on the pendulum, 0.06x on nine joints), which a
/// network whose estimate did not reach the law (zeta_hat = 0: ANNSMC = SMC) fails.
fn both(n: usize) {
    let worst = |v: Vec<f64>| v.into_iter().fold(0.0, f64::max);
    let (smc, annsmc) = (worst(track(n, ControllerKind::Smc)), worst(track(n, ControllerKind::Annsmc)));
    assert!(annsmc < 0.75 * smc, "{n} joints: ANNSMC's worst error {annsmc} rad is not below 0.75 x SMC's {smc} rad");
}

#[test]
fn a_pendulum_tracks_under_smc_and_annsmc() {
    both(1);
}

#[test]
fn a_nine_joint_chain_tracks_under_smc_and_annsmc() {
    both(9);
}

#[test]
fn forty_joints_run_with_the_default_network_width() {
    // 2n + 1 = 81 hidden units would exceed the network's 64: the default is capped there,
    // so an arm of any length runs, SMC (which builds the untrained network for the log's
    // provenance) and ANNSMC alike.
    let (_dir, path) = write_arm(40);
    for c in [ControllerKind::Smc, ControllerKind::Annsmc] {
        // 40 links of 0.3 m and 1 kg held out straight: no disturbance, and a run short enough
        // that the efforts (200 N m, below the proximal joints' gravity load) do not matter.
        let mut s = Scenario { urdf: path.clone(), controller: c, duration: 0.02, seed: 1, disturbance: Some(armlab::joints::PerJoint::all(0.0)), ..Scenario::default() };
        s.training.episodes = 1;
        let r = Experiment::from_scenario(s).run().unwrap_or_else(|e| panic!("40 joints, {}: {e}", c.as_str()));
        assert!(r.ok(), "{:?}", r.report.failure);
        assert_eq!((r.q.nrows(), r.q.ncols()), (20, 40));
    }
}

#[test]
fn a_run_of_any_joint_count_is_deterministic() {
    // Twelve joints: beyond any count the old monomorphized runs accepted (2 to 7).
    let (_dir, path) = write_arm(12);
    let run = || Experiment::new(&path).controller(ControllerKind::Smc).seed(3).duration(1.0).run().unwrap();
    let (a, b) = (run(), run());
    assert!(a.ok(), "{:?}", a.report.failure);
    assert_eq!(a.q.ncols(), 12);
    assert_eq!(a.q, b.q, "two runs of the same seed");
    assert_eq!(a.report.metrics, b.report.metrics);
}
