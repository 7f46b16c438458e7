//! The log writer for Foxglove (LOGGING.md): channels are registered once, by topic, either as
//! a foxglove protobuf message type or as JSON with a JSON schema, and messages are written at
//! one clock, `t0_ns + round(t * 1e9)`, used for log time, publish time and every timestamp
//! inside a message. Records fan out to [`Sink`]s: an MCAP file ([`McapSink`]) and/or the live
//! WebSocket server (`log::live`).
//!
//! The `mcap` defaults are kept (zstd chunks, indexes, summary, CRCs). `finish()` must be called
//! and its error handled: `mcap`'s `Drop` discards it, and a file without its summary opens as
//! "unindexed". [`LogWriter::finish`] is idempotent and [`McapSink`]'s `Drop` finishes as a last
//! resort, so a log is finalized with what it has even when a run stops on an error.
//!
//! Metadata and attachments are held back and written just before the summary. Written between
//! the channels and the first message, they would close a chunk of schemas and channels only,
//! indexed at time 0, and a viewer that takes the timeline's start from the chunk index
//! (Lichtblick, Foxglove) would start it in 1970 (LOGGING.md, "What a real viewer needs").

use super::background::BackgroundSink;
use super::sink::Sink;
use crate::error::{Error, Result};
use foxglove::Encode;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// The default epoch of the log clock: 2023-01-01T00:00:00Z, fixed so that files are
/// deterministic; recorded in each file's metadata.
pub const DEFAULT_T0_NS: u64 = 1_672_531_200_000_000_000;

/// Checks that `path` can be written as a new output file: it is not a directory, its directory
/// exists, and it does not exist yet unless `force`. The error names the path and what is wrong.
pub fn check_output_path(path: &Path, force: bool) -> Result<()> {
    let refuse = |kind, msg: String| Err(Error::io(path, "creating output", std::io::Error::new(kind, msg)));
    if path.is_dir() {
        return refuse(std::io::ErrorKind::IsADirectory, "is a directory; give a file's path".into());
    }
    if path.exists() && !force {
        return refuse(std::io::ErrorKind::AlreadyExists, "file exists (pass --force to overwrite)".into());
    }
    match path.parent().filter(|d| !d.as_os_str().is_empty()) {
        Some(dir) if dir.exists() && !dir.is_dir() => refuse(
            std::io::ErrorKind::NotADirectory,
            format!("{} is not a directory", dir.display()),
        ),
        Some(dir) if !dir.is_dir() => refuse(
            std::io::ErrorKind::NotFound,
            format!("output directory {} does not exist", dir.display()),
        ),
        Some(dir) if std::fs::metadata(dir).is_ok_and(|m| m.permissions().readonly()) => refuse(
            std::io::ErrorKind::PermissionDenied,
            format!("output directory {} is not writable", dir.display()),
        ),
        _ => Ok(()),
    }
}

/// Handle to a registered channel (the same for every sink of a writer).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ChannelId(usize);

/// A record written at `finish`, after the last message (see the module note).
enum Deferred {
    Metadata(mcap::records::Metadata),
    Attachment { log_time: u64, name: String, media_type: String, data: Vec<u8> },
}

/// An MCAP file as a [`Sink`].
pub struct McapSink {
    writer: Option<mcap::Writer<BufWriter<File>>>,
    path: PathBuf,
    deferred: Vec<Deferred>,
}

impl McapSink {
    /// Creates (truncates) `path`; refuses to overwrite an existing file unless `force`.
    pub fn create(path: &Path, force: bool) -> Result<Self> {
        check_output_path(path, force)?;
        let file = File::create(path).map_err(|e| Error::io(path, "creating log", e))?;
        let writer = mcap::WriteOptions::new()
            .library(concat!("armlab ", env!("CARGO_PKG_VERSION")))
            // zstd level 1: ~30% faster than the default 3 at ~5% more bytes for these logs.
            .compression_level(1)
            // Single-threaded compression: runs are parallel already (sweeps), and the bytes
            // must not depend on the machine's core count.
            .compression_threads(0)
            .create(BufWriter::new(file))
            .map_err(|e| log_err(path, e))?;
        Ok(McapSink {
            writer: Some(writer),
            path: path.to_path_buf(),
            deferred: Vec::new(),
        })
    }

