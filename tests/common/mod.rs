//! Shared helpers for the integration tests: arms from the shipped URDFs and from text.
#![allow(dead_code)]

use armlab::urdf::ArmDescription;
use std::path::PathBuf;

/// Path of a shipped URDF.
pub fn urdf_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("urdf").join(name)
}

/// A shipped arm.
pub fn arm(name: &str) -> ArmDescription {
    ArmDescription::from_file(urdf_path(name)).expect("shipped URDF loads")
}

/// The paper's arm URDF text.
pub fn paper_text() -> String {
    std::fs::read_to_string(urdf_path("two_link.urdf")).expect("read two_link.urdf")
}

/// The paper's arm text with `from` replaced by `to` (for variants and bad inputs).
pub fn paper_text_with(from: &str, to: &str) -> String {
    let text = paper_text();
    assert!(text.contains(from), "pattern {from:?} not in two_link.urdf");
    text.replacen(from, to, 1)
}

/// Small deterministic pseudo-random numbers for test inputs (xorshift64*).
pub struct TestRng(pub u64);

impl TestRng {
    pub fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545F4914F6CDD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
}

/// A Foxglove WebSocket client (subprotocol `foxglove.sdk.v1`) on the loopback live server at
/// `port`, reading with `read_timeout`.
pub fn ws_connect(port: u16, read_timeout: std::time::Duration) -> tungstenite::WebSocket<tungstenite::stream::MaybeTlsStream<std::net::TcpStream>> {
    use tungstenite::client::IntoClientRequest;
    let mut req = format!("ws://127.0.0.1:{port}").into_client_request().unwrap();
    req.headers_mut().insert("Sec-WebSocket-Protocol", "foxglove.sdk.v1".parse().unwrap());
    let (ws, _) = tungstenite::connect(req).expect("connect to the live server");
    if let tungstenite::stream::MaybeTlsStream::Plain(s) = ws.get_ref() {
        s.set_read_timeout(Some(read_timeout)).unwrap();
    }
    ws
}
