//! Arms on torsos and mobile bases (issue 22, item 2): `--root LINK` starts the chain at any
//! link, the joints above it welded at 0 or their `--lock` value and listed with why; a link
//! welded to the fixed base whose inertia no body could have is a warning, not a refusal.
//! Descriptions written here: a mobile base with a wheel, a 1 mg antenna and a prismatic torso
//! carrying a 3-joint arm.

#[path = "support/scratch.rs"]
mod scratch;
use scratch::Scratch;
use armlab::chain::{Chain, ChainChoice, ChainError, LockedJoint, WeldReason};
use armlab::dynamics::{crba, forward_kinematics, Data, Model};
use armlab::scenario::{ControllerKind, NominalSpec, Scenario};
use armlab::Experiment;

const INERTIAL: &str = r#"<inertial><origin xyz="0 0 0.1"/><mass value="1.5"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial>"#;

/// The mobile manipulator. `torso` is the torso joint's element: the prismatic joint, or (for
/// the independent check) a fixed joint written at a height by hand. `antenna` is the antenna
/// link's inertia attributes.
fn mobile(torso: &str, antenna: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="mobile">
  <link name="base_link"><inertial><mass value="20"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="wheel"><inertial><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <joint name="wheel_joint" type="continuous"><parent link="base_link"/><child link="wheel"/><origin xyz="0 0.3 0.1"/><axis xyz="0 1 0"/></joint>
  <link name="antenna"><inertial><mass value="0.000001"/><inertia {antenna}/></inertial></link>
  <joint name="antenna_joint" type="fixed"><parent link="base_link"/><child link="antenna"/><origin xyz="-0.2 0 0.4"/></joint>
  <link name="torso_lift_link"><inertial><origin xyz="0 0 0.2"/><mass value="8"/><inertia ixx="0.3" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.1"/></inertial></link>
  {torso}
  <link name="l1">{INERTIAL}</link>
  <joint name="shoulder_pan" type="revolute"><parent link="torso_lift_link"/><child link="l1"/><origin xyz="0.1 0 0.4"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="60" velocity="2"/></joint>
  <link name="l2">{INERTIAL}</link>
  <joint name="shoulder_lift" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.2"/><axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="60" velocity="2"/></joint>
  <link name="l3">{INERTIAL}</link>
  <joint name="elbow" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0.3 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="40" velocity="2"/></joint>
  <link name="tool0"/>
  <joint name="tool_joint" type="fixed"><parent link="l3"/><child link="tool0"/><origin xyz="0.25 0 0"/></joint>
</robot>
"#
    )
}

const TORSO_PRISMATIC: &str = r#"<joint name="torso_lift_joint" type="prismatic"><parent link="base_link"/><child link="torso_lift_link"/><origin xyz="-0.05 0 0.38"/><axis xyz="0 0 1"/><limit lower="0" upper="0.4" effort="450" velocity="0.1"/></joint>"#;
const GOOD_ANTENNA: &str = r#"ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="1e-9""#;
/// Principal moments 1e-6, 0, 0: 1e-6 > 0 + 0 breaks the triangle inequality (no body's).
const BAD_ANTENNA: &str = r#"ixx="1e-6" ixy="0" ixz="0" iyy="0" iyz="0" izz="0""#;

fn rooted(text: &str, root: Option<&str>, locks: &[(&str, f64)]) -> Result<Chain, ChainError> {
    let locks: Vec<(String, f64)> = locks.iter().map(|(n, v)| (n.to_string(), *v)).collect();
    Chain::from_urdf_str_rooted(text, "mobile.urdf", root, None, &locks)
}

fn mass_matrix(c: &Chain, q: &[f64]) -> nalgebra::DMatrix<f64> {
    let model = Model::from_chain(c);
    let mut data = Data::new(&model);
    crba(&model, &mut data, q).clone()
}

/// Each body's origin in the base frame at `q` (m).
fn body_places(c: &Chain, q: &[f64]) -> Vec<nalgebra::Vector3<f64>> {
    let model = Model::from_chain(c);
    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, q).iter().map(|p| p.pos).collect()
}

