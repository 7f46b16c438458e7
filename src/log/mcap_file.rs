//! A thin MCAP file writer for Foxglove (LOGGING.md): channels are registered once, by topic,
//! either as a foxglove protobuf message type or as JSON with a JSON schema, and messages are
//! written at one clock, `t0_ns + round(t * 1e9)`, used for log time, publish time and every
//! timestamp inside a message.
//!
//! The `mcap` defaults are kept (zstd chunks, indexes, summary, CRCs). `finish()` must be called
//! and its error handled: `mcap`'s `Drop` discards it, and a file without its summary opens as
//! "unindexed". [`McapFile::finish`] is idempotent and `Drop` calls it as a last resort, so a
//! log is finalized with what it has even when a run stops on an error.

use crate::error::{Error, Result};
use foxglove::Encode;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// The default epoch of the log clock: 2023-01-01T00:00:00Z, fixed so that files are
/// deterministic; recorded in each file's metadata.
pub const DEFAULT_T0_NS: u64 = 1_672_531_200_000_000_000;

/// Checks that `path` can be written as a new output file: its directory exists, and it does
/// not exist yet unless `force`. The error names the path and what is wrong.
pub fn check_output_path(path: &Path, force: bool) -> Result<()> {
    let refuse = |kind, msg: String| Err(Error::io(path, "creating output", std::io::Error::new(kind, msg)));
    if path.exists() && !force {
        return refuse(std::io::ErrorKind::AlreadyExists, "file exists (pass --force to overwrite)".into());
    }
    match path.parent().filter(|d| !d.as_os_str().is_empty()) {
        Some(dir) if !dir.is_dir() => refuse(
            std::io::ErrorKind::NotFound,
            format!("output directory {} does not exist", dir.display()),
        ),
        _ => Ok(()),
    }
}

/// Handle to a registered channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ChannelId(u16);

/// An open MCAP file.
pub struct McapFile {
    writer: Option<mcap::Writer<BufWriter<File>>>,
    path: PathBuf,
    t0_ns: u64,
    sequence: BTreeMap<u16, u32>,
    buf: Vec<u8>,
}

