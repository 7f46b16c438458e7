//! The run log: an [`Observer`] that writes one run to MCAP for Foxglove (LOGGING.md), with
//! one clock (`t0 + t`) for log time, publish time and every timestamp inside a message.
//!
//! Samples are written every `log_every` steps (scenario field; 20 = 50 Hz at dt = 1 ms by
//! default, 1 = every step); events are detected on every step. Channels: `/robot_description`
//! (the URDF text at t0, `std_msgs/msg/String` in CDR, for the 3D panel's URDF layer),
//! `/tf_static` (`foxglove.FrameTransforms`: the static `world -> base` at t0; no message when
//! the base is itself named `world`), `/tf` (one
//! transform per joint from the URDF origins and axes at the true q), `/joint_states` (`foxglove.JointStates`: true q, q',
//! applied torque), `/controller/state` (JSON: per-joint q, q_ref, e, de, s, tau, tau_cmd,
//! tau_nominal, tau_switching, zeta_hat, zeta_measured, disturbance, saturated), `/nn/state` for
//! neural controllers (JSON: flat weights, norms, bounds, whether the projection acted since the
//! previous message; 50 Hz up to 64 weights, 10 Hz for larger networks), `/metrics` (JSON:
//! running ISE, then the final measures),
//! `/reference_path` (`foxglove.SceneUpdate`: the desired tip path, once at t0), `/reference`
//! (the desired tip and the actual tip's last 4 s, at 25 Hz), and `/log` (`foxglove.Log` events: run start
//! and end, torque saturation and projection as episodes that begin and end (`events`), a joint
//! that did not follow its reference (`crate::following`, a warning at the end),
//! divergence, interruption). A `run_config` metadata record holds the resolved scenario, URDF
//! hash, crate version and the clock's epoch; the URDF and the Foxglove layout are attached,
//! at t0. Adding a channel is one `add_*_channel` call in `create` and one write in `on_step`.
//!
//! What is sent once (the URDF, the static transform, the static scene) has a topic of its own
//! ([`super::LATCHED_TOPICS`]): after a seek a viewer replays only the last message of each
//! topic before the seek time, and the live server replays these to a client that subscribes
//! late.

use super::mcap_file::{ChannelId, LogWriter};
use super::events::{Change, Episodes, DEFAULT_HOLD_S};
use super::layout::LAYOUT_JSON;
use super::scene;
use super::schema;
use crate::kinematics::Kinematics;
use crate::reference::Trajectory;
use foxglove::messages::{FrameTransforms, Log, SceneUpdate};
use crate::error::Result;
use crate::metrics::Metrics;
use crate::controller::Controller;
use crate::sim::{Observer, StepRecord};
use foxglove::messages::{JointState, JointStates};
use serde_json::json;
use std::collections::BTreeMap;
use std::path::Path;

/// At least how many steps apart the running ISE is published (100 Hz at 1 ms); every channel
/// is also at least `log_every` steps apart.
const METRICS_EVERY: usize = 10;
/// Same for `/nn/state` of a network of up to [`NN_SMALL`] weights (the paper's has 35); its
/// projection flags say whether the projection acted on any step since the previous message.
const NN_EVERY: usize = 10;
/// Same for a larger network (10 Hz at 1 ms and the default `log_every`): every arm beyond the
/// paper's two joints (70 weights at 3 joints, 330 at 7: 7 kB of JSON a message, which at
/// 50 Hz were 41% of the 7-DoF log's bytes; BENCHMARKS.md, "The log's cost").
const NN_EVERY_LARGE: usize = 100;
/// Weights up to which a network is logged at [`NN_EVERY`].
const NN_SMALL: usize = 64;
/// Same for the tip marker and trail (25 Hz at 1 ms and the default `log_every`: the whole
/// trail is in each message).
const TIP_EVERY: usize = 40;
/// The tip trail's span (s).
const TRAIL_S: f64 = 4.0;

/// The steps between messages of a topic sent at least `n` steps apart, on logged samples
/// only: the smallest multiple of `log_every` that is at least `n`.
fn period(n: usize, log_every: usize) -> usize {
    let le = log_every.max(1);
    n.div_ceil(le).max(1) * le
}

/// `{sec, nsec}` timestamp (LOGGING.md: never a u64 in JSON).
#[derive(serde::Serialize)]
struct Stamp {
    sec: u32,
    nsec: u32,
}

