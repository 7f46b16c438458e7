//! A joint's `<limit>` as MuJoCo reads it (issue 20, item 1), on small descriptions written
//! here: `lower == upper` on a revolute or prismatic joint is no position limit (a notice naming
//! the joint; the engine must not freeze the joint at that value), `lower > upper` stays an
//! error naming the joint; a velocity of 0 or absent is no velocity limit. Through the chain,
//! `armlab inspect`'s text and JSON, the engine open loop, and a closed-loop run.

mod common;
use common::scratch::Scratch;

use armlab::chain::Chain;
use armlab::inspect::{run as inspect, InspectArgs};
use armlab::plant::engine::{EngineConfig, EngineSpec, LimitMode};
use armlab::plant::ChainRapierPlant;
use armlab::scenario::{ControllerKind, Scenario};
use armlab::Experiment;

/// The classic double pendulum the issue names: two revolute joints about y, each
/// `<limit lower="0" upper="0" effort="0" velocity="0"/>`, links of 1 kg and 1 m hanging down.
const DOUBLE_PENDULUM: &str = r#"<?xml version="1.0"?>
<robot name="double_pendulum">
  <link name="base_link">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="link1">
    <inertial><origin xyz="0 0 -0.5"/><mass value="1"/><inertia ixx="0.0833" ixy="0" ixz="0" iyy="0.0833" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="link2">
    <inertial><origin xyz="0 0 -0.5"/><mass value="1"/><inertia ixx="0.0833" ixy="0" ixz="0" iyy="0.0833" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 2" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0" effort="0" velocity="0"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 -1" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0" effort="0" velocity="0"/>
  </joint>
</robot>
"#;

/// A horizontal slider: a prismatic joint along x with `lower == upper == 0.1`, moving 2 kg,
/// and a revolute joint after it with an ordinary range and velocity.
const SLIDER: &str = r#"<?xml version="1.0"?>
<robot name="slider">
  <link name="base"/>
  <link name="cart">
    <inertial><origin xyz="0 0 0"/><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="arm">
    <inertial><origin xyz="0 0 0"/><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="base"/><child link="cart"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0.1" upper="0.1" effort="50" velocity="2"/>
  </joint>
  <joint name="turn" type="revolute">
    <parent link="cart"/><child link="arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="3"/>
  </joint>
</robot>
"#;

