//! A root link named `world` (common in ROS descriptions) is the log's world frame (issue 20,
//! item 3): no transform from a frame to itself on `/tf` or `/tf_static` (Lichtblick drops a
//! `world -> world` transform as a cycle), and every frame of the log still reaches `world`.
//! Every `/tf` and `/tf_static` message of a run's MCAP log is read back with CRC checks, on
//! a description written here, on the shipped Panda with its hand (root `world`), and on the
//! paper's arm (root `base_link`, which keeps its static `world -> base_link`).

#[path = "support/scratch.rs"]
mod scratch;
use scratch::Scratch;
use armlab::log::read::read_validated;
use armlab::run::{LogOptions, Setup};
use armlab::scenario::{ControllerKind, Scenario};
use foxglove::messages::FrameTransforms;
use foxglove::Decode;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Two revolute joints under a `world` root, through a fixed `world_joint` to `base_link`.
const WORLD_ROOTED: &str = r#"<?xml version="1.0"?>
<robot name="world_rooted">
  <link name="world"/>
  <joint name="world_joint" type="fixed"><parent link="world"/><child link="base_link"/><origin xyz="0 0 0.5"/></joint>
  <link name="base_link">
    <inertial><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="link1">
    <inertial><origin xyz="0.25 0 0"/><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
  </link>
  <link name="link2">
    <inertial><origin xyz="0.25 0 0"/><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
  </link>
  <joint name="joint1" type="revolute"><parent link="base_link"/><child link="link1"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="20" velocity="3"/></joint>
  <joint name="joint2" type="revolute"><parent link="link1"/><child link="link2"/><origin xyz="0.5 0 0"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="20" velocity="3"/></joint>
</robot>
"#;

/// A 1 s SMC run of `urdf` logged every step; every (parent, child) of every `/tf` and
/// `/tf_static` message, by topic.
fn transforms_of(urdf: &Path, tip: Option<&str>, name: &str) -> BTreeMap<String, Vec<(String, String)>> {
    let s = Scenario { urdf: urdf.to_path_buf(), tip: tip.map(String::from), controller: ControllerKind::Smc, duration: 1.0, log_every: 1, ..Scenario::default() };
    let setup = Setup::from_scenario(&s).unwrap();
    let dir = Scratch::new(&format!("world-root-{name}"));
    let path = dir.join(format!("{name}.mcap"));
    let out = armlab::execute::execute(&setup, armlab::execute::Driver::BuiltIn, &LogOptions { mcap: Some(path.clone()), force: true, record_tape: false, live: None }).unwrap();
    assert!(out.report.ok(), "{name}: {:?}", out.report.failure);
    let mut by_topic: BTreeMap<String, Vec<(String, String)>> = BTreeMap::new();
    let mut messages = 0;
    for m in read_validated(&path).unwrap() {
        let topic = m.channel.topic.clone();
        if topic == "/tf" || topic == "/tf_static" {
            messages += 1;
            let tf = FrameTransforms::decode(&m.data[..]).unwrap();
            by_topic.entry(topic).or_default().extend(tf.transforms.iter().map(|t| (t.parent_frame_id.clone(), t.child_frame_id.clone())));
        }
    }
    assert!(messages >= 1000, "{name}: {messages} transform messages for 1000 steps");
    by_topic
}

/// No frame its own parent; every frame reaches `world` by its parents, without a cycle; each
/// child has one parent over the whole log. Returns the frames.
fn check_tree(name: &str, by_topic: &BTreeMap<String, Vec<(String, String)>>) -> BTreeSet<String> {
    let mut parent: BTreeMap<&str, &str> = BTreeMap::new();
    for (topic, pairs) in by_topic {
        for (p, c) in pairs {
            assert_ne!(p, c, "{name}: {topic} has a transform from '{p}' to itself");
            let old = parent.insert(c, p);
            assert!(old.is_none() || old == Some(p.as_str()), "{name}: '{c}' has parents {old:?} and '{p}'");
        }
    }
    let frames: BTreeSet<String> = parent.iter().flat_map(|(c, p)| [c.to_string(), p.to_string()]).collect();
    for f in &frames {
        let (mut at, mut hops) = (f.as_str(), 0);
        while let Some(p) = parent.get(at) {
            at = p;
            hops += 1;
            assert!(hops <= parent.len(), "{name}: a cycle through '{f}'");
        }
        assert_eq!(at, "world", "{name}: '{f}' hangs from '{at}', not from world");
    }
    frames
}

#[test]
fn a_root_named_world_is_the_world_frame() {
    let dir = Scratch::new("world-root");
    let file = dir.join("world_rooted.urdf");
    std::fs::write(&file, WORLD_ROOTED).unwrap();
    let by_topic = transforms_of(&file, None, "world_rooted");
    let frames = check_tree("world_rooted", &by_topic);
    assert!(!by_topic.contains_key("/tf_static"), "no static transform is needed: {:?}", by_topic.get("/tf_static"));
    let want: BTreeSet<String> = ["world", "base_link", "link1", "link2"].map(String::from).into();
    assert_eq!(frames, want);
    // The shipped hand: root `world`, a fixed joint to panda_link0.
    let hand = Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf/arms/panda_hand.urdf");
    let by_topic = transforms_of(&hand, Some("panda_hand_tcp"), "panda_hand");
    let frames = check_tree("panda_hand", &by_topic);
    for f in ["world", "panda_link0", "panda_link7", "panda_hand_tcp", "panda_leftfinger", "panda_rightfinger"] {
        assert!(frames.contains(f), "panda_hand: no frame '{f}' in {frames:?}");
    }
    std::fs::remove_file(&file).ok();
}

#[test]
fn another_root_keeps_its_static_world_transform() {
    let paper = Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf/two_link.urdf");
    let by_topic = transforms_of(&paper, None, "paper");
    assert_eq!(by_topic["/tf_static"], [("world".to_string(), "base_link".to_string())]);
    let frames = check_tree("paper", &by_topic);
    assert!(frames.contains("link2"), "{frames:?}");
}
