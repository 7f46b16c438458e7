//! One loader, one validator: every URDF is read into its chain (`armlab::chain`), the paper's
//! arm included, and `preset::paper_family` decides from that chain and the URDF whether the
//! arm is of the paper's planar two-link family.
//!
//! - Every shipped URDF loads (urdf/*.urdf, urdf/held_out/, urdf/arms/), builds its engine and
//!   steps; the ones in urdf/ and urdf/held_out/ are of the family, with the parameters their
//!   comments state.
//! - A description that no simulator would load (not XML, not a robot, a missing or
//!   disconnected link, a cycle, a non-finite number, a negative or zero moving mass, an
//!   indefinite inertia, a zero axis, duplicate names, an empty limit range, negative friction)
//!   is refused by the chain with its named error, which names the file and the element; so is
//!   what armlab does not control (a floating joint) or cannot choose for itself (two leaves
//!   tied for the tip).
//! - A valid arm outside the family (a prismatic joint, three joints, a fixed elbow, a rotated
//!   joint frame, another axis, joint 2 off link 1's x axis) loads as a chain; `paper_family`
//!   says what differs, and a run with `preset = "paper"` is refused with that reason while the
//!   `auto` preset runs it on the URDF's own defaults.

mod common;
use common::scratch::Scratch;
use armlab::arm::Arm;
use armlab::chain::{Chain, ChainError};
use armlab::preset::{paper_family, Preset};
use armlab::run::{LogOptions, Setup};
use armlab::scenario::{ControllerKind, Scenario};
use armlab::Error;
use common::{paper_text, paper_text_with, urdf_path};
use rapier3d_urdf::urdf_rs;

/// The `.urdf` files directly in `dir`.
fn urdfs_in(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.extension().is_some_and(|e| e == "urdf")).collect();
    v.sort();
    v
}

/// Builds the engine of `arm` as the paper's preset does and steps it; the state stays finite.
fn engine_steps(arm: &Arm) {
    let mut engine = common::engine(&arm.text, &arm.chain, 1e-3);
    let n = arm.dof();
    for _ in 0..10 {
        engine.step(&vec![0.0; n]);
    }
    let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
    engine.state(&mut q, &mut qd);
    assert!(q.iter().chain(&qd).all(|x| x.is_finite()), "{}: engine state {q:?} {qd:?}", arm.source);
}

#[test]
fn every_shipped_urdf_loads() {
    // The paper's family: urdf/*.urdf (effort 100 N m) and the held-out arm (150 N m).
    let family: Vec<_> = urdfs_in(&urdf_path("")).into_iter().map(|p| (p, 100.0)).chain(urdfs_in(&urdf_path("held_out")).into_iter().map(|p| (p, 150.0))).collect();
    assert!(family.len() >= 7, "expected the paper's arm, five variants and the held-out arm, found {family:?}");
    for (path, effort) in &family {
        let arm = Arm::load(path, None, &[]).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(arm.is_paper_family(), "{}: {:?}", path.display(), arm.family);
        assert_eq!(arm.joint_names(), ["joint1", "joint2"]);
        assert_eq!(arm.effort(), [*effort, *effort]);
        engine_steps(&arm);
    }
    // Any serial arm: urdf/arms (the hand's two fingers tie for the tip: its tool frame, as
    // the docs say; the mesh arm is a ROS package folder).
    let mut arms: Vec<(std::path::PathBuf, Option<&str>)> = urdfs_in(&urdf_path("arms"))
        .into_iter()
        .map(|p| {
            let tip = p.ends_with("panda_hand.urdf").then_some("panda_hand_tcp");
            (p, tip)
        })
        .collect();
    arms.push((urdf_path("arms/mesh_arm/urdf/mesh_arm.urdf"), None));
    assert!(arms.len() >= 8, "{arms:?}");
    for (path, tip) in &arms {
        let arm = Arm::load(path, *tip, &[]).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(!arm.is_paper_family(), "{}", path.display());
        engine_steps(&arm);
    }
}