#[test]
fn equal_limits_and_zero_velocity_are_no_limit_in_the_chain_and_inspect() {
    let c = Chain::from_urdf_str(DOUBLE_PENDULUM, "double_pendulum.urdf", None, &[]).unwrap();
    assert_eq!(c.joint_names(), ["joint1", "joint2"]);
    for j in &c.joints {
        assert_eq!(j.kind.as_str(), "revolute", "the URDF's type stays");
        assert_eq!(j.kind.limits(), None, "{}: lower == upper is no position limit", j.name);
        assert!(j.limits_ignored());
        assert_eq!(j.velocity_limit(), f64::INFINITY);
        assert_eq!(j.effort_limit(), f64::INFINITY);
        for what in ["has equal lower and upper limits: no position limit", "has no velocity limit", "has no effort limit"] {
            let needle = format!("joint '{}' {what}", j.name);
            assert!(c.notices.iter().any(|n| n.starts_with(&needle)), "missing {needle:?} in {:?}", c.notices);
        }
    }
    // The text names "unlimited" and "none"; the JSON has null for each missing bound.
    let dir = Scratch::new("limits");
    let file = dir.join("double_pendulum.urdf");
    std::fs::write(&file, DOUBLE_PENDULUM).unwrap();
    let text = inspect(&InspectArgs { urdf: file.clone(), ..Default::default() }).unwrap();
    let row = text.lines().find(|l| l.contains(" joint1 ")).unwrap();
    assert!(row.contains("limits unlimited") && row.contains("effort none") && row.contains("velocity none"), "{row}");
    assert!(text.contains("notice: joint 'joint2' has equal lower and upper limits"), "{text}");
    let json: serde_json::Value = serde_json::from_str(&inspect(&InspectArgs { urdf: file.clone(), json: true, ..Default::default() }).unwrap()).unwrap();
    let j1 = json["chain"].as_array().and_then(|a| a.first()).cloned().unwrap_or_else(|| panic!("no chain array in {json}"));
    for key in ["lower", "upper", "effort", "velocity"] {
        assert!(j1[key].is_null(), "{key}: {}", j1[key]);
    }
    // The slider: the prismatic joint unlimited; the revolute one keeps its range and speed.
    let s = Chain::from_urdf_str(SLIDER, "slider.urdf", None, &[]).unwrap();
    assert_eq!((s.joints[0].kind.as_str(), s.joints[0].kind.limits()), ("prismatic", None));
    assert_eq!(s.joints[1].kind.limits(), Some((-1.0, 1.0)));
    assert_eq!((s.joints[0].velocity_limit(), s.joints[1].velocity_limit()), (2.0, 3.0));
    assert_eq!(s.notices.iter().filter(|n| n.contains("no position limit")).count(), 1, "{:?}", s.notices);
    assert!(!s.notices.iter().any(|n| n.contains("velocity")), "{:?}", s.notices);
    let sf = dir.join("slider.urdf");
    std::fs::write(&sf, SLIDER).unwrap();
    let json: serde_json::Value = serde_json::from_str(&inspect(&InspectArgs { urdf: sf, json: true, ..Default::default() }).unwrap()).unwrap();
    assert_eq!((json["chain"][1]["lower"].as_f64(), json["chain"][1]["velocity"].as_f64()), (Some(-1.0), Some(3.0)));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn lower_above_upper_stays_an_error_naming_the_joint() {
    let t = DOUBLE_PENDULUM.replacen(r#"<limit lower="0" upper="0" effort="0" velocity="0"/>
  </joint>
</robot>"#, r#"<limit lower="0.5" upper="-0.5" effort="0" velocity="0"/>
  </joint>
</robot>"#, 1);
    assert_ne!(t, DOUBLE_PENDULUM, "precondition: joint2's limit changed");
    let e = Chain::from_urdf_str(&t, "reversed.urdf", None, &[]).unwrap_err().to_string();
    assert!(e.starts_with("reversed.urdf: joint 'joint2' <limit>") && e.contains("0.5 > -0.5"), "{e}");
}

/// The engine of `text`'s chain with the limits always handed to rapier (so a [0, 0] range
/// would be enforced at every step).
fn engine_always(text: &str) -> (Chain, ChainRapierPlant) {
    let chain = Chain::from_urdf_str(text, "t.urdf", None, &[]).unwrap();
    let cfg = EngineConfig { limits: LimitMode::Always, ..EngineConfig::default() };
    let plant = ChainRapierPlant::with_config(text, &chain, 0.001, &cfg).unwrap();
    (chain, plant)
}

#[test]
fn the_engine_moves_a_joint_whose_range_is_read_as_no_limit() {
    // The slider pushed by 1 N from rest for 0.5 s, the revolute joint held at 0 (no torque,
    // nothing couples it: the turn axis is z through the cart's centre): x = 0.1 is no bound,
    // and x(t) = 1/2 (F / m) t^2 with m = 2 + 0.5 kg: 1/2 * 0.4 * 0.25 = 0.05 m.
    let (_, mut p) = engine_always(SLIDER);
    assert_eq!(p.limits_handed_over(), [false, true], "only the revolute range is rapier's");
    for _ in 0..500 {
        p.step(&[1.0, 0.0]);
    }
    let (mut q, mut qd) = ([0.0; 2], [0.0; 2]);
    p.state(&mut q, &mut qd);
    assert!((q[0] - 0.05).abs() < 0.002 && (qd[0] - 0.2).abs() < 0.002, "slide: x {} m, x' {} m/s (hand: 0.05, 0.2)", q[0], qd[0]);

    // The double pendulum from rest at q = 0 (hanging), joint 1 driven by 1 N m for 0.1 s:
    // q1 ~ 1/2 (M^-1 tau)_1 t^2, M from the links (hand: M11 = 0.0833 + 0.25 + 0.0833 + 2.25 =
    // 2.6666, M12 = 0.0833 + 0.5 = 0.8333, M22 = 0.0833 + 0.25 = 0.3333), (M^-1)_11 =
    // M22 / det = 0.3333 / 0.19438 = 1.7148: q1 = 0.5 * 1.7148 * 0.01 = 0.00857 rad (gravity's
    // restoring torque is second order over that swing).
    let (chain, mut p) = engine_always(DOUBLE_PENDULUM);
    assert_eq!(chain.dof(), 2);
    assert_eq!(p.limits_handed_over(), [false, false]);
    for _ in 0..100 {
        p.step(&[1.0, 0.0]);
    }
    p.state(&mut q, &mut qd);
    assert!((q[0] - 0.00857).abs() < 0.0005, "joint1: q {} rad (hand: 0.00857)", q[0]);
}

#[test]
fn a_run_on_the_double_pendulum_moves_and_tracks_each_joint() {
    // The default reference swings each unlimited joint 0 +- 0.5 rad at 0.5 rad/s; frozen at
    // [0, 0] a joint's error would reach 0.5 rad. The urdf preset's engine (limits near them);
    // a run refuses another limit mode here, since no joint has a limit left for it to act on
    // (the engine with limits always handed over is the test above).
    let dir = Scratch::new("limits-run");
    let file = dir.join("double_pendulum.urdf");
    std::fs::write(&file, DOUBLE_PENDULUM).unwrap();
    let always = Scenario { engine: Some(EngineSpec { limits: Some(LimitMode::Always), ..EngineSpec::default() }), urdf: file.clone(), ..Scenario::default() };
    let e = Experiment::from_scenario(always).run().unwrap_err().to_string();
    assert!(e.contains("engine.limits") && e.contains("none of its joints has a position limit"), "{e}");
    {
        let limits = "near";
        let s = Scenario { urdf: file.clone(), controller: ControllerKind::Smc, duration: 4.0, ..Scenario::default() };
        let r = Experiment::from_scenario(s).run().unwrap();
        assert!(r.ok(), "{limits:?}: {:?}", r.report.failure);
        for j in 0..2 {
            let q = r.q.column(j);
            let (lo, hi) = (q.min(), q.max());
            // sin(0.5 t) over 4 s reaches sin(pi/2) = 1 at t = pi: the swing is 0.5 rad up and
            // back, 0.5 * sin(2) = 0.45 rad at the end.
            assert!(hi > 0.45 && lo > -0.05, "{limits:?}: joint{} swept [{lo}, {hi}] rad, expected [0, 0.5]", j + 1);
            let late = r.max_abs_error_after(2.0)[j];
            assert!(late < 0.02, "{limits:?}: joint{} |e| {late} rad over the last 2 s", j + 1);
        }
        for name in ["joint1", "joint2"] {
            assert!(r.report.notices.iter().any(|w| w.contains(&format!("joint '{name}' has equal lower and upper limits"))), "{:?}", r.report.notices);
            assert!(r.report.warnings.iter().all(|w| !w.contains("equal lower and upper limits")), "a notice, not a warning: {:?}", r.report.warnings);
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}
