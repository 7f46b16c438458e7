//! Identities of the nominal model (CONTROL.md section 1): M symmetric positive definite,
//! M' - 2 Vm skew-symmetric, forward and inverse dynamics satisfy the Euler-Lagrange equations
//! of a Lagrangian written from the links' kinematics (finite differences), and the general planar
//! model reproduces the paper's printed entries (with the M11 reading).

mod common;
use armlab::model::ArmParams;
use common::TestRng;
use nalgebra::{Matrix2, Vector2};

fn arms() -> Vec<ArmParams> {
    let mut payload = ArmParams::paper();
    payload.m2 = 1.5;
    payload.lc2 = 2.0 / 3.0;
    payload.i2 = 1.0 / 6.0; // about the COM, as in two_link_payload.urdf
    vec![ArmParams::paper(), ArmParams::uniform_rods(1.0, 2.0, 1.0, 1.3), payload]
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let mut rng = TestRng(7);
    for p in arms() {
        for _ in 0..1000 {
            let q = Vector2::new(rng.range(-10.0, 10.0), rng.range(-10.0, 10.0));
            let m = p.mass_matrix(&q);
            assert_eq!(m[(0, 1)], m[(1, 0)]);
            let eig = m.symmetric_eigenvalues();
            assert!(eig.min() > 1e-3, "M not PD at {q:?}: {eig:?}");
        }
    }
}

#[test]
fn mdot_minus_two_coriolis_is_skew() {
    let mut rng = TestRng(11);
    for p in arms() {
        for _ in 0..500 {
            let q = Vector2::new(rng.range(-4.0, 4.0), rng.range(-4.0, 4.0));
            let qd = Vector2::new(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0));
            let h = 1e-6;
            let mdot = (p.mass_matrix(&(q + qd * h)) - p.mass_matrix(&(q - qd * h))) / (2.0 * h);
            let n: Matrix2<f64> = mdot - 2.0 * p.coriolis(&q, &qd);
            let sym = n + n.transpose();
            assert!(sym.abs().max() < 1e-6, "M' - 2C not skew at q={q:?} qd={qd:?}: {n:?}");
            // And x^T (M' - 2C) x = 0 for any x.
            let x = Vector2::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
            assert!((x.transpose() * n * x)[0].abs() < 1e-6);
        }
    }
}

/// The Lagrangian `L = T - V` of the two links, from their kinematics alone (not from M, Vm or G):
/// centres of mass at `lc1 (c1, s1)` and `l1 (c1, s1) + lc2 (c12, s12)` in the vertical plane
/// (z up), link rotation rates `q1'` and `q1' + q2'`, inertias about the centres of mass.
fn lagrangian(p: &ArmParams, q: Vector2<f64>, qd: Vector2<f64>) -> f64 {
    let (s1, c1, s12, c12) = (q[0].sin(), q[0].cos(), (q[0] + q[1]).sin(), (q[0] + q[1]).cos());
    let (w1, w2) = (qd[0], qd[0] + qd[1]);
    let v1 = Vector2::new(-p.lc1 * s1 * w1, p.lc1 * c1 * w1);
    let v2 = Vector2::new(-p.l1 * s1 * w1 - p.lc2 * s12 * w2, p.l1 * c1 * w1 + p.lc2 * c12 * w2);
    let t = 0.5 * (p.m1 * v1.norm_squared() + p.i1 * w1 * w1 + p.m2 * v2.norm_squared() + p.i2 * w2 * w2);
    let v = p.g * (p.m1 * p.lc1 * s1 + p.m2 * (p.l1 * s1 + p.lc2 * s12));
    t - v
}

/// The torque the Euler-Lagrange equations give for the motion `(q, q', q'')`:
/// `tau = d/dt dL/dq' - dL/dq`, every derivative by central differences of [`lagrangian`]
/// (`d/dt` along `q + q' h`, `q' + q'' h`).
fn euler_lagrange(p: &ArmParams, q: Vector2<f64>, qd: Vector2<f64>, qdd: Vector2<f64>) -> Vector2<f64> {
    let unit = |i: usize| if i == 0 { Vector2::new(1.0, 0.0) } else { Vector2::new(0.0, 1.0) };
    // L is quadratic in q': the central difference in q' is exact but for round-off.
    let hv = 1e-3;
    let momentum = |q: Vector2<f64>, qd: Vector2<f64>| {
        Vector2::from_fn(|i, _| (lagrangian(p, q, qd + unit(i) * hv) - lagrangian(p, q, qd - unit(i) * hv)) / (2.0 * hv))
    };
    let ht = 1e-4;
    let dpdt = (momentum(q + qd * ht, qd + qdd * ht) - momentum(q - qd * ht, qd - qdd * ht)) / (2.0 * ht);
    let hq = 1e-6;
    let dldq = Vector2::from_fn(|i, _| (lagrangian(p, q + unit(i) * hq, qd) - lagrangian(p, q - unit(i) * hq, qd)) / (2.0 * hq));
    dpdt - dldq
}