#[test]
fn variants_differ_from_the_paper_arm_as_documented() {
    let load = |f: &str| common::arm(f);
    let damping = |a: &Arm| a.chain.joints.iter().map(|j| j.damping).collect::<Vec<_>>();
    let friction = |a: &Arm| a.chain.joints.iter().map(|j| j.friction).collect::<Vec<_>>();
    let paper = load("two_link.urdf");
    let p = common::closed_form_params(&paper);
    assert_eq!((p.m1, p.m2, p.l1, p.l2, p.lc1, p.lc2), (1.0, 1.0, 1.0, 1.0, 0.5, 0.5));
    assert!((p.i1 - 1.0 / 12.0).abs() < 1e-12 && (p.i2 - 1.0 / 12.0).abs() < 1e-12);
    assert_eq!((damping(&paper), friction(&paper)), (vec![0.5, 0.5], vec![0.3, 0.3]));

    let payload = common::closed_form_params(&load("two_link_payload.urdf"));
    assert!((payload.m2 - 1.5).abs() < 1e-12 && (payload.lc2 - 2.0 / 3.0).abs() < 1e-9);
    assert!((payload.l2 - 1.0).abs() < 1e-12, "the payload sphere does not lengthen the link");
    let heavy = common::closed_form_params(&load("two_link_heavy2.urdf"));
    assert!((heavy.m2 - 2.0).abs() < 1e-12 && (heavy.i2 - 2.0 / 12.0).abs() < 1e-9);
    let long = common::closed_form_params(&load("two_link_long2.urdf"));
    assert!((long.l2 - 1.3).abs() < 1e-12 && (long.lc2 - 0.65).abs() < 1e-12);
    let hf = load("two_link_high_friction.urdf");
    assert_eq!((damping(&hf), friction(&hf)), (vec![2.0, 2.0], vec![1.5, 1.5]));
    let ideal = load("two_link_ideal.urdf");
    assert_eq!((damping(&ideal), friction(&ideal)), (vec![0.0, 0.0], vec![0.0, 0.0]));
    // The held-out payload arm: rod 1 kg plus 1 kg at the tip: COM (0.5 + 1) / 2 = 0.75 m,
    // I = 1/12 + 1 (0.25)^2 + 1 (0.25)^2 = 5/24 kg m^2; effort 150 N m.
    let held = load("held_out/two_link_payload_1kg.urdf");
    let h = common::closed_form_params(&held);
    assert!((h.m2 - 2.0).abs() < 1e-12 && (h.lc2 - 0.75).abs() < 1e-12 && (h.i2 - 5.0 / 24.0).abs() < 1e-9, "{h:?}");
    assert_eq!(held.effort(), [150.0, 150.0]);
}

// ---------------------------------------------------------------- refused by the chain

/// Expects the chain to refuse `text` with an error whose message starts with the file's name
/// and contains every `needles` entry (the element and what is wrong).
fn refuse(label: &str, text: &str, needles: &[&str]) -> ChainError {
    let err = match Chain::from_urdf_str(text, label, None, &[]) {
        Ok(c) => panic!("{label}: bad URDF was accepted as a chain of {:?}", c.joint_names()),
        Err(e) => e,
    };
    let msg = err.to_string();
    assert!(msg.starts_with(&format!("{label}: ")), "{label}: message does not name the file first: {msg}");
    for n in needles {
        assert!(msg.contains(n), "{label}: message lacks {n:?}: {msg}");
    }
    err
}

fn invalid(label: &str, text: &str, needles: &[&str]) {
    let e = refuse(label, text, needles);
    assert!(matches!(e, ChainError::Invalid { .. }), "{label}: wrong kind {e:?}");
}

fn parse_error(label: &str, text: &str, needles: &[&str]) {
    let e = refuse(label, text, needles);
    assert!(matches!(e, ChainError::Parse { .. }), "{label}: wrong kind {e:?}");
}

const THIRD_LINK: &str = r#"  <link name="link3">
    <inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.08" iyz="0" izz="0.08"/></inertial>
  </link>
  <joint name="joint3" type="continuous">
    <origin xyz="1 0 0"/><parent link="link2"/><child link="link3"/><axis xyz="0 -1 0"/>
    <limit effort="100" velocity="30"/>
  </joint>
</robot>"#;