impl From<&foxglove::messages::Timestamp> for Stamp {
    fn from(t: &foxglove::messages::Timestamp) -> Self {
        Stamp { sec: t.sec(), nsec: t.nsec() }
    }
}

/// One joint's signals on `/controller/state` (fields: `schema::CONTROLLER_JOINT_FIELDS`).
#[derive(serde::Serialize, Clone, Copy, Default)]
struct JointSignals {
    q: f64,
    qd: f64,
    q_measured: f64,
    q_ref: f64,
    qd_ref: f64,
    e: f64,
    de: f64,
    s: f64,
    tau: f64,
    tau_cmd: f64,
    tau_nominal: f64,
    tau_switching: f64,
    zeta_hat: f64,
    zeta_measured: f64,
    disturbance: f64,
    saturated: bool,
    at_limit: bool,
}

/// `/controller/state`: `joint1` ... `jointN` and the tip's Cartesian error.
struct ControllerState<'a> {
    timestamp: Stamp,
    controller: &'a str,
    /// `joint1` .. `jointN`, made once.
    keys: &'a [String],
    joints: &'a [JointSignals],
    tip_error: f64,
}

impl serde::Serialize for ControllerState<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(self.joints.len() + 3))?;
        m.serialize_entry("timestamp", &self.timestamp)?;
        m.serialize_entry("controller", self.controller)?;
        for (i, j) in self.joints.iter().enumerate() {
            m.serialize_entry(&self.keys[i], j)?;
        }
        m.serialize_entry("tip_error", &self.tip_error)?;
        m.end()
    }
}

#[derive(serde::Serialize)]
struct NnMessage<'a> {
    timestamp: Stamp,
    controller: &'a str,
    #[serde(flatten)]
    state: &'a super::nn_state::NnState,
}

#[derive(serde::Serialize)]
struct RunningMetrics<'a> {
    timestamp: Stamp,
    r#final: bool,
    ise: &'a [f64],
}

/// Provenance written into the log's metadata.
#[derive(Debug, Clone)]
pub struct RunInfo {
    pub controller: String,
    /// The chain's joint names (the URDF's), root to tip.
    pub joint_names: Vec<String>,
    pub urdf_path: String,
    pub urdf_text: String,
    pub urdf_hash: String,
    /// The resolved scenario, as JSON.
    pub scenario_json: String,
    pub t0_ns: u64,
    /// Whether the controller has a network (then `/nn/state` is written).
    pub has_nn: bool,
    /// How many weights it has (sets the rate of `/nn/state`).
    pub nn_weights: usize,
    /// The arm's kinematics (for `/tf` and `/reference`).
    pub kinematics: Kinematics,
    /// The reference, and the run's length, for the desired tip path.
    pub reference: Trajectory,
    pub duration: f64,
    /// Steps between logged samples (1 = every step).
    pub log_every: usize,
    /// Whether the arm is of the paper's family (its log attaches the shipped layout).
    pub paper_family: bool,
    /// The arm's mesh visuals, loaded, embedded once on `/robot_meshes`.
    pub meshes: Vec<crate::mesh::LinkMesh>,
    /// The URDF the viewer's URDF layer reads on `/robot_description`: the URDF itself, or,
    /// when it has mesh visuals, the URDF without them (their files are not on the viewer's
    /// machine; the meshes come from `/robot_meshes`).
    pub viewer_urdf: String,
}

/// Writes a run to an MCAP file as it happens.
pub struct RunLogger {
    file: LogWriter,
    info: RunInfo,
    /// The joint count.
    n: usize,
    joint_states: ChannelId,
    controller_state: ChannelId,
    metrics: ChannelId,
    nn: Option<ChannelId>,
    tf: ChannelId,
    reference: ChannelId,
    events: ChannelId,
    /// Projection activity since the last `/nn/state` message (Wk, Wj).
    projected: (bool, bool),
    /// Episodes of torque saturation per joint, and of projection per matrix (Wk, Wj).
    saturation: Vec<Episodes>,
    /// Episodes of a joint at (or past) a position limit.
    at_limit: Vec<Episodes>,
    projection: [Episodes; 2],
    ise: Vec<f64>,
    /// The per-joint signals of `/controller/state`, overwritten at each sample.
    signals: Vec<JointSignals>,
    dt: f64,
    last_t: f64,
    /// Steps between messages of `/nn/state`, of the tip marker and trail, and of `/metrics`
    /// (multiples of `log_every`, see [`period`]).
    nn_every: usize,
    tip_every: usize,
    metrics_every: usize,
    /// Points kept in the tip trail ([`TRAIL_S`] at `tip_every`).
    trail_points: usize,
    /// The sampled messages, built once and overwritten at each sample (their strings and
    /// vectors are kept, and the tip trail lives in `tip_msg`: the per-sample path allocates
    /// nothing).
    js: JointStates,
    tf_msg: FrameTransforms,
    tip_msg: SceneUpdate,
    nn_msg: super::nn_state::NnState,
    keys: Vec<String>,
}

