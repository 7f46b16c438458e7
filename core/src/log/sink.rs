//! The [`Sink`] trait: where a log writer's records go (the MCAP file's sink, the background
//! thread's, the live server's).

use crate::error::Result;
use std::collections::BTreeMap;

/// Where log records go: an MCAP file, a live Foxglove WebSocket server, or both.
pub trait Sink {
    /// Registers a channel and its schema; returns the sink's own channel id.
    fn add_channel(&mut self, topic: &str, schema_name: &str, schema_encoding: &str, schema_data: &[u8], message_encoding: &str) -> Result<u16>;
    /// Writes one message; `log_time` is the one clock (ns).
    fn write(&mut self, channel: u16, sequence: u32, log_time: u64, data: &[u8]) -> Result<()>;
    /// A metadata record (files only).
    fn metadata(&mut self, _name: &str, _entries: &BTreeMap<String, String>) -> Result<()> {
        Ok(())
    }
    /// An attachment (files only).
    fn attach(&mut self, _name: &str, _media_type: &str, _log_time: u64, _data: &[u8]) -> Result<()> {
        Ok(())
    }
    /// Finalizes; called once.
    fn finish(&mut self) -> Result<()> {
        Ok(())
    }
}
