//! Foxglove messages that show the arm in 3D (LOGGING.md): `/robot_description` as a ROS 2
//! `std_msgs/msg/String` in CDR (what the 3D panel's URDF layer reads), `/tf` frame transforms
//! (a static `world -> base`, none when the base is named `world`, plus one per joint, frame ids
//! = URDF link names), and `/reference`
//! scene entities: the desired tip path, the desired tip now, and the actual tip's trail.

use crate::kinematics::Kinematics;
use crate::reference::Trajectory;
use foxglove::messages::{
    Color, FrameTransform, FrameTransforms, LinePrimitive, Point3, Pose, Quaternion, SceneEntity, SceneUpdate,
    SpherePrimitive, Timestamp, Vector3,
};
use nalgebra::Isometry3;

/// The world frame the base hangs from.
pub const WORLD_FRAME: &str = "world";
/// ROS 2 message definition of `std_msgs/msg/String`.
pub const STRING_MSG_DEF: &str = "string data\n";

/// CDR (little-endian, XCDR1) encoding of a `std_msgs/msg/String`.
pub fn cdr_string(s: &str) -> Vec<u8> {
    let mut out = Vec::with_capacity(s.len() + 9);
    out.extend_from_slice(&[0x00, 0x01, 0x00, 0x00]);
    out.extend_from_slice(&((s.len() + 1) as u32).to_le_bytes());
    out.extend_from_slice(s.as_bytes());
    out.push(0);
    out
}

/// Decodes [`cdr_string`]'s output (for read-back and plotting).
pub fn decode_cdr_string(b: &[u8]) -> Option<String> {
    let len = u32::from_le_bytes(b.get(4..8)?.try_into().ok()?) as usize;
    let bytes = b.get(8..8 + len.checked_sub(1)?)?;
    String::from_utf8(bytes.to_vec()).ok()
}

fn transform(t: Timestamp, parent: &str, child: &str, iso: &Isometry3<f64>) -> FrameTransform {
    let q = iso.rotation;
    FrameTransform {
        timestamp: Some(t),
        parent_frame_id: parent.to_string(),
        child_frame_id: child.to_string(),
        translation: Some(Vector3 { x: iso.translation.x, y: iso.translation.y, z: iso.translation.z }),
        // prost's default quaternion is all zeros (invisible): always set w.
        rotation: Some(Quaternion { x: q.i, y: q.j, z: q.k, w: q.w }),
    }
}

/// The static `world -> base` transform (identity); `None` when the base is the world frame
/// itself (a root link named `world`, common in ROS descriptions): no frame is its own parent,
/// and the URDF's own transforms already hang from `world` (a `world -> world` transform is a
/// cycle the viewer drops).
pub fn world_transform(t: Timestamp, kin: &Kinematics) -> Option<FrameTransforms> {
    (kin.base != WORLD_FRAME).then(|| FrameTransforms { transforms: vec![transform(t, WORLD_FRAME, &kin.base, &Isometry3::identity())] })
}

/// One transform per URDF joint at the chain's positions `q`: parent link -> child link, for
/// every link (welded ones included).
pub fn joint_transforms(t: Timestamp, kin: &Kinematics, q: &[f64]) -> FrameTransforms {
    FrameTransforms {
        transforms: (0..kin.joints.len())
            .map(|k| transform(t, &kin.joints[k].parent, &kin.joints[k].child, &kin.joint_transform(k, q)))
            .collect(),
    }
}

/// [`joint_transforms`] written into `msg`, one built by it for the same arm: the frame ids
/// stay, the stamps and poses are overwritten (no allocation: the log's per-sample path).
pub fn update_joint_transforms(msg: &mut FrameTransforms, t: Timestamp, kin: &Kinematics, q: &[f64]) {
    debug_assert_eq!(msg.transforms.len(), kin.joints.len(), "a message built for this arm");
    for (k, tr) in msg.transforms.iter_mut().enumerate().take(kin.joints.len()) {
        let iso = kin.joint_transform(k, q);
        let r = iso.rotation;
        tr.timestamp = Some(t);
        tr.translation = Some(Vector3 { x: iso.translation.x, y: iso.translation.y, z: iso.translation.z });
        tr.rotation = Some(Quaternion { x: r.i, y: r.j, z: r.k, w: r.w });
    }
}

fn point(v: &nalgebra::Vector3<f64>) -> Point3 {
    Point3 { x: v.x, y: v.y, z: v.z }
}

fn identity_pose() -> Pose {
    Pose {
        position: Some(foxglove::messages::Vector3 { x: 0.0, y: 0.0, z: 0.0 }),
        orientation: Some(Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 }),
    }
}

fn line(points: Vec<Point3>, color: Color, thickness: f64) -> LinePrimitive {
    LinePrimitive {
        r#type: foxglove::messages::line_primitive::Type::LineStrip as i32,
        pose: Some(identity_pose()),
        thickness,
        scale_invariant: true,
        points,
        color: Some(color),
        colors: Vec::new(),
        indices: Vec::new(),
    }
}

