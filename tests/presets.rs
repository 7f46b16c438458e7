//! One path for every arm (issue 19): the paper's setup is a preset the scenario names, never a
//! guess from which flags were given.
//!
//! What broke: the paper's two-link path was taken only when a second URDF validator accepted
//! the file *and* no `--tip`/`--lock` was given, so `--tip link2` (the default tip) switched the
//! nominal model, reference, q0, disturbance and engine, and SMC's ISE went from 0.155 / 7.71 to
//! 0.000199 / 1.80 with nothing printed.
//!
//! Here: a flag that does not change the arm or the scenario leaves every number of the run
//! unchanged, bit for bit (on the paper's arm and on a 3-joint arm); the resolved scenario fed
//! back reproduces the run; the preset is recorded and its choice explained; `paper` on another
//! arm is refused with the reason; `inspect --nominal` shows the model `run` gives the
//! controller, on every shipped arm.

mod common;
use common::scratch::Scratch;
#[allow(unused_imports)]
use common::CappedOutput;
use armlab::joints::PerJoint;
use armlab::plant::engine::EngineConfig;
use armlab::preset::Preset;
use armlab::reference::{PaperReference, Reference};
use armlab::run::{LogOptions, RunReport, Setup};
use armlab::execute::run;
use armlab::scenario::{ControllerKind, NominalSpec, Scenario};
use common::urdf_path;

fn quick(urdf: &str, controller: ControllerKind) -> Scenario {
    Scenario { urdf: urdf_path(urdf), controller, duration: 2.0, ..Scenario::default() }
}

fn go(s: &Scenario) -> RunReport {
    run(s, &LogOptions { record_tape: false, ..Default::default() }).expect("run")
}

/// Every number of two reports, bit for bit (their wall times aside).
fn assert_same_numbers(a: &RunReport, b: &RunReport, what: &str) {
    assert_eq!(a.status, b.status, "{what}: status");
    assert_eq!(a.steps, b.steps, "{what}: steps");
    for (x, y, name) in [
        (&a.metrics.ise, &b.metrics.ise, "ise"),
        (&a.metrics.settle_s, &b.metrics.settle_s, "settle_s"),
        (&a.metrics.tv_per_s, &b.metrics.tv_per_s, "tv_per_s"),
        (&a.metrics.max_abs_tau, &b.metrics.max_abs_tau, "max_abs_tau"),
        (&a.metrics.rms_late, &b.metrics.rms_late, "rms_late"),
        (&a.metrics.max_abs_e_tail, &b.metrics.max_abs_e_tail, "max_abs_e_tail"),
    ] {
        let bits = |v: &Vec<f64>| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(x), bits(y), "{what}: {name} {x:?} vs {y:?}");
    }
}

#[test]
fn no_op_flags_change_no_number_on_the_papers_arm() {
    for c in [ControllerKind::Smc, ControllerKind::Pid] {
        let base = quick("two_link.urdf", c);
        let a = go(&base);
        assert_eq!(a.scenario.preset, Preset::Paper, "auto resolves to the paper's preset on its arm, and records it");
        // The default tip written out.
        let b = go(&Scenario { tip: Some("link2".into()), ..base.clone() });
        assert_same_numbers(&a, &b, "--tip link2");
        // The preset's defaults written out explicitly.
        let explicit = Scenario {
            preset: Preset::Paper,
            nominal: NominalSpec::Params(armlab::model::ArmParams::paper()),
            reference: Some(Reference::Paper(PaperReference::default())),
            disturbance: Some(PerJoint::all(1.0)),
            engine: Some(EngineConfig::default().into()),
            ..base.clone()
        };
        assert_same_numbers(&a, &go(&explicit), "the paper's defaults written out");
        // The resolved scenario, run again.
        assert_same_numbers(&a, &go(&a.scenario), "the resolved scenario");
    }
    // The flip the bug made is a real difference, so the comparison above can see one.
    let urdf = go(&Scenario { preset: Preset::Urdf, ..quick("two_link.urdf", ControllerKind::Smc) });
    assert_ne!(urdf.metrics.ise, go(&quick("two_link.urdf", ControllerKind::Smc)).metrics.ise);
}

#[test]
fn no_op_flags_change_no_number_on_a_three_joint_arm() {
    let base = quick("arms/three_link.urdf", ControllerKind::Smc);
    let a = go(&base);
    assert_eq!(a.scenario.preset, Preset::Urdf);
    let arm = armlab::run::load_arm(&base).unwrap();
    let tip = arm.chain.tip.clone();
    assert_same_numbers(&a, &go(&Scenario { tip: Some(tip.clone()), ..base.clone() }), &format!("--tip {tip}"));
    assert_same_numbers(&a, &go(&Scenario { preset: Preset::Urdf, ..base.clone() }), "preset urdf written out");
    assert_same_numbers(&a, &go(&a.scenario), "the resolved scenario");
}

