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

/// How long a test waits for something it needs before it gives up and says what it waited
/// for. Generous (a loaded machine many times slower than a developer's still gets there); it
/// is never the thing a test checks.
pub const WAIT_CAP: std::time::Duration = std::time::Duration::from_secs(180);

/// A child `armlab` process whose stderr is read on a thread of its own, so that a test waits
/// on what the child says (a line on stderr) instead of on the clock.
pub struct Watched {
    pub child: std::process::Child,
    lines: std::sync::mpsc::Receiver<String>,
    reader: Option<std::thread::JoinHandle<()>>,
    /// Everything read from stderr so far.
    pub stderr: String,
}

impl Watched {
    /// Spawns `armlab ARGS` in `dir` with stdin closed and stdout discarded.
    pub fn spawn(dir: &std::path::Path, args: &[&str]) -> Watched {
        use std::process::{Command, Stdio};
        let mut child = Command::new(env!("CARGO_BIN_EXE_armlab"))
            .current_dir(dir)
            .args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spawn armlab");
        let stderr = child.stderr.take().expect("piped stderr");
        let (tx, lines) = std::sync::mpsc::channel();
        let reader = std::thread::spawn(move || {
            for line in std::io::BufRead::lines(std::io::BufReader::new(stderr)) {
                let Ok(line) = line else { break };
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        Watched { child, lines, reader: Some(reader), stderr: String::new() }
    }

    /// Waits until the child writes a line on stderr that contains `text`, and returns it.
    /// Panics, saying what it waited for and what the child said, if the child exits first or
    /// [`WAIT_CAP`] passes.
    pub fn wait_for_line(&mut self, text: &str) -> String {
        let start = std::time::Instant::now();
        loop {
            let left = WAIT_CAP.saturating_sub(start.elapsed());
            match self.lines.recv_timeout(left) {
                Ok(line) => {
                    self.stderr.push_str(&line);
                    self.stderr.push('\n');
                    if line.contains(text) {
                        return line;
                    }
                }
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                    self.child.kill().ok();
                    panic!("waited {WAIT_CAP:?} (the cap) for a stderr line containing {text:?}; it said:\n{}", self.stderr);
                }
                Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                    let status = self.child.wait().ok();
                    panic!("armlab ended ({status:?}) before a stderr line containing {text:?}; it said:\n{}", self.stderr);
                }
            }
        }
    }

    /// Sends SIGINT.
    pub fn sigint(&self) {
        let st = std::process::Command::new("kill").args(["-INT", &self.child.id().to_string()]).status().expect("run kill");
        assert!(st.success(), "kill -INT {} failed", self.child.id());
    }

    /// Waits for the child to exit (at most [`WAIT_CAP`], else it is killed and the test
    /// fails saying so) and returns its exit code (-1 for a signal) and all of its stderr.
    pub fn wait_exit(mut self) -> (i32, String) {
        let start = std::time::Instant::now();
        let status = loop {
            if let Some(status) = self.child.try_wait().expect("try_wait") {
                break status;
            }
            if start.elapsed() > WAIT_CAP {
                self.child.kill().ok();
                panic!("armlab did not exit within {WAIT_CAP:?} (the cap); it said:\n{}", self.stderr);
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        };
        // The child has exited: its stderr reaches EOF, and the reader ends once it is read.
        if let Some(r) = self.reader.take() {
            r.join().ok();
        }
        while let Ok(line) = self.lines.try_recv() {
            self.stderr.push_str(&line);
            self.stderr.push('\n');
        }
        (status.code().unwrap_or(-1), std::mem::take(&mut self.stderr))
    }

    /// Sends SIGINT and waits for the exit: [`Watched::sigint`] then [`Watched::wait_exit`].
    pub fn interrupt(self) -> (i32, String) {
        self.sigint();
        self.wait_exit()
    }
}

impl Drop for Watched {
    /// A test that fails before the child exits leaves no process running: it is killed and
    /// reaped.
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            self.child.kill().ok();
            self.child.wait().ok();
        }
    }
}

/// `Command::output`, capped: the child's exit is waited for at most [`WAIT_CAP`]; past it the
/// child is killed and the test fails saying so (a hung child never hangs the suite).
pub trait CappedOutput {
    fn output_capped(&mut self) -> std::process::Output;
}

impl CappedOutput for std::process::Command {
    fn output_capped(&mut self) -> std::process::Output {
        use std::io::Read;
        use std::process::Stdio;
        let mut child = self.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("spawn");
        let (mut out, mut err) = (child.stdout.take().expect("stdout"), child.stderr.take().expect("stderr"));
        let out = std::thread::spawn(move || {
            let mut b = Vec::new();
            out.read_to_end(&mut b).ok();
            b
        });
        let err = std::thread::spawn(move || {
            let mut b = Vec::new();
            err.read_to_end(&mut b).ok();
            b
        });
        let start = std::time::Instant::now();
        let status = loop {
            if let Some(s) = child.try_wait().expect("try_wait") {
                break s;
            }
            if start.elapsed() > WAIT_CAP {
                child.kill().ok();
                child.wait().ok();
                panic!("{self:?} did not exit within {WAIT_CAP:?} (the cap)");
            }
            std::thread::sleep(std::time::Duration::from_millis(10));
        };
        std::process::Output { status, stdout: out.join().unwrap_or_default(), stderr: err.join().unwrap_or_default() }
    }
}

/// Polls `cond` until it holds; panics naming `what` if [`WAIT_CAP`] passes first.
pub fn wait_until(what: &str, mut cond: impl FnMut() -> bool) {
    let start = std::time::Instant::now();
    while !cond() {
        if start.elapsed() > WAIT_CAP {
            panic!("waited {WAIT_CAP:?} (the cap) for {what}");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// Whether the MCAP file at `path`, possibly still being written, already holds a message on
/// `topic` in a chunk written whole (the stream is read up to the first incomplete record).
pub fn mcap_has_message(path: &std::path::Path, topic: &str) -> bool {
    let Ok(bytes) = std::fs::read(path) else { return false };
    let Ok(stream) = mcap::MessageStream::new(&bytes) else { return false };
    for m in stream {
        match m {
            Ok(m) if m.channel.topic == topic => return true,
            Ok(_) => {}
            Err(_) => return false,
        }
    }
    false
}