#[test]
fn forward_dynamics_satisfies_the_euler_lagrange_equations() {
    // An independent computation of the dynamics: the accelerations the model gives for a
    // torque must make the Euler-Lagrange equations of the links' Lagrangian (written from the
    // kinematics, without M, Vm or G) give that torque back. Finite differences: relative
    // error about 1e-7 (round-off over ht = 1e-4 and the truncation ht^2); the bound 1e-5.
    let mut rng = TestRng(13);
    for p in arms() {
        for _ in 0..300 {
            let q = Vector2::new(rng.range(-4.0, 4.0), rng.range(-4.0, 4.0));
            let qd = Vector2::new(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0));
            let tau = Vector2::new(rng.range(-50.0, 50.0), rng.range(-50.0, 50.0));
            let qdd = p.forward_dynamics(&q, &qd, &tau).expect("M invertible");
            let el = euler_lagrange(&p, q, qd, qdd);
            assert!((el - tau).norm() < 1e-5 * (1.0 + tau.norm()), "forward dynamics at q={q:?} qd={qd:?}: Euler-Lagrange gives {el:?} for {tau:?}");
            // The inverse dynamics of an arbitrary motion is its Euler-Lagrange torque.
            let a = Vector2::new(rng.range(-20.0, 20.0), rng.range(-20.0, 20.0));
            let (inv, el) = (p.inverse_dynamics(&q, &qd, &a), euler_lagrange(&p, q, qd, a));
            assert!((inv - el).norm() < 1e-5 * (1.0 + el.norm()), "inverse dynamics {inv:?} vs Euler-Lagrange {el:?}");
            // f + g u is the same acceleration (eq. 2 with zeta = 0).
            let eq2 = p.f(&q, &qd) + p.g_matrix(&q) * tau;
            assert!((euler_lagrange(&p, q, qd, eq2) - tau).norm() < 1e-5 * (1.0 + tau.norm()), "f + g u at q={q:?}");
        }
    }
}

#[test]
fn paper_entries_match_general_model() {
    // The paper's printed entries (section 2), with m1 l^2/3 for the first M11 term.
    let (m1, m2, l, g) = (1.0, 1.0, 1.0, 9.81);
    let p = ArmParams::paper();
    let mut rng = TestRng(17);
    for _ in 0..200 {
        let q = Vector2::new(rng.range(-4.0, 4.0), rng.range(-4.0, 4.0));
        let qd = Vector2::new(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0));
        let (c2, s2) = (q[1].cos(), q[1].sin());
        let m = Matrix2::new(
            m1 * l * l / 3.0 + 4.0 * m2 * l * l / 3.0 + m2 * l * l * c2,
            m2 * l * l / 3.0 + m2 * l * l / 2.0 * c2,
            m2 * l * l / 3.0 + m2 * l * l / 2.0 * c2,
            m2 * l * l / 3.0,
        );
        let vm = Matrix2::new(
            -(m2 * l * l / 2.0) * qd[1] * s2,
            -(m2 * l * l / 2.0) * (qd[0] + qd[1]) * s2,
            (m2 * l * l / 2.0) * qd[0] * s2,
            0.0,
        );
        let gv = Vector2::new(
            m2 * g * l * q[0].cos() + m1 * g * l / 2.0 * q[0].cos() + m2 * g * l / 2.0 * (q[0] + q[1]).cos(),
            m2 * g * l / 2.0 * (q[0] + q[1]).cos(),
        );
        assert!((p.mass_matrix(&q) - m).abs().max() < 1e-12);
        assert!((p.coriolis(&q, &qd) - vm).abs().max() < 1e-12);
        assert!((p.gravity(&q) - gv).abs().max() < 1e-12);
    }
}

