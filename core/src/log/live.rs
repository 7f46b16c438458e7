//! The live view (cargo feature `live`): the run's channels served over the Foxglove WebSocket
//! protocol on 127.0.0.1, with sim time advertised (the `Time` capability) on the log clock, and
//! paced at `rate` x real time (0 = as fast as possible). Each run on the same server starts a
//! new session, so the app drops the previous run's channels and transforms.
//!
//! [`LiveServer`] is the server; [`LiveServer::sink`] gives one run's [`Sink`] for a
//! [`super::LogWriter`], the same writer the MCAP file uses, so the live view carries exactly
//! the channels of the log.
//!
//! Two things differ from the file, both for the person watching:
//! - The messages of [`super::LATCHED_TOPICS`] (the URDF, the static transforms, the static
//!   scene) are kept and sent again to each client when it subscribes: a WebSocket client gets
//!   only what is sent after it subscribes, and an app that joins a run under way would
//!   otherwise never see the arm.
//! - Streaming topics go out at a display rate: at most `hz` messages per second of wall time
//!   ([`DEFAULT_HZ`] = 25 by default), on the grid of the logged samples, so the rate is the
//!   largest the samples allow without exceeding `hz` (25 Hz for 50 Hz samples and `hz` from 25
//!   to 49). Each channel's newest message wins, and the last one held back is sent when the
//!   run ends. `/nn/state`'s projection flags then cover only the steps since the previous
//!   logged sample, not since the previous message sent. `/log` events and the latched topics are never held back. The run itself, its
//!   measures and its file are not affected.

use super::sink::Sink;
use crate::error::{Error, Result};
use foxglove::websocket::{Capability, ChannelView, Client, ServerListener};
use foxglove::{ChannelBuilder, ChannelId, Context, PartialMetadata, RawChannel, Schema, WebSocketServer, WebSocketServerHandle};
use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The loopback address the server binds to.
pub const HOST: &str = "127.0.0.1";

pub use super::live_target::LIVE_DEFAULT_HZ as DEFAULT_HZ;

/// The current run's latched messages by channel: the channel, the message, its log time.
type Latched = Arc<Mutex<HashMap<ChannelId, (Arc<RawChannel>, Vec<u8>, u64)>>>;

/// Sends a channel's latched message to a client as it subscribes.
struct Replay {
    latched: Latched,
}

impl ServerListener for Replay {
    fn on_subscribe(&self, client: Client, channel: ChannelView) {
        // Copy out under the lock, send outside it (the send does not block: it is lossy).
        let held = self.latched.lock().ok().and_then(|m| m.get(&channel.id()).cloned());
        if let Some((ch, data, log_time)) = held {
            ch.log_with_meta_to_sink(&data, PartialMetadata { log_time: Some(log_time) }, client.sink_id());
        }
    }
}

/// A running Foxglove WebSocket server.
pub struct LiveServer {
    ctx: Arc<Context>,
    handle: Option<Arc<WebSocketServerHandle>>,
    rate: f64,
    hz: f64,
    sessions: AtomicU64,
    latched: Latched,
    /// The last run's channels: kept advertised after it ends (so the app still shows it) and
    /// closed when the next run starts.
    previous: Arc<Mutex<Vec<Arc<RawChannel>>>>,
}

fn live_err(reason: impl std::fmt::Display) -> Error {
    Error::Log {
        path: "live view".into(),
        reason: reason.to_string(),
    }
}

impl LiveServer {
    /// Starts a server on `127.0.0.1:port` (0 picks a free port) pacing runs at `rate` x real
    /// time (0 = unpaced), streaming at [`DEFAULT_HZ`].
    pub fn start(port: u16, rate: f64) -> Result<Self> {
        Self::start_with_hz(port, rate, DEFAULT_HZ)
    }

    /// [`LiveServer::start`] with the streaming topics sent at most `hz` times per second of
    /// wall time.
    pub fn start_with_hz(port: u16, rate: f64, hz: f64) -> Result<Self> {
        if !(rate.is_finite() && rate >= 0.0) {
            return Err(Error::param("rate", rate, "must be >= 0 (0 = as fast as possible)"));
        }
        if !(hz.is_finite() && hz > 0.0) {
            return Err(Error::param("live-hz", hz, "must be > 0 (messages per second of wall time)"));
        }
        let ctx = Context::new();
        let latched: Latched = Arc::new(Mutex::new(HashMap::new()));
        let handle = WebSocketServer::new()
            .name("armlab")
            .bind(HOST, port)
            .capabilities([Capability::Time])
            .listener(Arc::new(Replay { latched: latched.clone() }))
            .context(&ctx)
            .start_blocking()
            .map_err(|e| live_err(format!("cannot serve on {HOST}:{port}: {e}")))?;
        Ok(LiveServer {
            ctx,
            handle: Some(Arc::new(handle)),
            rate,
            hz,
            sessions: AtomicU64::new(0),
            latched,
            previous: Arc::new(Mutex::new(Vec::new())),
        })
    }

