//! The arm a run drives, read once from its URDF into the controlled chain (`chain`, any serial
//! arm, any joint count), with the one validator of `chain`. Every arm, the paper's
//! included, runs on that chain's engine and recursive algorithms. Whether the arm is of the
//! paper's planar two-link family is a fact about the chain ([`crate::preset::paper_family`]),
//! which offers the paper's preset; it never depends on which flags were given.

use crate::chain::Chain;
use crate::error::{Error, Result};
use crate::kinematics::Kinematics;
use crate::reference::JointRange;
use crate::preset::PaperFamily;
use nalgebra::Vector3;
use rapier3d_urdf::urdf_rs;
use sha2::{Digest, Sha256};
use std::path::Path;

/// A loaded arm.
#[derive(Debug, Clone)]
pub struct Arm {
    /// The URDF's path, as given.
    pub source: String,
    /// The URDF text.
    pub text: String,
    /// The parsed URDF (for the log's kinematics).
    pub robot: urdf_rs::Robot,
    /// The controlled chain.
    pub chain: Chain,
    /// Whether the arm is of the paper's two-link family (`Err`: what differs).
    pub family: Result<PaperFamily, String>,
}

impl Arm {
    /// Reads a URDF file with the chain's tip and the locks of off-chain joints.
    pub fn load(path: &Path, tip: Option<&str>, locks: &[(String, f64)]) -> Result<Arm> {
        Arm::load_rooted(path, None, tip, locks)
    }

    /// [`Arm::load`] with the chain starting at link `root` (`--root`).
    pub fn load_rooted(path: &Path, root: Option<&str>, tip: Option<&str>, locks: &[(String, f64)]) -> Result<Arm> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "reading URDF", e))?;
        let chain = Chain::from_file_rooted(path, root, tip, locks)?;
        let source = path.display().to_string();
        let robot = crate::chain::read_urdf(&text).map_err(|reason| Error::UrdfParse { file: source.clone(), reason })?.0;
        let family = crate::preset::paper_family(&robot, &chain);
        Ok(Arm { source, text, robot, chain, family })
    }

    /// The chain's notices that a run's report carries (issue 32, item 4: information, a
    /// default the run took, not a sign that a number is wrong): the default tip chosen among
    /// tied leaves or before a gripper (the tip the log tracks), a joint whose range is read as
    /// no position limit, a joint without an effort limit (each decides what the run does). A
    /// velocity limit changes nothing in a run (no part of it reads one), so its notice stays
    /// the chain's.
    pub fn run_notices(&self) -> Vec<String> {
        use crate::chain::{no_effort_limit_notice, no_position_limit_notice};
        let mut out: Vec<String> = self.chain.tip_choice.iter().map(|n| format!("{}: {n}", self.source)).collect();
        for j in &self.chain.joints {
            if j.limits_ignored() {
                out.push(format!("{}: {}", self.source, no_position_limit_notice(&j.name)));
            }
            if j.effort_limit().is_infinite() {
                out.push(format!("{}: {}", self.source, no_effort_limit_notice(&j.name)));
            }
        }
        out
    }

    /// The chain's warnings that a run's report carries: a base link's inertial that no body
    /// could have, left out (`Chain::warnings`: the file is wrong there, though the run is not).
    pub fn run_warnings(&self) -> Vec<String> {
        self.chain.warnings.iter().map(|n| format!("{}: {n}", self.source)).collect()
    }

    /// Actuated joints.
    pub fn dof(&self) -> usize {
        self.chain.dof()
    }

    /// Whether this is the paper's two-link family.
    pub fn is_paper_family(&self) -> bool {
        self.family.is_ok()
    }

    /// Joint names, root to tip (the URDF's).
    pub fn joint_names(&self) -> Vec<String> {
        self.chain.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// Effort limits (N m or N).
    pub fn effort(&self) -> Vec<f64> {
        // An effort of 0 (or none given) is no limit, as MuJoCo reads it (the chain notes it).
        self.chain.joints.iter().map(|j| j.effort_limit()).collect()
    }

    /// Position limits, `None` for continuous joints.
    pub fn limits(&self) -> Vec<Option<(f64, f64)>> {
        self.chain.joints.iter().map(|j| j.kind.limits()).collect()
    }

    /// What the reference's defaults need of each joint.
    pub fn joint_ranges(&self) -> Vec<JointRange> {
        self.chain.joints.iter().map(|j| JointRange { limits: j.kind.limits(), prismatic: j.kind.is_prismatic() }).collect()
    }

    /// SHA-256 of the URDF text, hex.
    pub fn hash(&self) -> String {
        hex(&Sha256::digest(self.text.as_bytes()))
    }

    /// The log's kinematics: every URDF joint; the tracked tip is the paper arm's link-2 end on
    /// its family, the tip link's origin otherwise.
    pub fn kinematics(&self) -> Kinematics {
        let offset = self.family.as_ref().map_or(Vector3::zeros(), |p| Vector3::new(p.tip_reach, 0.0, 0.0));
        Kinematics::new(&self.robot, &self.chain, offset)
    }
}