#[test]
fn gravity_is_the_potential_gradient() {
    // G = dV/dq with V = sum m_i g z_ci: an independent check of the gravity signs.
    let p = ArmParams::uniform_rods(1.3, 0.7, 1.1, 0.9);
    let v = |q: Vector2<f64>| {
        let z1 = p.lc1 * q[0].sin();
        let z2 = p.l1 * q[0].sin() + p.lc2 * (q[0] + q[1]).sin();
        p.g * (p.m1 * z1 + p.m2 * z2)
    };
    let mut rng = TestRng(19);
    for _ in 0..200 {
        let q = Vector2::new(rng.range(-4.0, 4.0), rng.range(-4.0, 4.0));
        let h = 1e-6;
        let grad = Vector2::new(
            (v(q + Vector2::new(h, 0.0)) - v(q - Vector2::new(h, 0.0))) / (2.0 * h),
            (v(q + Vector2::new(0.0, h)) - v(q - Vector2::new(0.0, h))) / (2.0 * h),
        );
        assert!((grad - p.gravity(&q)).norm() < 1e-6);
    }
}

#[test]
fn measured_gap_recovers_a_known_extra_acceleration() {
    // If the true plant is the model plus a constant extra acceleration z, the measured gap
    // over one exact step is z.
    let p = ArmParams::paper();
    let q = Vector2::new(0.3, -0.4);
    let qd = Vector2::new(0.2, 0.1);
    let tau = Vector2::new(5.0, 1.0);
    let z = Vector2::new(0.7, -1.1);
    let dt = 1e-3;
    let qdd = p.f(&q, &qd) + p.g_matrix(&q) * tau + z;
    let gap = p.measured_gap(&q, &qd, &tau, &(qd + qdd * dt), dt);
    assert!((gap - z).norm() < 1e-9);
}

#[test]
fn the_chain_nominal_equals_the_closed_form_with_velocity() {
    // The URDF-derived nominal (CRBA + RNEA on the chain, what every arm's controller uses)
    // against the paper's closed form (eq. 1, checked against a Lagrangian above) with the
    // parameters read off the same chain, at seeded states with q' != 0: M, the bias
    // Vm(q, q') q' + G and f = -M^-1 (Vm q' + G) to 1e-12. Dropping the Coriolis term (the
    // bias at q' = 0) misses by |Vm q'|, here above 0.1 N m.
    use armlab::controller::nominal::Nominal;
    use nalgebra::DVector;
    for name in ["two_link.urdf", "two_link_payload.urdf", "two_link_long2.urdf"] {
        let arm = common::arm(name);
        let p = common::closed_form_params(&arm);
        let mut nominal = Nominal::chain_for(armlab::dynamics::Model::from_chain(&arm.chain.without_friction()), 2).unwrap();
        let mut rng = TestRng(7);
        for _ in 0..20 {
            let q = Vector2::new(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0));
            let qd = Vector2::new(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0));
            let (qv, qdv) = (DVector::from_column_slice(q.as_slice()), DVector::from_column_slice(qd.as_slice()));
            let (m, f) = {
                let (m, f) = nominal.mass_and_f(&qv, &qdv);
                (m.clone(), f.clone())
            };
            let bias = nominal.bias(&qv, &qdv).clone();
            let (m_ref, bias_ref, f_ref) = (p.mass_matrix(&q), p.bias(&q, &qd), p.f(&q, &qd));
            for r in 0..2 {
                assert!((bias[r] - bias_ref[r]).abs() < 1e-12 * bias_ref.amax().max(1.0), "{name} bias at q {q:?} q' {qd:?}: {bias} vs {bias_ref}");
                assert!((f[r] - f_ref[r]).abs() < 1e-12 * f_ref.amax().max(1.0), "{name} f: {f} vs {f_ref}");
                for c in 0..2 {
                    assert!((m[(r, c)] - m_ref[(r, c)]).abs() < 1e-12 * m_ref.amax(), "{name} M: {m} vs {m_ref}");
                }
            }
            // The states exercise the velocity terms: the bias differs from G alone.
            if qd.amax() > 1.0 {
                assert!((bias_ref - p.gravity(&q)).amax() > 0.1 || q[1].sin().abs() < 0.1, "{name}: q' {qd:?} moves the bias little");
            }
        }
    }
}
