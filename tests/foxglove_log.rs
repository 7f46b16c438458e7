//! What Foxglove needs from a log, checked without the app (LOGGING.md "Validation"): every
//! channel reads back with CRC validation and every message decodes with its schema; schema
//! names are exact; log times are monotonic per channel; `FrameTransform.timestamp` equals log
//! time; quaternions are unit; every movable joint's child link is a child frame; forward
//! kinematics through `/tf` puts the tip where the model's kinematics says for the logged q;
//! `/robot_description` is the URDF that was run; JSON holds no null or non-finite value; every
//! topic the shipped layout refers to exists in the log.

mod common;
use common::scratch::Scratch;
use armlab::controller::Network;
use armlab::log::scene::decode_cdr_string;
use armlab::run::{LogOptions, Setup};
use armlab::scenario::{ControllerKind, Scenario};
use armlab::model::ArmParams;
use common::urdf_path;
use foxglove::messages::{FrameTransforms, JointStates, Log, SceneUpdate};
use foxglove::Decode;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector2};
use std::collections::{BTreeMap, BTreeSet};

fn read_all(path: &std::path::Path) -> Vec<mcap::Message<'static>> {
    armlab::log::read::read_validated(path).expect("CRC-checked read")
}

fn no_null(v: &serde_json::Value, at: &str) {
    match v {
        serde_json::Value::Null => panic!("null at {at}"),
        serde_json::Value::Number(n) => assert!(n.as_f64().is_some_and(f64::is_finite), "non-finite at {at}"),
        serde_json::Value::Array(a) => a.iter().enumerate().for_each(|(i, x)| no_null(x, &format!("{at}[{i}]"))),
        serde_json::Value::Object(o) => o.iter().for_each(|(k, x)| no_null(x, &format!("{at}.{k}"))),
        _ => {}
    }
}

fn iso(t: &foxglove::messages::FrameTransform) -> Isometry3<f64> {
    let (p, q) = (t.translation.as_ref().unwrap(), t.rotation.as_ref().unwrap());
    Isometry3::from_parts(Translation3::new(p.x, p.y, p.z), UnitQuaternion::new_unchecked(Quaternion::new(q.w, q.x, q.y, q.z)))
}

/// A 2 s ANNSMC run on a variant (so that /nn/state exists), logged; and the scratch folder
/// that holds its log.
fn logged_run(urdf: &str, name: &str) -> (std::path::PathBuf, armlab::run::RunOutput, Scenario, Scratch) {
    let dir = Scratch::new(&format!("fox-{name}"));
    let path = dir.join("run.mcap");
    let s = Scenario { urdf: urdf_path(urdf), duration: 2.0, controller: ControllerKind::Annsmc, ..Scenario::default() };
    let net = Network::random(2, 2, 0.5, 0.5, s.training.hidden_for(2)).unwrap();
    let out = armlab::execute::execute(&Setup::from_scenario(&s).unwrap(), armlab::execute::Driver::Network(&net), &LogOptions { mcap: Some(path.clone()), force: true, ..Default::default() }).unwrap();
    (path, out, s, dir)
}

#[test]
fn every_channel_decodes_and_is_consistent() {
    // The planar kinematics of each arm, from its URDF by hand (only the lengths enter it): the
    // paper's rods of 1 m, and link 2 of 1.3 m on the long variant.
    let long2 = ArmParams { l2: 1.3, ..ArmParams::paper() };
    for (urdf, params) in [("two_link.urdf", ArmParams::paper()), ("two_link_long2.urdf", long2)] {
        check(urdf, params);
    }
}

