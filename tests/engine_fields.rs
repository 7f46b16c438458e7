//! One engine configuration for every arm (issue 19): each `[engine]` field changes the plant's
//! trajectory, on the paper's arm and on a chain, in a situation where it can (a joint driven
//! into its limit, joints held by dry friction), or it is refused. A field recorded and then
//! ignored would be a setting that lies.
//!
//! What each field can change: `solver_iterations` is rapier's substep count, so it changes
//! every step. `pgs_iterations` and `stabilization_iterations` are constraint sweeps: they act
//! only while a limit pushes back, so they are tested where one does. `limits` decides whether
//! the limit constraint exists: `off` lets a joint pass its limit; `near` is the same motion as
//! `always` by design (a cost setting, tested bit for bit in chain_engine_parity.rs), so here
//! only `off` must differ. `ccd_substeps` was a field and is refused now (no colliders).

mod common;
use common::scratch::Scratch;
use armlab::chain::Chain;
use armlab::plant::engine::{EngineConfig, LimitMode};
use armlab::plant::ChainRapierPlant;
use common::urdf_path;

fn arm(name: &str) -> (String, Chain) {
    let p = urdf_path(name);
    (std::fs::read_to_string(&p).unwrap(), Chain::from_file(&p, None, &[]).unwrap())
}

/// The joint positions over 1.5 s of a constant torque `tau` from `q0` at rest.
fn path(name: &str, c: &EngineConfig, q0: &[f64], tau: &[f64]) -> Vec<f64> {
    let (text, chain) = arm(name);
    let mut e = ChainRapierPlant::with_config(&text, &chain, 1e-3, c).unwrap();
    let n = q0.len();
    e.set_state(q0, &vec![0.0; n]);
    let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
    let mut out = Vec::new();
    for _ in 0..1500 {
        e.step(tau);
        e.state(&mut q, &mut qd);
        out.extend_from_slice(&q);
    }
    out
}

