//! Mesh visuals (issue 12, items 1 and 2): `package://` URIs resolve through `--package-path`,
//! `ROS_PACKAGE_PATH` and the upward search from the URDF, `file://` and relative paths as the
//! URDF spec says; STL, OBJ and COLLADA files made here load with their `scale`; a mesh that
//! cannot be found or read is a problem that names it, and the other meshes still load; the
//! log's binary STL decodes, with an independent parser, to the source's triangles.

#[path = "support/scratch.rs"]
mod scratch;
use scratch::Scratch;
use armlab::mesh::{self, PackageSearch};
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> Scratch {
    Scratch::new(&format!("mesh-{name}"))
}

/// A tetrahedron with corners at the origin and the unit axes, as ASCII STL: 4 facets, and so
/// 12 vertices (STL shares none).
const TETRA_STL: &str = "solid tetra
facet normal 0 0 -1
 outer loop
  vertex 0 0 0
  vertex 0 1 0
  vertex 1 0 0
 endloop
endfacet
facet normal 0 -1 0
 outer loop
  vertex 0 0 0
  vertex 1 0 0
  vertex 0 0 1
 endloop
endfacet
facet normal -1 0 0
 outer loop
  vertex 0 0 0
  vertex 0 0 1
  vertex 0 1 0
 endloop
endfacet
facet normal 0.577 0.577 0.577
 outer loop
  vertex 1 0 0
  vertex 0 1 0
  vertex 0 0 1
 endloop
endfacet
endsolid tetra
";

/// A unit cube centred at the origin as OBJ: 8 vertices, 6 quads (12 triangles).
const CUBE_OBJ: &str = "# cube
v -0.5 -0.5 -0.5
v 0.5 -0.5 -0.5
v 0.5 0.5 -0.5
v -0.5 0.5 -0.5
v -0.5 -0.5 0.5
v 0.5 -0.5 0.5
v 0.5 0.5 0.5
v -0.5 0.5 0.5
f 1 4 3 2
f 5 6 7 8
f 1 2 6 5
f 2 3 7 6
f 3 4 8 7
f 4 1 5 8
";

/// One triangle (0,0,0), (2,0,0), (0,3,0) as COLLADA, in metres, z up.
const TRIANGLE_DAE: &str = r##"<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="tri" name="tri">
      <mesh>
        <source id="tri-pos">
          <float_array id="tri-pos-array" count="9">0 0 0 2 0 0 0 3 0</float_array>
          <technique_common>
            <accessor source="#tri-pos-array" count="3" stride="3">
              <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
            </accessor>
          </technique_common>
        </source>
        <vertices id="tri-vtx"><input semantic="POSITION" source="#tri-pos"/></vertices>
        <triangles count="1"><input semantic="VERTEX" source="#tri-vtx" offset="0"/><p>0 1 2</p></triangles>
      </mesh>
    </geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="scene"><node id="n"><instance_geometry url="#tri"/></node></visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
"##;

/// A ROS-style package `name` under `root` with the three meshes in `meshes/`.
fn make_package(root: &Path, folder: &str, name: &str) -> PathBuf {
    let pkg = root.join(folder);
    std::fs::create_dir_all(pkg.join("meshes")).unwrap();
    std::fs::create_dir_all(pkg.join("urdf")).unwrap();
    std::fs::write(pkg.join("package.xml"), format!("<?xml version=\"1.0\"?>\n<package format=\"3\">\n  <name>{name}</name>\n  <version>0.0.1</version>\n</package>\n")).unwrap();
    std::fs::write(pkg.join("meshes/tetra.stl"), TETRA_STL).unwrap();
    std::fs::write(pkg.join("meshes/cube.obj"), CUBE_OBJ).unwrap();
    std::fs::write(pkg.join("meshes/tri.dae"), TRIANGLE_DAE).unwrap();
    pkg
}

fn search(urdf: &Path, package_paths: &[PathBuf], ros: Option<&str>) -> PackageSearch {
    PackageSearch::new(urdf, package_paths, ros)
}

