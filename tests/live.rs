//! The live view: a server on loopback, a WebSocket test client (foxglove.sdk.v1 subprotocol)
//! that receives the advertised channels and at least one `/tf` message while a run is served;
//! a second run on the same server starts a new session; the server's tasks end when it is
//! stopped. Loopback only. Every wait is on what the client receives or the server reports,
//! capped by `common::WAIT_CAP`; the one clock check is a lower bound (the pacing), which a
//! slower machine can only exceed.
#![cfg(feature = "live")]

mod common;
use armlab::log::live::LiveServer;
use armlab::log::LiveTarget;
use armlab::run::LogOptions;
use armlab::execute::run;
use armlab::scenario::Scenario;
use std::sync::Arc;
use common::{wait_until, WAIT_CAP};
use std::time::{Duration, Instant};
use tungstenite::Message;

#[derive(Default, Debug)]
struct Seen {
    advertised: Vec<String>,
    tf_messages: usize,
    sessions: Vec<String>,
    /// Whether the latest session's run has ended ("run finished" on /log).
    last_finished: bool,
    /// The client read until its deadline without seeing the second run's end.
    capped: bool,
}

fn client(port: u16, deadline: Instant) -> Seen {
    let mut ws = common::ws_connect(port, Duration::from_millis(200));
    let mut seen = Seen::default();
    while Instant::now() < deadline {
        match ws.read() {
            Ok(Message::Text(t)) => {
                let v: serde_json::Value = serde_json::from_str(&t).unwrap();
                match v["op"].as_str() {
                    Some("serverInfo") => {
                        seen.sessions.push(v["sessionId"].as_str().unwrap_or("").to_string());
                        seen.last_finished = false;
                    }
                    Some("advertise") => {
                        for ch in v["channels"].as_array().unwrap() {
                            let topic = ch["topic"].as_str().unwrap().to_string();
                            // Subscriptions 1 (/tf) and 2 (/log, for the run's end).
                            let id = match topic.as_str() {
                                "/tf" => Some(1),
                                "/log" => Some(2),
                                _ => None,
                            };
                            if let Some(id) = id {
                                let sub = serde_json::json!({"op": "subscribe", "subscriptions": [{"id": id, "channelId": ch["id"]}]});
                                ws.send(Message::Text(sub.to_string().into())).unwrap();
                            }
                            seen.advertised.push(topic);
                        }
                    }
                    _ => {}
                }
            }
            Ok(Message::Binary(b)) => {
                // opcode 1 = message data: u32 subscription id, u64 timestamp, payload.
                match (b.first(), u32::from_le_bytes(b[1..5].try_into().unwrap())) {
                    (Some(1), 1) => seen.tf_messages += 1,
                    (Some(1), 2) => {
                        let log = <foxglove::messages::Log as foxglove::Decode>::decode(&b[13..]).unwrap();
                        seen.last_finished |= log.message == "run finished";
                    }
                    _ => {}
                }
            }
            Ok(_) => {}
            Err(tungstenite::Error::Io(e)) if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) => {}
            Err(_) => break,
        }
        // Connected (a session), then the two runs' sessions, the second one ended.
        if seen.tf_messages >= 1 && seen.sessions.len() >= 3 && seen.last_finished {
            let _ = ws.close(None);
            return seen;
        }
    }
    seen.capped = true;
    let _ = ws.close(None);
    seen
}

#[test]
fn live_server_serves_channels_and_tf_then_stops() {
    // At real time, 50 Hz: every logged sample, as before the display-rate throttle (which is
    // tested in issue_viewer_log.rs). Each 1 s run lasts at least 1 s of wall time, time enough
    // for the client to subscribe on each run's advertisement.
    let server = Arc::new(LiveServer::start_with_hz(0, 1.0, 50.0).unwrap());
    let port = server.port();
    assert!(port > 0);
    // The client reads until it has seen what it needs (or the cap).
    let deadline = Instant::now() + WAIT_CAP;
    let c = std::thread::spawn(move || client(port, deadline));
    wait_until("the client to connect", || server.clients() > 0);
    assert_eq!(server.clients(), 1);
    let s = Scenario { duration: 1.0, ..Scenario::default() };
    let live = Some(server.clone() as Arc<dyn LiveTarget>);
    let t = Instant::now();
    let first = run(&s, &LogOptions { live: live.clone(), ..Default::default() }).unwrap();
    let paced = t.elapsed();
    // Paced at real time: a 1 s run takes at least about 1 s of wall time (more on a slow
    // machine, never less).
    assert!(paced >= Duration::from_millis(900), "not paced: {paced:?}");
    // A second run on the same server: a new session.
    let second = run(&s, &LogOptions { live, ..Default::default() }).unwrap();
    assert_eq!(first.metrics, second.metrics);
    let seen = c.join().unwrap();
    println!("client saw {} channels, {} /tf messages, sessions {:?}", seen.advertised.len(), seen.tf_messages, seen.sessions);
    assert!(!seen.capped, "the client did not see the second run end within {WAIT_CAP:?} (the cap): {seen:?}");
    for topic in ["/tf", "/tf_static", "/joint_states", "/controller/state", "/robot_description", "/metrics", "/reference", "/reference_path", "/log"] {
        assert!(seen.advertised.iter().any(|t| t == topic), "{topic} not advertised: {:?}", seen.advertised);
    }
    assert!(seen.tf_messages >= 1, "no /tf message received");
    assert!(seen.sessions.len() >= 2 && seen.sessions.windows(2).any(|w| w[0] != w[1]), "no new session: {:?}", seen.sessions);
    let server = Arc::try_unwrap(server).ok().expect("no other owner");
    assert!(server.stop(WAIT_CAP), "the server's tasks did not end within {WAIT_CAP:?} (the cap) of stop");
    // The port is free again (the runtime drops the listener just after its tasks end: wait
    // for it, capped, rather than assume it is done at once).
    wait_until(&format!("port {port} to be free after stop"), || std::net::TcpListener::bind(("127.0.0.1", port)).is_ok());
}
