//! The Foxglove layout of a run (LOGGING.md), attached to its log: the shipped
//! `foxglove/armlab-layout.json` for the paper's two-link family, and for any other arm a
//! layout built from the same panels: the 3D arm (its meshes from `/robot_meshes` too) and the
//! event log on the left; on the right one plot per joint of q against q_ref, in two columns so
//! that seven stay readable, then the tracking errors, the sliding variables, the torques, the
//! network's estimates, the tip's Cartesian error, the running ISE (and the network's weight
//! norms for a neural controller). The 3D panel is framed on the arm ([`Framing`]): the camera
//! looks at the shoulder from 3.25 reaches away (a sphere of the arm's reach then fills about
//! 70% of the panel's height at its 45 degree field of view), over a grid three reaches wide in
//! cells of a quarter reach, rounded to 1, 2 or 5 times a power of ten. These are the shipped
//! layout's numbers for the paper's arm (reach 2 m: 6.5 m, a 6 m grid of 0.5 m cells), scaled.

use serde_json::{json, Value};

/// The shipped Foxglove layout, attached to every log.
pub const LAYOUT_JSON: &str = include_str!("../../../foxglove/armlab-layout.json");

/// Where the 3D panel looks, from the arm's geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Framing {
    /// The point looked at (the shoulder), in the world frame (m).
    pub target: [f64; 3],
    /// The arm's reach from it (m).
    pub reach: f64,
}

impl Framing {
    /// The framing of an arm at the positions `q` (the shoulder and reach of
    /// [`Kinematics::reach`](crate::kinematics::Kinematics::reach)).
    pub fn of(kinematics: &crate::kinematics::Kinematics, q: &[f64]) -> Framing {
        let (shoulder, reach) = kinematics.reach(q);
        Framing { target: [shoulder.x, shoulder.y, shoulder.z], reach: if reach.is_finite() && reach > 1e-3 { reach } else { 1.0 } }
    }

    /// The camera's distance from the target (m).
    pub fn distance(&self) -> f64 {
        3.25 * self.reach
    }

    /// The grid's cell and its size (m): a quarter reach rounded to 1, 2 or 5 times a power of
    /// ten, and the whole number of cells nearest three reaches (at least two).
    pub fn grid(&self) -> (f64, f64) {
        let quarter = self.reach / 4.0;
        let decade = 10f64.powf(quarter.log10().floor());
        let cell = [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * decade).min_by(|a, b| (a / quarter).ln().abs().total_cmp(&(b / quarter).ln().abs())).unwrap_or(quarter);
        let cells = (3.0 * self.reach / cell).round().max(2.0);
        (cell, cells * cell)
    }

    /// `three_d` (a 3D panel's config) looking at the arm.
    fn apply(&self, three_d: &mut Value) {
        let (cell, size) = self.grid();
        three_d["cameraState"]["distance"] = json!(self.distance());
        three_d["cameraState"]["target"] = json!([0.0, 0.0, 0.0]);
        three_d["cameraState"]["targetOffset"] = json!(self.target);
        three_d["layers"]["grid"]["size"] = json!(size);
        three_d["layers"]["grid"]["divisions"] = json!((size / cell).round() as u64);
        three_d["scene"]["transforms"]["axisScale"] = json!(0.15 * self.reach);
    }
}

/// The layout for an arm of `joints` joints (`nn`: the controller has a network; `paper`: the
/// arm is of the paper's family, whose layout is the shipped file), its 3D panel framed by
/// `framing`.
pub fn layout(joints: usize, nn: bool, paper: bool, framing: &Framing) -> Value {
    let shipped: Value = serde_json::from_str(LAYOUT_JSON).unwrap_or(Value::Null);
    if paper || shipped.is_null() {
        return shipped;
    }
    let mut config = serde_json::Map::new();
    let mut three_d = shipped["configById"]["3D!arm"].clone();
    three_d["topics"]["/robot_meshes"] = json!({ "visible": true });
    framing.apply(&mut three_d);
    config.insert("3D!arm".into(), three_d);
    config.insert("RosOut!log".into(), shipped["configById"]["RosOut!log"].clone());
    let template = shipped["configById"]["Plot!e"].clone();
    let plot = |title: String, paths: Vec<(String, String)>| -> Value {
        let mut p = template.clone();
        p["title"] = json!(title);
        p["foxglovePanelTitle"] = json!(title);
        p["lichtblickPanelTitle"] = json!(title);
        p["paths"] = Value::Array(
            paths.into_iter().map(|(value, label)| json!({ "value": value, "enabled": true, "timestampMethod": "receiveTime", "label": label })).collect(),
        );
        p
    };
    let joint = |k: usize, field: &str| format!("/controller/state.joint{k}.{field}");
    let mut right = Vec::new();
    for k in 1..=joints {
        let id = format!("Plot!q{k}");
        config.insert(id.clone(), plot(format!("Joint {k}: q vs q_ref"), vec![(joint(k, "q"), format!("q{k}")), (joint(k, "q_ref"), format!("q{k} ref"))]));
        right.push(id);
    }
    let all = |field: &str, name: &str| (1..=joints).map(|k| (joint(k, field), format!("{name}{k}"))).collect::<Vec<_>>();
    config.insert("Plot!e".into(), plot("Tracking error e = q - q_ref, every joint".into(), all("e", "e")));
    config.insert("Plot!s".into(), plot("Sliding variable S = e' + beta e, every joint".into(), all("s", "S")));
    config.insert("Plot!tau".into(), plot("Applied torque tau, every joint".into(), all("tau", "tau")));
    config.insert("Plot!zeta".into(), plot("Network estimate zeta_hat, every joint (rad/s^2)".into(), all("zeta_hat", "zeta_hat")));
    config.insert("Plot!tip".into(), plot("Tip Cartesian error |p(q) - p(q_ref)| (m)".into(), vec![("/controller/state.tip_error".into(), "tip error".into())]));
    let ise: Vec<(String, String)> = (0..joints).map(|j| (format!("/metrics.ise[{j}]"), format!("ISE{}", j + 1))).collect();
    config.insert("Plot!ise".into(), plot("Running ISE (rad^2 s)".into(), ise));
    right.extend(["Plot!e", "Plot!s", "Plot!tau", "Plot!zeta", "Plot!tip", "Plot!ise"].map(String::from));
    if nn {
        config.insert("Plot!norms".into(), shipped["configById"]["Plot!norms"].clone());
        right.push("Plot!norms".into());
    }
    let rows: Vec<Value> = right.chunks(2).map(|pair| if pair.len() == 2 { split(json!(pair[0]), json!(pair[1]), "row", 50.0) } else { json!(pair[0]) }).collect();
    let left = split(json!("3D!arm"), json!("RosOut!log"), "column", 75.0);
    json!({
        "configById": config,
        "globalVariables": {},
        "userNodes": {},
        "linkedGlobalVariables": [],
        "playbackConfig": shipped["playbackConfig"].clone(),
        "layout": split(left, stack(&rows), "row", 38.0),
    })
}

