//! The new URDF surface of issue 11 (`armlab::chain`, and `armlab::dynamics` on it), against
//! hand computations and independent methods:
//! - fixed-joint merging: a fixed tool link vs the same inertia merged by hand (numbers below);
//! - tip selection (default, explicit, tie, unknown) and locks of off-chain joints;
//! - the welded gripper of the real-style Panda (masses summed by hand);
//! - prismatic joints: a vertical slider (M = m, G = m g) and a cart-pendulum (hand-derived);
//! - a chain with x, y, z and oblique axes and rpy offsets, against a brute-force computation:
//!   link poses from the test's own forward kinematics (nalgebra rotations, not the crate's),
//!   M from the kinetic energy of finite-differenced poses, G from the potential energy;
//! - a mesh visual whose file is missing still loads, with a notice;
//! - every named error; every shipped arm in urdf/arms loads.

mod common;
use common::scratch::Scratch;

use armlab::chain::{Chain, ChainError, ChainJointKind};
use armlab::dynamics::{bias, crba, forward_kinematics, gravity, ChainPlant, Data, Model};
use common::TestRng;
use nalgebra::{DMatrix, Matrix3, Rotation3, Unit, Vector3};
use std::path::PathBuf;

const G: f64 = 9.81;

fn load(text: &str) -> Result<Chain, ChainError> {
    Chain::from_urdf_str(text, "test.urdf", None, &[])
}

fn arms_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("urdf/arms")
}

fn inertial(m: f64, xyz: &str, rpy: &str, d: [f64; 3]) -> String {
    format!(
        r#"<inertial><origin xyz="{xyz}" rpy="{rpy}"/><mass value="{m}"/><inertia ixx="{}" ixy="0" ixz="0" iyy="{}" iyz="0" izz="{}"/></inertial>"#,
        d[0], d[1], d[2]
    )
}

fn m_of(chain: &Chain, q: &[f64]) -> DMatrix<f64> {
    let model = Model::from_chain(chain);
    let mut data = Data::new(&model);
    crba(&model, &mut data, q).clone()
}

// ---------------------------------------------------------------- fixed-joint merging

/// A 2-DoF arm (joint 1 about z, joint 2 about y) whose link2 carries `tool`.
fn two_dof(link2_inertial: &str, tool: &str) -> String {
    format!(
        r#"<robot name="merge">
  <link name="base"/>
  <link name="link1">{}</link>
  <link name="link2">{link2_inertial}</link>
  {tool}
  <joint name="j1" type="continuous"><origin xyz="0 0 0.5"/><parent link="base"/><child link="link1"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="continuous"><origin xyz="0.2 0 0.1" rpy="0.3 0 0"/><parent link="link1"/><child link="link2"/><axis xyz="0 1 0"/></joint>
</robot>"#,
        inertial(2.0, "0.1 0 0", "0 0 0", [0.01, 0.02, 0.02])
    )
}

#[test]
fn fixed_tool_link_equals_its_inertia_merged_by_hand() {
    // link2: 1 kg at (0.5, 0, 0), I = diag(0.001, 0.08, 0.08). The tool: fixed joint at
    // (1, 0, 0) with yaw pi/2; 0.5 kg at (0.1, 0, 0) in the tool frame, I = diag(0.01, 0.02, 0.03).
    let with_tool = two_dof(
        &inertial(1.0, "0.5 0 0", "0 0 0", [0.001, 0.08, 0.08]),
        &format!(
            r#"<link name="tool">{}</link>
  <joint name="tool_joint" type="fixed"><origin xyz="1 0 0" rpy="0 0 1.5707963267948966"/><parent link="link2"/><child link="tool"/></joint>"#,
            inertial(0.5, "0.1 0 0", "0 0 0", [0.01, 0.02, 0.03])
        ),
    );
    // By hand, in link2's frame: the tool's centre of mass is at (1, 0.1, 0) and its inertia,
    // rotated by yaw pi/2, is diag(0.02, 0.01, 0.03). Total mass 1.5 kg; centre of mass
    // ((0.5 + 0.5)/1.5, 0.05/1.5, 0) = (2/3, 1/30, 0). Offsets from it: d1 = (-1/6, -1/30, 0),
    // d2 = (1/3, 1/15, 0). Parallel-axis terms m (|d|^2 I - d d^T):
    //   link2: xx 1/900, yy 25/900, zz 26/900, xy -5/900;
    //   tool : 0.5 x (xx 1/225, yy 25/225, zz 26/225, xy -5/225).
    // Sums: ixx = 0.001 + 0.02 + 3/900, iyy = 0.08 + 0.01 + 75/900, izz = 0.08 + 0.03 + 78/900,
    // ixy = -15/900.
    let (ixx, iyy, izz, ixy) = (0.021 + 3.0 / 900.0, 0.09 + 75.0 / 900.0, 0.11 + 78.0 / 900.0, -15.0 / 900.0);
    let merged = two_dof(
        &format!(
            r#"<inertial><origin xyz="{} {} 0"/><mass value="1.5"/><inertia ixx="{ixx}" ixy="{ixy}" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial>"#,
            2.0 / 3.0,
            1.0 / 30.0
        ),
        "",
    );
    let a = load(&with_tool).unwrap();
    let b = load(&merged).unwrap();
    assert_eq!(a.welded_names(), ["tool"]);
    assert!(b.welded.is_empty());
    let body = &a.joints[1].body;
    assert!((body.mass - 1.5).abs() < 1e-15);
    assert!((body.com - Vector3::new(2.0 / 3.0, 1.0 / 30.0, 0.0)).norm() < 1e-15);
    let hand = Matrix3::new(ixx, ixy, 0.0, ixy, iyy, 0.0, 0.0, 0.0, izz);
    assert!((body.inertia - hand).abs().max() < 1e-15, "merged inertia {} vs hand {}", body.inertia, hand);

    let mut rng = TestRng(31);
    for _ in 0..20 {
        let q = [rng.range(-3.0, 3.0), rng.range(-3.0, 3.0)];
        let (ma, mb) = (m_of(&a, &q), m_of(&b, &q));
        assert!((&ma - &mb).abs().max() < 1e-14, "M differs at {q:?}: {ma} vs {mb}");
    }
    // ... and the same run: 1 s of the analytic chain plant from the same state.
    let run = |c: &Chain| {
        let mut p = ChainPlant::new(Model::from_chain(c), 1e-3);
        p.set_state(&[0.3, -0.4], &[0.5, 0.2]);
        for k in 0..1000 {
            let t = k as f64 * 1e-3;
            p.step(&[2.0 * t.sin(), 5.0 * t.cos()]).unwrap();
        }
        (p.q().clone(), p.qd().clone())
    };
    let ((qa, va), (qb, vb)) = (run(&a), run(&b));
    assert!((&qa - &qb).abs().max() < 1e-12 && (&va - &vb).abs().max() < 1e-12, "runs differ: {qa} {va} vs {qb} {vb}");
}

