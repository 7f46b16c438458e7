//! The paper's neural controllers on the rapier plant: training improves the held-out fit of
//! the model gap; the
//! projection of eq. 19 keeps the weights bounded and never steps outward at the bound; on
//! `two_link.urdf` over three evaluation seeds the ISE ordering holds (ANNSMC below NNSMC and
//! SMC on both joints, NNSMC below SMC on joint 2; on joint 1 it does not, reported); ANNSMC
//! meets the boundary layer's tracking bounds (RMS delta/beta, tail 4 delta/beta) on every URDF
//! in `urdf/` (the payload variant with eta2 = 0.1, and why);
//! ANNSMC-literal, with the printed constants, runs to completion on every variant.

mod common;
use common::scratch::Scratch;
use armlab::compare::{compare, CompareOptions};
use armlab::controller::adaptive::projected_step;
use armlab::controller::nn::input;
use armlab::controller::Network;
use armlab::joints::PerJoint;
use armlab::run::{LogOptions, Setup};
use armlab::scenario::{ControllerKind, Scenario};
use armlab::train::train;
use common::{urdf_path, TestRng};
use nalgebra::DMatrix;

/// Mean |NN(x_k) - zeta_k|^2 of `net` over the measured gaps of a run of `driver` (NNSMC).
fn fit_loss(net: &Network, driver: &Network, s: &Scenario) -> f64 {
    let sc = Scenario { controller: ControllerKind::Nnsmc, ..s.clone() };
    let setup = Setup::from_scenario(&sc).unwrap();
    let out = armlab::execute::execute(&setup, armlab::execute::Driver::Network(driver), &LogOptions::default()).unwrap();
    let recs: Vec<_> = out.tape.records().collect();
    recs.iter().map(|r| (net.forward(&input(&r.measured.q, &r.measured.qd)).0 - &r.zeta_measured).norm_squared()).sum::<f64>()
        / recs.len() as f64
}

#[test]
fn training_improves_the_held_out_fit_of_the_model_gap() {
    // The per-episode training loss (35.01 -> 34.71, not monotone) is dominated by the white
    // disturbance, which no network can predict: it is the noise floor, not a criterion. The
    // meaningful criterion is the held-out fit without the disturbance, where only the model
    // gap (friction, damping) remains: on the trajectory NNSMC flies with the trained weights
    // (evaluation seed 7), the trained network must predict the measured gap far better than
    // its initialisation.
    let s = Scenario::default();
    let w = train(&s, &mut |_, _| {}).unwrap();
    println!("loss per episode {:?}", w.provenance.loss_per_episode);
    assert_eq!(w.provenance.loss_per_episode.len(), 5);
    let init = w.initial_network(2).unwrap();
    // Training starts from exactly the weights the file's provenance gives back (what
    // `annsmc-untrained` runs): with a step too small to change any weight, one episode
    // returns them unchanged.
    let cfg = armlab::train::TrainingConfig { episodes: 1, learning_rate: 1e-300, ..s.training };
    let still = Scenario { duration: 0.2, training: cfg, ..s.clone() };
    let w0 = train(&still, &mut |_, _| {}).unwrap();
    assert_eq!(w0.network("w0", 2).unwrap(), w0.initial_network(2).unwrap(), "training starts from the provenance's initial weights");
    assert_eq!(w0.initial_network(2).unwrap(), init, "the same initial weights for the same init seed");
    let trained = w.network("trained", 2).unwrap();
    let held_out = Scenario { seed: 7, disturbance: Some(PerJoint::all(0.0)), ..s.clone() };
    let (before, after) = (fit_loss(&init, &trained, &held_out), fit_loss(&trained, &trained, &held_out));
    println!("held-out fit without disturbance: initial weights {before:.3}, trained {after:.3}");
    assert!(after * 5.0 < before, "held-out fit: trained {after} vs initial {before}");
    assert_eq!(w.provenance.episode_seeds, (1_000_000..1_000_005).collect::<Vec<u64>>(), "training seeds are disjoint from evaluation seeds");
}

