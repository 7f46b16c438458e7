//! The live view (cargo feature `live`): the run's channels served over the Foxglove WebSocket
//! protocol on 127.0.0.1, with sim time advertised (the `Time` capability) on the log clock, and
//! paced at `rate` x real time (0 = as fast as possible). Each run on the same server starts a
//! new session, so the app drops the previous run's channels and transforms.
//!
//! [`LiveServer`] is the server; [`LiveServer::sink`] gives one run's [`Sink`] for a
//! [`super::LogWriter`], the same writer the MCAP file uses, so the live view carries exactly
//! the channels of the log.

use super::mcap_file::Sink;
use crate::error::{Error, Result};
use foxglove::websocket::Capability;
use foxglove::{ChannelBuilder, Context, PartialMetadata, RawChannel, Schema, WebSocketServer, WebSocketServerHandle};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The loopback address the server binds to.
pub const HOST: &str = "127.0.0.1";

/// A running Foxglove WebSocket server.
pub struct LiveServer {
    ctx: Arc<Context>,
    handle: Option<Arc<WebSocketServerHandle>>,
    rate: f64,
    sessions: AtomicU64,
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
    /// time (0 = unpaced).
    pub fn start(port: u16, rate: f64) -> Result<Self> {
        if !(rate.is_finite() && rate >= 0.0) {
            return Err(Error::param("rate", rate, "must be >= 0 (0 = as fast as possible)"));
        }
        let ctx = Context::new();
        let handle = WebSocketServer::new()
            .name("armlab")
            .bind(HOST, port)
            .capabilities([Capability::Time])
            .context(&ctx)
            .start_blocking()
            .map_err(|e| live_err(format!("cannot serve on {HOST}:{port}: {e}")))?;
        Ok(LiveServer {
            ctx,
            handle: Some(Arc::new(handle)),
            rate,
            sessions: AtomicU64::new(0),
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
        handle.clear_session(Some(format!("armlab-{n}-{name}")));
        Ok(LiveSink {
            ctx: self.ctx.clone(),
            handle,
            previous: self.previous.clone(),
            channels: Vec::new(),
            rate: self.rate,
            start: None,
            last_time: 0,
        })
    }

    /// Stops the server and waits (at most `timeout`) for its tasks to end.
    pub fn stop(mut self, timeout: Duration) {
        if let Some(Ok(h)) = self.handle.take().map(Arc::try_unwrap) {
            let done = std::sync::mpsc::channel::<()>();
            let shutdown = h.stop();
            std::thread::spawn(move || {
                shutdown.wait_blocking();
                let _ = done.0.send(());
            });
            let _ = done.1.recv_timeout(timeout);
        }
    }
}

/// One run's channels on the live server.
pub struct LiveSink {
    ctx: Arc<Context>,
    handle: Arc<WebSocketServerHandle>,
    previous: Arc<Mutex<Vec<Arc<RawChannel>>>>,
    channels: Vec<Arc<RawChannel>>,
    rate: f64,
    /// Wall clock and log time of the first message, for pacing.
    start: Option<(Instant, u64)>,
    last_time: u64,
}

impl Sink for LiveSink {
    fn add_channel(&mut self, topic: &str, schema_name: &str, schema_encoding: &str, schema_data: &[u8], message_encoding: &str) -> Result<u16> {
        let ch = ChannelBuilder::new(topic)
            .message_encoding(message_encoding)
            .schema(Schema::new(schema_name, schema_encoding, schema_data.to_vec()))
            .context(&self.ctx)
            .build_raw()
            .map_err(|e| live_err(format!("{topic}: {e}")))?;
        self.channels.push(ch);
        Ok((self.channels.len() - 1) as u16)
    }

    fn write(&mut self, channel: u16, _sequence: u32, log_time: u64, data: &[u8]) -> Result<()> {
        let (wall0, log0) = *self.start.get_or_insert((Instant::now(), log_time));
        if self.rate > 0.0 && log_time > self.last_time {
            let due = Duration::from_secs_f64((log_time - log0) as f64 * 1e-9 / self.rate);
            let elapsed = wall0.elapsed();
            if due > elapsed {
                std::thread::sleep(due - elapsed);
            }
        }
        if log_time != self.last_time {
            self.handle.broadcast_time(log_time);
            self.last_time = log_time;
        }
        let ch = self.channels.get(channel as usize).ok_or_else(|| live_err("unknown channel"))?;
        ch.log_with_meta(data, PartialMetadata { log_time: Some(log_time) });
        Ok(())
    }

    fn finish(&mut self) -> Result<()> {
        // Hand the channels to the server: they stay visible until the next run starts.
        if let Ok(mut old) = self.previous.lock() {
            old.append(&mut self.channels);
        }
        Ok(())
    }
}

impl Drop for LiveSink {
    fn drop(&mut self) {
        let _ = self.finish();
    }
}

impl super::LiveTarget for LiveServer {
    fn sink(&self, run_name: &str) -> Result<Box<dyn Sink>> {
        Ok(Box::new(LiveServer::sink(self, run_name)?))
    }
}