impl McapFile {
    /// Creates (truncates) `path`. Refuses to overwrite an existing file unless `force`.
    pub fn create(path: &Path, t0_ns: u64, force: bool) -> Result<Self> {
        check_output_path(path, force)?;
        let file = File::create(path).map_err(|e| Error::io(path, "creating log", e))?;
        let writer = mcap::WriteOptions::new()
            .library(concat!("armlab ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .map_err(|e| Self::err(path, e))?;
        Ok(McapFile {
            writer: Some(writer),
            path: path.to_path_buf(),
            t0_ns,
            sequence: BTreeMap::new(),
            buf: Vec::with_capacity(1024),
        })
    }

    fn err(path: &Path, e: impl std::fmt::Display) -> Error {
        Error::Log {
            path: path.to_path_buf(),
            reason: e.to_string(),
        }
    }

    fn writer(&mut self) -> Result<&mut mcap::Writer<BufWriter<File>>> {
        match self.writer.as_mut() {
            Some(w) => Ok(w),
            None => Err(Self::err(&self.path, "write after finish")),
        }
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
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

    /// Registers a channel carrying foxglove message type `T` (protobuf).
    pub fn add_proto_channel<T: Encode>(&mut self, topic: &str) -> Result<ChannelId> {
        let path = self.path.clone();
        let schema = T::get_schema().ok_or_else(|| Self::err(&path, format!("no schema for {topic}")))?;
        let encoding = T::get_message_encoding();
        let w = self.writer()?;
        let sid = w
            .add_schema(&schema.name, &schema.encoding, &schema.data)
            .map_err(|e| Self::err(&path, e))?;
        let cid = w
            .add_channel(sid, topic, &encoding, &BTreeMap::new())
            .map_err(|e| Self::err(&path, e))?;
        Ok(ChannelId(cid))
    }

    /// Registers a JSON channel with a JSON schema named `schema_name`.
    pub fn add_json_channel(&mut self, topic: &str, schema_name: &str, schema: &serde_json::Value) -> Result<ChannelId> {
        self.add_raw_channel(topic, schema_name, "jsonschema", schema.to_string().as_bytes(), "json")
    }

    /// Registers a channel with an explicit schema (e.g. ros2msg + cdr).
    pub fn add_raw_channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema_encoding: &str,
        schema_data: &[u8],
        message_encoding: &str,
    ) -> Result<ChannelId> {
        let path = self.path.clone();
        let w = self.writer()?;
        let sid = w
            .add_schema(schema_name, schema_encoding, schema_data)
            .map_err(|e| Self::err(&path, e))?;
        let cid = w
            .add_channel(sid, topic, message_encoding, &BTreeMap::new())
            .map_err(|e| Self::err(&path, e))?;
        Ok(ChannelId(cid))
    }

    /// Writes raw bytes on a channel at sim time `t`.
    pub fn write_bytes(&mut self, ch: ChannelId, t: f64, data: &[u8]) -> Result<()> {
        let ns = self.stamp(t);
        let seq = self.sequence.entry(ch.0).or_insert(0);
        *seq = seq.wrapping_add(1);
        let header = mcap::records::MessageHeader {
            channel_id: ch.0,
            sequence: *seq,
            log_time: ns,
            publish_time: ns,
        };
        let path = self.path.clone();
        self.writer()?
            .write_to_known_channel(&header, data)
            .map_err(|e| Self::err(&path, e))
    }

    /// Encodes and writes a protobuf message.
    pub fn write_proto<T: Encode>(&mut self, ch: ChannelId, t: f64, msg: &T) -> Result<()> {
        let mut buf = std::mem::take(&mut self.buf);
        buf.clear();
        let r = msg
            .encode(&mut buf)
            .map_err(|e| Self::err(&self.path, e))
            .and_then(|_| self.write_bytes(ch, t, &buf));
        self.buf = buf;
        r
    }

    /// Serializes and writes a JSON message.
    pub fn write_json<T: serde::Serialize>(&mut self, ch: ChannelId, t: f64, msg: &T) -> Result<()> {
        let mut buf = std::mem::take(&mut self.buf);
        buf.clear();
        let r = serde_json::to_writer(&mut buf, msg)
            .map_err(|e| Self::err(&self.path, e))
            .and_then(|_| self.write_bytes(ch, t, &buf));
        self.buf = buf;
        r
    }

    /// Writes a metadata record.
    pub fn write_metadata(&mut self, name: &str, entries: BTreeMap<String, String>) -> Result<()> {
        let path = self.path.clone();
        self.writer()?
            .write_metadata(&mcap::records::Metadata {
                name: name.to_string(),
                metadata: entries,
            })
            .map_err(|e| Self::err(&path, e))
    }

    /// Attaches a file (e.g. the URDF) at sim time `t`.
    pub fn attach(&mut self, name: &str, media_type: &str, t: f64, data: &[u8]) -> Result<()> {
        let ns = self.stamp(t);
        let path = self.path.clone();
        self.writer()?
            .attach(&mcap::Attachment {
                log_time: ns,
                create_time: ns,
                name: name.to_string(),
                media_type: media_type.to_string(),
                data: std::borrow::Cow::Borrowed(data),
            })
            .map_err(|e| Self::err(&path, e))
    }

    /// Writes the summary and closes the file. Safe to call twice.
    pub fn finish(&mut self) -> Result<()> {
        if let Some(mut w) = self.writer.take() {
            w.finish().map_err(|e| Self::err(&self.path, e))?;
            let mut inner = w.into_inner();
            std::io::Write::flush(&mut inner).map_err(|e| Error::io(&self.path, "flushing log", e))?;
        }
        Ok(())
    }
}

impl Drop for McapFile {
    fn drop(&mut self) {
        // Last resort when a caller returned early; errors were reported by `finish` callers.
        let _ = self.finish();
    }
}
