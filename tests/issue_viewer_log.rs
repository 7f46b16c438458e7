//! Regression: the logs opened broken in a real Foxglove-compatible viewer (Lichtblick 1.28.1).
//!
//! What broke: metadata and attachments written between the channels and the first message
//! closed an MCAP chunk with no messages, indexed at time 0, so the viewer's timeline started in
//! 1970 (no preloading, empty plots and 3D); `["object","null"]` / `["number","null"]` schema
//! types made the viewer drop `/metrics` and `/nn/state`; the static `world -> base_link`
//! transform and the desired tip path were one-off messages on streaming topics, lost after a
//! seek; panel titles used keys neither viewer reads; `armlab run` overwrote the comparison's
//! logs at its default path; a live client that subscribed late never got the URDF or the static
//! transform; `/log` was flooded with projection toggles; the live topics streamed at every
//! logged sample; one Ctrl-C did not end a finished live run.

mod common;
use common::scratch::Scratch;
#[allow(unused_imports)]
use common::CappedOutput;
use armlab::controller::Network;
use armlab::log::events::DEFAULT_HOLD_S;
use armlab::run::{LogOptions, Setup};
use armlab::execute::run;
use armlab::scenario::{ControllerKind, Scenario};
use common::urdf_path;
use foxglove::messages::{FrameTransforms, Log, SceneUpdate};
use foxglove::Decode;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn tmp(name: &str) -> Scratch {
    Scratch::new(&format!("viewer-{name}"))
}

/// A logged run of `controller` (a network with random weights for the neural ones), and the
/// scratch folder that holds its log.
fn logged(controller: ControllerKind, duration: f64, name: &str) -> (PathBuf, Scenario, Scratch) {
    let dir = tmp(name);
    let path = dir.join("run.mcap");
    let s = Scenario { duration, controller, ..Scenario::default() };
    let net = Network::random(2, 3, 0.5, 1.0, s.training.hidden_for(2)).unwrap();
    let driver = if controller.needs_weights() { armlab::execute::Driver::Network(&net) } else { armlab::execute::Driver::BuiltIn };
    armlab::execute::execute(&Setup::from_scenario(&s).unwrap(), driver, &LogOptions { mcap: Some(path.clone()), force: true, ..Default::default() }).unwrap();
    (path, s, dir)
}

fn summary(path: &Path) -> mcap::Summary {
    let bytes = std::fs::read(path).unwrap();
    mcap::Summary::read(&bytes).unwrap().expect("summary")
}

fn messages(path: &Path) -> Vec<mcap::Message<'static>> {
    armlab::log::read::read_validated(path).expect("CRC-checked read")
}

#[test]
fn chunks_statistics_and_attachments_lie_within_the_run() {
    let (path, s, _dir) = logged(ControllerKind::Annsmc, 1.0, "chunks");
    let t0 = armlab::log::DEFAULT_T0_NS;
    let end = t0 + (s.duration * 1e9) as u64;
    let sum = summary(&path);
    assert!(!sum.chunk_indexes.is_empty());
    for c in &sum.chunk_indexes {
        assert!(
            (t0..=end).contains(&c.message_start_time) && (t0..=end).contains(&c.message_end_time),
            "chunk at offset {} indexed {}..{} ns, outside the run {t0}..{end}",
            c.chunk_start_offset,
            c.message_start_time,
            c.message_end_time
        );
    }
    let stats = sum.stats.expect("statistics");
    assert_eq!(stats.message_start_time, t0, "the summary's statistics start at t0");
    assert_eq!(stats.message_end_time, t0 + ((s.duration - s.dt) * 1e9).round() as u64);
    assert_eq!(sum.attachment_indexes.len(), 2, "the URDF and the layout");
    for a in &sum.attachment_indexes {
        assert_eq!((a.log_time, a.create_time), (t0, t0), "attachment {} at log time {}", a.name, a.log_time);
    }
    assert_eq!(sum.metadata_indexes.len(), 1, "run_config");
}

/// Every `type` in a JSON schema, nested ones included, with where it is.
fn types(v: &serde_json::Value, at: &str, out: &mut Vec<(String, serde_json::Value)>) {
    match v {
        serde_json::Value::Object(o) => {
            for (k, x) in o {
                if k == "type" {
                    out.push((at.to_string(), x.clone()));
                }
                types(x, &format!("{at}.{k}"), out);
            }
        }
        serde_json::Value::Array(a) => a.iter().enumerate().for_each(|(i, x)| types(x, &format!("{at}[{i}]"), out)),
        _ => {}
    }
}

