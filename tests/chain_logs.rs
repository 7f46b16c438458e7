//! Logs of arms of any joint count (issues 11 and 12): for every shipped arm outside the paper's
//! family, a short run's MCAP reads back with every CRC checked and holds what a viewer needs:
//! `/joint_states` with the URDF's joint names in chain order, `/tf` with one transform per URDF
//! joint (every link, welded ones included) that composes to the same tip as an independent FK,
//! `/controller/state` with `joint1`..`jointN` and the tip's Cartesian error, schemas without
//! union types. For the mesh arm, every mesh is in the log once, on the latched
//! `/robot_meshes`, and decodes to the triangle count of its source file; the URDF the viewer
//! reads has no mesh left for it to fetch.

#[path = "support/scratch.rs"]
mod scratch;
use scratch::Scratch;
use armlab::log::read::read_validated;
use armlab::log::scene::decode_cdr_string;
use armlab::run::{LogOptions, Setup};
use armlab::scenario::{ControllerKind, Scenario};
use foxglove::messages::{FrameTransforms, JointStates, SceneUpdate};
use foxglove::Decode;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn arm(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf/arms").join(rel)
}

fn tmp(name: &str) -> Scratch {
    Scratch::new(&format!("chain-logs-{name}"))
}

/// Writes a 2 s SMC run of `urdf` (with `tip` and `locks`) and returns the log's messages by
/// topic, the run's report, and the scratch folder that holds the log (`{name}.mcap`).
fn log_of(n: usize, urdf: &Path, tip: Option<&str>, name: &str) -> (BTreeMap<String, Vec<mcap::Message<'static>>>, armlab::run::RunReport, Scratch) {
    log_locked(n, urdf, tip, &[], name)
}

fn log_locked(n: usize, urdf: &Path, tip: Option<&str>, locks: &[(&str, f64)], name: &str) -> (BTreeMap<String, Vec<mcap::Message<'static>>>, armlab::run::RunReport, Scratch) {
    let s = Scenario {
        urdf: urdf.to_path_buf(),
        tip: tip.map(String::from),
        locks: locks.iter().map(|(n, v)| (n.to_string(), *v)).collect(),
        controller: ControllerKind::Smc,
        duration: 2.0,
        ..Scenario::default()
    };
    let setup = Setup::from_scenario(&s).unwrap();
    assert_eq!(setup.dof(), n, "{name}: joints");
    let dir = tmp(name);
    let path = dir.join(format!("{name}.mcap"));
    let out = armlab::execute::execute(&setup, armlab::execute::Driver::BuiltIn, &LogOptions { mcap: Some(path.clone()), force: true, record_tape: false, live: None }).unwrap();
    assert!(out.report.ok(), "{name}: {:?}", out.report.failure);
    let mut by_topic: BTreeMap<String, Vec<mcap::Message<'static>>> = BTreeMap::new();
    for m in read_validated(&path).unwrap() {
        by_topic.entry(m.channel.topic.clone()).or_default().push(m);
    }
    (by_topic, out.report, dir)
}

/// The URDF's joints as (name, type, parent, child, xyz, rpy, axis), read here with the URDF
/// parser, not through armlab's chain.
/// One URDF joint: (name, type, parent, child, xyz, rpy, axis).
type UrdfJoint = (String, String, String, String, [f64; 3], [f64; 3], [f64; 3]);

fn urdf_joints(path: &Path) -> Vec<UrdfJoint> {
    let robot = rapier3d_urdf::urdf_rs::read_file(path).unwrap();
    robot
        .joints
        .iter()
        .map(|j| (j.name.clone(), format!("{:?}", j.joint_type), j.parent.link.clone(), j.child.link.clone(), j.origin.xyz.0, j.origin.rpy.0, j.axis.xyz.0))
        .collect()
}

