//! The per-step path of armlab's own code does not allocate: with the analytic plant, every
//! controller, and no log, a run of 2000 steps makes exactly as many allocations as a run of
//! 1000 (the tape is preallocated once). This holds on the paper's arm (its closed-form nominal
//! model) and on any serial chain (the 3-joint `three_link` arm and the 7-joint Panda, with the
//! URDF-derived nominal model), every arm on the chain's analytic plant (RK4 of CRBA + RNEA). rapier's own step allocates internally (its multibody LU factorisation),
//! which is outside this test.

use armlab::controller::{ControlOutput, Controller, Measurement, Network};
use armlab::metrics::{Accumulator, DEFAULT_TAIL_S};
use armlab::plant::PlantKind;
use armlab::reference::RefPoint;
use armlab::run::Setup;
use armlab::scenario::{ControllerKind, NominalSpec, Scenario};
use armlab::sim::{simulate, NoObserver};
use std::path::PathBuf;
mod common;
use common::scratch::Scratch;
#[path = "support/counting_alloc.rs"]
mod counting_alloc;

fn urdf(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("urdf").join(name)
}

/// The allocations `simulate` makes in a run of `steps` steps of controller `kind` on the
/// analytic plant of `file` (everything but the loop itself is built outside the count), and
/// the allocations of the copies the loop makes of its inputs once per run: the measures'
/// per-joint buffers (an accumulator and its `Metrics`), its own copy of the nominal model,
/// and the network a neural controller restores on `reset`.
fn allocations(file: &str, nominal: NominalSpec, kind: ControllerKind, steps: usize) -> (usize, usize) {
    let s = Scenario { controller: kind, plant: PlantKind::Analytic, urdf: urdf(file), nominal, seed: 1, ..Scenario::default() };
    let setup = Setup::from_scenario(&s).unwrap();
    let n = setup.dof();
    // The paper's closed form on its arm, the chain's recursive algorithms on the others.
    assert_eq!(setup.nominal.paper_params().is_some(), setup.arm.is_paper_family(), "{file}");
    let mut plant = setup.plant().unwrap();
    assert_eq!(plant.name(), "analytic");
    let net = Network::random(n, 1, 0.5, 0.5, s.training.hidden_for(n)).unwrap();
    let mut c = armlab::execute::controller(&setup, kind.needs_weights().then_some(&net)).unwrap();
    let mut cfg = setup.loop_config(true);
    cfg.steps = steps;
    let (out, allocs) = counting_alloc::counted(|| simulate(plant.as_mut(), c.as_mut(), &cfg, &mut NoObserver));
    assert!(out.failure.is_none(), "{file} {}: {:?}", kind.as_str(), out.failure);
    assert_eq!(out.tape.len(), steps);

    // The per-joint inputs of the accumulator are made outside the count (the loop makes its own
    // once, counted above; only the accumulator and its `Metrics` are counted here).
    let (zeros, unsaturated) = (vec![0.0; n], vec![false; n]);
    let (_, measures) = counting_alloc::counted(|| {
        let mut acc = Accumulator::new(n, s.dt, steps, s.settle_band, DEFAULT_TAIL_S);
        acc.push(&zeros, &zeros, &unsaturated);
        acc.finish()
    });
    let (_, nominal_copy) = counting_alloc::counted(|| cfg.nominal.clone());
    let (_, network_copy) = counting_alloc::counted(|| net.clone());
    let copies = measures + nominal_copy + if kind.needs_weights() { network_copy } else { 0 };
    (allocs, copies)
}

/// The loop's own allocations, once per run whatever its length and joint count (counted by
/// hand in `sim::simulate`): this step's record (truth q, q'; measured q, q'; reference q, q',
/// q''; the controller's seven output vectors; applied torque, saturated and at-limit flags,
/// disturbance, measured gap: 19), the next state and its measurement (4), the plant's input
/// and the measures' error (2), the tape's one buffer (1), and the follow check's per-joint
/// ranges and counts (`following::Motion`: min and max of q and of the reference, the largest
/// command, the still, saturated and at-limit step counts: 8).
const WORKSPACES: usize = 34;

