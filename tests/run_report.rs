//! Issue 22, item 4: runs did not say what they chose, nor what went wrong. A joint held still
//! by its dry friction (the URDF's 1 N m against SMC's largest torque of about 0.01 N m on a
//! light joint) was reported with status ok and nothing else; the header named no tip, joints,
//! locks, reference or disturbance; the resolved scenario left out the tip and the joints the
//! chain welded by itself.
//!
//! The arm here is written in the test: two revolute joints about z (a horizontal plane, so no
//! gravity torque), a 1 kg link and a 10 g link whose joint `j2` has 1 N m of dry friction, and
//! a 2 g jaw `j3` beyond `link2`. Run with `--tip link2`, the jaw is welded by the chain, not
//! by the user. The light joint's commanded torques are those of a 10 g, 0.1 m link tracking
//! a sine: its inertia about j2 is about 0.012 kg x (0.05 m)^2 + 1e-5 = 4e-5 kg m^2, so even
//! 100 rad/s^2 asks for 4e-3 N m, far under the friction: it cannot follow.

mod common;
use common::scratch::Scratch;
use armlab::run::LogOptions;
use armlab::execute::run;
use armlab::scenario::Scenario;
use common::CappedOutput;
use foxglove::messages::Log;
use foxglove::Decode;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// `common::HELD_BY_FRICTION` with a light jaw beyond link2 (its joint j3 locked by `--tip link2`).
const JAW: &str = r#"  <joint name="j3" type="revolute">
    <parent link="link2"/><child link="jaw"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0.5" effort="1" velocity="1"/>
  </joint>
  <link name="jaw">
    <inertial><origin xyz="0.01 0 0"/><mass value="0.002"/><inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial>
  </link>
</robot>"#;

fn tmp(name: &str) -> Scratch {
    Scratch::new(&format!("run-report-{name}"))
}

fn held_urdf(dir: &Path) -> PathBuf {
    let p = dir.join("held.urdf");
    std::fs::write(&p, common::HELD_BY_FRICTION.replace("</robot>", JAW)).unwrap();
    p
}

