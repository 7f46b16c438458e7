//! The effort limit binds: on an arm whose effort limit is 3 N m (the paper arm with
//! `effort="3"`), the torque the plant receives is the command clipped at the limit plus the
//! disturbance (added after saturation, so the received torque exceeds the limit), and
//! `saturated_fraction` counts the clipped steps.
// Expected values are written out by hand, independently of the code under test.
#![allow(clippy::needless_range_loop, clippy::manual_clamp)]

mod common;
use common::scratch::Scratch;
use armlab::controller::{Nominal, Smc};
use armlab::model::ArmParams;
use armlab::plant::engine::EngineConfig;
use armlab::plant::{build_chain_plant, JointState, Plant, PlantKind};
use armlab::reference::{PaperReference, Trajectory};
use armlab::scenario::Scenario;
use armlab::sim::{simulate, LoopConfig, NoObserver};
use nalgebra::DVector;

/// A plant that records the torque it is given each step.
struct Recording {
    inner: Box<dyn Plant>,
    received: Vec<DVector<f64>>,
}

impl Plant for Recording {
    fn dof(&self) -> usize {
        self.inner.dof()
    }
    fn dt(&self) -> f64 {
        self.inner.dt()
    }
    fn state_into(&self, s: &mut JointState) {
        self.inner.state_into(s)
    }
    fn set_state(&mut self, s: &JointState) {
        self.inner.set_state(s)
    }
    fn step(&mut self, tau: &DVector<f64>) {
        self.received.push(tau.clone());
        self.inner.step(tau)
    }
    fn name(&self) -> &'static str {
        "recording"
    }
}

#[test]
fn saturation_clips_then_the_disturbance_is_added_and_it_is_counted() {
    let text = common::paper_text().replace("effort=\"100\"", "effort=\"3\"");
    let chain = common::chain_of(&text, "low_effort.urdf");
    let effort: Vec<f64> = chain.joints.iter().map(|j| j.effort).collect();
    assert_eq!(effort, [3.0, 3.0]);
    let s = Scenario { duration: 0.5, ..Scenario::default() };
    let inner = build_chain_plant(PlantKind::Analytic, &text, &chain, s.dt, &EngineConfig::default()).unwrap();
    let mut plant = Recording { inner, received: Vec::new() };
    // The paper's nominal model, reference and gains; a 1 N m disturbance on both joints.
    let nominal = Nominal::paper(ArmParams::paper(), 2).unwrap();
    let mut smc = Smc::new(nominal.clone(), s.gains.resolve(2).unwrap());
    let cfg = LoopConfig {
        steps: s.steps(),
        seed: 3,
        disturbance: DVector::from_column_slice(&[1.0, 1.0]),
        noise: s.measurement_noise,
        initial: JointState::zeros(2),
        reference: Trajectory::Paper(PaperReference::default()),
        effort: DVector::from_column_slice(&effort),
        // The paper arm's joints are continuous: no position limits.
        limits: vec![None, None],
        max_velocity: s.max_velocity,
        nominal,
        settle_band: s.settle_band,
        record_tape: true,
    };
    let out = simulate(&mut plant, &mut smc, &cfg, &mut NoObserver);
    assert!(out.failure.is_none(), "{:?}", out.failure);
    let recs: Vec<_> = out.tape.records().collect();
    assert_eq!(recs.len(), 500);
    assert_eq!(plant.received.len(), 500);
    let mut clipped = [0usize; 2];
    let mut beyond_limit = 0;
    for (r, got) in recs.iter().zip(&plant.received) {
        for j in 0..2 {
            let u = r.out.tau[j];
            // Hand rule: min(max(u, -3), 3).
            let want = if u > 3.0 { 3.0 } else if u < -3.0 { -3.0 } else { u };
            assert_eq!(r.tau[j], want, "step {} joint {}: applied {} for command {u}", r.step, j + 1, r.tau[j]);
            assert_eq!(r.saturated[j], u.abs() > 3.0);
            clipped[j] += r.saturated[j] as usize;
            // The plant receives the clipped command plus the disturbance.
            assert_eq!(got[j], want + r.disturbance[j], "step {} joint {}", r.step, j + 1);
            if got[j].abs() > 3.0 {
                beyond_limit += 1;
            }
        }
    }
    // The gravity torque alone (about 19.6 N m on joint 1 at q = 0) is beyond 3 N m: joint 1
    // is clipped on most steps.
    assert!(clipped[0] > 250, "joint 1 clipped on only {} of 500 steps", clipped[0]);
    assert!(beyond_limit > 100, "the disturbance is added after saturation: only {beyond_limit} received torques exceed the limit");
    for j in 0..2 {
        assert_eq!(out.metrics.saturated_fraction[j], clipped[j] as f64 / 500.0);
    }
}

#[test]
fn the_urdf_effort_limit_reaches_the_loop_through_run() {
    // The same 3 N m arm through `Setup` (the path every command takes): the URDF's limit,
    // not a hand-built loop configuration, clips the command.
    let text = common::paper_text_with("effort=\"100\"", "effort=\"3\"").replace("effort=\"100\"", "effort=\"3\"");
    let dir = Scratch::new("effort3");
    let path = dir.join("effort3.urdf");
    std::fs::write(&path, &text).unwrap();
    let arm = armlab::arm::Arm::load(&path, None, &[]).unwrap();
    assert_eq!(arm.effort(), vec![3.0, 3.0]);
    assert!(arm.is_paper_family(), "still the paper's family: the paper's nominal model and reference");
    let s = Scenario { urdf: path.clone(), duration: 1.0, ..Scenario::default() };
    let setup = armlab::run::Setup::new(&s, arm).unwrap();
    let out = armlab::execute::execute(&setup, armlab::execute::Driver::BuiltIn, &armlab::run::LogOptions::default()).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    let m = &out.report.metrics;
    // SMC asks for ~22 N m at the shoulder against gravity alone: clipped at 3.
    assert_eq!(m.max_abs_tau[0], 3.0, "{:?}", m.max_abs_tau);
    assert!(m.max_abs_tau[1] <= 3.0);
    assert!(m.saturated_fraction[0] > 0.5, "{:?}", m.saturated_fraction);
}