    fn handle(&self) -> Result<&Arc<WebSocketServerHandle>> {
        self.handle.as_ref().ok_or_else(|| live_err("server stopped"))
    }

    /// The port it listens on.
    pub fn port(&self) -> u16 {
        self.handle.as_ref().map_or(0, |h| h.port())
    }

    /// The WebSocket URL, and the Foxglove app link that opens it.
    pub fn urls(&self) -> (String, String) {
        let ws = format!("ws://{HOST}:{}", self.port());
        let app = self.handle.as_ref().map(|h| h.app_url().to_string()).unwrap_or_default();
        (ws, app)
    }

    /// Connected clients.
    pub fn clients(&self) -> usize {
        self.handle.as_ref().map_or(0, |h| h.client_count())
    }

    /// A sink for the next run: clears the previous session first.
    pub fn sink(&self, name: &str) -> Result<LiveSink> {
        let n = self.sessions.fetch_add(1, Ordering::Relaxed) + 1;
        let handle = self.handle()?.clone();
        if let Ok(mut old) = self.previous.lock() {
            old.drain(..).for_each(|ch| ch.close());
        }
        if let Ok(mut l) = self.latched.lock() {
            l.clear();
        }
        handle.clear_session(Some(format!("armlab-{n}-{name}")));
        Ok(LiveSink {
            ctx: self.ctx.clone(),
            handle,
            previous: self.previous.clone(),
            latched: self.latched.clone(),
            channels: Vec::new(),
            rate: self.rate,
            period: Duration::from_secs_f64(1.0 / self.hz),
            log_period_ns: (self.rate / self.hz * 1e9).round() as u64,
            start: None,
            last_seen: 0,
            last_broadcast: 0,
        })
    }

    /// Stops the server and waits (at most `timeout`) for its tasks to end. Returns whether
    /// they ended within it (false too when another owner still holds the server's handle).
    pub fn stop(mut self, timeout: Duration) -> bool {
        let Some(Ok(h)) = self.handle.take().map(Arc::try_unwrap) else {
            return false;
        };
        let done = std::sync::mpsc::channel::<()>();
        let shutdown = h.stop();
        std::thread::spawn(move || {
            shutdown.wait_blocking();
            let _ = done.0.send(());
        });
        done.1.recv_timeout(timeout).is_ok()
    }
}

/// After a finished run: keeps its live view up until the user interrupts (Ctrl-C), then stops
/// the server (waiting at most 10 s for its tasks); returns what happened, to tell the user.
/// Ending the finished run's view is the normal way out, not an interruption: the handler is
/// told so, and the flag it sets is cleared once seen.
pub fn hold_until_interrupted(server: Arc<LiveServer>) -> String {
    crate::interrupt::set_waiting(true);
    while !crate::interrupt::requested() {
        std::thread::sleep(Duration::from_millis(100));
    }
    crate::interrupt::clear();
    match Arc::try_unwrap(server) {
        Ok(server) => {
            let ended = server.stop(Duration::from_secs(10));
            format!("live view stopped{}", if ended { "" } else { " (its tasks did not end within 10 s; the exit ends them)" })
        }
        Err(_) => "live view: the server is still in use elsewhere; leaving it to the exit".to_string(),
    }
}

/// How a channel of the live sink is sent.
enum Flow {
    /// Sent once and replayed to late subscribers.
    Latched,
    /// Every message (events).
    Every,
    /// At most once per display period; the newest held-back message (`held`, of log time
    /// `pending`) waits for the next slot or the end of the run.
    Throttled { next_due: Option<Slot>, held: Vec<u8>, pending: Option<u64> },
}

/// When a throttled channel may send next: on the log clock when the run is paced (exact and
/// deterministic: at rate r, `r / hz` s of sim time per display period), on the wall clock when
/// it is not.
#[derive(Clone, Copy)]
enum Slot {
    Log(u64),
    Wall(Instant),
}