/// The paper's text without joint 2's element.
fn without_joint2() -> String {
    let t = paper_text();
    let start = t.find(r#"  <joint name="joint2""#).unwrap();
    let end = t[start..].find("</joint>").unwrap() + start + "</joint>\n".len();
    format!("{}{}", &t[..start], &t[end..])
}

#[test]
fn missing_file_is_an_error_naming_it() {
    let e = Chain::from_file("urdf/does_not_exist.urdf", None, &[]).unwrap_err();
    assert!(matches!(e, ChainError::Read { .. }), "{e:?}");
    assert!(e.to_string().starts_with("urdf/does_not_exist.urdf: "), "{e}");
    // A run reads the file first: an I/O error naming it.
    let e = Arm::load(std::path::Path::new("urdf/does_not_exist.urdf"), None, &[]).unwrap_err();
    assert!(matches!(e, Error::Io { .. }));
    assert!(e.to_string().contains("urdf/does_not_exist.urdf"), "{e}");
}

#[test]
fn not_xml_and_not_a_robot() {
    parse_error("garbage.urdf", "this is not xml at all <<<", &["no <robot>"]);
    parse_error("truncated.urdf", &paper_text()[..400], &["not a valid URDF"]);
    parse_error("html.urdf", "<html><body>hello</body></html>", &["no <robot>"]);
}

#[test]
fn broken_trees_are_refused() {
    // Joint 2 deleted: link 2 hangs from nothing (a second root).
    let e = refuse("one_joint.urdf", &without_joint2(), &["expected one root link", "base_link", "link2"]);
    assert!(matches!(e, ChainError::Roots { .. }), "{e:?}");
    // A joint to a link that does not exist.
    invalid("unknown_parent.urdf", &paper_text_with(r#"<parent link="link1"/>"#, r#"<parent link="link9"/>"#), &["joint 'joint2'", "unknown link 'link9'"]);
    // Joint 1 hangs link 1 from link 2: link 1 -> link 2 -> link 1.
    let e = refuse("cycle.urdf", &paper_text_with(r#"<parent link="base_link"/>"#, r#"<parent link="link2"/>"#), &["loop in the tree", "link1", "link2"]);
    assert!(matches!(e, ChainError::Loop { .. }), "{e:?}");
    invalid("dup_link.urdf", &paper_text_with(r#"<link name="link2">"#, r#"<link name="link1">"#), &["link 'link1'", "duplicate link name"]);
    invalid("dup_joint.urdf", &paper_text_with(r#"<joint name="joint2""#, r#"<joint name="joint1""#), &["joint 'joint1'", "duplicate joint name"]);
}

#[test]
fn joints_armlab_does_not_control_are_refused() {
    // A floating base: armlab simulates arms on a fixed base.
    invalid("floating.urdf", &paper_text_with(r#"name="joint1" type="continuous""#, r#"name="joint1" type="floating""#), &["joint 'joint1'", "floating joint on the chain"]);
    // A prismatic joint with no range stated (the paper's limit element has none: lower =
    // upper = 0) is not refused: as MuJoCo reads it, equal limits are no limit, said by name
    // (tests/urdf_limits.rs drives such joints through the engine).
    let t = paper_text_with(r#"name="joint2" type="continuous""#, r#"name="joint2" type="prismatic""#);
    let c = Chain::from_urdf_str(&t, "prismatic_no_range.urdf", None, &[]).unwrap();
    assert_eq!((c.joints[1].kind.as_str(), c.joints[1].kind.limits()), ("prismatic", None));
    assert!(c.notices.iter().any(|n| n.starts_with("joint 'joint2' has equal lower and upper limits")), "{:?}", c.notices);
}

#[test]
fn a_tie_for_the_tip_is_refused_and_a_named_tip_is_not_the_family() {
    // Both links hang from the base: two leaves, each behind one joint. Which one is the tip is
    // the user's to say.
    let t = paper_text_with(r#"<parent link="link1"/>"#, r#"<parent link="base_link"/>"#);
    let e = refuse("branching.urdf", &t, &["ambiguous tip", "link1", "link2", "--tip"]);
    assert!(matches!(e, ChainError::AmbiguousTip { .. }), "{e:?}");
    // Named, it is a one-joint chain: not the family (it runs as any one-joint arm does).
    let chain = Chain::from_urdf_str(&t, "branching.urdf", Some("link2"), &[]).unwrap();
    assert_eq!(chain.joint_names(), ["joint2"]);
    let why = paper_family(&urdf_rs::read_from_string(&t).unwrap(), &chain).unwrap_err();
    assert!(why.contains("1 joint(s), not 2"), "{why}");
}

#[test]
fn bad_inertials() {
    let no_inertial = {
        let t = paper_text();
        let start = t.find("<link name=\"link2\">").unwrap();
        let a = t[start..].find("<inertial>").unwrap() + start;
        let b = t[start..].find("</inertial>").unwrap() + start + "</inertial>".len();
        format!("{}{}", &t[..a], &t[b..])
    };
    let e = refuse("no_inertial.urdf", &no_inertial, &["link 'link2'", "joint 'joint2'", "no inertia", "0 kg"]);
    assert!(matches!(e, ChainError::MovingLinkWithoutInertia { .. }), "{e:?}");
    let e = refuse("zero_mass.urdf", &paper_text_with(r#"<mass value="1.0"/>"#, r#"<mass value="0"/>"#), &["link 'link1'", "no inertia", "0 kg"]);
    assert!(matches!(e, ChainError::MovingLinkWithoutInertia { .. }), "{e:?}");
    invalid("negative_mass.urdf", &paper_text_with(r#"<mass value="1.0"/>"#, r#"<mass value="-2"/>"#), &["link 'link1' <inertial>", "negative mass", "-2 kg"]);
    invalid("not_pd.urdf", &paper_text_with(r#"ixx="0.0001" ixy="0""#, r#"ixx="0.0001" ixy="5""#), &["link 'link1' <inertial>", "not positive semi-definite"]);
}

#[test]
fn non_finite_numbers_are_refused() {
    invalid("nan_mass.urdf", &paper_text_with(r#"<mass value="1.0"/>"#, r#"<mass value="NaN"/>"#), &["link 'link1' <inertial>", "non-finite"]);
    invalid("inf_origin.urdf", &paper_text_with(r#"<origin xyz="1.0 0.06 0""#, r#"<origin xyz="inf 0.06 0""#), &["joint 'joint2'", "<origin>", "non-finite"]);
    invalid("nan_damping.urdf", &paper_text_with(r#"damping="0.5""#, r#"damping="nan""#), &["joint 'joint1'", "<dynamics>", "non-finite"]);
    invalid("inf_box.urdf", &paper_text_with(r#"<box size="1.0 0.05 0.05"/>"#, r#"<box size="inf 0.05 0.05"/>"#), &["link 'link1' <visual>", "geometry", "non-finite"]);
    let collision = paper_text_with("</visual>\n  </link>\n  <link name=\"link2\">", "</visual>\n    <collision><geometry><sphere radius=\"-inf\"/></geometry></collision>\n  </link>\n  <link name=\"link2\">");
    invalid("inf_collision.urdf", &collision, &["link 'link1' <collision>", "geometry", "non-finite"]);
}

#[test]
fn bad_values_are_refused() {
    invalid("zero_axis.urdf", &paper_text_with(r#"<axis xyz="0 -1 0"/>"#, r#"<axis xyz="0 0 0"/>"#), &["joint 'joint1' <axis>", "zero-length axis"]);
    invalid("neg_friction.urdf", &paper_text_with(r#"friction="0.3""#, r#"friction="-1""#), &["joint 'joint1' <dynamics>", "friction -1"]);
    invalid(
        "bad_limits.urdf",
        &paper_text_with(r#"name="joint2" type="continuous""#, r#"name="joint2" type="revolute""#).replacen(
            r#"<limit effort="100" velocity="30"/>
    <dynamics damping="0.5" friction="0.3"/>
  </joint>
</robot>"#,
            r#"<limit lower="1" upper="-1" effort="100" velocity="30"/>
    <dynamics damping="0.5" friction="0.3"/>
  </joint>
</robot>"#,
            1,
        ),
        &["joint 'joint2' <limit>", "lower <= upper", "1 > -1"],
    );
}

// ---------------------------------------------------------------- valid arms, not the family

/// Expects `text` to load as a chain of `N` joints outside the paper's family, with
/// `paper_family` naming what differs (every `needles` entry); then a run with
/// `preset = "paper"` is refused with that reason, and with `auto` the arm runs 20 ms of SMC on
/// the URDF's own defaults.
fn not_the_family(n: usize, label: &str, text: &str, needles: &[&str]) {
    let chain = Chain::from_urdf_str(text, label, None, &[]).unwrap_or_else(|e| panic!("{label}: a valid arm was refused: {e}"));
    assert_eq!(chain.dof(), n, "{label}: {:?}", chain.joint_names());
    let why = paper_family(&urdf_rs::read_from_string(text).unwrap(), &chain).expect_err(label);
    for needle in needles {
        assert!(why.contains(needle), "{label}: the family check lacks {needle:?}: {why}");
    }
    let (arm, path, _dir) = common::arm_from_text(text, label);
    assert_eq!(arm.family.as_ref().unwrap_err(), &why, "{label}: a run decides as paper_family does");
    let s = Scenario { urdf: path.clone(), controller: ControllerKind::Smc, duration: 0.02, ..Scenario::default() };
    let e = Setup::new(&Scenario { preset: Preset::Paper, ..s.clone() }, arm.clone()).err().unwrap_or_else(|| panic!("{label}: preset = \"paper\" was accepted"));
    let msg = e.to_string();
    assert!(matches!(e, Error::InvalidParameter { .. }), "{label}: {e:?}");
    assert!(msg.contains("preset") && msg.contains(label) && msg.contains(&why), "{label}: {msg}");
    let setup = Setup::new(&s, arm).unwrap_or_else(|e| panic!("{label}: auto: {e}"));
    assert_eq!(setup.dof(), n, "{label}");
    assert_eq!(setup.scenario().preset, Preset::Urdf, "{label}");
    assert!(setup.preset_why.contains(&why), "{label}: {}", setup.preset_why);
    let out = armlab::execute::run_full(&s, &LogOptions::default()).unwrap_or_else(|e| panic!("{label}: run: {e}"));
    assert_eq!(out.report.steps, 20, "{label}");
    std::fs::remove_dir_all(path.parent().unwrap()).ok();
}

#[test]
fn other_joints_are_not_the_family() {
    not_the_family(3, "three_joints.urdf", &paper_text().replace("</robot>", THIRD_LINK), &["3 movable joint(s) (3 joint(s) and 4 link(s) in all"]);
    let prismatic = paper_text_with(r#"name="joint2" type="continuous""#, r#"name="joint2" type="prismatic""#).replacen(
        r#"<limit effort="100" velocity="30"/>
    <dynamics damping="0.5" friction="0.3"/>
  </joint>
</robot>"#,
        r#"<limit lower="-0.5" upper="0.5" effort="100" velocity="30"/>
    <dynamics damping="0.5" friction="0.3"/>
  </joint>
</robot>"#,
        1,
    );
    not_the_family(2, "prismatic.urdf", &prismatic, &["joint 'joint2' is not revolute"]);
}

#[test]
fn a_fixed_elbow_is_a_one_joint_chain_outside_the_family() {
    // Joint 2 fixed: link 2 is welded into link 1, a chain of one joint.
    let t = paper_text_with(r#"name="joint2" type="continuous""#, r#"name="joint2" type="fixed""#);
    let chain = Chain::from_urdf_str(&t, "fixed.urdf", None, &[]).unwrap();
    assert_eq!(chain.joint_names(), ["joint1"]);
    assert_eq!(chain.joints[0].body.mass, 2.0, "link 2 welded into link 1");
    let why = paper_family(&urdf_rs::read_from_string(&t).unwrap(), &chain).unwrap_err();
    assert!(why.contains("1 joint(s), not 2"), "{why}");
    let dir = Scratch::new("fixed");
    let path = dir.join("fixed.urdf");
    std::fs::write(&path, &t).unwrap();
    // It loads as a one-joint arm (any joint count runs), outside the paper's family.
    let arm = Arm::load(&path, None, &[]).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(arm.dof(), 1);
    assert!(arm.family.as_ref().is_err_and(|why| why.contains("1 joint(s), not 2")), "{:?}", arm.family.as_ref().err());
}

#[test]
fn other_geometry_is_not_the_family() {
    not_the_family(2, "zero_length.urdf", &paper_text_with(r#"<origin xyz="1.0 0.06 0""#, r#"<origin xyz="0 0.06 0""#), &["joint 'joint2'", "not on link 1's +x axis", "x = 0"]);
    not_the_family(2, "off_plane.urdf", &paper_text_with(r#"<origin xyz="1.0 0.06 0""#, r#"<origin xyz="1.0 0.06 0.3""#), &["joint 'joint2'", "not on link 1's +x axis", "z = 0.3"]);
    not_the_family(2, "axis.urdf", &paper_text_with(r#"<axis xyz="0 -1 0"/>"#, r#"<axis xyz="0 0 1"/>"#), &["joint 'joint1'", "axis", "not 0 -1 0"]);
    not_the_family(
        2,
        "rotated.urdf",
        &paper_text_with(r#"<origin xyz="1.0 0.06 0" rpy="0 0 0"/>"#, r#"<origin xyz="1.0 0.06 0" rpy="0.3 0 0"/>"#),
        &["joint 'joint2'", "rotated frame"],
    );
}

// ---------------------------------------------------------------- accepted, of the family

#[test]
fn what_the_dynamics_does_not_need_is_accepted() {
    // A visual mesh whose file is missing: accepted with a notice that names it (the dynamics
    // does not need it); still the paper's arm.
    let t = paper_text_with(r#"<box size="1.0 0.05 0.05"/>"#, r#"<mesh filename="meshes/nowhere.stl"/>"#);
    let chain = Chain::from_urdf_str(&t, "mesh.urdf", None, &[]).unwrap();
    assert!(chain.notices.iter().any(|n| n.contains("meshes/nowhere.stl") && n.contains("not loaded")), "{:?}", chain.notices);
    assert!(paper_family(&urdf_rs::read_from_string(&t).unwrap(), &chain).is_ok());
    // An effort limit of 0 on joint 1 is a legal URDF value (a joint the arm cannot drive):
    // the chain keeps it, and the loop saturates joint 1's torque at 0 N m.
    let t = paper_text_with(r#"<limit effort="100" velocity="30"/>"#, r#"<limit effort="0" velocity="30"/>"#);
    let chain = Chain::from_urdf_str(&t, "no_effort.urdf", None, &[]).unwrap();
    assert_eq!(chain.joints.iter().map(|j| j.effort).collect::<Vec<_>>(), [0.0, 100.0]);
    assert!(paper_family(&urdf_rs::read_from_string(&t).unwrap(), &chain).is_ok());
}

#[test]
fn a_number_beyond_the_engines_f32_is_refused_by_the_engine() {
    // Finite in f64, so the chain takes it; rapier works in f32, where it would be an infinity
    // (the URDF fuzzing found it: the engine's state went non-finite). The engine says so.
    // iyy and izz both 1e308, so that the tensor is still a rigid body's (its principal
    // moments obey the triangle inequality, which the loader checks).
    let t = paper_text_with(r#"iyy="0.08333333333333333""#, r#"iyy="1e308""#).replacen(r#"izz="0.08333333333333333""#, r#"izz="1e308""#, 1);
    let chain = Chain::from_urdf_str(&t, "huge_inertia.urdf", None, &[]).unwrap();
    let e = armlab::plant::ChainRapierPlant::with_config(&t, &chain, 1e-3, &armlab::plant::engine::EngineConfig::default()).err().expect("refused");
    assert!(matches!(e, Error::Engine { .. }), "{e:?}");
    let msg = e.to_string();
    assert!(msg.starts_with("huge_inertia.urdf: ") && msg.contains("link 'link1' <inertial>") && msg.contains("inertia 1e308") && msg.contains("f32"), "{msg}");
}

#[test]
fn a_joint_without_an_effort_limit_is_driven_unsaturated_and_said_so() {
    // three_link with joint1 continuous and its <limit> removed (valid URDF): its effort is
    // absent, read as MuJoCo reads it, no limit. Before, it was an effort of 0: never driven
    // (max |tau| 0, saturated fraction 1.000), with status ok and no warning.
    let text = std::fs::read_to_string(common::urdf_path("arms/three_link.urdf"))
        .unwrap()
        .replacen(r#"<joint name="joint1" type="revolute">"#, r#"<joint name="joint1" type="continuous">"#, 1)
        .replacen(r#"<limit lower="-3.1" upper="3.1" effort="60" velocity="10"/>"#, "", 1);
    assert!(!text.contains(r#"effort="60""#), "precondition: joint1's limit removed");
    let (arm, path, _dir) = common::arm_from_text(&text, "three_link_no_limit.urdf");
    assert!(arm.chain.notices.iter().any(|n| n.contains("joint 'joint1' has no effort limit")), "{:?}", arm.chain.notices);
    let s = armlab::Scenario { urdf: path.clone(), controller: armlab::ControllerKind::Smc, duration: 2.0, ..armlab::Scenario::default() };
    let r = armlab::execute::run(&s, &armlab::run::LogOptions { record_tape: false, ..Default::default() }).unwrap();
    std::fs::remove_dir_all(path.parent().unwrap()).ok();
    assert!(r.ok(), "{:?}", r.failure);
    assert!(r.metrics.max_abs_tau[0] > 1.0 && r.metrics.saturated_fraction[0] == 0.0, "joint1: max |tau| {}, saturated {}", r.metrics.max_abs_tau[0], r.metrics.saturated_fraction[0]);
    assert!(r.notices.iter().any(|w| w.contains("joint1") && w.contains("no effort limit")), "{:?}", r.notices);
    assert!(r.warnings.iter().all(|w| !w.contains("no effort limit")), "a notice, not a warning: {:?}", r.warnings);
    // The shipped arms all state their efforts: no such notice, and nothing else either.
    let paper = armlab::execute::run(&armlab::Scenario { duration: 0.1, ..armlab::Scenario::default() }, &armlab::run::LogOptions::default()).unwrap();
    assert!(paper.warnings.is_empty() && paper.notices.is_empty(), "{:?} {:?}", paper.warnings, paper.notices);
}

/// A `<texture/>` without a filename in a visual's material (issue 32, item 3): urdf-rs
/// refused the file ("missing field `filename`", naming neither the element nor a line),
/// Pinocchio loads it. A visual's material cannot change the dynamics: the arm loads with a
/// notice naming the line, its dynamics the file's without the texture, and it runs.
#[test]
fn a_texture_without_a_filename_is_a_notice_and_the_arm_runs() {
    let text = common::paper_text_with(r#"<color rgba="0.2 0.45 0.8 1"/></material>"#, r#"<color rgba="0.2 0.45 0.8 1"/><texture/></material>"#);
    assert!(text.contains("<texture/>"));
    let (arm, path, _dir) = common::arm_from_text(&text, "textured.urdf");
    let n = arm.chain.notices.iter().find(|n| n.contains("<texture>")).unwrap_or_else(|| panic!("no notice: {:?}", arm.chain.notices));
    assert!(n.contains("without a filename at line(s) 20 left out"), "{n}");
    let plain = common::arm("two_link.urdf");
    assert_eq!(format!("{:?}", arm.chain.joints), format!("{:?}", plain.chain.joints), "the same dynamics");
    assert!(arm.is_paper_family(), "{:?}", arm.family);
    let s = armlab::Scenario { urdf: path, controller: armlab::ControllerKind::Smc, duration: 0.2, ..armlab::Scenario::default() };
    let r = armlab::execute::run(&s, &armlab::run::LogOptions::default()).unwrap();
    assert!(r.ok(), "{:?}", r.failure);
}

/// An error in a part armlab reads names the element and its line.
#[test]
fn an_unreadable_link_is_named_with_its_line() {
    let text = common::paper_text_with(r#"<mass value="1.0"/>"#, "<mass/>");
    assert!(text.contains("<mass/>"), "the paper's links state mass 1.0");
    let line = text.lines().position(|l| l.contains("<link name=\"link1\"")).unwrap() + 1;
    let e = armlab::chain::Chain::from_urdf_str(&text, "bad.urdf", None, &[]).unwrap_err().to_string();
    assert!(e.contains(&format!("bad.urdf: not a valid URDF: line {line}, <link name=\"link1\">: ")), "{e}");
}