fn iso(t: &foxglove::messages::FrameTransform) -> Isometry3<f64> {
    let p = t.translation.as_ref().unwrap();
    let q = t.rotation.as_ref().unwrap();
    Isometry3::from_parts(Translation3::new(p.x, p.y, p.z), UnitQuaternion::from_quaternion(Quaternion::new(q.w, q.x, q.y, q.z)))
}

/// The transform of URDF joint `j` at value `v`, composed here from the URDF's numbers: origin
/// T(xyz) R(rpy), then R(axis, v) or T(axis v) for a unit `axis`.
fn joint_iso(j: &UrdfJoint, v: f64) -> Isometry3<f64> {
    let [r, p, y] = j.5;
    let origin = Isometry3::from_parts(Translation3::new(j.4[0], j.4[1], j.4[2]), UnitQuaternion::from_euler_angles(r, p, y));
    let axis = Vector3::new(j.6[0], j.6[1], j.6[2]);
    let motion = match j.1.as_str() {
        "Revolute" | "Continuous" => Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_scaled_axis(axis.normalize() * v)),
        "Prismatic" => Isometry3::from_parts(Translation3::from(axis.normalize() * v), UnitQuaternion::identity()),
        _ => Isometry3::identity(),
    };
    origin * motion
}

/// Every `/tf` transform of the last sample equals the URDF joint's own transform at the logged
/// position (chain joints), the lock value (`locks`) or 0, rotation and translation, and each
/// rotation is a unit quaternion.
fn check_every_transform(rel: &str, by_topic: &BTreeMap<String, Vec<mcap::Message<'static>>>, joints: &[UrdfJoint], locks: &[(&str, f64)]) {
    let js = JointStates::decode(&by_topic["/joint_states"].last().unwrap().data[..]).unwrap();
    let mut value: BTreeMap<&str, f64> = js.joints.iter().map(|j| (j.name.as_str(), j.position.unwrap())).collect();
    value.extend(locks.iter().map(|(n, v)| (*n, *v)));
    let tf = FrameTransforms::decode(&by_topic["/tf"].last().unwrap().data[..]).unwrap();
    for t in &tf.transforms {
        let q = t.rotation.as_ref().unwrap();
        assert!(((q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w).sqrt() - 1.0).abs() < 1e-12, "{rel}: {} not a unit quaternion", t.child_frame_id);
        let j = joints.iter().find(|j| j.3 == t.child_frame_id).unwrap();
        let want = joint_iso(j, value.get(j.0.as_str()).copied().unwrap_or(0.0));
        let got = iso(t);
        assert!((got.translation.vector - want.translation.vector).norm() < 1e-12, "{rel}: {} translation {:?} vs {:?}", j.0, got.translation, want.translation);
        assert!(got.rotation.angle_to(&want.rotation) < 1e-12, "{rel}: {} rotation differs by {}", j.0, got.rotation.angle_to(&want.rotation));
    }
}

