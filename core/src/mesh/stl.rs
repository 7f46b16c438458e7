//! Binary STL, the form in which the log embeds a mesh (a Foxglove `ModelPrimitive` with
//! `media_type` `model/stl`): an 80-byte header, a little-endian u32 triangle count, then per
//! triangle a normal, three vertices (f32 x, y, z each) and a u16 attribute. STL shares no
//! vertices, so a mesh of T triangles is 84 + 50 T bytes.

use super::load::TriMesh;

/// The header armlab writes (80 bytes; must not start with `solid`, which marks ASCII STL).
const HEADER: &[u8; 80] = b"armlab binary STL                                                               ";

/// Encodes `mesh` as binary STL.
pub fn encode(mesh: &TriMesh) -> Vec<u8> {
    let mut out = Vec::with_capacity(84 + 50 * mesh.triangles.len());
    out.extend_from_slice(HEADER);
    out.extend_from_slice(&(mesh.triangles.len() as u32).to_le_bytes());
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.vertices[i as usize]);
        let n = normal(a, b, c);
        for v in [n, a, b, c] {
            for x in v {
                out.extend_from_slice(&x.to_le_bytes());
            }
        }
        out.extend_from_slice(&0u16.to_le_bytes());
    }
    out
}

/// The unit normal of triangle (a, b, c) by the right-hand rule (zero if degenerate).
fn normal(a: [f32; 3], b: [f32; 3], c: [f32; 3]) -> [f32; 3] {
    let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    if len > 0.0 { n.map(|x| x / len) } else { [0.0; 3] }
}