#[test]
fn no_json_schema_has_a_union_type() {
    for (kind, name) in [(ControllerKind::Annsmc, "schema-annsmc"), (ControllerKind::Nnsmc, "schema-nnsmc"), (ControllerKind::Smc, "schema-smc")] {
        let (path, _, _dir) = logged(kind, 0.2, name);
        let sum = summary(&path);
        let mut json_channels = 0;
        for ch in sum.channels.values() {
            let schema = ch.schema.as_ref().expect("schema");
            if schema.encoding != "jsonschema" {
                continue;
            }
            json_channels += 1;
            let v: serde_json::Value = serde_json::from_slice(&schema.data).unwrap();
            let mut found = Vec::new();
            types(&v, &ch.topic, &mut found);
            assert!(found.len() >= 5, "{}: {found:?}", ch.topic);
            for (at, t) in found {
                assert!(t.is_string(), "{at}: type {t} is not a single type");
            }
        }
        // /controller/state and /metrics always; /nn/state for the neural controllers.
        assert_eq!(json_channels, if kind == ControllerKind::Smc { 2 } else { 3 }, "{kind:?}");
    }
}

#[test]
fn static_transforms_and_scene_have_their_own_topics() {
    let (path, _, _dir) = logged(ControllerKind::Smc, 0.5, "static");
    let msgs = messages(&path);
    let on = |topic: &str| msgs.iter().filter(|m| m.channel.topic == topic).collect::<Vec<_>>();
    let statics = on("/tf_static");
    assert!(!statics.is_empty(), "no /tf_static message");
    let mut world = 0;
    for m in &statics {
        for t in FrameTransforms::decode(&m.data[..]).unwrap().transforms {
            assert_eq!((t.parent_frame_id.as_str(), t.child_frame_id.as_str()), ("world", "base_link"));
            world += 1;
        }
    }
    assert_eq!(world, 1);
    // The streaming /tf carries the joints only.
    for m in on("/tf") {
        for t in FrameTransforms::decode(&m.data[..]).unwrap().transforms {
            assert_ne!(t.parent_frame_id, "world", "a static transform on /tf");
        }
    }
    let path_msgs = on("/reference_path");
    assert_eq!(path_msgs.len(), 1, "the static scene is sent once");
    let su = SceneUpdate::decode(&path_msgs[0].data[..]).unwrap();
    assert_eq!(su.entities.len(), 1);
    assert_eq!(su.entities[0].id, "reference_path");
    assert!(su.entities[0].lines[0].points.len() > 100);
    // ... and the streaming /reference never carries it.
    let streaming = on("/reference");
    assert!(streaming.len() > 10);
    for m in streaming {
        let su = SceneUpdate::decode(&m.data[..]).unwrap();
        assert!(su.entities.iter().all(|e| e.id != "reference_path"));
    }
}

#[test]
fn every_layout_panel_has_a_title_both_viewers_read() {
    let v: serde_json::Value = serde_json::from_str(armlab::log::LAYOUT_JSON).unwrap();
    let panels = v["configById"].as_object().unwrap();
    assert!(panels.len() >= 10, "{}", panels.len());
    for (id, cfg) in panels {
        let fox = cfg["foxglovePanelTitle"].as_str().unwrap_or_else(|| panic!("{id}: no foxglovePanelTitle"));
        let lb = cfg["lichtblickPanelTitle"].as_str().unwrap_or_else(|| panic!("{id}: no lichtblickPanelTitle"));
        assert!(!fox.trim().is_empty() && fox == lb, "{id}: {fox:?} vs {lb:?}");
    }
    // The 3D panel shows the static scene topic.
    assert_eq!(v["configById"]["3D!arm"]["topics"]["/reference_path"]["visible"], true);
}

fn armlab(dir: &Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_armlab")).current_dir(dir).args(args).stdin(Stdio::null()).output_capped()
}

