//! The desired trajectory, with analytic velocities and accelerations (the controller's `q_d'`
//! and `q_d''`, eq. 13). Two forms:
//!
//! - the paper's task (section 4), for its two-link arm: `x1d = pi/2 - (pi/3) cos(0.5 t)`,
//!   `x3d = (pi/3) sin(0.5 t)` ([`PaperReference`], the default on the paper's family);
//! - any arm: per joint `q_d,i(t) = c_i + a_i sin(w_i t + phi_i)` ([`Sines`], the default on any
//!   other arm, with centres and amplitudes chosen from the joint limits, see
//!   [`Sines::defaults_for`]).
//!
//! A scenario holds the written form ([`Reference`], per-joint values as [`PerJoint`]); a run
//! resolves it for the arm's joints ([`Trajectory`]).

use crate::error::{Error, Result};
use crate::joints::PerJoint;
use nalgebra::DVector;
use std::f64::consts::PI;

/// Desired position (rad), velocity (rad/s) and acceleration (rad/s^2) at one instant.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RefPoint {
    pub q: DVector<f64>,
    pub qd: DVector<f64>,
    pub qdd: DVector<f64>,
}

impl RefPoint {
    /// All zero, for `n` joints.
    pub fn zeros(n: usize) -> Self {
        RefPoint { q: DVector::zeros(n), qd: DVector::zeros(n), qdd: DVector::zeros(n) }
    }
}

/// The paper's sinusoidal reference, with its amplitude, frequency and offset overridable.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PaperReference {
    /// Joint-1 centre (rad), pi/2 in the paper.
    pub offset1: f64,
    /// Amplitude of both joints (rad), pi/3 in the paper.
    pub amplitude: f64,
    /// Angular frequency (rad/s), 0.5 in the paper.
    pub omega: f64,
}

impl Default for PaperReference {
    fn default() -> Self {
        PaperReference { offset1: PI / 2.0, amplitude: PI / 3.0, omega: 0.5 }
    }
}

impl PaperReference {
    /// The reference at time `t` (s), written into `r` (two joints).
    pub fn at_into(&self, t: f64, r: &mut RefPoint) {
        let (a, w) = (self.amplitude, self.omega);
        let (s, c) = (w * t).sin_cos();
        (r.q[0], r.q[1]) = (self.offset1 - a * c, a * s);
        (r.qd[0], r.qd[1]) = (a * w * s, a * w * c);
        (r.qdd[0], r.qdd[1]) = (a * w * w * c, -a * w * w * s);
    }

    /// The reference at time `t` (s).
    pub fn at(&self, t: f64) -> RefPoint {
        let mut r = RefPoint::zeros(2);
        self.at_into(t, &mut r);
        r
    }
}

/// Per-joint sines `c_i + a_i sin(w_i t + phi_i)`. Absent values take the arm's defaults
/// ([`Sines::defaults_for`]; on the paper's family its reference's, [`Sines::paper`]).
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Sines {
    /// Centres `c_i` (rad or m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub center: Option<PerJoint>,
    /// Amplitudes `a_i` (rad or m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub amplitude: Option<PerJoint>,
    /// Angular frequencies `w_i` (rad/s); default 0.5, the paper's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub omega: Option<PerJoint>,
    /// Phases `phi_i` (rad); default 0 (the paper's family: -pi/2 and 0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phase: Option<PerJoint>,
}

/// The default angular frequency of a joint's sine (rad/s), the paper's.
pub const DEFAULT_OMEGA: f64 = 0.5;

/// The default amplitude cap of a revolute or continuous joint (rad).
pub const DEFAULT_AMPLITUDE_RAD: f64 = 0.5;
/// The default amplitude cap of a prismatic joint (m).
pub const DEFAULT_AMPLITUDE_M: f64 = 0.02;
/// The default amplitude as a fraction of the joint's range: the sine then stays a quarter of
/// the range away from either limit.
pub const DEFAULT_AMPLITUDE_FRACTION: f64 = 0.25;

/// What the defaults of a joint's sine need to know.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointRange {
    /// Position limits, `None` for a continuous joint.
    pub limits: Option<(f64, f64)>,
    pub prismatic: bool,
}