impl RunLogger {
    /// Starts a run's log on `file` (an MCAP, a live server, or both) with its header records.
    pub fn create(mut file: LogWriter, info: RunInfo, dt: f64) -> Result<Self> {
        let n = info.joint_names.len();
        let joint_states = file.add_proto_channel::<JointStates>("/joint_states")?;
        let controller_state =
            file.add_json_channel("/controller/state", "armlab.ControllerState", &schema::controller_state(n))?;
        let metrics = file.add_json_channel("/metrics", "armlab.Metrics", &schema::metrics(n))?;
        let tf_static = file.add_proto_channel::<FrameTransforms>("/tf_static")?;
        let tf = file.add_proto_channel::<FrameTransforms>("/tf")?;
        let reference_path = file.add_proto_channel::<SceneUpdate>("/reference_path")?;
        let reference = file.add_proto_channel::<SceneUpdate>("/reference")?;
        let events = file.add_proto_channel::<Log>("/log")?;
        let description = file.add_raw_channel(
            "/robot_description",
            "std_msgs/msg/String",
            "ros2msg",
            scene::STRING_MSG_DEF.as_bytes(),
            "cdr",
        )?;
        let meshes = if info.meshes.is_empty() { None } else { Some(file.add_proto_channel::<SceneUpdate>("/robot_meshes")?) };
        let nn = if info.has_nn {
            Some(file.add_json_channel("/nn/state", "armlab.NnState", &schema::nn_state())?)
        } else {
            None
        };

        let mut meta = BTreeMap::new();
        meta.insert("controller".into(), info.controller.clone());
        meta.insert("urdf".into(), info.urdf_path.clone());
        meta.insert("urdf_sha256".into(), info.urdf_hash.clone());
        meta.insert("armlab_version".into(), env!("CARGO_PKG_VERSION").into());
        meta.insert("t0_ns".into(), info.t0_ns.to_string());
        meta.insert("scenario".into(), info.scenario_json.clone());
        file.write_metadata("run_config", meta)?;
        let urdf_name = Path::new(&info.urdf_path)
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "robot.urdf".into());
        // Attachments at t0 (sim time 0); the file sink writes them and the metadata after the
        // last message.
        file.attach(&urdf_name, "application/xml", 0.0, info.urdf_text.as_bytes())?;
        // Two joints: the shipped file, byte for byte.
        let layout = if info.paper_family { LAYOUT_JSON.to_string() } else { serde_json::to_string_pretty(&super::layout::layout(n, info.has_nn, false, &super::layout::Framing::of(&info.kinematics, info.reference.center().as_slice()))).unwrap_or_default() };
        file.attach("armlab-layout.json", "application/json", 0.0, layout.as_bytes())?;

        let t0 = file.timestamp(0.0);
        file.write_bytes(description, 0.0, &scene::cdr_string(&info.viewer_urdf))?;
        if let Some(ch) = meshes {
            file.write_proto(ch, 0.0, &scene::mesh_scene(t0, &info.meshes))?;
        }
        if let Some(world) = scene::world_transform(t0, &info.kinematics) {
            file.write_proto(tf_static, 0.0, &world)?;
        }
        file.write_proto(reference_path, 0.0, &scene::reference_path(t0, &info.kinematics, &info.reference, info.duration))?;