/// One run's channels on the live server.
pub struct LiveSink {
    ctx: Arc<Context>,
    handle: Arc<WebSocketServerHandle>,
    previous: Arc<Mutex<Vec<Arc<RawChannel>>>>,
    latched: Latched,
    channels: Vec<(Arc<RawChannel>, Flow)>,
    rate: f64,
    /// Display period of the throttled channels: wall time, and log time when paced.
    period: Duration,
    log_period_ns: u64,
    /// Wall clock and log time of the first message, for pacing.
    start: Option<(Instant, u64)>,
    /// The newest log time written, and the newest sent to the app as its clock.
    last_seen: u64,
    last_broadcast: u64,
}

impl Sink for LiveSink {
    fn add_channel(&mut self, topic: &str, schema_name: &str, schema_encoding: &str, schema_data: &[u8], message_encoding: &str) -> Result<u16> {
        let ch = ChannelBuilder::new(topic)
            .message_encoding(message_encoding)
            .schema(Schema::new(schema_name, schema_encoding, schema_data.to_vec()))
            .context(&self.ctx)
            .build_raw()
            .map_err(|e| live_err(format!("{topic}: {e}")))?;
        let flow = if super::live_target::LATCHED_TOPICS.contains(&topic) {
            Flow::Latched
        } else if topic == "/log" {
            Flow::Every
        } else {
            Flow::Throttled { next_due: None, held: Vec::new(), pending: None }
        };
        self.channels.push((ch, flow));
        Ok((self.channels.len() - 1) as u16)
    }

    fn write(&mut self, channel: u16, _sequence: u32, log_time: u64, data: &[u8]) -> Result<()> {
        let (wall0, log0) = *self.start.get_or_insert((Instant::now(), log_time));
        if self.rate > 0.0 && log_time > self.last_seen {
            let due = Duration::from_secs_f64((log_time - log0) as f64 * 1e-9 / self.rate);
            let elapsed = wall0.elapsed();
            if due > elapsed {
                std::thread::sleep(due - elapsed);
            }
        }
        self.last_seen = self.last_seen.max(log_time);
        let period = self.period;
        let (ch, flow) = self.channels.get_mut(channel as usize).ok_or_else(|| live_err("unknown channel"))?;
        let send = match flow {
            Flow::Every => true,
            Flow::Latched => {
                if let Ok(mut l) = self.latched.lock() {
                    l.insert(ch.id(), (ch.clone(), data.to_vec(), log_time));
                }
                true
            }
            Flow::Throttled { next_due, held, pending } => {
                let due = match *next_due {
                    None => true,
                    Some(Slot::Log(t)) => log_time >= t,
                    Some(Slot::Wall(t)) => Instant::now() >= t,
                };
                if due {
                    *next_due = Some(if self.rate > 0.0 {
                        Slot::Log(log_time.saturating_add(self.log_period_ns))
                    } else {
                        Slot::Wall(Instant::now() + period)
                    });
                    *pending = None;
                } else {
                    // The buffer is reused: nothing is allocated per step once it has grown.
                    held.clear();
                    held.extend_from_slice(data);
                    *pending = Some(log_time);
                }
                due
            }
        };
        if send {
            // The app's clock moves with what it is sent (at the display rate, not every step).
            if log_time > self.last_broadcast {
                self.handle.broadcast_time(log_time);
                self.last_broadcast = log_time;
            }
            ch.log_with_meta(data, PartialMetadata { log_time: Some(log_time) });
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<()> {
        // The newest held-back message of each channel (the final measures among them).
        for (ch, flow) in &mut self.channels {
            if let Flow::Throttled { held, pending, .. } = flow
                && let Some(t) = pending.take()
            {
                if t > self.last_broadcast {
                    self.handle.broadcast_time(t);
                    self.last_broadcast = t;
                }
                ch.log_with_meta(held, PartialMetadata { log_time: Some(t) });
            }
        }
        // Hand the channels to the server: they stay visible until the next run starts.
        if let Ok(mut old) = self.previous.lock() {
            old.extend(self.channels.drain(..).map(|(ch, _)| ch));
        }
        Ok(())
    }
}

impl Drop for LiveSink {
    fn drop(&mut self) {
        let _ = self.finish();
    }
}

impl super::live_target::LiveTarget for LiveServer {
    fn sink(&self, run_name: &str) -> Result<Box<dyn Sink>> {
        Ok(Box::new(LiveServer::sink(self, run_name)?))
    }
}
