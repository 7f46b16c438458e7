//! Which chain of a tree is controlled (issue 20, item 2; issue 22, items 2 and 3): the root
//! link it starts at (`--root`, default the URDF's root) and its tip link (`--tip`, or the
//! default below).
//!
//! The default walks down from the root one rigid body at a time (a link with the links fixed
//! to it), counting the movable joints passed (the trunk), and looks at the movable joints
//! that leave the body (its branches), each with its reach (the most movable joints from the
//! body to a leaf through it):
//! - no branch: the tip is a leaf of the body; where several are, the one named most like a
//!   tool frame ([`tool_frame_rank`]: `tool0`, then `*_tcp`, then `ee*` or `*_ee*`, then
//!   `*end_effector*`), else the first in document order, with a notice;
//! - a gripper: every branch reaches at most [`GRIPPER_MAX`] movable joints, the trunk has more
//!   movable joints than any branch reaches, and either two or more branches leave the body
//!   (fingers), or one does and a link of the body is named as a tool frame (a jaw beside a
//!   TCP), or one does with a single movable joint, no tool frame lies below it, and the
//!   joint or the link it moves is named as a gripper's ([`GRIPPER_JOINT_WORDS`],
//!   [`JAW_WORDS`]: a lone jaw, as on hobby arms whose fixed jaw is the wrist link; not when
//!   every trunk joint is named so too, a finger robot whose chain is the finger). The chain
//!   is the trunk; its tip is the body's best tool frame, else (a lone jaw) its one fixed leaf
//!   frame, else the link the first branch leaves from; every joint of the branches is welded ("gripper branch");
//! - one branch (not a jaw): the walk follows it;
//! - several: the arms are the branches that reach 2 or more movable joints (all of them when
//!   none does). One arm: the walk follows it, the others are welded ("off the chain"). Two or
//!   more: [`ChainError::AmbiguousTip`] lists each arm's tip (its own default, else its
//!   deepest leaf) and joints, and suggests `--tip`.
//!
//! A named tip must lie below the root. Touches no physics; builds no notice text beyond the
//! tip tie's (the caller, which knows the weld values, words the gripper's).

use super::error::{ChainError, ChainResult};
use super::tree::{tool_frame_rank, Tree, TOOL_FRAME_NONE};
use super::urdf::Ctx;

/// A branch that reaches at most this many movable joints can be a gripper's finger or jaw.
pub const GRIPPER_MAX: usize = 2;

/// Words that name a moving link as a gripper's jaw (matched case-insensitively inside a
/// word of the name, its words split at `_`, `-`, `.` and blanks). Not "gripper": a link of
/// that name is as often the gripper's body, which a wrist joint moves.
pub const JAW_WORDS: [&str; 4] = ["jaw", "finger", "claw", "pincer"];

/// Words that name a joint as a gripper's: the jaw words and "grip" (a joint named `gripper`
/// opens and closes it).
pub const GRIPPER_JOINT_WORDS: [&str; 5] = ["grip", "jaw", "finger", "claw", "pincer"];

/// Words of a name that say the joint or link is a wrist's motion or a mount, not a jaw
/// (`gripper_roll`, `wrist_3_to_gripper`, `finger_mount_link`): a name with one of them is
/// never read as a jaw.
pub const NOT_JAW_WORDS: [&str; 16] =
    ["roll", "yaw", "pitch", "rotate", "rotation", "rot", "wrist", "flex", "twist", "tilt", "pan", "lift", "swivel", "mount", "base", "flange"];

