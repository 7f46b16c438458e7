//! Every shipped URDF loads with the parameters its comment states, and every kind of bad URDF
//! is refused with its own named error (file, element, what is wrong), never a panic.

mod common;
use armlab::urdf::ArmDescription;
use armlab::Error;
use common::{paper_text, paper_text_with, urdf_path};

#[test]
fn every_shipped_urdf_loads() {
    let mut n = 0;
    for entry in std::fs::read_dir(urdf_path("")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "urdf") {
            let arm = ArmDescription::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert_eq!(arm.joint_names(), ["joint1", "joint2"]);
            assert_eq!(arm.effort(), [100.0, 100.0]);
            armlab::plant::RapierPlant::new(&arm, 1e-3).unwrap();
            n += 1;
        }
    }
    assert!(n >= 5, "expected the paper's arm and at least four variants, found {n}");
}

#[test]
fn variants_differ_from_the_paper_arm_as_documented() {
    let load = |f: &str| ArmDescription::from_file(urdf_path(f)).unwrap();
    let paper = load("two_link.urdf");
    let p = paper.params();
    assert_eq!((p.m1, p.m2, p.l1, p.l2, p.lc1, p.lc2), (1.0, 1.0, 1.0, 1.0, 0.5, 0.5));
    assert!((p.i1 - 1.0 / 12.0).abs() < 1e-12 && (p.i2 - 1.0 / 12.0).abs() < 1e-12);
    assert_eq!((paper.damping(), paper.friction()), ([0.5, 0.5], [0.3, 0.3]));

    let payload = load("two_link_payload.urdf").params();
    assert!((payload.m2 - 1.5).abs() < 1e-12 && (payload.lc2 - 2.0 / 3.0).abs() < 1e-9);
    assert!((payload.l2 - 1.0).abs() < 1e-12, "the payload sphere does not lengthen the link");
    let heavy = load("two_link_heavy2.urdf").params();
    assert!((heavy.m2 - 2.0).abs() < 1e-12 && (heavy.i2 - 2.0 / 12.0).abs() < 1e-9);
    let long = load("two_link_long2.urdf").params();
    assert!((long.l2 - 1.3).abs() < 1e-12 && (long.lc2 - 0.65).abs() < 1e-12);
    let hf = load("two_link_high_friction.urdf");
    assert_eq!((hf.damping(), hf.friction()), ([2.0, 2.0], [1.5, 1.5]));
    let ideal = load("two_link_ideal.urdf");
    assert_eq!((ideal.damping(), ideal.friction()), ([0.0, 0.0], [0.0, 0.0]));
    // The held-out payload arm: rod 1 kg plus 1 kg at the tip: COM (0.5 + 1) / 2 = 0.75 m,
    // I = 1/12 + 1 (0.25)^2 + 1 (0.25)^2 = 5/24 kg m^2; effort 150 N m.
    let held = load("held_out/two_link_payload_1kg.urdf");
    let h = held.params();
    assert!((h.m2 - 2.0).abs() < 1e-12 && (h.lc2 - 0.75).abs() < 1e-12 && (h.i2 - 5.0 / 24.0).abs() < 1e-9, "{h:?}");
    assert_eq!(held.effort(), [150.0, 150.0]);
}

/// Loads text and expects an error whose message contains every `needles` entry.
fn refuse(label: &str, text: &str, needles: &[&str]) -> Error {
    let err = match ArmDescription::from_urdf_str(text, label) {
        Ok(_) => panic!("{label}: bad URDF was accepted"),
        Err(e) => e,
    };
    let msg = err.to_string();
    assert!(msg.contains(label), "{label}: message does not name the file: {msg}");
    for n in needles {
        assert!(msg.contains(n), "{label}: message lacks {n:?}: {msg}");
    }
    err
}

fn invalid(label: &str, text: &str, needles: &[&str]) {
    let e = refuse(label, text, needles);
    assert!(matches!(e, Error::UrdfInvalid { .. }), "{label}: wrong kind {e:?}");
}

fn parse_error(label: &str, text: &str, needles: &[&str]) {
    let e = refuse(label, text, needles);
    assert!(matches!(e, Error::UrdfParse { .. }), "{label}: wrong kind {e:?}");
}

const THIRD_LINK: &str = r#"  <link name="link3">
    <inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.08" iyz="0" izz="0.08"/></inertial>
  </link>
  <joint name="joint3" type="continuous">
    <origin xyz="1 0 0"/><parent link="link2"/><child link="link3"/><axis xyz="0 -1 0"/>
    <limit effort="100" velocity="30"/>
  </joint>
</robot>"#;

