//! Benchmarks (`cargo bench`): the plant step alone; each controller's step (the paper's, the
//! baselines ctc, pid, stsmc, and the ablations); the network's
//! forward pass and backpropagation; logging per step; the closed-loop step with and without
//! logging; a 20 s paper run end to end; a sweep's throughput with 1 and 2 workers.
//! `armlab bench` prints the headline figures and the targets' ratios from one run.

use armlab::controller::nn::{input, Network};
use armlab::controller::{ControlOutput, Measurement};
use armlab::log::{LogWriter, RunLogger, DEFAULT_T0_NS};
use armlab::arm::Arm;
use armlab::plant::engine::EngineConfig;
use armlab::plant::{build_chain_plant, JointState, PlantKind};
use armlab::reference::PaperReference;
use armlab::execute::{controller, execute, Driver};
use armlab::run::{LogOptions, Setup};
use armlab::scenario::{ControllerKind, Scenario, TrainingConfig};
use armlab::sim::{Observer, StepRecord};
use armlab::sweep::{run_sweep, Shard, SweepSpec};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use nalgebra::DVector;
use std::hint::black_box;
use std::time::Duration;

fn arm() -> Arm {
    Arm::load("urdf/two_link.urdf".as_ref(), None, &[]).unwrap()
}

fn net() -> Network {
    Network::random(2, 1, 0.5, 0.5, TrainingConfig::default().hidden_for(2)).unwrap()
}

fn v2(a: f64, b: f64) -> DVector<f64> {
    DVector::from_column_slice(&[a, b])
}

/// The paper arm's scenario `s`, resolved.
fn setup(s: &Scenario) -> Setup {
    Setup::from_scenario(s).unwrap()
}

fn plant_step(c: &mut Criterion) {
    let arm = arm();
    // The paper's engine, as its preset builds it.
    let mut p = build_chain_plant(PlantKind::Rapier, &arm.text, &arm.chain, 1e-3, &EngineConfig::default()).unwrap();
    p.set_state(&JointState::zeros(2));
    let mut k = 0.0f64;
    let mut tau = v2(0.0, 0.0);
    c.bench_function("plant step (rapier)", |b| {
        b.iter(|| {
            k += 1e-3;
            (tau[0], tau[1]) = (20.0 * k.cos(), 3.0 * (2.0 * k).sin());
            p.step(black_box(&tau));
        })
    });
    let mut a = build_chain_plant(PlantKind::Analytic, &arm.text, &arm.chain, 1e-3, &EngineConfig::default()).unwrap();
    a.set_state(&JointState::zeros(2));
    let tau = v2(20.0, 3.0);
    c.bench_function("plant step (analytic RK4)", |b| b.iter(|| a.step(black_box(&tau))));
}

fn controller_step(c: &mut Criterion) {
    let r = PaperReference::default().at(1.0);
    let m = Measurement { t: 1.0, q: &r.q + v2(0.01, -0.02), qd: r.qd.clone() };
    let next = Measurement { t: 1.001, ..m.clone() };
    let mut out = ControlOutput::zeros(2);
    for kind in ControllerKind::ALL {
        let s = Scenario { controller: kind, ..Scenario::default() };
        let mut ctl = controller(&setup(&s), kind.needs_weights().then(net).as_ref()).unwrap();
        c.bench_function(&format!("controller step ({})", kind.as_str()), |b| {
            b.iter(|| {
                ctl.control(black_box(&m), black_box(&r), &mut out);
                ctl.observe(&m, &out.tau, &next);
                out.tau[0]
            })
        });
    }
}

fn network(c: &mut Criterion) {
    let mut n = net();
    let (q, qd) = (v2(0.3, 0.2), v2(-0.1, 0.4));
    let x = input(&q, &qd);
    let t = v2(1.0, -2.0);
    let mut y = v2(0.0, 0.0);
    c.bench_function("nn forward", |b| b.iter(|| n.forward_into(black_box(&x), &mut y)));
    let mut work = v2(0.0, 0.0);
    c.bench_function("nn backprop + sgd step", |b| b.iter(|| n.sgd_step(black_box(&x), &t, 1e-6, &mut work)));
}