        // The periods of the slower topics, and the sampled messages, built once.
        let le = info.log_every;
        let tip_every = period(TIP_EVERY, le);
        let trail_points = ((TRAIL_S / (tip_every as f64 * dt)).round() as usize).clamp(2, 10_000);
        let js = JointStates {
            timestamp: Some(t0),
            joints: info
                .joint_names
                .iter()
                .map(|n| JointState { name: n.clone(), position: Some(0.0), velocity: Some(0.0), acceleration: None, effort: Some(0.0) })
                .collect(),
        };
        let tf_msg = scene::joint_transforms(t0, &info.kinematics, info.reference.center().as_slice());
        let mut tip_msg = scene::tip_update(t0, &info.kinematics, &nalgebra::Vector3::zeros(), &[]);
        // The trail lives in its message, with room for all its points from the start.
        if let Some(line) = tip_msg.entities.get_mut(1).and_then(|e| e.lines.first_mut()) {
            line.points.reserve(trail_points);
        }
        let mut logger = RunLogger {
            nn_every: period(if info.nn_weights <= NN_SMALL { NN_EVERY } else { NN_EVERY_LARGE }, le),
            tip_every,
            metrics_every: period(METRICS_EVERY, le),
            trail_points,
            js,
            tf_msg,
            tip_msg,
            nn_msg: super::nn_state::NnState::default(),
            keys: (0..n).map(schema::joint_key).collect(),
            n,
            file,
            info,
            joint_states,
            controller_state,
            metrics,
            nn,
            tf,
            reference,
            events,
            projected: (false, false),
            saturation: vec![Episodes::new(DEFAULT_HOLD_S); n],
            at_limit: vec![Episodes::new(DEFAULT_HOLD_S); n],
            projection: [Episodes::new(DEFAULT_HOLD_S); 2],
            ise: vec![0.0; n],
            signals: vec![JointSignals::default(); n],
            dt,
            last_t: 0.0,
        };
        let msg = format!("{} on {} started", logger.info.controller, logger.info.urdf_path);
        logger.event(0.0, foxglove::messages::log::Level::Info, &msg)?;
        Ok(logger)
    }

    /// Writes a `/log` event at sim time `t`.
    fn event(&mut self, t: f64, level: foxglove::messages::log::Level, message: &str) -> Result<()> {
        let msg = Log {
            timestamp: Some(self.file.timestamp(t)),
            level: level as i32,
            message: message.to_string(),
            name: "armlab".into(),
            file: String::new(),
            line: 0,
        };
        self.file.write_proto(self.events, t, &msg)
    }

    /// Writes the final measures and closes the file; each of `warnings` (e.g. a joint that did
    /// not follow its reference, `crate::following`) is a `/log` event of level warning at the
    /// end.
    pub fn finish(mut self, metrics: Option<&Metrics>, failure: Option<&str>, warnings: &[String]) -> Result<()> {
        use foxglove::messages::log::Level;
        // Episodes still open: on at the last step, or ended less than the hold before it.
        let last = self.last_t;
        for j in 0..self.n {
            if let Some(c) = self.saturation[j].close() {
                let msg = saturation_message(j, c, None, on_at(c, last, self.dt));
                self.event(last, Level::Info, &msg)?;
            }
            if let Some(c) = self.at_limit[j].close() {
                let msg = limit_message(&self.info.joint_names[j], c, None, on_at(c, last, self.dt));
                self.event(last, Level::Info, &msg)?;
            }
        }
        for k in 0..2 {
            if let Some(c) = self.projection[k].close() {
                let msg = projection_message(k, c, None, on_at(c, last, self.dt));
                self.event(last, Level::Info, &msg)?;
            }
        }
        for w in warnings {
            self.event(self.last_t, Level::Warning, w)?;
        }
        match failure {
            Some(f) => self.event(self.last_t, Level::Error, &format!("run stopped: {f}"))?,
            None => self.event(self.last_t, Level::Info, "run finished")?,
        }
        let stamp = self.file.timestamp(self.last_t);
        let mut msg = json!({
            "timestamp": schema::stamp_json(&stamp),
            "final": true,
            "ise": self.ise.as_slice(),
            "status": if failure.is_some() { "failed" } else { "ok" },
            "failure": failure.unwrap_or(""),
        });
        // Absent rather than null: a viewer rejects a schema with a union type.
        if let Some(m) = metrics {
            msg["summary"] = serde_json::to_value(m).map_err(|e| crate::error::Error::Log { path: self.file.label().to_path_buf(), reason: e.to_string() })?;
        }
        self.file.write_json(self.metrics, self.last_t, &msg)?;
        self.file.finish()
    }
}