/// Everything a viewer needs of an n-joint arm's log.
fn check_arm(n: usize, rel: &str, tip: Option<&str>, tip_link: &str) {
    let urdf = arm(rel);
    let (by_topic, report, _dir) = log_of(n, &urdf, tip, &rel.replace('/', "_"));
    check_every_transform(rel, &by_topic, &urdf_joints(&urdf), &[]);
    // One clock: log time = publish time = the message's own stamp, for the joint states.
    for m in &by_topic["/joint_states"] {
        let js = JointStates::decode(&m.data[..]).unwrap();
        let ts = js.timestamp.unwrap();
        assert_eq!(m.log_time, m.publish_time);
        assert_eq!(m.log_time, ts.sec() as u64 * 1_000_000_000 + ts.nsec() as u64, "{rel}");
    }
    for t in ["/joint_states", "/tf", "/controller/state", "/metrics", "/reference", "/reference_path", "/robot_description", "/log"] {
        assert!(by_topic.contains_key(t), "{rel}: no {t}");
    }
    // The static world -> base, unless the base is the world frame itself (tests/world_root_log.rs).
    let root = rapier3d_urdf::urdf_rs::read_file(&urdf).unwrap().links.iter().map(|l| l.name.clone()).find(|l| urdf_joints(&urdf).iter().all(|j| &j.3 != l)).unwrap();
    assert_eq!(by_topic.contains_key("/tf_static"), root != "world", "{rel}: root '{root}'");
    let joints = urdf_joints(&urdf);
    let movable: BTreeSet<&str> = joints.iter().filter(|j| j.1 != "Fixed").map(|j| j.0.as_str()).collect();

    // /joint_states: the chain's joints, by their URDF names, all movable.
    let js = JointStates::decode(&by_topic["/joint_states"][0].data[..]).unwrap();
    let names: Vec<&str> = js.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names.len(), n, "{rel}: {names:?}");
    assert!(names.iter().all(|n| movable.contains(n)), "{rel}: {names:?} not all movable URDF joints");

    // /tf: one transform per URDF joint, parent -> child as the URDF says; every link appears.
    let last_tf = FrameTransforms::decode(&by_topic["/tf"].last().unwrap().data[..]).unwrap();
    let pairs: BTreeSet<(String, String)> = last_tf.transforms.iter().map(|t| (t.parent_frame_id.clone(), t.child_frame_id.clone())).collect();
    let want: BTreeSet<(String, String)> = joints.iter().map(|j| (j.2.clone(), j.3.clone())).collect();
    assert_eq!(pairs, want, "{rel}: /tf pairs differ from the URDF's joints");

    // The tip from the transforms along the URDF path equals an independent FK of the URDF at
    // the logged joint positions (off-chain joints at 0).
    let js_last = JointStates::decode(&by_topic["/joint_states"].last().unwrap().data[..]).unwrap();
    let q: BTreeMap<&str, f64> = js_last.joints.iter().map(|j| (j.name.as_str(), j.position.unwrap())).collect();
    let by_child: BTreeMap<&str, &foxglove::messages::FrameTransform> = last_tf.transforms.iter().map(|t| (t.child_frame_id.as_str(), t)).collect();
    let joint_of: BTreeMap<&str, &UrdfJoint> = joints.iter().map(|j| (j.3.as_str(), j)).collect();
    let (mut from_tf, mut from_urdf) = (Isometry3::identity(), Isometry3::identity());
    let mut link = tip_link.to_string();
    while let Some(j) = joint_of.get(link.as_str()) {
        from_tf = iso(by_child[link.as_str()]) * from_tf;
        from_urdf = joint_iso(j, q.get(j.0.as_str()).copied().unwrap_or(0.0)) * from_urdf;
        link = j.2.clone();
    }
    let d = (from_tf.translation.vector - from_urdf.translation.vector).norm();
    assert!(d < 1e-9, "{rel}: tip from /tf {:?} vs URDF FK {:?}", from_tf.translation, from_urdf.translation);

    // /controller/state: joint1..jointN with every field, and the tip's error.
    let v: serde_json::Value = serde_json::from_slice(&by_topic["/controller/state"].last().unwrap().data).unwrap();
    for j in 1..=n {
        let o = v[format!("joint{j}")].as_object().unwrap_or_else(|| panic!("{rel}: no joint{j}"));
        for f in armlab::log::schema::CONTROLLER_JOINT_FIELDS {
            assert!(o[*f].as_f64().is_some_and(f64::is_finite), "{rel}: joint{j}.{f}");
        }
        assert!(o["at_limit"].is_boolean() && o["saturated"].is_boolean());
    }
    assert!(v.get(format!("joint{}", n + 1)).is_none());
    assert!(v["tip_error"].as_f64().is_some_and(|e| e.is_finite() && e >= 0.0), "{rel}: tip_error {:?}", v["tip_error"]);

    // Schemas: one type per field (a viewer rejects unions).
    for msgs in by_topic.values() {
        let ch = &msgs[0].channel;
        if let Some(schema) = &ch.schema
            && schema.encoding == "jsonschema"
        {
            let text = String::from_utf8(schema.data.to_vec()).unwrap();
            assert!(!text.contains("\"type\":["), "{}: union type in {text}", ch.topic);
        }
    }
    assert_eq!(report.metrics.ise.len(), n);
}