fn entity(t: Timestamp, frame: &str, id: &str) -> SceneEntity {
    SceneEntity {
        timestamp: Some(t),
        frame_id: frame.to_string(),
        id: id.to_string(),
        lifetime: None,
        frame_locked: true,
        ..Default::default()
    }
}

/// The desired tip path over `duration` s (at most one period of the reference), in the base
/// frame, as a red line.
pub fn reference_path(t: Timestamp, kin: &Kinematics, reference: &Trajectory, duration: f64) -> SceneUpdate {
    let omega = match reference {
        Trajectory::Paper(p) => p.omega.abs(),
        // The slowest joint's period (the path repeats only at the common period, if any).
        Trajectory::Sines { w, .. } => w.iter().map(|w| w.abs()).filter(|w| *w > 0.0).fold(f64::INFINITY, f64::min),
    };
    let period = std::f64::consts::TAU / omega.max(1e-9);
    let span = duration.min(period);
    let n = 400;
    let points = (0..=n).map(|k| point(&kin.tip(reference.at(span * k as f64 / n as f64).q.as_slice()))).collect();
    let mut e = entity(t, &kin.base, "reference_path");
    e.lines.push(line(points, Color { r: 0.9, g: 0.2, b: 0.2, a: 0.9 }, 2.0));
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![e],
    }
}

/// The desired tip now `p` (a red sphere) and the actual tip's recent trail (a green line).
pub fn tip_update(t: Timestamp, kin: &Kinematics, p: &nalgebra::Vector3<f64>, trail: &[nalgebra::Vector3<f64>]) -> SceneUpdate {
    let mut target = entity(t, &kin.base, "reference_tip");
    target.spheres.push(SpherePrimitive {
        pose: Some(Pose {
            position: Some(foxglove::messages::Vector3 { x: p.x, y: p.y, z: p.z }),
            orientation: Some(Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 }),
        }),
        size: Some(foxglove::messages::Vector3 { x: 0.06, y: 0.06, z: 0.06 }),
        color: Some(Color { r: 0.9, g: 0.2, b: 0.2, a: 0.8 }),
    });
    let mut tr = entity(t, &kin.base, "tip_trail");
    tr.lines.push(line(trail.iter().map(point).collect(), Color { r: 0.2, g: 0.8, b: 0.3, a: 1.0 }, 3.0));
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![target, tr],
    }
}

/// [`tip_update`] written into `msg`, one built by it: the stamps and the desired tip `p` are
/// overwritten, and the actual tip `tip` is added to the trail the message holds, which keeps
/// its last `keep` points (no allocation once the trail has room for them).
pub fn update_tip(msg: &mut SceneUpdate, t: Timestamp, p: &nalgebra::Vector3<f64>, tip: &nalgebra::Vector3<f64>, keep: usize) {
    for e in &mut msg.entities {
        e.timestamp = Some(t);
    }
    if let Some(pose) = msg.entities.first_mut().and_then(|e| e.spheres.first_mut()).and_then(|s| s.pose.as_mut()) {
        pose.position = Some(foxglove::messages::Vector3 { x: p.x, y: p.y, z: p.z });
    }
    if let Some(line) = msg.entities.get_mut(1).and_then(|e| e.lines.first_mut()) {
        if line.points.len() >= keep.max(1) {
            line.points.remove(0);
        }
        line.points.push(point(tip));
    }
}

/// The arm's mesh visuals as one scene update, sent once on a latched topic: an entity per mesh,
/// in its link's frame (`frame_locked`, so `/tf` moves it), with no lifetime (it never expires),
/// holding the mesh as embedded binary STL (`model/stl`). The log then draws the arm without any
/// of the original files, and stores each mesh once.
pub fn mesh_scene(t: Timestamp, meshes: &[crate::mesh::LinkMesh]) -> SceneUpdate {
    let entities = meshes
        .iter()
        .enumerate()
        .map(|(k, m)| {
            let mut e = entity(t, &m.link, &format!("mesh/{}/{k}", m.link));
            let q = m.origin.rotation;
            let p = m.origin.translation;
            let color = m.color.map(|[r, g, b, a]| Color { r, g, b, a });
            e.models.push(foxglove::messages::ModelPrimitive {
                pose: Some(Pose {
                    position: Some(foxglove::messages::Vector3 { x: p.x, y: p.y, z: p.z }),
                    orientation: Some(Quaternion { x: q.i, y: q.j, z: q.k, w: q.w }),
                }),
                // The URDF scale is already in the vertices.
                scale: Some(foxglove::messages::Vector3 { x: 1.0, y: 1.0, z: 1.0 }),
                override_color: color.is_some(),
                color: Some(color.unwrap_or(Color { r: 0.7, g: 0.7, b: 0.7, a: 1.0 })),
                url: String::new(),
                media_type: "model/stl".into(),
                data: crate::mesh::stl::encode(&m.mesh).into(),
            });
            e
        })
        .collect();
    SceneUpdate { deletions: Vec::new(), entities }
}
