//! Each link's mass properties for rapier, built by armlab in f64 (issue 22, item 1).
//!
//! rapier3d-urdf 0.36.1 hands every `<inertial>` tensor to parry3d 0.31.1's
//! `MassProperties::with_inertia_matrix`, which diagonalizes it with glamx 0.3.1's f32
//! eigensolver (`SymmetricEigen3::eigenvector1`). That solver takes the first eigenvector
//! from the cross products of the columns of `I - lambda_1 1`, and returns the x axis whenever
//! the largest squared cross product is below an *absolute* 1e-20: for a tensor whose entries
//! are below about 1e-5 kg m^2 (a 12 g jaw, a small wrist, a finger) the smallest principal
//! moment is then put on x whatever its axis, and with products of inertia the whole frame is
//! wrong. The engine carried another link than the URDF's: on a 5-joint hobby arm with a 12 g
//! jaw welded to the wrist, 1.21x the analytic plant's ISE on the wrist roll.
//!
//! [`mass_properties`] does the decomposition in f64 (nalgebra's `SymmetricEigen`, which
//! scales by the matrix's norm), from the tensor rotated into the link frame by the
//! inertial's rpy (which rapier3d-urdf also ignores), and gives rapier the principal moments
//! and frame directly (`with_principal_inertia_frame`). `engine::load_with` sets them on each
//! body whose loader-built inertia does not reproduce the URDF's tensor ([`repaired`]), before
//! it is inserted; where the loader's is right it is kept, so that the paper's arm and every
//! arm without such links run bit for bit as before. The upstream fix is described in
//! `upstream/glamx-0.3.1-eigen3-threshold.md`.

use nalgebra::{Matrix3, Rotation3, SymmetricEigen, UnitQuaternion};
use rapier3d::prelude::*;
use rapier3d_urdf::urdf_rs;

/// The inertial's tensor in the link frame (kg m^2): `R I R^T`, R from its rpy.
pub fn tensor_in_link_frame(inertial: &urdf_rs::Inertial) -> Matrix3<f64> {
    let i = &inertial.inertia;
    let t = Matrix3::new(i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz);
    let [r, p, y] = inertial.origin.rpy.0;
    let rot = Rotation3::from_euler_angles(r, p, y);
    rot.matrix() * t * rot.matrix().transpose()
}

/// The principal moments (ascending is not required) and a right-handed principal frame of a
/// symmetric tensor, in f64. Negative moments (a tensor that is not positive semi-definite)
/// are clamped to 0 as parry does.
pub fn principal(tensor: &Matrix3<f64>) -> ([f64; 3], UnitQuaternion<f64>) {
    let sym = 0.5 * (tensor + tensor.transpose());
    let eig = SymmetricEigen::new(sym);
    let mut v = eig.eigenvectors;
    if v.determinant() < 0.0 {
        v.column_mut(2).neg_mut();
    }
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(v));
    let e = eig.eigenvalues;
    ([e[0].max(0.0), e[1].max(0.0), e[2].max(0.0)], rot)
}

/// rapier's mass properties of a URDF inertial: centre of mass, mass, and the principal
/// moments and frame computed in f64 ([`principal`]) from the tensor in the link frame.
pub fn mass_properties(inertial: &urdf_rs::Inertial) -> MassProperties {
    let c = inertial.origin.xyz.0;
    let (mut moments, rot) = principal(&tensor_in_link_frame(inertial));
    // rapier inverts the principal inertia as a whole: one zero moment (a thin rod's
    // `ixx = 0`) and the body's whole rotational inertia is lost. A zero moment beside nonzero
    // ones is raised to `ZERO_MOMENT_FLOOR` of the largest (see there).
    let largest = moments.iter().copied().fold(0.0, f64::max);
    for m in &mut moments {
        *m = m.max(largest * ZERO_MOMENT_FLOOR);
    }
    let q = rot.into_inner().coords; // (x, y, z, w)
    let frame = Rotation::from_xyzw(q.x as Real, q.y as Real, q.z as Real, q.w as Real).normalize();
    MassProperties::with_principal_inertia_frame(
        Vector::new(c[0] as Real, c[1] as Real, c[2] as Real),
        inertial.mass.value as Real,
        Vector::new(moments[0] as Real, moments[1] as Real, moments[2] as Real),
        frame,
    )
}

/// What rapier3d-urdf builds for `inertial` (parry's f32 decomposition of the tensor as
/// given, the rpy ignored).
pub fn loader_mass_properties(inertial: &urdf_rs::Inertial) -> MassProperties {
    let c = inertial.origin.xyz.0;
    let i = &inertial.inertia;
    let t = nalgebra::Matrix3::<Real>::new(
        i.ixx as Real, i.ixy as Real, i.ixz as Real,
        i.ixy as Real, i.iyy as Real, i.iyz as Real,
        i.ixz as Real, i.iyz as Real, i.izz as Real,
    );
    MassProperties::with_inertia_matrix(Vector::new(c[0] as Real, c[1] as Real, c[2] as Real), inertial.mass.value as Real, t.into())
}

/// The largest entry of `a - b` over the largest principal moment of `b` (0 for a zero `b`
/// equal to `a`; infinite for a zero `b` that `a` is not).
pub fn relative_error(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    let scale = principal(b).0.iter().copied().fold(0.0, f64::max);
    let d = (a - b).abs().max();
    if d == 0.0 { 0.0 } else { d / scale }
}

/// Above this [`relative_error`], the loader's decomposition is not the URDF's tensor (f32
/// reconstructs a right one to about 1e-7).
pub const LOADER_TOLERANCE: f64 = 1e-5;

/// The mass properties to give rapier instead of the loader's, when the loader's do not
/// reproduce the tensor in the link frame to [`LOADER_TOLERANCE`]; `None` when they do (the
/// loader's are kept, so that an arm whose links it reads right runs bit for bit as before).
/// `inertial`'s rpy must already be folded into its tensor (`engine::inertias_in_link_frames`).
/// Also when some principal moment is zero and another is not (see [`mass_properties`]).
pub fn repaired(inertial: &urdf_rs::Inertial) -> Option<MassProperties> {
    let want = tensor_in_link_frame(inertial);
    let got = engine_tensor(&loader_mass_properties(inertial));
    let (moments, _) = principal(&want);
    let largest = moments.iter().copied().fold(0.0, f64::max);
    let zero_beside_nonzero = largest > 0.0 && moments.iter().any(|&m| m < largest * ZERO_MOMENT_FLOOR);
    (zero_beside_nonzero || relative_error(&got, &want) > LOADER_TOLERANCE).then(|| mass_properties(inertial))
}

/// A principal moment below this fraction of the largest is raised to it for the engine
/// ([`mass_properties`]). rapier works in f32 on the inverse principal inertia, so the floor
/// sets the conditioning: measured on a thin rod (`tests/mass_check.rs`), a floor of 1e-9 left
/// the engine's M 2e-2 off CRBA's at a rotated state, 1e-4 1.2e-5, 1e-3 under 1e-5. The
/// moment it adds is about the axis the body had none on, 1e-3 of its largest.
pub const ZERO_MOMENT_FLOOR: f64 = 1e-3;

/// The tensor (kg m^2, link frame) that rapier's mass properties `mp` stand for, in f64.
pub fn engine_tensor(mp: &MassProperties) -> Matrix3<f64> {
    let m = mp.reconstruct_inertia_matrix();
    Matrix3::from_fn(|r, c| m.col(c)[r] as f64)
}