impl Sines {
    /// The paper's reference written as sines: centres (pi/2, 0), amplitudes pi/3, phases
    /// (-pi/2, 0) (equal to [`PaperReference`] in exact arithmetic; not bit for bit).
    pub fn paper() -> Self {
        Sines {
            center: Some(PerJoint::each([PI / 2.0, 0.0])),
            amplitude: Some(PerJoint::all(PI / 3.0)),
            omega: Some(PerJoint::all(DEFAULT_OMEGA)),
            phase: Some(PerJoint::each([-PI / 2.0, 0.0])),
        }
    }

    /// These values, with each absent one taken from `base`.
    pub fn or(&self, base: &Sines) -> Sines {
        Sines {
            center: self.center.clone().or_else(|| base.center.clone()),
            amplitude: self.amplitude.clone().or_else(|| base.amplitude.clone()),
            omega: self.omega.clone().or_else(|| base.omega.clone()),
            phase: self.phase.clone().or_else(|| base.phase.clone()),
        }
    }

    /// Whether only scalar amplitude and frequency are given: on the paper's family that is the
    /// paper's own form with them overridden ([`PaperReference`]).
    pub fn is_paper_form(&self) -> bool {
        let scalar = |v: &Option<PerJoint>| v.as_ref().is_none_or(|p| p.values().len() == 1);
        self.center.is_none() && self.phase.is_none() && scalar(&self.amplitude) && scalar(&self.omega)
    }

    /// Fills absent centres and amplitudes for an arm: the centre of each joint's range (0 for a
    /// continuous joint), and an amplitude of a quarter of the range capped at 0.5 rad (0.02 m
    /// for a prismatic joint), so that every joint stays a quarter of its range from its limits.
    pub fn defaults_for(&self, joints: &[JointRange]) -> Sines {
        let center = self.center.clone().unwrap_or_else(|| {
            PerJoint::each(joints.iter().map(|j| j.limits.map_or(0.0, |(lo, hi)| 0.5 * (lo + hi))).collect::<Vec<_>>())
        });
        let amplitude = self.amplitude.clone().unwrap_or_else(|| {
            PerJoint::each(
                joints
                    .iter()
                    .map(|j| {
                        let cap = if j.prismatic { DEFAULT_AMPLITUDE_M } else { DEFAULT_AMPLITUDE_RAD };
                        j.limits.map_or(cap, |(lo, hi)| (DEFAULT_AMPLITUDE_FRACTION * (hi - lo)).min(cap))
                    })
                    .collect::<Vec<_>>(),
            )
        });
        Sines {
            center: Some(center),
            amplitude: Some(amplitude),
            omega: Some(self.omega.clone().unwrap_or(PerJoint::all(DEFAULT_OMEGA))),
            phase: Some(self.phase.clone().unwrap_or(PerJoint::all(0.0))),
        }
    }

    /// Checks that every given value is finite.
    pub fn validate(&self) -> Result<()> {
        let finite = |v: f64| v.is_finite();
        if let Some(c) = &self.center {
            c.check("reference.center", finite, "must be finite")?;
        }
        if let Some(a) = &self.amplitude {
            a.check("reference.amplitude", finite, "must be finite")?;
        }
        if let Some(w) = &self.omega {
            w.check("reference.omega", finite, "must be finite")?;
        }
        if let Some(p) = &self.phase {
            p.check("reference.phase", finite, "must be finite")?;
        }
        Ok(())
    }
}

/// A scenario's reference as written: the paper's form (`offset1`, `amplitude`, `omega`: it has
/// an `offset1`), or per-joint sines (`center`, `amplitude`, `omega`, `phase`: anything else).
/// A table with only `amplitude` or `omega` is sines; on the paper's family, scalar sines with
/// no centre or phase are read as the paper's form (see [`Sines::is_paper_form`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(untagged)]
pub enum Reference {
    Paper(PaperReference),
    Sines(Sines),
}

impl<'de> serde::Deserialize<'de> for Reference {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        #[derive(serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Written {
            offset1: Option<f64>,
            center: Option<PerJoint>,
            amplitude: Option<PerJoint>,
            omega: Option<PerJoint>,
            phase: Option<PerJoint>,
        }
        let w = Written::deserialize(d)?;
        match w.offset1 {
            Some(offset1) => {
                let one = |v: Option<PerJoint>, name: &str, default: f64| -> std::result::Result<f64, D::Error> {
                    match v {
                        None => Ok(default),
                        Some(p) if p.values().len() == 1 => Ok(p.values()[0]),
                        Some(_) => Err(serde::de::Error::custom(format!("reference: the paper's form (offset1) takes one {name} for both joints"))),
                    }
                };
                if w.center.is_some() || w.phase.is_some() {
                    return Err(serde::de::Error::custom("reference: offset1 (the paper's form) and center/phase (per-joint sines) do not mix"));
                }
                let p = PaperReference::default();
                Ok(Reference::Paper(PaperReference { offset1, amplitude: one(w.amplitude, "amplitude", p.amplitude)?, omega: one(w.omega, "omega", p.omega)? }))
            }
            None => Ok(Reference::Sines(Sines { center: w.center, amplitude: w.amplitude, omega: w.omega, phase: w.phase })),
        }
    }
}

