//! A self-contained log of an arm drawn with meshes (issue 12, item 2; a check of the approach
//! before run logs carry it): a two-link arm whose links are STL and OBJ files in a ROS-style
//! package made here, resolved through `package://`, loaded, and embedded once as binary STL
//! in a latched `/robot_meshes` scene (an entity per link, `frame_locked`, moved by `/tf`).
//! `/tf_static` holds `world -> base_link`; `/tf` swings both joints for 10 s. No file but the
//! MCAP is needed to draw it.
//!
//! `cargo run --release --example mesh_log -- OUT.mcap`

use armlab::log::{scene, LogWriter, DEFAULT_T0_NS};
use armlab::mesh::{self, PackageSearch};
use foxglove::messages::{FrameTransform, FrameTransforms, Quaternion, SceneUpdate, Vector3};
use std::path::PathBuf;

/// A box of size (x, y, z) from x = 0 as OBJ text (8 vertices, 6 quads).
fn box_obj(x: f64, y: f64, z: f64) -> String {
    let mut s = String::new();
    for &(a, b, c) in &[(0.0, -y, -z), (x, -y, -z), (x, y, -z), (0.0, y, -z), (0.0, -y, z), (x, -y, z), (x, y, z), (0.0, y, z)] {
        s += &format!("v {a} {} {}\n", b / 2.0, c / 2.0);
    }
    s + "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n"
}

fn transform(t: foxglove::messages::Timestamp, parent: &str, child: &str, x: f64, angle_y: f64) -> FrameTransform {
    // A rotation about -y by `angle_y` (the paper's axis `0 -1 0`).
    let (s, c) = (angle_y / 2.0).sin_cos();
    FrameTransform {
        timestamp: Some(t),
        parent_frame_id: parent.into(),
        child_frame_id: child.into(),
        translation: Some(Vector3 { x, y: 0.0, z: 0.0 }),
        rotation: Some(Quaternion { x: 0.0, y: -s, z: 0.0, w: c }),
    }
}

fn main() -> anyhow::Result<()> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "runs/mesh-arm.mcap".into()));
    let pkg = std::env::temp_dir().join(format!("armlab-mesh-log-{}", std::process::id())).join("mesh_arm");
    std::fs::create_dir_all(pkg.join("meshes"))?;
    std::fs::create_dir_all(pkg.join("urdf"))?;
    std::fs::write(pkg.join("package.xml"), "<package format=\"3\"><name>mesh_arm</name></package>\n")?;
    std::fs::write(pkg.join("meshes/base.obj"), box_obj(0.2, 0.2, 1.0))?;
    std::fs::write(pkg.join("meshes/link.obj"), box_obj(1.0, 0.08, 0.08))?;
    let urdf = r#"<robot name="mesh_arm">
  <link name="base_link"><visual><origin xyz="-0.1 0 -0.5"/><geometry><mesh filename="package://mesh_arm/meshes/base.obj"/></geometry><material name="grey"><color rgba="0.3 0.3 0.35 1"/></material></visual></link>
  <link name="link1"><visual><geometry><mesh filename="package://mesh_arm/meshes/link.obj"/></geometry><material name="green"><color rgba="0.2 0.6 0.3 1"/></material></visual></link>
  <link name="link2"><visual><geometry><mesh filename="package://mesh_arm/meshes/link.obj" scale="0.8 1 1"/></geometry><material name="blue"><color rgba="0.2 0.3 0.7 1"/></material></visual></link>
  <joint name="joint1" type="continuous"><parent link="base_link"/><child link="link1"/><axis xyz="0 -1 0"/></joint>
  <joint name="joint2" type="continuous"><parent link="link1"/><child link="link2"/><origin xyz="1 0 0"/><axis xyz="0 -1 0"/></joint>
</robot>"#;
    let urdf_path = pkg.join("urdf/mesh_arm.urdf");
    std::fs::write(&urdf_path, urdf)?;
    let robot = rapier3d_urdf::urdf_rs::read_from_string(urdf)?;
    let (meshes, problems) = mesh::visual_meshes(&robot, &PackageSearch::new(&urdf_path, &[], None));
    for p in &problems {
        eprintln!("warning: {p}");
    }
    let mut w = LogWriter::create(&out, DEFAULT_T0_NS, true)?;
    let tf_static = w.add_proto_channel::<FrameTransforms>("/tf_static")?;
    let tf = w.add_proto_channel::<FrameTransforms>("/tf")?;
    let mesh_ch = w.add_proto_channel::<SceneUpdate>("/robot_meshes")?;
    let t0 = w.timestamp(0.0);
    w.write_proto(tf_static, 0.0, &FrameTransforms { transforms: vec![transform(t0, "world", "base_link", 0.0, 0.0)] })?;
    w.write_proto(mesh_ch, 0.0, &scene::mesh_scene(t0, &meshes))?;
    for k in 0..=500 {
        let t = k as f64 * 0.02;
        let stamp = w.timestamp(t);
        let (q1, q2) = (0.6 + 0.5 * (0.6 * t).sin(), 0.8 * (0.9 * t).sin());
        let msg = FrameTransforms { transforms: vec![transform(stamp, "base_link", "link1", 0.0, q1), transform(stamp, "link1", "link2", 1.0, q2)] };
        w.write_proto(tf, t, &msg)?;
    }
    w.finish()?;
    let bytes = std::fs::metadata(&out)?.len();
    println!("{}: {} meshes ({} triangles in all) stored once, {bytes} bytes", out.display(), meshes.len(), meshes.iter().map(|m| m.mesh.triangles.len()).sum::<usize>());
    std::fs::remove_dir_all(pkg.parent().unwrap_or(&pkg)).ok();
    Ok(())
}