/// Every controller on one arm: runs of 1, 1000 and 2000 steps make the same number of
/// allocations, and the loop's set-up makes at most [`WORKSPACES`] beyond the copies of its
/// inputs. Returns the set-up counts per controller.
fn check(file: &str, nominal: NominalSpec) -> Vec<(&'static str, usize)> {
    let mut setups = Vec::new();
    for kind in ControllerKind::ALL {
        let (one, _) = allocations(file, nominal.clone(), kind, 1);
        let (a, copies) = allocations(file, nominal.clone(), kind, 1000);
        let (b, _) = allocations(file, nominal.clone(), kind, 2000);
        assert_eq!(a, b, "{file} {}: {a} allocations for 1000 steps, {b} for 2000", kind.as_str());
        assert_eq!(one, a, "{file} {}: {one} allocations for 1 step, {a} for 1000", kind.as_str());
        assert!(a <= WORKSPACES + copies, "{file} {}: {a} allocations in the loop's set-up, {copies} of them copies of its inputs", kind.as_str());
        setups.push((kind.as_str(), a));
    }
    setups
}

// The allocation counter is shared by the test binary's threads (only a counting thread adds to
// it, but two tests counting at once would add to each other's count): one test per arm family
// would race, so the arms run in one test, and the control below keeps its counts apart by
// taking a lock shared with it.
static COUNTING: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn per_step_path_does_not_allocate() {
    let _one_at_a_time = COUNTING.lock().unwrap_or_else(|e| e.into_inner());
    // The paper's arm: closed-form nominal model (`auto` resolves to the paper's parameters),
    // on its chain's analytic plant.
    let two = check("two_link.urdf", NominalSpec::Auto);
    eprintln!("set-up allocations: two_link {two:?}");
    // Serial chains of 3 and 7 joints: the chain's analytic plant, the URDF's nominal model.
    let three = check("arms/three_link.urdf", NominalSpec::Urdf);
    let panda = check("arms/panda.urdf", NominalSpec::Urdf);
    eprintln!("set-up allocations: three_link {three:?}, panda {panda:?}");
}

/// A controller that allocates once per step, wrapped around another.
struct Allocating(Box<dyn Controller>);

impl Controller for Allocating {
    fn name(&self) -> &str {
        "allocating"
    }
    fn control(&mut self, m: &Measurement, r: &RefPoint, out: &mut ControlOutput) {
        std::hint::black_box(vec![0u8; 8]);
        self.0.control(m, r, out)
    }
}

#[test]
fn the_count_sees_an_allocation_per_step() {
    // The control: the same loop with a controller that allocates once per step makes exactly
    // 1000 more allocations in 2000 steps than in 1000 (so the equality above can fail).
    let _one_at_a_time = COUNTING.lock().unwrap_or_else(|e| e.into_inner());
    let s = Scenario { plant: PlantKind::Analytic, ..Scenario::default() };
    let setup = Setup::from_scenario(&s).unwrap();
    let count = |steps: usize| {
        let mut plant = setup.plant().unwrap();
        let mut c = Allocating(armlab::execute::controller(&setup, None).unwrap());
        let mut cfg = setup.loop_config(true);
        cfg.steps = steps;
        counting_alloc::counted(|| simulate(plant.as_mut(), &mut c, &cfg, &mut NoObserver).steps).1
    };
    let (a, b) = (count(1000), count(2000));
    assert_eq!(b - a, 1000, "{a} allocations for 1000 steps, {b} for 2000");
}