// ---------------------------------------------------------------- tip selection and locks

/// The two URDFs of [`fixed_tool_link_equals_its_inertia_merged_by_hand`], written to files.
fn merge_pair() -> (Scratch, PathBuf, PathBuf) {
    let tool = format!(
        r#"<link name="tool">{}</link>
  <joint name="tool_joint" type="fixed"><origin xyz="1 0 0" rpy="0 0 1.5707963267948966"/><parent link="link2"/><child link="tool"/></joint>"#,
        inertial(0.5, "0.1 0 0", "0 0 0", [0.01, 0.02, 0.03])
    );
    let limits = |t: String| t.replace("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 0 1\"/><limit effort=\"50\" velocity=\"10\"/>").replace("<axis xyz=\"0 1 0\"/>", "<axis xyz=\"0 1 0\"/><limit effort=\"50\" velocity=\"10\"/>");
    let with_tool = limits(two_dof(&inertial(1.0, "0.5 0 0", "0 0 0", [0.001, 0.08, 0.08]), &tool));
    let (ixx, iyy, izz, ixy) = (0.021 + 3.0 / 900.0, 0.09 + 75.0 / 900.0, 0.11 + 78.0 / 900.0, -15.0 / 900.0);
    let merged = limits(two_dof(
        &format!(r#"<inertial><origin xyz="{} {} 0"/><mass value="1.5"/><inertia ixx="{ixx}" ixy="{ixy}" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial>"#, 2.0 / 3.0, 1.0 / 30.0),
        "",
    ));
    let dir = Scratch::new("merge");
    let (a, b) = (dir.join("with_tool.urdf"), dir.join("merged.urdf"));
    std::fs::write(&a, with_tool).unwrap();
    std::fs::write(&b, merged).unwrap();
    (dir, a, b)
}

#[test]
fn a_fixed_tool_link_and_its_hand_merge_give_the_same_run() {
    use armlab::plant::PlantKind;
    use armlab::run::{LogOptions, Setup};
    use armlab::scenario::{ControllerKind, Scenario};
    let (_dir, with_tool, merged) = merge_pair();
    let ise = |urdf: &PathBuf, plant: PlantKind| {
        let s = Scenario { urdf: urdf.clone(), plant, controller: ControllerKind::Smc, duration: 3.0, ..Scenario::default() };
        let setup = Setup::from_scenario(&s).unwrap();
        assert_eq!(setup.dof(), 2);
        let out = armlab::execute::execute(&setup, armlab::execute::Driver::BuiltIn, &LogOptions { record_tape: false, ..Default::default() }).unwrap();
        assert!(out.report.ok(), "{:?}", out.report.failure);
        out.report.metrics.ise
    };
    // The analytic plant and the nominal model see the same merged body: the same run to
    // rounding. The engine keeps the tool as a locked link: the same run to its f32 precision.
    for (plant, tol) in [(PlantKind::Analytic, 1e-9), (PlantKind::Rapier, 1e-3)] {
        let (a, b) = (ise(&with_tool, plant), ise(&merged, plant));
        for j in 0..2 {
            assert!(a[j] > 0.0 && ((a[j] - b[j]) / b[j]).abs() < tol, "{plant:?} joint {}: ISE with the tool link {:.6e}, merged by hand {:.6e}", j + 1, a[j], b[j]);
        }
    }
}

/// base -j1-> l1 -j2-> l2 -j3-> l3 (three movable joints to l3); l1 -j4-> side (two to side);
/// a fixed sensor on the base (no movable joint).
fn tree() -> String {
    let body = inertial(1.0, "0.2 0 0", "0 0 0", [0.01, 0.02, 0.03]);
    format!(
        r#"<robot name="tree">
  <link name="base"/>
  <link name="l1">{body}</link><link name="l2">{body}</link><link name="l3">{body}</link>
  <link name="side">{body}</link><link name="sensor"/>
  <joint name="j1" type="revolute"><origin xyz="0 0 0.3"/><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="10" velocity="1"/></joint>
  <joint name="j2" type="revolute"><origin xyz="0.4 0 0"/><parent link="l1"/><child link="l2"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="1"/></joint>
  <joint name="j3" type="revolute"><origin xyz="0.4 0 0"/><parent link="l2"/><child link="l3"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="1"/></joint>
  <joint name="j4" type="revolute"><origin xyz="0 0.3 0" rpy="0 0 1.2"/><parent link="l1"/><child link="side"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <joint name="sensor_joint" type="fixed"><origin xyz="0.1 0 0"/><parent link="base"/><child link="sensor"/></joint>
</robot>"#
    )
}

#[test]
fn default_tip_is_the_leaf_through_the_most_movable_joints() {
    let c = load(&tree()).unwrap();
    assert_eq!(c.tip, "l3");
    assert_eq!(c.joint_names(), ["j1", "j2", "j3"]);
    assert_eq!(c.welded_names(), ["sensor", "side"]);
    assert_eq!(c.lock_values(), [("j4".to_string(), 0.0)]);
    assert_eq!(c.locked[0].reason, armlab::chain::WeldReason::OffChain);
    // The side branch is welded into l1's body: 2 kg.
    assert!((c.joints[0].body.mass - 2.0).abs() < 1e-15);
}

#[test]
fn explicit_tip_and_locks_weld_the_rest() {
    let text = tree();
    let c = Chain::from_urdf_str(&text, "tree", Some("side"), &[]).unwrap();
    assert_eq!(c.joint_names(), ["j1", "j4"]);
    assert_eq!(c.welded_names(), ["sensor", "l2", "l3"]);
    // Independent consistency check: M_11 is the inertia of everything about j1, whichever
    // chain it is computed on. Chain to l3 with j4 locked at c; chain to side with j2, j3
    // locked at (a, b): at the same configuration their M_11 agree.
    let (a, b, cv) = (0.7, -0.4, 0.5);
    let to_l3 = Chain::from_urdf_str(&text, "tree", None, &[("j4".into(), cv)]).unwrap();
    let to_side = Chain::from_urdf_str(&text, "tree", Some("side"), &[("j2".into(), a), ("j3".into(), b)]).unwrap();
    let m1 = m_of(&to_l3, &[0.2, a, b]);
    let m2 = m_of(&to_side, &[0.2, cv]);
    assert!((m1[(0, 0)] - m2[(0, 0)]).abs() < 1e-13, "M11 {} vs {}", m1[(0, 0)], m2[(0, 0)]);
    // And a lock changes it (the branch moves).
    let m3 = m_of(&Chain::from_urdf_str(&text, "tree", Some("side"), &[]).unwrap(), &[0.2, cv]);
    assert!((m3[(0, 0)] - m2[(0, 0)]).abs() > 1e-3);
}

#[test]
fn a_tie_lists_the_candidates_and_an_unknown_tip_lists_the_leaves() {
    let text = tree().replace(
        r#"<joint name="sensor_joint" type="fixed">"#,
        r#"<link name="twin">
  <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j5" type="revolute"><parent link="side"/><child link="twin"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="sensor_joint" type="fixed">"#,
    );
    match load(&text) {
        Err(ChainError::AmbiguousTip { at, candidates, .. }) => assert_eq!((at.as_str(), candidates), ("l1", vec!["l3".to_string(), "twin".to_string()])),
        other => panic!("expected AmbiguousTip, got {other:?}"),
    }
    let e = Chain::from_urdf_str(&tree(), "tree", Some("nowhere"), &[]).unwrap_err();
    assert!(matches!(&e, ChainError::UnknownTip { tip, leaves, .. } if tip == "nowhere" && leaves.contains(&"l3".to_string())), "{e}");
    assert!(e.to_string().contains("nowhere"));
}

// ---------------------------------------------------------------- the welded gripper

#[test]
fn the_pandas_gripper_is_welded_as_payload() {
    let file = arms_dir().join("panda_hand.urdf");
    // Two fingers are a gripper (issue 22): the default chain is the arm to the TCP.
    assert_eq!(Chain::from_file(&file, None, &[]).unwrap().tip, "panda_hand_tcp");
    let c = Chain::from_file(&file, Some("panda_hand_tcp"), &[]).unwrap();
    assert_eq!(c.dof(), 7);
    assert_eq!(c.root, "world");
    for l in ["panda_link0", "panda_link8", "panda_hand", "panda_hand_tcp", "panda_leftfinger", "panda_rightfinger"] {
        assert!(c.welded_names().contains(&l), "{l} not welded: {:?}", c.welded_names());
    }
    // link7 0.735522 kg + hand 0.73 kg + two fingers 0.015 kg (franka's inertial.yaml).
    let last = &c.joints[6].body;
    assert!((last.mass - (0.735522 + 0.73 + 0.03)).abs() < 1e-12, "last body {} kg", last.mass);
    let notices = c.notices.join("\n");
    for word in ["<mimic>", "panda_finger_joint2", "<transmission>", "panda_tran1", "<gazebo>", "mesh", "hand.dae"] {
        assert!(notices.contains(word), "no notice naming {word}: {notices}");
    }
    // Opening the left finger 0.04 m along the hand's y moves the body's centre of mass by
    // 0.015 * 0.04 / 1.495522 m along that axis; the hand is at yaw -pi/4 in link7's frame.
    let open = Chain::from_file(&file, Some("panda_hand_tcp"), &[("panda_finger_joint1".into(), 0.04)]).unwrap();
    let shift = open.joints[6].body.com - last.com;
    let s = 0.015 * 0.04 / 1.495522;
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let expected = Vector3::new(h * s, h * s, 0.0); // Rz(-pi/4) (0, s, 0) = (s sin(pi/4), s cos(pi/4), 0)
    assert!((shift - expected).norm() < 1e-15, "shift {shift} vs {expected}");
    // The payload changes the arm: M differs from the bare arm's.
    let bare = Chain::from_file(arms_dir().join("panda.urdf"), None, &[]).unwrap();
    let q = [0.1, -0.3, 0.2, -1.5, 0.3, 1.2, 0.4];
    assert!((m_of(&c, &q) - m_of(&bare, &q)).abs().max() > 1e-3);
}

// ---------------------------------------------------------------- prismatic joints

#[test]
fn a_vertical_slider_has_m_equal_mass_and_g_equal_mg() {
    let text = format!(
        r#"<robot name="slider"><link name="base"/><link name="carriage">{}</link>
  <joint name="lift" type="prismatic"><origin xyz="0.3 0.1 0.2" rpy="0 0 0.7"/><parent link="base"/><child link="carriage"/><axis xyz="0 0 2"/><limit lower="-1" upper="1" effort="100" velocity="1"/><dynamics damping="3" friction="1.5"/></joint></robot>"#,
        inertial(2.5, "0.1 0.2 0", "0.3 0.2 0.1", [0.01, 0.02, 0.03])
    );
    let c = load(&text).unwrap();
    assert!(matches!(c.joints[0].kind, ChainJointKind::Prismatic { lower: -1.0, upper: 1.0 }));
    assert_eq!((c.joints[0].damping, c.joints[0].friction), (3.0, 1.5));
    let model = Model::from_chain(&c);
    let mut data = Data::new(&model);
    for q in [-0.5, 0.0, 0.8] {
        assert!((crba(&model, &mut data, &[q])[(0, 0)] - 2.5).abs() < 1e-14);
        assert!((gravity(&model, &mut data, &[q])[0] - 2.5 * G).abs() < 1e-12);
        assert!((bias(&model, &mut data, &[q], &[3.0])[0] - 2.5 * G).abs() < 1e-12);
    }
}

#[test]
fn a_cart_pendulum_matches_its_hand_derived_model() {
    // Cart of mc on x; pendulum about y with its centre of mass l below the pivot, inertia ic.
    // Ry(th) (0, 0, -l) = (-l sin th, 0, -l cos th), so with x the cart position:
    //   T = 1/2 (mc + mp) x'^2 - mp l cos(th) x' th' + 1/2 (mp l^2 + ic) th'^2,
    //   V = -mp g l cos(th);
    //   M = [[mc + mp, -mp l cos th], [-mp l cos th, mp l^2 + ic]],
    //   Vm q' = [mp l sin(th) th'^2, 0], G = [0, mp g l sin th].
    let (mc, mp, l, ic) = (1.5, 0.5, 0.8, 0.02);
    let text = format!(
        r#"<robot name="cartpole"><link name="rail"/>
  <link name="cart">{}</link><link name="pole">{}</link>
  <joint name="slide" type="prismatic"><parent link="rail"/><child link="cart"/><limit lower="-5" upper="5" effort="50" velocity="3"/></joint>
  <joint name="hinge" type="continuous"><origin xyz="0 0 0"/><parent link="cart"/><child link="pole"/><axis xyz="0 1 0"/></joint></robot>"#,
        inertial(mc, "0 0 0", "0 0 0", [0.1, 0.1, 0.1]),
        inertial(mp, &format!("0 0 {}", -l), "0 0 0", [ic, ic, ic])
    );
    let c = load(&text).unwrap();
    // No <axis> on the slide: the URDF default 1 0 0.
    assert_eq!(c.joints[0].axis, Vector3::new(1.0, 0.0, 0.0));
    let model = Model::from_chain(&c);
    let mut data = Data::new(&model);
    let mut rng = TestRng(41);
    for _ in 0..20 {
        let (x, th, xd, thd) = (rng.range(-1.0, 1.0), rng.range(-3.0, 3.0), rng.range(-2.0, 2.0), rng.range(-4.0, 4.0));
        let m = crba(&model, &mut data, &[x, th]).clone();
        let hand = DMatrix::from_row_slice(2, 2, &[mc + mp, -mp * l * th.cos(), -mp * l * th.cos(), mp * l * l + ic]);
        assert!((&m - &hand).abs().max() < 1e-14, "M {m} vs {hand}");
        let b = bias(&model, &mut data, &[x, th], &[xd, thd]).clone();
        let hb = [mp * l * th.sin() * thd * thd, mp * G * l * th.sin()];
        assert!((b[0] - hb[0]).abs() < 1e-12 && (b[1] - hb[1]).abs() < 1e-12, "bias {b} vs {hb:?}");
    }
}

// ---------------------------------------------------------------- any axis, any rpy

struct Spec {
    origin_xyz: [f64; 3],
    origin_rpy: [f64; 3],
    axis: [f64; 3],
    prismatic: bool,
    mass: f64,
    com: [f64; 3],
    com_rpy: [f64; 3],
    inertia: [f64; 6], // xx xy xz yy yz zz
}

fn specs() -> Vec<Spec> {
    vec![
        Spec { origin_xyz: [0.0, 0.0, 0.4], origin_rpy: [0.0, 0.0, 0.0], axis: [0.0, 0.0, 1.0], prismatic: false, mass: 3.0, com: [0.05, 0.02, -0.1], com_rpy: [0.0, 0.0, 0.0], inertia: [0.03, 0.001, 0.0, 0.025, 0.002, 0.01] },
        Spec { origin_xyz: [0.1, 0.05, 0.0], origin_rpy: [0.4, -0.3, 0.8], axis: [1.0, 0.0, 0.0], prismatic: false, mass: 2.0, com: [0.2, -0.03, 0.04], com_rpy: [0.2, 0.5, -0.4], inertia: [0.01, 0.0, 0.001, 0.04, 0.0, 0.04] },
        Spec { origin_xyz: [0.4, 0.0, 0.02], origin_rpy: [-1.2, 0.6, 0.1], axis: [0.0, 1.0, 0.0], prismatic: false, mass: 1.5, com: [0.15, 0.0, 0.01], com_rpy: [0.0, 0.0, 0.0], inertia: [0.002, 0.0, 0.0, 0.02, 0.0, 0.02] },
        Spec { origin_xyz: [0.3, -0.02, 0.05], origin_rpy: [0.0, 1.1, -0.7], axis: [0.0, 0.0, 1.0], prismatic: true, mass: 0.8, com: [0.0, 0.05, 0.02], com_rpy: [0.3, 0.0, 0.0], inertia: [0.001, 0.0, 0.0, 0.002, 0.0, 0.003] },
        // An oblique axis, given unnormalized: the chain normalizes it.
        Spec { origin_xyz: [0.05, 0.1, 0.1], origin_rpy: [2.0, -0.5, 1.4], axis: [1.0, 1.0, 1.0], prismatic: false, mass: 0.6, com: [0.03, 0.04, 0.05], com_rpy: [-0.6, 0.2, 0.9], inertia: [0.003, 0.0005, 0.0, 0.002, 0.0, 0.004] },
    ]
}

fn specs_urdf(specs: &[Spec]) -> String {
    let mut s = String::from(r#"<robot name="axes"><link name="base"/>"#);
    for (i, p) in specs.iter().enumerate() {
        let [xx, xy, xz, yy, yz, zz] = p.inertia;
        s += &format!(
            r#"<link name="l{i}"><inertial><origin xyz="{} {} {}" rpy="{} {} {}"/><mass value="{}"/><inertia ixx="{xx}" ixy="{xy}" ixz="{xz}" iyy="{yy}" iyz="{yz}" izz="{zz}"/></inertial></link>"#,
            p.com[0], p.com[1], p.com[2], p.com_rpy[0], p.com_rpy[1], p.com_rpy[2], p.mass
        );
        let parent = if i == 0 { "base".to_string() } else { format!("l{}", i - 1) };
        let (kind, limit) = if p.prismatic { ("prismatic", r#"<limit lower="-0.5" upper="0.5" effort="50" velocity="1"/>"#) } else { ("continuous", "") };
        s += &format!(
            r#"<joint name="j{i}" type="{kind}"><origin xyz="{} {} {}" rpy="{} {} {}"/><parent link="{parent}"/><child link="l{i}"/><axis xyz="{} {} {}"/>{limit}</joint>"#,
            p.origin_xyz[0], p.origin_xyz[1], p.origin_xyz[2], p.origin_rpy[0], p.origin_rpy[1], p.origin_rpy[2], p.axis[0], p.axis[1], p.axis[2]
        );
    }
    s + "</robot>"
}

/// The test's own rotation for URDF rpy: a rotation about fixed X, then Y, then Z, built from
/// nalgebra's axis-angle rotations (not the crate's rpy code).
fn rot_rpy(r: [f64; 3]) -> Matrix3<f64> {
    let about = |axis: Vector3<f64>, a: f64| *Rotation3::from_axis_angle(&Unit::new_normalize(axis), a).matrix();
    about(Vector3::z(), r[2]) * about(Vector3::y(), r[1]) * about(Vector3::x(), r[0])
}

/// World centre of mass, world rotation of the inertia frame and the inertia of each link.
fn brute_fk(specs: &[Spec], q: &[f64]) -> Vec<(Vector3<f64>, Matrix3<f64>)> {
    let (mut rot, mut pos) = (Matrix3::identity(), Vector3::zeros());
    let mut out = Vec::new();
    for (p, &qi) in specs.iter().zip(q) {
        pos += rot * Vector3::from(p.origin_xyz);
        rot *= rot_rpy(p.origin_rpy);
        let axis = Unit::new_normalize(Vector3::from(p.axis));
        if p.prismatic {
            pos += rot * (axis.into_inner() * qi);
        } else {
            rot *= *Rotation3::from_axis_angle(&axis, qi).matrix();
        }
        out.push((pos + rot * Vector3::from(p.com), rot * rot_rpy(p.com_rpy)));
    }
    out
}

fn brute_kinetic(specs: &[Spec], q: &[f64], qd: &[f64]) -> f64 {
    let h = 1e-6;
    let shifted = |s: f64| -> Vec<f64> { q.iter().zip(qd).map(|(a, b)| a + s * h * b).collect() };
    let (plus, minus, at) = (brute_fk(specs, &shifted(1.0)), brute_fk(specs, &shifted(-1.0)), brute_fk(specs, q));
    let mut t = 0.0;
    for (i, p) in specs.iter().enumerate() {
        let v = (plus[i].0 - minus[i].0) / (2.0 * h);
        let rdot = (plus[i].1 - minus[i].1) / (2.0 * h);
        let w_hat = rdot * at[i].1.transpose();
        let w = Vector3::new(w_hat[(2, 1)] - w_hat[(1, 2)], w_hat[(0, 2)] - w_hat[(2, 0)], w_hat[(1, 0)] - w_hat[(0, 1)]) * 0.5;
        let [xx, xy, xz, yy, yz, zz] = p.inertia;
        let i_local = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
        let i_world = at[i].1 * i_local * at[i].1.transpose();
        t += 0.5 * p.mass * v.norm_squared() + 0.5 * w.dot(&(i_world * w));
    }
    t
}

fn brute_potential(specs: &[Spec], q: &[f64]) -> f64 {
    brute_fk(specs, q).iter().zip(specs).map(|((c, _), p)| p.mass * G * c.z).sum()
}

#[test]
fn any_axis_and_rpy_match_a_brute_force_computation() {
    let specs = specs();
    let n = specs.len();
    let c = load(&specs_urdf(&specs)).unwrap();
    assert_eq!(c.dof(), n);
    assert!((c.joints[4].axis - Vector3::repeat(1.0 / 3f64.sqrt())).norm() < 1e-15, "axis not normalized");
    let model = Model::from_chain(&c);
    let mut data = Data::new(&model);
    let mut rng = TestRng(51);
    for _ in 0..5 {
        let q: Vec<f64> = (0..n).map(|i| if specs[i].prismatic { rng.range(-0.4, 0.4) } else { rng.range(-3.0, 3.0) }).collect();
        let m = crba(&model, &mut data, &q).clone();
        // M from the kinetic energy by polarization: M_ii = 2 T(e_i), M_ij = T(e_i + e_j) - T(e_i) - T(e_j).
        let e = |i: usize, j: Option<usize>| -> Vec<f64> { (0..n).map(|k| if k == i || Some(k) == j { 1.0 } else { 0.0 }).collect() };
        let t1: Vec<f64> = (0..n).map(|i| brute_kinetic(&specs, &q, &e(i, None))).collect();
        for i in 0..n {
            assert!((m[(i, i)] - 2.0 * t1[i]).abs() < 1e-7, "M[{i}{i}] = {} vs brute force {}", m[(i, i)], 2.0 * t1[i]);
            for j in 0..i {
                let mij = brute_kinetic(&specs, &q, &e(i, Some(j))) - t1[i] - t1[j];
                assert!((m[(i, j)] - mij).abs() < 1e-7, "M[{i}{j}] = {} vs brute force {mij}", m[(i, j)]);
            }
        }
        // G = dV/dq by central differences of the brute-force potential.
        let g = gravity(&model, &mut data, &q).clone();
        for i in 0..n {
            let h = 1e-6;
            let (mut a, mut b) = (q.clone(), q.clone());
            a[i] += h;
            b[i] -= h;
            let gi = (brute_potential(&specs, &a) - brute_potential(&specs, &b)) / (2.0 * h);
            assert!((g[i] - gi).abs() < 1e-6, "G[{i}] = {} vs brute force {gi}", g[i]);
        }
    }
}

// ---------------------------------------------------------------- meshes

#[test]
fn a_mesh_visual_whose_file_is_missing_loads_with_a_notice() {
    let dir = Scratch::new("chain-mesh");
    std::fs::write(dir.join("present.stl"), b"solid x\nendsolid x\n").unwrap();
    let text = format!(
        r#"<robot name="meshy"><link name="base"><visual><geometry><mesh filename="present.stl"/></geometry></visual></link>
  <link name="arm">{}<visual><geometry><mesh filename="meshes/missing.stl" scale="0.001 0.001 0.001"/></geometry></visual>
  <collision><geometry><mesh filename="package://pkg/meshes/arm.dae"/></geometry></collision></link>
  <joint name="j" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/></joint></robot>"#,
        inertial(1.0, "0.3 0 0", "0 0 0", [0.01, 0.01, 0.01])
    );
    let path = dir.join("meshy.urdf");
    std::fs::write(&path, text).unwrap();
    let c = Chain::from_file(&path, None, &[]).unwrap();
    assert_eq!(c.dof(), 1);
    let notice = c.notices.iter().find(|n| n.contains("mesh")).expect("a mesh notice");
    assert!(notice.contains("meshes/missing.stl") && notice.contains("package://pkg/meshes/arm.dae"), "{notice}");
    assert!(!notice.contains("present.stl"), "a file that exists is reported missing: {notice}");
    // The dynamics runs.
    let mut p = ChainPlant::new(Model::from_chain(&c), 1e-3);
    p.step(&[1.0]).unwrap();
    assert!(p.qd()[0] > 0.0);
    std::fs::remove_dir_all(&dir).ok();
}

// ---------------------------------------------------------------- every named error

fn simple(extra_links: &str, extra_joints: &str) -> String {
    format!(
        r#"<robot name="e"><link name="base"/><link name="a">{}</link>{extra_links}
  <joint name="ja" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>{extra_joints}</robot>"#,
        inertial(1.0, "0.1 0 0", "0 0 0", [0.01, 0.01, 0.01])
    )
}

fn finger() -> String {
    simple(
        &format!(r#"<link name="f">{}</link><link name="frame"/>"#, inertial(0.1, "0 0 0", "0 0 0", [1e-4, 1e-4, 1e-4])),
        r#"<joint name="jf" type="prismatic"><parent link="a"/><child link="f"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="1" velocity="1"/></joint>
  <joint name="jframe" type="fixed"><parent link="base"/><child link="frame"/></joint>"#,
    )
}

#[test]
fn every_bad_input_has_its_named_error() {
    // Not XML; no file.
    assert!(matches!(load("<robot name='x'><link"), Err(ChainError::Parse { .. })));
    assert!(matches!(Chain::from_file(arms_dir().join("absent.urdf"), None, &[]), Err(ChainError::Read { file, .. }) if file.ends_with("absent.urdf")));
    // A loop: a -> b -> c -> a (every link has one parent, none is the root).
    let looped = r#"<robot name="l"><link name="a"/><link name="b"/><link name="c"/>
  <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
  <joint name="bc" type="fixed"><parent link="b"/><child link="c"/></joint>
  <joint name="ca" type="fixed"><parent link="c"/><child link="a"/></joint></robot>"#;
    match load(looped) {
        Err(ChainError::Loop { links, .. }) => assert_eq!(links.len(), 4, "{links:?}"),
        other => panic!("expected Loop, got {other:?}"),
    }
    // Two parents (a closed chain).
    let two_parents = simple(r#"<link name="b"/>"#, r#"<joint name="j1" type="fixed"><parent link="base"/><child link="b"/></joint><joint name="j2" type="fixed"><parent link="a"/><child link="b"/></joint>"#);
    match load(&two_parents) {
        Err(ChainError::MultipleParents { link, joints, .. }) => {
            assert_eq!(link, "b");
            assert_eq!(joints, ["j1", "j2"]);
        }
        other => panic!("expected MultipleParents, got {other:?}"),
    }
    // Two roots.
    assert!(matches!(load(&simple(r#"<link name="stray"/>"#, "")), Err(ChainError::Roots { roots, .. }) if roots == ["base", "stray"]));
    // No actuated joint to the tip.
    let fixed_only = r#"<robot name="f"><link name="a"/><link name="b"/><joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint></robot>"#;
    assert!(matches!(load(fixed_only), Err(ChainError::NoActuatedJoints { .. })));
    // A moving link without inertia (no <inertial>, nothing welded to it).
    let massless = r#"<robot name="m"><link name="base"/><link name="a"/>
  <joint name="ja" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint></robot>"#;
    match load(massless) {
        Err(e @ ChainError::MovingLinkWithoutInertia { .. }) => assert!(e.to_string().contains("'a'") && e.to_string().contains("'ja'"), "{e}"),
        other => panic!("expected MovingLinkWithoutInertia, got {other:?}"),
    }
    // ... but a massless frame welded to a massive link is fine, and so is one on the base.
    let massive_child = massless.replace("</robot>", &format!(
        r#"<link name="tool">{}</link><joint name="jt" type="fixed"><parent link="a"/><child link="tool"/><origin xyz="0.2 0 0"/></joint></robot>"#,
        inertial(0.4, "0 0 0", "0 0 0", [1e-3, 1e-3, 1e-3])
    ));
    assert!((load(&massive_child).unwrap().joints[0].body.mass - 0.4).abs() < 1e-15);

    // Locks.
    let text = finger();
    let lock = |name: &str, v: f64| Chain::from_urdf_str(&text, "finger", Some("a"), &[(name.to_string(), v)]);
    assert!(matches!(lock("nope", 0.0), Err(ChainError::UnknownLockJoint { joint, .. }) if joint == "nope"));
    assert!(matches!(lock("jframe", 0.0), Err(ChainError::LockNotMovable { joint, kind, .. }) if joint == "jframe" && kind == "fixed"));
    assert!(matches!(lock("ja", 0.0), Err(ChainError::LockOnChain { joint, .. }) if joint == "ja"));
    assert!(matches!(lock("jf", 0.05), Err(ChainError::LockOutsideLimits { joint, value, upper, .. }) if joint == "jf" && value == 0.05 && upper == 0.04));
    assert!(matches!(lock("jf", f64::NAN), Err(ChainError::LockOutsideLimits { .. })));
    assert!(lock("jf", 0.02).is_ok());
    let twice = Chain::from_urdf_str(&text, "finger", Some("a"), &[("jf".into(), 0.01), ("jf".into(), 0.02)]);
    assert!(matches!(twice, Err(ChainError::DuplicateLock { .. })));

    // Values out of their domain.
    let bad_axis = simple("", "").replace(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 0 0"/>"#);
    assert!(matches!(load(&bad_axis), Err(ChainError::Invalid { element, .. }) if element.contains("<axis>")));
    let bad_limits = simple("", "").replace(r#"lower="-1" upper="1""#, r#"lower="1" upper="-1""#);
    assert!(matches!(load(&bad_limits), Err(ChainError::Invalid { element, .. }) if element.contains("<limit>")));
    let unknown_link = simple("", r#"<joint name="jx" type="fixed"><parent link="a"/><child link="ghost"/></joint>"#);
    assert!(matches!(load(&unknown_link), Err(ChainError::Invalid { reason, .. }) if reason.contains("ghost")));

    // A nominal chain that differs.
    let truth = Chain::from_file(arms_dir().join("three_link.urdf"), None, &[]).unwrap();
    let other = Chain::from_file(arms_dir().join("ur5.urdf"), None, &[]).unwrap();
    assert!(matches!(truth.check_nominal(&other), Err(ChainError::NominalMismatch { reason, .. }) if reason.contains("6 actuated")));
    let mut renamed = truth.clone();
    renamed.joints[1].name = "elbow".into();
    assert!(matches!(truth.check_nominal(&renamed), Err(ChainError::NominalMismatch { reason, .. }) if reason.contains("elbow")));
    let mut retyped = truth.clone();
    retyped.joints[2].kind = ChainJointKind::Prismatic { lower: -1.0, upper: 1.0 };
    assert!(matches!(truth.check_nominal(&retyped), Err(ChainError::NominalMismatch { reason, .. }) if reason.contains("prismatic")));
    let payload = Chain::from_file(arms_dir().join("three_link_payload.urdf"), None, &[]).unwrap();
    assert!(payload.check_nominal(&truth).is_ok());
}

// ---------------------------------------------------------------- the shipped arms

#[test]
fn every_shipped_arm_loads_with_its_published_numbers() {
    let expect = [
        ("three_link.urdf", None, 3, "link3"),
        ("three_link_payload.urdf", None, 3, "payload"),
        ("ur5.urdf", None, 6, "tool0"),
        ("ur5_payload.urdf", None, 6, "payload"),
        ("panda.urdf", None, 7, "panda_link8"),
        ("panda_payload.urdf", None, 7, "payload"),
        ("panda_hand.urdf", Some("panda_hand_tcp"), 7, "panda_hand_tcp"),
        ("mesh_arm/urdf/mesh_arm.urdf", None, 3, "link3"),
    ];
    let mut files: Vec<String> = std::fs::read_dir(arms_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        // The mesh arm is a ROS package folder; its URDF is listed by its path inside it.
        .map(|f| if f == "mesh_arm" { "mesh_arm/urdf/mesh_arm.urdf".to_string() } else { f })
        .collect();
    files.sort();
    let mut listed: Vec<String> = expect.iter().map(|e| e.0.to_string()).collect();
    listed.sort();
    assert_eq!(files, listed, "urdf/arms holds an arm this test does not check");
    for (file, tip, dof, tip_link) in expect {
        let c = Chain::from_file(arms_dir().join(file), tip, &[]).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!((c.dof(), c.tip.as_str()), (dof, tip_link), "{file}");
    }
    // Published totals of the moving links: UR5 3.7 + 8.393 + 2.33 + 1.219 + 1.219 + 0.1879 kg;
    // Panda links 1-7 4.970684 + 0.646926 + 3.228604 + 3.587895 + 1.225946 + 1.666555 + 0.735522 kg.
    let moving = |f: &str| Chain::from_file(arms_dir().join(f), None, &[]).unwrap().joints.iter().map(|j| j.body.mass).sum::<f64>();
    assert!((moving("ur5.urdf") - 17.0489).abs() < 1e-12);
    assert!((moving("ur5_payload.urdf") - 19.0489).abs() < 1e-12);
    assert!((moving("panda.urdf") - 16.062132).abs() < 1e-12);
    assert!((moving("panda_payload.urdf") - 17.062132).abs() < 1e-12);
    let ur5 = Chain::from_file(arms_dir().join("ur5.urdf"), None, &[]).unwrap();
    let efforts: Vec<f64> = ur5.joints.iter().map(|j| j.effort).collect();
    assert_eq!(efforts, [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]);
    let panda = Chain::from_file(arms_dir().join("panda.urdf"), None, &[]).unwrap();
    assert_eq!(panda.joints[3].kind, ChainJointKind::Revolute { lower: -3.0718, upper: -0.0698 });
}

// ---------------------------------------------------------------- no panic on bad text

#[test]
fn mutated_descriptions_give_errors_not_panics() {
    // 400 mutations of the real-style Panda: a span cut out, or a number replaced by an
    // out-of-domain one. Each must load or fail with a ChainError; a loaded chain's model runs.
    let text = std::fs::read_to_string(arms_dir().join("panda_hand.urdf")).unwrap();
    let bytes: Vec<usize> = text.char_indices().map(|(i, _)| i).collect();
    let mut rng = TestRng(61);
    let (mut ok, mut refused) = (0, 0);
    for k in 0..400 {
        let a = bytes[(rng.next_f64() * bytes.len() as f64) as usize];
        let mutated = if k % 2 == 0 {
            let b = (a + 1 + (rng.next_f64() * 40.0) as usize).min(text.len());
            let b = (b..=text.len()).find(|&i| text.is_char_boundary(i)).unwrap_or(text.len());
            format!("{}{}", &text[..a], &text[b..])
        } else {
            let bad = ["nan", "-1", "1e309", "0", "-0.5", "inf", ""][(rng.next_f64() * 7.0) as usize];
            match text[a..].find('"') {
                Some(i) => {
                    let start = a + i + 1;
                    let end = text[start..].find('"').map_or(start, |e| start + e);
                    format!("{}{bad}{}", &text[..start], &text[end..])
                }
                None => text.clone(),
            }
        };
        let result = std::panic::catch_unwind(|| {
            let c = Chain::from_urdf_str(&mutated, "mutant", Some("panda_hand_tcp"), &[])?;
            let model = Model::from_chain(&c);
            let mut data = Data::new(&model);
            let q = vec![0.1; model.nv()];
            let _ = crba(&model, &mut data, &q);
            let _ = gravity(&model, &mut data, &q);
            Ok::<_, ChainError>(())
        });
        match result {
            Ok(Ok(())) => ok += 1,
            Ok(Err(_)) => refused += 1,
            Err(_) => panic!("mutation {k} panicked"),
        }
    }
    assert!(ok > 0 && refused > 0, "{ok} loaded, {refused} refused");
}

/// A link's position in the root frame at `q`.
fn link_position(chain: &Chain, link: &str, q: &[f64]) -> Vector3<f64> {
    let model = Model::from_chain(chain);
    let mut data = Data::new(&model);
    let world = forward_kinematics(&model, &mut data, q).to_vec();
    let (body, pose) = chain.link_frame(link).unwrap();
    match body {
        Some(k) => world[k].compose(&pose).pos,
        None => pose.pos,
    }
}

#[test]
fn the_shipped_kinematics_put_the_tools_where_the_makers_do() {
    // UR5 at q = 0, from UR's DH table: in the DH base frame tool0 is at (a2 + a3, -(d4 + d6),
    // d1 - d5) = (-0.81725, -0.19145, -0.005491) m; base_link is that frame turned by pi about z.
    let ur5 = Chain::from_file(arms_dir().join("ur5.urdf"), None, &[]).unwrap();
    let p = link_position(&ur5, "tool0", &[0.0; 6]);
    assert!((p - Vector3::new(0.81725, 0.19145, 0.089159 - 0.09465)).norm() < 1e-12, "ur5 tool0 at {p}");
    // Panda at q = 0 (franka_arm.xacro): the flange is 0.088 m forward and
    // 0.333 + 0.316 + 0.384 - 0.107 = 0.926 m up; the hand's TCP 0.1034 m further down.
    let panda = Chain::from_file(arms_dir().join("panda_hand.urdf"), Some("panda_hand_tcp"), &[]).unwrap();
    let p = link_position(&panda, "panda_link8", &[0.0; 7]);
    assert!((p - Vector3::new(0.088, 0.0, 0.926)).norm() < 1e-12, "panda flange at {p}");
    let t = link_position(&panda, "panda_hand_tcp", &[0.0; 7]);
    assert!((t - Vector3::new(0.088, 0.0, 0.926 - 0.1034)).norm() < 1e-12, "panda tcp at {t}");
    assert_eq!(panda.link_frame("world"), Some((None, armlab::chain::Pose::IDENTITY)));
    assert!(panda.link_frame("nowhere").is_none());
}