/// Lower-case hex of a byte string (the SHA-256 digests that identify arms, weights and
/// studies).
/// The first 12 characters of a hash (all of it when shorter), for messages and tables.
pub fn short_hash(hash: &str) -> &str {
    hash.get(..12).unwrap_or(hash)
}

pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

#[cfg(test)]
mod tests {
    //! The log's 3D framing rule ([`crate::log::layout`]) on real arms: it reads the arm's
    //! kinematics, which this layer builds (the paper family's tip offset included).
    use super::Arm;
    use crate::log::layout::{layout, Framing, LAYOUT_JSON};
    use serde_json::Value;

    fn framing(urdf: &str) -> Framing {
        let arm = Arm::load(std::path::Path::new(urdf), None, &[]).unwrap();
        Framing::of(&arm.kinematics(), &vec![0.3; arm.dof()])
    }

    /// The rule, applied to the paper's arm, gives the hand-made shipped layout's camera and
    /// grid; the UR5 gets the same framing scaled to its reach, computed here by hand from the
    /// URDF's joint origins.
    #[test]
    fn the_3d_panel_is_framed_on_the_arms_reach() {
        // Paper arm: shoulder joint1 at (0, 0.15, 2.2); beyond it joint2's offset (1, 0.06, 0)
        // and the tracked link-2 end 1 m further.
        let paper = framing("urdf/two_link.urdf");
        let reach = (1.0f64 + 0.06 * 0.06).sqrt() + 1.0;
        assert!((paper.reach - reach).abs() < 1e-12, "{paper:?}");
        assert!(paper.target.iter().zip([0.0, 0.15, 2.2]).all(|(a, b)| (a - b).abs() < 1e-12), "{paper:?}");
        let shipped: Value = serde_json::from_str(LAYOUT_JSON).unwrap();
        let three_d = &shipped["configById"]["3D!arm"];
        let d = three_d["cameraState"]["distance"].as_f64().unwrap();
        assert!((paper.distance() / d - 1.0).abs() < 2e-3, "{} vs the shipped {d}", paper.distance());
        let (size, divisions) = (three_d["layers"]["grid"]["size"].as_f64().unwrap(), three_d["layers"]["grid"]["divisions"].as_f64().unwrap());
        assert_eq!(paper.grid(), (size / divisions, size));
        // UR5: shoulder_pan at z = 0.089159 (the base's rotation about z leaves it there); then
        // 0.425 (elbow), |(-0.39225, 0, 0.10915)| (wrist 1), 0.09465 and 0.0823 (wrists 2, 3).
        let ur5 = framing("urdf/arms/ur5.urdf");
        let reach = 0.425 + (0.39225f64.powi(2) + 0.10915f64.powi(2)).sqrt() + 0.09465 + 0.0823;
        assert!((ur5.reach - reach).abs() < 1e-9, "{ur5:?} vs {reach}");
        assert!(ur5.target.iter().zip([0.0, 0.0, 0.089159]).all(|(a, b)| (a - b).abs() < 1e-9), "{ur5:?}");
        // A quarter reach is 0.252 m: the nearest of 0.1, 0.2, 0.5 m (by ratio) is 0.2; three
        // reaches (3.03 m) is 15 such cells.
        assert_eq!(ur5.grid(), (0.2, 3.0));
        let l = layout(6, false, false, &ur5);
        let cam = &l["configById"]["3D!arm"]["cameraState"];
        assert!((cam["distance"].as_f64().unwrap() - 3.25 * reach).abs() < 1e-9);
        assert_eq!(cam["targetOffset"][2].as_f64().unwrap(), ur5.target[2]);
        assert_eq!(l["configById"]["3D!arm"]["layers"]["grid"]["divisions"], 15);
    }

}
