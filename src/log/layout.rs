//! The Foxglove layout of a run (LOGGING.md), attached to its log: the shipped
//! `foxglove/armlab-layout.json` for the paper's two-link family, and for any other arm a
//! layout built from the same panels: the 3D arm (its meshes from `/robot_meshes` too) and the
//! event log on the left; on the right one plot per joint of q against q_ref, in two columns so
//! that seven stay readable, then the tracking errors, the sliding variables, the torques, the
//! network's estimates, the tip's Cartesian error, the running ISE (and the network's weight
//! norms for a neural controller).

use serde_json::{json, Value};

/// The shipped Foxglove layout, attached to every log.
pub const LAYOUT_JSON: &str = include_str!("../../foxglove/armlab-layout.json");

/// The layout for an arm of `joints` joints (`nn`: the controller has a network; `paper`: the
/// arm is of the paper's family, whose layout is the shipped file).
pub fn layout(joints: usize, nn: bool, paper: bool) -> Value {
    let shipped: Value = serde_json::from_str(LAYOUT_JSON).unwrap_or(Value::Null);
    if paper || shipped.is_null() {
        return shipped;
    }
    let mut config = serde_json::Map::new();
    let mut three_d = shipped["configById"]["3D!arm"].clone();
    three_d["topics"]["/robot_meshes"] = json!({ "visible": true });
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

    #[test]
    fn the_papers_arm_gets_the_shipped_layout_and_any_other_a_panel_per_joint() {
        let shipped = layout(2, true, true);
        paths_exist(&shipped, 2);
        // A two-joint arm outside the paper's family gets the generated layout (with the tip).
        let two = layout(2, true, false);
        assert!(two["configById"]["Plot!tip"].is_object() && two["configById"]["Plot!q2"].is_object());
        paths_exist(&two, 2);
        assert!(layout(3, false, false)["configById"].get("Plot!norms").is_none());
        let l = layout(7, true, false);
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
