//! Reading a URDF's text into urdf-rs's robot, the one reader of every part of armlab (the
//! chain, the arm, `inspect`, the engine), forgiving only where armlab reads nothing that
//! changes the dynamics (issue 32, item 3):
//! - a `<texture>` without a `filename` (urdf-rs requires one; Pinocchio and MuJoCo's URDF
//!   reader accept it) is left out, with a notice naming its lines;
//! - a `<visual>` that urdf-rs cannot read leaves the visuals out, with a notice naming the
//!   error (a visual cannot change the dynamics; the 3D view lacks them);
//! - any other error names the element (`<link name="...">`, `<joint ...>`) and its line,
//!   found by reading each top-level element on its own.
//!
//! Blanked parts are replaced by spaces with their newlines kept, so every byte offset and
//! line of the text read is the file's. No paper equation.

use rapier3d_urdf::urdf_rs;

/// The robot read from `text`, and the notices of what was left out; `Err` is the reason,
/// naming the element and line where one can be found.
pub fn read_urdf(text: &str) -> Result<(urdf_rs::Robot, Vec<String>), String> {
    let mut notices = Vec::new();
    let scan = blank_comments(text);
    let mut work = text.to_string();
    let textures: Vec<(usize, usize)> = elements(&scan, "texture").into_iter().filter(|&(a, b)| !opening(&scan[a..b]).contains("filename")).collect();
    if !textures.is_empty() {
        for &(a, b) in &textures {
            blank(&mut work, a, b);
        }
        let lines: Vec<String> = textures.iter().map(|&(a, _)| line_of(text, a).to_string()).collect();
        notices.push(format!(
            "<texture> without a filename at line(s) {} left out (in a visual's material, which cannot change the dynamics)",
            lines.join(", ")
        ));
    }
    let first = match urdf_rs::read_from_string(&work) {
        Ok(robot) => return Ok((robot, notices)),
        Err(e) => e.to_string(),
    };
    let visuals = elements(&scan, "visual");
    let mut bare = work.clone();
    if !visuals.is_empty() {
        for &(a, b) in &visuals {
            blank(&mut bare, a, b);
        }
        if let Ok(robot) = urdf_rs::read_from_string(&bare) {
            let at = located(&work, &scan, &visuals).map_or(String::new(), |(k, _)| format!(" (the first at line {})", line_of(text, visuals[k].0)));
            notices.push(format!(
                "the {} <visual> element(s) are left out: urdf-rs cannot read one{at}: {first}; a visual cannot change the dynamics (the 3D view lacks them)",
                visuals.len()
            ));
            return Ok((robot, notices));
        }
    }
    // The error is elsewhere than in a visual (those are forgiven): looked for without them.
    let mut blocks: Vec<(usize, usize)> = ["link", "joint", "material"].iter().flat_map(|t| top_level(&scan, t)).collect();
    blocks.sort_unstable();
    Err(match located(&bare, &scan, &blocks) {
        Some((k, reason)) => {
            let (a, b) = blocks[k];
            let tag = opening(&scan[a..b]).trim_end_matches('>').trim_end_matches('/').trim_end();
            format!("line {}, {tag}>: {reason}", line_of(text, a))
        }
        None => first,
    })
}

/// The first of `blocks` that urdf-rs cannot read on its own (inside a `<robot>` of its own):
/// its index and the reason.
fn located(work: &str, scan: &str, blocks: &[(usize, usize)]) -> Option<(usize, String)> {
    blocks.iter().enumerate().find_map(|(k, &(a, b))| {
        let tag = scan[a + 1..].split(|c: char| c.is_whitespace() || c == '>' || c == '/').next().unwrap_or("");
        // A visual is read inside a link of its own.
        let body = if tag == "visual" { format!("<link name=\"probe\">{}</link>", &work[a..b]) } else { work[a..b].to_string() };
        urdf_rs::read_from_string(&format!("<robot name=\"probe\">{body}</robot>")).err().map(|e| (k, e.to_string()))
    })
}

/// The element's opening tag (`<link name="x">`).
fn opening(element: &str) -> &str {
    element.find('>').map_or(element, |i| &element[..=i])
}

/// The byte ranges of the `<tag ...>...</tag>` and `<tag .../>` elements of `scan`, in order
/// (an element of the same tag inside one is inside its range).
fn elements(scan: &str, tag: &str) -> Vec<(usize, usize)> {
    let open = format!("<{tag}");
    let close = format!("</{tag}>");
    let mut out = Vec::new();
    let mut at = 0;
    while let Some(i) = scan[at..].find(&open).map(|i| i + at) {
        let after = scan[i + open.len()..].chars().next();
        if !matches!(after, Some(c) if c.is_whitespace() || c == '>' || c == '/') {
            at = i + open.len();
            continue;
        }
        let Some(gt) = scan[i..].find('>').map(|g| g + i) else { break };
        let end = if scan[..gt].ends_with('/') { gt + 1 } else { scan[gt..].find(&close).map_or(scan.len(), |c| c + gt + close.len()) };
        out.push((i, end));
        at = end;
    }
    out
}