fn check(urdf: &str, params: ArmParams) {
    let (path, out, s, _dir) = logged_run(urdf, urdf);
    let arm = armlab::arm::Arm::load(&s.urdf, None, &[]).unwrap();
    let p = common::closed_form_params(&arm);
    assert!((p.l1 - params.l1).abs() < 1e-12 && (p.l2 - params.l2).abs() < 1e-12, "{urdf}: the chain's lengths {p:?}");
    // The joints' child links, and joint 1's origin in the base (the shoulder), by hand.
    let children: Vec<&str> = arm.chain.joints.iter().map(|j| j.body.link.as_str()).collect();
    assert_eq!(children, ["link1", "link2"]);
    let shoulder = nalgebra::Vector3::new(0.0, 0.15, 2.2);
    assert_eq!(arm.chain.joints[0].origin.pos, shoulder, "{urdf}");
    let msgs = read_all(&path);
    let mut by_topic: BTreeMap<String, Vec<&mcap::Message>> = BTreeMap::new();
    for m in &msgs {
        by_topic.entry(m.channel.topic.clone()).or_default().push(m);
    }
    let schemas: BTreeMap<&str, (&str, &str)> = [
        ("/robot_description", ("std_msgs/msg/String", "cdr")),
        ("/tf", ("foxglove.FrameTransforms", "protobuf")),
        ("/tf_static", ("foxglove.FrameTransforms", "protobuf")),
        ("/reference_path", ("foxglove.SceneUpdate", "protobuf")),
        ("/joint_states", ("foxglove.JointStates", "protobuf")),
        ("/controller/state", ("armlab.ControllerState", "json")),
        ("/nn/state", ("armlab.NnState", "json")),
        ("/metrics", ("armlab.Metrics", "json")),
        ("/reference", ("foxglove.SceneUpdate", "protobuf")),
        ("/log", ("foxglove.Log", "protobuf")),
    ]
    .into_iter()
    .collect();
    assert_eq!(by_topic.keys().map(String::as_str).collect::<BTreeSet<_>>(), schemas.keys().copied().collect());

    let mut child_frames = BTreeSet::new();
    let mut world: Option<Isometry3<f64>> = None;
    let mut last_tf: Option<(u64, Vec<foxglove::messages::FrameTransform>)> = None;
    for (topic, list) in &by_topic {
        let (name, enc) = schemas[topic.as_str()];
        assert_eq!(list[0].channel.schema.as_ref().unwrap().name, name, "{topic}");
        assert_eq!(list[0].channel.message_encoding, enc, "{topic}");
        assert!(list.windows(2).all(|w| w[0].log_time <= w[1].log_time), "{topic}: log times go back");
        for m in list {
            match enc {
                "json" => {
                    let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
                    no_null(&v, topic);
                    let ns = v["timestamp"]["sec"].as_u64().unwrap() * 1_000_000_000 + v["timestamp"]["nsec"].as_u64().unwrap();
                    assert_eq!(ns, m.log_time, "{topic}: timestamp vs log time");
                }
                "cdr" => {
                    let text = decode_cdr_string(&m.data).expect("CDR string");
                    assert_eq!(text, arm.text, "/robot_description is the URDF that was run");
                    let back = armlab::chain::Chain::from_urdf_str(&text, &arm.chain.source, None, &[]).unwrap();
                    assert_eq!(back.joints, arm.chain.joints, "the logged URDF reads into the same chain");
                    assert_eq!(m.log_time, armlab::log::DEFAULT_T0_NS);
                }
                _ => match name {
                    "foxglove.FrameTransforms" => {
                        let ft = FrameTransforms::decode(&m.data[..]).unwrap();
                        for t in &ft.transforms {
                            assert_eq!(t.timestamp.unwrap().total_nanos(), m.log_time, "FrameTransform.timestamp == log time");
                            let q = t.rotation.unwrap();
                            assert!(((q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w).sqrt() - 1.0).abs() < 1e-9, "unit quaternion");
                            child_frames.insert(t.child_frame_id.clone());
                            if t.parent_frame_id == "world" {
                                assert_eq!(topic.as_str(), "/tf_static", "the static transform belongs on /tf_static");
                                world = Some(iso(t));
                            }
                        }
                        if ft.transforms.len() == 2 {
                            last_tf = Some((m.log_time, ft.transforms));
                            let (_, tfs) = last_tf.as_ref().unwrap();
                            // FK through /tf vs the planar model at the logged q.
                            let k = ((m.log_time - armlab::log::DEFAULT_T0_NS) as f64 / 1e6).round() as usize;
                            let q = out.tape.get(k).truth.q;
                            let base_to_tip = iso(&tfs[0]) * iso(&tfs[1]) * nalgebra::Point3::new(params.l2, 0.0, 0.0);
                            let (x, z) = params.tip(&Vector2::new(q[0], q[1]));
                            let rel = base_to_tip.coords - shoulder;
                            assert!((rel.x - x).abs() < 1e-9 && (rel.z - z).abs() < 1e-9, "tip from /tf {rel:?} vs model ({x}, {z})");
                            assert_eq!(tfs[0].parent_frame_id, "base_link");
                        }
                    }
                    "foxglove.JointStates" => {
                        let js = JointStates::decode(&m.data[..]).unwrap();
                        assert_eq!(js.timestamp.unwrap().total_nanos(), m.log_time);
                        assert_eq!(js.joints.iter().map(|j| j.name.as_str()).collect::<Vec<_>>(), ["joint1", "joint2"]);
                    }
                    "foxglove.SceneUpdate" => {
                        let su = SceneUpdate::decode(&m.data[..]).unwrap();
                        for e in &su.entities {
                            assert_eq!(e.timestamp.unwrap().total_nanos(), m.log_time);
                            assert_eq!(e.frame_id, "base_link");
                        }
                    }
                    "foxglove.Log" => {
                        let l = Log::decode(&m.data[..]).unwrap();
                        assert_eq!(l.timestamp.unwrap().total_nanos(), m.log_time);
                        assert!(!l.message.is_empty());
                    }
                    other => panic!("unexpected schema {other}"),
                },
            }
        }
    }
    assert!(last_tf.is_some());
    assert_eq!(world, Some(Isometry3::identity()), "static world -> base at t0");
    for child in children {
        assert!(child_frames.contains(child), "{child} missing from /tf");
    }
    // The log's events include start and end.
    let events: Vec<String> = by_topic["/log"].iter().map(|m| Log::decode(&m.data[..]).unwrap().message).collect();
    assert!(events.first().unwrap().contains("started") && events.last().unwrap().contains("finished"), "{events:?}");
    std::fs::remove_dir_all(path.parent().unwrap()).ok();
}