impl Reference {
    /// Checks every value is finite.
    pub fn validate(&self) -> Result<()> {
        match self {
            Reference::Paper(r) => {
                for (f, v) in [("reference.offset1", r.offset1), ("reference.amplitude", r.amplitude), ("reference.omega", r.omega)] {
                    if !v.is_finite() {
                        return Err(Error::param(f, v, "must be finite"));
                    }
                }
                Ok(())
            }
            Reference::Sines(s) => s.validate(),
        }
    }

    /// The trajectory for an arm of `n` joints (the sines' defaults already filled).
    pub fn trajectory(&self, n: usize) -> Result<Trajectory> {
        match self {
            Reference::Paper(p) if n == 2 => Ok(Trajectory::Paper(*p)),
            Reference::Paper(_) => Err(Error::param(
                "reference",
                "the paper's form (offset1, amplitude, omega)",
                format!("is the two-link arm's; an arm of {n} joints takes per-joint sines (center, amplitude, omega, phase)"),
            )),
            Reference::Sines(s) => {
                let need = |v: &Option<PerJoint>, f: &str| -> Result<DVector<f64>> {
                    v.as_ref().ok_or_else(|| Error::param(f, "none", "was not resolved for the arm"))?.vector(n, f)
                };
                Ok(Trajectory::Sines {
                    c: need(&s.center, "reference.center")?,
                    a: need(&s.amplitude, "reference.amplitude")?,
                    w: s.omega.as_ref().unwrap_or(&PerJoint::all(DEFAULT_OMEGA)).vector(n, "reference.omega")?,
                    phi: s.phase.as_ref().unwrap_or(&PerJoint::all(0.0)).vector(n, "reference.phase")?,
                })
            }
        }
    }
}

/// A reference resolved for an arm's joints.
#[derive(Debug, Clone, PartialEq)]
pub enum Trajectory {
    /// The paper's task (two joints).
    Paper(PaperReference),
    /// Per-joint sines.
    Sines { c: DVector<f64>, a: DVector<f64>, w: DVector<f64>, phi: DVector<f64> },
}

impl Trajectory {
    /// Its joint count.
    pub fn dof(&self) -> usize {
        match self {
            Trajectory::Paper(_) => 2,
            Trajectory::Sines { c, .. } => c.len(),
        }
    }

    /// The centre each joint's reference swings about (rad or m): the paper's (pi/2, 0), or
    /// the sines' `c`.
    pub fn center(&self) -> DVector<f64> {
        match self {
            Trajectory::Paper(p) => DVector::from_column_slice(&[p.offset1, 0.0]),
            Trajectory::Sines { c, .. } => c.clone(),
        }
    }

    /// The reference at time `t` (s), written into `r` (of [`Trajectory::dof`] joints).
    pub fn at_into(&self, t: f64, r: &mut RefPoint) {
        match self {
            Trajectory::Paper(p) => p.at_into(t, r),
            Trajectory::Sines { c, a, w, phi } => {
                let n = c.len();
                let (a, w, phi) = (&a.as_slice()[..n], &w.as_slice()[..n], &phi.as_slice()[..n]);
                let (q, qd, qdd) = (&mut r.q.as_mut_slice()[..n], &mut r.qd.as_mut_slice()[..n], &mut r.qdd.as_mut_slice()[..n]);
                for (i, ci) in c.iter().enumerate() {
                    let (s, co) = (w[i] * t + phi[i]).sin_cos();
                    q[i] = ci + a[i] * s;
                    qd[i] = a[i] * w[i] * co;
                    qdd[i] = -a[i] * w[i] * w[i] * s;
                }
            }
        }
    }

    /// The reference at time `t` (s).
    pub fn at(&self, t: f64) -> RefPoint {
        let mut r = RefPoint::zeros(self.dof());
        self.at_into(t, &mut r);
        r
    }

