//! What a run chose of the tree (issue 22, item 2): the chain's root and tip links and every
//! movable joint welded by that choice, with its value and why ([`ChainChoice`]), as data for
//! the run's report and header, and the one header line that lists them.

use super::types::{Chain, LockedJoint};

/// The chain's root, tip and welded joints, as a run records them.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct ChainChoice {
    /// The link the chain starts at.
    pub root: String,
    pub tip: String,
    /// Every welded movable joint, in tree order.
    pub welded: Vec<LockedJoint>,
}

impl ChainChoice {
    /// The choice `chain` was read with.
    pub fn of(chain: &Chain) -> ChainChoice {
        ChainChoice { root: chain.chain_root.clone(), tip: chain.tip.clone(), welded: chain.locked.clone() }
    }

    /// One line for a run's header: `chain: root 'R', tip 'T'; welded: j = v (why), ...`.
    pub fn header_line(&self) -> String {
        let welded = if self.welded.is_empty() {
            "none".to_string()
        } else {
            self.welded.iter().map(|l| format!("{} = {} ({})", l.joint, l.value, l.reason)).collect::<Vec<_>>().join(", ")
        };
        format!("chain: root '{}', tip '{}'; welded joints: {welded}", self.root, self.tip)
    }
}