/// Every `/topic` a Plot path, a 3D layer or a log panel of the shipped layout names.
fn layout_topics() -> BTreeSet<String> {
    let v: serde_json::Value = serde_json::from_str(armlab::log::LAYOUT_JSON).unwrap();
    let mut topics = BTreeSet::new();
    for (id, cfg) in v["configById"].as_object().unwrap() {
        for p in cfg["paths"].as_array().into_iter().flatten() {
            let path = p["value"].as_str().unwrap();
            // A message path is "/topic.field..." with the topic itself containing slashes.
            topics.insert(path.split('.').next().unwrap().to_string());
        }
        for layer in cfg["layers"].as_object().into_iter().flat_map(|o| o.values()) {
            if let Some(t) = layer["topic"].as_str() {
                topics.insert(t.to_string());
            }
        }
        for t in cfg["topics"].as_object().into_iter().flat_map(|o| o.keys()) {
            topics.insert(t.clone());
        }
        if let Some(t) = cfg["topicToRender"].as_str() {
            topics.insert(t.to_string());
        }
        assert!(id.contains('!'), "panel id {id}");
    }
    topics
}

#[test]
fn every_layout_topic_exists_in_a_default_run() {
    let (path, _, _, _dir) = logged_run("two_link.urdf", "layout");
    let have: BTreeSet<String> = read_all(&path).iter().map(|m| m.channel.topic.clone()).collect();
    let want = layout_topics();
    assert!(want.len() >= 6, "{want:?}");
    for t in &want {
        assert!(have.contains(t), "layout refers to {t}, which the log lacks (has {have:?})");
    }
    // And each Plot path's field exists in the logged JSON.
    let msgs = read_all(&path);
    let v: serde_json::Value = serde_json::from_str(armlab::log::LAYOUT_JSON).unwrap();
    for cfg in v["configById"].as_object().unwrap().values() {
        for p in cfg["paths"].as_array().into_iter().flatten() {
            let full = p["value"].as_str().unwrap();
            let (topic, field) = full.split_once('.').unwrap();
            let m = msgs.iter().find(|m| m.channel.topic == topic).unwrap();
            let mut j: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            for part in field.split('.') {
                j = match part.split_once('[') {
                    Some((k, idx)) => j[k][idx.trim_end_matches(']').parse::<usize>().unwrap()].clone(),
                    None => j[part].clone(),
                };
            }
            assert!(j.is_number(), "layout path {full} is not a number in the log: {j}");
        }
    }
    std::fs::remove_dir_all(path.parent().unwrap()).ok();
}