#[test]
fn a_root_above_a_prismatic_torso_welds_it_at_its_lock_and_lists_it() {
    let text = mobile(TORSO_PRISMATIC, GOOD_ANTENNA);
    // Without --root the torso is an arm joint (the wheel, one joint, is no arm and is welded).
    let whole = rooted(&text, None, &[]).unwrap();
    assert_eq!(whole.joint_names(), ["torso_lift_joint", "shoulder_pan", "shoulder_lift", "elbow"]);
    // --lock on the torso is refused while it is on the chain, and names --root as the way out.
    let e = rooted(&text, None, &[("torso_lift_joint", 0.15)]).unwrap_err();
    assert!(matches!(e, ChainError::LockOnChain { .. }) && e.to_string().contains("--root"), "{e}");

    let c = rooted(&text, Some("torso_lift_link"), &[("torso_lift_joint", 0.15)]).unwrap();
    assert_eq!(c.joint_names(), ["shoulder_pan", "shoulder_lift", "elbow"]);
    assert_eq!((c.root.as_str(), c.chain_root.as_str(), c.tip.as_str()), ("base_link", "torso_lift_link", "tool0"));
    assert_eq!(
        c.locked,
        [
            LockedJoint { joint: "wheel_joint".into(), value: 0.0, reason: WeldReason::OffChain },
            LockedJoint { joint: "torso_lift_joint".into(), value: 0.15, reason: WeldReason::Lock },
        ]
    );
    let notice = c.notices.iter().find(|n| n.starts_with("chain starts at root 'torso_lift_link'")).expect("a notice for the root");
    assert!(notice.contains("'torso_lift_joint' at 0.15 (--lock)") && notice.contains("'base_link'"), "{notice}");
    // Without a lock the torso is welded at 0, "above the root".
    let at0 = rooted(&text, Some("torso_lift_link"), &[]).unwrap();
    assert!(at0.locked.contains(&LockedJoint { joint: "torso_lift_joint".into(), value: 0.0, reason: WeldReason::AboveRoot }), "{:?}", at0.locked);
    let line = ChainChoice::of(&c).header_line();
    assert_eq!(line, "chain: root 'torso_lift_link', tip 'tool0'; welded joints: wheel_joint = 0 (off the chain), torso_lift_joint = 0.15 (--lock)");

    // Independent check: the same URDF with the torso written by hand as a fixed joint 0.15 m
    // higher (origin z 0.38 + 0.15) has the same arm: M and every body's place in the base
    // frame agree at random states.
    let fixed = r#"<joint name="torso_lift_joint" type="fixed"><parent link="base_link"/><child link="torso_lift_link"/><origin xyz="-0.05 0 0.53"/></joint>"#;
    let by_hand = rooted(&mobile(fixed, GOOD_ANTENNA), None, &[]).unwrap();
    assert_eq!(by_hand.joint_names(), c.joint_names());
    let mut seed = 0x2545_f491_u64;
    for _ in 0..20 {
        let q: Vec<f64> = (0..3)
            .map(|_| {
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                (seed % 2000) as f64 / 1000.0 - 1.0
            })
            .collect();
        let (a, b) = (mass_matrix(&c, &q), mass_matrix(&by_hand, &q));
        assert!((&a - &b).amax() < 1e-12, "q {q:?}: {a} vs {b}");
        let (pa, pb) = (body_places(&c, &q), body_places(&by_hand, &q));
        assert!(pa.iter().zip(&pb).all(|(x, y)| (x - y).norm() < 1e-12), "q {q:?}: {pa:?} vs {pb:?}");
    }
    // At 0 the arm sits 0.15 m lower.
    let low = body_places(&at0, &[0.0; 3]);
    let high = body_places(&c, &[0.0; 3]);
    assert!((high[0].z - low[0].z - 0.15).abs() < 1e-12, "{high:?} vs {low:?}");
    // A tip above the root, and an unknown root, are refused by name.
    let e = Chain::from_urdf_str_rooted(&text, "mobile.urdf", Some("l2"), Some("l1"), &[]).unwrap_err();
    assert!(matches!(&e, ChainError::TipNotBelowRoot { tip, root, .. } if tip == "l1" && root == "l2"), "{e}");
    let e = Chain::from_urdf_str_rooted(&text, "mobile.urdf", Some("nowhere"), None, &[]).unwrap_err();
    assert!(e.to_string().contains("unknown root link 'nowhere'"), "{e}");
}

