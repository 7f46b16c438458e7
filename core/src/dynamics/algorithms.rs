//! The recursive algorithms over a [`Model`] and its [`Data`], as plain functions (Featherstone
//! 2008): RNEA (Table 5.1) for `tau = ID(q, q', q'') = M q'' + Vm q' + G` (eq. 1 of the paper for
//! any chain), CRBA (Table 6.2) for `M(q)`, the bias `Vm q' + G = ID(q, q', 0)`, `G = ID(q, 0, 0)`,
//! forward dynamics by CRBA + Cholesky of `M q'' = tau - bias`, forward kinematics and the
//! energies. Nothing here allocates: results live in `Data` and are returned by reference.
//!
//! # Panics
//! When a slice's length is not the model's joint count (a programming error; user input is
//! checked where it is read).
// The kernels index several per-joint arrays with one index, as the algorithms are written.
#![allow(clippy::needless_range_loop)]

use super::model::{Data, Model};
use super::spatial::{force_to_parent, motion_to_child, Force, Motion};
use nalgebra::{DMatrix, DVector};

/// `M(q)` could not be factored: it is not positive definite at this configuration.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("the mass matrix is not positive definite (pivot {pivot} of joint {joint})")]
pub struct NotPositiveDefinite {
    pub joint: usize,
    pub pivot: f64,
}

fn check_len(model: &Model, what: &str, v: &[f64]) {
    assert_eq!(v.len(), model.nv(), "{what} has {} entries, the model has {} joints", v.len(), model.nv());
}

/// The inverse dynamics into `data.tau`: velocity and acceleration terms when given, gravity
/// when `with_gravity`.
fn rnea_into(model: &Model, data: &mut Data, q: &[f64], qd: Option<&[f64]>, qdd: Option<&[f64]>, with_gravity: bool) {
    check_len(model, "q", q);
    for i in 0..model.nv() {
        data.pose[i] = model.joint_pose(i, q[i]);
    }
    rnea_at_poses(model, data, qd, qdd, with_gravity);
}

/// [`rnea_into`] at the joint transforms already in `data.pose`.
fn rnea_at_poses(model: &Model, data: &mut Data, qd: Option<&[f64]>, qdd: Option<&[f64]>, with_gravity: bool) {
    qd.inspect(|v| check_len(model, "qd", v));
    qdd.inspect(|v| check_len(model, "qdd", v));
    // Gravity enters as a fictitious upward acceleration of the base (Featherstone 5.3).
    let a0 = Motion { w: nalgebra::Vector3::zeros(), v: if with_gravity { -model.gravity } else { nalgebra::Vector3::zeros() } };
    for i in 0..model.nv() {
        let x = data.pose[i];
        let s = model.subspace(i);
        let (vp, ap) = match model.parent[i] {
            Some(p) => (data.v[p], data.a[p]),
            None => (Motion::ZERO, a0),
        };
        let vj = s.scale(qd.map_or(0.0, |v| v[i]));
        let v = motion_to_child(&x, &vp).add(&vj);
        let a = motion_to_child(&x, &ap).add(&s.scale(qdd.map_or(0.0, |v| v[i]))).add(&v.cross_motion(&vj));
        let inertia = &model.inertia[i];
        data.f[i] = inertia.mul_motion(&a).add(&v.cross_force(&inertia.mul_motion(&v)));
        data.v[i] = v;
        data.a[i] = a;
    }
    for i in (0..model.nv()).rev() {
        data.tau[i] = model.subspace(i).dot(&data.f[i]);
        if let Some(p) = model.parent[i] {
            let fp = force_to_parent(&data.pose[i], &data.f[i]);
            data.f[p] = data.f[p].add(&fp);
        }
    }
}

/// RNEA: the joint torques `tau = M(q) q'' + Vm(q, q') q' + G(q)` (N m or N).
pub fn rnea<'d>(model: &Model, data: &'d mut Data, q: &[f64], qd: &[f64], qdd: &[f64]) -> &'d DVector<f64> {
    rnea_into(model, data, q, Some(qd), Some(qdd), true);
    &data.tau
}