#[test]
fn missing_file_is_an_io_error_naming_it() {
    let e = ArmDescription::from_file("urdf/does_not_exist.urdf").unwrap_err();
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
fn wrong_joint_counts_and_types() {
    let one = {
        let t = paper_text();
        let start = t.find(r#"  <joint name="joint2""#).unwrap();
        let end = t[start..].find("</joint>").unwrap() + start + "</joint>\n".len();
        format!("{}{}", &t[..start], &t[end..])
    };
    invalid("one_joint.urdf", &one, &["found 1 joint"]);
    invalid("three_joints.urdf", &paper_text().replace("</robot>", THIRD_LINK), &["found 3 joint"]);
    invalid("prismatic.urdf", &paper_text_with(r#"name="joint2" type="continuous""#, r#"name="joint2" type="prismatic""#), &["joint 'joint2'", "Prismatic joint is not supported"]);
    invalid("floating.urdf", &paper_text_with(r#"name="joint1" type="continuous""#, r#"name="joint1" type="floating""#), &["joint 'joint1'", "floating joint", "fixed base"]);
    invalid("fixed.urdf", &paper_text_with(r#"name="joint2" type="continuous""#, r#"name="joint2" type="fixed""#), &["joint 'joint2'", "Fixed joint is not supported"]);
}

#[test]
fn branching_tree_is_refused() {
    let t = paper_text_with(r#"<parent link="link1"/>"#, r#"<parent link="base_link"/>"#);
    invalid("branching.urdf", &t, &["branching tree"]);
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
    invalid("no_inertial.urdf", &no_inertial, &["link 'link2'", "positive mass"]);
    invalid("zero_mass.urdf", &paper_text_with(r#"<mass value="1.0"/>"#, r#"<mass value="0"/>"#), &["link 'link1'", "positive mass", "0 kg"]);
    invalid("negative_mass.urdf", &paper_text_with(r#"<mass value="1.0"/>"#, r#"<mass value="-2"/>"#), &["positive mass", "-2 kg"]);
    invalid(
        "not_pd.urdf",
        &paper_text_with(r#"ixx="0.0001" ixy="0""#, r#"ixx="0.0001" ixy="5""#),
        &["link 'link1'", "not positive definite"],
    );
}

#[test]
fn non_finite_numbers_are_refused() {
    invalid("nan_mass.urdf", &paper_text_with(r#"<mass value="1.0"/>"#, r#"<mass value="NaN"/>"#), &["link 'link1'", "non-finite"]);
    invalid("inf_origin.urdf", &paper_text_with(r#"<origin xyz="1.0 0.06 0""#, r#"<origin xyz="inf 0.06 0""#), &["joint 'joint2'", "non-finite"]);
    invalid("nan_damping.urdf", &paper_text_with(r#"damping="0.5""#, r#"damping="nan""#), &["joint 'joint1'", "<dynamics>", "non-finite"]);
    invalid("inf_box.urdf", &paper_text_with(r#"<box size="1.0 0.05 0.05"/>"#, r#"<box size="inf 0.05 0.05"/>"#), &["<visual>", "non-finite"]);
}

#[test]
fn geometry_problems() {
    invalid("zero_length.urdf", &paper_text_with(r#"<origin xyz="1.0 0.06 0""#, r#"<origin xyz="0 0.06 0""#), &["joint 'joint2'", "zero-length link"]);
    invalid("off_plane.urdf", &paper_text_with(r#"<origin xyz="1.0 0.06 0""#, r#"<origin xyz="1.0 0.06 0.3""#), &["planar"]);
    invalid("axis.urdf", &paper_text_with(r#"<axis xyz="0 -1 0"/>"#, r#"<axis xyz="0 0 1"/>"#), &["joint 'joint1'", "axis"]);
    invalid("zero_axis.urdf", &paper_text_with(r#"<axis xyz="0 -1 0"/>"#, r#"<axis xyz="0 0 0"/>"#), &["zero-length axis"]);
    invalid("rotated.urdf", &paper_text_with(r#"<origin xyz="1.0 0.06 0" rpy="0 0 0"/>"#, r#"<origin xyz="1.0 0.06 0" rpy="0.3 0 0"/>"#), &["rotated joint frames"]);
}

#[test]
fn names_meshes_limits_and_friction() {
    invalid("dup_link.urdf", &paper_text_with(r#"<link name="link2">"#, r#"<link name="link1">"#), &["duplicate link name"]);
    invalid("dup_joint.urdf", &paper_text_with(r#"<joint name="joint2""#, r#"<joint name="joint1""#), &["duplicate joint name"]);
    invalid(
        "mesh.urdf",
        &paper_text_with(r#"<box size="1.0 0.05 0.05"/>"#, r#"<mesh filename="meshes/nowhere.stl"/>"#),
        &["link 'link1'", "unknown mesh file 'meshes/nowhere.stl'"],
    );
    invalid("no_effort.urdf", &paper_text_with(r#"<limit effort="100" velocity="30"/>"#, r#"<limit effort="0" velocity="30"/>"#), &["joint 'joint1'", "effort"]);
    invalid("neg_friction.urdf", &paper_text_with(r#"friction="0.3""#, r#"friction="-1""#), &["joint 'joint1'", "friction"]);
    invalid(
        "bad_limits.urdf",
        &paper_text_with(r#"name="joint2" type="continuous""#, r#"name="joint2" type="revolute""#)
            .replacen(r#"<limit effort="100" velocity="30"/>
    <dynamics damping="0.5" friction="0.3"/>
  </joint>
</robot>"#, r#"<limit lower="1" upper="-1" effort="100" velocity="30"/>
    <dynamics damping="0.5" friction="0.3"/>
  </joint>
</robot>"#, 1),
        &["joint 'joint2'", "lower < upper"],
    );
    invalid("unknown_parent.urdf", &paper_text_with(r#"<parent link="link1"/>"#, r#"<parent link="link9"/>"#), &["link9"]);
}
