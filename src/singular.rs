//! The default reference kept away from singular configurations (issue 22, item 6).
//!
//! The default centres are the joints' range centres (`reference::Sines::defaults_for`). There
//! two revolute joints' axes can be collinear: the 7-joint Panda's joints 1 and 3 are whenever
//! joint 2 is at 0, its range centre. The two joints then turn the arm about one line, the
//! Jacobian loses a rank, and a per-joint disturbance drives them against each other while the
//! tip barely moves. The rule, applied to the default centres only (centres the user gives are
//! kept, with a warning):
//! - joints i < k (revolute or continuous) are *aligned* at q when their axes are parallel
//!   (`|a_i x a_k| < 1e-6`) and on one line (the distance of joint k's origin from joint i's axis
//!   line below 1e-6 m);
//! - for the first aligned pair (in joint order), the first joint m between them (i < m < k)
//!   whose axis is not parallel to theirs is moved: its centre moves by `min(2 a_m, h_m - a_m)`,
//!   where `a_m` is its amplitude and `h_m` half its range (2 a_m for a continuous joint), towards
//!   its upper limit (towards the lower when that leaves more room). Its swing `c_m +- a_m` then
//!   stays inside its limits and, when `h_m >= 3 a_m`, `a_m` away from the aligned value;
//! - this repeats until no pair is aligned (at most once per joint). A pair with no joint that
//!   can part them (adjacent collinear joints), or a centre the user gave, is a warning.
//!
//! Each move is reported with the centres before and after and the pair's conditioning there:
//! the smallest singular value of the pair's two columns of the tip's geometric Jacobian
//! (6 x 2; 0 when the two joints give the same twist) and the condition number of the pair's
//! 2 x 2 block of M (the inertia of the two joints turning against each other, against their
//! turning together). The whole Jacobian of a 7-joint arm keeps its rank 6 at such an
//! alignment (the pair's difference becomes its self-motion), and the whole M's condition is
//! set by the light wrist, so neither shows it. The paper's arm (its own reference) and any
//! arm without aligned axes keep their centres.

use crate::chain::Chain;
use crate::dynamics::{crba, forward_kinematics, Data, JointType, Model};
use nalgebra::{DMatrix, DVector, Vector3};

/// Axes closer than this (|a x b|, and metres off the line) are aligned.
const ALIGNED_TOL: f64 = 1e-6;

/// One centre moved off an alignment.
#[derive(Debug, Clone, PartialEq)]
pub struct Move {
    /// The aligned pair (joint indices, 0-based).
    pub pair: (usize, usize),
    /// The joint whose centre moved, and its centre before and after (rad or m).
    pub joint: usize,
    pub from: f64,
    pub to: f64,
}

/// The conditioning of an aligned pair of joints at a configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conditioning {
    /// The smaller singular value of the pair's two Jacobian columns (m or rad per rad).
    pub jacobian_sigma_min: f64,
    /// `lambda_max / lambda_min` of the pair's 2 x 2 block of M.
    pub mass_condition: f64,
}

/// What the rule did to the centres.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub centres: Vec<f64>,
    pub moves: Vec<Move>,
    /// Aligned pairs left (none could part them), by joint index.
    pub left: Vec<(usize, usize)>,
}

/// The first aligned pair of revolute joints at `q`, if any.
pub fn aligned_pair(model: &Model, q: &[f64]) -> Option<(usize, usize)> {
    let mut data = Data::new(model);
    let world = forward_kinematics(model, &mut data, q).to_vec();
    let n = model.nv();
    let revolute = |i: usize| model.joint_type[i] == JointType::Revolute;
    let axis = |i: usize| world[i].rot * model.axis[i];
    for i in 0..n {
        for k in i + 1..n {
            if !(revolute(i) && revolute(k)) {
                continue;
            }
            let (a, b) = (axis(i), axis(k));
            let d = world[k].pos - world[i].pos;
            if a.cross(&b).norm() < ALIGNED_TOL && a.cross(&d).norm() < ALIGNED_TOL {
                return Some((i, k));
            }
        }
    }
    None
}

/// Moves the default `centres` off aligned axes by the module's rule; `amplitudes` are the
/// reference's (rad or m).
pub fn move_off_alignment(model: &Model, centres: &[f64], amplitudes: &[f64]) -> Outcome {
    let mut c = centres.to_vec();
    let mut moves = Vec::new();
    let mut left = Vec::new();
    let mut moved = vec![false; c.len()];
    while let Some((i, k)) = aligned_pair(model, &c) {
        let mut data = Data::new(model);
        let world = forward_kinematics(model, &mut data, &c).to_vec();
        let a = world[i].rot * model.axis[i];
        let parts = |m: usize| !moved[m] && model.joint_type[m] == JointType::Revolute && (world[m].rot * model.axis[m]).cross(&a).norm() >= ALIGNED_TOL;
        let Some(m) = (i + 1..k).find(|&m| parts(m)) else {
            left.push((i, k));
            break;
        };
        let amp = amplitudes[m].abs();
        let to = match model.limits[m] {
            None => c[m] + 2.0 * amp,
            Some((lo, hi)) => {
                let h = 0.5 * (hi - lo);
                let step = (2.0 * amp).min(h - amp).max(0.0);
                if hi - c[m] >= c[m] - lo { c[m] + step } else { c[m] - step }
            }
        };
        moves.push(Move { pair: (i, k), joint: m, from: c[m], to });
        c[m] = to;
        moved[m] = true;
    }
    Outcome { centres: c, moves, left }
}

