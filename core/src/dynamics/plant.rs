//! The analytic plant of any chain (issue 11, item 4): classic RK4 of the forward dynamics
//! `M(q) q'' = tau - Vm(q, q') q' - G(q) - F q' + f` with the URDF's viscous damping `F` and
//! exact Coulomb dry friction `f` (issue 32, item 1), with sticking:
//! - a joint at rest (`q' = 0`) with dry friction `fc` sticks while the torque that holds it,
//!   `(M q'' + Vm q' + G - tau + F q')_i` with the stuck joints' `q''` = 0, is at most `fc_i`:
//!   it then stays at rest over the step (the others move by the reduced dynamics,
//!   [`forward_dynamics_held`]). The joints at rest take the friction torques that solve their
//!   box-constrained complementarity problem (held inside the box, sliding at its edge the way
//!   their acceleration points), by projected Gauss-Seidel: the solution is unique, so
//!   several joints at rest are decided together, not one after another;
//! - a moving joint, or one breaking free, slides against the full friction `-fc sign(q')`,
//!   constant over the step (the sign of its motion at the step's start), so RK4 integrates a
//!   smooth right-hand side;
//! - a sliding joint whose velocity reverses within a step stops in it: the step is split at
//!   the reversal's time (the linear interpolation of its velocity), the joint set at rest
//!   there, and the rest of the step starts with a new stick test;
//! - a step with a stick/slip event (a joint at rest released, a reversal, or a held joint
//!   that friction can no longer hold at the step's end) is taken again in [`REFINE`] parts,
//!   each with its own events: every event's time is resolved to `dt / REFINE`.
//!
//! The regularised `fc tanh(q'/v0)` ([`DRY_FRICTION_V0`]) of the earlier twin let a joint
//! that friction holds creep, and made the twin stiff (a joint at 190 rad/s after one step on
//! a friction-held wrist). It is the engine's independent twin for parity tests and fast
//! sweeps. It does not implement [`crate::plant::Plant`] itself: `plant/chain_plants.rs` wraps
//! it for a run's joint count. Torques are held constant over a step; the step allocates
//! nothing.
// RK4 stages index several per-joint arrays with one index.
#![allow(clippy::needless_range_loop)]

use super::algorithms::{cholesky_solve, factor_in_place, forward_dynamics_held, kinetic_energy, mass_and_bias, potential_energy, solve_held, NotPositiveDefinite};
use nalgebra::DMatrix;
use super::model::{Data, Model};
use nalgebra::DVector;

/// The most sweeps of the friction torques' projected Gauss-Seidel (`ChainPlant::stick_or_slip`);
/// a few reach 1e-13 on the shipped arms' couplings.
pub const PGS_SWEEPS: usize = 200;

/// The parts a step with a stick/slip event is taken again in ([`ChainPlant::step`]).
pub const REFINE: usize = 10;

/// The most splits of one step at velocity reversals ([`ChainPlant::step`]); the rest of a
/// step after them is one span.
pub const MAX_SPLITS: usize = 4;

/// Velocity scale of the regularised dry friction `fc tanh(q'/v0)` that the analytic twin used
/// before its exact Coulomb friction (rad/s or m/s); kept for comparisons with that twin.
pub const DRY_FRICTION_V0: f64 = 1e-3;

/// RK4 integration of a chain's rigid-body model with its joint friction.
#[derive(Debug, Clone)]
pub struct ChainPlant {
    model: Model,
    data: Data,
    dt: f64,
    q: DVector<f64>,
    qd: DVector<f64>,
    // RK4 stages (position and velocity derivatives), a trial state and the net torque.
    kq: [DVector<f64>; 4],
    kv: [DVector<f64>; 4],
    q_trial: DVector<f64>,
    qd_trial: DVector<f64>,
    tau_net: DVector<f64>,
    // Per joint over the step: stuck by its dry friction, and the direction of its sliding
    // (+1, -1; 0 when stuck or frictionless), its friction being `-fc dir`.
    held: Vec<bool>,
    dir: Vec<f64>,
    // The step's start, restored on an error.
    q_start: DVector<f64>,
    qd_start: DVector<f64>,
    // The stick test: M^-1's candidate columns (and one being solved), the accelerations
    // without the candidates' friction, their friction torques.
    minv: DMatrix<f64>,
    column: DVector<f64>,
    a0: DVector<f64>,
    f: Vec<f64>,
}

