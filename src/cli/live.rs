//! The live view of `armlab run --live`: the Foxglove WebSocket server when the `live` feature
//! is built (the default), and a type with no values standing in for it otherwise.

#[cfg(not(feature = "live"))]
use anyhow::bail;
use super::args::RunArgs;

#[cfg(feature = "live")]
pub type Live = armlab::log::live::LiveServer;

/// Without the `live` feature there is no server: a type with no values stands in for it.
#[cfg(not(feature = "live"))]
pub enum Live {}

#[cfg(not(feature = "live"))]
impl armlab::log::LiveTarget for Live {
    fn sink(&self, _run_name: &str) -> armlab::Result<Box<dyn armlab::log::Sink>> {
        match *self {}
    }
}

#[cfg(feature = "live")]
pub fn start_live(a: &RunArgs) -> anyhow::Result<Option<std::sync::Arc<Live>>> {
    if !a.live {
        return Ok(None);
    }
    let server = armlab::log::live::LiveServer::start_with_hz(a.port, a.rate, a.live_hz)?;
    let (ws, app) = server.urls();
    eprintln!("live view: {ws} (rate {}x real time, streaming at {} Hz)", a.rate, a.live_hz);
    eprintln!("  open in Foxglove: Open connection -> Foxglove WebSocket -> {ws}, or {app}");
    eprintln!("  then Layouts -> Import from file -> foxglove/armlab-layout.json");
    Ok(Some(std::sync::Arc::new(server)))
}

#[cfg(not(feature = "live"))]
pub fn start_live(a: &RunArgs) -> anyhow::Result<Option<std::sync::Arc<Live>>> {
    if a.live {
        bail!("--live: this armlab was built without the `live` feature (cargo build --features live)");
    }
    Ok(None)
}


/// After a finished run: keeps its view up until Ctrl-C, then stops the server; what to say.
#[cfg(feature = "live")]
pub fn hold(server: std::sync::Arc<Live>) -> String {
    armlab::log::live::hold_until_interrupted(server)
}

#[cfg(not(feature = "live"))]
pub fn hold(server: std::sync::Arc<Live>) -> String {
    match *server {}
}