#[test]
fn run_does_not_overwrite_the_default_log_without_force() {
    let dir = tmp("default-path");
    std::fs::create_dir_all(dir.join("runs")).unwrap();
    let urdf = urdf_path("two_link.urdf");
    let urdf = urdf.to_str().unwrap();
    let existing = dir.join("runs/smc-seed1.mcap");
    std::fs::write(&existing, b"the comparison's log").unwrap();
    let out = armlab(&dir, &["run", "--urdf", urdf, "--controller", "smc", "--duration", "0.2", "--seed", "1"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("runs/smc-seed1.mcap") && err.contains("--force"), "{err}");
    assert_eq!(std::fs::read(&existing).unwrap(), b"the comparison's log", "the existing file was touched");
    // With --force it is replaced by a real log.
    let out = armlab(&dir, &["run", "--urdf", urdf, "--controller", "smc", "--duration", "0.2", "--seed", "1", "--force"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(!messages(&existing).is_empty());
    // A path that does not exist yet is written without --force.
    let out = armlab(&dir, &["run", "--urdf", urdf, "--controller", "smc", "--duration", "0.2", "--seed", "2"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(dir.join("runs/smc-seed2.mcap").is_file());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn projection_active_most_of_the_time_gives_a_bounded_number_of_events() {
    // The literal reading's printed bounds (MB = 1.35, MB2 = 2) against random weights of norm
    // ~3: the projection acts on most steps, and used to log an event at every toggle (841
    // projection events in this 10 s run).
    let duration = 10.0;
    let (path, _, _dir) = logged(ControllerKind::AnnsmcLiteral, duration, "events");
    let msgs = messages(&path);
    let nn: Vec<serde_json::Value> =
        msgs.iter().filter(|m| m.channel.topic == "/nn/state").map(|m| serde_json::from_slice(&m.data).unwrap()).collect();
    let active = nn.iter().filter(|v| v["wk_projecting"] == true || v["wj_projecting"] == true).count();
    assert!(active * 2 > nn.len(), "precondition: projection active in {active} of {} /nn/state messages", nn.len());
    let events: Vec<String> = msgs.iter().filter(|m| m.channel.topic == "/log").map(|m| Log::decode(&m.data[..]).unwrap().message).collect();
    let projection = events.iter().filter(|e| e.contains("projection")).count();
    // Each condition (Wk, Wj, two saturations) opens at most duration / hold + 1 episodes, two
    // events each, plus start and end; what this run gives is far below that.
    let ceiling = 2 + 4 * 2 * ((duration / DEFAULT_HOLD_S) as usize + 1);
    println!("{} events ({projection} on projection), ceiling {ceiling}: {events:#?}", events.len());
    assert!(events.len() <= ceiling, "{} events", events.len());
    // Two matrices, two events per episode, at most duration / hold + 1 episodes each.
    let projection_ceiling = 2 * 2 * ((duration / DEFAULT_HOLD_S) as usize + 1);
    assert!(projection <= projection_ceiling, "{projection} projection events in {duration} s: {events:#?}");
    assert!(projection >= 2, "the projection episodes are reported");
    // An episode reports its start and its end (or that it is still on at the end).
    let began = events.iter().filter(|e| e.contains("projection engaged")).count();
    let ended = events.iter().filter(|e| e.contains("projection on") && (e.contains("released") || e.contains("still engaged"))).count();
    assert_eq!(began, ended, "{events:#?}");
}

#[test]
fn torque_saturation_is_reported_as_episodes() {
    // The paper's arm with a 6 N m effort limit: gravity alone needs ~22 N m at the shoulder,
    // so joint 1 saturates for most of the run (measured: 63% of the steps, in two episodes).
    let text = common::paper_text().replace("effort=\"100\"", "effort=\"6\"");
    let dir = tmp("saturation");
    let urdf = dir.join("low_effort.urdf");
    std::fs::write(&urdf, text).unwrap();
    let path = dir.join("run.mcap");
    let duration = 5.0;
    let s = Scenario { duration, controller: ControllerKind::Smc, urdf, ..Scenario::default() };
    let setup = armlab::run::Setup::from_scenario(&s).unwrap();
    assert!(setup.arm.is_paper_family(), "precondition: still the paper's family");
    let out = armlab::execute::execute(&setup, armlab::execute::Driver::BuiltIn, &LogOptions { mcap: Some(path.clone()), force: true, ..Default::default() }).unwrap();
    assert!(out.report.metrics.saturated_fraction[0] > 0.5, "precondition: {:?}", out.report.metrics.saturated_fraction);
    let events: Vec<(i32, String)> = messages(&path)
        .iter()
        .filter(|m| m.channel.topic == "/log")
        .map(|m| Log::decode(&m.data[..]).unwrap())
        .map(|l| (l.level, l.message))
        .collect();
    let sat: Vec<&(i32, String)> = events.iter().filter(|(_, m)| m.contains("torque saturation")).collect();
    let begins: Vec<_> = sat.iter().filter(|(_, m)| m.contains("begins")).collect();
    let ends: Vec<_> = sat.iter().filter(|(_, m)| m.contains(" ends:") || m.contains("still on at the end")).collect();
    println!("{events:#?}");
    assert!(!begins.is_empty() && begins.len() == ends.len(), "{sat:#?}");
    assert_eq!(begins.len() + ends.len(), sat.len());
    use foxglove::messages::log::Level;
    assert!(begins.iter().all(|(l, m)| *l == Level::Warning as i32 && (m.contains("clipped to 6.00 N m") || m.contains("clipped to -6.00 N m"))), "{begins:#?}");
    assert!(ends.iter().all(|(l, _)| *l == Level::Info as i32), "{ends:#?}");
    // Two joints, at most duration / hold + 1 episodes each.
    assert!(sat.len() <= 2 * 2 * ((duration / DEFAULT_HOLD_S) as usize + 1), "{sat:#?}");
}

#[cfg(feature = "live")]
mod live {
    use super::*;
    use armlab::log::live::LiveServer;
    use armlab::log::LiveTarget;
    use std::collections::BTreeMap;
    use std::sync::Arc;
    use tungstenite::Message;

    /// What a client that subscribes to every channel receives: messages per topic, and the
    /// payloads of the latched topics.
    #[derive(Default, Debug)]
    struct Received {
        count: BTreeMap<String, usize>,
        payloads: BTreeMap<String, Vec<u8>>,
        /// The `/log` texts, in order.
        events: Vec<String>,
        /// Read until `common::WAIT_CAP` without `enough`.
        capped: bool,
    }

    /// Subscribes to every channel and reads until `enough` holds of what was received (or
    /// `common::WAIT_CAP`: then the test's assertions say what was missing).
    fn subscribe_all(port: u16, enough: impl Fn(&Received) -> bool) -> Received {
        let mut ws = common::ws_connect(port, Duration::from_millis(100));
        let mut topics: BTreeMap<u32, String> = BTreeMap::new();
        let mut got = Received::default();
        let until = Instant::now() + common::WAIT_CAP;
        while Instant::now() < until && !enough(&got) {
            match ws.read() {
                Ok(Message::Text(t)) => {
                    let v: serde_json::Value = serde_json::from_str(&t).unwrap();
                    if v["op"] == "advertise" {
                        let mut subs = Vec::new();
                        for ch in v["channels"].as_array().unwrap() {
                            let id = ch["id"].as_u64().unwrap() as u32;
                            topics.insert(id, ch["topic"].as_str().unwrap().to_string());
                            subs.push(serde_json::json!({"id": id, "channelId": id}));
                        }
                        let sub = serde_json::json!({"op": "subscribe", "subscriptions": subs});
                        ws.send(Message::Text(sub.to_string().into())).unwrap();
                    }
                }
                Ok(Message::Binary(b)) if b.first() == Some(&1) => {
                    // Message data: u32 subscription id (= channel id here), u64 log time, payload.
                    let id = u32::from_le_bytes(b[1..5].try_into().unwrap());
                    if let Some(topic) = topics.get(&id) {
                        *got.count.entry(topic.clone()).or_default() += 1;
                        got.payloads.insert(topic.clone(), b[13..].to_vec());
                        if topic == "/log" {
                            got.events.push(Log::decode(&b[13..]).map(|l| l.message).unwrap_or_default());
                        }
                    }
                }
                Ok(_) => {}
                Err(tungstenite::Error::Io(e)) if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) => {}
                Err(_) => break,
            }
        }
        got.capped = !enough(&got);
        let _ = ws.close(None);
        got
    }

    #[test]
    fn a_client_that_subscribes_late_gets_the_urdf_and_static_transforms() {
        // Paced at real time, every step logged (1 kHz), streamed at 20 Hz.
        let hz = 20.0;
        let server = Arc::new(LiveServer::start_with_hz(0, 1.0, hz).unwrap());
        let port = server.port();
        // 4 s: after the early client's 10th /tf (0.5 s in), 3.5 s of wall time for the late
        // one to join and subscribe before the run ends.
        let s = Scenario { duration: 4.0, log_every: 1, ..Scenario::default() };
        let target = server.clone() as Arc<dyn LiveTarget>;
        let started = Instant::now();
        // A first client, there from the start, sees the run stream; once it has received
        // 10 /tf messages (half a second of the run at 20 Hz) the one-off messages of t = 0
        // are long gone, and the late client joins.
        let early = std::thread::spawn(move || subscribe_all(port, |r| r.count.get("/tf").copied().unwrap_or(0) >= 10));
        common::wait_until("the early client to connect", || server.clients() > 0);
        let runner = std::thread::spawn(move || run(&s, &LogOptions { live: Some(target), ..Default::default() }).unwrap());
        let first = early.join().unwrap();
        assert!(!first.capped, "the early client saw no 10 /tf within the cap: {:?}", first.count);
        assert!(first.count.get("/tf").copied().unwrap_or(0) >= 10, "the early client saw {:?}", first.count);
        let joined = started.elapsed();
        // The late client reads until the run's end event.
        let t = Instant::now();
        let got = subscribe_all(port, |r| r.events.iter().any(|e| e == "run finished"));
        let span = t.elapsed().as_secs_f64();
        runner.join().unwrap();
        println!("joined after {joined:?}, subscribed {span:.2} s: {:?}", got.count);
        assert!(!got.capped, "the late client saw no end of the run within the cap: {:?}", got.events);
        let urdf = armlab::log::scene::decode_cdr_string(&got.payloads["/robot_description"]).expect("CDR string");
        assert!(urdf.contains("<robot") && urdf.contains("joint2"), "{urdf}");
        let tf = FrameTransforms::decode(&got.payloads["/tf_static"][..]).unwrap();
        assert_eq!((tf.transforms[0].parent_frame_id.as_str(), tf.transforms[0].child_frame_id.as_str()), ("world", "base_link"));
        assert!(got.count.contains_key("/reference_path"), "static scene not replayed: {:?}", got.count);
        // Streaming topics at the display rate, not at the 1 kHz of the samples: at most 20 per
        // second of wall time the client was subscribed (plus the last held-back message),
        // however slow the machine; the samples alone would be 1000 per simulated second.
        let tf_count = got.count.get("/tf").copied().unwrap_or(0);
        assert!(tf_count >= 5, "{tf_count} /tf messages");
        assert!(tf_count as f64 <= span * hz + 2.0, "{tf_count} /tf messages in {span:.2} s: not throttled to {hz} Hz");
        // Events are never throttled away: the run's end is there.
        assert!(got.events.iter().any(|e| e == "run finished"), "{:?}", got.events);
        let server = Arc::try_unwrap(server).ok().expect("no other owner");
        assert!(server.stop(common::WAIT_CAP));
        common::wait_until(&format!("port {port} to be free after stop"), || std::net::TcpListener::bind(("127.0.0.1", port)).is_ok());
    }

    #[test]
    fn one_sigint_ends_a_live_server_waiting_after_its_run() {
        let dir = tmp("live-sigint");
        let urdf = urdf_path("two_link.urdf");
        let mut child = common::Watched::spawn(
            &dir,
            &["run", "--urdf", urdf.to_str().unwrap(), "--controller", "smc", "--duration", "0.3", "--live", "--port", "0", "--rate", "0", "--no-log"],
        );
        child.wait_for_line("stays up until Ctrl-C");
        // Still up a moment later: it waits for the signal, not for a time. (A slower machine
        // can only make this hold longer.)
        std::thread::sleep(Duration::from_millis(300));
        assert!(child.child.try_wait().unwrap().is_none(), "exited before Ctrl-C");
        let (code, text) = child.interrupt();
        println!("after the SIGINT: {text}");
        assert_eq!(code, 0, "{text}");
        assert!(text.contains("live view stopped"), "{text}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