impl ChainPlant {
    /// The plant of `model` at step `dt` (s), at rest at q = 0.
    pub fn new(model: Model, dt: f64) -> Self {
        let n = model.nv();
        let z = || DVector::zeros(n);
        ChainPlant {
            data: Data::new(&model),
            model,
            dt,
            q: z(),
            qd: z(),
            kq: [z(), z(), z(), z()],
            kv: [z(), z(), z(), z()],
            q_trial: z(),
            qd_trial: z(),
            tau_net: z(),
            held: vec![false; n],
            dir: vec![0.0; n],
            q_start: z(),
            qd_start: z(),
            minv: DMatrix::zeros(n, n),
            column: z(),
            a0: z(),
            f: vec![0.0; n],
        }
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Joint positions (rad or m).
    pub fn q(&self) -> &DVector<f64> {
        &self.q
    }

    /// Joint velocities (rad/s or m/s).
    pub fn qd(&self) -> &DVector<f64> {
        &self.qd
    }

    /// Places the chain at a state.
    ///
    /// # Panics
    /// If a slice's length is not the joint count.
    pub fn set_state(&mut self, q: &[f64], qd: &[f64]) {
        self.q.copy_from_slice(q);
        self.qd.copy_from_slice(qd);
    }

    /// Kinetic plus potential energy of the current state (J).
    pub fn energy(&mut self) -> f64 {
        kinetic_energy(&self.model, &mut self.data, self.q.as_slice(), self.qd.as_slice())
            + potential_energy(&self.model, &mut self.data, self.q.as_slice())
    }

    /// Whether joint `i` was stuck by its dry friction over the last step.
    pub fn stuck(&self, i: usize) -> bool {
        self.held[i]
    }

    /// Advances one step of `dt` with joint torques `tau` (N m or N) held constant. On an
    /// error the state is left unchanged.
    pub fn step(&mut self, tau: &[f64]) -> Result<(), NotPositiveDefinite> {
        self.q_start.copy_from(&self.q);
        self.qd_start.copy_from(&self.qd);
        let mut result = self.advance(tau, self.dt);
        // A joint held over the step that friction can no longer hold at its end broke away
        // within it: an event too.
        if let Ok(false) = result
            && self.held.iter().any(|&h| h)
        {
            result = self.stick_or_slip(tau);
        }
        // A step with a stick/slip event is taken again in REFINE parts, each with its own
        // events: an event's time is then resolved to dt / REFINE.
        if let Ok(true) = result {
            self.q.copy_from(&self.q_start);
            self.qd.copy_from(&self.qd_start);
            for _ in 0..REFINE {
                result = self.advance(tau, self.dt / REFINE as f64);
                if result.is_err() {
                    break;
                }
            }
        }
        if result.is_err() {
            self.q.copy_from(&self.q_start);
            self.qd.copy_from(&self.qd_start);
        }
        result.map(|_| ())
    }

    /// The step, split where a sliding joint's velocity reverses: the span up to the first
    /// reversal (its time by the linear interpolation of that joint's velocity over the span)
    /// ends with that joint at rest, and the rest of the step starts with a new stick test, at
    /// most [`MAX_SPLITS`] times a step. Without the split, a joint that stops and moves back
    /// within a step would lose the rest of that step's motion: an error of the order of the
    /// step at every reversal (under a chattering SMC, several a second: 40% of a joint's ISE
    /// at 1 ms on the three-link arm, measured before the split).
    /// Returns whether a stick/slip event happened in the span: a joint released from rest,
    /// or a sliding joint's reversal.
    fn advance(&mut self, tau: &[f64], span: f64) -> Result<bool, NotPositiveDefinite> {
        let n = self.q.len();
        let mut left = span;
        let mut event = false;
        for split in 0..=MAX_SPLITS {
            event |= self.stick_or_slip(tau)?;
            // The stage at the span's start is the last one the stick test solved.
            self.kv[0].copy_from(&self.data.qdd);
            self.kq[0].copy_from(&self.qd);
            self.stages(tau, left)?;
            let mut first: Option<(usize, f64)> = None;
            for i in 0..n {
                let v1 = self.qd[i] + left / 6.0 * (self.kv[0][i] + 2.0 * self.kv[1][i] + 2.0 * self.kv[2][i] + self.kv[3][i]);
                if self.dir[i] != 0.0 && self.qd[i] * self.dir[i] > 0.0 && v1 * self.dir[i] < 0.0 {
                    let theta = self.qd[i] / (self.qd[i] - v1);
                    if first.is_none_or(|(_, t)| theta < t) {
                        first = Some((i, theta));
                    }
                }
            }
            match first {
                Some((i, theta)) if split < MAX_SPLITS && theta < 1.0 => {
                    let part = theta * left;
                    self.stages(tau, part)?;
                    self.apply(part);
                    self.qd[i] = 0.0;
                    left -= part;
                    event = true;
                }
                _ => {
                    event |= self.apply(left);
                    return Ok(event);
                }
            }
        }
        Ok(event)
    }

    /// RK4's stages 1 to 3 over `span` from the current state, stage 0 given.
    fn stages(&mut self, tau: &[f64], span: f64) -> Result<(), NotPositiveDefinite> {
        let weights = [0.0, 0.5, 0.5, 1.0];
        for s in 1..4 {
            let w = weights[s] * span;
            for i in 0..self.q.len() {
                self.q_trial[i] = self.q[i] + w * self.kq[s - 1][i];
                self.qd_trial[i] = self.qd[i] + w * self.kv[s - 1][i];
            }
            self.net_torque(tau, s);
            let qdd = forward_dynamics_held(&self.model, &mut self.data, self.q_trial.as_slice(), self.qd_trial.as_slice(), self.tau_net.as_slice(), &self.held)?;
            self.kv[s].copy_from(qdd);
            self.kq[s].copy_from(&self.qd_trial);
        }
        Ok(())
    }

    /// The RK4 update over `span`; a sliding joint whose velocity still reversed (a later
    /// reversal, or the last split's) stopped in it. Returns whether one did.
    fn apply(&mut self, span: f64) -> bool {
        let mut stopped = false;
        for i in 0..self.q.len() {
            self.q[i] += span / 6.0 * (self.kq[0][i] + 2.0 * self.kq[1][i] + 2.0 * self.kq[2][i] + self.kq[3][i]);
            self.qd[i] += span / 6.0 * (self.kv[0][i] + 2.0 * self.kv[1][i] + 2.0 * self.kv[2][i] + self.kv[3][i]);
            if self.dir[i] != 0.0 && self.qd[i] * self.dir[i] < 0.0 {
                self.qd[i] = 0.0;
                stopped = true;
            }
        }
        stopped
    }

    /// The net torque of stage `s` (its trial velocity, or the state's at stage 0): the torque
    /// less the damping and the sliding joints' friction `fc dir`.
    fn net_torque(&mut self, tau: &[f64], s: usize) {
        let v = if s == 0 { &self.qd } else { &self.qd_trial };
        for i in 0..self.q.len() {
            self.tau_net[i] = tau[i] - self.model.damping[i] * v[i] - self.model.friction[i] * self.dir[i];
        }
    }

    /// The stick/slip state of every joint for this span, and the accelerations at its start
    /// (in `data.qdd`). The joints at rest with dry friction (the candidates) take friction
    /// torques `f` within `[-fc, fc]` that solve the box-constrained complementarity problem
    /// of their accelerations `a = A f + a0` (`A` the candidates' block of `M^-1`, `a0` their
    /// accelerations without the candidates' friction): `f` inside the box and `a = 0` (held),
    /// or `f = -fc` and `a >= 0`, or `f = fc` and `a <= 0` (sliding against the full friction).
    /// `A` is positive definite, so the solution is unique; projected Gauss-Seidel reaches it
    /// (exactly, in one sweep, for one candidate). Returns whether a candidate slides.
    fn stick_or_slip(&mut self, tau: &[f64]) -> Result<bool, NotPositiveDefinite> {
        let n = self.q.len();
        for i in 0..n {
            let fc = self.model.friction[i];
            self.held[i] = fc > 0.0 && self.qd[i] == 0.0;
            self.dir[i] = if fc > 0.0 && self.qd[i] != 0.0 { self.qd[i].signum() } else { 0.0 };
        }
        mass_and_bias(&self.model, &mut self.data, self.q.as_slice(), self.qd.as_slice());
        self.net_torque(tau, 0);
        if self.held.iter().any(|&h| h) {
            // a0 = M^-1 (tau_net - b), and the candidates' columns of M^-1.
            self.data.chol.copy_from(&self.data.mass);
            factor_in_place(&mut self.data.chol)?;
            for i in 0..n {
                self.a0[i] = self.tau_net[i] - self.data.bias[i];
            }
            cholesky_solve(&self.data.chol, &mut self.a0);
            for j in (0..n).filter(|&j| self.held[j]) {
                self.column.fill(0.0);
                self.column[j] = 1.0;
                cholesky_solve(&self.data.chol, &mut self.column);
                self.minv.set_column(j, &self.column);
            }
            friction_pgs(&self.minv, &self.a0, &self.held, &self.model.friction, &mut self.f);
            // The candidates' accelerations at the solution (into `column`), then each decided.
            for i in 0..n {
                self.column[i] = if self.held[i] { accel_of(&self.minv, &self.a0, &self.held, &self.f, i) } else { 0.0 };
            }
            for i in 0..n {
                let (fc, a) = (self.model.friction[i], self.column[i]);
                if self.held[i] && ((self.f[i] == fc && a < 0.0) || (self.f[i] == -fc && a > 0.0)) {
                    self.held[i] = false;
                    self.dir[i] = a.signum();
                }
            }
            self.net_torque(tau, 0);
        }
        let released = (0..n).any(|i| self.model.friction[i] > 0.0 && self.qd[i] == 0.0 && !self.held[i]);
        solve_held(&mut self.data, self.tau_net.as_slice(), &self.held)?;
        Ok(released)
    }
}

/// Candidate `i`'s acceleration `a0_i + sum_k A_ik f_k` at the candidates' (`cand`) friction
/// torques `f`, `A` the candidates' block of `minv`.
fn accel_of(minv: &DMatrix<f64>, a0: &DVector<f64>, cand: &[bool], f: &[f64], i: usize) -> f64 {
    let mut a = a0[i];
    for k in (0..cand.len()).filter(|&k| cand[k]) {
        a += minv[(i, k)] * f[k];
    }
    a
}

/// Projected Gauss-Seidel on the candidates' friction torques `f` (each in `[-fc, fc]`), from
/// zero, until no torque moves by more than 1e-13 of the largest friction, or [`PGS_SWEEPS`]
/// sweeps: the box-constrained complementarity problem of [`ChainPlant`]'s stick test.
fn friction_pgs(minv: &DMatrix<f64>, a0: &DVector<f64>, cand: &[bool], fc: &[f64], f: &mut [f64]) {
    f.fill(0.0);
    let scale = fc.iter().fold(0.0f64, |m, &x| m.max(x));
    for _ in 0..PGS_SWEEPS {
        let mut moved = 0.0f64;
        for i in (0..cand.len()).filter(|&i| cand[i]) {
            let next = (f[i] - accel_of(minv, a0, cand, f, i) / minv[(i, i)]).clamp(-fc[i], fc[i]);
            moved = moved.max((next - f[i]).abs());
            f[i] = next;
        }
        if moved <= 1e-13 * scale {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    //! Exact Coulomb friction by hand: a slider of mass m on a horizontal rail (gravity across
    //! it) and a pendulum, each with dry friction fc.
    use super::*;
    use crate::chain::Chain;

    const SLIDER: &str = r#"<robot name="slider"><link name="rail"/>
      <joint name="x" type="prismatic"><parent link="rail"/><child link="cart"/><axis xyz="1 0 0"/>
        <limit lower="-10" upper="10" effort="100" velocity="10"/><dynamics damping="0" friction="1"/></joint>
      <link name="cart"><inertial><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
    </robot>"#;

    fn plant(urdf: &str, dt: f64) -> ChainPlant {
        ChainPlant::new(Model::from_chain(&Chain::from_urdf_str(urdf, "t.urdf", None, &[]).unwrap()), dt)
    }

    #[test]
    fn a_push_below_the_friction_moves_nothing_and_above_it_accelerates_by_the_difference() {
        // 0.999 N against 1 N of friction: held, exactly, for 1 s.
        let mut p = plant(SLIDER, 1e-3);
        for _ in 0..1000 {
            p.step(&[0.999]).unwrap();
        }
        assert_eq!((p.q()[0], p.qd()[0]), (0.0, 0.0));
        assert!(p.stuck(0));
        // 3 N: a = (3 - 1) / 2 = 1 m/s^2 from rest; after 1 s, v = 1 m/s and x = 0.5 m (RK4 is
        // exact for a constant acceleration).
        for _ in 0..1000 {
            p.step(&[3.0]).unwrap();
        }
        assert!((p.qd()[0] - 1.0).abs() < 1e-12 && (p.q()[0] - 0.5).abs() < 1e-12, "x {}, v {}", p.q()[0], p.qd()[0]);
        assert!(!p.stuck(0));
        // Let go: friction decelerates it at 1 / 2 = 0.5 m/s^2, so it stops 2 s later after
        // 1 m more, at x = 1.5 m, and stays there: no creep, no reversal.
        for _ in 0..3000 {
            p.step(&[0.0]).unwrap();
        }
        assert_eq!(p.qd()[0], 0.0);
        assert!((p.q()[0] - 1.5).abs() < 1e-6, "x {}", p.q()[0]);
        // Pushed back by 1.5 N: it slides the other way at (1.5 - 1) / 2 = 0.25 m/s^2.
        let x = p.q()[0];
        for _ in 0..1000 {
            p.step(&[-1.5]).unwrap();
        }
        assert!((p.qd()[0] + 0.25).abs() < 1e-12 && (p.q()[0] - (x - 0.125)).abs() < 1e-12, "x {}, v {}", p.q()[0], p.qd()[0]);
    }

    #[test]
    fn a_slider_that_stops_within_a_step_and_slides_back_is_exact() {
        // From 0.30025 m/s against -2 N: friction adds -1 N, so it decelerates at 3 / 2 m/s^2
        // and stops at t1 = 0.30025 / 1.5 = 0.200167 s, inside the step [0.200, 0.201]; then
        // -2 N beats the 1 N of friction: it slides back at (2 - 1) / 2 = 0.5 m/s^2. Both
        // parts are constant accelerations, which RK4 and the split at the reversal's time
        // (its velocity is linear) integrate exactly.
        let mut p = plant(SLIDER, 1e-3);
        let v0 = 0.30025;
        p.set_state(&[0.0], &[v0]);
        for _ in 0..500 {
            p.step(&[-2.0]).unwrap();
        }
        let t1 = v0 / 1.5;
        let x1 = v0 * t1 - 0.5 * 1.5 * t1 * t1;
        let (x, v) = (x1 - 0.5 * 0.5 * (0.5 - t1) * (0.5 - t1), -0.5 * (0.5 - t1));
        assert!((p.q()[0] - x).abs() < 1e-12 && (p.qd()[0] - v).abs() < 1e-12, "x {} vs {x}, v {} vs {v}", p.q()[0], p.qd()[0]);
    }

    #[test]
    fn joints_at_rest_take_the_friction_that_solves_their_complementarity_together() {
        // Three joints at rest, coupled (a review's case, where releasing one joint at a time,
        // never holding it again, left joint 0 accelerating against its friction): M q'' =
        // F + f with |f_i| <= fc_i, f_i inside its box with q''_i = 0, or at its edge opposing
        // q''_i. Checked on the solution: each condition, and that no friction does positive work.
        let m = DMatrix::from_row_slice(3, 3, &[8.98, 2.59, -0.71, 2.59, 1.51, -1.60, -0.71, -1.60, 2.85]);
        let minv = m.clone().try_inverse().unwrap();
        let force = DVector::from_column_slice(&[3.16, 4.27, -3.28]);
        let fc = [0.85, 1.46, 0.86];
        let a0 = &minv * &force;
        let cand = [true; 3];
        let mut f = [0.0; 3];
        friction_pgs(&minv, &a0, &cand, &fc, &mut f);
        let a = &minv * (&force + DVector::from_column_slice(&f));
        for i in 0..3 {
            assert!(f[i].abs() <= fc[i], "joint {i}: f {} outside +-{}", f[i], fc[i]);
            if f[i].abs() < fc[i] {
                assert!(a[i].abs() < 1e-10, "joint {i} held (f {}) but q'' = {}", f[i], a[i]);
            } else {
                assert!(f[i] * a[i] < 0.0, "joint {i}: friction {} and q'' {} the same way", f[i], a[i]);
            }
            assert!(f[i] * a[i] <= 1e-12, "joint {i}: friction does work");
        }
        assert!(f.iter().zip(&fc).any(|(x, c)| x.abs() == *c) && f.iter().zip(&fc).any(|(x, c)| x.abs() < *c), "a mixed case: {f:?}");
    }

    #[test]
    fn a_pendulum_stays_where_friction_holds_it_and_falls_where_it_does_not() {
        // A point-like bob of 1 kg at 0.5 m on a joint about y: gravity's torque at angle th
        // from the horizontal is m g l cos(th) = 4.903 cos(th) N m. 3 N m of friction holds it
        // from th = acos(3 / 4.903) = 52.3 deg up, not below.
        let urdf = |friction: f64| {
            format!(
                r#"<robot name="p"><link name="base"/>
              <joint name="j" type="revolute"><parent link="base"/><child link="bob"/><axis xyz="0 -1 0"/>
                <limit lower="-3" upper="3" effort="100" velocity="10"/><dynamics damping="0" friction="{friction}"/></joint>
              <link name="bob"><inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial></link>
            </robot>"#
            )
        };
        let mut p = plant(&urdf(3.0), 1e-3);
        // 60 deg: 2.45 N m < 3 N m, held; 45 deg: 3.47 N m > 3 N m, it falls.
        for (deg, held) in [(60.0_f64, true), (45.0, false)] {
            let th = deg.to_radians();
            p.set_state(&[th], &[0.0]);
            for _ in 0..100 {
                p.step(&[0.0]).unwrap();
            }
            assert_eq!(p.q()[0] == th, held, "{deg} deg: q {} after 0.1 s", p.q()[0]);
        }
        // Falling from 45 deg it accelerates at (4.903 cos(45 deg) - 3) / I, I = 0.25 + 1e-6,
        // in its first step (down: q decreases, the axis being -y).
        let i = 0.25 + 1e-6;
        let th = 45f64.to_radians();
        p.set_state(&[th], &[0.0]);
        p.step(&[0.0]).unwrap();
        let a = -(9.81 * 0.5 * th.cos() - 3.0) / i;
        assert!((p.qd()[0] / 1e-3 - a).abs() < 1e-3 * a.abs(), "q'' {} vs {a}", p.qd()[0] / 1e-3);
        // Without friction (0): never held.
        let mut free = plant(&urdf(0.0), 1e-3);
        free.set_state(&[1.0], &[0.0]);
        free.step(&[0.0]).unwrap();
        assert!(!free.stuck(0) && free.qd()[0] < 0.0);
    }

    #[test]
    fn a_stuck_joint_stays_while_the_one_beside_it_moves_and_breaks_free_when_pushed_through_its_friction() {
        // Two joints about z (gravity loads neither): the second has 1 N m of dry friction.
        let urdf = r#"<robot name="two"><link name="base"/>
          <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
            <limit lower="-3" upper="3" effort="100" velocity="10"/></joint>
          <link name="l1"><inertial><origin xyz="0.25 0 0"/><mass value="1"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
          <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.5 0 0"/><axis xyz="0 0 1"/>
            <limit lower="-3" upper="3" effort="100" velocity="10"/><dynamics damping="0" friction="1"/></joint>
          <link name="l2"><inertial><origin xyz="0.25 0 0"/><mass value="1"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
        </robot>"#;
        let mut p = plant(urdf, 1e-3);
        // j1 driven by 0.5 N m: j2, held, is one rigid body with l1. Its holding torque is the
        // coupling M21 q1'' = (I2 + m2 (0.25^2 + 0.5 * 0.25)) q1'' at q2 = 0, q1'' = 0.5 / M_rigid:
        // I1 + m1 0.25^2 + I2 + m2 (0.5^2 + 0.25^2 + 2 * 0.5 * 0.25) = 0.0825 + 0.5825 = 0.665,
        // so 0.5 * 0.2075 / 0.665 = 0.156 N m < 1 N m (no centripetal torque on j2: at q2 = 0 link 2's
        // centre lies on the line through both joints).
        for _ in 0..500 {
            p.step(&[0.5, 0.0]).unwrap();
        }
        assert_eq!((p.q()[1], p.qd()[1]), (0.0, 0.0), "j2 held");
        let (q1, v1) = (p.q()[0], p.qd()[0]);
        // The pair turns as one body of inertia 0.665: q1 = a t^2 / 2 at t = 0.5 s.
        let a = 0.5 / 0.665;
        assert!((v1 - a * 0.5).abs() < 1e-12 && (q1 - a * 0.125).abs() < 1e-12, "q1 {q1}, v1 {v1}");
        // 1.5 N m on j2 (the coupling adds little): it breaks free.
        p.step(&[0.0, 1.5]).unwrap();
        assert!(!p.stuck(1) && p.qd()[1] > 0.0);
    }
}