/// The conditioning of joints `(i, k)` at `q` (see [`Conditioning`]).
pub fn conditioning(chain: &Chain, model: &Model, q: &[f64], (i, k): (usize, usize)) -> Conditioning {
    let j = jacobian(chain, model, q).select_columns(&[i, k]);
    let jacobian_sigma_min = j.singular_values().iter().copied().fold(f64::INFINITY, f64::min);
    let mut data = Data::new(model);
    let m = crba(model, &mut data, q).select_rows(&[i, k]).select_columns(&[i, k]);
    let eig = m.symmetric_eigenvalues();
    let (lo, hi) = eig.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &e| (lo.min(e), hi.max(e)));
    Conditioning { jacobian_sigma_min, mass_condition: hi / lo }
}

/// The geometric Jacobian of the tip link's origin (rows: linear then angular velocity in the
/// base frame; columns: joints).
pub fn jacobian(chain: &Chain, model: &Model, q: &[f64]) -> DMatrix<f64> {
    let mut data = Data::new(model);
    let world = forward_kinematics(model, &mut data, q).to_vec();
    let tip = match chain.link_frame(&chain.tip) {
        Some((Some(b), pose)) => world[b].compose(&pose).pos,
        _ => world.last().map_or(Vector3::zeros(), |p| p.pos),
    };
    let mut jac = DMatrix::zeros(6, model.nv());
    for (i, w) in world.iter().enumerate() {
        let a = w.rot * model.axis[i];
        let (lin, ang) = match model.joint_type[i] {
            JointType::Revolute => (a.cross(&(tip - w.pos)), a),
            JointType::Prismatic => (a, Vector3::zeros()),
        };
        jac.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
        jac.fixed_view_mut::<3, 1>(3, i).copy_from(&ang);
    }
    jac
}

/// Centres as the report prints them: `[0.0000, 1.0000, ...]` (the gravity rule's too,
/// `crate::static_torque`).
pub(crate) fn centres_text(v: &[f64]) -> String {
    format!("[{}]", v.iter().map(|x| format!("{x:.4}")).collect::<Vec<_>>().join(", "))
}

/// What the rule did, a notice (the default it took), and what it found and could not part,
/// a warning (a singular reference: the run's numbers are of a degenerate configuration).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Findings {
    pub notice: Option<String>,
    pub warning: Option<String>,
}

/// The report lines of the rule's outcome on `chain`, from `before` (the centres first chosen)
/// to `after`: the notice names the pairs parted and the conditioning before and after, the
/// warning the pairs left on one line.
pub fn describe(chain: &Chain, model: &Model, before: &[f64], out: &Outcome) -> Findings {
    let name = |i: usize| chain.joints[i].name.as_str();
    let fmt = centres_text;
    let mut findings = Findings::default();
    if !out.moves.is_empty() {
        let what: Vec<String> = out
            .moves
            .iter()
            .map(|m| {
                let (b, a) = (conditioning(chain, model, before, m.pair), conditioning(chain, model, &out.centres, m.pair));
                format!(
                    "'{}' and '{}' are collinear, so the centre of '{}' moved {:.4} -> {:.4} (the pair's Jacobian columns: smallest singular value {:.4} -> {:.4}; the pair's block of M: condition number {:.1} -> {:.1})",
                    name(m.pair.0),
                    name(m.pair.1),
                    name(m.joint),
                    m.from,
                    m.to,
                    b.jacobian_sigma_min,
                    a.jacobian_sigma_min,
                    b.mass_condition,
                    a.mass_condition
                )
            })
            .collect();
        findings.notice = Some(format!(
            "reference centres moved off aligned joint axes (the rule of src/singular.rs): {}; centres {} -> {}",
            what.join("; "),
            fmt(before),
            fmt(&out.centres),
        ));
    }
    let mut left = Vec::new();
    for (i, k) in &out.left {
        left.push(format!(
            "joints '{}' and '{}' are collinear at the reference's centres {} (a singular configuration: the Jacobian loses a rank) and no joint between them can part them; choose other centres with --ref-center",
            name(*i),
            name(*k),
            fmt(&out.centres)
        ));
    }
    findings.warning = (!left.is_empty()).then(|| left.join("; "));
    findings
}

/// A warning when the user's `centres` put two joints' axes on one line (the rule moves only
/// default centres).
pub fn warn_given(chain: &Chain, model: &Model, centres: &DVector<f64>) -> Option<String> {
    aligned_pair(model, centres.as_slice()).map(|(i, k)| {
        format!(
            "joints '{}' and '{}' are collinear at the reference's given centres (a singular configuration: the Jacobian loses a rank); the default centres are moved off such alignments, given ones are kept",
            chain.joints[i].name, chain.joints[k].name
        )
    })
}

/// The rule applied to a reference resolved for `chain`: default centres (`defaulted`) are
/// moved, given ones only warned about. The lines for the run's report, and the moves made.
pub fn apply(sines: &mut crate::reference::Sines, defaulted: bool, chain: &Chain) -> (Findings, Vec<Move>) {
    let n = chain.dof();
    let model = Model::from_chain(chain);
    let Some(centres) = sines.center.as_ref().and_then(|c| c.vector(n, "reference.center").ok()) else { return Default::default() };
    if !defaulted {
        return (Findings { notice: None, warning: warn_given(chain, &model, &centres) }, Vec::new());
    }
    let Some(amplitudes) = sines.amplitude.as_ref().and_then(|a| a.vector(n, "reference.amplitude").ok()) else { return Default::default() };
    let out = move_off_alignment(&model, centres.as_slice(), amplitudes.as_slice());
    if !out.moves.is_empty() {
        sines.center = Some(crate::joints::PerJoint::each(out.centres.clone()));
    }
    (describe(chain, &model, centres.as_slice(), &out), out.moves)
}