fn armlab(dir: &Path, args: &[&str]) -> (bool, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_armlab")).current_dir(dir).args(args).stdin(Stdio::null()).output_capped();
    (o.status.success(), String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn a_joint_held_by_dry_friction_is_a_warning_and_a_log_event_naming_the_cause() {
    let dir = tmp("held");
    let s = Scenario { urdf: held_urdf(&dir), tip: Some("link2".into()), duration: 2.0, ..Scenario::default() };
    let mcap = dir.join("held.mcap");
    let r = run(&s, &LogOptions { mcap: Some(mcap.clone()), ..Default::default() }).unwrap();
    assert_eq!(r.status, "ok");
    // Precondition (the hand estimate above): the light joint was never commanded 0.1 N m.
    assert!(r.metrics.max_abs_tau[1] < 0.1 && r.metrics.saturated_fraction[1] == 0.0, "{:?}", r.metrics);
    let held: Vec<&String> = r.warnings.iter().filter(|w| w.contains("does not follow")).collect();
    assert_eq!(held.len(), 1, "only j2 is held, j1 follows: {:?}", r.warnings);
    let w = held[0];
    assert!(w.starts_with("joint 'j2' does not follow its reference: its position span"), "{w}");
    let prefix = "dry friction 1 N m exceeds the largest commanded torque ";
    let at = w.find(prefix).unwrap_or_else(|| panic!("the cause is not named: {w}")) + prefix.len();
    let number: f64 = w[at..].split(' ').next().unwrap().parse().unwrap();
    // Unsaturated, the commanded torque is the applied one, which the measures record apart.
    let applied = r.metrics.max_abs_tau[1];
    assert!((number - applied).abs() <= 1e-3 * applied, "warning says {number}, the measures {applied}");
    // In the report's JSON.
    assert!(r.to_json()["warnings"].as_array().unwrap().iter().any(|v| v == w.as_str()));
    // And in the log, as a warning event, read back with CRC checks.
    let events: Vec<Log> = armlab::log::read::read_validated(&mcap)
        .unwrap()
        .iter()
        .filter(|m| m.channel.topic == "/log")
        .map(|m| Log::decode(&m.data[..]).unwrap())
        .collect();
    let event = events.iter().find(|e| e.message.contains("does not follow")).unwrap_or_else(|| panic!("no /log event: {:?}", events.iter().map(|e| &e.message).collect::<Vec<_>>()));
    assert_eq!(&event.message, w);
    assert!(event.message.contains("dry friction 1 N m exceeds the largest commanded torque"));
    assert_eq!(event.level, foxglove::messages::log::Level::Warning as i32);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_header_says_what_the_run_chose_before_it_runs() {
    let dir = tmp("header");
    let urdf = held_urdf(&dir);
    let (ok, out, err) = armlab(&dir, &["run", "--urdf", urdf.to_str().unwrap(), "--tip", "link2", "--duration", "0.5", "--no-log"]);
    assert!(ok, "{err}");
    let line = |text: &str| out.lines().position(|l| l.contains(text)).unwrap_or_else(|| panic!("no line with '{text}' in:\n{out}"));
    let table = line("ISE (rad^2 s)");
    for want in [
        "chain: root 'base_link', tip 'link2' (as given)",
        "joints: 1 j1 (revolute), 2 j2 (revolute)",
        "locked joints: j3 = 0 (beyond the tip)",
        "reference: c + a sin(w t + phi) with c [",
        "disturbance: uniform in +-[",
        "engine: 3 it, limits near",
        "nominal model: the URDF's rigid bodies, without friction",
    ] {
        assert!(line(want) < table, "'{want}' is printed before the run's table:\n{out}");
    }
    assert!(err.contains("warning: joint 'j2' does not follow its reference"), "{err}");
    // The paper's arm: its own chain, reference and disturbance.
    let (ok, out, err) = armlab(&dir, &["run", "--urdf", common::urdf_path("two_link.urdf").to_str().unwrap(), "--duration", "0.2", "--no-log"]);
    assert!(ok, "{err}");
    for want in [
        "chain: root 'base_link', tip 'link2' (default",
        "joints: 1 joint1 (continuous), 2 joint2 (continuous)",
        "locked joints: none",
        "centres [1.5708, 0] rad, amplitudes [1.0472, 1.0472] rad, w 0.5 rad/s",
        "disturbance: uniform in +-[1, 1]",
        "engine: 6 it, limits always",
        "nominal model: the paper's closed form",
    ] {
        assert!(out.contains(want), "'{want}' in:\n{out}");
    }
    assert!(!err.contains("does not follow"), "the paper's arm follows: {err}");
    // Joint 1 starts pi/6 from its reference and SMC needs about 1.5 s to bring it within the
    // 0.02 rad band (the README's table): in 0.2 s it never settles, which is `> T`, not 0.2.
    let settle = out.lines().find(|l| l.contains("settling time (s)")).unwrap();
    assert!(settle.contains("> 0.2000 (never)") && !settle.contains("0.200000"), "{settle}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_resolved_scenario_has_one_engine_field_and_every_choice_and_reruns() {
    let dir = tmp("rerun");
    let urdf = held_urdf(&dir);
    let (ok, _, err) = armlab(&dir, &["run", "--urdf", urdf.to_str().unwrap(), "--tip", "link2", "--duration", "0.5", "--no-log", "--metrics", "m.json"]);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(dir.join("m.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let s = &v["scenario"];
    assert_eq!(text.matches("\"solver_iterations\"").count(), 1, "one engine field:\n{text}");
    assert!(s.get("solver_iterations").is_none() && s["engine"]["solver_iterations"] == armlab::scenario::CHAIN_SOLVER_ITERATIONS, "{s}");
    assert_eq!(s["tip"], "link2", "{s}");
    // The jaw the chain welded by itself (the user gave no --lock) is recorded with its value.
    assert_eq!(s["locks"], serde_json::json!([["j3", 0.0]]), "{s}");
    // The arm's default reference and disturbance, one value per joint.
    for k in ["center", "amplitude", "omega", "phase"] {
        assert_eq!(s["reference"][k].as_array().map(Vec::len), Some(2), "reference.{k}: {s}");
    }
    assert_eq!(s["disturbance"].as_array().map(Vec::len), Some(2), "{s}");
    // `rerun` of the metrics gives the same numbers.
    let (ok, out, err) = armlab(&dir, &["rerun", "m.json", "--out", "again"]);
    assert!(ok && out.contains("identical to the report"), "{out}{err}");
    // A scenario with the old top-level field is refused by name, in a report and in TOML.
    let mut old = v.clone();
    old["scenario"]["solver_iterations"] = 6.into();
    std::fs::write(dir.join("old.json"), old.to_string()).unwrap();
    let (ok, out, err) = armlab(&dir, &["rerun", "old.json", "--out", "again"]);
    assert!(!ok && err.contains("old.json") && err.contains("`solver_iterations`") && err.contains("`[engine] solver_iterations`"), "{out}{err}");
    std::fs::write(dir.join("old.toml"), "solver_iterations = 6\n").unwrap();
    let (ok, out, err) = armlab(&dir, &["run", "--scenario", "old.toml", "--duration", "0.1", "--no-log"]);
    assert!(!ok && err.contains("old.toml") && err.contains("`[engine] solver_iterations`"), "{out}{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Two levels (issue 32, item 4): a default the run took is a notice (`armlab: notice:` and the
/// JSON's `notices`), never a warning, so that a script counting warnings counts faults only.
/// The shipped Panda hand's default chain locks its two fingers (a gripper branch).
#[test]
fn a_default_the_run_took_is_a_notice_not_a_warning() {
    let dir = tmp("notices");
    let m = dir.join("m.json");
    let urdf = common::urdf_path("arms/panda_hand.urdf");
    let o = Command::new(env!("CARGO_BIN_EXE_armlab"))
        .current_dir(&*dir)
        .env("ARMLAB_CACHE_DIR", dir.join("cache"))
        .args(["run", "--urdf", urdf.to_str().unwrap(), "--controller", "smc", "--duration", "0.05", "--no-log", "--metrics", m.to_str().unwrap()])
        .stdin(Stdio::null())
        .output_capped();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let notice = err.lines().find(|l| l.contains("read as a gripper")).unwrap_or_else(|| panic!("no gripper notice in:\n{err}"));
    assert!(notice.starts_with("armlab: notice: ") && notice.contains("panda_finger_joint1"), "{notice}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&m).unwrap()).unwrap();
    let listed = |key: &str| json[key].as_array().map_or(Vec::new(), |a| a.iter().map(|v| v.as_str().unwrap().to_string()).collect::<Vec<_>>());
    assert!(listed("notices").iter().any(|n| n.contains("read as a gripper")), "{json}");
    assert!(listed("warnings").iter().all(|w| !w.contains("read as a gripper")), "{json}");
}
