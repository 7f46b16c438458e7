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

/// Schema of `/controller/state`.
pub fn controller_state() -> Value {
    let mut joint = numbers(CONTROLLER_JOINT_FIELDS);
    joint["saturated"] = json!({ "type": "boolean" });
    let joint = json!({ "type": "object", "properties": joint });
    json!({
        "title": "armlab.ControllerState",
        "description": "Per-joint controller signals: e = q - q_ref (rad), s = de + beta e, torques in N m, zeta in rad/s^2",
        "type": "object",
        "properties": {
            "timestamp": time_schema(),
            "controller": { "type": "string" },
            "joint1": joint.clone(),
            "joint2": joint
        },
        "required": ["timestamp", "controller", "joint1", "joint2"]
    })
}

/// Schema of `/metrics`.
pub fn metrics() -> Value {
    let pair = json!({ "type": "array", "items": { "type": "number" }, "minItems": 2, "maxItems": 2 });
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
        "description": "Network weights (row-major Wj 5x5, Wk 5x2), Frobenius norms, projection bounds and activity",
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