/// The first of `words` inside a word of `name`, if any, and none when a word of `name` is
/// one of [`NOT_JAW_WORDS`].
fn word_in(name: &str, words: &[&'static str]) -> Option<&'static str> {
    let n = name.to_ascii_lowercase();
    let parts: Vec<&str> = n.split(['_', '-', '.', ' ']).filter(|p| !p.is_empty()).collect();
    if parts.iter().any(|p| NOT_JAW_WORDS.contains(p)) {
        return None;
    }
    words.iter().copied().find(|w| parts.iter().any(|p| p.contains(w)))
}

/// The gripper the default chain stops before.
#[derive(Debug, Clone)]
pub(super) struct Gripper {
    /// The link the first branch leaves from (the hand).
    pub hand: usize,
    /// Every movable joint of the branches, in tree order.
    pub joints: Vec<usize>,
    /// For a lone branch read as a jaw by its name: the name and the gripper word in it.
    pub named: Option<(String, &'static str)>,
}

/// The chain chosen in a tree.
pub(super) struct Selection {
    /// The link the chain starts at.
    pub root: usize,
    pub tip: usize,
    /// The notice of a tip chosen among tied leaves.
    pub tip_notice: Option<String>,
    /// The gripper whose branches the default chain welds.
    pub gripper: Option<Gripper>,
}

impl Tree<'_> {
    /// The chain from `root` (the URDF's root when `None`) to `tip` (the default of the module
    /// note when `None`).
    pub fn select(&self, root: Option<&str>, tip: Option<&str>, cx: &Ctx) -> ChainResult<Selection> {
        let root = match root {
            None => self.root,
            Some(name) => *self.link_index.get(name).ok_or_else(|| ChainError::UnknownRoot { file: cx.file.into(), root: name.into() })?,
        };
        match tip {
            Some(name) => {
                let leaves = || self.leaves().into_iter().map(|l| self.name(l).to_string()).collect();
                let tip = *self.link_index.get(name).ok_or_else(|| ChainError::UnknownTip { file: cx.file.into(), tip: name.into(), leaves: leaves() })?;
                if !self.is_below(tip, root) {
                    return Err(ChainError::TipNotBelowRoot { file: cx.file.into(), tip: name.into(), root: self.name(root).into() });
                }
                Ok(Selection { root, tip, tip_notice: None, gripper: None })
            }
            None => {
                let reach = self.reach();
                let (tip, tip_notice, gripper) = self.walk(root, root, 0, &reach, cx)?;
                Ok(Selection { root, tip, tip_notice, gripper })
            }
        }
    }

    /// Per link, the most movable joints on a path from it down to a leaf.
    fn reach(&self) -> Vec<usize> {
        let mut order = vec![self.root];
        let mut k = 0;
        while k < order.len() {
            let l = order[k];
            order.extend(self.children[l].iter().map(|&j| self.child(j)));
            k += 1;
        }
        let mut reach = vec![0; self.robot.links.len()];
        for &l in order.iter().rev() {
            reach[l] = self.children[l].iter().map(|&j| usize::from(self.movable(j)) + reach[self.child(j)]).max().unwrap_or(0);
        }
        reach
    }

    /// The links of `l`'s rigid body: `l` and those fixed to it below, in document order.
    fn body_links(&self, l: usize) -> Vec<usize> {
        let mut out = vec![l];
        let mut k = 0;
        while k < out.len() {
            let at = out[k];
            out.extend(self.children[at].iter().filter(|&&j| !self.movable(j)).map(|&j| self.child(j)));
            k += 1;
        }
        out.sort_unstable();
        out
    }

    /// Every movable joint at or below joint `j`, in tree order.
    fn movable_below(&self, j: usize) -> Vec<usize> {
        let mut joints = vec![j];
        let mut k = 0;
        while k < joints.len() {
            let c = self.child(joints[k]);
            joints.extend(self.children[c].iter().copied());
            k += 1;
        }
        joints.retain(|&j| self.movable(j));
        joints
    }

    /// Whether the lone branch through movable joint `j` is a jaw by its name: `j` is the
    /// branch's only movable joint, no link below it is named as a tool frame (a joint that
    /// carries the tool is the arm's), and the joint carries a gripper joint word
    /// ([`GRIPPER_JOINT_WORDS`]) or the link it moves a jaw word ([`JAW_WORDS`]). A word in a
    /// frame further down (`left_gripper` at an arm's end) says where the gripper is mounted,
    /// and a moved link named `gripper` is the gripper's body on a wrist joint: neither makes
    /// the joint a jaw. Returns the name and its word.
    fn named_jaw(&self, j: usize, reach: &[usize]) -> Option<(String, &'static str)> {
        let child = self.child(j);
        if reach[child] > 0 || (0..self.robot.links.len()).any(|l| self.is_below(l, child) && tool_frame_rank(self.name(l)) < TOOL_FRAME_NONE) {
            return None;
        }
        self.gripper_named(j)
    }

    /// Whether movable joint `j` is named as a gripper's: the joint carries a gripper joint word
    /// ([`GRIPPER_JOINT_WORDS`]) or the link it moves a jaw word ([`JAW_WORDS`]). Returns the
    /// name and its word.
    fn gripper_named(&self, j: usize) -> Option<(String, &'static str)> {
        let (joint, link) = (self.joint_name(j), self.name(self.child(j)));
        word_in(joint, &GRIPPER_JOINT_WORDS).map(|w| (joint.to_string(), w)).or_else(|| word_in(link, &JAW_WORDS).map(|w| (link.to_string(), w)))
    }

    /// The movable joints from `root` down to `tip`, root first.
    pub fn movable_between(&self, root: usize, tip: usize) -> Vec<usize> {
        let above = self.path_to(root);
        self.path_to(tip).into_iter().filter(|j| self.movable(*j) && !above.contains(j)).collect()
    }

    /// The default walk from link `at` with `trunk` movable joints passed since `root`: the
    /// tip, its tie notice and the gripper stopped before.
    fn walk(&self, root: usize, mut at: usize, mut trunk: usize, reach: &[usize], cx: &Ctx) -> ChainResult<(usize, Option<String>, Option<Gripper>)> {
        loop {
            let body = self.body_links(at);
            let exits: Vec<usize> = body.iter().flat_map(|&l| self.children[l].iter().copied()).filter(|&j| self.movable(j)).collect();
            let reach_of = |j: usize| 1 + reach[self.child(j)];
            let longest = exits.iter().map(|&j| reach_of(j)).max().unwrap_or(0);
            // The body's link named most as a tool frame (the first in document order on a tie).
            let tool = body.iter().copied().fold(None, |best: Option<usize>, l| match best {
                Some(b) if tool_frame_rank(self.name(b)) <= tool_frame_rank(self.name(l)) => Some(b),
                _ => (tool_frame_rank(self.name(l)) < TOOL_FRAME_NONE).then_some(l),
            });
            let short = trunk > longest && longest <= GRIPPER_MAX;
            let gripper = |tool: Option<usize>, named: Option<(String, &'static str)>| {
                let hand = self.parent(exits[0]);
                let joints = exits.iter().flat_map(|&j| self.movable_below(j)).collect();
                // A lone jaw without a tool frame: the body's one fixed leaf frame (a hobby
                // arm's `gripper_frame`).
                let leaves: Vec<usize> = body.iter().copied().filter(|&l| self.children[l].is_empty()).collect();
                let frame = (named.is_some() && leaves.len() == 1).then(|| leaves[0]);
                Ok((tool.or(frame).unwrap_or(hand), None, Some(Gripper { hand, joints, named })))
            };
            // A lone short branch without a tool frame beside it: a jaw only by its name, and
            // not when every joint of the trunk is named as a gripper's too (a finger robot:
            // a chain whose joints would all be jaws is the arm itself).
            let jaw = if exits.len() == 1 && short && tool.is_none() { self.named_jaw(exits[0], reach) } else { None };
            let jaw = jaw.filter(|_| !self.movable_between(root, self.parent(exits[0])).iter().all(|&j| self.gripper_named(j).is_some()));
            match exits.len() {
                0 => return Ok(self.tied_leaves(&body, trunk)),
                1 if short && tool.is_some() => return gripper(tool, None),
                1 if jaw.is_some() => return gripper(tool, jaw),
                1 => at = self.child(exits[0]),
                _ if short => return gripper(tool, None),
                _ => {
                    let mut arms: Vec<usize> = exits.iter().copied().filter(|&j| reach_of(j) >= 2).collect();
                    if arms.is_empty() {
                        arms = exits.clone();
                    }
                    if arms.len() > 1 {
                        return Err(self.arms_error(root, &arms, trunk, reach, cx));
                    }
                    at = self.child(arms[0]);
                }
            }
            trunk += 1;
        }
    }

    /// The error listing every arm's tip (its own default: a gripper's arm ends before the
    /// gripper) and the movable joints from the root to it; it names the link the first arm
    /// leaves from. An arm that branches again into arms (a humanoid's torso into two arms and
    /// a head) lists each of those (issue 32, item 3), not only the first.
    fn arms_error(&self, root: usize, arms: &[usize], trunk: usize, reach: &[usize], cx: &Ctx) -> ChainError {
        let tips: Vec<usize> = arms
            .iter()
            .flat_map(|&j| {
                let c = self.child(j);
                match self.walk(root, c, trunk + 1, reach, cx) {
                    Ok(w) => vec![w.0],
                    Err(ChainError::AmbiguousTip { candidates, .. }) => candidates.iter().map(|t| self.link_index[t.as_str()]).collect(),
                    // Not reached (a walk fails only on arms), kept total: the deepest leaf.
                    Err(_) => {
                        let leaves: Vec<usize> = self.leaves().into_iter().filter(|&l| self.is_below(l, c)).collect();
                        let deepest = leaves.iter().map(|&l| self.movable_between(c, l).len()).max().unwrap_or(0);
                        vec![leaves.into_iter().find(|&l| self.movable_between(c, l).len() == deepest).unwrap_or(c)]
                    }
                }
            })
            .collect();
        ChainError::AmbiguousTip {
            file: cx.file.into(),
            at: self.name(self.parent(arms[0])).into(),
            candidates: tips.iter().map(|&t| self.name(t).to_string()).collect(),
            chains: tips.iter().map(|&t| self.movable_between(root, t).into_iter().map(|j| self.joint_name(j).to_string()).collect()).collect(),
        }
    }

    /// The tip among the leaves of the last body (fixed frames on one wrist: the chain is the
    /// same whichever is chosen), with the notice when there were several.
    fn tied_leaves(&self, body: &[usize], trunk: usize) -> (usize, Option<String>, Option<Gripper>) {
        let leaves: Vec<usize> = body.iter().copied().filter(|&l| self.children[l].is_empty()).collect();
        let tip = leaves.iter().copied().fold(None, |best: Option<usize>, l| match best {
            Some(b) if tool_frame_rank(self.name(b)) <= tool_frame_rank(self.name(l)) => Some(b),
            _ => Some(l),
        });
        let Some(tip) = tip else { return (body[0], None, None) };
        if leaves.len() < 2 {
            return (tip, None, None);
        }
        let others: Vec<&str> = leaves.iter().filter(|&&l| l != tip).map(|&l| self.name(l)).collect();
        let why = match tool_frame_rank(self.name(tip)) {
            TOOL_FRAME_NONE => "none is named as a tool frame (tool0, *_tcp, ee*, *_ee*, *end_effector*): the first in document order",
            _ => "the one named most as a tool frame (tool0, then *_tcp, then ee* or *_ee*, then *end_effector*; the first in document order on a tie)",
        };
        let notice = format!(
            "tip '{}' chosen among leaves {} (others: {}): each is reached through the same {trunk} movable joint(s), so the chain's dynamics do not depend on the choice; {why}; another with --tip LINK",
            self.name(tip),
            leaves.iter().map(|&l| self.name(l)).collect::<Vec<_>>().join(", "),
            others.join(", "),
        );
        (tip, Some(notice), None)
    }
}
