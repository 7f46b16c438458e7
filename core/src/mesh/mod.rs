//! Mesh visuals for the viewer: where a URDF's mesh file is (`resolve`), and what is in it
//! (`load`: STL, OBJ and COLLADA to one triangle list, with the URDF's `scale`), and the binary
//! STL the log embeds (`stl`). Not part of any paper equation: armlab builds no colliders, and
//! the dynamics never read a mesh; only the 3D view does.
//!
//! A mesh that cannot be found or read is a [`MeshProblem`] (a warning that names the URI and
//! what is wrong), never an error that stops a run.

mod load;
mod problem;
mod resolve;
pub mod stl;
mod visuals;

pub use load::{load, TriMesh};
pub use problem::MeshProblem;
pub use resolve::{resolve, PackageSearch};
pub use visuals::{resolve_and_load, visual_meshes, LinkMesh};
