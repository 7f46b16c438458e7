//! Benchmarks of `armlab::dynamics` (`cargo bench --bench dynamics`): CRBA, RNEA, forward
//! dynamics (CRBA + RNEA bias + Cholesky) and one RK4 step of the chain plant, at 2, 3, 6 and
//! 7 DoF (the paper's arm, the 3-DoF planar arm, UR5, Panda). Issue 11's target: CRBA and RNEA
//! at 7 DoF take <= 1 us each.

use armlab::chain::Chain;
use armlab::dynamics::{crba, forward_dynamics, rnea, ChainPlant, Data, Model};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::time::Duration;

const ARMS: [(&str, &str); 4] = [
    ("2 DoF", "urdf/two_link.urdf"),
    ("3 DoF", "urdf/arms/three_link.urdf"),
    ("6 DoF", "urdf/arms/ur5.urdf"),
    ("7 DoF", "urdf/arms/panda.urdf"),
];

fn algorithms(c: &mut Criterion) {
    for (label, file) in ARMS {
        let chain = Chain::from_file(file, None, &[]).unwrap();
        let model = Model::from_chain(&chain);
        let mut data = Data::new(&model);
        let n = model.nv();
        let q: Vec<f64> = (0..n).map(|i| -0.4 + 0.15 * i as f64).collect();
        let qd: Vec<f64> = (0..n).map(|i| 0.3 - 0.1 * i as f64).collect();
        let qdd: Vec<f64> = (0..n).map(|i| 0.5 + 0.2 * i as f64).collect();
        c.bench_function(&format!("crba ({label})"), |b| b.iter(|| crba(&model, &mut data, black_box(&q))[(0, 0)]));
        c.bench_function(&format!("rnea ({label})"), |b| b.iter(|| rnea(&model, &mut data, black_box(&q), black_box(&qd), black_box(&qdd))[0]));
        c.bench_function(&format!("forward dynamics ({label})"), |b| {
            b.iter(|| forward_dynamics(&model, &mut data, black_box(&q), black_box(&qd), black_box(&qdd)).map(|a| a[0]).unwrap_or(f64::NAN))
        });
        let mut plant = ChainPlant::new(model.clone(), 1e-3);
        plant.set_state(&q, &qd);
        let tau = vec![0.0; n];
        c.bench_function(&format!("chain plant RK4 step ({label})"), |b| {
            b.iter(|| {
                plant.set_state(&q, &qd);
                plant.step(black_box(&tau)).is_ok()
            })
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    targets = algorithms
}
criterion_main!(benches);