fn logging(c: &mut Criterion) {
    let dir = std::env::temp_dir().join("armlab-bench");
    std::fs::create_dir_all(&dir).unwrap();
    for log_every in [1usize, 20] {
        let s = Scenario { controller: ControllerKind::Annsmc, log_every, ..Scenario::default() };
        let ctl = controller(&setup(&s), Some(&net())).unwrap();
        let info = setup(&s).run_info(ctl.as_ref());
        let writer = LogWriter::create(&dir.join(format!("log{log_every}.mcap")), DEFAULT_T0_NS, true).unwrap();
        let mut logger = RunLogger::create(writer, info, s.dt).unwrap();
        // Realistic records: the steps of a real 1 s ANNSMC run (errors, torques, saturation
        // flags, disturbances, gaps), replayed in a cycle with a running step counter.
        let tape = {
            let short = Scenario { duration: 1.0, ..s.clone() };
            execute(&setup(&short), Driver::Network(&net()), &LogOptions::default()).unwrap().tape
        };
        let mut k = 0usize;
        let mut rec = StepRecord::zeros(2);
        c.bench_function(&format!("logging per step (annsmc, log_every {log_every})"), |b| {
            b.iter(|| {
                tape.read_into(k % tape.len(), &mut rec);
                rec.step = k;
                rec.t = k as f64 * 1e-3;
                k += 1;
                logger.on_step(black_box(&rec), ctl.as_ref()).unwrap();
            })
        });
        logger.finish(None, None, &[]).unwrap();
    }
}

fn closed_loop(c: &mut Criterion) {
    let dir = std::env::temp_dir().join("armlab-bench");
    std::fs::create_dir_all(&dir).unwrap();
    let mut g = c.benchmark_group("closed loop");
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    let s = Scenario { controller: ControllerKind::Annsmc, duration: 2.0, ..Scenario::default() };
    g.throughput(Throughput::Elements(s.steps() as u64));
    let short = setup(&s);
    for (name, log) in [("annsmc 2 s, no log", None), ("annsmc 2 s, MCAP log", Some(dir.join("loop.mcap")))] {
        g.bench_function(name, |b| {
            let net = net();
            b.iter(|| execute(&short, Driver::Network(&net), &LogOptions { mcap: log.clone(), force: true, ..Default::default() }).unwrap().report.steps)
        });
    }
    let paper = Scenario { controller: ControllerKind::Annsmc, ..Scenario::default() };
    g.throughput(Throughput::Elements(paper.steps() as u64));
    let full = setup(&paper);
    g.bench_function("paper run 20 s end to end (annsmc, MCAP log)", |b| {
        let net = net();
        b.iter(|| execute(&full, Driver::Network(&net), &LogOptions { mcap: Some(dir.join("paper.mcap")), force: true, ..Default::default() }).unwrap().report.steps)
    });
    g.finish();
}

fn sweep(c: &mut Criterion) {
    let dir = std::env::temp_dir().join("armlab-bench-sweep");
    let mut g = c.benchmark_group("sweep");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    for jobs in [1usize, 2] {
        let spec = SweepSpec {
            base: Scenario { duration: 2.0, ..Scenario::default() },
            arms: vec![armlab::sweep::ArmEntry::plain("urdf/two_link.urdf")],
            controllers: vec![ControllerKind::Smc, ControllerKind::Annsmc],
            seeds: (1..=4).collect(),
            shard: Shard::ALL,
            jobs,
            out_dir: dir.clone(),
            logs: false,
            force: true,
        };
        // Warm the weights cache so the benchmark measures runs, not training.
        run_sweep(&spec, &|_| {}).unwrap();
        g.throughput(Throughput::Elements(8));
        g.bench_function(format!("8 runs of 2 s, {jobs} worker(s)"), |b| b.iter(|| run_sweep(&spec, &|_| {}).unwrap().len()));
    }
    g.finish();
}

criterion_group!(benches, plant_step, controller_step, network, logging, closed_loop, sweep);
criterion_main!(benches);