/// `Vm(q, q') q' + G(q)`, Pinocchio's `nonLinearEffects` (N m or N).
pub fn bias<'d>(model: &Model, data: &'d mut Data, q: &[f64], qd: &[f64]) -> &'d DVector<f64> {
    rnea_into(model, data, q, Some(qd), None, true);
    data.bias.copy_from(&data.tau);
    &data.bias
}

/// `G(q)`, the torques that hold the chain still against gravity (N m or N).
pub fn gravity<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> &'d DVector<f64> {
    rnea_into(model, data, q, None, None, true);
    data.gravity.copy_from(&data.tau);
    &data.gravity
}

/// CRBA: the joint-space inertia `M(q)`, both triangles filled. Featherstone's Table 6.2 with
/// every quantity expressed in the root frame: the composite inertias are then plain sums and
/// `M_ij = S_j . (I^c_i S_i)` needs no transform per pair.
pub fn crba<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> &'d DMatrix<f64> {
    forward_kinematics(model, data, q);
    crba_at_world(model, data);
    &data.mass
}

/// `M(q)` and the bias `Vm(q, q') q' + G(q)` at one state, the joint transforms computed once
/// for both (what a controller's sliding law needs every step): the same numbers as [`crba`]
/// and [`bias`] called one after the other.
pub fn mass_and_bias<'d>(model: &Model, data: &'d mut Data, q: &[f64], qd: &[f64]) -> (&'d DMatrix<f64>, &'d DVector<f64>) {
    forward_kinematics(model, data, q);
    rnea_at_poses(model, data, Some(qd), None, true);
    data.bias.copy_from(&data.tau);
    crba_at_world(model, data);
    (&data.mass, &data.bias)
}

/// CRBA at the body frames already in `data.world`.
fn crba_at_world(model: &Model, data: &mut Data) {
    let n = model.nv();
    for i in 0..n {
        let w = &data.world[i];
        data.composite[i] = model.inertia[i].to_parent(w);
        let s = model.subspace(i);
        let (aw, vw) = (w.rot * s.w, w.rot * s.v);
        // The joint's motion about the root origin: [a; p x a] for a rotation about an axis
        // through p, [0; a] for a translation.
        data.s_world[i] = Motion { w: aw, v: vw + w.pos.cross(&aw) };
    }
    for i in (0..n).rev() {
        if let Some(p) = model.parent[i] {
            let c = data.composite[i];
            data.composite[p] = data.composite[p].add(&c);
        }
    }
    for i in 0..n {
        let f: Force = data.composite[i].mul_motion(&data.s_world[i]);
        data.mass[(i, i)] = data.s_world[i].dot(&f);
        let mut j = i;
        while let Some(p) = model.parent[j] {
            j = p;
            let hij = data.s_world[j].dot(&f);
            data.mass[(i, j)] = hij;
            data.mass[(j, i)] = hij;
        }
    }
}

/// Forward dynamics: `q'' = M(q)^-1 (tau - Vm(q, q') q' - G(q))`, by CRBA and a Cholesky
/// factorisation (rad/s^2 or m/s^2).
pub fn forward_dynamics<'d>(model: &Model, data: &'d mut Data, q: &[f64], qd: &[f64], tau: &[f64]) -> Result<&'d DVector<f64>, NotPositiveDefinite> {
    check_len(model, "tau", tau);
    mass_and_bias(model, data, q, qd);
    let n = model.nv();
    for i in 0..n {
        data.qdd[i] = tau[i] - data.bias[i];
    }
    cholesky_in_place(&data.mass, &mut data.chol)?;
    cholesky_solve(&data.chol, &mut data.qdd);
    Ok(&data.qdd)
}

/// Forward dynamics with the joints in `held` at rest and not accelerating (joints stuck by
/// their dry friction, `dynamics/plant.rs`): `q''_h = 0`, and the others' from the reduced
/// system `M_ff q''_f = (tau - Vm q' - G)_f` (the held rows and columns of M replaced by the
/// identity's). `data.mass` and `data.bias` stay the full ones, for the torques that hold the
/// held joints: `M q'' + b - tau` on their rows. With nothing held it is [`forward_dynamics`].
pub fn forward_dynamics_held<'d>(model: &Model, data: &'d mut Data, q: &[f64], qd: &[f64], tau: &[f64], held: &[bool]) -> Result<&'d DVector<f64>, NotPositiveDefinite> {
    check_len(model, "tau", tau);
    assert_eq!(held.len(), model.nv(), "held has {} entries, the model has {} joints", held.len(), model.nv());
    mass_and_bias(model, data, q, qd);
    solve_held(data, tau, held)?;
    Ok(&data.qdd)
}

