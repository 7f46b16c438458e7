//! Mesh files to one triangle list: STL (binary or ASCII), Wavefront OBJ and COLLADA (`.dae`),
//! read by the `mesh-loader` crate (openrr's, the parser rapier's own mesh loader uses); every
//! mesh of a file is merged, and the URDF's per-axis `scale` is applied to the vertices.
//! COLLADA files carry their own `<unit meter>` and up axis, which the parser applies.

use std::path::Path;

/// A triangle mesh in the visual's frame (m): vertices and triangles as vertex indices.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TriMesh {
    pub vertices: Vec<[f32; 3]>,
    pub triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    /// The axis-aligned bounding box (min, max); `None` for an empty mesh.
    pub fn bounds(&self) -> Option<([f32; 3], [f32; 3])> {
        let first = *self.vertices.first()?;
        Some(self.vertices.iter().fold((first, first), |(lo, hi), v| {
            (std::array::from_fn(|i| lo[i].min(v[i])), std::array::from_fn(|i| hi[i].max(v[i])))
        }))
    }
}

/// Loads `path` (format by extension) with `scale` applied; the error says what is wrong.
pub fn load(path: &Path, scale: [f64; 3]) -> Result<TriMesh, String> {
    let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    let loader = mesh_loader::Loader::default();
    let scene = match ext.as_str() {
        "stl" => loader.load_stl(path),
        "obj" => loader.load_obj(path),
        "dae" => loader.load_collada(path),
        other => return Err(format!("unsupported mesh format `.{other}` (STL, OBJ and COLLADA .dae are read)")),
    }
    .map_err(|e| format!("cannot read: {e}"))?;
    let mut out = TriMesh::default();
    for m in &scene.meshes {
        let base = out.vertices.len() as u32;
        out.vertices.extend(m.vertices.iter().map(|v| std::array::from_fn(|i| (v[i] as f64 * scale[i]) as f32)));
        for f in &m.faces {
            if f.iter().any(|&i| i as usize >= m.vertices.len()) {
                return Err(format!("face {f:?} of mesh `{}` indexes past its {} vertices", m.name, m.vertices.len()));
            }
            out.triangles.push([base + f[0], base + f[1], base + f[2]]);
        }
    }
    if out.triangles.is_empty() {
        return Err("no triangles".into());
    }
    if out.vertices.iter().flatten().any(|x| !x.is_finite()) {
        return Err("non-finite vertex coordinates".into());
    }
    Ok(out)
}
