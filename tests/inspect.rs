//! `armlab inspect` (issue 11, item 7): the JSON keys and what they hold, the nominal option
//! (none: the true arm's rigid bodies; `urdf`, a nominal URDF, `paper`), and its errors,
//! through the library and the binary. That `--nominal` alone is the run's model is in
//! presets.rs.

mod common;
#[allow(unused_imports)]
use common::CappedOutput;

use armlab::inspect::{inspect, run, InspectArgs};
use armlab::model::ArmParams;
use nalgebra::Vector2;
use std::path::PathBuf;
use std::process::Command;

fn path(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn args(urdf: &str) -> InspectArgs {
    InspectArgs { urdf: path(urdf), ..Default::default() }
}

#[test]
fn json_has_the_issues_keys() {
    let a = InspectArgs {
        tip: Some("panda_hand_tcp".into()),
        q: Some("0.1,-0.3,0.2,-1.5,0.3,1.2,0.4".into()),
        qd: Some("0.5,0,0,0,0,0,-0.5".into()),
        lock: vec!["panda_finger_joint1=0.02".into()],
        json: true,
        ..args("urdf/arms/panda_hand.urdf")
    };
    let v: serde_json::Value = serde_json::from_str(&run(&a).unwrap()).unwrap();
    assert_eq!(v["dof"], 7);
    assert_eq!(v["tip"], "panda_hand_tcp");
    let joints: Vec<&str> = v["joints"].as_array().unwrap().iter().map(|j| j.as_str().unwrap()).collect();
    assert_eq!(joints, (1..=7).map(|i| format!("panda_joint{i}")).collect::<Vec<_>>());
    let m = v["mass_matrix"].as_array().unwrap();
    assert_eq!(m.len(), 7);
    assert!(m.iter().all(|r| r.as_array().unwrap().len() == 7));
    assert_eq!(v["bias"].as_array().unwrap().len(), 7);
    assert_eq!(v["gravity"].as_array().unwrap().len(), 7);
    let welded: Vec<&str> = v["welded"].as_array().unwrap().iter().map(|j| j.as_str().unwrap()).collect();
    assert!(welded.contains(&"panda_leftfinger") && welded.contains(&"panda_hand"));
    assert_eq!(v["locked"][0]["joint"], "panda_finger_joint1");
    assert_eq!(v["locked"][0]["value"], 0.02);
    // With qd = 0, the bias is G.
    let still = InspectArgs { qd: None, ..a };
    let w: serde_json::Value = serde_json::from_str(&run(&still).unwrap()).unwrap();
    assert_eq!(w["bias"], w["gravity"]);
}

#[test]
fn nominal_paper_and_urdf_agree_on_the_papers_arm() {
    let base = InspectArgs { q: Some("0.3,-0.5".into()), qd: Some("1,2".into()), ..args("urdf/two_link.urdf") };
    let u = inspect(&base).unwrap();
    let p = inspect(&InspectArgs { nominal: Some("paper".into()), ..base.clone() }).unwrap();
    assert!((&u.mass_matrix - &p.mass_matrix).abs().max() < 1e-12);
    assert!((&u.bias - &p.bias).abs().max() < 1e-12);
    let truth = ArmParams::paper().gravity(&Vector2::new(0.3, -0.5));
    assert!((u.gravity[0] - truth[0]).abs() < 1e-12 && (u.gravity[1] - truth[1]).abs() < 1e-12);
    // `paper` is refused outside the paper's family.
    let e = inspect(&InspectArgs { nominal: Some("paper".into()), ..args("urdf/arms/three_link.urdf") }).unwrap_err();
    assert!(e.to_string().contains("paper's two-link family"), "{e}");
    // ... and for a shorter chain of the paper's arm.
    let e = inspect(&InspectArgs { nominal: Some("paper".into()), tip: Some("link1".into()), ..args("urdf/two_link.urdf") }).unwrap_err();
    assert!(e.to_string().contains("link1"), "{e}");
}

#[test]
fn a_nominal_urdf_must_have_the_same_chain() {
    // The payload arm, believed to be the bare arm: same joints, a lighter M.
    let truth = inspect(&InspectArgs { q: Some("0.3,0.2,-0.4".into()), ..args("urdf/arms/three_link_payload.urdf") }).unwrap();
    let believed = inspect(&InspectArgs {
        q: Some("0.3,0.2,-0.4".into()),
        nominal: Some(path("urdf/arms/three_link.urdf").display().to_string()),
        ..args("urdf/arms/three_link_payload.urdf")
    })
    .unwrap();
    assert!(believed.mass_matrix[(0, 0)] < truth.mass_matrix[(0, 0)] - 0.1);
    let e = inspect(&InspectArgs { nominal: Some(path("urdf/arms/ur5.urdf").display().to_string()), ..args("urdf/arms/three_link.urdf") }).unwrap_err();
    assert!(matches!(e, armlab::Error::Chain(armlab::chain::ChainError::NominalMismatch { .. })), "{e}");
}

#[test]
fn bad_state_and_lock_values_are_named() {
    let e = inspect(&InspectArgs { q: Some("0.1,0.2".into()), ..args("urdf/arms/three_link.urdf") }).unwrap_err();
    assert!(e.to_string().contains("expected 3 value(s)"), "{e}");
    let e = inspect(&InspectArgs { qd: Some("a,b,c".into()), ..args("urdf/arms/three_link.urdf") }).unwrap_err();
    assert!(e.to_string().contains("qd"), "{e}");
    let e = inspect(&InspectArgs { lock: vec!["joint1".into()], ..args("urdf/arms/three_link.urdf") }).unwrap_err();
    assert!(e.to_string().contains("NAME=VALUE"), "{e}");
}

#[test]
fn the_cli_prints_json_and_refuses_bad_input() {
    let exe = env!("CARGO_BIN_EXE_armlab");
    let ur5 = path("urdf/arms/ur5.urdf");
    let out = Command::new(exe).args(["inspect", "--urdf"]).arg(&ur5).args(["--q", "-0.5,-1.2,1.0,0,0.3,0", "--json"]).output_capped();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["dof"], 6);
    assert_eq!(v["q"][0], -0.5);
    let text = Command::new(exe).args(["inspect", "--urdf"]).arg(&ur5).output_capped();
    let s = String::from_utf8_lossy(&text.stdout);
    assert!(s.contains("shoulder_pan_joint") && s.contains("M(q) =") && s.contains("welded links (3)"), "{s}");
    // The hand defaults to its arm (issue 22); a tip below the root it is not is refused.
    let hand = Command::new(exe).args(["inspect", "--urdf"]).arg(path("urdf/arms/panda_hand.urdf")).output_capped();
    assert!(hand.status.success() && String::from_utf8_lossy(&hand.stdout).contains("tip 'panda_hand_tcp', 7 actuated joint(s)"));
    let bad = Command::new(exe).args(["inspect", "--urdf"]).arg(path("urdf/arms/panda_hand.urdf")).args(["--root", "panda_link3", "--tip", "panda_link2"]).output_capped();
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("tip 'panda_link2' is not below root 'panda_link3'"), "{err}");
}