#[test]
fn projection_keeps_norms_bounded_and_never_steps_outward() {
    let mut rng = TestRng(31);
    for case in 0..2000 {
        let bound = rng.range(0.5, 5.0);
        let mut w = DMatrix::<f64>::from_fn(5, 2, |_, _| rng.range(-1.0, 1.0));
        w *= rng.range(0.1, 0.99) * bound / w.norm();
        for _ in 0..50 {
            let dw = DMatrix::<f64>::from_fn(5, 2, |_, _| rng.range(-50.0, 50.0));
            let before = w.clone();
            let at_bound = before.norm() >= bound - 1e-12;
            projected_step(&mut w, &dw, bound, 1e-2);
            assert!(w.norm() <= bound * (1.0 + 1e-9), "case {case}: |W| = {} exceeds bound {bound}", w.norm());
            if at_bound {
                // The projected update is tangent or inward: it never increases <W, W>.
                let step = &w - &before;
                assert!(before.dot(&step) <= 1e-9 * bound * bound, "case {case}: outward step at the bound");
            }
        }
    }
}

#[test]
fn projection_from_outside_only_lets_the_norm_shrink() {
    // Literal bounds below the injected norm: the update may rotate or shrink W, never grow it
    // (to first order; the Euler step adds a second-order term).
    let mut rng = TestRng(37);
    let mut w = DMatrix::<f64>::from_fn(5, 5, |_, _| rng.range(-3.0, 3.0));
    let bound = 2.0;
    assert!(w.norm() > bound);
    for _ in 0..1000 {
        let before = w.norm();
        let dw = DMatrix::<f64>::from_fn(5, 5, |_, _| rng.range(-1.0, 1.0));
        projected_step(&mut w, &dw, bound, 1e-3);
        assert!(w.norm() <= before + 1e-6, "norm grew from {before} to {}", w.norm());
    }
}

/// The paper's Table 1 orders the ISE ANNSMC < NNSMC < SMC on both joints. On the rapier plant
/// ANNSMC is below NNSMC and SMC on both joints at every seed, and NNSMC below SMC on joint 2 at
/// every seed: asserted. NNSMC below SMC on joint 1 does not hold (measured, seeds 1-3 mean:
/// NNSMC 0.216, SMC 0.154; as in CONTROL.md's independent implementation, 0.19 against 0.15):
/// the frozen network's estimate helps joint 2, whose model gap it learns, and costs joint 1
/// a little. That half of the claim is reported here, not asserted either way.
#[test]
fn ise_ordering_on_the_default_arm_over_three_seeds() {
    let dir = Scratch::new("order");
    let opts = CompareOptions { logs: false, force: true, figures: false, ..CompareOptions::new(vec![1, 2, 3], dir.to_path_buf()) };
    let r = compare(&Scenario::default(), &opts, &|_, _, _| {}).unwrap();
    let ise = |c: ControllerKind| r.get(c).unwrap().ise.mean.clone();
    let (smc, nn, ann) = (ise(ControllerKind::Smc), ise(ControllerKind::Nnsmc), ise(ControllerKind::Annsmc));
    println!("ISE smc {smc:?} nnsmc {nn:?} annsmc {ann:?}");
    for run in &r.runs {
        assert!(run.failure.is_none(), "{} seed {} failed", run.controller, run.seed);
    }
    for seed in [1, 2, 3] {
        let get = |c: &str| r.runs.iter().find(|x| x.controller == c && x.seed == seed).unwrap().metrics.ise.clone();
        let (s, n, a) = (get("smc"), get("nnsmc"), get("annsmc"));
        for j in 0..2 {
            assert!(a[j] < n[j], "seed {seed} joint {}: ISE annsmc {} >= nnsmc {}", j + 1, a[j], n[j]);
            assert!(a[j] < s[j], "seed {seed} joint {}: ISE annsmc {} >= smc {}", j + 1, a[j], s[j]);
        }
        assert!(n[1] < s[1], "seed {seed} joint 2: ISE nnsmc {} >= smc {}", n[1], s[1]);
    }
    println!("NNSMC < SMC on joint 1 (the half of the paper's claim that does not hold here): {} (ISE {:.3} vs {:.3})", nn[0] < smc[0], nn[0], smc[0]);
    std::fs::remove_dir_all(&dir).ok();
}