/// The `tag` elements that are children of `<robot>`: not a link's `<material>`, nor the
/// `<joint>` of a `<transmission>` or the `<material>` of a `<gazebo>` block (which urdf-rs
/// does not read).
fn top_level(scan: &str, tag: &str) -> Vec<(usize, usize)> {
    let containers: Vec<(usize, usize)> = ["link", "transmission", "gazebo"].iter().filter(|c| **c != tag).flat_map(|c| elements(scan, c)).collect();
    elements(scan, tag).into_iter().filter(|&(a, _)| !containers.iter().any(|&(ca, cb)| ca < a && a < cb)).collect()
}

/// `s` with `<!-- ... -->` blanked (the same length, newlines kept).
fn blank_comments(s: &str) -> String {
    let mut out = s.to_string();
    let mut at = 0;
    while let Some(i) = s[at..].find("<!--").map(|i| i + at) {
        let end = s[i..].find("-->").map_or(s.len(), |e| e + i + 3);
        blank(&mut out, i, end);
        at = end;
    }
    out
}

/// Replaces `s[a..b]` by spaces, keeping its newlines.
fn blank(s: &mut String, a: usize, b: usize) {
    let blanked: String = s[a..b].chars().map(|c| if c == '\n' { '\n' } else { ' ' }.to_string().repeat(c.len_utf8())).collect();
    s.replace_range(a..b, &blanked);
}

/// The 1-based line of byte `pos` of `text`.
fn line_of(text: &str, pos: usize) -> usize {
    text[..pos].matches('\n').count() + 1
}

#[cfg(test)]
mod tests {
    use super::*;

    const LINK: &str = r#"<link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#;

    #[test]
    fn a_texture_without_a_filename_is_left_out_with_its_line() {
        let text = format!("<robot name=\"r\">\n{LINK}\n<visual><geometry><box size=\"1 1 1\"/></geometry>\n<material name=\"m\"><texture/></material></visual></link>\n</robot>\n");
        assert!(urdf_rs::read_from_string(&text).is_err(), "urdf-rs refuses it as written");
        let (robot, notices) = read_urdf(&text).unwrap();
        assert_eq!(robot.links[0].visual.len(), 1, "the visual itself is kept");
        assert_eq!(notices.len(), 1, "{notices:?}");
        assert!(notices[0].contains("<texture> without a filename at line(s) 4 left out"), "{}", notices[0]);
        // One with a filename is the file's.
        let named = text.replace("<texture/>", "<texture filename=\"t.png\"/>");
        assert!(read_urdf(&named).unwrap().1.is_empty());
    }

    #[test]
    fn a_visual_urdf_rs_cannot_read_leaves_the_visuals_out() {
        // A box without its size.
        let text = format!("<robot name=\"r\">\n{LINK}\n\n<visual><geometry><box/></geometry></visual></link>\n</robot>\n");
        let (robot, notices) = read_urdf(&text).unwrap();
        assert!(robot.links[0].visual.is_empty());
        assert!(notices.len() == 1 && notices[0].contains("the 1 <visual> element(s) are left out") && notices[0].contains("the first at line 4"), "{notices:?}");
    }

    #[test]
    fn the_error_is_looked_for_in_the_robots_own_children_and_outside_the_visuals() {
        // The real error: a mass without its value in link "b" on line 5. Before it, a gazebo
        // block's material and a transmission's joint (urdf-rs reads neither), and a visual
        // urdf-rs cannot read (forgiven), none of which is the error.
        let text = format!(
            "<robot name=\"r\">\n<gazebo reference=\"a\"><material>Gazebo/Orange</material></gazebo>\n<transmission name=\"t\"><joint name=\"j\"><hardwareInterface>x</hardwareInterface></joint></transmission>\n{LINK}<visual><geometry><box/></geometry></visual></link>\n<link name=\"b\"><inertial><mass/></inertial></link>\n</robot>\n"
        );
        let e = read_urdf(&text).unwrap_err();
        assert!(e.starts_with("line 5, <link name=\"b\">: "), "{e}");
    }

    #[test]
    fn another_error_names_the_element_and_its_line() {
        // A mass without its value, in the second link, on line 3.
        let text = format!("<robot name=\"r\">\n{LINK}</link>\n<link name=\"b\"><inertial><mass/></inertial></link>\n</robot>\n");
        let e = read_urdf(&text).unwrap_err();
        assert!(e.starts_with("line 3, <link name=\"b\">: "), "{e}");
        // A comment above it does not move the line, nor is an element inside it read.
        let commented = text.replacen("<link name=\"b\">", "<!-- <link name=\"c\"><mass/></link> -->\n<link name=\"b\">", 1);
        let e = read_urdf(&commented).unwrap_err();
        assert!(e.starts_with("line 4, <link name=\"b\">: "), "{e}");
    }
}