    fn writer(&mut self) -> Result<&mut mcap::Writer<BufWriter<File>>> {
        match self.writer.as_mut() {
            Some(w) => Ok(w),
            None => Err(log_err(&self.path, "write after finish")),
        }
    }
}

fn log_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Log {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

impl Sink for McapSink {
    fn add_channel(&mut self, topic: &str, schema_name: &str, schema_encoding: &str, schema_data: &[u8], message_encoding: &str) -> Result<u16> {
        let path = self.path.clone();
        let w = self.writer()?;
        let sid = w.add_schema(schema_name, schema_encoding, schema_data).map_err(|e| log_err(&path, e))?;
        w.add_channel(sid, topic, message_encoding, &BTreeMap::new()).map_err(|e| log_err(&path, e))
    }

    fn write(&mut self, channel: u16, sequence: u32, log_time: u64, data: &[u8]) -> Result<()> {
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence,
            log_time,
            publish_time: log_time,
        };
        let path = self.path.clone();
        self.writer()?.write_to_known_channel(&header, data).map_err(|e| log_err(&path, e))
    }

    fn metadata(&mut self, name: &str, entries: &BTreeMap<String, String>) -> Result<()> {
        self.writer()?;
        self.deferred.push(Deferred::Metadata(mcap::records::Metadata {
            name: name.to_string(),
            metadata: entries.clone(),
        }));
        Ok(())
    }

    fn attach(&mut self, name: &str, media_type: &str, log_time: u64, data: &[u8]) -> Result<()> {
        self.writer()?;
        self.deferred.push(Deferred::Attachment {
            log_time,
            name: name.to_string(),
            media_type: media_type.to_string(),
            data: data.to_vec(),
        });
        Ok(())
    }

    fn finish(&mut self) -> Result<()> {
        let Some(mut w) = self.writer.take() else {
            return Ok(());
        };
        let path = &self.path;
        for d in self.deferred.drain(..) {
            match d {
                Deferred::Metadata(m) => w.write_metadata(&m),
                Deferred::Attachment { log_time, name, media_type, data } => w.attach(&mcap::Attachment {
                    log_time,
                    create_time: log_time,
                    name,
                    media_type,
                    data: std::borrow::Cow::Owned(data),
                }),
            }
            .map_err(|e| log_err(path, e))?;
        }
        w.finish().map_err(|e| log_err(path, e))?;
        let mut inner = w.into_inner();
        std::io::Write::flush(&mut inner).map_err(|e| Error::io(path, "flushing log", e))?;
        Ok(())
    }
}

impl Drop for McapSink {
    fn drop(&mut self) {
        // Last resort when a caller returned early: the file still gets its summary.
        let _ = self.finish();
    }
}

/// Writes log records at one clock to every sink: channels by topic (foxglove protobuf types,
/// JSON with a JSON schema, or raw), metadata, attachments.
pub struct LogWriter {
    sinks: Vec<Box<dyn Sink>>,
    /// Per logical channel: each sink's id, and the sequence counter.
    channels: Vec<(Vec<u16>, u32)>,
    t0_ns: u64,
    buf: Vec<u8>,
    finished: bool,
    /// What errors name.
    label: PathBuf,
}

impl LogWriter {
    /// A writer over `sinks`; `label` names the log in errors (the file, or the live server).
    pub fn new(sinks: Vec<Box<dyn Sink>>, t0_ns: u64, label: PathBuf) -> Self {
        LogWriter {
            sinks,
            channels: Vec::new(),
            t0_ns,
            buf: Vec::with_capacity(1024),
            finished: false,
            label,
        }
    }

    /// An MCAP file at `path` (refused if it exists, unless `force`), written on a thread of
    /// its own ([`super::BackgroundSink`]).
    pub fn create(path: &Path, t0_ns: u64, force: bool) -> Result<Self> {
        let sink = BackgroundSink::spawn(Box::new(McapSink::create(path, force)?), path)?;
        Ok(Self::new(vec![Box::new(sink)], t0_ns, path.to_path_buf()))
    }

    /// What this log is called in errors.
    pub fn label(&self) -> &Path {
        &self.label
    }

