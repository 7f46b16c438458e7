//! The default tip (issue 20, item 2): leaves that tie behind the same movable joints (fixed
//! frames on one wrist) are no ambiguity: the tip is the one named most like a tool frame
//! (`tool0`, then `*_tcp`, then `ee*` / `*_ee*`, then `*end_effector*`), else the first in
//! document order, with a notice naming the others and `--tip`; the chain is the same whichever
//! leaf is named. Leaves behind different short branches (a hand with two moving fingers) are
//! a gripper since issue 22 (tests/chain_gripper.rs), no longer refused. Descriptions written
//! here.

mod common;

use armlab::arm::Arm;
use armlab::chain::{Chain, ChainError, WeldReason};
use armlab::inspect::{run as inspect, InspectArgs};
use armlab::scenario::{ControllerKind, Scenario};
use armlab::Experiment;

/// A six-joint arm (`link0` .. `link6`, joints `joint1` .. `joint6` about z, y, y, y, z, y),
/// then each `(leaf, parent)` as a massless frame on a fixed joint, in that document order.
fn six_joint_arm(leaves: &[(&str, &str)]) -> String {
    let inertial = r#"<inertial><origin xyz="0 0 0.1"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;
    let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"six\">\n  <link name=\"link0\"/>\n");
    for i in 1..=6 {
        let axis = if i == 1 || i == 5 { "0 0 1" } else { "0 1 0" };
        s += &format!(
            "  <link name=\"link{i}\">{inertial}</link>\n  <joint name=\"joint{i}\" type=\"revolute\"><parent link=\"link{}\"/><child link=\"link{i}\"/><origin xyz=\"0 0 0.2\"/><axis xyz=\"{axis}\"/><limit lower=\"-3\" upper=\"3\" effort=\"50\" velocity=\"3\"/></joint>\n",
            i - 1
        );
    }
    for (k, (leaf, parent)) in leaves.iter().enumerate() {
        s += &format!("  <link name=\"{leaf}\"/>\n  <joint name=\"fixed{k}\" type=\"fixed\"><parent link=\"{parent}\"/><child link=\"{leaf}\"/><origin xyz=\"0 0.0{k} 0.1\"/></joint>\n");
    }
    s + "</robot>\n"
}

fn load(text: &str, tip: Option<&str>) -> Result<Chain, ChainError> {
    Chain::from_urdf_str(text, "arm.urdf", tip, &[])
}

/// The one notice about the tip, which must name every leaf and `--tip`.
fn tip_notice<'a>(c: &'a Chain, leaves: &[&str]) -> &'a str {
    let n: Vec<&String> = c.notices.iter().filter(|n| n.starts_with("tip '")).collect();
    assert_eq!(n.len(), 1, "{:?}", c.notices);
    for l in leaves {
        assert!(n[0].contains(l), "the notice lacks {l}: {}", n[0]);
    }
    assert!(n[0].contains("--tip"), "{}", n[0]);
    n[0]
}

#[test]
fn a_ur5_like_wrist_with_ee_link_and_tool0_picks_tool0() {
    // ee_link comes first in the document and is named ee*: tool0 outranks it.
    let t = six_joint_arm(&[("ee_link", "link6"), ("flange", "link6"), ("tool0", "flange")]);
    let c = load(&t, None).unwrap();
    assert_eq!(c.tip, "tool0");
    assert_eq!(c.dof(), 6);
    let n = tip_notice(&c, &["tool0", "ee_link"]);
    assert_eq!(c.tip_choice.as_deref(), Some(n));
    assert!(n.contains("others: ee_link") && n.contains("same 6 movable joint(s)"), "{n}");
    // The same chain (joints, bodies, welded frames) as with the tip named: only the tip differs.
    for named in ["tool0", "ee_link"] {
        let d = load(&t, Some(named)).unwrap();
        assert_eq!((&d.joints, &d.base, &d.welded), (&c.joints, &c.base, &c.welded), "--tip {named}");
        assert!(!d.notices.iter().any(|x| x.starts_with("tip '")) && d.tip_choice.is_none(), "a named tip needs no notice: {:?}", d.notices);
    }
}

