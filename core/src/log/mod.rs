//! Logging for Foxglove (LOGGING.md). [`LogWriter`] is the generic writer (one clock, channels
//! by topic, checked `finish`) over sinks: an MCAP file, and the live WebSocket server (feature
//! `live`); [`RunLogger`] is the observer that writes a run.

mod background;
mod queue;
pub mod events;
pub mod layout;
#[cfg(feature = "live")]
pub mod live;
mod live_target;
mod mcap_file;
mod nn_state;
pub mod read;
mod run_log;
pub mod scene;
pub mod schema;
mod sink;

pub use background::BackgroundSink;
pub use layout::LAYOUT_JSON;
pub use live_target::{LiveTarget, LATCHED_TOPICS, LIVE_DEFAULT_HZ};
pub use mcap_file::{check_output_path, ChannelId, LogWriter, McapSink, DEFAULT_T0_NS};
pub use nn_state::NnState;
pub use run_log::{RunInfo, RunLogger};
pub use sink::Sink;
