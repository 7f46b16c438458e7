//! One-line notices, returned as data: what the URDF states and armlab ignores (`<mimic>`,
//! `<transmission>`, `<gazebo>`), and the mesh files that are not loaded (the dynamics does not
//! need them).

use super::types::LockedJoint;
use rapier3d_urdf::urdf_rs;
use std::path::Path;

/// The notice of the URDF's `<mimic>` joints, saying what armlab does with each (issue 32,
/// item 3): a fixed joint's mimic moves nothing; a joint on the chain (`chain`: its joints'
/// names) is actuated on its own, not coupled; a welded joint sits at its weld value, and the
/// notice gives the value its mimic rule (`multiplier * followed + offset`) would give where
/// that differs.
pub(super) fn mimic_notice(robot: &urdf_rs::Robot, chain: &[&str], locked: &[LockedJoint]) -> Option<String> {
    let welded = |name: &str| locked.iter().find(|l| l.joint == name).map(|l| l.value);
    let each: Vec<String> = robot
        .joints
        .iter()
        .filter_map(|j| {
            let m = j.mimic.as_ref()?;
            let f = &m.joint;
            Some(if j.joint_type == urdf_rs::JointType::Fixed {
                format!("'{}' (follows '{f}') is a fixed joint: its <mimic> moves nothing", j.name)
            } else if chain.contains(&j.name.as_str()) {
                format!("'{}' (follows '{f}') is a chain joint, actuated on its own: armlab does not couple it to '{f}'", j.name)
            } else {
                let v = welded(&j.name).unwrap_or(0.0);
                let rule = welded(f).map(|vf| m.multiplier.unwrap_or(1.0) * vf + m.offset.unwrap_or(0.0));
                match rule {
                    Some(r) if (r - v).abs() <= 1e-12 => format!("'{}' (follows '{f}') is welded at {v}, the value its <mimic> gives too", j.name),
                    Some(r) => format!("'{}' (follows '{f}') is welded at {v}; its <mimic> would put it at {r} (--lock {}={r} for that)", j.name, j.name),
                    None if chain.contains(&f.as_str()) => {
                        format!("'{}' (follows '{f}', a chain joint) is welded at {v}; its <mimic> would move it with '{f}', which armlab does not do", j.name)
                    }
                    None => format!("'{}' (follows '{f}', not a movable joint of the file) is welded at {v}", j.name),
                }
            })
        })
        .collect();
    (!each.is_empty()).then(|| format!("<mimic> joint(s), read as follows: {}", each.join("; ")))
}

/// Notices for what the URDF states and armlab ignores: `<transmission>`, `<gazebo>`.
pub(super) fn ignored_notices(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let text = strip_comments(text);
    for tag in ["transmission", "gazebo"] {
        let names = blocks(&text, tag);
        if !names.is_empty() {
            out.push(format!("ignored {} <{tag}> block(s): {}", names.len(), names.join(", ")));
        }
    }
    out
}

/// The text without `<!-- ... -->` comments.
fn strip_comments(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(start) = rest.find("<!--") {
        out.push_str(&rest[..start]);
        rest = match rest[start..].find("-->") {
            Some(end) => &rest[start + end + 3..],
            None => "",
        };
    }
    out.push_str(rest);
    out
}

/// Each opening `<tag ...>` element, named by its `name` or `reference` attribute (or
/// "unnamed").
fn blocks(text: &str, tag: &str) -> Vec<String> {
    let open = format!("<{tag}");
    let mut names = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find(&open) {
        let after = &rest[i + open.len()..];
        let boundary = after.chars().next().is_some_and(|c| c.is_whitespace() || c == '>' || c == '/');
        if boundary {
            let head = &after[..after.find('>').unwrap_or(after.len())];
            let name = ["name", "reference"].iter().find_map(|a| attribute(head, a)).unwrap_or_else(|| "unnamed".into());
            names.push(name);
        }
        rest = after;
    }
    names
}

fn attribute(head: &str, name: &str) -> Option<String> {
    for quote in ['"', '\''] {
        let key = format!("{name}={quote}");
        if let Some(i) = head.find(&key) {
            let v = &head[i + key.len()..];
            return v.find(quote).map(|e| v[..e].to_string());
        }
    }
    None
}

/// One notice listing the mesh files of visuals and collisions that are not found: accepted,
/// since the dynamics does not need them. `package://` URIs are not resolved here.
pub(super) fn mesh_notice(robot: &urdf_rs::Robot, dir: Option<&Path>) -> Option<String> {
    let mut missing = Vec::new();
    for l in &robot.links {
        let geoms = l.visual.iter().map(|v| &v.geometry).chain(l.collision.iter().map(|c| &c.geometry));
        for g in geoms {
            if let urdf_rs::Geometry::Mesh { filename, .. } = g {
                let found = !filename.starts_with("package://")
                    && dir.is_some_and(|d| d.join(filename.strip_prefix("file://").unwrap_or(filename)).is_file());
                if !found && !missing.contains(filename) {
                    missing.push(filename.clone());
                }
            }
        }
    }
    (!missing.is_empty()).then(|| {
        format!("{} mesh file(s) not loaded (not needed for the dynamics; package:// is not resolved): {}", missing.len(), missing.join(", "))
    })
}
