//! Logging: MCAP files for Foxglove (LOGGING.md). [`McapFile`] is the generic writer (one clock,
//! channels by topic, checked `finish`); [`RunLogger`] is the observer that writes a run.

mod mcap_file;
mod run_log;
pub mod scene;
pub mod schema;

pub use mcap_file::{check_output_path, ChannelId, McapFile, DEFAULT_T0_NS};
pub use run_log::{RunInfo, RunLogger, LAYOUT_JSON};