/// [`forward_dynamics_held`] at the `M` and bias already in `data` (from [`mass_and_bias`]):
/// `data.qdd` from the reduced system, `data.chol` its factor.
pub(crate) fn solve_held(data: &mut Data, tau: &[f64], held: &[bool]) -> Result<(), NotPositiveDefinite> {
    let n = held.len();
    data.chol.copy_from(&data.mass);
    for i in 0..n {
        data.qdd[i] = if held[i] { 0.0 } else { tau[i] - data.bias[i] };
        if held[i] {
            for k in 0..n {
                data.chol[(i, k)] = 0.0;
                data.chol[(k, i)] = 0.0;
            }
            data.chol[(i, i)] = 1.0;
        }
    }
    factor_in_place(&mut data.chol)?;
    cholesky_solve(&data.chol, &mut data.qdd);
    Ok(())
}

/// `L L^T = a`, L written into the lower triangle of `l`.
fn cholesky_in_place(a: &DMatrix<f64>, l: &mut DMatrix<f64>) -> Result<(), NotPositiveDefinite> {
    l.copy_from(a);
    factor_in_place(l)
}

/// `L L^T = a` in place: `a`'s lower triangle is read and overwritten by L, each entry read
/// once before it is written (the same arithmetic as reading from a copy).
pub(crate) fn factor_in_place(l: &mut DMatrix<f64>) -> Result<(), NotPositiveDefinite> {
    let n = l.nrows();
    for j in 0..n {
        let mut d = l[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        if !(d > 0.0 && d.is_finite()) {
            return Err(NotPositiveDefinite { joint: j, pivot: d });
        }
        let ljj = d.sqrt();
        l[(j, j)] = ljj;
        for i in j + 1..n {
            let mut s = l[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s / ljj;
        }
    }
    Ok(())
}

/// Solves `L L^T x = b` in place (`b` becomes `x`).
pub(crate) fn cholesky_solve(l: &DMatrix<f64>, b: &mut DVector<f64>) {
    let n = b.len();
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[(i, k)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[(k, i)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
}

/// Every body's frame in the root frame, into `data.world` (and `data.pose`).
pub fn forward_kinematics<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> &'d [crate::chain::Pose] {
    check_len(model, "q", q);
    for i in 0..model.nv() {
        let x = model.joint_pose(i, q[i]);
        data.pose[i] = x;
        data.world[i] = match model.parent[i] {
            Some(p) => data.world[p].compose(&x),
            None => x,
        };
    }
    &data.world
}

/// Kinetic energy `sum_i 1/2 v_i . I_i v_i` from the bodies' spatial velocities (J); equal to
/// `1/2 q'^T M q'`.
pub fn kinetic_energy(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) -> f64 {
    check_len(model, "qd", qd);
    forward_kinematics(model, data, q);
    let mut t = 0.0;
    for i in 0..model.nv() {
        let vp = model.parent[i].map_or(Motion::ZERO, |p| data.v[p]);
        let v = motion_to_child(&data.pose[i], &vp).add(&model.subspace(i).scale(qd[i]));
        data.v[i] = v;
        t += 0.5 * v.dot(&model.inertia[i].mul_motion(&v));
    }
    t
}

/// Potential energy `-sum_i m_i g . c_i` of the moving bodies, zero with every centre of mass
/// at the root origin's height (J).
pub fn potential_energy(model: &Model, data: &mut Data, q: &[f64]) -> f64 {
    forward_kinematics(model, data, q);
    let mut u = 0.0;
    for i in 0..model.nv() {
        let b = &model.inertia[i];
        if b.m > 0.0 {
            let w = &data.world[i];
            let c = w.rot * (b.h / b.m) + w.pos;
            u -= b.m * model.gravity.dot(&c);
        }
    }
    u
}
