//! Grippers are not arm joints by default, and a tree that branches into arms names them
//! (issue 22, items 2 and 3; this replaces issue 20's refusal of a hand with two moving
//! fingers). Where the leaves diverge only in short branches (at most 2 movable joints each,
//! fewer than the trunk), the default chain is the trunk, its tip a tool frame on it, and the
//! branches' joints are locked (0, or the nearer limit) with a notice naming them. Descriptions
//! written here, and the shipped Panda hand.

mod common;

use armlab::chain::{Chain, ChainChoice, ChainError, LockedJoint, WeldReason};
use armlab::dynamics::{crba, Data, Model};
use common::serial_arm as arm;

const FINGER: &str = r#"<inertial><origin xyz="0 0 0.02"/><mass value="0.05"/><inertia ixx="1e-5" ixy="2e-7" ixz="0" iyy="1e-5" iyz="0" izz="5e-6"/></inertial>"#;

/// A hand on `link4` with two prismatic fingers: the left's range holds 0, the right's is
/// [0.01, 0.04] (0 outside: locked at its nearer limit 0.01); a TCP frame on the hand.
fn two_fingers(left: &str, right: &str) -> String {
    arm(
        4,
        &format!(
            r#"  <link name="hand"><inertial><mass value="0.6"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial></link>
  <joint name="hand_joint" type="fixed"><parent link="link4"/><child link="hand"/><origin xyz="0 0 0.1"/></joint>
  <link name="hand_tcp"/>
  <joint name="tcp_joint" type="fixed"><parent link="hand"/><child link="hand_tcp"/><origin xyz="0 0 0.1"/></joint>
  <link name="left_finger">{FINGER}</link>
  {left}
  <link name="right_finger">{FINGER}</link>
  {right}
"#
        ),
    )
}

const LEFT: &str = r#"<joint name="left_finger_joint" type="prismatic"><parent link="hand"/><child link="left_finger"/><origin xyz="0 0.01 0.05"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/></joint>"#;
const RIGHT: &str = r#"<joint name="right_finger_joint" type="prismatic"><parent link="hand"/><child link="right_finger"/><origin xyz="0 -0.01 0.05"/><axis xyz="0 -1 0"/><limit lower="0.01" upper="0.04" effort="20" velocity="0.2"/></joint>"#;

fn mass_matrix(c: &Chain, q: &[f64]) -> nalgebra::DMatrix<f64> {
    let model = Model::from_chain(c);
    let mut data = Data::new(&model);
    crba(&model, &mut data, q).clone()
}