    /// The log clock: nanoseconds for sim time `t` (s).
    pub fn stamp(&self, t: f64) -> u64 {
        self.t0_ns + (t * 1e9).round() as u64
    }

    /// A foxglove timestamp of the log clock.
    pub fn timestamp(&self, t: f64) -> foxglove::messages::Timestamp {
        let ns = self.stamp(t);
        foxglove::messages::Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
    }

    /// Registers a channel with an explicit schema (e.g. ros2msg + cdr).
    pub fn add_raw_channel(&mut self, topic: &str, schema_name: &str, schema_encoding: &str, schema_data: &[u8], message_encoding: &str) -> Result<ChannelId> {
        let ids = self
            .sinks
            .iter_mut()
            .map(|s| s.add_channel(topic, schema_name, schema_encoding, schema_data, message_encoding))
            .collect::<Result<Vec<u16>>>()?;
        self.channels.push((ids, 0));
        Ok(ChannelId(self.channels.len() - 1))
    }

    /// Registers a channel carrying foxglove message type `T` (protobuf).
    pub fn add_proto_channel<T: Encode>(&mut self, topic: &str) -> Result<ChannelId> {
        let schema = T::get_schema().ok_or_else(|| log_err(&self.label, format!("no schema for {topic}")))?;
        self.add_raw_channel(topic, &schema.name, &schema.encoding, &schema.data, &T::get_message_encoding())
    }

    /// Registers a JSON channel with a JSON schema named `schema_name`.
    pub fn add_json_channel(&mut self, topic: &str, schema_name: &str, schema: &serde_json::Value) -> Result<ChannelId> {
        self.add_raw_channel(topic, schema_name, "jsonschema", schema.to_string().as_bytes(), "json")
    }

    /// Writes raw bytes on a channel at sim time `t`.
    pub fn write_bytes(&mut self, ch: ChannelId, t: f64, data: &[u8]) -> Result<()> {
        let ns = self.stamp(t);
        let (ids, seq) = self.channels.get_mut(ch.0).ok_or_else(|| log_err(&self.label, "unknown channel"))?;
        *seq = seq.wrapping_add(1);
        for (sink, id) in self.sinks.iter_mut().zip(ids.iter()) {
            sink.write(*id, *seq, ns, data)?;
        }
        Ok(())
    }

    /// Encodes and writes a protobuf message.
    pub fn write_proto<T: Encode>(&mut self, ch: ChannelId, t: f64, msg: &T) -> Result<()> {
        let mut buf = std::mem::take(&mut self.buf);
        buf.clear();
        let r = msg
            .encode(&mut buf)
            .map_err(|e| log_err(&self.label, e))
            .and_then(|_| self.write_bytes(ch, t, &buf));
        self.buf = buf;
        r
    }

    /// Serializes and writes a JSON message.
    pub fn write_json<T: serde::Serialize>(&mut self, ch: ChannelId, t: f64, msg: &T) -> Result<()> {
        let mut buf = std::mem::take(&mut self.buf);
        buf.clear();
        let r = serde_json::to_writer(&mut buf, msg)
            .map_err(|e| log_err(&self.label, e))
            .and_then(|_| self.write_bytes(ch, t, &buf));
        self.buf = buf;
        r
    }

    /// Writes a metadata record.
    pub fn write_metadata(&mut self, name: &str, entries: BTreeMap<String, String>) -> Result<()> {
        self.sinks.iter_mut().try_for_each(|s| s.metadata(name, &entries))
    }

    /// Attaches a file (e.g. the URDF) at sim time `t`.
    pub fn attach(&mut self, name: &str, media_type: &str, t: f64, data: &[u8]) -> Result<()> {
        let ns = self.stamp(t);
        self.sinks.iter_mut().try_for_each(|s| s.attach(name, media_type, ns, data))
    }

    /// Finalizes every sink (an MCAP gets its summary). Safe to call twice.
    pub fn finish(&mut self) -> Result<()> {
        if self.finished {
            return Ok(());
        }
        self.finished = true;
        let mut first_err = None;
        for s in &mut self.sinks {
            if let Err(e) = s.finish() {
                first_err.get_or_insert(e);
            }
        }
        first_err.map_or(Ok(()), Err)
    }
}
