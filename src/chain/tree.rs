//! The URDF's kinematic tree, validated: unique names, joints between known links, one parent
//! joint per link, no cycle, one root; and the tip of the controlled chain (the named link, or
//! the leaf reached through the most movable joints; a tie between leaves behind the same
//! movable joints is settled by their names, a tie between different movable chains is an
//! error).

use super::error::{ChainError, ChainResult};
use super::urdf::{is_movable, Ctx};
use rapier3d_urdf::urdf_rs;
use std::collections::{HashMap, HashSet};

/// Links and joints by index, with each link's parent joint and child joints.
pub(super) struct Tree<'r> {
    pub robot: &'r urdf_rs::Robot,
    pub link_index: HashMap<&'r str, usize>,
    pub parent_joint: Vec<Option<usize>>,
    pub children: Vec<Vec<usize>>,
    pub root: usize,
}

impl<'r> Tree<'r> {
    pub fn new(robot: &'r urdf_rs::Robot, cx: &Ctx) -> ChainResult<Tree<'r>> {
        let file = cx.file;
        if robot.links.is_empty() {
            return Err(cx.invalid("robot", "no links"));
        }
        let mut link_index = HashMap::new();
        for (i, l) in robot.links.iter().enumerate() {
            if l.name.is_empty() {
                return Err(cx.invalid("link", "empty name"));
            }
            if link_index.insert(l.name.as_str(), i).is_some() {
                return Err(cx.invalid(format!("link '{}'", l.name), "duplicate link name"));
            }
        }
        let mut joint_names = HashSet::new();
        for j in &robot.joints {
            if !joint_names.insert(j.name.as_str()) {
                return Err(cx.invalid(format!("joint '{}'", j.name), "duplicate joint name"));
            }
            for l in [&j.parent.link, &j.child.link] {
                if !link_index.contains_key(l.as_str()) {
                    return Err(cx.invalid(format!("joint '{}'", j.name), format!("refers to unknown link '{l}'")));
                }
            }
            if j.parent.link == j.child.link {
                return Err(ChainError::Loop { file: file.into(), links: vec![j.parent.link.clone(), j.child.link.clone()] });
            }
        }

        let n = robot.links.len();
        let mut parent_joint: Vec<Option<usize>> = vec![None; n];
        for (ji, j) in robot.joints.iter().enumerate() {
            let c = link_index[j.child.link.as_str()];
            if let Some(first) = parent_joint[c] {
                let joints = robot.joints.iter().enumerate().filter(|(k, o)| o.child.link == j.child.link && (*k == first || *k >= ji)).map(|(_, o)| o.name.clone()).collect();
                return Err(ChainError::MultipleParents { file: file.into(), link: j.child.link.clone(), joints });
            }
            parent_joint[c] = Some(ji);
        }
        let parent_link = |l: usize| parent_joint[l].map(|j| link_index[robot.joints[j].parent.link.as_str()]);
        for start in 0..n {
            let mut seen = vec![start];
            let mut at = start;
            while let Some(p) = parent_link(at) {
                if let Some(pos) = seen.iter().position(|&s| s == p) {
                    let mut links: Vec<String> = seen[pos..].iter().rev().map(|&i| robot.links[i].name.clone()).collect();
                    links.push(robot.links[p].name.clone());
                    return Err(ChainError::Loop { file: file.into(), links });
                }
                seen.push(p);
                at = p;
            }
        }
        let roots: Vec<usize> = (0..n).filter(|&l| parent_joint[l].is_none()).collect();
        if roots.len() != 1 {
            return Err(ChainError::Roots { file: file.into(), roots: roots.iter().map(|&l| robot.links[l].name.clone()).collect() });
        }
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (ji, j) in robot.joints.iter().enumerate() {
            children[link_index[j.parent.link.as_str()]].push(ji);
        }
        Ok(Tree { robot, link_index, parent_joint, children, root: roots[0] })
    }

    /// The link index of joint `j`'s child.
    pub fn child(&self, j: usize) -> usize {
        self.link_index[self.robot.joints[j].child.link.as_str()]
    }

    /// The joints from the root to link `l`, root first.
    pub fn path_to(&self, l: usize) -> Vec<usize> {
        let mut path = Vec::new();
        let mut at = l;
        while let Some(j) = self.parent_joint[at] {
            path.push(j);
            at = self.link_index[self.robot.joints[j].parent.link.as_str()];
        }
        path.reverse();
        path
    }

    /// The tip link and, when it was chosen among several leaves, the notice that says so:
    /// `name`, or the leaf reached through the most movable joints. When several leaves tie and
    /// every one is reached through the same movable joints (fixed frames on one wrist: UR5's
    /// `ee_link` and `tool0`, finger-tip frames), the chain and its dynamics are the same
    /// whichever is chosen: the tip is chosen by [`tool_frame_rank`], then document order.
    /// Leaves behind different movable joints (two moving fingers) are
    /// [`ChainError::AmbiguousTip`], naming each with its joints.
    pub fn tip(&self, name: Option<&str>, cx: &Ctx) -> ChainResult<(usize, Option<String>)> {
        let leaves: Vec<usize> = (0..self.robot.links.len()).filter(|&l| self.children[l].is_empty()).collect();
        let link_name = |l: &usize| self.robot.links[*l].name.clone();
        if let Some(name) = name {
            return self
                .link_index
                .get(name)
                .copied()
                .map(|l| (l, None))
                .ok_or_else(|| ChainError::UnknownTip { file: cx.file.into(), tip: name.into(), leaves: leaves.iter().map(link_name).collect() });
        }
        let movable = |l: usize| -> Vec<usize> { self.path_to(l).into_iter().filter(|&j| is_movable(&self.robot.joints[j].joint_type)).collect() };
        let chains: Vec<Vec<usize>> = leaves.iter().map(|&l| movable(l)).collect();
        let best = chains.iter().map(Vec::len).max().unwrap_or(0);
        let candidates: Vec<(usize, &Vec<usize>)> = leaves.iter().zip(&chains).filter(|(_, c)| c.len() == best).map(|(l, c)| (*l, c)).collect();
        let joint_names = |c: &[usize]| c.iter().map(|&j| self.robot.joints[j].name.clone()).collect::<Vec<_>>();
        match candidates.as_slice() {
            [] => Ok((self.root, None)),
            [(l, _)] => Ok((*l, None)),
            [(_, first), rest @ ..] if rest.iter().all(|(_, c)| c == first) => {
                // Leaves in document order; the best-ranked name wins, the first on a tie.
                let (tip, _) = *candidates.iter().min_by_key(|(l, _)| tool_frame_rank(&self.robot.links[*l].name)).unwrap_or(&candidates[0]);
                let others: Vec<String> = candidates.iter().filter(|(l, _)| *l != tip).map(|(l, _)| link_name(l)).collect();
                let why = match tool_frame_rank(&self.robot.links[tip].name) {
                    TOOL_FRAME_NONE => "none is named as a tool frame (tool0, *_tcp, ee*, *_ee*, *end_effector*): the first in document order",
                    _ => "the one named most as a tool frame (tool0, then *_tcp, then ee* or *_ee*, then *end_effector*; the first in document order on a tie)",
                };
                let notice = format!(
                    "tip '{}' chosen among leaves {} (others: {}): each is reached through the same {best} movable joint(s), so the chain's dynamics do not depend on the choice; {why}; another with --tip LINK",
                    link_name(&tip),
                    candidates.iter().map(|(l, _)| link_name(l)).collect::<Vec<_>>().join(", "),
                    others.join(", "),
                );
                Ok((tip, Some(notice)))
            }
            _ => Err(ChainError::AmbiguousTip {
                file: cx.file.into(),
                joints: best,
                candidates: candidates.iter().map(|(l, _)| link_name(l)).collect(),
                chains: candidates.iter().map(|(_, c)| joint_names(c)).collect(),
            }),
        }
    }
}

/// The rank of a link named like nothing the tool-frame rule knows.
const TOOL_FRAME_NONE: usize = 4;

/// How much a link's name (case-insensitive) says "tool frame", best first: 0 `tool0`, 1
/// `*_tcp`, 2 `ee*` or `*_ee*`, 3 `*end_effector*`, [`TOOL_FRAME_NONE`] otherwise.
pub(super) fn tool_frame_rank(name: &str) -> usize {
    let n = name.to_ascii_lowercase();
    if n == "tool0" {
        0
    } else if n.ends_with("_tcp") {
        1
    } else if n.starts_with("ee") || n.contains("_ee") {
        2
    } else if n.contains("end_effector") {
        3
    } else {
        TOOL_FRAME_NONE
    }
}