#[test]
fn the_cli_tip_flag_is_a_no_op_on_the_papers_arm() {
    let dir = Scratch::new("presets");
    let metrics = |extra: &[&str], name: &str| -> serde_json::Value {
        let out = dir.join(name);
        let mut args = vec!["run", "--controller", "smc", "--duration", "2", "--no-log", "--force", "--metrics", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_armlab")).current_dir(env!("CARGO_MANIFEST_DIR")).args(&args).output_capped();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(text.contains("preset paper (chosen because"), "the header names the preset and why: {text}");
        assert!(text.contains("engine: 6 it, limits always"), "{text}");
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap()
    };
    let a = metrics(&[], "a.json");
    let b = metrics(&["--tip", "link2"], "b.json");
    for k in ["ise", "settle_s", "tv_per_s", "max_abs_tau", "rms_late"] {
        assert_eq!(a[k], b[k], "{k}");
    }
    assert_eq!(a["scenario"]["preset"], "paper");
    assert_eq!(a["scenario"]["engine"]["solver_iterations"], 6);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_papers_preset_on_another_arm_is_refused_with_the_reason() {
    let e = run(&Scenario { preset: Preset::Paper, ..quick("arms/three_link.urdf", ControllerKind::Smc) }, &LogOptions::default()).unwrap_err().to_string();
    assert!(e.contains("preset") && e.contains("paper") && e.contains("3 movable joint(s) (3 joint(s) and 4 link(s) in all"), "{e}");
    // The reason counts movable joints (issue 32, item 4): the shipped UR5 has 6, beside its 3
    // fixed joints (base, flange, tool0) and 10 links.
    let e = run(&Scenario { preset: Preset::Paper, ..quick("arms/ur5.urdf", ControllerKind::Smc) }, &LogOptions::default()).unwrap_err().to_string();
    assert!(e.contains("6 movable joint(s) (9 joint(s) and 10 link(s) in all"), "{e}");
    // A two-link arm whose chain is cut at link 1 is not the family either: it runs as a
    // one-joint arm, and the paper's preset on it is refused with the reason.
    let cut = Scenario { tip: Some("link1".into()), ..quick("two_link.urdf", ControllerKind::Smc) };
    let e = run(&Scenario { preset: Preset::Paper, ..cut.clone() }, &LogOptions::default()).unwrap_err().to_string();
    assert!(e.contains("preset") && e.contains("1 joint(s), not 2"), "{e}");
    assert!(run(&cut, &LogOptions::default()).unwrap().ok());
}

/// `inspect --nominal` (no value) shows the model `run` gives the controller: on every shipped
/// arm, at a state off the origin, its M, bias and G equal the run's nominal model's.
#[test]
fn inspect_nominal_is_the_model_run_uses_on_every_shipped_arm() {
    use armlab::inspect::{inspect, InspectArgs};
    let mut arms: Vec<(String, Option<&str>)> = std::fs::read_dir(urdf_path("")).unwrap().chain(std::fs::read_dir(urdf_path("arms")).unwrap())
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "urdf"))
        .map(|p| (p.strip_prefix(urdf_path("")).unwrap().display().to_string(), None))
        .collect();
    arms.sort();
    assert!(arms.len() >= 13, "{arms:?}");
    // The hand's two fingers leave the tip ambiguous: its tool frame, as the docs say.
    for (urdf, tip) in arms.iter_mut() {
        if urdf.ends_with("panda_hand.urdf") {
            *tip = Some("panda_hand_tcp");
        }
    }
    for (urdf, tip) in &arms {
        let urdf = urdf.as_str();
        let s = Scenario { urdf: urdf_path(urdf), tip: tip.map(String::from), ..Scenario::default() };
        let arm = armlab::run::load_arm(&s).unwrap();
        let n = arm.dof();
        let q: Vec<f64> = (0..n).map(|i| 0.1 + 0.07 * i as f64).collect();
        let qd: Vec<f64> = (0..n).map(|i| 0.3 - 0.05 * i as f64).collect();
        let csv = |v: &[f64]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(",");
        let args = InspectArgs { urdf: urdf_path(urdf), tip: tip.map(String::from), nominal: Some("auto".into()), q: Some(csv(&q)), qd: Some(csv(&qd)), ..Default::default() };
        let ins = inspect(&args).unwrap();
        let setup = Setup::new(&s, arm.clone()).unwrap();
        assert_eq!(setup.dof(), n, "{urdf}");
        let mut nominal = setup.nominal.clone();
        let (qv, qdv) = (nalgebra::DVector::from_column_slice(&q), nalgebra::DVector::from_column_slice(&qd));
        let m = nominal.mass_matrix(&qv).as_slice().to_vec();
        let (b, g) = (nominal.bias(&qv, &qdv).as_slice().to_vec(), nominal.gravity(&qv).as_slice().to_vec());
        let close = |x: &[f64], y: &[f64]| x.len() == y.len() && x.iter().zip(y).all(|(a, b)| (a - b).abs() <= 1e-12 * (1.0 + a.abs()));
        assert!(close(ins.mass_matrix.as_slice(), &m), "{urdf}: M {:?} vs the run's {m:?}", ins.mass_matrix);
        assert!(close(ins.bias.as_slice(), &b), "{urdf}: bias");
        assert!(close(ins.gravity.as_slice(), &g), "{urdf}: G");
        let is_paper = arm.is_paper_family();
        assert_eq!(ins.nominal, if is_paper { "paper" } else { "urdf" }, "{urdf}");
        let text = armlab::inspect::to_text(&ins);
        assert!(text.contains("model: the controller's nominal model (preset"), "{text}");
        // Without --nominal, the true arm's rigid bodies, and it says so.
        let t = inspect(&InspectArgs { nominal: None, ..args.clone() }).unwrap();
        assert!(armlab::inspect::to_text(&t).contains("model: the true arm's"), "{urdf}");
        if is_paper {
            // On the payload arm the two differ: the controller does not know the payload.
            if urdf == "two_link_payload.urdf" {
                assert!((t.mass_matrix[(0, 0)] - ins.mass_matrix[(0, 0)]).abs() > 0.5, "{urdf}: true {} vs nominal {}", t.mass_matrix[(0, 0)], ins.mass_matrix[(0, 0)]);
            }
        }
    }
}
