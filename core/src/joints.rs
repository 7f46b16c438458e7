//! Per-joint values in a configuration ([`PerJoint`]): one number for every joint, or one per
//! joint. Gains, limits of the reference and initial states are written this way in scenarios
//! and on the command line, for an arm whose joint count is known only once its URDF is read.
//! A run resolves each to exactly the arm's count (`for_joints`) and records that in its report.

use crate::error::{Error, Result};
use nalgebra::DVector;

/// One value for all joints (`5.0`) or one per joint (`[5.0, 4.0, ...]`). A list of one value
/// means the same as the number (every joint), and is written back as it was written.
#[derive(Debug, Clone, PartialEq)]
pub struct PerJoint(Vec<f64>, Form);

/// How the values were written.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Form {
    Number,
    List,
}

impl PerJoint {
    /// The same value on every joint.
    pub fn all(v: f64) -> Self {
        PerJoint(vec![v], Form::Number)
    }

    /// One value per joint, in the chain's order.
    pub fn each(v: impl Into<Vec<f64>>) -> Self {
        PerJoint(v.into(), Form::List)
    }

    /// The values as written (one, or one per joint).
    pub fn values(&self) -> &[f64] {
        &self.0
    }

    /// Value of joint `i` (0-based); a single value applies to every joint.
    pub fn get(&self, i: usize) -> f64 {
        if self.0.len() == 1 { self.0[0] } else { self.0.get(i).copied().unwrap_or(f64::NAN) }
    }

    /// The values for an arm of `n` joints; `field` names it in the error when the count is
    /// neither 1 nor `n`.
    pub fn for_joints(&self, n: usize, field: &str) -> Result<PerJoint> {
        match self.0.len() {
            1 => Ok(PerJoint(vec![self.0[0]; n], Form::List)),
            k if k == n => Ok(self.clone()),
            k => Err(Error::param(
                field,
                format!("{:?}", self.0),
                format!("has {k} values for an arm of {n} joints: give one value (every joint) or {n}"),
            )),
        }
    }

    /// The values as a vector of `n` joints (see [`PerJoint::for_joints`]).
    pub fn vector(&self, n: usize, field: &str) -> Result<DVector<f64>> {
        let v = self.for_joints(n, field)?;
        Ok(DVector::from_column_slice(&v.0))
    }

    /// Checks every value with `ok`; the error names `field[i]` and says `reason`.
    pub fn check(&self, field: &str, ok: impl Fn(f64) -> bool, reason: &str) -> Result<()> {
        if self.0.is_empty() {
            return Err(Error::param(field, "[]", "needs at least one value"));
        }
        for (i, v) in self.0.iter().enumerate() {
            if !ok(*v) {
                let name = if self.0.len() == 1 { field.to_string() } else { format!("{field}[{i}]") };
                return Err(Error::param(name, v, reason));
            }
        }
        Ok(())
    }
}

impl serde::Serialize for PerJoint {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match (self.1, self.0.as_slice()) {
            (Form::Number, [v]) => s.serialize_f64(*v),
            _ => self.0.serialize(s),
        }
    }
}

impl<'de> serde::Deserialize<'de> for PerJoint {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        #[derive(serde::Deserialize)]
        #[serde(untagged)]
        enum Written {
            One(f64),
            Each(Vec<f64>),
        }
        Ok(match Written::deserialize(d)? {
            Written::One(v) => PerJoint::all(v),
            Written::Each(v) => PerJoint::each(v),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_value_broadcasts_and_a_wrong_count_is_named() {
        assert_eq!(PerJoint::all(5.0).for_joints(3, "gains.beta").unwrap().values(), &[5.0, 5.0, 5.0]);
        assert_eq!(PerJoint::each([1.0, 2.0]).vector(2, "x").unwrap().as_slice(), &[1.0, 2.0]);
        let e = PerJoint::each([1.0, 2.0]).for_joints(7, "gains.beta").unwrap_err().to_string();
        assert!(e.contains("gains.beta") && e.contains("2 values") && e.contains("7 joints"), "{e}");
    }

    #[test]
    fn reads_a_number_or_a_list_and_writes_them_back() {
        let one: PerJoint = serde_json::from_str("5.0").unwrap();
        let each: PerJoint = serde_json::from_str("[1.0, 2.5]").unwrap();
        assert_eq!(one.values(), &[5.0]);
        assert_eq!(each.values(), &[1.0, 2.5]);
        assert_eq!(serde_json::to_string(&one).unwrap(), "5.0");
        assert_eq!(serde_json::to_string(&each).unwrap(), "[1.0,2.5]");
        // A list of one stays a list (it means every joint, as the number does).
        let listed: PerJoint = serde_json::from_str("[3.0]").unwrap();
        assert_eq!(serde_json::to_string(&listed).unwrap(), "[3.0]");
        assert_eq!(listed.for_joints(2, "x").unwrap().values(), &[3.0, 3.0]);
        assert!(serde_json::from_str::<PerJoint>("\"x\"").is_err());
    }
}