#[test]
fn the_three_link_logs_have_what_a_viewer_needs() {
    check_arm(3, "three_link.urdf", None, "link3");
    check_arm(3, "three_link_payload.urdf", None, "payload");
    check_arm(3, "mesh_arm/urdf/mesh_arm.urdf", None, "link3");
}

#[test]
fn the_ur5_logs_have_what_a_viewer_needs() {
    check_arm(6, "ur5.urdf", None, "tool0");
    check_arm(6, "ur5_payload.urdf", None, "payload");
}

#[test]
fn the_panda_logs_with_and_without_the_welded_hand_have_what_a_viewer_needs() {
    check_arm(7, "panda.urdf", None, "panda_link8");
    check_arm(7, "panda_payload.urdf", None, "payload");
    check_arm(7, "panda_hand.urdf", Some("panda_hand_tcp"), "panda_hand_tcp");
}

#[test]
fn locked_fingers_are_drawn_at_their_lock_value() {
    // The fingers are prismatic joints off the chain, welded at 0.03 m: their /tf must move them
    // by 0.03 m along their axes (0 at the default lock would fail here).
    let urdf = arm("panda_hand.urdf");
    let locks = [("panda_finger_joint1", 0.03), ("panda_finger_joint2", 0.03)];
    let (by_topic, report, _dir) = log_locked(7, &urdf, Some("panda_hand_tcp"), &locks, "panda_hand_locked");
    assert!(report.ok());
    check_every_transform("panda_hand (locked)", &by_topic, &urdf_joints(&urdf), &locks);
    let tf = FrameTransforms::decode(&by_topic["/tf"].last().unwrap().data[..]).unwrap();
    let left = tf.transforms.iter().find(|t| t.child_frame_id == "panda_leftfinger").unwrap();
    let p = left.translation.as_ref().unwrap();
    assert!((p.y - 0.03).abs() < 1e-12, "left finger at y = {}", p.y);
}

#[test]
fn a_prismatic_joint_on_the_chain_moves_its_link_in_the_log() {
    // A cart (prismatic along x) carrying a pendulum (revolute about y), written here.
    let dir = tmp("cart");
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = dir.join("cart_pole.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="cart_pole">
  <link name="rail"/>
  <link name="cart"><inertial><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="pole"><inertial><origin xyz="0 0 -0.25"/><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.001"/></inertial></link>
  <joint name="slide" type="prismatic"><parent link="rail"/><child link="cart"/><origin xyz="0 0 1" rpy="0 0 0.3"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="50" velocity="5"/></joint>
  <joint name="swing" type="revolute"><parent link="cart"/><child link="pole"/><origin xyz="0.1 0 0"/><axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="20" velocity="10"/></joint>
</robot>"#,
    )
    .unwrap();
    let (by_topic, report, _log_dir) = log_of(2, &urdf, None, "cart_pole");
    assert!(report.ok(), "{:?}", report.failure);
    check_every_transform("cart_pole", &by_topic, &urdf_joints(&urdf), &[]);
    let js = JointStates::decode(&by_topic["/joint_states"].last().unwrap().data[..]).unwrap();
    let x = js.joints[0].position.unwrap();
    assert!(x.abs() > 1e-3, "the cart moved: {x}");
    let tf = FrameTransforms::decode(&by_topic["/tf"].last().unwrap().data[..]).unwrap();
    let cart = tf.transforms.iter().find(|t| t.child_frame_id == "cart").unwrap().translation.unwrap();
    // Along the rail's x turned by yaw 0.3, 1 m up.
    assert!((cart.x - x * 0.3f64.cos()).abs() < 1e-12 && (cart.y - x * 0.3f64.sin()).abs() < 1e-12 && (cart.z - 1.0).abs() < 1e-12, "{cart:?} for x = {x}");
}