#[test]
fn smc_tracks_the_arm_above_the_locked_torso_within_its_boundary_layer() {
    let dir = Scratch::new("root");
    let path = dir.join("mobile.urdf");
    std::fs::write(&path, mobile(TORSO_PRISMATIC, GOOD_ANTENNA)).unwrap();
    let s = Scenario {
        urdf: path.clone(),
        root: Some("torso_lift_link".into()),
        locks: vec![("torso_lift_joint".into(), 0.15)],
        controller: ControllerKind::Smc,
        nominal: NominalSpec::Urdf,
        duration: 8.0,
        ..Scenario::default()
    };
    let r = Experiment::from_scenario(s).run().unwrap();
    assert!(r.ok(), "{:?}", r.report.failure);
    assert_eq!(r.joint_names, ["shoulder_pan", "shoulder_lift", "elbow"]);
    // The bound: with the URDF's own rigid bodies as the nominal model and a switching gain
    // (1.5 rad/s^2) above the disturbance (1 rad/s^2 of each joint's inertia), s enters the
    // boundary layer |s| <= delta = 0.05 rad/s and stays, so e = s / beta is at most
    // delta / beta = 0.05 / 5 = 0.01 rad once settled (the tail: the last 5 s).
    let tail = &r.metrics().max_abs_e_tail;
    for (name, e) in r.joint_names.iter().zip(tail) {
        assert!(*e < 0.01, "joint {name}: max |e| over the tail {e} rad, bound 0.01 rad");
    }
    eprintln!("max |e| over the last 5 s per joint: {tail:?} (bound 0.01 rad)");
    // The run records what it chose: the root, the tip and the torso's lock, with why.
    let sc = &r.report.scenario;
    assert_eq!((sc.root.as_deref(), sc.tip.as_deref()), (Some("torso_lift_link"), Some("tool0")));
    assert_eq!(sc.locks, [("wheel_joint".to_string(), 0.0), ("torso_lift_joint".to_string(), 0.15)]);
    assert_eq!(r.report.chain, ChainChoice {
        root: "torso_lift_link".into(),
        tip: "tool0".into(),
        welded: vec![
            LockedJoint { joint: "wheel_joint".into(), value: 0.0, reason: WeldReason::OffChain },
            LockedJoint { joint: "torso_lift_joint".into(), value: 0.15, reason: WeldReason::Lock },
        ],
    });
    // The resolved scenario reruns to the same numbers.
    let again = Experiment::from_scenario(sc.clone()).run().unwrap();
    assert_eq!(again.metrics().ise, r.metrics().ise);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_bad_inertia_welded_to_the_base_is_a_warning_but_on_a_moving_body_an_error() {
    let text = mobile(TORSO_PRISMATIC, BAD_ANTENNA);
    let c = rooted(&text, Some("torso_lift_link"), &[]).unwrap();
    assert_eq!(c.warnings.len(), 1, "{:?}", c.warnings);
    let w = &c.warnings[0];
    assert!(w.contains("link 'antenna'") && w.contains("triangle inequality") && w.contains("welded to the fixed base"), "{w}");
    // Its 1 mg is left out of the base: the base's mass is the rest's (20 + 2 + 8 kg).
    assert!((c.base.mass - 30.0).abs() < 1e-12, "base mass {}", c.base.mass);
    // The same antenna on the arm's last link moves with the arm: still refused.
    let moving = text.replace(r#"<parent link="base_link"/><child link="antenna"/>"#, r#"<parent link="l3"/><child link="antenna"/>"#);
    let e = rooted(&moving, Some("torso_lift_link"), &[]).unwrap_err();
    assert!(matches!(&e, ChainError::Invalid { element, .. } if element.contains("antenna")), "{e}");

    // A run on it starts (the engine takes the base as it is) and repeats the warning.
    let dir = Scratch::new("antenna");
    let path = dir.join("mobile.urdf");
    std::fs::write(&path, &text).unwrap();
    let s = Scenario { urdf: path, root: Some("torso_lift_link".into()), controller: ControllerKind::Smc, duration: 0.5, ..Scenario::default() };
    let r = Experiment::from_scenario(s).run().unwrap();
    assert!(r.ok(), "{:?}", r.report.failure);
    assert!(r.report.warnings.iter().any(|w| w.contains("link 'antenna'")), "{:?}", r.report.warnings);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_joint_welded_without_a_lock_sits_at_zero_or_at_its_nearer_limit() {
    // The torso welded above --root torso_lift_link, with no lock: at 0 when its limits hold 0,
    // else at the limit nearer 0 (MuJoCo's and Pinocchio's neutral configuration clamped into
    // the range). Worked by hand: [0, 0.4] -> 0; [0.1, 0.4] -> 0.1 (the lower);
    // [-0.4, -0.1] -> -0.1 (the upper, the nearer one); [-0.3, 0.2] -> 0.
    for (lower, upper, expected) in [(0.0, 0.4, 0.0), (0.1, 0.4, 0.1), (-0.4, -0.1, -0.1), (-0.3, 0.2, 0.0)] {
        let torso = TORSO_PRISMATIC.replace(r#"lower="0" upper="0.4""#, &format!(r#"lower="{lower}" upper="{upper}""#));
        let c = rooted(&mobile(&torso, GOOD_ANTENNA), Some("torso_lift_link"), &[]).unwrap();
        let value = c.lock_values().into_iter().find(|(j, _)| j == "torso_lift_joint").map(|(_, v)| v);
        assert_eq!(value, Some(expected), "limits [{lower}, {upper}]");
    }
}
