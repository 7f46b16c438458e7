//! `armlab parity`'s diagnosis (issue 22, item 1): when the gap does not shrink with the
//! substeps, it names the causes the arm has (dry friction, a joint whose reference comes near
//! a limit, a welded link with mass) and never one it does not: no friction is named on an arm
//! without friction. The arms are written here (or shipped, three_link); what each has is read
//! off the text by hand, not from the code under test.

#[path = "support/scratch.rs"]
mod scratch;
use scratch::Scratch;
use armlab::parity::{Candidate, Causes, Study};
use armlab::reference::{Reference, Sines};
use armlab::joints::PerJoint;
use armlab::scenario::Scenario;
use std::path::PathBuf;

/// A two-joint arm (pitch, pitch) with limits +-1 rad; `friction` on joint 2, and a 12 g jaw
/// welded to link 2 when `jaw`.
fn arm(friction: f64, jaw: bool) -> String {
    let link = |n: &str, m: f64| format!(r#"<link name="{n}"><inertial><origin xyz="0 0 0.1"/><mass value="{m}"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-4"/></inertial></link>"#);
    let joint = |n: &str, p: &str, c: &str, f: f64| {
        format!(r#"<joint name="{n}" type="revolute"><parent link="{p}"/><child link="{c}"/><origin xyz="0 0 0.2"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="5"/><dynamics damping="0" friction="{f}"/></joint>"#)
    };
    let mut s = String::from(r#"<robot name="two">"#);
    s += &link("base", 1.0);
    s += &link("link1", 0.5);
    s += &link("link2", 0.3);
    s += &joint("joint1", "base", "link1", 0.0);
    s += &joint("joint2", "link1", "link2", friction);
    if jaw {
        s += r#"<link name="jaw"><inertial><origin xyz="0.01 0 0.02"/><mass value="0.012"/><inertia ixx="3e-6" ixy="4e-7" ixz="6e-7" iyy="2.6e-6" iyz="-5e-7" izz="1.1e-6"/></inertial></link>"#;
        s += r#"<joint name="jaw_joint" type="fixed"><parent link="link2"/><child link="jaw"/><origin xyz="0 0 0.2"/></joint>"#;
    }
    s + "</robot>"
}

fn write(text: &str, label: &str) -> (Scratch, PathBuf) {
    let dir = Scratch::new(&format!("causes-{label}"));
    let p = dir.join(format!("{label}.urdf"));
    std::fs::write(&p, text).unwrap();
    (dir, p)
}

/// The diagnosis of a study whose gap does not shrink (hand-made: 5% at 1, 2 and 4 substeps).
fn diagnosis(causes: Causes) -> String {
    let c = |k: usize| Candidate { substeps: k, scenario: Scenario::default(), ise: vec![vec![1.05, 1.05]], failure: None, open_loop: None, us_per_step: 1.0 };
    let study = Study {
        scenario: Scenario::default(),
        dof: 2,
        preset: armlab::preset::Preset::Urdf,
        seeds: vec![1],
        analytic_ise: vec![vec![1.0, 1.0]],
        analytic_us_per_step: 1.0,
        candidates: vec![c(1), c(2), c(4)],
        tolerance: 0.02,
        causes,
    };
    assert!(study.chosen().is_none());
    study.why_no_parity()
}

#[test]
fn a_frictionless_arm_with_a_welded_jaw_is_told_of_its_jaw_and_never_of_friction() {
    let (_dir, urdf) = write(&arm(0.0, true), "jaw");
    let s = Scenario { urdf, ..Scenario::default() };
    let causes = Causes::of_scenario(&s).unwrap();
    assert!(causes.friction.is_empty() && causes.near_limit.is_empty(), "{causes:?}");
    assert_eq!(causes.welded, vec![("jaw".to_string(), "joint2".to_string())]);
    let why = diagnosis(causes);
    println!("{why}");
    assert!(why.contains("does not shrink") && why.contains("'jaw' (on joint 'joint2')"), "{why}");
    assert!(!why.to_lowercase().contains("friction") && !why.contains("Coulomb"), "{why}");
}

#[test]
fn an_arm_with_none_of_the_causes_is_told_so() {
    let (_dir, urdf) = write(&arm(0.0, false), "bare");
    let s = Scenario { urdf, ..Scenario::default() };
    let causes = Causes::of_scenario(&s).unwrap();
    assert_eq!(causes, Causes::default());
    let why = diagnosis(causes);
    println!("{why}");
    assert!(why.contains("none of the differences armlab knows applies"), "{why}");
    assert!(!why.contains("Coulomb") && !why.contains("friction on"), "{why}");
}

#[test]
fn friction_is_named_where_the_arm_has_it_on_the_joints_that_have_it() {
    let (_dir, urdf) = write(&arm(0.2, false), "friction");
    let s = Scenario { urdf, ..Scenario::default() };
    let causes = Causes::of_scenario(&s).unwrap();
    assert_eq!(causes.friction, vec![("joint2".to_string(), 0.2)]);
    let why = diagnosis(causes);
    assert!(why.contains("dry friction on 'joint2'") && !why.contains("'joint1'"), "{why}");
    // The shipped three_link: its joints' friction read off the text by hand.
    let path = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/arms/three_link.urdf"));
    let text = std::fs::read_to_string(&path).unwrap();
    let written: Vec<f64> = text.split("friction=\"").skip(1).map(|t| t[..t.find('"').unwrap()].parse().unwrap()).collect();
    let causes = Causes::of_scenario(&Scenario { urdf: path, ..Scenario::default() }).unwrap();
    let found: Vec<f64> = causes.friction.iter().map(|f| f.1).collect();
    assert_eq!(found, written.into_iter().filter(|f| *f > 0.0).collect::<Vec<_>>(), "{causes:?}");
}

#[test]
fn a_reference_near_a_limit_is_named_for_its_joint_only() {
    // Joint 1's sine reaches 0.98 of its limit 1 (0.02 from it); joint 2's stays at 0.5 (0.5 away).
    let reference = Reference::Sines(Sines {
        center: Some(PerJoint::all(0.0)),
        amplitude: Some(PerJoint::each(vec![0.98, 0.5])),
        omega: Some(PerJoint::all(2.0)),
        phase: Some(PerJoint::all(0.0)),
    });
    let (_dir, urdf) = write(&arm(0.0, false), "limit");
    let s = Scenario { urdf, reference: Some(reference), duration: 2.0, ..Scenario::default() };
    let causes = Causes::of_scenario(&s).unwrap();
    assert_eq!(causes.near_limit.len(), 1, "{causes:?}");
    assert_eq!(causes.near_limit[0].0, "joint1");
    assert!((causes.near_limit[0].1 - 0.02).abs() < 1e-3, "{causes:?}");
    let why = diagnosis(causes);
    assert!(why.contains("'joint1'") && why.contains("position limit") && !why.contains("friction"), "{why}");
}