#[test]
fn an_n_joint_log_attaches_its_own_layout() {
    let (_, _, dir) = log_of(3, &arm("three_link.urdf"), None, "layout_three");
    let bytes = std::fs::read(dir.join("layout_three.mcap")).unwrap();
    let summary = mcap::read::Summary::read(&bytes).unwrap().unwrap();
    let index = summary.attachment_indexes.iter().find(|a| a.name == "armlab-layout.json").unwrap();
    let att = mcap::read::attachment(&bytes, index).unwrap();
    let layout: serde_json::Value = serde_json::from_slice(&att.data).unwrap();
    assert_eq!(layout["configById"]["Plot!q3"]["paths"][0]["value"], "/controller/state.joint3.q");
    assert_eq!(layout["configById"]["Plot!tip"]["paths"][0]["value"], "/controller/state.tip_error");
}

/// Triangles in a source mesh file, counted here from the file format: OBJ `f` lines (each a
/// triangle in these files), binary STL's header count, COLLADA's `<triangles count>`.
fn source_triangles(path: &Path) -> usize {
    let bytes = std::fs::read(path).unwrap();
    match path.extension().and_then(|e| e.to_str()) {
        Some("obj") => String::from_utf8(bytes).unwrap().lines().filter(|l| l.starts_with("f ")).count(),
        Some("stl") => u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as usize,
        Some("dae") => {
            let t = String::from_utf8(bytes).unwrap();
            let at = t.find("<triangles count=\"").unwrap() + 18;
            t[at..].split('"').next().unwrap().parse().unwrap()
        }
        _ => panic!("unknown mesh {}", path.display()),
    }
}

