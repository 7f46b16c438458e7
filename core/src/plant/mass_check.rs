//! The start-of-run check of the engine (issue 22, item 1): the engine's joint-space mass
//! matrix against the chain's model (CRBA of the same URDF, f64) at the run's initial state.
//! A plant that is not the URDF (a loader that misreads an inertia, a link lost or doubled)
//! shows here before any step. rapier computes in f32 (about 1e-6 relative on M); a
//! difference above [`TOLERANCE`] is an [`Error::Engine`] naming the worst joint.
//!
//! The measure, per joint i: `max_j |M_eng_ij - M_ij| / sqrt(M_ii M_jj)`, each entry against
//! its own joints' scale, so that a light wrist's row counts as much as the shoulder's (a
//! norm of the whole matrix would hide a wrong wrist under the shoulder's inertia).

use super::chain_rapier::ChainRapierPlant;
use crate::chain::Chain;
use crate::dynamics::{crba, Data, Model};
use crate::error::{Error, Result};
use nalgebra::DMatrix;

/// The largest scaled difference a run accepts (the engine's f32 gives about 1e-6).
pub const TOLERANCE: f64 = 1e-3;

/// The check's finding: the worst joint (chain index) and its scaled difference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassCheck {
    pub worst_joint: usize,
    pub difference: f64,
}

/// Per joint, `max_j |a_ij - m_ij| / sqrt(m_ii m_jj)` (`m` the reference); NaN where the
/// reference's diagonal is not positive or an entry is not finite.
pub fn scaled_differences(a: &DMatrix<f64>, m: &DMatrix<f64>) -> Vec<f64> {
    let n = m.nrows();
    (0..n)
        .map(|r| {
            (0..n).fold(0.0_f64, |w, c| {
                let scale = (m[(r, r)] * m[(c, c)]).sqrt();
                let d = (a[(r, c)] - m[(r, c)]).abs() / scale;
                if d.is_nan() || scale.is_nan() || scale <= 0.0 || w.is_nan() { f64::NAN } else { w.max(d) }
            })
        })
        .collect()
}

/// The worst joint of [`scaled_differences`] (the first NaN counts as the worst).
pub fn compare(a: &DMatrix<f64>, m: &DMatrix<f64>) -> MassCheck {
    let mut found = MassCheck { worst_joint: 0, difference: 0.0 };
    for (i, d) in scaled_differences(a, m).into_iter().enumerate() {
        if d.is_nan() {
            return MassCheck { worst_joint: i, difference: d };
        }
        if d > found.difference {
            found = MassCheck { worst_joint: i, difference: d };
        }
    }
    found
}

/// Places `engine` at `q0` (at rest) and compares its mass matrix with CRBA's of `chain` there.
/// An error when the engine gives no matrix, or when the worst joint's difference is above
/// [`TOLERANCE`] (or not a number); it names the joint, the two diagonal entries and the file.
pub fn check(engine: &mut ChainRapierPlant, chain: &Chain, q0: &[f64]) -> Result<MassCheck> {
    let n = chain.dof();
    let err = |reason: String| Error::Engine { file: chain.source.clone(), reason };
    if q0.len() != n {
        return Err(err(format!("the mass-matrix check got {} initial positions for {n} joints", q0.len())));
    }
    engine.set_state(q0, &vec![0.0; n]);
    let model = Model::from_chain(chain);
    let mut data = Data::new(&model);
    let m = crba(&model, &mut data, q0).clone();
    let a = engine.mass_matrix().ok_or_else(|| err("the engine's mass matrix at the initial state is singular".into()))?;
    let found = compare(&a, &m);
    if found.difference.is_nan() || found.difference > TOLERANCE {
        let i = found.worst_joint;
        return Err(err(format!(
            "the engine is not the URDF's arm: its mass matrix at the initial state differs from the model's (CRBA) by {:.3e} on joint '{}' (joint {} of {n}; max_j |dM_ij| / sqrt(M_ii M_jj), tolerance {TOLERANCE:e}): engine M_ii = {:.6e}, model M_ii = {:.6e}",
            found.difference,
            chain.joints[i].name,
            i + 1,
            a[(i, i)],
            m[(i, i)],
        )));
    }
    Ok(found)
}