#[test]
fn package_uris_resolve_through_each_search_path() {
    let root = tmp("resolve");
    // The package folder's name differs from its package.xml <name>: the name is what counts.
    let pkg = make_package(&root.join("ws/src"), "arm_description_folder", "arm_description");
    let want = pkg.join("meshes/tetra.stl");
    let uri = "package://arm_description/meshes/tetra.stl";
    let elsewhere = root.join("elsewhere/robot.urdf");
    std::fs::create_dir_all(elsewhere.parent().unwrap()).unwrap();

    // --package-path: the workspace folder (searched below) or the package itself.
    assert_eq!(mesh::resolve(uri, &search(&elsewhere, &[root.join("ws")], None)).unwrap(), want);
    assert_eq!(mesh::resolve(uri, &search(&elsewhere, std::slice::from_ref(&pkg), None)).unwrap(), want);
    // ROS_PACKAGE_PATH, colon-separated, with a folder that does not hold it first.
    let ros = format!("{}:{}", root.join("elsewhere").display(), root.join("ws/src").display());
    assert_eq!(mesh::resolve(uri, &search(&elsewhere, &[], Some(&ros))).unwrap(), want);
    // Upward from the URDF: the URDF inside its own package.
    let inside = pkg.join("urdf/arm.urdf");
    assert_eq!(std::fs::canonicalize(mesh::resolve(uri, &search(&inside, &[], None)).unwrap()).unwrap(), std::fs::canonicalize(&want).unwrap());
    // Upward: a folder NAME holding package.xml beside an ancestor of the URDF.
    let beside_root = tmp("resolve-beside");
    make_package(&beside_root, "arm_description", "arm_description");
    let deep = beside_root.join("robots/urdf/robot.urdf");
    std::fs::create_dir_all(deep.parent().unwrap()).unwrap();
    let got = mesh::resolve(uri, &search(&deep, &[], None)).unwrap();
    assert!(got.ends_with("arm_description/meshes/tetra.stl") && got.is_file(), "{got:?}");

    // Not found anywhere: the problem names the URI and the package.
    let p = mesh::resolve("package://nope/meshes/x.stl", &search(&elsewhere, &[root.join("ws")], None)).unwrap_err();
    assert_eq!(p.uri, "package://nope/meshes/x.stl");
    assert!(p.reason.contains("package `nope` not found") && p.reason.contains("--package-path"), "{p}");
    // The old behaviour pasted the URI after the URDF's folder: never again.
    assert!(!p.reason.contains("urdf/package:"), "{p}");
    std::fs::remove_dir_all(&root).ok();
    std::fs::remove_dir_all(&beside_root).ok();
}

#[test]
fn file_and_relative_uris_resolve_as_the_urdf_spec_says() {
    let root = tmp("file");
    let pkg = make_package(&root, "pkg", "pkg");
    let urdf = pkg.join("urdf/arm.urdf");
    let s = search(&urdf, &[], None);
    let abs = pkg.join("meshes/cube.obj");
    assert_eq!(mesh::resolve(&format!("file://{}", abs.display()), &s).unwrap(), abs);
    assert_eq!(mesh::resolve(abs.to_str().unwrap(), &s).unwrap(), abs);
    assert_eq!(mesh::resolve("../meshes/cube.obj", &s).unwrap(), pkg.join("urdf/../meshes/cube.obj"));
    let missing = mesh::resolve("../meshes/none.stl", &s).unwrap_err();
    assert!(missing.reason.contains("does not exist") && missing.reason.contains("none.stl"), "{missing}");
    let http = mesh::resolve("http://example.invalid/a.stl", &s).unwrap_err();
    assert!(http.reason.contains("`http://` is not supported"), "{http}");
    std::fs::remove_dir_all(&root).ok();
}

#[test]
fn the_three_formats_load_with_their_scale() {
    let root = tmp("formats");
    let pkg = make_package(&root, "pkg", "pkg");
    let m = pkg.join("meshes");
    // STL: 4 facets, 12 vertices, the unit corner box scaled by (2, 3, 4).
    let tetra = mesh::load(&m.join("tetra.stl"), [2.0, 3.0, 4.0]).unwrap();
    assert_eq!((tetra.vertices.len(), tetra.triangles.len()), (12, 4));
    assert_eq!(tetra.bounds().unwrap(), ([0.0, 0.0, 0.0], [2.0, 3.0, 4.0]));
    // OBJ: 8 vertices, 6 quads triangulated into 12 triangles; scale 0.001 (a mm file).
    let cube = mesh::load(&m.join("cube.obj"), [0.001; 3]).unwrap();
    assert_eq!(cube.triangles.len(), 12);
    let (lo, hi) = cube.bounds().unwrap();
    for i in 0..3 {
        assert!((lo[i] + 0.0005).abs() < 1e-9 && (hi[i] - 0.0005).abs() < 1e-9, "{lo:?} {hi:?}");
    }
    // COLLADA: one triangle, 3 vertices, (2, 3) legs.
    let tri = mesh::load(&m.join("tri.dae"), [1.0; 3]).unwrap();
    assert_eq!((tri.vertices.len(), tri.triangles.len()), (3, 1));
    assert_eq!(tri.bounds().unwrap(), ([0.0, 0.0, 0.0], [2.0, 3.0, 0.0]));
    // A file that is not a mesh, and an unknown extension: named problems, no panic.
    std::fs::write(m.join("junk.stl"), b"not an stl at all").unwrap();
    assert!(mesh::load(&m.join("junk.stl"), [1.0; 3]).is_err());
    std::fs::write(m.join("model.ply"), b"ply").unwrap();
    let e = mesh::load(&m.join("model.ply"), [1.0; 3]).unwrap_err();
    assert!(e.contains("unsupported mesh format `.ply`"), "{e}");
    std::fs::remove_dir_all(&root).ok();
}