#[test]
fn an_end_effector_frame_beats_two_finger_tips() {
    let t = six_joint_arm(&[("left_finger_tip", "link6"), ("right_finger_tip", "link6"), ("gripper_end_effector", "link6")]);
    let c = load(&t, None).unwrap();
    assert_eq!(c.tip, "gripper_end_effector");
    tip_notice(&c, &["left_finger_tip", "right_finger_tip", "gripper_end_effector"]);
    // Each rank of the rule over the first in document order, and case-insensitive.
    for (leaves, tip) in [
        (vec!["a_frame", "hand_TCP", "ee"], "hand_TCP"),
        (vec!["a_frame", "my_ee_frame", "end_effector"], "my_ee_frame"),
        (vec!["a_frame", "Tool0", "x_tcp"], "Tool0"),
        (vec!["zeta", "alpha"], "zeta"),
    ] {
        let pairs: Vec<(&str, &str)> = leaves.iter().map(|l| (*l, "link6")).collect();
        let c = load(&six_joint_arm(&pairs), None).unwrap_or_else(|e| panic!("{leaves:?}: {e}"));
        assert_eq!(c.tip, tip, "{leaves:?}");
    }
}

#[test]
fn two_one_joint_branches_below_a_longer_trunk_are_a_gripper_and_the_tool_frame_is_the_tip() {
    // Issue 20 refused this (two leaves behind different last joints, 6 movable joints each);
    // issue 22 reads two branches of one joint each below a 5-joint trunk as a gripper: the
    // chain is the trunk, its tip the tool frame on it, both branch joints welded at 0.
    let mut t = six_joint_arm(&[]);
    t = t.replace("</robot>\n", r#"  <link name="tool0"/><joint name="f" type="fixed"><parent link="link5"/><child link="tool0"/></joint>
  <link name="side"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="side_joint" type="revolute"><parent link="link5"/><child link="side"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="5" velocity="1"/></joint>
</robot>
"#);
    let c = load(&t, None).unwrap();
    assert_eq!(c.joint_names(), ["joint1", "joint2", "joint3", "joint4", "joint5"]);
    assert_eq!(c.tip, "tool0");
    let locked: Vec<(&str, f64, WeldReason)> = c.locked.iter().map(|l| (l.joint.as_str(), l.value, l.reason)).collect();
    assert_eq!(locked, [("joint6", 0.0, WeldReason::GripperBranch), ("side_joint", 0.0, WeldReason::GripperBranch)]);
    // Named, either branch is still a chain of six.
    for (tip, last) in [("link6", "joint6"), ("side", "side_joint")] {
        let d = load(&t, Some(tip)).unwrap();
        assert_eq!((d.dof(), d.joints[5].name.as_str()), (6, last), "--tip {tip}");
    }
}

#[test]
fn inspect_and_a_run_take_the_chosen_tip() {
    let t = six_joint_arm(&[("ee_link", "link6"), ("tool0", "link6")]);
    let (arm, path, _dir): (Arm, _, _) = common::arm_from_text(&t, "ur5_like.urdf");
    assert_eq!(arm.chain.tip, "tool0");
    let text = inspect(&InspectArgs { urdf: path.clone(), ..Default::default() }).unwrap();
    assert!(text.starts_with(&format!("armlab inspect: {} (robot 'six'): root 'link0', tip 'tool0'", path.display())), "{text}");
    assert!(text.contains("notice: tip 'tool0' chosen among leaves ee_link, tool0"), "{text}");
    let s = Scenario { urdf: path.clone(), controller: ControllerKind::Smc, duration: 0.2, ..Scenario::default() };
    let r = Experiment::from_scenario(s).run().unwrap();
    assert!(r.ok(), "{:?}", r.report.failure);
    assert_eq!(r.joint_names, (1..=6).map(|i| format!("joint{i}")).collect::<Vec<_>>());
    let w: Vec<&String> = r.report.notices.iter().filter(|w| w.contains("tip 'tool0' chosen among leaves ee_link, tool0")).collect();
    assert_eq!(w.len(), 1, "the run says which tip it tracks: {:?}", r.report.notices);
    // A notice, not a warning (issue 32, item 4): the dynamics do not depend on the choice.
    assert!(r.report.warnings.iter().all(|w| !w.contains("chosen among leaves")), "{:?}", r.report.warnings);
    std::fs::remove_dir_all(path.parent().unwrap()).ok();
}
