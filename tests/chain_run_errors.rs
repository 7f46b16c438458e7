//! Named errors of the n-joint run surface (issue 11): each bad input is refused before any step
//! with a message that names the value and what is wrong, and the command line exits non-zero
//! without a panic. (The URDF-level errors, a loop, an unknown or tied tip, a moving link without
//! inertia, are in `chain.rs`.)

mod common;
use common::scratch::Scratch;
#[allow(unused_imports)]
use common::CappedOutput;

use armlab::joints::PerJoint;
use armlab::reference::{Reference, Sines};
use armlab::run::Setup;
use armlab::scenario::{NominalSpec, Scenario};
use std::path::{Path, PathBuf};
use std::process::Command;

fn arm(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf/arms").join(format!("{name}.urdf"))
}

fn three_link() -> Scenario {
    Scenario { urdf: arm("three_link"), ..Scenario::default() }
}

fn error(s: &Scenario) -> String {
    match Setup::from_scenario(s) {
        Ok(_) => panic!("accepted: {s:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_reference_that_leaves_a_limit_names_the_joint_and_the_time() {
    // q_d = 3.5 sin(0.5 t) on every joint, limits +-3.1 rad: it first passes 3.1 at
    // t = 2 asin(3.1/3.5) = 2.1786 s, on joint1 (all three at once; the first is named).
    let s = Scenario {
        reference: Some(Reference::Sines(Sines { center: Some(PerJoint::all(0.0)), amplitude: Some(PerJoint::all(3.5)), ..Sines::default() })),
        ..three_link()
    };
    let e = error(&s);
    let t = 2.0 * (3.1f64 / 3.5).asin();
    assert!(e.contains("'joint1'") && e.contains("[-3.1, 3.1]"), "{e}");
    assert!(e.contains(&format!("t = {:.3} s", (t / 0.001).ceil() * 0.001)), "{e} (expected t = {t:.4})");
}

#[test]
fn an_initial_position_outside_the_limits_is_named() {
    let s = Scenario { initial: armlab::scenario::InitialState { q: Some(PerJoint::each([0.0, 3.2, 0.0])), ..Default::default() }, ..three_link() };
    let e = error(&s);
    assert!(e.contains("initial.q") && e.contains("joint2") && e.contains("3.2"), "{e}");
}

#[test]
fn a_nominal_urdf_whose_chain_differs_names_both_files() {
    let s = Scenario { nominal: NominalSpec::Path(arm("ur5")), ..three_link() };
    let e = error(&s);
    assert!(e.contains("ur5.urdf") && e.contains("three_link.urdf") && e.contains("6 actuated joint(s)"), "{e}");
    // The other way round: the two-link paper arm against three_link. The nominal chain ends
    // at the true tip, `link2`, which three_link also has (`Chain::nominal_of`): its first two
    // joints, revolute where the paper arm's are continuous.
    let two = Scenario { urdf: PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/two_link.urdf")), nominal: NominalSpec::Path(arm("three_link")), ..Scenario::default() };
    let e = Setup::from_scenario(&two).unwrap_err().to_string();
    assert!(e.contains("three_link.urdf") && e.contains("two_link.urdf") && e.contains("joint 'joint1' is revolute, the true arm's is continuous"), "{e}");
}

#[test]
fn the_papers_closed_form_on_another_arm_is_refused() {
    let s = Scenario { nominal: NominalSpec::parse("paper"), ..three_link() };
    let e = error(&s);
    assert!(e.contains("paper") && e.contains("two-link"), "{e}");
}

#[test]
fn a_per_joint_value_of_the_wrong_count_is_named() {
    let mut s = three_link();
    s.gains.beta = PerJoint::each([5.0, 5.0]);
    let e = error(&s);
    assert!(e.contains("gains.beta") && e.contains("2 values") && e.contains("3 joints"), "{e}");
}

#[test]
fn a_network_of_another_arm_is_refused_by_its_shape() {
    let w2 = armlab::weights::WeightsFile::new(&armlab::controller::Network::random(2, 1, 0.5, 0.1, 5).unwrap(), serde_json::from_value(serde_json::json!({
        "urdf": "two_link.urdf", "urdf_sha256": "x", "plant": "rapier", "armlab_version": "0", "training": armlab::scenario::TrainingConfig::default(),
        "episode_seeds": [], "loss_per_episode": [], "dt": 0.001, "duration": 20.0, "disturbance": 1.0
    })).unwrap());
    let e = w2.network("w.json", 3).unwrap_err().to_string();
    assert!(e.contains("w.json") && e.contains("5 inputs") && e.contains("3 joints"), "{e}");
}

fn armlab(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_armlab")).args(args).output_capped();
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn a_bad_lock_is_named_by_the_command_line() {
    let urdf = arm("panda_hand");
    let u = urdf.to_str().unwrap();
    for (lock, want) in [
        ("panda_finger_joint1", "expected NAME=VALUE"),
        ("panda_finger_joint1=wide", "'wide' is not a number"),
        ("no_such_joint=0.01", "no_such_joint"),
        ("panda_joint2=0.1", "panda_joint2"),
    ] {
        let (code, err) = armlab(&["run", "--urdf", u, "--tip", "panda_hand_tcp", "--lock", lock, "--no-log", "--duration", "0.01"]);
        assert!(code != 0 && code != 101, "--lock {lock}: exit {code}");
        assert!(err.contains(want) && !err.contains("panicked"), "--lock {lock}: {err}");
    }
}

#[test]
fn an_arm_of_one_joint_runs_and_its_paper_preset_is_refused() {
    let dir = Scratch::new("one-joint");
    let p = dir.join("pendulum.urdf");
    std::fs::write(
        &p,
        r#"<robot name="pendulum"><link name="base"/><link name="bob"><inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
<joint name="swing" type="continuous"><parent link="base"/><child link="bob"/><axis xyz="0 -1 0"/><limit effort="10" velocity="10"/></joint></robot>"#,
    )
    .unwrap();
    // Any joint count runs (the old monomorphized runs refused it: "2 to 7 joints").
    let metrics = dir.join("m.json");
    let (code, err) = armlab(&["run", "--urdf", p.to_str().unwrap(), "--no-log", "--duration", "0.5", "--metrics", metrics.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let m: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&metrics).unwrap()).unwrap();
    assert_eq!(m["status"], "ok");
    assert_eq!(m["ise"].as_array().map(Vec::len), Some(1), "one joint's measures: {m}");
    // The paper's preset is its two-link family's: asked for here, it is refused, saying why.
    let (code, err) = armlab(&["run", "--urdf", p.to_str().unwrap(), "--no-log", "--duration", "0.01", "--preset", "paper"]);
    assert!(code != 0 && code != 101 && err.contains("pendulum.urdf") && err.contains("1 movable joint(s) (1 joint(s) and 2 link(s) in all"), "exit {code}: {err}");
    std::fs::remove_dir_all(&dir).ok();
}