/// With the MCAP log, the loop's thread still makes no allocation per step: a whole run (its
/// set-up, the log's creation and its finish included) of 2 s and one of 4 s make the same
/// number of allocations (within 2, after a first run), for ANNSMC (whose `/nn/state` is logged) on the paper's arm,
/// three_link and the Panda. The log's messages are built once and overwritten at each sample,
/// and its batches circulate between the loop and the log's own thread (`log::BackgroundSink`),
/// whose work (zstd, the file) is not counted here: it is another thread. Both runs have the
/// same events (saturation at the start), whose texts are made when they happen.
#[test]
fn the_logged_loop_does_not_allocate_per_step() {
    let _one_at_a_time = COUNTING.lock().unwrap_or_else(|e| e.into_inner());
    let dir = Scratch::new("alloc-log");
    // The default sampling (every 20 steps), and every step (`--log-every 1`: each step's
    // messages go through the same overwritten buffers, 2000 more samples in 2 s more).
    for (file, log_every) in [("two_link.urdf", 20), ("arms/three_link.urdf", 20), ("arms/panda.urdf", 20), ("two_link.urdf", 1), ("arms/panda.urdf", 1)] {
        let count = |duration: f64| -> (usize, usize) {
            // The Panda at its range centres, where its weights below were chosen (issue 22's
            // default centre moves joint 2, src/singular.rs).
            let reference = file.ends_with("panda.urdf").then(common::panda_range_centres);
            let s = Scenario { controller: ControllerKind::Annsmc, plant: PlantKind::Analytic, urdf: urdf(file), duration, seed: 1, log_every, reference, ..Scenario::default() };
            let n = armlab::run::load_arm(&s).unwrap().dof();
            let path = dir.join("run.mcap");
            let opts = armlab::run::LogOptions { mcap: Some(path.clone()), force: true, record_tape: false, live: None };
            let setup = Setup::from_scenario(&s).unwrap();
            assert_eq!(setup.dof(), n, "{file}");
            // Initial weights per arm such that no event (saturation) comes after 2 s.
            let std = if file.ends_with("panda.urdf") { 0.1 } else { 0.5 };
            let net = Network::random(n, 1, std, std, s.training.hidden_for(n)).unwrap();
            let (report, allocs) = counting_alloc::counted(|| armlab::execute::execute(&setup, armlab::execute::Driver::Network(&net), &opts).unwrap().report);
            assert!(report.ok(), "{file}: {:?}", report.failure);
            let messages = armlab::log::read::read_validated(&path).unwrap();
            let events = messages.iter().filter(|m| m.channel.topic == "/log").count();
            // Precondition: the log was sampled at `log_every` (one /joint_states per sample).
            let samples = messages.iter().filter(|m| m.channel.topic == "/joint_states").count();
            let steps = s.steps();
            assert!(samples * log_every + log_every >= steps && samples * log_every <= steps + log_every, "{file}: {samples} samples in {steps} steps at log_every {log_every}");
            (allocs, events)
        };
        // A first run pays the one-off costs (std's channel makes a thread's waiting context
        // the first time it waits); then 2 s against 4 s: 100 more samples.
        count(1.0);
        let ((a, ea), (b, eb)) = (count(2.0), count(4.0));
        assert_eq!(ea, eb, "{file}, log_every {log_every}: precondition, the same events in both runs (all in the first 2 s)");
        // 2 s more are 100 more samples: one allocation per sample shows as 100, per tip
        // message (25 Hz) as 50, per `/nn/state` message as 100 on the paper's arm (50 Hz) and
        // 20 beyond it (10 Hz), per batch handed to the log's thread (64 kB; about 2 a second on
        // the paper's arm, more on the others) as 4 or more. What may still differ, at the
        // machine's timing, is a wait on the channel to the log's thread: hence a tolerance of 2.
        assert!(a.abs_diff(b) <= 2, "{file}, log_every {log_every}: {a} allocations in a logged run of 2 s, {b} in one of 4 s");
        eprintln!("{file}, log_every {log_every}: {a} and {b} allocations in logged runs of 2 and 4 s");
    }
}