#[test]
fn a_mesh_arms_log_carries_every_mesh_once_and_the_viewer_urdf_needs_no_file() {
    let urdf = arm("mesh_arm/urdf/mesh_arm.urdf");
    let (by_topic, report, _dir) = log_of(3, &urdf, None, "mesh_arm");
    // The mesh warnings (SMC's joint 3 on this arm does not follow its reference, a warning of
    // its own: `following`).
    let warnings: Vec<&String> = report.warnings.iter().filter(|w| !armlab::following::is_not_following(w)).collect();
    assert!(warnings.is_empty(), "{warnings:?}");
    let meshes = &by_topic["/robot_meshes"];
    assert_eq!(meshes.len(), 1, "the meshes are sent once");
    let scene = SceneUpdate::decode(&meshes[0].data[..]).unwrap();
    let dir = arm("mesh_arm/meshes");
    let mut want: BTreeMap<String, usize> = BTreeMap::new();
    for (link, file) in [("base_link", "base.obj"), ("link1", "link1.stl"), ("link2", "link2.dae"), ("link3", "link3.stl")] {
        want.insert(link.to_string(), source_triangles(&dir.join(file)));
    }
    let mut got: BTreeMap<String, usize> = BTreeMap::new();
    // The visual origins of the URDF (base.obj sits 0.6 m up) and the meshes' extents (the
    // boxes made for the package; link3's scaled 1.5 in y and z).
    let origin_z: BTreeMap<&str, f64> = [("base_link", 0.6), ("link1", 0.0), ("link2", 0.0), ("link3", 0.0)].into();
    let extent: BTreeMap<&str, [f64; 3]> =
        [("base_link", [0.15, 0.15, 1.2]), ("link1", [0.5, 0.05, 0.05]), ("link2", [0.4, 0.045, 0.045]), ("link3", [0.3, 0.06, 0.06])].into();
    for e in &scene.entities {
        assert!(e.frame_locked && e.lifetime.is_none(), "{}: must follow its frame and never expire", e.id);
        let pose = e.models[0].pose.as_ref().unwrap().position.as_ref().unwrap();
        assert!((pose.z - origin_z[e.frame_id.as_str()]).abs() < 1e-12 && pose.x.abs() < 1e-12, "{}: pose {pose:?}", e.id);
        // The bounding box of the embedded STL's vertices.
        let d = &e.models[0].data;
        let n = u32::from_le_bytes(d[80..84].try_into().unwrap()) as usize;
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for t in 0..n {
            for v in 0..3 {
                for (k, (l, h)) in lo.iter_mut().zip(hi.iter_mut()).enumerate() {
                    let at = 84 + 50 * t + 12 + 12 * v + 4 * k;
                    let c = f32::from_le_bytes(d[at..at + 4].try_into().unwrap()) as f64;
                    *l = l.min(c);
                    *h = h.max(c);
                }
            }
        }
        for k in 0..3 {
            assert!((hi[k] - lo[k] - extent[e.frame_id.as_str()][k]).abs() < 1e-6, "{}: extent {k} is {}", e.id, hi[k] - lo[k]);
        }
        assert_eq!(e.models.len(), 1);
        let m = &e.models[0];
        assert_eq!(m.media_type, "model/stl");
        // Binary STL: 80-byte header, u32 count, 50 bytes per triangle.
        let n = u32::from_le_bytes(m.data[80..84].try_into().unwrap()) as usize;
        assert_eq!(m.data.len(), 84 + 50 * n, "{}: STL length", e.id);
        got.insert(e.frame_id.clone(), n);
    }
    assert_eq!(got, want);
    let viewer_urdf = decode_cdr_string(&by_topic["/robot_description"][0].data).unwrap();
    assert!(!viewer_urdf.contains("<mesh") && !viewer_urdf.contains("package://"), "{viewer_urdf}");
    assert!(viewer_urdf.contains("link3"), "the viewer URDF keeps the links");
}

#[test]
fn a_missing_mesh_is_a_warning_and_the_run_completes() {
    let dir = tmp("missing-mesh");
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(arm("three_link.urdf")).unwrap().replacen(
        "<geometry><box size=\"0.5 0.04 0.04\"/></geometry>",
        "<geometry><mesh filename=\"meshes/not_there.stl\"/></geometry>",
        1,
    );
    assert!(text.contains("not_there.stl"));
    let urdf = dir.join("three_link_missing_mesh.urdf");
    std::fs::write(&urdf, text).unwrap();
    let (by_topic, report, _log_dir) = log_of(3, &urdf, None, "missing_mesh");
    assert!(report.ok());
    let warnings: Vec<&String> = report.warnings.iter().filter(|w| !armlab::following::is_not_following(w)).collect();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(warnings[0].contains("meshes/not_there.stl"), "{}", warnings[0]);
    assert!(!by_topic.contains_key("/robot_meshes"), "no mesh loaded, no mesh topic");
}

