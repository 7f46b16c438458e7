//! A nominal model from another URDF (`--nominal PATH`) that lacks what armlab welded on the
//! true arm (issue 22, item 4: the resolved scenario records every automatic choice, so that
//! `rerun` reproduces the run). The true arm here has a gripper jaw, locked by default and
//! recorded in the run's scenario as a lock, with the tip beside it; the nominal file is the
//! arm without the gripper and without the true arm's `world` root link. Before the fix,
//! rerunning the report failed with "unknown tip link" in the nominal file (the resolved
//! scenario names the true arm's tip).

mod common;
use common::scratch::Scratch;

use armlab::chain::{Chain, WeldReason};
use armlab::run::LogOptions;
use armlab::execute::run;
use armlab::scenario::{ControllerKind, NominalSpec, Scenario};
use std::path::PathBuf;

/// A 4-joint arm (joints about z, y, y, z, 0.2 m apart), then `extra` hung from `link4`.
fn arm(extra: &str) -> String {
    common::serial_arm(4, extra)
}

const GRIPPER: &str = r#"  <link name="gripper"><inertial><origin xyz="0 0 0.03"/><mass value="0.3"/><inertia ixx="2e-4" ixy="1e-5" ixz="0" iyy="2.5e-4" iyz="0" izz="1.5e-4"/></inertial></link>
  <joint name="gripper_mount" type="fixed"><parent link="link4"/><child link="gripper"/><origin xyz="0 0 0.05"/></joint>
  <link name="gripper_tcp"/>
  <joint name="tcp_joint" type="fixed"><parent link="gripper"/><child link="gripper_tcp"/><origin xyz="0 0 0.1"/></joint>
  <link name="jaw"><inertial><origin xyz="0 0 0.02"/><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="5e-6"/></inertial></link>
  <joint name="jaw_joint" type="revolute"><parent link="gripper"/><child link="jaw"/><origin xyz="0.02 0 0.04"/><axis xyz="0 1 0"/><limit lower="0.1" upper="1.2" effort="3" velocity="2"/></joint>
"#;

fn write(dir: &std::path::Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn a_run_with_a_nominal_file_lacking_the_welded_gripper_reruns_identically() {
    let dir = Scratch::new("nominal-file");
    let world = r#"<link name="world"/>
  <joint name="world_joint" type="fixed"><parent link="world"/><child link="link0"/></joint>
  <link name="link0"/>"#;
    let truth = write(&dir, "with_gripper.urdf", &arm(GRIPPER).replace(r#"<link name="link0"/>"#, world));
    let bare = write(&dir, "bare.urdf", &arm(""));
    // The true chain: from `world`, 4 joints to the TCP, the jaw locked at its nearer limit 0.1
    // (0 is outside).
    let c = Chain::from_file(&truth, None, &[]).unwrap();
    assert_eq!((c.dof(), c.chain_root.as_str(), c.tip.as_str()), (4, "world", "gripper_tcp"));
    assert_eq!((c.locked[0].joint.as_str(), c.locked[0].value, c.locked[0].reason), ("jaw_joint", 0.1, WeldReason::GripperBranch));

    let s = Scenario { urdf: truth.clone(), controller: ControllerKind::Smc, duration: 1.0, nominal: NominalSpec::Path(bare.clone()), ..Scenario::default() };
    let first = run(&s, &LogOptions::default()).unwrap();
    assert!(first.ok(), "{:?}", first.failure);
    // The resolved scenario records the automatic choices: the tip and the jaw's lock.
    assert_eq!(first.scenario.tip.as_deref(), Some("gripper_tcp"));
    assert_eq!(first.scenario.locks, [("jaw_joint".to_string(), 0.1)]);
    // It reruns (the nominal file has neither the tip link nor the jaw), to the same numbers.
    let again = run(&first.scenario, &LogOptions::default()).unwrap();
    assert!(armlab::rerun::same_numbers(&first, &again), "{:?} vs {:?}", first.metrics, again.metrics);
    // `inspect --nominal` reads the same file the same way (the model a run gives the
    // controller), with the true chain's root and tip given, and it is the bare arm's model.
    let inspect = |urdf: &std::path::Path, nominal: Option<&std::path::Path>| {
        let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_armlab"));
        cmd.args(["inspect", "--json", "--q", "0.3,-0.5,0.8,0.2", "--urdf"]).arg(urdf);
        if let Some(n) = nominal {
            // The true chain named in full, as a rerun names it: neither is in the bare file.
            cmd.args(["--root", "world", "--tip", "gripper_tcp", "--nominal"]).arg(n);
        }
        let out = cmd.output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        v["mass_matrix"].clone()
    };
    let (nominal_m, bare_m, true_m) = (inspect(&truth, Some(&bare)), inspect(&bare, None), inspect(&truth, None));
    assert!(nominal_m.as_array().is_some_and(|r| r.len() == 4), "{nominal_m}");
    assert_eq!(nominal_m, bare_m, "the nominal model is the bare arm's");
    assert_ne!(nominal_m, true_m, "and not the arm with its gripper");
    // The nominal model is the bare arm's: the gripper's 0.35 kg is the gap it does not know,
    // so the run differs from one with the true URDF as its model.
    let known = run(&Scenario { nominal: NominalSpec::Urdf, ..s.clone() }, &LogOptions::default()).unwrap();
    assert!(!armlab::rerun::same_numbers(&first, &known), "a nominal file that changes nothing");
    // A nominal file whose joints are not the true chain's is still refused, by name.
    let other = write(&dir, "other.urdf", &arm("").replace("joint4", "wrist"));
    let e = run(&Scenario { nominal: NominalSpec::Path(other), ..s }, &LogOptions::default()).unwrap_err().to_string();
    assert!(e.contains("other.urdf") && e.contains("'wrist'") && e.contains("'joint4'"), "{e}");
}