/// ANNSMC's tracking bounds on every variant, from the sliding surface, not from measured output.
/// Inside the boundary layer the switching term is `-M_n k S/delta`; once the model error left
/// to it (in acceleration units) is below `k`, `|S| <= delta` holds and on `S = e' + beta e`
/// the error settles within `delta/beta` = 0.05/5 = 0.01 rad (time constant 1/beta = 0.2 s):
/// the bound on the RMS error over the second half. The white disturbance (uniform, +-1 N m a
/// step) is what no network predicts: it moves the error randomly about that level, so the
/// largest |e| over the last 5 s is held to 4 x delta/beta = 0.04 rad, a crest factor of 4 (a
/// Gaussian error of that RMS exceeds 4 sigma with probability 6e-5 per independent sample, and
/// the 5 s window holds about 25 of them at the 0.2 s correlation time).
struct Expect {
    file: &'static str,
    /// Why this variant has its own setting.
    note: &'static str,
    eta2: Option<f64>,
    /// Evaluation seeds the bounds are asserted on.
    seeds: &'static [u64],
}

/// What ANNSMC measured on this revision, per (URDF, seed): the RMS error over the second half
/// and the max |e| over the last 5 s, joint 1 and joint 2 (rad; printed to 3 significant digits
/// and 4 decimals). Each is held to 1.5x its value besides the boundary layer's bounds, so that
/// a defect far inside them still fails.
const MEASURED: &[(&str, u64, [f64; 2], [f64; 2])] = &[
    ("two_link.urdf", 1, [3.09e-4, 9.40e-4], [0.0009, 0.0030]),
    ("two_link_ideal.urdf", 1, [2.18e-4, 7.22e-4], [0.0010, 0.0032]),
    ("two_link_heavy2.urdf", 1, [4.35e-4, 1.36e-3], [0.0008, 0.0019]),
    ("two_link_high_friction.urdf", 1, [8.82e-4, 3.10e-3], [0.0029, 0.0136]),
    ("two_link_long2.urdf", 1, [1.77e-3, 7.32e-3], [0.0072, 0.0361]),
    ("two_link_long2.urdf", 2, [1.54e-3, 5.95e-3], [0.0064, 0.0254]),
    ("two_link_long2.urdf", 3, [1.84e-3, 7.27e-3], [0.0076, 0.0325]),
    ("two_link_long2.urdf", 4, [2.05e-3, 8.36e-3], [0.0081, 0.0371]),
    ("two_link_payload.urdf", 1, [2.69e-3, 5.06e-3], [0.0059, 0.0074]),
];

/// The bound on the RMS error over the second half, delta/beta of the default gains (rad).
fn rms_bound() -> f64 {
    let s = Scenario::default();
    let beta = s.gains.beta.values().iter().copied().fold(f64::INFINITY, f64::min);
    s.gains.delta / beta
}

/// The bound on the largest |e| over the last 5 s (rad): the crest factor 4 over [`rms_bound`].
fn tail_bound() -> f64 {
    4.0 * rms_bound()
}

fn expectations() -> Vec<Expect> {
    vec![
        Expect { file: "two_link.urdf", note: "", eta2: None, seeds: &[1] },
        Expect { file: "two_link_ideal.urdf", note: "", eta2: None, seeds: &[1] },
        Expect { file: "two_link_heavy2.urdf", note: "", eta2: None, seeds: &[1] },
        Expect { file: "two_link_high_friction.urdf", note: "", eta2: None, seeds: &[1] },
        Expect { file: "two_link_long2.urdf", note: "the 1.3 m second link, the largest tail errors: seeds 1-4", eta2: None, seeds: &[1, 2, 3, 4] },
        Expect {
            file: "two_link_payload.urdf",
            note: "the tip payload: with the paper's eta2 = 1.5 the torque clipping of the first transient (the \
                   100 N m limit binds) winds the hidden layer's adaptation up until its units saturate, and tracking \
                   is lost (RMS ~1-2 rad on seeds 1 and 2); with the limit lifted it tracks, and eta2 = 0.1 meets the \
                   bounds (the literal run keeps the printed constants, eta2 = 1.5)",
            eta2: Some(0.1),
            seeds: &[1],
        },
    ]
}

