//! JSON schemas of armlab's JSON channels, and the `{sec, nsec}` timestamp form (never a u64:
//! JavaScript loses precision beyond 2^53).
//!
//! One `type` per field, never a union such as `["number", "null"]`: Foxglove-compatible
//! viewers reject the whole topic for it ("Unsupported type"). A field that may be absent is
//! omitted from the message instead (LOGGING.md).

use serde_json::{json, Value};

/// A foxglove timestamp as JSON `{sec, nsec}`.
pub fn stamp_json(t: &foxglove::messages::Timestamp) -> Value {
    json!({ "sec": t.sec(), "nsec": t.nsec() })
}

fn time_schema() -> Value {
    json!({
        "type": "object",
        "properties": { "sec": { "type": "integer" }, "nsec": { "type": "integer" } },
        "required": ["sec", "nsec"]
    })
}

fn numbers(names: &[&str]) -> Value {
    let props: serde_json::Map<String, Value> =
        names.iter().map(|n| (n.to_string(), json!({ "type": "number" }))).collect();
    Value::Object(props)
}

/// Per-joint fields of `/controller/state`.
pub const CONTROLLER_JOINT_FIELDS: &[&str] = &[
    "q", "qd", "q_measured", "q_ref", "qd_ref", "e", "de", "s", "tau", "tau_cmd", "tau_nominal",
    "tau_switching", "zeta_hat", "zeta_measured", "disturbance",
];

/// The key of joint `i` (0-based) in `/controller/state`: `joint1`, `joint2`, ...
pub fn joint_key(i: usize) -> String {
    format!("joint{}", i + 1)
}

/// Schema of `/controller/state` for `joints` joints (`joint1` ... `jointN`).
pub fn controller_state(joints: usize) -> Value {
    let mut joint = numbers(CONTROLLER_JOINT_FIELDS);
    joint["saturated"] = json!({ "type": "boolean" });
    joint["at_limit"] = json!({ "type": "boolean" });
    let joint = json!({ "type": "object", "properties": joint });
    let mut props = serde_json::Map::new();
    props.insert("timestamp".into(), time_schema());
    props.insert("controller".into(), json!({ "type": "string" }));
    let mut required = vec![json!("timestamp"), json!("controller")];
    for i in 0..joints {
        props.insert(joint_key(i), joint.clone());
        required.push(json!(joint_key(i)));
    }
    json!({
        "title": "armlab.ControllerState",
        "description": "Per-joint controller signals: e = q - q_ref (rad or m), s = de + beta e, torques in N m (N), zeta in rad/s^2; tip_error: the tip's Cartesian distance from the desired tip (m)",
        "type": "object",
        "properties": Value::Object({
            let mut p = props;
            p.insert("tip_error".into(), json!({ "type": "number" }));
            p
        }),
        "required": required
    })
}

/// Schema of `/metrics` for `joints` joints.
pub fn metrics(joints: usize) -> Value {
    let pair = json!({ "type": "array", "items": { "type": "number" }, "minItems": joints, "maxItems": joints });
    json!({
        "title": "armlab.Metrics",
        "description": "Running ISE per joint (rad^2 s); the last message (final = true) carries the run's measures",
        "type": "object",
        "properties": {
            "timestamp": time_schema(),
            "final": { "type": "boolean" },
            "ise": pair,
            "status": { "type": "string" },
            "failure": { "type": "string" },
            "summary": { "type": "object", "description": "the run's measures (the partial run's, when it failed); omitted, never null, when there are none" }
        },
        "required": ["timestamp", "final", "ise"]
    })
}

/// Schema of `/nn/state`.
pub fn nn_state() -> Value {
    let arr = json!({ "type": "array", "items": { "type": "number" } });
    json!({
        "title": "armlab.NnState",
        "description": "Network weights (row-major Wj (2N+1)xH, Wk HxN; 5x5 and 5x2 on the paper arm), Frobenius norms, projection bounds and activity",
        "type": "object",
        "properties": {
            "timestamp": time_schema(),
            "controller": { "type": "string" },
            "wj": arr.clone(),
            "wk": arr,
            "wj_norm": { "type": "number" },
            "wk_norm": { "type": "number" },
            "wj_bound": { "type": "number", "description": "MB2; absent for a frozen network" },
            "wk_bound": { "type": "number", "description": "MB; absent for a frozen network" },
            "wj_projecting": { "type": "boolean" },
            "wk_projecting": { "type": "boolean" }
        },
        "required": ["timestamp", "wj", "wk", "wj_norm", "wk_norm"]
    })
}