fn split(first: Value, second: Value, direction: &str, percent: f64) -> Value {
    json!({ "first": first, "second": second, "direction": direction, "splitPercentage": percent })
}

/// Rows stacked top to bottom with equal heights (a balanced tree of column splits).
fn stack(rows: &[Value]) -> Value {
    match rows.len() {
        0 => Value::Null,
        1 => rows[0].clone(),
        n => {
            let h = n / 2;
            split(stack(&rows[..h]), stack(&rows[h..]), "column", 100.0 * h as f64 / n as f64)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn leaves(v: &Value, out: &mut Vec<String>) {
        match v {
            Value::String(s) => out.push(s.clone()),
            Value::Object(o) => {
                leaves(&o["first"], out);
                leaves(&o["second"], out);
            }
            _ => panic!("not a mosaic node: {v}"),
        }
    }

    /// Every plot path names a field the log writes: `/controller/state.jointK.F` with F one
    /// of the schema's fields and K within the arm, `.tip_error`, or `/metrics.ise[j]`.
    fn paths_exist(l: &Value, joints: usize) {
        let mut fields: Vec<String> = crate::log::schema::CONTROLLER_JOINT_FIELDS.iter().map(|f| f.to_string()).collect();
        fields.extend(["saturated".into(), "at_limit".into()]);
        for (id, c) in l["configById"].as_object().unwrap() {
            for p in c["paths"].as_array().into_iter().flatten() {
                let v = p["value"].as_str().unwrap();
                let ok = if let Some(rest) = v.strip_prefix("/controller/state.joint") {
                    let (k, f) = rest.split_once('.').unwrap();
                    let k: usize = k.parse().unwrap();
                    (1..=joints).contains(&k) && fields.iter().any(|x| x == f)
                } else if let Some(j) = v.strip_prefix("/metrics.ise[") {
                    j.trim_end_matches(']').parse::<usize>().is_ok_and(|j| j < joints)
                } else {
                    v == "/controller/state.tip_error" || v.starts_with("/nn/state.")
                };
                assert!(ok, "{id}: {v}");
            }
        }
    }

    const FRAME: Framing = Framing { target: [0.0, 0.0, 1.0], reach: 1.0 };

    #[test]
    fn the_papers_arm_gets_the_shipped_layout_and_any_other_a_panel_per_joint() {
        let shipped = layout(2, true, true, &FRAME);
        paths_exist(&shipped, 2);
        // A two-joint arm outside the paper's family gets the generated layout (with the tip).
        let two = layout(2, true, false, &FRAME);
        assert!(two["configById"]["Plot!tip"].is_object() && two["configById"]["Plot!q2"].is_object());
        paths_exist(&two, 2);
        assert!(layout(3, false, false, &FRAME)["configById"].get("Plot!norms").is_none());
        let l = layout(7, true, false, &FRAME);
        paths_exist(&l, 7);
        let mut ids = Vec::new();
        leaves(&l["layout"], &mut ids);
        for k in 1..=7 {
            let id = format!("Plot!q{k}");
            assert!(ids.contains(&id), "{ids:?}");
            let paths = l["configById"][&id]["paths"].as_array().unwrap();
            assert_eq!(paths[0]["value"], format!("/controller/state.joint{k}.q"));
        }
        // Every panel placed has its config, and both title keys.
        for id in &ids {
            let c = &l["configById"][id];
            assert!(c.is_object(), "{id}");
            assert!(id.starts_with("3D") || id.starts_with("RosOut") || (c["foxglovePanelTitle"].is_string() && c["lichtblickPanelTitle"].is_string()), "{id}");
        }
        assert_eq!(ids.len(), 2 + 7 + 6 + 1);
        assert_eq!(l["configById"]["Plot!e"]["paths"].as_array().unwrap().len(), 7);
        assert_eq!(l["configById"]["3D!arm"]["topics"]["/robot_meshes"]["visible"], true);
    }
}