#[test]
fn annsmc_meets_tracking_bounds_on_every_urdf_and_literal_completes() {
    let listed: Vec<&str> = expectations().iter().map(|e| e.file).collect();
    for entry in std::fs::read_dir(urdf_path("")).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        if name.ends_with(".urdf") {
            assert!(listed.contains(&name.as_str()), "{name} has no ANNSMC expectation in this test");
        }
    }
    let results: Vec<String> = std::thread::scope(|scope| {
        let handles: Vec<_> = expectations()
            .into_iter()
            .map(|ex| scope.spawn(move || check_variant(&ex)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for line in results {
        println!("{line}");
    }
}

/// Runs `sc` with its neural controller on `net`, without a tape.
fn run_with(sc: &Scenario, net: &Network) -> armlab::run::RunOutput {
    armlab::execute::execute(&Setup::from_scenario(sc).unwrap(), armlab::execute::Driver::Network(net), &LogOptions { record_tape: false, ..Default::default() }).unwrap()
}

fn check_variant(ex: &Expect) -> String {
    let s = Scenario { urdf: urdf_path(ex.file), ..Scenario::default() };
    let w = train(&s, &mut |_, _| {}).unwrap();
    let net = w.network("trained", 2).unwrap();
    let mut line = format!("{}:", ex.file);
    for &seed in ex.seeds {
        let mut sc = Scenario { controller: ControllerKind::Annsmc, seed, ..s.clone() };
        if let Some(eta2) = ex.eta2 {
            sc.adaptive.eta2 = eta2;
        }
        let out = run_with(&sc, &net);
        assert!(out.report.failure.is_none(), "{} seed {seed}: annsmc failed: {:?}", ex.file, out.report.failure);
        let m = &out.report.metrics;
        for j in 0..2 {
            assert!(m.rms_late[j] <= rms_bound(), "{} seed {seed} joint {}: RMS late {} > delta/beta = {} {}", ex.file, j + 1, m.rms_late[j], rms_bound(), ex.note);
            assert!(m.max_abs_e_tail[j] <= tail_bound(), "{} seed {seed} joint {}: max |e| last 5 s {} > 4 delta/beta = {} {}", ex.file, j + 1, m.max_abs_e_tail[j], tail_bound(), ex.note);
        }
        let (_, _, rms, tail) = MEASURED.iter().find(|(f, k, _, _)| *f == ex.file && *k == seed).unwrap_or_else(|| panic!("no measured values for {} seed {seed}", ex.file));
        for j in 0..2 {
            let (rb, tb) = (1.5 * rms[j] * 1.005, 1.5 * (tail[j] + 0.00005));
            assert!(m.rms_late[j] <= rb, "{} seed {seed} joint {}: RMS late {:.3e} (measured {:.3e}, bound {rb:.3e})", ex.file, j + 1, m.rms_late[j], rms[j]);
            assert!(m.max_abs_e_tail[j] <= tb, "{} seed {seed} joint {}: max |e| last 5 s {:.4} (measured {}, bound {tb:.5})", ex.file, j + 1, m.max_abs_e_tail[j], tail[j]);
        }
        line += &format!(" seed {seed} annsmc RMS late {:.2e}/{:.2e}, tail {:.4}/{:.4};", m.rms_late[0], m.rms_late[1], m.max_abs_e_tail[0], m.max_abs_e_tail[1]);
    }
    // The paper's literal equations, with the printed constants (not this variant's eta2):
    // reported, not bounded; they must run to completion.
    let lit = Scenario { controller: ControllerKind::AnnsmcLiteral, seed: 1, adaptive: armlab::controller::AdaptiveConfig::default(), ..s.clone() };
    assert_eq!(lit.adaptive.eta2, 1.5);
    let lout = run_with(&lit, &net);
    assert!(lout.report.failure.is_none(), "{}: annsmc-literal failed: {:?}", ex.file, lout.report.failure);
    assert_eq!(lout.report.steps, 20_000);
    format!(
        "{line} literal (printed constants) ISE {:.3}/{:.3}{}",
        lout.report.metrics.ise[0], lout.report.metrics.ise[1],
        if ex.note.is_empty() { String::new() } else { format!(" [{}]", ex.note) }
    )
}
