//! The per-call path of `armlab::dynamics` allocates nothing at any DoF count: after `Data` and
//! the plant are built, RNEA, CRBA, the bias, both at once, gravity, forward dynamics, the energies and the
//! chain plant's RK4 step make zero allocations (counted by a global allocator), on the 2-, 3-,
//! 6- and 7-DoF arms. Only this test's thread is counted (the harness's own threads allocate
//! at their own times).

use armlab::chain::Chain;
use armlab::dynamics::{bias, crba, forward_dynamics, gravity, kinetic_energy, mass_and_bias, potential_energy, rnea, ChainPlant, Data, Model};
#[path = "support/counting_alloc.rs"]
mod counting_alloc;
use std::hint::black_box;

#[test]
fn the_algorithms_and_the_plant_step_do_not_allocate() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/");
    for (file, dof) in [("two_link.urdf", 2), ("arms/three_link.urdf", 3), ("arms/ur5.urdf", 6), ("arms/panda.urdf", 7)] {
        let chain = Chain::from_file(format!("{dir}{file}"), None, &[]).unwrap();
        assert_eq!(chain.dof(), dof);
        let model = Model::from_chain(&chain);
        let mut data = Data::new(&model);
        let mut plant = ChainPlant::new(model.clone(), 1e-3);
        let q: Vec<f64> = (0..dof).map(|i| -0.5 + 0.2 * i as f64).collect();
        let qd: Vec<f64> = (0..dof).map(|i| 0.3 - 0.1 * i as f64).collect();
        let tau: Vec<f64> = (0..dof).map(|i| 1.0 + i as f64).collect();
        plant.set_state(&q, &qd);
        let ((), n) = counting_alloc::counted(|| {
            for _ in 0..1000 {
            black_box(rnea(&model, &mut data, &q, &qd, &tau)[0]);
            black_box(crba(&model, &mut data, &q)[(0, 0)]);
            black_box(bias(&model, &mut data, &q, &qd)[0]);
            black_box(mass_and_bias(&model, &mut data, &q, &qd).1[0]);
            black_box(gravity(&model, &mut data, &q)[0]);
            black_box(forward_dynamics(&model, &mut data, &q, &qd, &tau).map(|a| a[0]).unwrap_or(f64::NAN));
            black_box(kinetic_energy(&model, &mut data, &q, &qd) + potential_energy(&model, &mut data, &q));
            black_box(plant.step(&tau).is_ok());
            }
        });
        assert_eq!(n, 0, "{file}: {n} allocations in 1000 calls of each algorithm and plant step");
    }
}
