//! The network of section 3.2: backpropagation against central finite differences for both
//! weight matrices; SGD reduces the loss; the weights file round-trips and refuses bad files.

mod common;
use common::scratch::Scratch;
use armlab::controller::nn::{input, Network};
use armlab::joints::PerJoint;
use armlab::train::{Provenance, TrainingConfig, WeightsFile};
use armlab::Error;
use common::TestRng;
use nalgebra::DVector;

/// A two-joint vector.
fn v2(a: f64, b: f64) -> DVector<f64> {
    DVector::from_column_slice(&[a, b])
}

fn loss(net: &Network, x: &armlab::controller::nn::Input, t: &DVector<f64>) -> f64 {
    (net.forward(x).0 - t).norm_squared()
}

#[test]
fn backprop_matches_central_finite_differences() {
    let mut rng = TestRng(23);
    for case in 0..20 {
        let net = Network::random(2, case, 0.5, 0.8, 5).unwrap();
        let xq = v2(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0));
        let xqd = v2(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0));
        let x = input(&xq, &xqd);
        let t = v2(rng.range(-5.0, 5.0), rng.range(-5.0, 5.0));
        let (l, g) = net.gradients(&x, &t);
        assert!((l - loss(&net, &x, &t)).abs() < 1e-12);
        let h = 1e-6;
        for i in 0..5 {
            for j in 0..5 {
                let (mut a, mut b) = (net.clone(), net.clone());
                a.wj[(i, j)] += h;
                b.wj[(i, j)] -= h;
                let fd = (loss(&a, &x, &t) - loss(&b, &x, &t)) / (2.0 * h);
                assert!((fd - g.wj[(i, j)]).abs() < 1e-6 * (1.0 + fd.abs()), "dWj[{i},{j}]: fd {fd} vs backprop {}", g.wj[(i, j)]);
            }
            for j in 0..2 {
                let (mut a, mut b) = (net.clone(), net.clone());
                a.wk[(i, j)] += h;
                b.wk[(i, j)] -= h;
                let fd = (loss(&a, &x, &t) - loss(&b, &x, &t)) / (2.0 * h);
                assert!((fd - g.wk[(i, j)]).abs() < 1e-6 * (1.0 + fd.abs()), "dWk[{i},{j}]: fd {fd} vs backprop {}", g.wk[(i, j)]);
            }
        }
    }
}

#[test]
fn sgd_fits_a_smooth_function() {
    // A function of the state the network can represent: SGD drives the loss down by 10x.
    let mut net = Network::random(2, 1, 0.5, 0.1, 5).unwrap();
    let target = |q: &DVector<f64>| v2(3.0 * q[0].cos(), -2.0 * (q[0] + q[1]).sin());
    let mut rng = TestRng(5);
    let sample = |rng: &mut TestRng| v2(rng.range(0.0, 3.0), rng.range(-1.0, 1.0));
    let zero = DVector::zeros(2);
    let eval = |net: &Network| {
        let mut r = TestRng(99);
        (0..500).map(|_| { let q = sample(&mut r); loss(net, &input(&q, &zero), &target(&q)) }).sum::<f64>() / 500.0
    };
    let before = eval(&net);
    let mut work = DVector::zeros(2);
    for _ in 0..200_000 {
        let q = sample(&mut rng);
        net.sgd_step(&input(&q, &zero), &target(&q), 0.01, &mut work);
    }
    let after = eval(&net);
    println!("SGD fit: loss {before:.3} -> {after:.4}");
    assert!(after < before / 10.0, "loss {before} -> {after}");
}

fn sample_file() -> WeightsFile {
    let p = Provenance {
        urdf: "urdf/two_link.urdf".into(),
        urdf_sha256: "0".repeat(64),
        plant: "rapier".into(),
        armlab_version: "test".into(),
        training: TrainingConfig::default(),
        episode_seeds: vec![1_000_000],
        loss_per_episode: vec![1.0],
        dt: 0.001,
        duration: 20.0,
        disturbance: PerJoint::all(1.0),
        partial: false,
    };
    WeightsFile::new(&Network::random(2, 3, 0.5, 0.1, 5).unwrap(), p)
}

#[test]
fn weights_file_round_trips() {
    let dir = Scratch::new("w");
    let path = dir.join("w.json");
    let w = sample_file();
    w.save(&path, false).unwrap();
    let (back, net) = WeightsFile::load(&path, 2).unwrap();
    assert_eq!(back, w);
    assert_eq!(net, Network::random(2, 3, 0.5, 0.1, 5).unwrap(), "weights survive the file bit for bit");
    assert!(w.save(&path, false).is_err(), "refuses to overwrite without force");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_weights_files_are_named_errors() {
    let dir = Scratch::new("wbad");
    let missing = WeightsFile::load(&dir.join("none.json"), 2).unwrap_err();
    assert!(matches!(missing, Error::Io { .. }) && missing.to_string().contains("none.json"));

    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let good = serde_json::to_value(sample_file()).unwrap();
    let cases: Vec<(&str, String, &str)> = vec![
        ("corrupt.json", "{ not json".into(), "not a valid weights JSON"),
        ("shape.json", { let mut v = good.clone(); v["wk"] = serde_json::json!([[1.0, 2.0]]); v.to_string() }, "wk must be 5x2"),
        ("rowlen.json", { let mut v = good.clone(); v["wj"][2] = serde_json::json!([1.0]); v.to_string() }, "wj must be 5x5"),
        ("format.json", { let mut v = good.clone(); v["format"] = "other".into(); v.to_string() }, "format is 'other'"),
        ("version.json", { let mut v = good.clone(); v["version"] = 99.into(); v.to_string() }, "version 99"),
    ];
    for (name, text, needle) in cases {
        let e = WeightsFile::load(&write(name, &text), 2).unwrap_err();
        assert!(matches!(e, Error::Weights { .. }), "{name}: {e:?}");
        assert!(e.to_string().contains(name) && e.to_string().contains(needle), "{name}: {e}");
    }
    // NaN cannot be written as JSON; a file holding a non-finite weight in memory is refused.
    let mut w = sample_file();
    w.wj[0][0] = f64::NAN;
    let e = w.network("nan.json", 2).unwrap_err();
    assert!(e.to_string().contains("non-finite"), "{e}");
    // Weights trained on another arm: a warning that names both.
    let arm = armlab::arm::Arm::load(&common::urdf_path("two_link.urdf"), None, &[]).unwrap();
    let warn = sample_file().mismatch_warning(&arm).expect("hash differs");
    // It names the arm the weights were trained on and, separately, the arm they are used on.
    let trained_on = "weights were trained on urdf/two_link.urdf (sha256 000000000000)";
    let used_on = format!("not on {} (sha256 {})", arm.source, &arm.hash()[..12]);
    assert!(warn.contains(trained_on), "{warn}");
    assert!(warn.contains(&used_on), "{warn}");
    assert!(arm.source != "urdf/two_link.urdf" && arm.source.ends_with("urdf/two_link.urdf"), "the two names differ: {}", arm.source);
    std::fs::remove_dir_all(&dir).ok();
}