    /// The first time in `[0, duration]` (on the grid of `dt`) at which joint `i` leaves its
    /// limits `[lo, hi]` is an error naming the joint and the time. `names` are the joints'.
    pub fn check_limits(&self, limits: &[Option<(f64, f64)>], names: &[&str], duration: f64, dt: f64) -> Result<()> {
        let steps = (duration / dt).round() as usize;
        let mut r = RefPoint::zeros(self.dof());
        for k in 0..=steps {
            let t = k as f64 * dt;
            self.at_into(t, &mut r);
            let q = &r.q;
            for i in 0..q.len() {
                if let Some(Some((lo, hi))) = limits.get(i)
                    && !(q[i] >= *lo && q[i] <= *hi)
                {
                    return Err(Error::param(
                        "reference",
                        format!("q_d = {:.4} at t = {t:.3} s", q[i]),
                        format!("leaves joint '{}' limits [{lo}, {hi}]", names.get(i).copied().unwrap_or("?")),
                    ));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_papers_sines_equal_its_closed_form() {
        let paper = Trajectory::Paper(PaperReference::default());
        let sines = Reference::Sines(Sines::paper()).trajectory(2).unwrap();
        for k in 0..200 {
            let t = k as f64 * 0.1;
            let (a, b) = (paper.at(t), sines.at(t));
            assert!((&a.q - &b.q).amax() < 1e-12 && (&a.qd - &b.qd).amax() < 1e-12 && (&a.qdd - &b.qdd).amax() < 1e-12, "t = {t}");
        }
    }

    #[test]
    fn a_table_is_read_as_the_form_its_keys_say() {
        let r: Reference = toml::from_str("amplitude = 0.3").unwrap();
        assert_eq!(r, Reference::Sines(Sines { amplitude: Some(PerJoint::all(0.3)), ..Sines::default() }));
        let r: Reference = toml::from_str("offset1 = 1.0\nomega = 0.7").unwrap();
        assert_eq!(r, Reference::Paper(PaperReference { offset1: 1.0, omega: 0.7, ..PaperReference::default() }));
        assert!(toml::from_str::<Reference>("offset1 = 1.0\nphase = 0.1").is_err());
        assert!(toml::from_str::<Reference>("offset1 = 1.0\namplitude = [0.1, 0.2]").is_err());
        assert!(toml::from_str::<Reference>("amplitud = 0.3").is_err());
        // The written form round-trips.
        for r in [Reference::Paper(PaperReference::default()), Reference::Sines(Sines::paper())] {
            assert_eq!(serde_json::from_str::<Reference>(&serde_json::to_string(&r).unwrap()).unwrap(), r);
        }
    }

    #[test]
    fn defaults_stay_a_quarter_range_inside_the_limits() {
        let joints = [
            JointRange { limits: Some((-1.0, 3.0)), prismatic: false },
            JointRange { limits: None, prismatic: false },
            JointRange { limits: Some((0.0, 0.04)), prismatic: true },
        ];
        let s = Sines::default().defaults_for(&joints);
        // Hand values: centre 1, amplitude min(1, 0.5) = 0.5; continuous 0 +- 0.5; prismatic
        // 0.02 +- min(0.01, 0.02).
        assert_eq!(s.center.as_ref().unwrap().values(), &[1.0, 0.0, 0.02]);
        assert_eq!(s.amplitude.as_ref().unwrap().values(), &[0.5, 0.5, 0.01]);
    }

    #[test]
    fn a_reference_that_leaves_a_limit_names_the_joint_and_the_time() {
        let v = |a: f64, b: f64| DVector::from_column_slice(&[a, b]);
        let tr = Trajectory::Sines { c: v(0.0, 0.0), a: v(0.1, 1.0), w: v(1.0, 1.0), phi: v(0.0, 0.0) };
        // Joint b: sin t > 0.5 first at t = pi/6 = 0.5236 s.
        let e = tr.check_limits(&[Some((-1.0, 1.0)), Some((-0.5, 0.5))], &["a", "b"], 2.0, 0.001).unwrap_err().to_string();
        assert!(e.contains("'b'") && e.contains("t = 0.524"), "{e}");
        assert!(tr.check_limits(&[Some((-1.0, 1.0)), Some((-1.5, 1.5))], &["a", "b"], 2.0, 0.001).is_ok());
    }
}