fn differs(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// The situations: on the paper's arm (continuous joints: no limit to hit), joint 2 driven at
/// 60 N m; on the three-link chain, joint 3 driven into its upper limit (3.1 rad) at 20 N m.
fn cases() -> Vec<(&'static str, Vec<f64>, Vec<f64>)> {
    vec![("two_link.urdf", vec![0.0, 0.0], vec![0.0, 60.0]), ("arms/three_link.urdf", vec![0.0, 0.0, 2.0], vec![0.0, 0.0, 20.0])]
}

#[test]
fn each_engine_field_changes_the_trajectory_where_it_can() {
    let base = EngineConfig::default();
    // (field, variant, changes the paper arm's path, changes the chain's path)
    let variants: Vec<(&str, EngineConfig, bool)> = vec![
        ("solver_iterations 3", EngineConfig { solver_iterations: 3, ..base.clone() }, true),
        ("pgs_iterations 8", EngineConfig { pgs_iterations: 8, ..base.clone() }, false),
        ("stabilization_iterations 8", EngineConfig { stabilization_iterations: 8, ..base.clone() }, false),
        ("limits off", EngineConfig { limits: LimitMode::Off, ..base.clone() }, false),
    ];
    for (what, c, on_paper) in &variants {
        let d: Vec<f64> = cases().into_iter().map(|(name, q0, tau)| differs(&path(name, &base, &q0, &tau), &path(name, c, &q0, &tau))).collect();
        println!("{what}: largest difference from the default over 1.5 s: paper arm {:.3e} rad, three_link {:.3e} rad", d[0], d[1]);
        // Every field acts on the chain at its limit (measured: 6.0e-3, 1.1e-3, 5.2e-5 and
        // 90.5 rad); a difference of 1e-6 rad is far above rapier's f32 noise on a repeat,
        // which is exactly 0 (same inputs, same bits).
        assert!(d[1] > 1e-6, "{what} changes nothing on three_link driven into its limit");
        // On the paper's arm only the substeps change this path: it has no limit, and its two
        // joints' friction motors are solved exactly in one sweep. The limit mode has nothing
        // to act on there and is refused (below); the sweeps are honoured, since on a longer
        // chain without limits they do act (below).
        if *on_paper {
            assert!(d[0] > 1e-6, "{what} changes nothing on the paper's arm");
        } else {
            assert_eq!(d[0], 0.0, "{what}: the paper's arm has no constraint for it to act on, yet its path changed");
        }
    }
}

#[test]
fn ccd_is_not_a_setting() {
    // No colliders, so CCD has nothing to sweep; the field is refused, not recorded.
    let e = armlab::scenario::Scenario::from_toml_str("[engine]\nccd_substeps = 0\n", "ccd.toml").unwrap_err().to_string();
    assert!(e.contains("ccd_substeps"), "{e}");
}

fn scenario(urdf: &str, engine: &str) -> armlab::Result<armlab::Scenario> {
    let text = format!("urdf = {:?}\nduration = 0.5\ncontroller = \"smc\"\n[engine]\n{engine}\n", urdf_path(urdf).display().to_string());
    armlab::Scenario::from_toml_str(&text, "engine.toml")
}

fn go(s: &armlab::Scenario) -> armlab::Result<armlab::run::RunReport> {
    armlab::execute::run(s, &armlab::run::LogOptions { record_tape: false, ..Default::default() })
}

#[test]
fn a_field_that_cannot_act_on_the_arm_is_refused_and_the_default_written_out_is_not() {
    // The paper's arm has no position limit: a changed limit mode would be recorded and
    // change nothing, so it is refused by name.
    let e = go(&scenario("two_link.urdf", "limits = \"off\"").unwrap()).unwrap_err().to_string();
    assert!(e.contains("engine.limits") && e.contains("two_link.urdf") && e.contains("position limit"), "{e}");
    // The preset's own values written out are the default, not a change: same numbers.
    let plain = go(&scenario("two_link.urdf", "").unwrap()).unwrap();
    let written = go(&scenario("two_link.urdf", "pgs_iterations = 1\nstabilization_iterations = 1\nlimits = \"always\"").unwrap()).unwrap();
    assert_eq!(plain.metrics, written.metrics);
    // The substeps act on every arm, and so are accepted on it.
    let three = go(&scenario("two_link.urdf", "solver_iterations = 3").unwrap()).unwrap();
    assert_ne!(three.metrics.ise, plain.metrics.ise);
    // On an arm with limits every field can act, and is accepted.
    for field in ["pgs_iterations = 8", "stabilization_iterations = 8", "limits = \"off\""] {
        assert!(go(&scenario("arms/three_link.urdf", field).unwrap()).unwrap().ok(), "{field}");
    }
}

#[test]
fn the_constraint_sweeps_act_without_limits_so_they_are_accepted_there() {
    // three_link with continuous joints has no position limit, yet more PGS sweeps change its
    // closed loop over 20 s (its friction motors are coupled through three joints): the sweeps are not
    // limit-only settings, and an arm without limits accepts them.
    let text = std::fs::read_to_string(urdf_path("arms/three_link.urdf")).unwrap().replace("type=\"revolute\"", "type=\"continuous\"");
    let dir = Scratch::new("engine-sweeps");
    let path = dir.join("three_link_continuous.urdf");
    std::fs::write(&path, text).unwrap();
    let at = |engine: &str| {
        let toml = format!("urdf = {:?}\ncontroller = \"smc\"\n[engine]\n{engine}\n", path.display().to_string());
        go(&armlab::Scenario::from_toml_str(&toml, "sweeps.toml").unwrap()).unwrap()
    };
    let (base, more) = (at(""), at("pgs_iterations = 8"));
    assert!(more.ok());
    assert_ne!(base.metrics.ise, more.metrics.ise, "pgs_iterations changed nothing on a limit-free three-joint chain");
    // Its limit mode, with no limit to act on, is refused.
    let e = armlab::Scenario::from_toml_str(&format!("urdf = {:?}\n[engine]\nlimits = \"off\"\n", path.display().to_string()), "l.toml").unwrap();
    assert!(go(&e).unwrap_err().to_string().contains("engine.limits"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_partial_engine_table_keeps_the_presets_other_fields() {
    // three_link takes the `urdf` preset, whose engine has its own substeps and limit mode;
    // giving only the substeps keeps the preset's limit mode and sweeps (the resolved
    // scenario records them), not the paper preset's (`limits = always`).
    let preset = armlab::scenario::chain_engine_default();
    assert_ne!(preset.limits, LimitMode::Always, "precondition: the urdf preset's limits differ from the paper's");
    let r = go(&scenario("arms/three_link.urdf", "solver_iterations = 3").unwrap()).unwrap();
    let e = r.scenario.engine_config();
    assert_eq!(e, EngineConfig { solver_iterations: 3, ..preset.clone() });
    assert_eq!(r.scenario.engine.as_ref().and_then(|e| e.limits), Some(preset.limits), "recorded whole");
}

#[test]
fn sweeps_that_would_make_one_step_unstoppable_are_refused_by_name() {
    // The loop checks Ctrl-C between steps; rerun's fuzz found a damaged report with
    // `pgs_iterations` 1e5 whose single step ran for minutes. The bounds: 1..=100 PGS sweeps,
    // 0..=100 stabilization sweeps per substep; 100 itself runs.
    for (field, value) in [("pgs_iterations", 101), ("pgs_iterations", 100_000), ("stabilization_iterations", 101), ("pgs_iterations", 0)] {
        // Refused as the scenario is read (a report's scenario too, on rerun), before any run.
        let e = scenario("arms/three_link.urdf", &format!("{field} = {value}")).unwrap_err().to_string();
        assert!(e.contains(&format!("engine.{field}")) && e.contains(&value.to_string()), "{field} = {value}: {e}");
    }
    for field in ["pgs_iterations = 100", "stabilization_iterations = 100", "stabilization_iterations = 0"] {
        let s = armlab::Scenario { duration: 0.01, ..scenario("arms/three_link.urdf", field).unwrap() };
        assert!(go(&s).unwrap().ok(), "{field}");
    }
}