/// Whether an episode closed at the end of the run was still on at its last step `last`.
fn on_at(c: Change, last: f64, dt: f64) -> bool {
    matches!(c, Change::Ended { until, .. } if until >= last - 0.5 * dt)
}

/// The `/log` text of a saturation episode's change; `command` is (commanded, applied) torque.
fn saturation_message(j: usize, c: Change, command: Option<(f64, f64)>, at_end: bool) -> String {
    match (c, command) {
        (Change::Began, Some((cmd, applied))) => {
            format!("joint {} torque saturation begins: command {cmd:.2} N m clipped to {applied:.2} N m", j + 1)
        }
        (Change::Began, None) => format!("joint {} torque saturation begins", j + 1),
        (Change::Ended { since, until, duty }, _) => format!(
            "joint {} torque saturation {}: {:.3} s from t = {since:.3} s to {until:.3} s, saturated on {:.0}% of those steps",
            j + 1,
            if at_end { "still on at the end of the run" } else { "ends" },
            until - since,
            100.0 * duty
        ),
    }
}

/// The `/log` text of a position-limit episode's change of joint `name`; `q` is its position
/// when it began.
fn limit_message(name: &str, c: Change, q: Option<f64>, at_end: bool) -> String {
    match (c, q) {
        (Change::Began, Some(q)) => format!("joint '{name}' at its position limit: q = {q:.4}"),
        (Change::Began, None) => format!("joint '{name}' at its position limit"),
        (Change::Ended { since, until, duty }, _) => format!(
            "joint '{name}' position limit {}: {:.3} s from t = {since:.3} s to {until:.3} s, at the limit on {:.0}% of those steps",
            if at_end { "still reached at the end of the run" } else { "left" },
            until - since,
            100.0 * duty
        ),
    }
}

/// The `/log` text of a projection episode's change; `norms` is (|Wk|, |Wj|).
fn projection_message(k: usize, c: Change, norms: Option<(f64, f64)>, at_end: bool) -> String {
    let name = ["Wk (bound MB)", "Wj (bound MB2)"][k];
    match (c, norms) {
        (Change::Began, Some((wk, wj))) => format!("projection engaged on {name}: |Wk| = {wk:.3}, |Wj| = {wj:.3}"),
        (Change::Began, None) => format!("projection engaged on {name}"),
        (Change::Ended { since, until, duty }, _) => format!(
            "projection on {name} {}: {:.3} s from t = {since:.3} s to {until:.3} s, acting on {:.0}% of those steps",
            if at_end { "still engaged at the end of the run" } else { "released" },
            until - since,
            100.0 * duty
        ),
    }
}

impl Observer for RunLogger {
    /// Only the logged samples carry the measured gap.
    fn wants_gap(&self, step: usize) -> bool {
        step.is_multiple_of(self.info.log_every)
    }

