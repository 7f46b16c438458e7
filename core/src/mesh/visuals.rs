//! A URDF's mesh visuals, found and loaded: one URI at a time ([`resolve_and_load`]), or every
//! mesh visual of a robot with its origin and colour ([`visual_meshes`]).

use super::load::{load, TriMesh};
use super::problem::MeshProblem;
use super::resolve::{resolve, PackageSearch};

/// Resolves and loads one URDF mesh URI with its `scale` (1 1 1 when absent).
pub fn resolve_and_load(uri: &str, scale: [f64; 3], search: &PackageSearch) -> Result<TriMesh, MeshProblem> {
    let path = resolve(uri, search)?;
    load(&path, scale).map_err(|reason| MeshProblem::new(uri, format!("{}: {reason}", path.display())))
}

/// One mesh visual of a link, loaded: where it sits in the link's frame, and its colour.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkMesh {
    /// The link (the frame the mesh moves with).
    pub link: String,
    /// The visual's `<origin>` in the link frame: translation (m) and rotation from rpy
    /// (R = Rz(yaw) Ry(pitch) Rx(roll)).
    pub origin: nalgebra::Isometry3<f64>,
    pub mesh: TriMesh,
    /// The visual's material colour (r, g, b, a), if the URDF gives one.
    pub color: Option<[f64; 4]>,
    /// The URI as the URDF wrote it.
    pub uri: String,
}

/// Every mesh visual of `robot`, loaded; a mesh that cannot be found or read is a problem (a
/// warning for the caller to print, one per reason: a missing package or file is named once
/// however many visuals use it), and the others are still loaded.
pub fn visual_meshes(robot: &rapier3d_urdf::urdf_rs::Robot, search: &PackageSearch) -> (Vec<LinkMesh>, Vec<MeshProblem>) {
    use rapier3d_urdf::urdf_rs::Geometry;
    let named: std::collections::HashMap<&str, [f64; 4]> =
        robot.materials.iter().filter_map(|m| m.color.as_ref().map(|c| (m.name.as_str(), c.rgba.0))).collect();
    let (mut meshes, mut problems) = (Vec::new(), Vec::new());
    for link in &robot.links {
        for v in &link.visual {
            let Geometry::Mesh { filename, scale } = &v.geometry else { continue };
            let scale = scale.map(|s| s.0).unwrap_or([1.0; 3]);
            match resolve_and_load(filename, scale, search) {
                Ok(mesh) => {
                    let color = v.material.as_ref().and_then(|m| m.color.as_ref().map(|c| c.rgba.0).or_else(|| named.get(m.name.as_str()).copied()));
                    let [x, y, z] = v.origin.xyz.0;
                    let [r, p, yaw] = v.origin.rpy.0;
                    let origin = nalgebra::Isometry3::from_parts(
                        nalgebra::Translation3::new(x, y, z),
                        nalgebra::UnitQuaternion::from_euler_angles(r, p, yaw),
                    );
                    meshes.push(LinkMesh { link: link.name.clone(), origin, mesh, color, uri: filename.clone() });
                }
                Err(p) => problems.push(p),
            }
        }
    }
    (meshes, MeshProblem::grouped(problems))
}
