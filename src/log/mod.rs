//! Logging for Foxglove (LOGGING.md). [`LogWriter`] is the generic writer (one clock, channels
//! by topic, checked `finish`) over sinks: an MCAP file, and the live WebSocket server (feature
//! `live`); [`RunLogger`] is the observer that writes a run.

mod background;
mod queue;
pub mod events;
pub mod layout;
#[cfg(feature = "live")]
pub mod live;
mod mcap_file;
pub mod read;
mod run_log;
pub mod scene;
pub mod schema;

pub use background::BackgroundSink;
pub use mcap_file::{check_output_path, ChannelId, LogWriter, McapSink, Sink, DEFAULT_T0_NS};
pub use run_log::{RunInfo, RunLogger, LAYOUT_JSON};

/// Topics whose one message, at t0, holds for the whole run: the URDF, the static transforms
/// and the static scene. They are kept apart from the streaming topics (a viewer replays only
/// the last message of each topic after a seek), and the live server replays them to every
/// client that subscribes after they were sent.
pub const LATCHED_TOPICS: &[&str] = &["/robot_description", "/tf_static", "/reference_path", "/robot_meshes"];

/// The live view's default display rate of the streaming topics (messages per second of wall
/// time, at most). 25, not the log's 50: Lichtblick estimates a live topic's rate as the
/// messages received over the time since its first clock message, so a joining client's first
/// two messages one period apart read as twice the rate, and above 30 Hz that trips its "High
/// frequency topics detected" (> 60 Hz) warning (measured: 50 Hz warns; 25 Hz does not).
/// Defined outside `live` so that the CLI's default does not need the feature.
pub const LIVE_DEFAULT_HZ: f64 = 25.0;

/// Something that can take a run's records live (the WebSocket server of feature `live`).
pub trait LiveTarget: Send + Sync {
    /// A sink for the next run, named `run_name`; starting it clears the previous run.
    fn sink(&self, run_name: &str) -> crate::Result<Box<dyn Sink>>;
}
