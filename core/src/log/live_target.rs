//! What the loop knows of a live view, with or without feature `live`: a [`LiveTarget`] takes a
//! run's records, [`LATCHED_TOPICS`] are the topics replayed to a late subscriber, and
//! [`LIVE_DEFAULT_HZ`] is the default display rate.

use super::sink::Sink;
use crate::error::Result;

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
    fn sink(&self, run_name: &str) -> Result<Box<dyn Sink>>;
}
