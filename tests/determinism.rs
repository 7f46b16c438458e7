//! Runs are deterministic given a seed: the same seed gives bit-identical tapes and metrics;
//! a different seed gives a different disturbance (and measurement noise) sequence; measurement
//! noise draws from its own stream, so switching it on leaves the disturbance unchanged; a run
//! that keeps no tape gives the same measures as one that does. (The measures themselves are
//! checked against hand computations in `metrics.rs`.)

mod common;
use armlab::run::{LogOptions, RunOutput};
use armlab::execute::run_full;
use armlab::scenario::{MeasurementNoise, Scenario};

fn go(s: &Scenario) -> RunOutput {
    run_full(s, &LogOptions::default()).unwrap()
}

fn short(seed: u64) -> Scenario {
    Scenario {
        duration: 3.0,
        seed,
        measurement_noise: MeasurementNoise { q_std: 1e-3, qd_std: 1e-2 },
        ..Scenario::default()
    }
}

#[test]
fn same_seed_same_bits() {
    let (a, b) = (go(&short(42)), go(&short(42)));
    assert_eq!(a.tape, b.tape, "tapes differ for the same seed");
    let (mut ra, mut rb) = (a.report.clone(), b.report.clone());
    ra.wall_s = 0.0;
    rb.wall_s = 0.0;
    assert_eq!(ra, rb);
    for j in 0..2 {
        assert_eq!(a.report.metrics.ise[j].to_bits(), b.report.metrics.ise[j].to_bits());
    }
}

#[test]
fn different_seed_different_noise() {
    let (a, b) = (go(&short(1)), go(&short(2)));
    let (ra, rb): (Vec<_>, Vec<_>) = (a.tape.records().collect(), b.tape.records().collect());
    let differ = ra.iter().zip(&rb).filter(|(x, y)| x.disturbance != y.disturbance).count();
    assert!(differ > ra.len() * 99 / 100, "disturbances barely differ between seeds");
    let noise_differs = ra.iter().zip(&rb).any(|(x, y)| x.measured.q != y.measured.q);
    assert!(noise_differs);
    assert_ne!(a.report.metrics.ise, b.report.metrics.ise);
    // The disturbance is uniform in [-1, 1] N m with mean ~0 and the right spread.
    let d: Vec<f64> = ra.iter().flat_map(|r| [r.disturbance[0], r.disturbance[1]]).collect();
    let mean = d.iter().sum::<f64>() / d.len() as f64;
    let var = d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / d.len() as f64;
    assert!(d.iter().all(|x| x.abs() <= 1.0));
    assert!(mean.abs() < 0.03, "mean {mean}");
    assert!((var - 1.0 / 3.0).abs() < 0.02, "variance {var}, uniform[-1,1] has 1/3");
}

#[test]
fn measurement_noise_does_not_change_the_disturbance() {
    let noisy = go(&short(5));
    let clean = go(&Scenario { measurement_noise: MeasurementNoise::default(), ..short(5) });
    for (x, y) in noisy.tape.records().zip(clean.tape.records()) {
        assert_eq!(x.disturbance, y.disturbance);
    }
    assert!(clean.tape.records().all(|r| r.measured.q == r.truth.q && r.measured.qd == r.truth.qd));
    assert!(noisy.tape.records().skip(1).any(|r| r.measured.q != r.truth.q));
}

#[test]
fn the_reports_measures_are_the_tapes() {
    // The report's measures come from the loop's accumulator, fed step by step; the tape is
    // what the loop recorded. Recomputed from the tape (`Tape::metrics`, over its rows) they are
    // the report's to the bit, and the ISE, torque variation and largest torque computed here
    // from the tape's true error `q - q_d` and applied torque (not through the accumulator)
    // agree with them. Measurement noise is on, so measures taken on the measured error would
    // differ. Sweeps keep no tape: their measures are the same, also for the neural controllers.
    for controller in [armlab::scenario::ControllerKind::Smc, armlab::scenario::ControllerKind::Annsmc] {
        let s = Scenario { controller, ..short(11) };
        let net = armlab::controller::Network::random(2, 3, 0.5, 0.5, s.training.hidden_for(2)).unwrap();
        let setup = armlab::run::Setup::from_scenario(&s).unwrap();
        let driver = || if controller.needs_weights() { armlab::execute::Driver::Network(&net) } else { armlab::execute::Driver::BuiltIn };
        let kept = armlab::execute::execute(&setup, driver(), &LogOptions::default()).unwrap();
        let streamed = armlab::execute::execute(&setup, driver(), &LogOptions { record_tape: false, ..Default::default() }).unwrap();
        assert!(kept.report.failure.is_none(), "{:?}", kept.report.failure);
        assert_eq!(kept.tape.len(), s.steps());
        let from_tape = kept.tape.metrics(s.settle_band, armlab::metrics::DEFAULT_TAIL_S);
        assert_eq!(from_tape, kept.report.metrics, "{controller:?}: the report's measures are not its tape's");
        let recs: Vec<_> = kept.tape.records().collect();
        let t = recs.len() as f64 * s.dt;
        for j in 0..2 {
            let ise: f64 = recs.iter().map(|r| (r.truth.q[j] - r.reference.q[j]).powi(2) * s.dt).sum();
            let tv: f64 = recs.windows(2).map(|w| (w[1].tau[j] - w[0].tau[j]).abs()).sum::<f64>() / t;
            let max_tau = recs.iter().map(|r| r.tau[j].abs()).fold(0.0, f64::max);
            let m = &kept.report.metrics;
            assert!((m.ise[j] - ise).abs() <= 1e-12 * ise, "{controller:?} joint {}: report ISE {} vs the tape's {ise}", j + 1, m.ise[j]);
            assert!((m.tv_per_s[j] - tv).abs() <= 1e-12 * tv, "{controller:?} joint {}: report TV/T {} vs the tape's {tv}", j + 1, m.tv_per_s[j]);
            assert_eq!(m.max_abs_tau[j], max_tau, "{controller:?} joint {}", j + 1);
            // The measured error is another number (noise 1e-3 rad): the check can tell them apart.
            let ise_measured: f64 = recs.iter().map(|r| (r.measured.q[j] - r.reference.q[j]).powi(2) * s.dt).sum();
            assert!((ise_measured - ise).abs() > 1e-9 * ise, "joint {}: noise too small to tell the errors apart", j + 1);
        }
        assert!(streamed.tape.is_empty());
        assert_eq!(streamed.report.steps, kept.tape.len());
        assert_eq!(streamed.report.metrics, kept.report.metrics);
    }
}
