//! The URDF's kinematic tree, validated: unique names, joints between known links, one parent
//! joint per link, no cycle, one root; the walks the chain's selection (`select`) needs, and
//! the tool-frame rank of a link's name.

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

    /// The link index of joint `j`'s parent.
    pub fn parent(&self, j: usize) -> usize {
        self.link_index[self.robot.joints[j].parent.link.as_str()]
    }

    /// True when `l` is `root` or lies below it.
    pub fn is_below(&self, l: usize, root: usize) -> bool {
        let mut at = l;
        loop {
            if at == root {
                return true;
            }
            match self.parent_joint[at] {
                Some(j) => at = self.parent(j),
                None => return false,
            }
        }
    }

    /// Whether joint `j` moves (revolute, continuous or prismatic).
    pub fn movable(&self, j: usize) -> bool {
        is_movable(&self.robot.joints[j].joint_type)
    }

    /// The leaves (links without children), in document order.
    pub fn leaves(&self) -> Vec<usize> {
        (0..self.robot.links.len()).filter(|&l| self.children[l].is_empty()).collect()
    }

    /// The link's name.
    pub fn name(&self, l: usize) -> &'r str {
        &self.robot.links[l].name
    }

    /// The joint's name.
    pub fn joint_name(&self, j: usize) -> &'r str {
        &self.robot.joints[j].name
    }
}

/// The rank of a link named like nothing the tool-frame rule knows.
pub(super) const TOOL_FRAME_NONE: usize = 4;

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