#[test]
fn a_joint_at_its_position_limit_is_a_log_event() {
    // three_link's joint 3 starts at its upper limit (3.1 rad) and the reference pulls it away
    // (PID: SMC's torque on joint 3, M_33 k = 0.045 N m, is below the joint's dry friction of
    // 0.1 N m, and the joint would stay at the limit all run).
    let s = Scenario {
        urdf: arm("three_link.urdf"),
        controller: ControllerKind::Pid,
        duration: 2.0,
        initial: armlab::scenario::InitialState { q: Some(armlab::joints::PerJoint::each([0.0, 0.0, 3.1])), ..Default::default() },
        ..Scenario::default()
    };
    let setup = Setup::from_scenario(&s).unwrap();
    assert_eq!(setup.dof(), 3);
    let dir = tmp("at_limit");
    let path = dir.join("at_limit.mcap");
    let out = armlab::execute::execute(&setup, armlab::execute::Driver::BuiltIn, &LogOptions { mcap: Some(path.clone()), force: true, record_tape: true, live: None }).unwrap();
    assert!(out.report.ok());
    let first = out.tape.get(0);
    assert!(first.at_limit[2] && !first.at_limit[0], "the first step is at joint 3's limit only");
    let events: Vec<String> = read_validated(&path)
        .unwrap()
        .into_iter()
        .filter(|m| m.channel.topic == "/log")
        .map(|m| foxglove::messages::Log::decode(&m.data[..]).unwrap().message)
        .collect();
    assert!(events.iter().any(|e| e.starts_with("joint 'joint3' at its position limit")), "{events:?}");
    assert!(events.iter().any(|e| e.starts_with("joint 'joint3' position limit left")), "{events:?}");
    assert!(!events.iter().any(|e| e.contains("'joint1'") || e.contains("'joint2'")), "{events:?}");
}

/// The rates of the heavy topics (issue 12): on three_link (a network of 7 x 7 + 7 x 3 = 70
/// weights, above the 64 of the paper's rate), `/nn/state` every 100 steps, the tip marker and
/// trail every 40, `/metrics` every 20 and the other samples every 20 at the default
/// `log_every = 20`; at `log_every = 30` every period is the smallest multiple of 30 at or
/// above those (120, 60 and 30), so each message still falls on a sample. The trail spans 4 s
/// at its period: 100 points at 40 ms, 67 at 60 ms (4 / 0.06 = 66.7, rounded), counted on the
/// last message of a 5 s run.
#[test]
fn heavy_topics_have_their_rates_at_any_log_every() {
    for (log_every, nn_every, tip_every, trail) in [(20usize, 100usize, 40usize, 100usize), (30, 120, 60, 67)] {
        let s = Scenario { urdf: arm("three_link.urdf"), controller: ControllerKind::Annsmc, duration: 5.0, log_every, ..Scenario::default() };
        let setup = Setup::from_scenario(&s).unwrap();
        assert_eq!(setup.dof(), 3);
        let net = setup.untrained_network().unwrap();
        assert_eq!(net.wj.len() + net.wk.len(), 70);
        let dir = tmp(&format!("rates-{log_every}"));
        let path = dir.join(format!("rates-{log_every}.mcap"));
        let out = armlab::execute::execute(&setup, armlab::execute::Driver::Network(&net), &LogOptions { mcap: Some(path.clone()), force: true, record_tape: false, live: None }).unwrap();
        assert!(out.report.ok());
        let msgs = read_validated(&path).unwrap();
        let steps = |topic: &str| -> Vec<u64> {
            msgs.iter().filter(|m| m.channel.topic == topic).map(|m| (m.log_time - armlab::log::DEFAULT_T0_NS) / 1_000_000).collect()
        };
        // 5000 steps: the messages are at every multiple of the period below 5000.
        let expect = |p: usize| -> Vec<u64> { (0..5000).step_by(p).map(|k| k as u64).collect() };
        assert_eq!(steps("/nn/state"), expect(nn_every), "log_every {log_every}");
        assert_eq!(steps("/reference"), expect(tip_every), "log_every {log_every}");
        assert_eq!(steps("/controller/state"), expect(log_every), "log_every {log_every}");
        let running: Vec<u64> = steps("/metrics");
        assert_eq!(&running[..running.len() - 1], &expect(log_every)[..], "log_every {log_every}: running ISE, then the final message");
        let last = msgs.iter().rfind(|m| m.channel.topic == "/reference").unwrap();
        let su = SceneUpdate::decode(&last.data[..]).unwrap();
        let tr = su.entities.iter().find(|e| e.id == "tip_trail").unwrap();
        assert_eq!(tr.lines[0].points.len(), trail, "log_every {log_every}");
    }
}
