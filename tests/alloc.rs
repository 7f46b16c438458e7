//! The per-step path of armlab's own code does not allocate: with the analytic plant, every
//! controller, and no log, a run of 2000 steps makes exactly as many allocations as a run of
//! 1000 (the tape is preallocated once). rapier's own step allocates internally (its
//! multibody LU factorisation), which is outside this test.

use armlab::controller::Network;
use armlab::plant::{JointState, PlantKind};
use armlab::run::build_controller;
use armlab::scenario::{ControllerKind, Scenario};
use armlab::sim::{simulate, LoopConfig, NoObserver};
use armlab::urdf::ArmDescription;
use nalgebra::Vector2;
#[path = "support/counting_alloc.rs"]
mod counting_alloc;

fn allocations(kind: ControllerKind, steps: usize) -> usize {
    let arm = ArmDescription::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/two_link.urdf")).unwrap();
    let s = Scenario { controller: kind, ..Scenario::default() };
    let mut plant = PlantKind::Analytic.build(&arm, s.dt, 1).unwrap();
    let mut c = build_controller(&s, Some(&Network::random(1, 0.5, 0.5))).unwrap();
    let cfg = LoopConfig {
        steps,
        seed: 1,
        disturbance: 1.0,
        noise: s.measurement_noise,
        initial: JointState::default(),
        reference: s.reference,
        effort: Vector2::new(100.0, 100.0),
        max_velocity: 100.0,
        nominal: s.nominal,
        settle_band: s.settle_band,
        record_tape: true,
    };
    let (out, n) = counting_alloc::counted(|| simulate(plant.as_mut(), c.as_mut(), &cfg, &mut NoObserver));
    assert!(out.failure.is_none());
    n
}

#[test]
fn per_step_path_does_not_allocate() {
    for kind in ControllerKind::ALL {
        let (a, b) = (allocations(kind, 1000), allocations(kind, 2000));
        assert_eq!(a, b, "{}: {a} allocations for 1000 steps, {b} for 2000", kind.as_str());
        assert!(a <= 2, "{}: {a} allocations in the loop's set-up", kind.as_str());
    }
}