#[test]
fn binary_stl_round_trips_through_an_independent_parser() {
    let root = tmp("stl");
    let pkg = make_package(&root, "pkg", "pkg");
    let cube = mesh::load(&pkg.join("meshes/cube.obj"), [1.0; 3]).unwrap();
    let bytes = mesh::stl::encode(&cube);
    // 80-byte header, u32 count, 50 bytes per triangle.
    assert_eq!(bytes.len(), 84 + 50 * 12);
    assert_eq!(u32::from_le_bytes(bytes[80..84].try_into().unwrap()), 12);
    assert!(!bytes.starts_with(b"solid"), "a binary STL must not look like ASCII");
    let scene = mesh_loader::Loader::default().load_stl_from_slice(&bytes, "cube.stl").unwrap();
    let vertices: usize = scene.meshes.iter().map(|m| m.vertices.len()).sum();
    let faces: usize = scene.meshes.iter().map(|m| m.faces.len()).sum();
    assert_eq!((vertices, faces), (36, 12));
    // Every decoded corner is one of the cube's corners, the first facet's in order.
    let first = &scene.meshes[0];
    for (k, &vi) in first.faces[0].iter().enumerate() {
        let want = cube.vertices[cube.triangles[0][k] as usize];
        assert_eq!(first.vertices[vi as usize], want);
    }
    // The normal of the first facet is the unit right-hand normal of its corners.
    let n: [f32; 3] = std::array::from_fn(|i| f32::from_le_bytes(bytes[84 + 4 * i..88 + 4 * i].try_into().unwrap()));
    let [a, b, c] = cube.triangles[0].map(|i| cube.vertices[i as usize]);
    let (u, v) = ([b[0] - a[0], b[1] - a[1], b[2] - a[2]], [c[0] - a[0], c[1] - a[1], c[2] - a[2]]);
    let cross = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
    let len = (cross.iter().map(|x| x * x).sum::<f32>()).sqrt();
    for i in 0..3 {
        assert!((n[i] - cross[i] / len).abs() < 1e-6, "{n:?} vs {cross:?}");
    }
    std::fs::remove_dir_all(&root).ok();
}

#[test]
fn visual_meshes_of_a_urdf_load_and_a_missing_one_is_named() {
    let root = tmp("visuals");
    let pkg = make_package(&root, "arm_pkg", "arm_pkg");
    let urdf_text = r#"<robot name="m">
  <material name="orange"><color rgba="1 0.5 0 1"/></material>
  <link name="base_link">
    <visual><geometry><mesh filename="package://arm_pkg/meshes/tetra.stl" scale="2 2 2"/></geometry><material name="orange"/></visual>
  </link>
  <link name="link1">
    <visual><origin xyz="0.5 0 0" rpy="0 0 1.5707963267948966"/><geometry><mesh filename="package://arm_pkg/meshes/cube.obj"/></geometry></visual>
    <visual><geometry><mesh filename="package://arm_pkg/meshes/missing.dae"/></geometry></visual>
    <visual><geometry><box size="1 1 1"/></geometry></visual>
  </link>
  <joint name="j" type="revolute"><parent link="base_link"/><child link="link1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#;
    let urdf = pkg.join("urdf/m.urdf");
    std::fs::write(&urdf, urdf_text).unwrap();
    let robot = rapier3d_urdf::urdf_rs::read_from_string(urdf_text).unwrap();
    let (meshes, problems) = mesh::visual_meshes(&robot, &search(&urdf, &[], None));
    assert_eq!(meshes.len(), 2, "{meshes:?}");
    assert_eq!(problems.len(), 1);
    assert_eq!(problems[0].uri, "package://arm_pkg/meshes/missing.dae");
    assert!(problems[0].to_string().contains("missing.dae") && problems[0].to_string().contains("does not exist"), "{}", problems[0]);
    assert_eq!(meshes[0].link, "base_link");
    assert_eq!(meshes[0].color, Some([1.0, 0.5, 0.0, 1.0]), "the named material's colour");
    assert_eq!(meshes[0].mesh.bounds().unwrap().1, [2.0, 2.0, 2.0]);
    assert_eq!(meshes[1].link, "link1");
    // The visual origin: x = 0.5 and a quarter turn about z maps the mesh's x axis onto y.
    let o = meshes[1].origin;
    assert!((o.translation.x - 0.5).abs() < 1e-12);
    let ex = o.rotation * nalgebra::Vector3::x();
    assert!((ex - nalgebra::Vector3::y()).norm() < 1e-12, "{ex:?}");

    // In the log's scene: one entity per mesh, in its link's frame, each holding its STL once.
    let t = foxglove::messages::Timestamp::new(1, 0);
    let su = armlab::log::scene::mesh_scene(t, &meshes);
    assert_eq!(su.entities.len(), 2);
    for (e, m) in su.entities.iter().zip(&meshes) {
        assert_eq!(e.frame_id, m.link);
        assert!(e.frame_locked && e.lifetime.is_none());
        assert_eq!(e.models.len(), 1);
        let model = &e.models[0];
        assert_eq!(model.media_type, "model/stl");
        let scene = mesh_loader::Loader::default().load_stl_from_slice(&model.data, "x.stl").unwrap();
        let faces: usize = scene.meshes.iter().map(|m| m.faces.len()).sum();
        assert_eq!(faces, m.mesh.triangles.len());
    }
    assert!(su.entities[0].models[0].override_color && !su.entities[1].models[0].override_color);
    std::fs::remove_dir_all(&root).ok();
}