/// The branch joints written by hand as fixed joints at their lock values (an independent
/// description of the welded gripper): the same trunk must have the same M.
fn fixed_at(joint: &str, xyz: &str) -> String {
    let (head, child) = joint.split_once("<child link=\"").map(|(a, b)| (a, b.split('"').next().unwrap_or(""))).unwrap();
    let parent = head.split("<parent link=\"").nth(1).and_then(|p| p.split('"').next()).unwrap_or("");
    let jname = joint.split("name=\"").nth(1).and_then(|p| p.split('"').next()).unwrap_or("");
    format!(r#"<joint name="{jname}" type="fixed"><parent link="{parent}"/><child link="{child}"/><origin xyz="{xyz}"/></joint>"#)
}

fn assert_same_m(a: &Chain, b: &Chain) {
    for q in [[0.0, 0.0, 0.0, 0.0], [0.3, -0.7, 1.1, 0.4], [-1.2, 0.5, -0.3, 2.0]] {
        let (ma, mb) = (mass_matrix(a, &q), mass_matrix(b, &q));
        assert!((&ma - &mb).amax() < 1e-12, "q {q:?}: {ma} vs {mb}");
    }
}

#[test]
fn two_prismatic_fingers_default_to_the_trunk_with_the_fingers_locked() {
    let c = Chain::from_urdf_str(&two_fingers(LEFT, RIGHT), "hand.urdf", None, &[]).unwrap();
    assert_eq!(c.joint_names(), ["joint1", "joint2", "joint3", "joint4"]);
    assert_eq!(c.tip, "hand_tcp");
    assert_eq!(
        c.locked,
        [
            LockedJoint { joint: "left_finger_joint".into(), value: 0.0, reason: WeldReason::GripperBranch },
            LockedJoint { joint: "right_finger_joint".into(), value: 0.01, reason: WeldReason::GripperBranch },
        ]
    );
    let n = c.tip_choice.as_deref().expect("the default chain's notice");
    assert!(c.notices.iter().any(|x| x == n), "the notice is among the chain's notices");
    for word in ["default chain", "tip 'hand_tcp'", "'left_finger_joint' at 0", "'right_finger_joint' at 0.01", "gripper", "--tip"] {
        assert!(n.contains(word), "the notice lacks {word}: {n}");
    }
    // Independent: the fingers written as fixed joints at 0 and at 0.01 m along their axes
    // (right: axis -y, origin y -0.01 - 0.01).
    let by_hand = Chain::from_urdf_str(&two_fingers(&fixed_at(LEFT, "0 0.01 0.05"), &fixed_at(RIGHT, "0 -0.02 0.05")), "fixed.urdf", None, &[]).unwrap();
    assert_eq!(by_hand.joint_names(), c.joint_names());
    assert_same_m(&c, &by_hand);
    // At 0 the right finger would be another arm: a different M (the lock value matters).
    let at0 = Chain::from_urdf_str(&two_fingers(&fixed_at(LEFT, "0 0.01 0.05"), &fixed_at(RIGHT, "0 -0.01 0.05")), "fixed0.urdf", None, &[]).unwrap();
    assert!((mass_matrix(&c, &[0.3, -0.7, 1.1, 0.4]) - mass_matrix(&at0, &[0.3, -0.7, 1.1, 0.4])).amax() > 1e-9);

    // --tip into a finger still works: five joints, the other finger welded off the chain.
    let f = Chain::from_urdf_str(&two_fingers(LEFT, RIGHT), "hand.urdf", Some("left_finger"), &[]).unwrap();
    assert_eq!(f.joint_names(), ["joint1", "joint2", "joint3", "joint4", "left_finger_joint"]);
    assert_eq!(f.locked, [LockedJoint { joint: "right_finger_joint".into(), value: 0.01, reason: WeldReason::OffChain }]);
    assert!(f.tip_choice.is_none());
    // --lock gives a finger another value, and says so.
    let l = Chain::from_urdf_str(&two_fingers(LEFT, RIGHT), "hand.urdf", None, &[("left_finger_joint".into(), 0.03)]).unwrap();
    assert_eq!(l.locked[0], LockedJoint { joint: "left_finger_joint".into(), value: 0.03, reason: WeldReason::Lock });
}

#[test]
fn one_revolute_jaw_beside_a_tool_frame_defaults_to_the_trunk() {
    let jaw = r#"<joint name="jaw_joint" type="revolute"><parent link="gripper"/><child link="jaw"/><origin xyz="0.02 0 0.03"/><axis xyz="1 0 0"/><limit lower="-0.2" upper="1.2" effort="3" velocity="2"/></joint>"#;
    let hand = |jaw: &str, tcp: &str| {
        arm(
            5,
            &format!(
                r#"  <link name="gripper"><inertial><origin xyz="0 0 0.02"/><mass value="0.1"/><inertia ixx="3e-5" ixy="1e-6" ixz="2e-6" iyy="4e-5" iyz="0" izz="2e-5"/></inertial></link>
  <joint name="gripper_joint" type="fixed"><parent link="link5"/><child link="gripper"/><origin xyz="0 0 0.05"/></joint>
  <link name="jaw">{FINGER}</link>
  {jaw}
  <link name="{tcp}"/>
  <joint name="tcp_joint" type="fixed"><parent link="gripper"/><child link="{tcp}"/><origin xyz="0 0 0.08"/></joint>
"#
            ),
        )
    };
    let c = Chain::from_urdf_str(&hand(jaw, "gripper_tcp"), "jaw.urdf", None, &[]).unwrap();
    assert_eq!(c.dof(), 5);
    assert_eq!(c.tip, "gripper_tcp");
    assert_eq!(c.locked, [LockedJoint { joint: "jaw_joint".into(), value: 0.0, reason: WeldReason::GripperBranch }]);
    let n = c.tip_choice.as_deref().expect("notice");
    assert!(n.contains("'jaw_joint' at 0") && n.contains("tip 'gripper_tcp'"), "{n}");
    let by_hand = Chain::from_urdf_str(&hand(&fixed_at(jaw, "0.02 0 0.03"), "gripper_tcp"), "fixed.urdf", None, &[]).unwrap();
    assert_eq!(by_hand.dof(), 5);
    for q in [[0.1, 0.2, -0.3, 0.4, 0.5], [-1.0, 1.0, 0.7, -0.2, 2.5]] {
        assert!((mass_matrix(&c, &q) - mass_matrix(&by_hand, &q)).amax() < 1e-12);
    }
    // Without the tool frame the jaw is still read as one by its name (the next test); a
    // single branch with neither is read as the arm's last joint (a wrist and a jaw look the
    // same without them).
    let wrist = jaw.replace("jaw_joint", "wrist_roll").replace("\"jaw\"", "\"flange\"");
    let plain = Chain::from_urdf_str(&hand(&wrist, "camera_link").replace("<link name=\"jaw\">", "<link name=\"flange\">"), "plain.urdf", None, &[]).unwrap();
    assert_eq!(plain.dof(), 6);
    assert_eq!(plain.tip, "flange");
    assert!(plain.locked.is_empty(), "{:?}", plain.locked);
}

/// A hobby arm's gripper (as on 5-joint desktop arms): the fixed jaw is the wrist's own link,
/// so the moving jaw is the tree's only leaf, with no tool frame. The default tip used to be
/// the moving jaw, so the reference opened and closed the gripper (issue 22).
fn lone_jaw(joint: &str, child: &str, beyond: &str) -> String {
    arm(
        5,
        &format!(
            r#"  <link name="Fixed_Jaw"><inertial><origin xyz="0 0 0.03"/><mass value="0.08"/><inertia ixx="2e-5" ixy="1e-6" ixz="0" iyy="2.5e-5" iyz="0" izz="1.5e-5"/></inertial></link>
  <joint name="wrist_mount" type="fixed"><parent link="link5"/><child link="Fixed_Jaw"/><origin xyz="0 0 0.05"/></joint>
  <link name="{child}">{FINGER}</link>
  <joint name="{joint}" type="revolute"><parent link="Fixed_Jaw"/><child link="{child}"/><origin xyz="0.02 0 0.04"/><axis xyz="0 1 0"/><limit lower="-0.2" upper="1.7" effort="3" velocity="2"/></joint>
{beyond}"#
        ),
    )
}

#[test]
fn a_lone_jaw_named_as_one_defaults_to_the_trunk() {
    let c = Chain::from_urdf_str(&lone_jaw("Jaw", "Moving_Jaw", ""), "so_arm.urdf", None, &[]).unwrap();
    assert_eq!(c.joint_names(), ["joint1", "joint2", "joint3", "joint4", "joint5"]);
    assert_eq!(c.tip, "Fixed_Jaw", "the link the jaw leaves from");
    assert_eq!(c.locked, [LockedJoint { joint: "Jaw".into(), value: 0.0, reason: WeldReason::GripperBranch }]);
    let n = c.tip_choice.as_deref().expect("notice");
    assert!(n.contains("'Jaw' is named as a gripper part ('jaw')") && n.contains("'Jaw' at 0") && n.contains("--tip LINK"), "{n}");
    // The same arm with the jaw written as a fixed joint at 0: the same M.
    let jaw = r#"<joint name="Jaw" type="revolute"><parent link="Fixed_Jaw"/><child link="Moving_Jaw"/><origin xyz="0.02 0 0.04"/>"#;
    let by_hand = lone_jaw("Jaw", "Moving_Jaw", "").replace(jaw, r#"<joint name="Jaw" type="fixed"><parent link="Fixed_Jaw"/><child link="Moving_Jaw"/><origin xyz="0.02 0 0.04"/>"#);
    let by_hand = Chain::from_urdf_str(&by_hand, "fixed.urdf", None, &[]).unwrap();
    assert_eq!(by_hand.dof(), 5);
    for q in [[0.1, 0.2, -0.3, 0.4, 0.5], [-1.0, 1.0, 0.7, -0.2, 2.5]] {
        assert!((mass_matrix(&c, &q) - mass_matrix(&by_hand, &q)).amax() < 1e-12);
    }
    // A jaw word in the moved link's name is enough ("finger_link" under "joint6"); a joint
    // named "gripper" too. A moved link named "gripper_link" is not: a wrist joint moves the
    // gripper's body as often as a jaw.
    let g = Chain::from_urdf_str(&lone_jaw("joint6", "finger_link", ""), "g.urdf", None, &[]).unwrap();
    assert_eq!((g.dof(), g.tip.as_str()), (5, "Fixed_Jaw"));
    let g = Chain::from_urdf_str(&lone_jaw("gripper", "moving_part", ""), "g.urdf", None, &[]).unwrap();
    assert_eq!((g.dof(), g.tip.as_str()), (5, "Fixed_Jaw"));
    assert!(g.tip_choice.as_deref().unwrap().contains("'gripper' is named as a gripper part ('grip')"));
    let body = Chain::from_urdf_str(&lone_jaw("joint6", "gripper_link", ""), "g.urdf", None, &[]).unwrap();
    assert_eq!((body.dof(), body.tip.as_str()), (6, "gripper_link"));
    // A fixed frame on the hand not named as a tool frame is the tip when it is the body's
    // only leaf (as `gripper_frame_link` on a real hobby arm).
    let frame = r#"  <link name="gripper_frame"/>
  <joint name="frame_joint" type="fixed"><parent link="Fixed_Jaw"/><child link="gripper_frame"/><origin xyz="0 0 0.09"/></joint>
"#;
    let f = Chain::from_urdf_str(&lone_jaw("Jaw", "Moving_Jaw", frame), "so_arm.urdf", None, &[]).unwrap();
    assert_eq!((f.dof(), f.tip.as_str()), (5, "gripper_frame"));
    // --tip into the jaw still controls it.
    let t = Chain::from_urdf_str(&lone_jaw("Jaw", "Moving_Jaw", ""), "so_arm.urdf", Some("Moving_Jaw"), &[]).unwrap();
    assert_eq!(t.dof(), 6);
    assert!(t.locked.is_empty());
    // A tool frame beyond the named joint means the joint carries the tool: an arm joint.
    let tool = r#"  <link name="tool0"/>
  <joint name="tool_joint" type="fixed"><parent link="gripper_link"/><child link="tool0"/><origin xyz="0 0 0.05"/></joint>
"#;
    let w = Chain::from_urdf_str(&lone_jaw("gripper_joint", "gripper_link", tool), "w.urdf", None, &[]).unwrap();
    assert_eq!((w.dof(), w.tip.as_str()), (6, "tool0"));
    let named = Chain::from_urdf_str(&lone_jaw("gripper_joint", "gripper_link", ""), "w.urdf", None, &[]).unwrap();
    assert_eq!(named.dof(), 5, "the same joint without the tool frame is a jaw");
    // A wrist's motion or a mount in the name keeps a joint an arm joint, with no tool frame.
    for (joint, link) in [("gripper_roll", "gripper_link"), ("wrist_3_to_gripper", "flange_link"), ("joint6", "finger_mount_link")] {
        let c = Chain::from_urdf_str(&lone_jaw(joint, link, ""), "w.urdf", None, &[]).unwrap();
        assert_eq!((c.dof(), c.tip.as_str()), (6, link), "{joint} -> {link}");
    }
    // Only a branch of one movable joint is a jaw: of `gripper_joint1` then `gripper_joint2`
    // (moving the jaw), the first stays an arm joint and the second is the jaw.
    let two = r#"  <link name="jaw_2">{FINGER}</link>
  <joint name="gripper_joint2" type="revolute"><parent link="link_a"/><child link="jaw_2"/><origin xyz="0 0 0.02"/><axis xyz="0 1 0"/><limit lower="-0.2" upper="1.7" effort="3" velocity="2"/></joint>
"#
    .replace("{FINGER}", FINGER);
    let c = Chain::from_urdf_str(&lone_jaw("gripper_joint1", "link_a", &two), "two.urdf", None, &[]).unwrap();
    assert_eq!(c.joint_names()[5], "gripper_joint1");
    assert_eq!(c.locked, [LockedJoint { joint: "gripper_joint2".into(), value: 0.0, reason: WeldReason::GripperBranch }]);
}

#[test]
fn a_two_arm_tree_lists_both_arms_with_their_tips_and_joints() {
    let inertial = r#"<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;
    let mut s = String::from("<robot name=\"two\">\n  <link name=\"base\"/>\n  <link name=\"torso\">");
    s += inertial;
    s += "</link>\n  <joint name=\"torso_joint\" type=\"fixed\"><parent link=\"base\"/><child link=\"torso\"/></joint>\n";
    for side in ["left", "right"] {
        let mut parent = "torso".to_string();
        for i in 1..=3 {
            s += &format!("  <link name=\"{side}_l{i}\">{inertial}</link>\n  <joint name=\"{side}_j{i}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"{side}_l{i}\"/><origin xyz=\"0 0.2 0.1\"/><axis xyz=\"0 1 0\"/><limit lower=\"-2\" upper=\"2\" effort=\"10\" velocity=\"1\"/></joint>\n");
            parent = format!("{side}_l{i}");
        }
        s += &format!("  <link name=\"{side}_gripper\"/>\n  <joint name=\"{side}_g\" type=\"fixed\"><parent link=\"{parent}\"/><child link=\"{side}_gripper\"/></joint>\n");
    }
    // A head with one joint: no arm.
    s += &format!("  <link name=\"head\">{inertial}</link>\n  <joint name=\"head_pan\" type=\"revolute\"><parent link=\"torso\"/><child link=\"head\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n</robot>\n");
    let e = Chain::from_urdf_str(&s, "two.urdf", None, &[]).unwrap_err();
    let ChainError::AmbiguousTip { at, candidates, chains, .. } = &e else { panic!("expected the arms' error, got {e:?}") };
    assert_eq!(at, "torso");
    assert_eq!(candidates, &["left_gripper", "right_gripper"]);
    assert_eq!(chains[0], ["left_j1", "left_j2", "left_j3"]);
    assert_eq!(chains[1], ["right_j1", "right_j2", "right_j3"]);
    let msg = e.to_string();
    assert!(msg.contains("branches into 2 arms at link 'torso'"), "{msg}");
    assert!(msg.contains("left_gripper through left_j1, left_j2, left_j3; right_gripper through right_j1, right_j2, right_j3"), "{msg}");
    assert!(msg.contains("--tip"), "{msg}");
    // --tip left_gripper: the right arm and the head are welded, and listed.
    let c = Chain::from_urdf_str(&s, "two.urdf", Some("left_gripper"), &[]).unwrap();
    assert_eq!(c.joint_names(), ["left_j1", "left_j2", "left_j3"]);
    assert_eq!(
        ChainChoice::of(&c).header_line(),
        "chain: root 'base', tip 'left_gripper'; welded joints: right_j1 = 0 (off the chain), head_pan = 0 (off the chain), right_j2 = 0 (off the chain), right_j3 = 0 (off the chain)"
    );
}

#[test]
fn the_shipped_panda_hand_defaults_to_the_seven_arm_joints_and_its_tcp() {
    let c = Chain::from_file(common::urdf_path("arms/panda_hand.urdf"), None, &[]).unwrap();
    assert_eq!(c.joint_names(), (1..=7).map(|i| format!("panda_joint{i}")).collect::<Vec<_>>());
    assert_eq!(c.tip, "panda_hand_tcp");
    assert_eq!(
        c.locked,
        [
            LockedJoint { joint: "panda_finger_joint1".into(), value: 0.0, reason: WeldReason::GripperBranch },
            LockedJoint { joint: "panda_finger_joint2".into(), value: 0.0, reason: WeldReason::GripperBranch },
        ]
    );
    // The same chain as the one named by hand (issue 20's --tip panda_hand_tcp).
    let named = Chain::from_file(common::urdf_path("arms/panda_hand.urdf"), Some("panda_hand_tcp"), &[]).unwrap();
    assert_eq!((&named.joints, &named.base, &named.welded), (&c.joints, &c.base, &c.welded));
}

/// A finger robot (issue 32, item 3): three revolute joints, every joint and link named
/// `finger_*`. Its last joint used to be read as a lone jaw and locked, so the default chain
/// had 2 of its 3 joints. A chain whose joints would all be jaws is the arm itself.
fn finger_robot(first_joint: &str, first_link: &str) -> String {
    let link = |name: &str| format!(r#"<link name="{name}">{FINGER}</link>"#);
    let joint = |name: &str, parent: &str, child: &str| {
        format!(r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><origin xyz="0 0 0.04"/><axis xyz="0 1 0"/><limit lower="-0.3" upper="1.6" effort="1" velocity="3"/></joint>"#)
    };
    format!(
        r#"<robot name="finger"><link name="palm"/>{}{}{}{}{}{}</robot>"#,
        link(first_link),
        joint(first_joint, "palm", first_link),
        link("finger_middle"),
        joint("finger_joint_2", first_link, "finger_middle"),
        link("finger_distal"),
        joint("finger_joint_3", "finger_middle", "finger_distal"),
    )
}

#[test]
fn a_finger_robot_whose_joints_are_all_named_as_a_grippers_is_the_chain_itself() {
    let c = Chain::from_urdf_str(&finger_robot("finger_joint_1", "finger_proximal"), "finger.urdf", None, &[]).unwrap();
    assert_eq!(c.joint_names(), ["finger_joint_1", "finger_joint_2", "finger_joint_3"]);
    assert_eq!(c.tip, "finger_distal");
    assert!(c.locked.is_empty(), "{:?}", c.locked);
    assert!(c.tip_choice.is_none(), "{:?}", c.tip_choice);
    // The moved link's name is enough ("base_joint" moving "finger_proximal"). One trunk joint
    // not named as a gripper's at all ("base_joint" moving "base_link"): the last joint is a
    // lone jaw again, locked at 0, as on the hobby arm above.
    let c = Chain::from_urdf_str(&finger_robot("base_joint", "finger_proximal"), "finger.urdf", None, &[]).unwrap();
    assert_eq!(c.dof(), 3);
    let c = Chain::from_urdf_str(&finger_robot("base_joint", "base_link"), "finger.urdf", None, &[]).unwrap();
    assert_eq!(c.joint_names(), ["base_joint", "finger_joint_2"]);
    assert_eq!(c.locked, [LockedJoint { joint: "finger_joint_3".into(), value: 0.0, reason: WeldReason::GripperBranch }]);
}

/// A humanoid (issue 32, item 3): legs from the pelvis, a waist joint to the torso, and on the
/// torso two arms, each with a two-finger gripper and a TCP frame, and a two-joint head.
/// `bad` is the inertial of the right arm's first link.
fn humanoid(bad: &str) -> String {
    let inertial = r#"<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;
    let joint = |name: &str, parent: &str, child: &str| {
        format!("  <joint name=\"{name}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"{child}\"/><origin xyz=\"0 0.1 0.2\"/><axis xyz=\"0 1 0\"/><limit lower=\"-2\" upper=\"2\" effort=\"50\" velocity=\"1\"/></joint>\n")
    };
    let link = |name: &str, inertial: &str| format!("  <link name=\"{name}\">{inertial}</link>\n");
    let fixed = |name: &str, parent: &str, child: &str| format!("  <link name=\"{child}\"/>\n  <joint name=\"{name}\" type=\"fixed\"><parent link=\"{parent}\"/><child link=\"{child}\"/><origin xyz=\"0 0 0.05\"/></joint>\n");
    let mut s = String::from("<robot name=\"humanoid\">\n");
    s += &link("pelvis", inertial);
    for side in ["l", "r"] {
        let mut parent = "pelvis".to_string();
        for i in 1..=3 {
            s += &link(&format!("{side}_leg{i}"), inertial);
            s += &joint(&format!("{side}_leg_j{i}"), &parent, &format!("{side}_leg{i}"));
            parent = format!("{side}_leg{i}");
        }
        s += &fixed(&format!("{side}_ankle"), &parent, &format!("{side}_foot"));
    }
    s += &link("torso", inertial);
    s += &joint("waist", "pelvis", "torso");
    for side in ["l", "r"] {
        let mut parent = "torso".to_string();
        for i in 1..=3 {
            let first_bad = side == "r" && i == 1;
            s += &link(&format!("{side}_arm{i}"), if first_bad { bad } else { inertial });
            s += &joint(&format!("{side}_arm_j{i}"), &parent, &format!("{side}_arm{i}"));
            parent = format!("{side}_arm{i}");
        }
        s += &link(&format!("{side}_hand"), inertial);
        s += &format!("  <joint name=\"{side}_wrist_mount\" type=\"fixed\"><parent link=\"{parent}\"/><child link=\"{side}_hand\"/></joint>\n");
        s += &fixed(&format!("{side}_tcp_joint"), &format!("{side}_hand"), &format!("{side}_gripper"));
        for f in ["a", "b"] {
            s += &format!("  <link name=\"{side}_finger_{f}\">{FINGER}</link>\n  <joint name=\"{side}_finger_{f}_joint\" type=\"prismatic\"><parent link=\"{side}_hand\"/><child link=\"{side}_finger_{f}\"/><axis xyz=\"0 1 0\"/><limit lower=\"0\" upper=\"0.04\" effort=\"20\" velocity=\"0.2\"/></joint>\n");
        }
    }
    s += &link("neck", inertial);
    s += &joint("neck_pan", "torso", "neck");
    s += &link("head", inertial);
    s += &joint("neck_tilt", "neck", "head");
    s + "</robot>\n"
}

const GOOD: &str = r#"<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;
/// 1 + 1 < 3: no rigid body's inertia.
const BAD: &str = r#"<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.03"/></inertial>"#;

#[test]
fn a_humanoids_ambiguous_tip_lists_every_arm_each_ending_before_its_gripper() {
    let e = Chain::from_urdf_str(&humanoid(GOOD), "humanoid.urdf", None, &[]).unwrap_err();
    let ChainError::AmbiguousTip { at, candidates, chains, .. } = &e else { panic!("expected the arms' error, got {e:?}") };
    assert_eq!(at, "pelvis");
    // Both legs, and below the waist both arms (to the hand a gripper's fingers leave, its
    // frame `*_gripper` not named as a tool frame; not into a finger) and the head.
    assert_eq!(candidates, &["l_foot", "r_foot", "l_hand", "r_hand", "head"]);
    assert_eq!(chains[2], ["waist", "l_arm_j1", "l_arm_j2", "l_arm_j3"]);
    assert_eq!(chains[3], ["waist", "r_arm_j1", "r_arm_j2", "r_arm_j3"]);
    assert_eq!(chains[4], ["waist", "neck_pan", "neck_tilt"]);
    assert_eq!(chains[0], ["l_leg_j1", "l_leg_j2", "l_leg_j3"]);
    // Each candidate is a tip the user can name: its chain is the one listed.
    for (tip, chain) in candidates.iter().zip(chains) {
        let c = Chain::from_urdf_str(&humanoid(GOOD), "humanoid.urdf", Some(tip), &[]).unwrap();
        assert_eq!(&c.joint_names(), chain, "--tip {tip}");
    }
}

#[test]
fn a_bad_inertia_on_another_arm_of_a_moving_torso_is_refused_with_the_root_that_accepts_it() {
    let e = Chain::from_urdf_str(&humanoid(BAD), "humanoid.urdf", Some("l_gripper"), &[]).unwrap_err().to_string();
    for part in ["link 'r_arm1' <inertial>", "triangle inequality", "link 'r_arm1' is off the chain, welded to the moving body of joint 'waist'", "--root torso", "3 movable joint(s) from there to tip 'l_gripper'", "accepted with a warning"] {
        assert!(e.contains(part), "{part:?} not in: {e}");
    }
    // As it says: from the torso, the right arm is part of the fixed base, and a warning.
    let c = armlab::chain::Chain::from_urdf_str_rooted(&humanoid(BAD), "humanoid.urdf", Some("torso"), Some("l_gripper"), &[]).unwrap();
    assert_eq!(c.joint_names(), ["l_arm_j1", "l_arm_j2", "l_arm_j3"]);
    assert!(c.warnings.len() == 1 && c.warnings[0].contains("link 'r_arm1'") && c.warnings[0].contains("welded to the fixed base"), "{:?}", c.warnings);
    // A camera of no rigid body's inertia fixed on the left arm's first link (a chain body):
    // refused, with no --root (one would cut joints off the chain), naming the joint it moves with.
    let camera = format!("  <link name=\"camera\">{BAD}</link>\n  <joint name=\"camera_mount\" type=\"fixed\"><parent link=\"l_arm1\"/><child link=\"camera\"/></joint>\n</robot>");
    let e = Chain::from_urdf_str(&humanoid(GOOD).replace("</robot>", &camera), "humanoid.urdf", Some("l_gripper"), &[]).unwrap_err().to_string();
    assert!(e.contains("link 'camera' is welded to the moving body of joint 'l_arm_j1'") && !e.contains("--root"), "{e}");
    // On the arm's own chain (--tip r_gripper) the link is a chain body: refused, with no root to suggest.
    let e = Chain::from_urdf_str(&humanoid(BAD), "humanoid.urdf", Some("r_gripper"), &[]).unwrap_err().to_string();
    assert!(e.contains("triangle inequality") && !e.contains("--root"), "{e}");
}

/// `<mimic>` (issue 32, item 3): the notice says what armlab does with each mimic joint, not
/// that all are "treated as an independent joint": a fixed joint's mimic moves nothing, a chain
/// joint is actuated on its own, a welded joint sits at its weld value (and the notice gives
/// the mimic rule's value, multiplier * followed + offset, where it differs).
#[test]
fn each_mimic_joint_is_said_to_be_fixed_actuated_alone_or_welded() {
    let gripper = r#"  <link name="hand"><inertial><mass value="0.6"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial></link>
  <joint name="hand_joint" type="fixed"><parent link="link3"/><child link="hand"/><origin xyz="0 0 0.1"/><mimic joint="joint1"/></joint>
  <link name="hand_tcp"/>
  <joint name="tcp_joint" type="fixed"><parent link="hand"/><child link="hand_tcp"/><origin xyz="0 0 0.1"/></joint>
  <link name="finger_a">FINGER</link>
  <joint name="finger_a_joint" type="prismatic"><parent link="hand"/><child link="finger_a"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/></joint>
  <link name="finger_b">FINGER</link>
  <joint name="finger_b_joint" type="prismatic"><parent link="hand"/><child link="finger_b"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/><mimic joint="finger_a_joint" multiplier="-1" offset="0.01"/></joint>
"#
    .replace("FINGER", FINGER);
    let text = arm(3, &gripper).replacen(r#"<joint name="joint3" type="revolute">"#, r#"<joint name="joint3" type="revolute"><mimic joint="joint2" multiplier="2"/>"#, 1);
    let c = Chain::from_urdf_str(&text, "mimic.urdf", None, &[]).unwrap();
    assert_eq!(c.joint_names(), ["joint1", "joint2", "joint3"]);
    let n = c.notices.iter().find(|n| n.contains("<mimic>")).unwrap_or_else(|| panic!("no mimic notice: {:?}", c.notices));
    for part in [
        "'hand_joint' (follows 'joint1') is a fixed joint: its <mimic> moves nothing",
        "'joint3' (follows 'joint2') is a chain joint, actuated on its own: armlab does not couple it to 'joint2'",
        // finger_a welded at 0 (its range holds 0): -1 * 0 + 0.01.
        "'finger_b_joint' (follows 'finger_a_joint') is welded at 0; its <mimic> would put it at 0.01 (--lock finger_b_joint=0.01 for that)",
    ] {
        assert!(n.contains(part), "{part:?} not in: {n}");
    }
    assert!(!n.contains("independent"), "{n}");
    // Locked as the rule says: the notice says they agree.
    let c = Chain::from_urdf_str(&text, "mimic.urdf", None, &[("finger_a_joint".into(), 0.005), ("finger_b_joint".into(), 0.005)]).unwrap();
    let n = c.notices.iter().find(|n| n.contains("<mimic>")).unwrap();
    assert!(n.contains("'finger_b_joint' (follows 'finger_a_joint') is welded at 0.005, the value its <mimic> gives too"), "{n}");
}