    fn on_step(&mut self, r: &StepRecord, controller: &dyn Controller) -> Result<()> {
        use foxglove::messages::log::Level;
        let t = r.t;
        self.last_t = t;
        for i in 0..self.n {
            let e = r.error_of(i);
            self.ise[i] += e * e * self.dt;
        }

        // Events are checked every step, as episodes; samples are written every `log_every` steps.
        for j in 0..self.n {
            if let Some(c) = self.saturation[j].update(t, r.saturated[j]) {
                let msg = saturation_message(j, c, Some((r.out.tau[j], r.tau[j])), false);
                let level = if c == Change::Began { Level::Warning } else { Level::Info };
                self.event(t, level, &msg)?;
            }
            if let Some(c) = self.at_limit[j].update(t, r.at_limit[j]) {
                let msg = limit_message(&self.info.joint_names[j], c, Some(r.truth.q[j]), false);
                let level = if c == Change::Began { Level::Warning } else { Level::Info };
                self.event(t, level, &msg)?;
            }
        }
        let view = controller.network();
        if let Some(((wk, wj), net)) = view.and_then(|v| v.adaptive.map(|a| (a.projecting, v.net))).filter(|_| self.nn.is_some()) {
            for (k, now) in [wk, wj].into_iter().enumerate() {
                if let Some(c) = self.projection[k].update(t, now) {
                    let norms = Some((net.wk.norm(), net.wj.norm()));
                    let msg = projection_message(k, c, norms, false);
                    self.event(t, Level::Info, &msg)?;
                }
            }
            self.projected.0 |= wk;
            self.projected.1 |= wj;
        }

        let log_every = self.info.log_every;
        if !r.step.is_multiple_of(log_every) {
            return Ok(());
        }
        let stamp = self.file.timestamp(t);
        self.js.timestamp = Some(stamp);
        for (i, j) in self.js.joints.iter_mut().enumerate() {
            j.position = Some(r.truth.q[i]);
            j.velocity = Some(r.truth.qd[i]);
            j.effort = Some(r.tau[i]);
        }
        self.file.write_proto(self.joint_states, t, &self.js)?;
        scene::update_joint_transforms(&mut self.tf_msg, stamp, &self.info.kinematics, r.truth.q.as_slice());
        self.file.write_proto(self.tf, t, &self.tf_msg)?;

        // The tip and the desired tip, once per sample: for the trail and for the error.
        let (tip, tip_ref) = (self.info.kinematics.tip(r.truth.q.as_slice()), self.info.kinematics.tip(r.reference.q.as_slice()));
        if r.step.is_multiple_of(self.tip_every) {
            scene::update_tip(&mut self.tip_msg, stamp, &tip_ref, &tip, self.trail_points);
            self.file.write_proto(self.reference, t, &self.tip_msg)?;
        }

        let joint = |i: usize| JointSignals {
            q: r.truth.q[i],
            qd: r.truth.qd[i],
            q_measured: r.measured.q[i],
            q_ref: r.reference.q[i],
            qd_ref: r.reference.qd[i],
            e: r.error_of(i),
            de: r.out.de[i],
            s: r.out.s[i],
            tau: r.tau[i],
            tau_cmd: r.out.tau[i],
            tau_nominal: r.out.tau_nominal[i],
            tau_switching: r.out.tau_switching[i],
            zeta_hat: r.out.zeta_hat[i],
            zeta_measured: r.zeta_measured[i],
            disturbance: r.disturbance[i],
            saturated: r.saturated[i],
            at_limit: r.at_limit[i],
        };
        for (i, sig) in self.signals.iter_mut().enumerate() {
            *sig = joint(i);
        }
        let msg = ControllerState {
            timestamp: Stamp::from(&stamp),
            controller: &self.info.controller,
            keys: &self.keys,
            joints: &self.signals,
            tip_error: (tip - tip_ref).norm(),
        };
        self.file.write_json(self.controller_state, t, &msg)?;

        let nn = self.nn.filter(|_| r.step.is_multiple_of(self.nn_every));
        if let (Some(ch), Some(view)) = (nn, controller.network()) {
            self.nn_msg.fill(view);
            self.nn_msg.wk_projecting = self.projected.0;
            self.nn_msg.wj_projecting = self.projected.1;
            self.projected = (false, false);
            let msg = NnMessage {
                timestamp: Stamp::from(&stamp),
                controller: &self.info.controller,
                state: &self.nn_msg,
            };
            self.file.write_json(ch, t, &msg)?;
        }

        if r.step.is_multiple_of(self.metrics_every) {
            let msg = RunningMetrics {
                timestamp: Stamp::from(&stamp),
                r#final: false,
                ise: &self.ise,
            };
            self.file.write_json(self.metrics, t, &msg)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_episode_closed_at_the_end_says_still_on_only_if_it_was_on_at_the_last_step() {
        let (dt, last) = (1e-3, 19.999);
        let on = Change::Ended { since: 19.0, until: 19.999, duty: 0.5 };
        let off = Change::Ended { since: 19.0, until: 19.7, duty: 0.5 };
        assert!(on_at(on, last, dt) && !on_at(off, last, dt));
        assert!(saturation_message(0, on, None, on_at(on, last, dt)).contains("still on at the end of the run"));
        let m = saturation_message(1, off, None, on_at(off, last, dt));
        assert!(m.starts_with("joint 2 torque saturation ends: 0.700 s from t = 19.000 s to 19.700 s"), "{m}");
        assert!(projection_message(0, off, None, false).contains("Wk (bound MB) released: 0.700 s"));
        assert!(projection_message(1, on, None, true).contains("Wj (bound MB2) still engaged"));
    }
}