#[test]
fn a_folder_named_as_the_package_holding_a_package_xml_is_found_after_a_named_package() {
    let root = tmp("folder-match");
    // The repository's folder is `robot_desc`, its package.xml says `robot_description`.
    make_package(&root.join("ws"), "robot_desc", "robot_description");
    let urdf = root.join("elsewhere/r.urdf");
    let uri = "package://robot_desc/meshes/tetra.stl";
    let got = mesh::resolve(uri, &search(&urdf, &[root.join("ws")], None)).unwrap();
    assert_eq!(got, root.join("ws/robot_desc/meshes/tetra.stl"));
    // A package whose package.xml names it `robot_desc` wins over the folder of that name,
    // even where the folder comes first in the search.
    let named = make_package(&root.join("ws2"), "zz_folder", "robot_desc");
    let got = mesh::resolve(uri, &search(&urdf, &[root.join("ws"), root.join("ws2")], None)).unwrap();
    assert_eq!(got, named.join("meshes/tetra.stl"));
    // A folder of the name without a package.xml is not a package.
    std::fs::create_dir_all(root.join("ws3/plain/meshes")).unwrap();
    std::fs::write(root.join("ws3/plain/meshes/tetra.stl"), b"solid x\nendsolid x\n").unwrap();
    assert!(mesh::resolve("package://plain/meshes/tetra.stl", &search(&urdf, &[root.join("ws3")], None)).is_err());
}

#[test]
fn a_bare_urdf_file_name_searches_upward_from_the_working_folder() {
    assert_eq!(search(Path::new("r.urdf"), &[], None).urdf_dir, PathBuf::from("."));
    assert_eq!(search(Path::new("a/r.urdf"), &[], None).urdf_dir, PathBuf::from("a"));
}

#[test]
fn mesh_problems_are_named_once_per_reason_with_the_folders_searched() {
    let root = tmp("dedupe");
    let pkg = make_package(&root, "arm_pkg", "arm_pkg");
    let visual = |uri: &str| format!(r#"<visual><geometry><mesh filename="{uri}"/></geometry></visual>"#);
    let gone: String = (1..=4).map(|k| visual(&format!("package://gone_pkg/meshes/part{k}.stl"))).collect();
    let twice = visual("package://arm_pkg/meshes/missing.dae");
    let urdf_text = format!(
        r#"<robot name="m"><link name="base_link">{gone}{twice}</link><link name="link1">{twice}</link>
  <joint name="j" type="revolute"><parent link="base_link"/><child link="link1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#
    );
    let urdf = pkg.join("urdf/m.urdf");
    std::fs::create_dir_all(urdf.parent().unwrap()).unwrap();
    std::fs::write(&urdf, &urdf_text).unwrap();
    let robot = rapier3d_urdf::urdf_rs::read_from_string(&urdf_text).unwrap();
    let (_, problems) = mesh::visual_meshes(&robot, &search(&urdf, &[root.join("nowhere")], None));
    assert_eq!(problems.len(), 2, "{problems:?}");
    let package = problems[0].to_string();
    assert!(package.starts_with("4 meshes (package://gone_pkg/meshes/part1.stl, package://gone_pkg/meshes/part2.stl, package://gone_pkg/meshes/part3.stl and 1 more)"), "{package}");
    let dir = std::fs::canonicalize(urdf.parent().unwrap()).unwrap();
    assert!(package.contains(&root.join("nowhere").display().to_string()) && package.contains(&dir.display().to_string()), "{package}");
    // The same missing file used by two visuals is one problem with one URI.
    assert_eq!(problems[1].uri, "package://arm_pkg/meshes/missing.dae");
    assert!(problems[1].more.is_empty(), "{:?}", problems[1]);
}
